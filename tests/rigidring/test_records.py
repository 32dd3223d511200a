"""The record format: CSV + JSON sidecar, SI on reading, atomic writing, clear errors."""

import json
import os

import numpy as np
import pytest

from rigidring.errors import DataFileError
from rigidring.records import (RECORD_FORMAT, Record, RecordError, read_record, sidecar_path,
                               write_record)


def _decay(n=200, f=45.0, zeta=0.05, dt=1e-4):
    """A damped oscillation x(t) = exp(-zeta w t) cos(w_d t), the shape a free-decay test
    records."""
    t = np.arange(n) * dt
    w = 2 * np.pi * f
    return t, np.exp(-zeta * w * t) * np.cos(w * np.sqrt(1 - zeta**2) * t)


def _sidecar(columns, **over):
    doc = {"format": RECORD_FORMAT, "kind": "free_decay",
           "condition": {"load_N": 6000.0, "pressure_kPa": 193.0, "speed_m_per_s": 0.0},
           "rig": {"rim": "fixed", "release_force_kN": 6.0}, "source": "test",
           "columns": {c: c for c in columns}}
    doc.update(over)
    return doc


def _write_pair(tmp_path, header, rows, side=None, name="r"):
    p = tmp_path / f"{name}.csv"
    p.write_text(",".join(header) + "\n" + "".join(",".join(r) + "\n" for r in rows))
    if side is not False:
        sidecar_path(p).write_text(json.dumps(side if side is not None else _sidecar(header)))
    return p


def test_round_trip_exact(tmp_path):
    """write then read returns every sample bit for bit (repr floats) and the sidecar data."""
    t, x = _decay()
    rec = Record.from_columns("free_decay", {"t_s": t, "deflection_m": x * 1e-3},
                              condition={"load_N": 6000.0, "pressure_Pa": 193e3},
                              rig={"rim": "fixed", "drum_radius_m": 2.5}, source="unit test",
                              descriptions={"deflection_m": "belt vertical deflection"})
    csv_path, side = write_record(tmp_path / "decay.csv", rec)
    back = read_record(csv_path)
    assert back.kind == "free_decay"
    assert np.array_equal(back.columns["t"], rec.columns["t"])
    assert np.array_equal(back.columns["deflection"], rec.columns["deflection"])
    assert back.condition == rec.condition and back.rig == rec.rig
    assert back.meta["columns"]["deflection"] == "belt vertical deflection"
    doc = json.loads(side.read_text())
    assert doc["format"] == RECORD_FORMAT and list(doc["columns"]) == ["t_s", "deflection_m"]


def test_units_converted_to_si_on_reading(tmp_path):
    """deflection_mm -> m, t_ms -> s, force_kN -> N; condition pressure_kPa -> pressure_Pa;
    rig release_force_kN -> release_force_N."""
    header = ["t_ms", "deflection_mm", "force_kN"]
    rows = [["0", "1.5", "6"], ["0.5", "2.5", "5"], ["1.0", "-1", "4"]]
    rec = read_record(_write_pair(tmp_path, header, rows))
    np.testing.assert_allclose(rec.columns["t"], [0.0, 5e-4, 1e-3], rtol=1e-15)
    np.testing.assert_allclose(rec.columns["deflection"], [1.5e-3, 2.5e-3, -1e-3], rtol=1e-15)
    assert rec.columns["force"].tolist() == [6000.0, 5000.0, 4000.0]
    assert rec.units == {"t": "s", "deflection": "m", "force": "N"}
    assert rec.condition["pressure_Pa"] == 193e3 and rec.rig["release_force_N"] == 6000.0
    assert rec.rig["rim"] == "fixed"


GOOD_HEADER = ["t_s", "y_m"]
GOOD_ROWS = [["0.0", "1.0"], ["0.1", "0.5"], ["0.2", "-0.2"], ["0.3", "0.1"]]


def _rows_with(row, col, value):
    rows = [list(r) for r in GOOD_ROWS]
    rows[row - 2][col] = value
    return rows


@pytest.mark.parametrize("header,rows,row,column,match", [
    (["t_s", "y_furlong"], GOOD_ROWS, 1, "y_furlong", "does not end in a unit"),
    (["t_s", "y"], GOOD_ROWS, 1, "y", "does not end in a unit"),
    (["y_m", "t_s"], GOOD_ROWS, 1, "y_m", "first column must be time"),
    (["t_m", "y_m"], GOOD_ROWS, 1, "t_m", "first column must be time"),
    (["t_s", "y_m", "y_mm"], [r + ["1"] for r in GOOD_ROWS], 1, "y_mm", "appears twice"),
    (GOOD_HEADER, _rows_with(3, 1, "nan"), 3, "y_m", "finite"),
    (GOOD_HEADER, _rows_with(4, 1, "1,0e3".replace(",", ";")), 4, "y_m", "expected a number"),
    (GOOD_HEADER, _rows_with(4, 0, "0.1"), 4, "t_s", "strictly increasing"),
    (GOOD_HEADER, _rows_with(5, 0, "0.05"), 5, "t_s", "strictly increasing"),
])
def test_malformed_csv_names_file_row_column(tmp_path, header, rows, row, column, match):
    p = _write_pair(tmp_path, header, rows)
    with pytest.raises(DataFileError, match=match) as err:
        read_record(p)
    e = err.value
    assert e.path == str(p) and e.row == row and e.column == column


def test_ragged_and_empty(tmp_path):
    p = _write_pair(tmp_path, GOOD_HEADER, GOOD_ROWS[:2] + [["0.2"]] + GOOD_ROWS[3:])
    with pytest.raises(DataFileError, match="ragged") as err:
        read_record(p)
    assert err.value.row == 4
    e = tmp_path / "empty.csv"
    e.write_text("")
    sidecar_path(e).write_text(json.dumps(_sidecar(GOOD_HEADER)))
    with pytest.raises(DataFileError, match="empty file"):
        read_record(e)


def test_missing_sidecar(tmp_path):
    p = _write_pair(tmp_path, GOOD_HEADER, GOOD_ROWS, side=False)
    with pytest.raises(DataFileError, match="missing sidecar") as err:
        read_record(p)
    assert err.value.path == str(sidecar_path(p))
    rec = read_record(p, require_sidecar=False)
    assert rec.kind == "unknown" and rec.columns["y"].tolist() == [1.0, 0.5, -0.2, 0.1]


def test_bare_csv_without_units(tmp_path):
    """identify's free-decay accepts `t_s,y`: with allow_unitless the column is kept raw."""
    p = _write_pair(tmp_path, ["t_s", "y"], GOOD_ROWS, side=False)
    rec = read_record(p, require_sidecar=False, allow_unitless=True)
    assert rec.units["y"] == "" and rec.columns["y"][0] == 1.0


@pytest.mark.parametrize("mutate,column,match", [
    (lambda d: d.pop("kind"), "kind", "missing key"),
    (lambda d: d.pop("condition"), "condition", "missing key"),
    (lambda d: d.update(format="rigidring-record/2"), "format", "not supported"),
    (lambda d: d.update(kind="Free Decay!"), "kind", "test kind"),
    (lambda d: d["rig"].update(stiffness=5.0), "rig.stiffness", "unit in its key"),
    (lambda d: d["condition"].update(load_N=float("nan")), "condition.load_N", "finite"),
    (lambda d: d["columns"].pop("y_m"), "columns", "describe exactly"),
])
def test_malformed_sidecar(tmp_path, mutate, column, match):
    doc = _sidecar(GOOD_HEADER)
    mutate(doc)
    p = _write_pair(tmp_path, GOOD_HEADER, GOOD_ROWS, side=doc)
    with pytest.raises(DataFileError, match=match) as err:
        read_record(p)
    assert err.value.column == column and err.value.path == str(sidecar_path(p))


def test_write_refuses_bad_record_and_writes_nothing(tmp_path):
    """Validation happens before any file is created; a failed write leaves no file or temp."""
    with pytest.raises(RecordError, match="strictly increasing"):
        Record("free_decay", {"t": [0.0, 0.2, 0.1], "y": [1, 2, 3]}, {"t": "s", "y": "m"})
    with pytest.raises(RecordError, match="length"):
        Record("free_decay", {"t": [0.0, 0.1], "y": [1.0]}, {"t": "s", "y": "m"})
    with pytest.raises(RecordError, match="not SI"):
        Record("free_decay", {"t": [0.0, 0.1], "y": [1.0, 2.0]}, {"t": "s", "y": "mm"})
    rec = Record("free_decay", {"t": [0.0, 0.1], "y": [1.0, 2.0]}, {"t": "s", "y": "m"},
                 rig={"note": object()})  # not JSON-serialisable: fails while building
    with pytest.raises(TypeError):
        write_record(tmp_path / "x.csv", rec)
    assert os.listdir(tmp_path) == []


def test_write_replaces_existing_atomically(tmp_path):
    t, x = _decay(50)
    a = Record.from_columns("free_decay", {"t_s": t, "y_m": x}, source="a")
    b = Record.from_columns("free_decay", {"t_s": t, "y_m": 2 * x}, source="b")
    write_record(tmp_path / "r.csv", a)
    write_record(tmp_path / "r.csv", b)
    assert sorted(os.listdir(tmp_path)) == ["r.csv", "r.json"]
    back = read_record(tmp_path / "r.csv")
    assert back.meta["source"] == "b" and np.array_equal(back.columns["y"], 2 * x)


def test_require_names_the_missing_column(tmp_path):
    """A procedure asks for force in N and deflection in m; a record with deflection_mm
    passes (converted to m), one without force fails naming the file, header row and column."""
    p = _write_pair(tmp_path, ["t_s", "deflection_mm"], [["0", "1"], ["1", "2"]])
    rec = read_record(p)
    rec.require(deflection="m")
    with pytest.raises(DataFileError, match="needs a column force_<unit>") as err:
        rec.require(force="N", deflection="m")
    assert err.value.path == str(p) and err.value.row == 1 and err.value.column == "force_N"
    with pytest.raises(DataFileError, match="expected a unit of N"):
        rec.require(deflection="N")


def test_spreadsheet_bom_is_ignored(tmp_path):
    """A CSV saved by a spreadsheet starts with a UTF-8 byte-order mark; t_s is still time."""
    p = tmp_path / "bom.csv"
    p.write_bytes("\ufefft_s,y_m\n0,1\n1,2\n".encode("utf-8"))
    sidecar_path(p).write_text(json.dumps(_sidecar(["t_s", "y_m"])))
    assert read_record(p).columns["t"].tolist() == [0.0, 1.0]

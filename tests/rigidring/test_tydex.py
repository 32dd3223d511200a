"""TYDEX (.tdx) export and import of test records: round trip, foreign files, errors by line."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from rigidring.records import Record
from rigidring.tydex import TydexError, read_tdx, write_tdx


def _decay_record():
    """A lateral step-release record: 30 kN held, released, a 20 Hz decay with zeta 0.05."""
    t = np.arange(0, 0.5, 1e-3)
    wn, z = 2 * math.pi * 20, 0.05
    wd = wn * math.sqrt(1 - z * z)
    y = np.where(t < 0.1, 0.03, 0.03 * np.exp(-z * wn * (t - 0.1)) * np.cos(wd * (t - 0.1)))
    f = np.where(t < 0.1, 30e3, 0.0)
    return Record.from_columns(
        "translational_step_release", {"t_s": t, "force_kN": f / 1e3, "y_mm": y * 1e3},
        condition={"load_N": 6000.0, "pressure_kPa": 193.0}, rig={"mass_kg": 37.2,
                                                                 "fixture": "rim clamp"},
        source="test rig 3", descriptions={"force_kN": "lateral load", "y_mm": "belt lateral"})


def test_round_trip_is_exact(tmp_path):
    """write_tdx then read_tdx returns the same record: columns (SI, bit for bit: repr
    floats), units, condition, rig settings (numeric and text), kind, source, descriptions."""
    rec = _decay_record()
    path = write_tdx(tmp_path / "lat.tdx", rec)
    text = path.read_text()
    for section in ("**HEADER", "**COMMENTS", "**CONSTANTS", "**MEASURCHANNELS",
                    "**MEASURDATA", "**END"):
        assert section in text
    assert "RUNTIME" in text and "INFLPRES" in text
    back = read_tdx(path)
    assert back.kind == rec.kind and back.units == rec.units
    assert list(back.columns) == list(rec.columns)
    for k in rec.columns:
        np.testing.assert_array_equal(back.columns[k], rec.columns[k])
    assert back.condition == pytest.approx(rec.condition, rel=0, abs=0)
    assert back.rig == rec.rig
    assert back.meta["source"] == "test rig 3"
    assert back.meta["columns"]["force"] == "lateral load"


def test_foreign_file_with_units_and_factors_feeds_identify(tmp_path):
    """A file written by another tool (standard channel names, mm and kN, a conversion factor,
    free-format channel lines, no rigidring comments) is read in SI and identified: the
    translational step release recovers k = F / y_ss = 30 kN / 30 mm = 1 MN/m and zeta."""
    from identify.procedures import from_record

    t = np.arange(0, 0.5, 1e-3)
    wn, z = 2 * math.pi * 20, 0.05
    wd = wn * math.sqrt(1 - z * z)
    y_mm = np.where(t < 0.1, 30.0, 30.0 * np.exp(-z * wn * (t - 0.1)) * np.cos(wd * (t - 0.1)))
    f_raw = np.where(t < 0.1, 300.0, 0.0)  # raw counts, factor 0.1 kN per count
    lines = ["**HEADER", "RELEASE   Release of TYDEX-Format                     1.3",
             "**COMMENTS", "exported by some rig software", "**CONSTANTS",
             "FZW Wheel load kN 6", "INFLPRES Inflation pressure kPa 193",
             "**MEASURCHANNELS", "RUNTIME Running time s 1 0 0", "FYW Lateral force kN 0.1 0 0",
             "DEFL Belt displacement mm 1", "**MEASURDATA"]
    lines += [f"{a:.6f} {b:.3f} {c:.9f}" for a, b, c in zip(t, f_raw, y_mm)]
    lines.append("**END")
    path = tmp_path / "foreign.tdx"
    path.write_text("\n".join(lines) + "\n")
    rec = read_tdx(path, kind="translational_step_release", channels={"FYW": "force",
                                                                      "DEFL": "y"})
    assert rec.condition == {"load_N": 6000.0, "pressure_Pa": 193000.0}
    assert rec.units == {"t": "s", "force": "N", "y": "m"}
    np.testing.assert_allclose(rec.columns["force"][:5], 30e3)
    res = from_record(rec, mass_kg=37.2)
    assert res["k_by"] == pytest.approx(1e6, rel=1e-3)
    assert res["zeta"] == pytest.approx(0.05, rel=1e-2)


def _valid_lines():
    return ["**HEADER", "RELEASE Release 1.3", "**COMMENTS", "**CONSTANTS",
            "**MEASURCHANNELS", "RUNTIME Running time s 1 0 0", "FZW Vertical force N 1 0 0",
            "**MEASURDATA", "0.0 1.0", "0.1 2.0", "**END"]


@pytest.mark.parametrize("edit, line, message", [
    (lambda L: L[:8] + ["0.0 1.0 3.0"] + L[9:], 9, "3 values, expected 2"),
    (lambda L: L[:9] + ["0.1 abc"] + L[10:], 10, "expected a number, got 'abc'"),
    (lambda L: L[:6] + ["FZW Vertical force furlong 1 0 0"] + L[7:], 7, "unknown unit 'furlong'"),
    (lambda L: L[:6] + ["FZW Vertical force N 1 5 0"] + L[7:], 7, "non-zero offsets"),
    (lambda L: L[:5] + L[6:], 6, "no time channel"),
    (lambda L: L[:9] + ["0.0 2.0"] + L[10:], 10, "strictly increasing"),
    (lambda L: L[:-1], 10, "missing section **END"),
    (lambda L: ["stray text"] + L, 1, "text before **HEADER"),
])
def test_malformed_files_name_the_line(tmp_path, edit, line, message):
    path = tmp_path / "bad.tdx"
    path.write_text("\n".join(edit(_valid_lines())) + "\n")
    with pytest.raises(TydexError, match=f"line {line}: .*{re.escape(message)}") as exc:
        read_tdx(path)
    assert exc.value.line == line and str(path) in str(exc.value)


def test_valid_minimal_file_reads(tmp_path):
    path = tmp_path / "ok.tdx"
    path.write_text("\n".join(_valid_lines()) + "\n")
    rec = read_tdx(path)
    assert rec.kind == "unknown" and rec.column_names() == ["t_s", "fz_N"]


def test_long_column_names_round_trip(tmp_path):
    """TYDEX channel names have at most 8 characters: long record columns are cut (numbered on
    a clash) and restored from the rigidring comment on reading."""
    rec = Record.from_columns("vertical_stiffness", {"t_s": [0.0, 1.0], "deflection_m": [0.0, 1.0],
                                                     "deflection_rate_m_per_s": [1.0, 1.0]})
    path = write_tdx(tmp_path / "x.tdx", rec)
    text = path.read_text()
    assert "DEFLECTI" in text and "DEFLECT2" in text
    back = read_tdx(path)
    assert back.column_names() == ["t_s", "deflection_m", "deflection_rate_m_per_s"]

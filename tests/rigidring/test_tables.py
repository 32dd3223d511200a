"""ParameterTable: interpolation, outside-grid policy, CSV/JSON round trips and malformed files."""

import json
import math
import warnings

import numpy as np
import pytest

from rigidring.errors import DataFileError
from rigidring.params import ParameterError
from rigidring.tables import (OutOfGridError, OutOfGridWarning, ParameterTable, TableError)

LOADS = np.array([3000.0, 6000.0, 9000.0])
PRESSURES = np.array([103e3, 193e3, 275e3])


def _affine(load, pres):
    """A function linear in load and pressure (plus a bilinear cross term)."""
    return 2.0e5 + 37.5 * load + 1.75 * pres + 3.0e-4 * load * pres


def _table(**kw):
    L, P = np.meshgrid(LOADS, PRESSURES, indexing="ij")
    return ParameterTable(LOADS, PRESSURES, {"k_bz": _affine(L, P),
                                             "c_bz": 1000.0 + 0.01 * L + 0.0 * P,
                                             "zeta": np.full((3, 3), 0.05)},
                          name="test", **kw)


def test_exact_at_every_node():
    """At a grid node the stored value comes back bit for bit (no interpolation error)."""
    rng = np.random.default_rng(1)
    values = rng.uniform(1e5, 1e7, size=(3, 3))
    t = ParameterTable(LOADS, PRESSURES, {"k_bz": values})
    for i, load in enumerate(LOADS):
        for j, pres in enumerate(PRESSURES):
            assert t.value("k_bz", load, pres) == values[i, j]
            assert t.value("k_bz", load, pres, method="pchip") == pytest.approx(
                values[i, j], rel=1e-15)
    # 193 kPa as a user types it, converted to Pa, is the node
    assert t.value("k_bz", 6000.0, 193 * 1e3) == values[1, 1]


def test_bilinear_hand_computed_value():
    """Bilinear at the cell centre of the lower-left cell is the mean of its 4 corners; at
    (4500 N, 148 kPa): t = 0.5, s = 0.5 -> (V00 + V10 + V01 + V11) / 4."""
    v = np.array([[1.0, 2.0, 3.0], [5.0, 7.0, 11.0], [13.0, 17.0, 19.0]]) * 1e6
    t = ParameterTable(LOADS, PRESSURES, {"k_bz": v})
    assert t.value("k_bz", 4500.0, 148e3) == pytest.approx((1 + 5 + 2 + 7) / 4 * 1e6, rel=1e-14)
    # a quarter of the way along load and three quarters along pressure in the upper cell
    load, pres = 6000.0 + 0.25 * 3000.0, 193e3 + 0.75 * 82e3
    want = (0.75 * 0.25 * 7 + 0.25 * 0.25 * 17 + 0.75 * 0.75 * 11 + 0.25 * 0.75 * 19) * 1e6
    assert t.value("k_bz", load, pres) == pytest.approx(want, rel=1e-14)


def test_bilinear_reproduces_affine_and_bilinear_functions_exactly():
    """f = a + b L + c P + d L P lies in the span of the bilinear basis, so the interpolant
    equals f everywhere in the grid (to round-off, 1e-12 relative)."""
    t = _table()
    rng = np.random.default_rng(7)
    q_load = rng.uniform(3000.0, 9000.0, 200)
    q_pres = rng.uniform(103e3, 275e3, 200)
    got = t.value("k_bz", q_load, q_pres)
    np.testing.assert_allclose(got, _affine(q_load, q_pres), rtol=1e-12)
    assert got.shape == (200,)


def test_pchip_exact_for_linear_data_and_monotone():
    """PCHIP reproduces data linear along each axis and stays within the node range (no
    overshoot) for monotone data."""
    L, P = np.meshgrid(LOADS, PRESSURES, indexing="ij")
    t = ParameterTable(LOADS, PRESSURES, {"k_bz": 1e5 + 10.0 * L + 2.0 * P}, method="pchip")
    q = np.linspace(3000.0, 9000.0, 31)
    np.testing.assert_allclose(t.value("k_bz", q, 150e3), 1e5 + 10.0 * q + 3e5, rtol=1e-12)
    step = ParameterTable(LOADS, PRESSURES, {"k_bz": [[1.0] * 3, [1.0] * 3, [5.0] * 3]},
                          method="pchip")
    v = step.value("k_bz", np.linspace(3000.0, 9000.0, 61), 193e3)
    assert v.min() >= 1.0 - 1e-12 and v.max() <= 5.0 + 1e-12
    assert np.all(np.diff(v) >= -1e-12)


def test_vectorised_query_broadcasts_and_at_returns_all_symbols():
    t = _table()
    loads = np.array([[3000.0, 4500.0], [6000.0, 9000.0]])
    out = t.value("c_bz", loads, 193e3)
    np.testing.assert_allclose(out, 1000.0 + 0.01 * loads, rtol=1e-14)
    row = t.at(6000.0, 193e3)
    assert set(row) == {"k_bz", "c_bz", "zeta"} and isinstance(row["k_bz"], float)


@pytest.mark.parametrize("load,pres", [(12000.0, 193e3), (6000.0, 50e3), (2999.0, 275e3),
                                       (9000.0, 275001.0)])
def test_outside_grid_is_refused_by_default_with_query_and_ranges(load, pres):
    t = _table()
    with pytest.raises(OutOfGridError) as err:
        t.value("k_bz", load, pres)
    msg = str(err.value)
    assert f"{load:g} N" in msg and f"{pres:g} Pa" in msg
    assert "3000..9000 N" in msg and "103000..275000 Pa" in msg and "outside='clamp'" in msg


def test_clamp_and_extrapolate_warn_and_do_what_they_say():
    """clamp returns the edge value; extrapolate continues the edge cell's linear function,
    so for affine data it returns the affine value outside the grid."""
    t = _table()
    with pytest.warns(OutOfGridWarning, match="clamped"):
        v = t.value("k_bz", 12000.0, 300e3, outside="clamp")
    assert v == t.value("k_bz", 9000.0, 275e3)
    with pytest.warns(OutOfGridWarning, match="extrapolated"):
        v = t.value("c_bz", 12000.0, 193e3, outside="extrapolate")
    assert v == pytest.approx(1000.0 + 0.01 * 12000.0, rel=1e-13)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t.value("k_bz", 9000.0, 275e3)  # on the edge: no warning


def test_bad_policy_and_unknown_symbol():
    t = _table()
    with pytest.raises(ValueError, match="outside"):
        t.value("k_bz", 6000.0, 193e3, outside="wrap")
    with pytest.raises(KeyError, match="k_vr"):
        t.value("k_vr", 6000.0, 193e3)


@pytest.mark.parametrize("kwargs,match", [
    (dict(loads_N=[3000.0, 3000.0, 9000.0]), "strictly increasing"),
    (dict(loads_N=[9000.0, 6000.0, 3000.0]), "strictly increasing"),
    (dict(pressures_Pa=[1e5, np.nan, 3e5]), "finite"),
    (dict(values={"k_bz": np.ones((3, 2))}), "shape"),
    (dict(values={"k_bz": [[1.0, 2.0, np.inf]] * 3}), "not finite"),
    (dict(values={"k_new": np.ones((3, 3))}), "unknown symbol 'k_new'"),
    (dict(values={"k_bz": np.ones((3, 3))}, units={"k_bz": "kN_per_m"}), "SI token"),
])
def test_construction_validates(kwargs, match):
    args = dict(loads_N=LOADS, pressures_Pa=PRESSURES, values={"k_bz": np.ones((3, 3))})
    args.update(kwargs)
    with pytest.raises(TableError, match=match):
        ParameterTable(**args)


def test_unknown_symbol_accepted_with_explicit_unit():
    t = ParameterTable(LOADS, PRESSURES, {"k_new": np.ones((3, 3))}, units={"k_new": "N_per_m"})
    assert t.units["k_new"] == "N_per_m"


# ------------------------------------------------------------------ files
def test_csv_round_trip_exact(tmp_path):
    rng = np.random.default_rng(3)
    t = ParameterTable(LOADS, PRESSURES, {"k_bz": rng.uniform(1e5, 1e7, (3, 3)),
                                          "c_bz": rng.uniform(10, 1e3, (3, 3)) / 3.0},
                       name="rt")
    t.write_csv(tmp_path / "t.csv")
    back = ParameterTable.read_csv(tmp_path / "t.csv")
    assert back == t
    for s in t.symbols:
        assert np.array_equal(back.grid(s), t.grid(s))


def test_json_round_trip_exact(tmp_path):
    rng = np.random.default_rng(4)
    t = ParameterTable(LOADS, PRESSURES, {"k_btheta": rng.uniform(1e5, 1e6, (3, 3)) / 7.0},
                       name="rt", meta={"sources": {"k_btheta": "synthetic"}})
    t.write_json(tmp_path / "t.json")
    back = ParameterTable.read_json(tmp_path / "t.json")
    assert back == t and back.meta == t.meta and back.name == "rt"


def test_csv_accepts_other_units_and_converts(tmp_path):
    """kN/m and kPa columns are converted: 11776.6 kN/m -> 11776600 N/m, 193 kPa -> Pa."""
    p = tmp_path / "k.csv"
    rows = ["load_kN,pressure_kPa,k_bz_kN_per_m"]
    for load in (3, 6, 9):
        for pres in (103, 193, 275):
            rows.append(f"{load},{pres},{11776.6 if (load, pres) == (6, 193) else 1000.0}")
    p.write_text("\n".join(rows) + "\n")
    t = ParameterTable.read_csv(p)
    assert t.value("k_bz", 6000.0, 193e3) == pytest.approx(11776600.0, rel=1e-15)
    assert t.loads_N.tolist() == [3000.0, 6000.0, 9000.0]


def _good_csv():
    lines = ["load_N,pressure_Pa,k_bz_N_per_m,c_bz_N_s_per_m"]
    for load in (3000, 6000, 9000):
        for pres in (103000, 193000, 275000):
            lines.append(f"{load},{pres},{1e6 + load},{100 + pres / 1e3}")
    return lines


def _edit(lines, row, col, value):
    cells = lines[row - 1].split(",")
    cells[col] = value
    out = list(lines)
    out[row - 1] = ",".join(cells)
    return out


@pytest.mark.parametrize("edit,row,column,match", [
    (lambda L: [L[0].replace("k_bz_N_per_m", "k_bz_furlongs")] + L[1:], 1, "k_bz_furlongs",
     "does not end in a unit"),
    (lambda L: [L[0].replace("k_bz_N_per_m", "k_bz_N_s_per_m")] + L[1:], 1, "k_bz_N_s_per_m",
     "wrong dimension"),
    (lambda L: [L[0].replace("pressure_Pa", "pressure_N")] + L[1:], 1, "pressure_N",
     "not a pressure unit"),
    (lambda L: [L[0].replace("load_N,", "weight_N,")] + L[1:], 1, "load_N", "missing column"),
    (lambda L: _edit(L, 4, 2, "nan"), 4, "k_bz_N_per_m", "finite"),
    (lambda L: _edit(L, 5, 3, "abc"), 5, "c_bz_N_s_per_m", "expected a number"),
    (lambda L: _edit(L, 6, 1, "inf"), 6, "pressure_Pa", "finite"),
])
def test_csv_malformed_names_file_row_column(tmp_path, edit, row, column, match):
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(edit(_good_csv())) + "\n")
    with pytest.raises(DataFileError, match=match) as err:
        ParameterTable.read_csv(p)
    e = err.value
    assert e.path == str(p) and e.row == row and e.column == column
    assert str(p) in str(e) and f"row {row}" in str(e)


@pytest.mark.parametrize("edit,match", [
    (lambda L: L[:5] + L[6:], "missing grid node"),
    (lambda L: L + [L[3]], "duplicate grid node"),
    (lambda L: L[:3] + [L[3] + ",7"] + L[4:], "ragged row"),
    (lambda L: [], "empty file"),
])
def test_csv_malformed_grid(tmp_path, edit, match):
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(edit(_good_csv())) + "\n")
    with pytest.raises(DataFileError, match=match) as err:
        ParameterTable.read_csv(p)
    assert err.value.row is not None and str(p) in str(err.value)


def _good_json():
    return {"format": "rigidring-table/1", "name": "j", "loads_kN": [3, 6, 9],
            "pressures_kPa": [103, 193, 275],
            "values": {"k_bz_kN_per_m": [[1.0, 2.0, 3.0]] * 3}}


@pytest.mark.parametrize("mutate,column,match", [
    (lambda d: d["values"].update({"k_bz_kN_per_m": [[1.0, 2.0]] * 3}), "k_bz_kN_per_m",
     "one per pressure"),
    (lambda d: d["values"].update({"k_bz_kN_per_m": [[1.0, "x", 3.0]] * 3}), "k_bz_kN_per_m",
     "expected a number"),
    (lambda d: d["values"].update({"k_bz_kg": [[1.0] * 3] * 3}), "k_bz_kg", "wrong dimension"),
    (lambda d: d["values"].update({"k_bz_parsec": [[1.0] * 3] * 3}), "k_bz_parsec",
     "does not end in a unit"),
    (lambda d: d.pop("loads_kN"), "loads_N", "exactly one key"),
    (lambda d: d.update(format="rigidring-table/0"), "format", "expected format"),
])
def test_json_malformed_names_file_and_key(tmp_path, mutate, column, match):
    doc = _good_json()
    mutate(doc)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(DataFileError, match=match) as err:
        ParameterTable.read_json(p)
    assert err.value.column == column and str(p) in str(err.value)


def test_json_nan_refused(tmp_path):
    p = tmp_path / "nan.json"
    p.write_text(json.dumps(_good_json()).replace("2.0", "NaN"))
    with pytest.raises(DataFileError, match="finite") as err:
        ParameterTable.read_json(p)
    assert err.value.column == "k_bz_kN_per_m" and err.value.row == 0


def test_json_accepts_other_units_and_converts(tmp_path):
    """Keys name their units: loads in kN, pressures in kPa, k_bz in kN/m -> SI."""
    p = tmp_path / "ok.json"
    p.write_text(json.dumps(_good_json()))
    t = ParameterTable.read_json(p)
    assert t.loads_N.tolist() == [3000.0, 6000.0, 9000.0]
    assert t.pressures_Pa.tolist() == [103e3, 193e3, 275e3]
    assert t.value("k_bz", 6000.0, 193e3) == 2000.0 and t.units["k_bz"] == "N_per_m"


def test_params_from_table_plus_constants():
    """A table of dataclass fields plus constants gives TireParams; a field given twice or
    missing is an error that names it."""
    ones = np.ones((3, 3))
    vals = {"k_bx": 1e7 * ones, "c_bx": 1e3 * ones, "k_bz": 1e7 * ones, "c_bz": 1e3 * ones,
            "k_btheta": 7e5 * ones, "c_btheta": 20 * ones, "k_vr": 4e5 * ones,
            "c_vr": 500 * ones, "k_cx": 9e4 * ones, "k_k": 2e4 * ones, "R_e": 0.33 * ones,
            "a": 0.26 * ones, "k_by": 1.2e6 * ones, "c_by": 1.4e3 * ones,
            "k_bgamma": 2e5 * ones, "c_bgamma": 100 * ones, "k_l": 2.8e5 * ones,
            "c_l": 900 * ones, "k_f": 2.7e4 * ones, "k_M": 700 * ones, "sigma": 0.06 * ones}
    t = ParameterTable(LOADS, PRESSURES, vals)
    const = {"m_a": 30.0, "m_b": 37.2, "I_ay": 1.2, "I_by": 5.586, "I_ax": 0.7, "I_bx": 5.586,
             "R": 0.42}
    p = t.params(6000.0, 193e3, const)
    assert p.in_plane.k_bz == 1e7 and p.out_of_plane.k_M == 700.0
    assert p.condition.load == 6000.0 and math.isclose(p.condition.pressure, 193e3)
    with pytest.raises(ParameterError, match="m_a"):
        t.params(6000.0, 193e3, {k: v for k, v in const.items() if k != "m_a"})
    with pytest.raises(ParameterError, match="given both"):
        t.params(6000.0, 193e3, {**const, "k_bz": 1.0})

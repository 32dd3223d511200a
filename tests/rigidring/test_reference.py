"""The HLFS reference loader: values as printed, converted to SI, on the 3 x 3 grid."""

import csv
import math
import warnings

import numpy as np
import pytest

from rigidring.errors import DataFileError
from rigidring.params import ParameterError, TireParams
from rigidring.reference import (ReferenceDataWarning, data_path, hlfs, multipass_rrc,
                                 printed_rows, printed_table, sidewall_nodal_damping,
                                 soil_cards, soil_targets, stress_at_depth, tire_materials,
                                 validation_measured)
from rigidring.tables import OutOfGridError


@pytest.fixture(scope="module")
def ref():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        return hlfs()


def _printed(table, symbol, load, pressure_kPa):
    """The value and unit of one row of the shipped CSV, read with the csv module only."""
    with open(data_path("hlfs_rigid_ring_tables.csv"), newline="") as fh:
        for rec in csv.DictReader(fh):
            if (rec["table"] == table and rec["symbol"] == symbol
                    and rec["pressure_kPa"] == str(pressure_kPa)
                    and rec["load_N"] in ("", str(load))):
                return float(rec["value"]), rec["unit_as_printed"]
    raise LookupError((table, symbol, load, pressure_kPa))


def test_grid_is_3_by_3(ref):
    assert ref.loads_N.tolist() == [3000.0, 6000.0, 9000.0]
    assert ref.pressures_Pa.tolist() == [103e3, 193e3, 275e3]
    for t in (ref.in_plane, ref.out_of_plane):
        for s in t.symbols:
            assert t.grid(s).shape == (3, 3)


def test_k_bz_spot_check(ref):
    """Table 6-2 prints k_bz = 11776.6 kN/m at 6 kN / 193 kPa -> 11 776 600 N/m."""
    assert ref.in_plane.value("k_bz", 6000.0, 193e3) == pytest.approx(11776600.0, rel=1e-15)


_FACTORS = {"kN/m": 1e3, "Ns/m": 1.0, "kN.m/rad": 1e3, "kN.m.s/rad": 1e3, "kN/unit slip": 1e3,
            "m": 1.0, "kN.s/m": 1e3, "Hz": 1.0, "m/s": 1.0, "kN/rad": 1e3, "-": 1.0}


@pytest.mark.parametrize("table,which,symbol,printed", [
    ("6-2", "in_plane", "k_vr", "k_vr"), ("6-3", "in_plane", "c_bz", "c_bz"),
    ("6-4", "in_plane", "k_btheta", "k_btheta"), ("6-5", "in_plane", "k_soil", "k_soil"),
    ("6-6", "in_plane", "c_cx_soil", "k_k_soil/v_tr"), ("6-6", "in_plane", "2a_soil", "2a_soil"),
    ("6-10", "out_of_plane", "k_by", "k_by"), ("6-12", "out_of_plane", "k_l", "k_l"),
    ("6-13", "out_of_plane", "k_l_soil", "k_l_soil"),
    ("6-14", "out_of_plane", "k_f_soil", "k_f_soil"),
    ("6-16", "out_of_plane", "sigma_soil", "sigma_soil"),
    ("6-17", "out_of_plane", "RRC_soil", "RRC_soil"),
])
def test_every_node_equals_the_printed_detail_table(ref, table, which, symbol, printed):
    """Each value is the detail table's printed number times its unit's SI factor (checked
    against an independent csv read and a hand-written factor table); values printed once for
    all loads are the same at 3, 6 and 9 kN."""
    t = getattr(ref, which)
    for load in (3000, 6000, 9000):
        for p_kPa in (103, 193, 275):
            v, u = _printed(table, printed, load, p_kPa)
            assert t.value(symbol, float(load), p_kPa * 1e3) == pytest.approx(
                v * _FACTORS[u], rel=1e-14)
    assert t.meta["sources"][symbol] == f"Table {table}"


def test_load_independent_values_are_broadcast(ref):
    """Table 6-4 prints k_btheta once per pressure: 746.00 kN.m/rad at 103 kPa for all loads."""
    col = ref.in_plane.grid("k_btheta")[:, 0]
    assert col.tolist() == [746000.0] * 3


def test_masses_inertias_and_dimensions(ref):
    assert (ref.m_b_kg, ref.m_a_kg, ref.m_wheel_kg) == (37.2, 30.0, 67.2)
    assert ref.I_by_kg_m2 == 5.586 and ref.I_bx_kg_m2 == 5.586
    assert ref.R_m == pytest.approx(0.42, rel=1e-15)
    assert ref.lug_count == 42 and ref.lug_angle_rad == pytest.approx(math.radians(34))
    # rim inertias are estimates of a thin shell: I_ay = m r^2 with r = 0.203 m
    assert ref.I_ay_kg_m2 == pytest.approx(30.0 * 0.203**2, rel=1e-12)
    assert "estimate" in ref.sources["I_ay"] and "67.2" in " ".join(ref.notes)


def test_params_mapping(ref):
    """k_bx = k_bz, c_bx = c_bz, a = 2a_soil / 2, k_cx <- k_cx_soil, k_k <- k_k_soil,
    R_e <- R_e_soil, sigma <- sigma_soil, rrc <- RRC_soil; at 6 kN / 193 kPa."""
    p = ref.params(6000.0, 193e3)
    assert isinstance(p, TireParams)
    ip, op = p.in_plane, p.out_of_plane
    assert ip.k_bx == ip.k_bz == 11776600.0 and ip.c_bx == ip.c_bz == 1589.2
    assert ip.a == pytest.approx(0.529 / 2, rel=1e-15)
    assert ip.k_cx == pytest.approx(91.9e3) and ip.k_k == pytest.approx(24.3e3)
    assert ip.R_e == 0.329 and ip.k_soil == pytest.approx(66e3) and ip.rrc == 0.238
    assert op.k_f == pytest.approx(27043.0) and op.sigma == 0.064
    assert op.k_l_soil == pytest.approx(914686.0) and op.R == ip.R == pytest.approx(0.42)
    rigid = ref.params(6000.0, 193e3, ground="rigid")
    assert rigid.in_plane.k_soil is None and rigid.out_of_plane.k_l_soil is None


def test_params_outside_grid_and_overrides(ref):
    with pytest.raises(OutOfGridError, match="12000 N"):
        ref.params(12000.0, 193e3)
    p = ref.params(6000.0, 193e3, I_ay=2.0)
    assert p.in_plane.I_ay == 2.0
    with pytest.raises(ParameterError, match="k_l.*6000 N.*override"):
        # a lateral stiffness above the sidewall alone is infeasible in series
        ref.params(6000.0, 193e3, k_l=1e9)
    with pytest.raises(ParameterError, match="not parameter fields"):
        ref.params(6000.0, 193e3, k_typo=1.0)


def test_c_bgamma_unit_reinterpretation_is_explicit():
    """Table 6-11 prints c_bgamma in kN.s/m (wrong dimension for a rotational damper); the
    summary tables print the same numbers in kN.m.s/rad. Default: used as kN.m.s/rad with a
    warning and a record; strict: refused naming file, row and column."""
    from rigidring import reference

    reference._hlfs_cached.cache_clear()
    with pytest.warns(ReferenceDataWarning, match="c_bgamma"):
        r = hlfs()
    assert [u.symbol for u in r.unit_reinterpretations] == ["c_bgamma"] * 3
    assert r.out_of_plane.value("c_bgamma", 3000.0, 193e3) == pytest.approx(148.0)
    with pytest.raises(DataFileError) as err:
        hlfs(strict_units=True)
    assert err.value.column == "unit_as_printed" and err.value.row is not None


def test_printed_table_keeps_units_as_printed():
    t = printed_table("6-11")
    assert t.units["c_bgamma"] == "N_s_per_m"  # as printed, for the audit to see
    assert t.units["k_bgamma"] == "N_m_per_rad"
    s = printed_table("6-7")
    assert s.loads_N.tolist() == [3000.0] and "2a_soil" in s.symbols


@pytest.mark.parametrize("line_edit,column,match", [
    (lambda c: c.replace("kN/m,", "kN/furlong,", 1), "unit_as_printed", "unknown unit"),
    (lambda c: c.replace(",45.3,", ",nan,", 1), "value", "finite"),
    (lambda c: c.replace(",45.3,", ",4 5.3,", 1), "value", "expected a number"),
])
def test_printed_rows_rejects_malformed(tmp_path, line_edit, column, match):
    text = data_path("hlfs_rigid_ring_tables.csv").read_text()
    p = tmp_path / "t.csv"
    p.write_text(line_edit(text))
    with pytest.raises(DataFileError, match=match) as err:
        printed_rows(p)
    assert err.value.column == column and err.value.row is not None and str(p) in str(err.value)


def test_printed_rows_missing_column(tmp_path):
    text = data_path("hlfs_rigid_ring_tables.csv").read_text()
    p = tmp_path / "t.csv"
    p.write_text(text.replace("unit_as_printed", "unit", 1))
    with pytest.raises(DataFileError, match="missing column") as err:
        printed_rows(p)
    assert err.value.row == 1


def test_other_loaders_return_si():
    mats = {m["component"]: m for m in tire_materials()}
    assert mats["tread"]["C10_Pa"] == pytest.approx(0.67e6) and mats["rim"]["E_Pa"] == 200e9
    assert mats["tread"]["parent_E_Pa"] is None
    val = {v["test"]: v for v in validation_measured()}
    assert val["lateral stiffness"]["measured_si"] == pytest.approx(305e3)
    assert val["vertical stiffness"]["applied_load_N"] is None
    assert soil_cards()["clayey_loam"]["yield_stress_Pa"] == pytest.approx(20e3)
    sinkage = [t for t in soil_targets() if t["quantity"] == "plate sinkage at 80 kPa"]
    assert sinkage[0]["value_si"] == pytest.approx(0.048) and sinkage[0]["unit_si"] == "m"
    phi = [t for t in soil_targets() if t["unit_si"] == "rad"][0]
    assert phi["value_si"] == pytest.approx(math.radians(30.51))
    s = stress_at_depth()[0]
    assert (s["depth_m"], s["max_stress_Pa"]) == (pytest.approx(0.1), pytest.approx(23955.0))
    rrc = multipass_rrc()
    assert {r["pass"] for r in rrc} == {1, 2} and rrc[0]["pressure_Pa"] == 193e3
    assert np.isclose(sidewall_nodal_damping()[0]["alpha_drum_5p55_per_s"], 28.5)


def test_other_loader_rejects_bad_number(tmp_path):
    p = tmp_path / "cards.csv"
    p.write_text(data_path("soil_sph_material_cards.csv").read_text().replace("0.25", "x", 1))
    with pytest.raises(DataFileError, match="expected a number") as err:
        soil_cards(p)
    assert err.value.row == 2 and err.value.column == "tangent_modulus_Et_MPa"


def test_cli_tables_export_round_trips(tmp_path, ref):
    """`rigidring tables export` writes tables that read back equal to the reference."""
    from rigidring.cli import main
    from rigidring.tables import ParameterTable

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        assert main(["tables", "export", "--out-dir", str(tmp_path), "--format", "csv"]) == 0
        assert main(["tables", "export", "--out-dir", str(tmp_path), "--format", "json"]) == 0
    assert ParameterTable.read_csv(tmp_path / "hlfs_in_plane.csv") == ref.in_plane
    assert ParameterTable.read_json(tmp_path / "hlfs_out_of_plane.json") == ref.out_of_plane


def test_every_grid_node_and_cell_centre_gives_valid_params(ref):
    """The printed values are feasible for the dataclasses at all 9 nodes and at the 4 cell
    centres (bilinear values of feasible corners), on soil and on rigid ground."""
    pts = [(L, P) for L in ref.loads_N for P in ref.pressures_Pa]
    pts += [(4500.0, 148e3), (7500.0, 148e3), (4500.0, 234e3), (7500.0, 234e3)]
    for load, pres in pts:
        for ground in ("soil", "rigid"):
            p = ref.params(float(load), float(pres), ground=ground)
            assert p.out_of_plane.k_cy > 0 and p.in_plane.k_tot < p.in_plane.k_bz
    with pytest.raises(TypeError):
        ref.sources["k_bz"] = "elsewhere"

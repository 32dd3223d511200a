"""``rigidring audit-tables`` and ``rigidring derive``: JSON output, exit codes, bad input."""

from __future__ import annotations

import csv
import json

import pytest

from rigidring.cli import main

HEADER = "table,quantity,symbol,load_N,pressure_kPa,value,unit_as_printed,note\n"


def _run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_audit_tables_json_on_the_shipped_study(capsys):
    """Default input: the study's tables and cards; every finding kind of the issue appears,
    each finding carries tables, symbols, conditions, expected, found and a message."""
    rc, out, _ = _run(capsys, "audit-tables", "--json")
    assert rc == 0
    doc = json.loads(out)
    assert doc["checked"] > 500 and "derived_value" in doc["tolerance"]
    kinds = {f["kind"] for f in doc["findings"]}
    assert kinds == {"arithmetic_mismatch", "unit_inconsistency", "physically_infeasible",
                     "mass_inertia_inconsistency", "copy_error", "sampling_resolution",
                     "material_admissibility", "cross_table_mismatch", "implausible_trend"}
    for f in doc["findings"]:
        assert set(f) >= {"kind", "tables", "symbols", "conditions", "expected", "found",
                          "message"}
        assert all(set(c) >= {"load_N", "pressure_kPa"} for c in f["conditions"])


def test_audit_tables_human_output_lists_one_line_per_finding(capsys):
    rc, out, _ = _run(capsys, "audit-tables", "--no-cards")
    assert rc == 0
    lines = out.strip().splitlines()
    n = int(lines[0].split(": ")[1].split()[0])
    assert len(lines) == n + 1 and all(line.startswith("- [") for line in lines[1:])


@pytest.mark.parametrize("body, needle", [
    ("table,symbol,value\n6-1,k_tot,525\n", "missing column"),
    (HEADER + "6-1,k,k_tot,,103,525,kN/furlong,\n", "row 2, column 'unit_as_printed'"),
    (HEADER + "6-1,k,k_tot,,103,nan,kN/m,\n", "row 2, column 'value'"),
    (HEADER + "6-1,k,k_tot,,103,abc,kN/m,\n", "row 2, column 'value'"),
])
def test_audit_tables_bad_file_exits_2_naming_the_place(capsys, tmp_path, body, needle):
    path = tmp_path / "bad.csv"
    path.write_text(body)
    rc, out, err = _run(capsys, "audit-tables", "--tables", str(path), "--json")
    assert rc == 2 and out == ""
    assert str(path) in err and needle in err


def test_audit_tables_bad_soil_card_names_row_and_column(capsys, tmp_path):
    path = tmp_path / "soil.csv"
    path.write_text("soil,tangent_modulus_Et_MPa,bulk_modulus_C1_MPa,shear_modulus_G_MPa,"
                    "yield_stress_MPa,density_kg_m3\nclay,0.25,NaN,7,0.02,1440\n")
    rc, _, err = _run(capsys, "audit-tables", "--soil-cards", str(path))
    assert rc == 2 and "row 2, column 'bulk_modulus_C1_MPa'" in err


INPUTS = {
    "masses": {"m_b_kg": 37.2, "m_a_kg": 30.0, "m_wheel_kg": 67.2,
               "m_translational_kg": 67.2, "I_by_kg_m2": 5.586, "I_bx_kg_m2": 5.586},
    "common": {"zeta_vertical_1": 0.05, "F_by_kN": 30.0},
    "conditions": [{"load_kN": 3, "pressure_kPa": 103, "k_tot_kN_per_m": 525.9, "f_Hz": 45.3,
                    "k_soil_kN_per_m": 38, "y_ss_mm": 32.0, "delta_by_1": 0.332,
                    "tau_d_by_s": 0.04}],
}


def test_derive_from_json_inputs_writes_the_table(capsys, tmp_path):
    """One condition, units in the keys (kN, mm, kPa): the wide table holds the SI values of
    Tables 6-2, 6-3, 6-5 and 6-10 (k_bz 2,334.9 kN/m from 2 pi 45.3 Hz; k_by = 30 kN / 32 mm)."""
    src = tmp_path / "in.json"
    src.write_text(json.dumps(INPUTS))
    out = tmp_path / "t.csv"
    rc, stdout, _ = _run(capsys, "derive", "--inputs", str(src), "--out", str(out), "--json")
    assert rc == 0 and json.loads(stdout)["conditions"] == 1
    row = next(csv.DictReader(open(out)))
    assert float(row["k_bz_N_per_m"]) == pytest.approx(2334.9e3, abs=100)
    assert float(row["k_by_N_per_m"]) == pytest.approx(937.5e3)
    assert float(row["c_by_N_s_per_m"]) == pytest.approx(1116.5, abs=1.0)
    assert float(row["k_tot_soil_N_per_m"]) == pytest.approx(35.44e3, abs=10)


def test_derive_study_format_is_audited_clean(capsys, tmp_path):
    """derive --format study writes the long form that audit-tables reads; a chain output has
    no arithmetic finding of its own (only the mass check of its inputs: 67.2 kg is not
    k_by / omega_n^2, and the 100 Hz periods)."""
    src = tmp_path / "in.json"
    src.write_text(json.dumps(INPUTS))
    out = tmp_path / "s.csv"
    assert _run(capsys, "derive", "--inputs", str(src), "--out", str(out), "--format",
                "study")[0] == 0
    rc, stdout, _ = _run(capsys, "audit-tables", "--tables", str(out), "--json")
    assert rc == 0
    kinds = {f["kind"] for f in json.loads(stdout)["findings"]}
    assert kinds <= {"mass_inertia_inconsistency", "sampling_resolution"}, kinds


@pytest.mark.parametrize("change, needle", [
    (lambda d: d["conditions"][0].update({"k_tot_kN_per_s": 1.0}), "k_tot"),
    (lambda d: d["conditions"][0].update({"k_tot_kN_per_m": float("nan")}), "finite"),
    (lambda d: d["conditions"][0].update({"wobble_m": 1.0}), "unknown input 'wobble'"),
    (lambda d: d["conditions"][0].pop("pressure_kPa"), "pressure"),
    (lambda d: d["conditions"][0].pop("f_Hz"), "'f'"),
    (lambda d: d.pop("masses"), "m_b"),
])
def test_derive_bad_inputs_exit_2_and_write_nothing(capsys, tmp_path, change, needle):
    doc = json.loads(json.dumps(INPUTS))
    change(doc)
    src = tmp_path / "in.json"
    src.write_text(json.dumps(doc).replace("NaN", "NaN"))
    out = tmp_path / "t.csv"
    rc, _, err = _run(capsys, "derive", "--inputs", str(src), "--out", str(out))
    assert rc == 2 and needle in err, err
    assert not out.exists() and list(tmp_path.iterdir()) == [src]


def test_derive_records_dir_errors_are_clear(capsys, tmp_path):
    rc, _, err = _run(capsys, "derive", "--records", str(tmp_path), "--out",
                      str(tmp_path / "t.csv"), "--study-masses")
    assert rc == 2 and "no test records" in err

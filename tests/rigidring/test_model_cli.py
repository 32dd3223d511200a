"""`rigidring modes` and `rigidring simulate`: JSON results, CSV output, bad input exit 2."""

import csv
import json
import math

import pytest

from rigidring.cli import main

HLFS = dict(m_a=30.0, m_b=37.2, I_ay=1.236, I_by=5.586, k_bx=11.7766e6, k_bz=11.7766e6,
            c_bx=1589.2, c_bz=1589.2, k_btheta=758130.0, c_btheta=17.0, k_vr=437800.0,
            c_vr=542.4, k_cx=91900.0, k_k=24300.0, R=0.42, R_e=0.329, a=0.2645, rrc=0.238,
            I_ax=0.739, I_bx=5.586, k_by=1.25e6, c_by=1437.0, k_bgamma=206557.0,
            c_bgamma=148.0, k_l=287913.0, c_l=962.0, k_f=27043.0, k_M=733.0, sigma=0.064)


@pytest.fixture()
def params_file(tmp_path):
    path = tmp_path / "hlfs.json"
    path.write_text(json.dumps(HLFS))
    return path


def test_modes_json_from_params_file(params_file, capsys):
    """Lifted tire, rim fixed: the printed modes are the sidewall closed forms sqrt(k/m)."""
    assert main(["modes", "--params", str(params_file), "--lifted", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    by_state = {m["dominant_state"]: m for m in out["modes"]}
    assert by_state["theta_b_rad"]["frequency_Hz"] == pytest.approx(
        math.sqrt(HLFS["k_btheta"] / HLFS["I_by"]) / (2 * math.pi), rel=1e-6)
    assert by_state["y_b_m"]["frequency_Hz"] == pytest.approx(
        math.sqrt(HLFS["k_by"] / HLFS["m_b"]) / (2 * math.pi), rel=1e-6)
    assert all(0 <= m["damping_ratio"] <= 1 for m in out["modes"])


def test_modes_default_reference_table(capsys):
    """Without --params the HLFS reference tables are used at the given load and pressure."""
    assert main(["modes", "--load-N", "6000", "--pressure-kPa", "193", "--ground", "rigid",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "hlfs" in out["source"]
    vert = [m for m in out["modes"] if m["dominant_state"] == "z_b_m"][0]
    # Table 6-2 at 6 kN, 193 kPa: k_bz = 11776.6 kN/m, k_vr = 437.8 kN/m; m_b = 37.2 kg
    assert vert["frequency_Hz"] == pytest.approx(
        math.sqrt((11776.6e3 + 437.8e3) / 37.2) / (2 * math.pi), rel=1e-6)


def test_simulate_cleat_writes_unit_columns(params_file, tmp_path, capsys):
    out_csv = tmp_path / "cleat.csv"
    assert main(["simulate", "cleat", "--params", str(params_file), "--speed-m-per-s", "2",
                 "--t-end-s", "0.8", "--stride", "10", "--out", str(out_csv), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n_samples"] == 801 and summary["F_axle_z_max_N"] > 6000.0
    with open(out_csv) as fh:
        header = next(csv.reader(fh))
    assert header[0] == "t_s" and "F_axle_z_N" in header and "omega_a_rad_per_s" in header
    assert json.loads((tmp_path / "cleat.csv.json").read_text())["params"]["k_bz"] == 11.7766e6


def test_simulate_free_decay_identifies_mode(params_file, capsys):
    assert main(["simulate", "free-decay", "--params", str(params_file), "--state", "y_b_m",
                 "--lifted", "--t-end-s", "0.6", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["identified_frequency_Hz"] == pytest.approx(
        math.sqrt(HLFS["k_by"] / HLFS["m_b"]) / (2 * math.pi), rel=5e-3)


@pytest.mark.parametrize("argv,msg", [
    (["modes", "--load-N", "-1"], "--load-N"),
    (["simulate", "free-decay", "--state", "nope_m"], "--state"),
    (["modes", "--rim", "pitch"], "rim: unknown DOF"),
])
def test_bad_input_exits_2_with_message(argv, msg, params_file, capsys):
    assert main(argv + ["--params", str(params_file)]) == 2
    assert msg in capsys.readouterr().err


def test_bad_params_file_names_the_field(tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({**HLFS, "k_bz": -5.0}))
    assert main(["modes", "--params", str(path)]) == 2
    assert "k_bz" in capsys.readouterr().err


def test_help_explains_units(capsys):
    for cmd in (["modes", "--help"], ["simulate", "--help"]):
        with pytest.raises(SystemExit) as exc:
            main(cmd)
        assert exc.value.code == 0
        text = capsys.readouterr().out
        assert "in N" in text and "kPa" in text and "m/s" in text

"""``rigidring identify``: bare-CSV free decay, sidecar records, clear errors, nothing written
on failure."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rigidring.cli import main
from rigidring.records import Record, write_record

from .conftest import damped_free_decay, step_release


def _bare_csv(path, t, y, header="t_s,y"):
    np.savetxt(path, np.column_stack([t, y]), delimiter=",", header=header, comments="")
    return path


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_free_decay_bare_csv_json(tmp_path, capsys):
    """A bare CSV (t_s, y in mm, no sidecar): f_d_hz, f_n_hz, zeta, delta with *_std, the
    two-peak estimates beside them, and c, c_c for --mass-kg; values within 0.5 % / 5 %."""
    t = np.arange(0, 1.5, 1e-3)
    y = 12.0 * damped_free_decay(t, f_n=10.0, zeta=0.05)
    y += 0.12 * np.random.default_rng(0).standard_normal(t.size)
    csv = _bare_csv(tmp_path / "decay.csv", t, y)
    code, out, err = _run(capsys, "identify", "free-decay", str(csv), "--json", "--mass-kg", "67.2")
    assert code == 0, err
    doc = json.loads(out)
    for key in ("f_d_hz", "f_n_hz", "zeta", "delta"):
        assert key in doc and key + "_std" in doc and key in doc["two_peak"]
    assert doc["f_n_hz"] == pytest.approx(10.0, rel=5e-3)
    assert doc["zeta"] == pytest.approx(0.05, rel=0.05)
    assert doc["c"] == pytest.approx(2 * 67.2 * 0.05 * 2 * math.pi * 10.0, rel=0.05)
    assert doc["log_decrement"]["zeta"] == pytest.approx(0.05, rel=0.1)


def _record(tmp_path, kind="translational_step_release", y_col="y_m", f_col="force_N"):
    t = np.arange(0, 1.0, 5e-4)
    f, y = step_release(t, t_release=0.2, k=1.25e6, m=37.2, zeta=0.05, force=30e3)
    rec = Record.from_columns(kind, {"t_s": t, f_col: f, y_col: y},
                              condition={"load_N": 0.0, "pressure_kPa": 193.0}, rig={},
                              source="tests", descriptions={"t_s": "time", f_col: "load",
                                                            y_col: "response"})
    csv, _ = write_record(tmp_path / "step.csv", rec)
    return csv


def test_step_release_record_and_out_file(tmp_path, capsys):
    """A sidecar record of the k_by test: k_by within 1 %; --out writes the same JSON."""
    csv = _record(tmp_path)
    out_path = tmp_path / "result.json"
    code, out, err = _run(capsys, "identify", "translational-step-release", str(csv),
                          "--mass-kg", "37.2", "--json", "--out", str(out_path))
    assert code == 0, err
    doc = json.loads(out)
    assert doc["values"]["k_by"]["value"] == pytest.approx(1.25e6, rel=0.01)
    assert doc["values"]["k_by"]["unit"] == "N_per_m"
    assert json.loads(out_path.read_text()) == doc


@pytest.mark.parametrize(
    "case, match",
    [
        ("empty", "empty file"),
        ("nan", "finite"),
        ("nonmono", "strictly increasing"),
        ("sine", "does not decay"),
        ("alias", "aliasing risk"),
        ("notime", "first column must be time"),
    ],
)
def test_free_decay_bad_input(tmp_path, capsys, case, match):
    """Each unusable file exits with code 2 and a message naming the problem; the --out file
    is not created."""
    t = np.arange(0, 1.0, 1e-3)
    y = damped_free_decay(t, f_n=10.0, zeta=0.05)
    path = tmp_path / "bad.csv"
    if case == "empty":
        path.write_text("")
    elif case == "nan":
        _bare_csv(path, t, y)
        lines = path.read_text().splitlines()
        lines[5] = lines[5].split(",")[0] + ",nan"
        path.write_text("\n".join(lines) + "\n")
    elif case == "nonmono":
        t2 = t.copy()
        t2[10] = t2[9]
        _bare_csv(path, t2, y)
    elif case == "sine":
        _bare_csv(path, t, np.cos(2 * math.pi * 10 * t))
    elif case == "alias":
        tt = np.arange(0, 1.0, 0.01)
        _bare_csv(path, tt, damped_free_decay(tt, f_n=40.0, zeta=0.009))
    elif case == "notime":
        _bare_csv(path, t, y, header="x_m,y")
    out_path = tmp_path / "out.json"
    code, out, err = _run(capsys, "identify", "free-decay", str(path), "--json", "--out", str(out_path))
    assert code == 2
    assert match in err
    assert not out_path.exists()
    assert out == ""


def test_missing_sidecar_and_wrong_units(tmp_path, capsys):
    """Kinds other than free-decay need the sidecar (the message names the missing file);
    a displacement column in radians for a translational test is refused; a rotation kind
    refuses a mass."""
    t = np.arange(0, 1.0, 1e-3)
    bare = _bare_csv(tmp_path / "nosidecar.csv", t, np.sin(t), header="t_s,y_m")
    code, _, err = _run(capsys, "identify", "lateral-rigid", str(bare), "--mass-kg", "67.2")
    assert code == 2 and "missing sidecar" in err and "nosidecar.json" in err
    csv = _record(tmp_path, y_col="y_rad")
    code, _, err = _run(capsys, "identify", "translational-step-release", str(csv), "--mass-kg", "37.2")
    assert code == 2 and "'y' must be in a unit of 'm'" in err
    csv = _record(tmp_path, kind="rotational_step_release", y_col="theta_rad", f_col="moment_N_m")
    code, _, err = _run(capsys, "identify", "rotational-step-release", str(csv), "--mass-kg", "37.2")
    assert code == 2 and "give an inertia" in err


def test_kind_mismatch_and_missing_mass(tmp_path, capsys):
    csv = _record(tmp_path)
    code, _, err = _run(capsys, "identify", "slip-sweep", str(csv))
    assert code == 2 and "sidecar says kind" in err
    code, _, err = _run(capsys, "identify", "translational-step-release", str(csv))
    assert code == 2 and "oscillating mass" in err


def _write(tmp_path, name, kind, cols, rig=None):
    rec = Record.from_columns(kind, cols, condition={"load_N": 6000.0, "pressure_kPa": 193.0},
                              rig=rig or {}, source="tests",
                              descriptions={k: k for k in cols})
    return write_record(tmp_path / f"{name}.csv", rec)[0]


def test_soil_and_sweep_kinds_through_the_cli(tmp_path, capsys):
    """pressure-sinkage (plate size per row, two sizes), shear-box (long form grouped by
    sigma), slip-sweep (v, omega, fx with rig radius) and rolling-resistance records give
    their parameters, in SI, with the Bekker moduli separated."""
    kc, kphi, n = 102e3, 5301e3, 0.793
    z = np.tile(np.linspace(0.002, 0.05, 20), 2)
    b = np.repeat([0.05, 0.15], 20)
    p = (kc / b + kphi) * z**n
    csv = _write(tmp_path, "ps", "pressure_sinkage",
                 {"t_s": np.arange(z.size, dtype=float), "z_m": z, "p_Pa": p, "b_m": b})
    code, out, err = _run(capsys, "identify", "pressure-sinkage", str(csv), "--json")
    assert code == 0, err
    assert json.loads(out)["values"]["k_c"]["value"] == pytest.approx(kc, rel=1e-3)

    j = np.linspace(0, 0.1, 40)
    sig = np.repeat([50e3, 100e3, 150e3, 200e3], j.size)
    jj = np.tile(j, 4)
    tau = (4e3 + sig * math.tan(math.radians(30.5))) * (1 - np.exp(-jj / 0.02))
    csv = _write(tmp_path, "sb", "shear_box", {"t_s": np.arange(jj.size, dtype=float),
                                               "sigma_Pa": sig, "j_m": jj, "tau_Pa": tau})
    code, out, err = _run(capsys, "identify", "shear-box", str(csv), "--json")
    assert code == 0, err
    vals = json.loads(out)["values"]
    assert vals["phi"]["value"] == pytest.approx(math.radians(30.5), rel=0.01)
    assert vals["K"]["value"] == pytest.approx(0.02, rel=0.01)

    t = np.arange(0, 3.0, 1e-3)
    s = np.exp(-t / 0.4)
    omega = np.full(t.size, 20.0)
    c_k = 51.3e3
    fx = c_k * s * np.clip(1 - c_k * s / (3 * 5090) + (c_k * s / (3 * 5090)) ** 2 / 3, 0, None)
    fx = np.where(c_k * s / (3 * 5090) < 1, fx, 5090.0)
    csv = _write(tmp_path, "ss", "slip_sweep",
                 {"t_s": t, "v_m_per_s": 0.42 * omega * (1 - s), "omega_rad_per_s": omega,
                  "fx_N": fx}, rig={"radius_m": 0.42})
    code, out, err = _run(capsys, "identify", "slip-sweep", str(csv), "--json")
    assert code == 0, err
    assert json.loads(out)["values"]["k_k"]["value"] == pytest.approx(c_k, rel=0.01)

    fz = np.full(t.size, 6000.0)
    csv = _write(tmp_path, "rr", "rolling_resistance",
                 {"t_s": t, "fx_N": -0.238 * fz * (1 - np.exp(-t / 0.2)), "fz_N": fz})
    code, out, err = _run(capsys, "identify", "rolling-resistance", str(csv))
    assert code == 0, err
    assert "rrc = 0.23" in out


def _multipass_record(tmp_path, ratios, *, pass_col=None, name="mp"):
    """Three consecutive passes over the same soil, each a start-up transient (time constant
    0.2 s) to F_x = -rrc F_z with 1 % noise; continuous time, a ``pass_1`` column numbering
    the block of rows of each pass."""
    rng = np.random.default_rng(5)
    ts, fxs, fzs, ps = [], [], [], []
    for i, rrc in enumerate(ratios, start=1):
        t = np.arange(0, 3.0, 1e-3)
        fz = 6000 + 30 * rng.standard_normal(t.size)
        fx = -rrc * 6000 * (1 - np.exp(-t / 0.2)) + 0.01 * rrc * 6000 * rng.standard_normal(t.size)
        ts.append(t + 3.0 * (i - 1))
        fxs.append(fx)
        fzs.append(fz)
        ps.append(np.full(t.size, float(i)))
    cols = {"t_s": np.concatenate(ts), "fx_N": np.concatenate(fxs), "fz_N": np.concatenate(fzs),
            "pass_1": np.concatenate(ps) if pass_col is None else pass_col}
    return _write(tmp_path, name, "rolling_resistance_multipass", cols)


def test_rolling_resistance_multipass_kind(tmp_path, capsys):
    """``rigidring identify rolling-resistance-multipass``: three passes (rrc 0.238, 0.214,
    0.190, the decreasing trend of Table 6-18 on compacted soil) come back each within 1 %
    with a standard error (MSER-truncated mean over batch means, Eq. 6-55 per pass)."""
    ratios = (0.238, 0.214, 0.190)
    csv = _multipass_record(tmp_path, ratios)
    code, out, err = _run(capsys, "identify", "rolling-resistance-multipass", str(csv), "--json")
    assert code == 0, err
    vals = json.loads(out)["values"]
    assert sorted(vals) == ["rrc_pass1", "rrc_pass2", "rrc_pass3"]
    for i, rrc in enumerate(ratios, start=1):
        v = vals[f"rrc_pass{i}"]
        assert v["value"] == pytest.approx(rrc, rel=0.01)
        assert 0 < v["std"] < 0.01 * rrc
        assert v["unit"] == "1"


def test_rolling_resistance_multipass_bad_pass_column(tmp_path, capsys):
    """A pass column that is not whole numbers 1..N in contiguous blocks is refused, naming
    the column; a record without it names the column and unit it needs."""
    n = 3000
    bad = np.concatenate([np.full(n, 1.0), np.full(n, 3.0), np.full(n, 2.0)])
    csv = _multipass_record(tmp_path, (0.2, 0.2, 0.2), pass_col=bad)
    code, _, err = _run(capsys, "identify", "rolling-resistance-multipass", str(csv))
    assert code == 2 and "passes must come in order" in err, err
    t = np.arange(0, 3.0, 1e-3)
    csv = _write(tmp_path, "nopass", "rolling_resistance_multipass",
                 {"t_s": t, "fx_N": -0.2 * 6000 * np.ones(t.size), "fz_N": 6000 * np.ones(t.size)})
    code, _, err = _run(capsys, "identify", "rolling-resistance-multipass", str(csv))
    assert code == 2 and "needs column 'pass' in '1'" in err, err

"""Records -> procedures (identify.procedures.from_record) -> derivation chain, end to end.

A truth tire with known parameters (k_bz = 2.0 MN/m, k_vr = 0.65 MN/m on a 37.2 kg belt, so the
first vertical mode f = sqrt((k_bz + k_vr) / m_b) / 2 pi = 42.5 Hz; k_by = 0.9 MN/m on the same
belt, zeta_by = 0.05; slip stiffness 51.3 kN per unit slip on soil with 2a = 0.577 m and
v_tr = 6.31 m/s; cornering stiffness 37.655 kN/rad and aligning stiffness 1.02 kN m/rad) is
simulated as test records (closed-form responses plus seeded noise), written with
``rigidring.records.write_record``, and identified back. The chain applied to the *true*
procedure outputs is the truth the identified tables are compared with.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from identify import derive as D
from rigidring.cli import main
from rigidring.records import Record, write_record

from .conftest import damped_free_decay, step_release
from .test_slopes import _brush

MASSES = {"m_b": 37.2, "m_a": 30.0, "m_wheel": 67.2, "m_translational": 37.2,
          "I_by": 5.586, "I_bx": 5.586}
COND = {"load_N": 3000.0, "pressure_kPa": 193.0}
K_BZ, K_VR, M_B = 2.0e6, 6.5e5, 37.2
K_TOT = 1 / (1 / K_BZ + 1 / K_VR)
F_VERT = math.sqrt((K_BZ + K_VR) / M_B) / (2 * math.pi)
K_BY, ZETA_BY = 9e5, 0.05
K_K, A_HALF, V_TR, R_W = 51.3e3, 0.2885, 6.31, 0.42
K_F, K_M = 37.655e3, 1.02e3
DRUM = {"drum_speed_rad_per_s": 5.55, "drum_radius_m": 2.5, "wheel_radius_m": 0.42}


def _truth_inputs():
    return {"k_tot": K_TOT, "f": F_VERT, "zeta_vertical": 0.05, "k_by": K_BY,
            "zeta_by": ZETA_BY, "omega_n_by": math.sqrt(K_BY / M_B), "k_k_soil": K_K,
            "2a_soil": 2 * A_HALF, "v_tr": V_TR, "k_f_soil": K_F, "k_M_soil": K_M}


def _drum_cleat(rng):
    """Drum-cleat wheel-centre force: rotation lines of the drum (0.88 Hz) and wheel (5.26 Hz; its 4th
    harmonic stays clear of the mode),
    then the cleat excites the first vertical mode, simulated with damped frequency F_VERT."""
    t = np.arange(0, 3.0, 1e-3)
    w_drum = DRUM["drum_speed_rad_per_s"]
    f_wheel = w_drum * DRUM["drum_radius_m"] / (2 * math.pi * DRUM["wheel_radius_m"])
    y = 3000 + 400 * np.sin(w_drum * t) + 200 * np.sin(2 * math.pi * f_wheel * t)
    after = t >= 0.9
    z = 0.02
    f_n = F_VERT / math.sqrt(1 - z * z)  # so that the damped frequency is F_VERT
    wd = 2 * math.pi * F_VERT
    y[after] += 300 * damped_free_decay(t[after] - 0.9, f_n=f_n, zeta=z, y0=0.0, v0=wd)
    return Record.from_columns("drum_cleat", {"t_s": t, "force_N": y + rng.normal(0, 3, t.size)},
                               condition=COND, rig=DRUM, source="truth model")


def _slip_sweep(rng):
    """Spin-down towards zero slip: s = exp(-t / 0.4), v = r omega (1 - s) (Eq. 3-5), brush
    force with slope K_K at zero slip, 10 N noise."""
    t = np.arange(0, 3.0, 1e-3)
    s = np.exp(-t / 0.4)
    omega = np.full(t.size, 20.0)
    fx = _brush(s, K_K, 5090.0) + rng.normal(0, 10, t.size)
    return Record.from_columns(
        "slip_sweep", {"t_s": t, "v_m_per_s": R_W * omega * (1 - s), "omega_rad_per_s": omega,
                       "fx_N": fx},
        condition=COND, rig={"radius_m": R_W, "contact_half_length_m": A_HALF,
                             "tread_speed_m_per_s": V_TR}, source="truth model")


def _cornering(rng):
    """Steady F_y (brush, rig axes: negative) and M_z at the study's angles 0..12 deg."""
    alpha = np.deg2rad([0, 1, 2, 4, 6, 8, 10, 12])
    fy = -_brush(alpha, K_F, 40e3) + rng.normal(0, 5, alpha.size)
    mz = K_M * alpha * (1 - alpha / 0.6)
    return Record.from_columns("cornering_sweep", {"t_s": np.arange(alpha.size, dtype=float),
                                                   "alpha_rad": alpha, "fy_N": fy, "mz_N_m": mz},
                               condition=COND, source="truth model")


def _vertical(rng):
    z = np.linspace(0, 0.01, 200)
    return Record.from_columns("vertical_stiffness",
                               {"t_s": np.linspace(0, 2, z.size), "deflection_m": z,
                                "force_N": K_TOT * z + rng.normal(0, 20, z.size)},
                               condition=COND, source="truth model")


def _translational(rng):
    t = np.arange(0, 1.5, 5e-4)
    f, y = step_release(t, t_release=0.3, k=K_BY, m=M_B, zeta=ZETA_BY, force=3e4)
    y = y + 0.01 * (3e4 / K_BY) * rng.standard_normal(t.size)
    return Record.from_columns("translational_step_release", {"t_s": t, "force_N": f, "y_m": y},
                               condition=COND, source="truth model")


def _write_all(directory):
    rng = np.random.default_rng(11)
    for make in (_drum_cleat, _slip_sweep, _cornering, _vertical, _translational):
        rec = make(rng)
        write_record(directory / f"{rec.kind}.csv", rec)


@pytest.fixture(scope="module")
def records_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("records")
    _write_all(d)
    return d


def test_records_to_inputs_recovers_the_truth(records_dir):
    """Every procedure output recovered from its record: frequency within 0.5 %, stiffness and
    slopes at zero within 1 % (3 % for the one-sided 8-angle cornering sweep, whose curvature
    limits the slope at zero), zeta within 5 %; the slip-sweep rig passes 2a and v_tr on."""
    got = D.records_to_inputs(records_dir, MASSES)
    assert list(got) == [(3000.0, 193e3)]
    v = got[(3000.0, 193e3)]
    truth = _truth_inputs()
    assert v["f"] == pytest.approx(truth["f"], rel=5e-3)
    assert v["k_tot"] == pytest.approx(K_TOT, rel=0.01)
    assert v["k_by"] == pytest.approx(K_BY, rel=0.01)
    assert v["zeta_by"] == pytest.approx(ZETA_BY, rel=0.05)
    assert v["omega_n_by"] == pytest.approx(truth["omega_n_by"], rel=5e-3)
    assert v["k_k_soil"] == pytest.approx(K_K, rel=0.01)
    assert v["2a_soil"] == pytest.approx(2 * A_HALF, rel=1e-12)
    assert v["v_tr"] == pytest.approx(V_TR, rel=1e-12)
    assert v["k_f_soil"] == pytest.approx(K_F, rel=0.03)
    assert v["k_M_soil"] == pytest.approx(K_M, rel=0.03)


def test_records_to_inputs_uses_from_record_and_its_errors(tmp_path):
    """One mapping: a drum-cleat record without the drum speed in its rig fails with
    from_record's message, naming the file and the rig key it needs."""
    rng = np.random.default_rng(3)
    rec = _drum_cleat(rng)
    bad = Record.from_columns("drum_cleat", {"t_s": rec.t, "force_N": rec.columns["force"]},
                              condition=COND, source="truth model")
    write_record(tmp_path / "drum.csv", bad)
    with pytest.raises(ValueError, match=r"drum\.csv.*drum_speed_rad_per_s"):
        D.records_to_inputs(tmp_path, MASSES)


def test_cli_derive_records_end_to_end(records_dir, tmp_path, capsys):
    """``rigidring derive --records DIR --out TABLE.csv`` on the simulated directory: exit 0,
    one row, and every derived parameter within a stated tolerance of the chain applied to the
    true procedure outputs: 5 % for damping columns (c_*, zeta_*: the free-decay damping
    tolerance), 1 % for all others (stiffness and slope tolerance; k_bz, k_vr follow from k_tot
    and f through the series/frequency pair, which amplifies a frequency error about 2.5-fold,
    so this also bounds f to 0.4 %). Measured on this seed: all within 0.5 %."""
    out = tmp_path / "table.csv"
    rc = main(["derive", "--records", str(records_dir), "--out", str(out), "--study-masses",
               "--zeta-vertical", "0.05", "--json"])
    assert rc == 0, capsys.readouterr().err
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    row = rows[0]
    from identify.audit import study_masses

    masses = study_masses()
    ip, oop = D.derive_tables({(3000.0, 193e3): _truth_inputs()}, masses, variant="printed")
    truth = {**ip[0], **oop[0]}
    compared = 0
    for col, val in row.items():
        if col in ("load_N", "pressure_Pa") or val in ("", "nan"):
            continue
        want = truth.get(col)
        if not isinstance(want, float) or not math.isfinite(want):
            continue
        tol = 0.05 if col.startswith(("c_", "zeta_")) else 0.01
        assert float(val) == pytest.approx(want, rel=tol, abs=1e-12), col
        compared += 1
    assert compared >= 20, sorted(row)
    for needed in ("k_bz_N_per_m", "k_vr_N_per_m", "c_bz_N_s_per_m", "k_by_N_per_m",
                   "c_by_N_s_per_m"):
        assert row.get(needed) not in (None, "", "nan"), needed

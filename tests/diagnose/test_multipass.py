"""Multi-pass rolling resistance: rigid wheel on a Bekker soil with and without memory.

Theory. For a rigid wheel of diameter D and width b on p = k z^n, with z(x) = z0 - x^2/D on
the front arc, W = b k sqrt(D) z0^(n+1/2) B(n+1, 1/2) / 2 exactly (Beta function) and the
compaction resistance is R = b k z0^(n+1) / (n+1) (Bekker). With memory (Wong's
unloading-reloading line) the second pass enters a rut already compacted: it sinks less
deeply into fresh soil and the RRC falls from pass to pass, while the rut deepens by ever
smaller steps.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.special import beta as beta_fn

from identify.diagnose.multipass import (SoilState, calibrate, predict_multipass,
                                         read_multipass, simulate_passes, wheel_pass)
from rigidring.cli import main
from rigidring.reference import data_path

D, B = 0.84, 0.22


@pytest.mark.parametrize("n", [0.5, 0.8, 1.1])
def test_first_pass_matches_closed_form(n):
    """Fresh soil: sinkage from the exact Beta-function load integral, RRC = R/W, 1e-6."""
    k, w = 4e5, 3000.0
    rrc, state, info = wheel_pass(w, D, B, k, n, 1e7, SoilState())
    z0 = (2 * w / (B * k * math.sqrt(D) * beta_fn(n + 1, 0.5))) ** (1 / (n + 0.5))
    assert info["wheel_depth_m"] == pytest.approx(z0, rel=1e-6)
    assert rrc == pytest.approx(B * k * z0 ** (n + 1) / (n + 1) / w, rel=1e-6)
    z_m = info["wheel_depth_m"]
    assert state.z_max_m == z_m
    assert state.z_rut_m == pytest.approx(z_m - k * z_m ** n / 1e7, rel=1e-12)


def test_memory_lowers_rrc_and_rut_deepens_by_smaller_steps():
    """With memory: RRC strictly falls pass by pass; rut depth increments shrink. Without
    memory every pass equals the first."""
    kw = dict(diameter_m=D, width_m=B, k=4e5, n=0.5, k_u=5e6)
    rrc, infos = simulate_passes(3000.0, 4, **kw)
    assert np.all(np.diff(rrc) < 0)
    depth = [i["wheel_depth_m"] for i in infos]
    steps = np.diff(depth)
    assert np.all(steps > 0) and np.all(np.diff(steps) < 0)
    flat, _ = simulate_passes(3000.0, 4, memory=False, **kw)
    assert np.allclose(flat, flat[0], rtol=1e-12)


def _holm_truth(seed):
    """Synthetic measurements with known memory, from a different law than the model's:
    RRC_i(W) = a (W / 3 kN)^m i^(-gamma) (an empirical multi-pass decay, Holm 1969), plus
    noise of 0.003-0.008."""
    rng = np.random.default_rng([3, seed])
    a, m, g = rng.uniform(0.14, 0.22), rng.uniform(0.1, 0.5), rng.uniform(0.15, 0.45)
    loads = np.array([2000.0, 3000.0, 4000.0])
    sd = rng.uniform(0.003, 0.008)
    truth = {i: a * (loads / 3000.0) ** m * i ** (-g) for i in (1, 2, 3)}
    meas = {i: truth[i] + rng.normal(0, sd, 3) for i in (1, 2)}
    rows = {"load_N": np.tile(loads, 2), "pressure_kPa": np.full(6, 193.0),
            "pass": np.repeat([1.0, 2.0], 3), "rrc_measured": np.concatenate([meas[1], meas[2]])}
    return rows, truth[3]


def test_extended_predicts_held_out_third_pass_of_synthetic_truth():
    """Calibrated on passes 1-2 of 8 seeded truths with known memory, the extended model's
    pass-3 mean absolute error is below the no-memory baseline's in at least 7 of 8 cases."""
    wins = 0
    for seed in range(8):
        rows, p3 = _holm_truth(seed)
        out = predict_multipass(rows, 3)
        eb = np.mean([abs(p["rrc_baseline"] - t) for p, t in zip(out["predictions"], p3)])
        ee = np.mean([abs(p["rrc_extended"] - t) for p, t in zip(out["predictions"], p3)])
        wins += ee < eb
    assert wins >= 7


def test_reference_data_held_out_second_pass_and_third_pass_prediction():
    """Study's measured data. Leave one load's pass 2 out (calibrate on the other five
    points): the memory model predicts it with a smaller mean absolute error than the
    no-memory baseline. Pass 3 (held out by the study) is predicted below the baseline at
    every load, in the physical range 0.05-0.25."""
    rows = read_multipass(data_path("multipass_rrc_measured.csv"))
    errs = {False: [], True: []}
    for w in (2000.0, 3000.0, 4000.0):
        out = (rows["load_N"] == w) & (rows["pass"] == 2)
        sub = {k: v[~out] for k, v in rows.items()}
        for memory in (False, True):
            m = calibrate(sub, memory=memory)
            sim, _ = simulate_passes(w, 2, diameter_m=m["diameter_m"], width_m=m["width_m"],
                                     k=m["k_N_per_m_n_plus_2"], n=m["n_1"],
                                     k_u=m.get("k_u_N_per_m3", 1e30), memory=memory)
            errs[memory].append(abs(sim[1] - rows["rrc_measured"][out][0]))
    assert np.mean(errs[True]) < np.mean(errs[False])
    pred = predict_multipass(rows, 3)["predictions"]
    assert len(pred) == 3
    for p in pred:
        assert 0.05 < p["rrc_extended"] < p["rrc_baseline"] < 0.25


def test_cli_json_and_bad_input(tmp_path, capsys):
    csv = data_path("multipass_rrc_measured.csv")
    assert main(["predict", "multipass", "--measured", str(csv), "--pass", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"predictions", "model"}
    assert {"load_N", "pressure_kPa", "pass", "rrc_baseline", "rrc_extended"} <= set(
        out["predictions"][0])
    bad = tmp_path / "bad.csv"
    bad.write_text("load_N,pressure_kPa,pass,rrc\n2000,193,1,0.18\n")
    assert main(["predict", "multipass", "--measured", str(bad), "--pass", "3"]) == 2
    assert "rrc_measured" in capsys.readouterr().err
    one = tmp_path / "one.csv"
    one.write_text("load_N,pressure_kPa,pass,rrc_measured\n2000,193,1,0.18\n3000,193,1,0.2\n")
    assert main(["predict", "multipass", "--measured", str(one), "--pass", "2"]) == 2
    assert "two measured passes" in capsys.readouterr().err

"""Load-deflection diagnosis: a curved spring or a hysteresis loop hidden in a seeded tire
load-deflection record must be named, and the extended model must cut the held-out error.

Theory. The baseline k_tot is the least-squares slope through the origin. A power-law spring
F = k d_m (d/d_m)^n (n != 1) leaves a systematic curvature the line cannot follow; an Iwan
friction model (spring-slider elements in parallel with the spring) makes the loading branch
lie above the unloading branch, which no single-valued spring F(d) can express. The truth
shapes (tests/diagnose/truth.py) differ from the library's candidate shapes (quadratic or
power-law spring, Dahl friction), so the recovery is not a fit of a model to itself.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from identify.diagnose.load_deflection import diagnose_load_deflection
from rigidring.cli import main

from .truth import LOAD_DEFLECTION_EFFECTS, load_deflection_case

KEYS = {"effect", "baseline", "extended", "gain", "noise_rms", "evidence_strength", "evidence"}


@pytest.mark.parametrize("effect", LOAD_DEFLECTION_EFFECTS)
def test_hidden_effect_is_named_50_cases(effect):
    """50 seeded cases per effect: >= 90 % right (none on >= 90 % of linear springs); every
    found non-linear case gains >= 1.5x on the held-out points, with a median >= 3x."""
    gains, right = [], 0
    for seed in range(50):
        d, f, truth = load_deflection_case(effect, seed)
        r = diagnose_load_deflection(d, f)
        assert set(r) == KEYS
        if r["effect"] == effect:
            right += 1
            gains.append(r["gain"])
    assert right >= 45
    if effect != "none":
        assert min(gains) >= 1.5
        assert np.median(gains) >= 3.0


def test_linear_spring_recovers_k_and_noise():
    """On a linear spring the baseline slope is the true k within 1 % and the reported noise
    is the true noise within 25 %."""
    d, f, truth = load_deflection_case("none", 7)
    r = diagnose_load_deflection(d, f)
    assert r["baseline"]["k_tot_N_per_m"] == pytest.approx(truth["k"], rel=0.01)
    assert r["noise_rms"] == pytest.approx(truth["noise_rms"], rel=0.25)


def test_hysteresis_loop_energy_and_words():
    """The fitted friction force is the Iwan slip force within 30 % and the evidence says
    which branch lies above."""
    d, f, truth = load_deflection_case("hysteresis", 3)
    r = diagnose_load_deflection(d, f)
    assert r["effect"] == "hysteresis"
    assert r["extended"]["params"]["friction_force_N"] == pytest.approx(
        truth["friction_force"], rel=0.3)
    assert r["extended"]["params"]["loop_energy_J"] > 0
    assert "loading branch lies above the unloading branch" in r["evidence"]


def test_cli_and_bad_input(tmp_path, capsys):
    d, f, _ = load_deflection_case("progressive_stiffening", 2)
    path = tmp_path / "ld.csv"
    path.write_text("deflection_m,force_N\n" + "".join(f"{a!r},{b!r}\n" for a, b in
                                                         zip(d.tolist(), f.tolist())))
    assert main(["diagnose", "load-deflection", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["effect"] == "progressive_stiffening"
    bad = tmp_path / "bad.csv"
    bad.write_text("deflection_mm,force_N\n1,2\n")
    assert main(["diagnose", "load-deflection", str(bad), "--json"]) == 2
    assert "deflection_m" in capsys.readouterr().err
    flat = tmp_path / "flat.csv"
    flat.write_text("deflection_m,force_N\n" + "".join(f"{i * 1e-3},5.0\n" for i in range(20)))
    assert main(["diagnose", "load-deflection", str(flat)]) == 2
    assert "constant force" in capsys.readouterr().err

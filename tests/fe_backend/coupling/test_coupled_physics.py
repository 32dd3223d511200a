"""Slow physics figures of the coupled tests on clayey loam (the tiny tire, tire step mass
scaled to 20 us; beds ``coarse`` and ``stress``; the soil card is helper C's shipped
calibrated card when present, see :func:`fe_backend.coupling.soil_card`): run with
``pytest -m slow``."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "coupled_soil_tests.py"


def _example():
    spec = importlib.util.spec_from_file_location("coupled_soil_tests", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_soil_stiffens_with_load():
    """Sinkage under 3, 6, 9 kN (Sharifi 2020, Sec. 6.2.5): the sinkage grows with the load,
    and the secant soil stiffness k_soil = load / sinkage grows with it too (the soil
    compacts and the contact widens; the study's Table 6-5 has 40, 66, 95 kN/m at 193 kPa);
    the total stiffness on soil load / rim travel is below k_soil (tire and soil in
    series)."""
    res = _example().result("sinkage")
    print("soil vertical stiffness:", res)
    k = [res["k_soil_N_per_m"][key] for key in ("3000", "6000", "9000")]
    sink = [res["at_load"][key]["sinkage_m"] for key in ("3000", "6000", "9000")]
    assert np.all(np.diff(sink) > 0), res
    assert np.all(np.diff(k) > 0), res
    for key in ("3000", "6000", "9000"):
        assert res["k_tot_soil_N_per_m"][key] < res["k_soil_N_per_m"][key], res


@pytest.fixture(scope="module")
def multipass():
    res = _example().result("rolling", passes=3)
    print("multipass:", res)
    return res


@pytest.mark.slow
def test_multipass_rut_deepens(multipass):
    """Three towed passes at 2 kN, 1 m/s over the same soil: the rut after the third pass is
    deeper than after the first (the soil keeps its state between passes and plastic strain
    accumulates). Measured with helper C's card 41.7, 45.8, 52.5 mm; with the study's card
    12.6, 17.9, 15.3 mm (not monotonic pass by pass on a 40 mm lattice)."""
    ruts = multipass["rut_depth_per_pass_m"]
    assert ruts[0] > 0 and ruts[2] > ruts[0], multipass


@pytest.mark.slow
def test_multipass_rolling_resistance_falls(multipass):
    """The rolling resistance of the third pass is below that of the first: the track is
    compacted and stronger (measured 0.181 then 0.170 at 2 kN, multipass_rrc_measured.csv).
    With helper C's cap card: 0.160, 0.075, 0.068, ruts 41.7, 45.8, 52.5 mm (the study's
    card without a cap gave 0.033, 0.034, 0.042: no compaction hardening)."""
    rrc = multipass["rrc_per_pass_1"]
    assert rrc[2] < rrc[0], multipass


@pytest.mark.slow
def test_stress_at_depth():
    """Peak tire-induced vertical stress under the 2 kN, 1 m/s tire on clayey loam decreases
    with depth from 100 to 400 mm (the load spreads over a growing area, as in Boussinesq's
    solution sigma_z ~ 3 P / (2 pi z^2) for a point load). Measured with helper C's card:
    51.6, 18.6, 11.1, 7.4 kPa (with the study's card 64.5, 18.7, 9.9, 6.3; the study's SPH:
    24.0, 16.5, 7.2, 3.0 kPa)."""
    res = _example().result("stress")
    print("stress at depth:", res)
    peaks = [res["peak_stress_increment_Pa"][d] for d in ("0.1", "0.2", "0.3", "0.4")]
    assert np.all(np.diff(peaks) < 0), res


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="helper C's shipped clayey-loam card (cap model; its "
                   "plate sinkage is calibrated, its shear-box friction angle is not: 11.3 deg "
                   "for 30.5) on the 24-facet tiny tire gives 18.6 kPa at 200 mm, +12.3 % over "
                   "the measured 16.6 kPa (the study's card: 18.7 kPa); re-check with a fully "
                   "calibrated card and a finer tire, then drop this xfail")
def test_stress_at_200mm_matches_measurement():
    """Peak tire-induced vertical stress at 200 mm under the 2 kN, 1 m/s, 193 kPa tire on
    clayey loam within 10 % of the soil-bin measurement, 16.592 kPa
    (soil_stress_at_depth.csv)."""
    res = _example().result("stress")
    print("stress at depth:", res)
    assert res["peak_stress_increment_Pa"]["0.2"] == pytest.approx(16592.0, rel=0.10)


@pytest.mark.slow
def test_stress_at_200mm_under_the_lugged_tire_matches_measurement(tmp_path):
    """The validation's stress case on 'coarse' (the lugged 48 x 12 tire, 2 kN, 1 m/s,
    193 kPa, the calibrated clayey-loam card, the 1.4 x 0.6 x 0.6 m bed of 40 mm particles):
    the peak tire-induced vertical stress at 200 mm within 10 % of the soil-bin measurement
    16.592 kPa (measured 17.16 kPa, +3.4 %; 21.64 kPa under the 24 x 8 tire without lugs),
    falling with depth over 100-400 mm (54.0, 17.2, 10.8, 6.4 kPa)."""
    from fe_backend.validation import PRESETS, _compute

    res = _compute("soil_stress_200mm", "extended", PRESETS["coarse"].resolved(), tmp_path)
    peaks = res["details"]["peak_stress_increment_Pa"]
    print("stress at depth, lugged tire:", peaks)
    assert res["value"] == pytest.approx(16592.0, rel=0.10)
    assert np.all(np.diff([peaks[d] for d in ("0.1", "0.2", "0.3", "0.4")]) < 0)


@pytest.mark.slow
def test_rolling_on_a_stiff_elastic_bed():
    """Rigid-ground limit: on a stiff elastic bed (K 60 MPa, G 40 MPa, no plasticity) the
    towed tire at 2 kN leaves no rut (< 0.5 mm) and its rolling resistance is small,
    rrc < 0.06 (measured 0.038, of which 0.033 is the coupling's own dissipation: penalty
    damping and slip of the 24-facet tire over 40 mm particles); the soil-made part of the
    rrc on clayey loam is what exceeds this floor."""
    import math

    from fe_backend.coupling import BedSpec, RollingResistanceRig, SoilBed
    from fe_backend.soil import SoilCard

    mod = _example()
    card = SoilCard(1440.0, 60e6, 40e6, 1e6, math.radians(30), 0.0, name="stiff")
    bed = SoilBed.build(card, BedSpec(0.9, 0.36, 0.12, 0.04, settle_s=0.02,
                                      settings={"plastic": False}))
    out = RollingResistanceRig(passes=1, load_N=2000.0, distance_m=0.35, steady_after_m=0.15,
                               x_start_m=0.25, target_dt_s=2e-5, inflation_s=0.01,
                               settle_s=0.005).run(mod.tire("tiny"), bed)
    print("stiff bed:", out["rrc"], out["rut_depth_m"])
    assert out["rut_depth_m"][0] < 5e-4
    assert 0.0 < out["rrc"][0] < 0.06

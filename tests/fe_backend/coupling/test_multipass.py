"""FE-SPH multi-pass rolling resistance (fe_backend.coupling.multipass): the case result's
errors against the measured passes, bad settings, and (slow) the physics of three passes on
one compacting clayey-loam bed."""

import math

import numpy as np
import pytest

from fe_backend.coupling.multipass import (STUDY_PASS2_MAE, MultipassSettings,
                                           measured_multipass, multipass_result,
                                           run_multipass)
from rigidring.params import ParameterError


def _sim(rrc_by_load):
    return {"per_load": [{"load_N": w, "rrc_per_pass_1": list(r),
                          "rut_depth_per_pass_m": [0.01, 0.012, 0.013],
                          "energy_balance_error_1": 1e-6} for w, r in rrc_by_load.items()],
            "settings": MultipassSettings().as_dict(), "card": {}, "wall_s": 1.0}


def test_measured_file_has_passes_1_and_2_at_three_loads():
    """The measurement file holds passes 1-2 at 2, 3, 4 kN and 193 kPa (pass 3 held out)."""
    rows = measured_multipass()
    assert sorted({r["load_N"] for r in rows}) == [2000.0, 3000.0, 4000.0]
    assert sorted({r["pass"] for r in rows}) == [1, 2]
    assert all(math.isclose(r["pressure_Pa"], 193e3) for r in rows)


def test_result_errors_are_mean_absolute_errors_over_the_measured_points():
    """Given simulated rrc equal to the measured ones plus a known offset per point, the case
    value is the mean simulated pass-2 rrc, the pass-2 MAE is the mean of the pass-2 offsets'
    magnitudes (the study's figure for its FE-SPH, 0.031, is the same statistic), and pass 3
    is reported as a prediction only."""
    meas = {(r["load_N"], r["pass"]): r["rrc"] for r in measured_multipass()}
    off = {1: 0.01, 2: -0.03}
    sim = _sim({w: [meas[(w, 1)] + off[1], meas[(w, 2)] + off[2], 0.1]
                for w in (2000.0, 3000.0, 4000.0)})
    res = multipass_result(sim)
    d = res["details"]
    pass2 = [meas[(w, 2)] + off[2] for w in (2000.0, 3000.0, 4000.0)]
    assert res["value"] == pytest.approx(np.mean(pass2), rel=1e-12)
    assert d["mae_pass2"] == pytest.approx(0.03, rel=1e-9)
    assert d["mae_pass1"] == pytest.approx(0.01, rel=1e-9)
    assert d["mae_passes_1_2"] == pytest.approx(0.02, rel=1e-9)
    assert d["mae_reference_study_fe_sph_pass2"] == STUDY_PASS2_MAE
    assert [p["rrc_simulated"] for p in d["pass3_predicted"]] == [0.1, 0.1, 0.1]
    assert len(d["per_point"]) == 6


def test_result_without_measured_loads_is_null_with_reason():
    """A simulation at loads that were not measured gives no value, and says why."""
    res = multipass_result(_sim({5000.0: [0.2, 0.15, 0.14]}))
    assert res["value"] is None and "measured" in res["reason"]


@pytest.mark.parametrize("field,value", [("passes", 1), ("passes", 2.5), ("loads_N", ()),
                                         ("loads_N", (-1.0,)), ("speed_m_per_s", 0.0)])
def test_bad_settings_are_refused_naming_the_field(field, value):
    with pytest.raises(ParameterError, match=field):
        MultipassSettings(**{field: value})


def test_bad_bed_is_refused():
    with pytest.raises(ParameterError, match="bed"):
        MultipassSettings(bed={"length_m": 1.0}).bed_spec()


# ---- slow: the physics --------------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny_multipass(tiny_tire, tmp_path_factory):
    from fe_backend.coupling import soil_card

    card, _ = soil_card("clayey_loam")
    st = MultipassSettings(loads_N=(2000.0,))
    return run_multipass(tiny_tire, card, st, cache_dir=str(tmp_path_factory.mktemp("beds")))


@pytest.mark.slow
def test_compacting_soil_rut_deepens_and_resistance_falls(tiny_multipass):
    """Three towed passes at 2 kN, 193 kPa, 1 m/s over one clayey-loam bed (the calibrated
    card, with its compaction cap): the soil keeps its state, so plastic settlement
    accumulates (the rut after pass 2 is deeper than after pass 1) while the compacted,
    stronger track lets the tire sink less into new soil, so the motion resistance falls from
    pass 1 to pass 2 (Holm 1969; measured 0.181 -> 0.170 at 2 kN). The energy balance of the
    coupled run closes within 1 % of the work done."""
    e = tiny_multipass["per_load"][0]
    print("multipass 2 kN:", e["rrc_per_pass_1"], e["rut_depth_per_pass_m"],
          e["sinkage_steady_per_pass_m"], f"{e['wall_s']:.0f} s")
    rrc, rut = e["rrc_per_pass_1"], e["rut_depth_per_pass_m"]
    assert rut[1] > rut[0] > 0.0
    assert rrc[1] < rrc[0]
    assert e["energy_balance_error_1"] < 0.01


@pytest.mark.slow
def test_multipass_is_bit_identical_when_repeated(tiny_tire, tmp_path):
    """The same settings on the same (deterministic, unjittered) bed give bit-identical
    coefficients and ruts on one thread (small bed, two short passes)."""
    from fe_backend.coupling import soil_card

    card, _ = soil_card("clayey_loam")
    st = MultipassSettings(loads_N=(800.0,), passes=2, distance_m=0.12, steady_after_m=0.05,
                           x_start_m=0.3, inflation_s=0.006, settle_s=0.003,
                           bed={"length_m": 0.7, "width_m": 0.32, "depth_m": 0.12,
                                "spacing_m": 0.04, "settle_s": 0.03})
    a = run_multipass(tiny_tire, card, st, cache_dir=str(tmp_path))
    b = run_multipass(tiny_tire, card, st, cache_dir=str(tmp_path))
    for ea, eb in zip(a["per_load"], b["per_load"]):
        assert ea["rrc_per_pass_1"] == eb["rrc_per_pass_1"]
        assert ea["rut_depth_per_pass_m"] == eb["rut_depth_per_pass_m"]

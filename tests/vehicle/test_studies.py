"""Full-vehicle studies: steady cornering, drawbar on soil, multi-pass memory, cleat."""

import math

import numpy as np
import pytest

from vehicle.build import TractorParams
from vehicle.studies.cleat import cleat_study
from vehicle.studies.cornering import cornering_study, fit_circle
from vehicle.studies.drawbar import drawbar_study
from vehicle.studies.multipass import multipass_study


def test_fit_circle_recovers_radius():
    """Kasa's least-squares fit is exact for points on a circle."""
    t = np.linspace(0.0, 1.0, 50)
    xc, yc, R = fit_circle(3.0 + 20.0 * np.cos(t), -1.0 + 20.0 * np.sin(t))
    assert (xc, yc, R) == pytest.approx((3.0, -1.0, 20.0), abs=1e-9)


@pytest.fixture(scope="module")
def corner():
    return cornering_study(lateral_accelerations_m_s2=(0.5, 1.0), settle_s=7.0, window_s=2.0)


def test_steady_cornering_lateral_acceleration_is_v2_over_R(corner):
    """Steady circular motion: the centripetal acceleration of the centre of mass, measured
    from its sampled velocity, equals v^2/R with R from a circle fit of its track, within 2 %;
    the path radius is the commanded 20 m within 1 %; Newton: the tire lateral forces over the
    mass give the same acceleration within 3 % (the steer angle and longitudinal forces make
    the rest)."""
    for a, v2r, R, an in zip(corner["lateral_acceleration_m_s2"], corner["v2_over_R_m_s2"],
                             corner["radius_fit_m"], corner["newton_lateral_acceleration_m_s2"]):
        assert a == pytest.approx(v2r, rel=0.02)
        assert R == pytest.approx(20.0, rel=0.01)
        assert an == pytest.approx(a, rel=0.03)


def test_slip_angles_match_single_track_model(corner):
    """At low lateral acceleration (0.5 and 1 m/s^2) each axle's mean slip angle equals the
    single-track prediction alpha = F_y,axle / C_axle, F_y,f = m a_y l_r / L, F_y,r =
    m a_y l_f / L, C_axle = 2 k_f(static load), within 10 % (the aligning moments shift about 5 %
    of the lateral force to the front axle, which the single-track model ignores); the slip
    angles grow in proportion to a_y (linear range) within 5 %."""
    for key in ("front", "rear"):
        sim_ = np.array(corner[f"slip_angle_{key}_deg"])
        bic = np.array(corner[f"bicycle_slip_angle_{key}_deg"])
        assert np.all(sim_ > 0)
        np.testing.assert_allclose(sim_, bic, rtol=0.10)
        ratio = sim_[1] / sim_[0]
        acc = corner["lateral_acceleration_m_s2"]
        assert ratio == pytest.approx(acc[1] / acc[0], rel=0.05)
    # the steer angle is the Ackermann angle L/R plus the slip-angle difference (single track)
    d = np.radians(corner["steer_angle_deg"])
    af = np.radians(corner["slip_angle_front_deg"])
    ar = np.radians(corner["slip_angle_rear_deg"])
    np.testing.assert_allclose(d, 2.0 / 20.0 + af - ar, atol=math.radians(0.15))


@pytest.fixture(scope="module")
def drawbar():
    return drawbar_study(slips=(0.05, 0.2, 0.5), settle_s=5.0, window_s=2.0)


def test_drawbar_pull_rises_with_slip_and_saturates(drawbar):
    """On clayey loam the pull rises with slip and saturates: the gain per unit slip from 0.2 to
    0.5 is less than half of that from 0.05 to 0.2. The gross traction approaches the
    Mohr-Coulomb limit sum(A c + W tan phi) (Janosi-Hanamoto: 1 - K/(i l)(1 - exp(-i l/K)) is
    0.8-0.9 at i = 0.5 here) and never exceeds it; pull = traction - compaction resistance
    within 2 % of the weight (the hitch force balances the horizontal tire forces)."""
    s = np.array(drawbar["slip"])
    dp = np.array(drawbar["drawbar_pull_N"])
    np.testing.assert_allclose(s, drawbar["target_slip"], atol=0.01)
    assert np.all(np.diff(dp) > 0)
    g1 = (dp[1] - dp[0]) / (s[1] - s[0])
    g2 = (dp[2] - dp[1]) / (s[2] - s[1])
    assert g2 < 0.5 * g1
    gross = np.array(drawbar["gross_traction_N"])
    mc = np.array(drawbar["mohr_coulomb_limit_N"])
    assert np.all(gross <= mc)
    assert 0.75 * mc[-1] < gross[-1]
    assert np.all(np.diff(gross / mc) > 0)
    weight = 2408.2 * 9.81
    np.testing.assert_allclose(dp, gross - np.array(drawbar["motion_resistance_N"]),
                               atol=0.02 * weight)


def test_drawbar_power_balance(drawbar):
    """Steady state: engine power = drawbar power + slip loss + rolling-resistance loss
    (sum T omega = F_db v + sum F_x (omega R_e - v_x) + sum (H v_x - M_rr omega)) within 2 %;
    tractive efficiency is below 1 - slip (the slip loss alone takes the fraction i)."""
    assert drawbar["power_balance_error"] < 0.02
    eta = np.array(drawbar["tractive_efficiency"])
    assert np.all(eta < 1.0 - np.array(drawbar["slip"]))
    assert eta[1] > 0.0


def test_multipass_memory_on_and_off():
    """With the soil memory on, the second pass runs in compacted ruts: the front wheels add
    less sinkage to the rut than in the first pass and both axles roll with less resistance
    (Bekker compaction work b int p dz is smaller from the rut's depth). With the memory off the
    second pass is exactly the first (same initial state, virgin soil, deterministic)."""
    on = multipass_study(passes=2, memory=True, section_m=(3.0, 5.0))
    assert on["rut_added_front_m"][1] < on["rut_added_front_m"][0]
    assert on["rrc_front"][1] < on["rrc_front"][0]
    assert on["rrc_rear"][1] < on["rrc_rear"][0]
    assert on["rut_depth_m"][1] > on["rut_depth_m"][0]
    off = multipass_study(passes=2, memory=False, section_m=(3.0, 5.0))
    for key in ("rut_added_front_m", "sinkage_front_m", "sinkage_rear_m", "rrc_front",
                "rrc_rear", "rut_depth_m"):
        assert off[key][1] == off[key][0], key
    assert off["rrc_front"][0] == on["rrc_front"][0]


def test_cleat_spindle_forces():
    """Before the cleat the vertical spindle force is the contact load minus the belt weight
    (belt statics, within 1 %); over a 30 mm cleat at 1 m/s the contact load rises above the
    static value but by less than k_vr h (the residual spring cannot be compressed by more than
    the cleat height while the belt stays above it), and the cleat pushes the spindle back."""
    r = cleat_study(duration_s=3.0)
    p = TractorParams()
    front = p.tire_sets()[0]
    m_b = front.params[0].in_plane.m_b
    static = r["static_Fz_contact_fl_N"]
    assert r["static_Fz_spindle_fl_N"] == pytest.approx(static - m_b * 9.81, rel=0.01)
    k_vr = front.at(static).in_plane.k_vr
    assert static < r["peak_Fz_contact_fl_N"] < static + k_vr * 0.03
    assert min(r["Fx_spindle_fl_N"]) < -0.1 * static


@pytest.mark.slow
def test_full_cornering_study_up_to_2_m_s2():
    """The default study (0.5 to 2 m/s^2 on R = 20 m): a_y = v^2/R within 2 % at every point,
    the steer angle grows with a_y (understeer gradient > 0 with this tire set, whose aligning
    moments load the front axle), slip angles within 10 % of the single-track model up to
    1 m/s^2."""
    r = cornering_study()
    np.testing.assert_allclose(r["lateral_acceleration_m_s2"], r["v2_over_R_m_s2"], rtol=0.02)
    assert np.all(np.diff(r["steer_angle_deg"]) > 0)
    assert r["understeer_gradient_deg_per_g"] > 0
    for key in ("front", "rear"):
        np.testing.assert_allclose(r[f"slip_angle_{key}_deg"][:2],
                                   r[f"bicycle_slip_angle_{key}_deg"][:2], rtol=0.10)


@pytest.mark.slow
def test_full_drawbar_study_lete_sand_2wd():
    """Default slips on LETE sand with 2WD at 103 kPa: pull rises with slip, gross traction
    stays below the Mohr-Coulomb limit, power balance within 2 %."""
    r = drawbar_study(TractorParams(drive="2WD", pressure_Pa=103e3), soil="lete_sand")
    assert np.all(np.diff(r["drawbar_pull_N"]) > 0)
    assert np.all(np.array(r["gross_traction_N"]) <= np.array(r["mohr_coulomb_limit_N"]))
    assert r["power_balance_error"] < 0.02


def test_rear_wheels_run_in_front_ruts():
    """Equal tracks: the rear tires meet soil the front tires pressed, so their compaction
    resistance (Bekker work from the rut depth on) is lower than with a 0.4 m wider rear track,
    where they roll on virgin soil; the front axle, on virgin soil in both cases, is unchanged
    within 2 %."""
    same = multipass_study(TractorParams(track_rear_m=1.40), passes=1, section_m=(3.0, 5.0))
    wide = multipass_study(TractorParams(track_rear_m=1.80), passes=1, section_m=(3.0, 5.0))
    assert same["rrc_rear"][0] < 0.95 * wide["rrc_rear"][0]
    assert same["rrc_front"][0] == pytest.approx(wide["rrc_front"][0], rel=0.02)

"""Rigid-ring model API: equations as a pure function, steady states, road input, records."""

import json
import math

import numpy as np
import pytest

from rigidring import road
from rigidring._integrate import P_OMEPS
from rigidring.model import (INPUTS, OUTPUTS, STATES, ModelError, RigidRingModel, pack,
                             params_from_symbols, rhs)
from rigidring.params import ParameterError

# HLFS 220/70B16 at 6 kN, 193 kPa on clayey loam (Sharifi 2020, ch. 6), SI.
HLFS = dict(m_a=30.0, m_b=37.2, I_ay=1.236, I_by=5.586, k_bx=11.7766e6, k_bz=11.7766e6,
            c_bx=1589.2, c_bz=1589.2, k_btheta=758130.0, c_btheta=17.0, k_vr=437800.0,
            c_vr=542.4, k_cx=91900.0, k_k=24300.0, R=0.42, R_e=0.329, a=0.2645, rrc=0.238,
            I_ax=0.739, I_bx=5.586, k_by=1.25e6, c_by=1437.0, k_bgamma=206557.0,
            c_bgamma=148.0, k_l=287913.0, c_l=962.0, k_f=27043.0, k_M=733.0, sigma=0.064,
            k_soil=66000.0, k_l_soil=914686.0)


@pytest.fixture(scope="module")
def params():
    return params_from_symbols(HLFS)


def test_names_are_unique_and_carry_units():
    """Every state, input and output name ends in a unit token of rigidring.units."""
    from rigidring.units import split_column

    for names in (STATES, INPUTS, OUTPUTS):
        assert len(set(names)) == len(names)
        for n in names:
            split_column(n)  # raises on an unknown unit token


def test_steady_rolling_is_an_equilibrium(params):
    """Steady rolling at 5 m/s with drive torque 300 N m and a 1 deg slip angle, every rim DOF
    free under the returned spindle loads: all accelerations and tread rates vanish, F_z equals
    the load, F_x = (T + M_rr)/R_e with M_rr = -rrc F_z R_e, F_y = k_f tan(psi)."""
    model = RigidRingModel(params, rim="free")
    T, psi = 300.0, math.radians(1.0)
    x, u = model.steady_state(6000.0, speed_m_per_s=5.0, drive_torque_N_m=T, psi_rad=psi)
    d = model.rhs(0.0, x, u)
    acc = d[9:]
    scale = np.array([9.81] * 9 + [1.0, 1.0])
    assert np.all(np.abs(acc[:9]) < 1e-9 * scale[:9] * 1e3)
    assert np.all(np.abs(d[STATES.index("u_x_m")]) < 1e-12)
    y = dict(zip(OUTPUTS, model.output(0.0, x, u)))
    assert y["F_z_N"] == pytest.approx(6000.0, rel=1e-12)
    # belt spin; regularised sign om/sqrt(om^2 + eps^2)
    om, eps = x[STATES.index("omega_b_rad_per_s")], model.p[P_OMEPS]
    assert y["M_rr_N_m"] == pytest.approx(-HLFS["rrc"] * 6000.0 * HLFS["R_e"] * om
                                          / math.hypot(om, eps), rel=1e-12)
    assert y["F_x_N"] == pytest.approx((T + y["M_rr_N_m"]) / HLFS["R_e"], rel=1e-9)
    assert y["F_y_N"] == pytest.approx(HLFS["k_f"] * math.tan(psi), rel=1e-9)
    # steady state: the transient slip angle is the imposed one, and the brush aligning
    # moment is -k_M tan(alpha) (1 - k_f tan(alpha) / (3 mu_y F_z))^3
    assert y["alpha_t_rad"] == pytest.approx(psi, rel=1e-9)
    s = HLFS["k_f"] * math.tan(psi) / (3 * 0.8 * 6000.0)
    assert y["M_z_N_m"] == pytest.approx(-HLFS["k_M"] * math.tan(psi) * (1 - s) ** 3, rel=1e-9)
    # slip needed for the drive force: kappa = F_x / k_k (linear brush range)
    assert y["kappa_1"] == pytest.approx(y["F_x_N"] / HLFS["k_k"], rel=1e-9)


def test_rhs_is_a_pure_function(params):
    """Same (t, x, u, params) -> same dx/dt, no hidden state; TireParams works directly."""
    model = RigidRingModel(params)
    x, u = model.steady_state(6000.0, speed_m_per_s=2.0)
    x[STATES.index("z_b_m")] += 1e-3
    a = rhs(0.0, x, u, model)
    b = rhs(5.0, x.copy(), u.copy(), params)
    np.testing.assert_array_equal(a, b)
    # the belt pushed 1 mm down accelerates up by (k_bz + k_c) 1 mm / m_b
    k_c = 1 / (1 / HLFS["k_vr"] + 1 / HLFS["k_soil"])
    assert a[STATES.index("vz_b_m_per_s")] == pytest.approx(
        -(HLFS["k_bz"] + k_c) * 1e-3 / HLFS["m_b"], rel=1e-9)


def test_contact_is_unilateral_and_tread_freezes_when_lifted(params):
    """Belt above the road: no normal force, no tread forces, tread deflection rates zero."""
    model = RigidRingModel(params)
    x = model.state_vector(z_b_m=0.5, z_a_m=0.5, u_x_m=0.01, vx_a_m_per_s=3.0)
    y = dict(zip(OUTPUTS, model.output(0.0, x, model.input_vector())))
    assert y["F_z_N"] == 0.0 and y["F_x_N"] == 0.0 and y["F_y_N"] == 0.0
    d = model.rhs(0.0, x, model.input_vector())
    assert d[STATES.index("u_x_m")] == 0.0


def test_longitudinal_force_saturates_at_mu_Fz(params):
    """A locked wheel sliding at 3 m/s: |F_x| never exceeds mu_x F_z and the tread deflection
    stops at the clamp (no wind-up): it overshoots the largest clamp by less than one step of
    slip travel, dt |v_s| (the rate projection acts at the RK4 stages)."""
    model = RigidRingModel(params, rim=("z",))
    x, u = model.steady_state(6000.0, speed_m_per_s=3.0)
    x[STATES.index("omega_a_rad_per_s")] = 0.0
    x[STATES.index("omega_b_rad_per_s")] = 0.0
    sim = model.simulate(0.3, x, u, dt_s=1e-4)
    mu = params.in_plane.mu_x
    ratio = np.abs(sim["F_x_N"]) / np.maximum(sim["F_z_N"], 1e-9)
    assert ratio.max() <= mu * (1 + 1e-12)
    assert ratio[-500:].min() > 0.99 * mu
    u_lim = mu * sim["F_z_N"].max() / HLFS["k_cx"]
    assert np.abs(sim["u_x_m"]).max() <= u_lim + 1e-4 * 3.0


def test_soil_contact_springs_in_series(params):
    """k_c = k_vr k_soil/(k_vr + k_soil); sigma_x = k_k/k_cx (= a for the study's k_cx =
    k_k/a); lateral contact stiffness k_cy in series with k_l_soil."""
    from rigidring import _integrate as K

    p = pack(params)
    assert p[K.P_KC] == pytest.approx(1 / (1 / HLFS["k_vr"] + 1 / HLFS["k_soil"]), rel=1e-14)
    assert p[K.P_SIGX] == pytest.approx(HLFS["k_k"] / HLFS["k_cx"], rel=1e-14)
    k_cy = params.out_of_plane.k_cy
    assert p[K.P_KCY] == pytest.approx(1 / (1 / k_cy + 1 / HLFS["k_l_soil"]), rel=1e-12)
    assert p[K.P_SIGY] == pytest.approx(HLFS["k_f"] / p[K.P_KCY], rel=1e-14)


def test_enveloping_basic_function_of_a_step_is_the_circle():
    """A circular cam of radius R (a_e = b_e = R, c_e = 2) meeting a step of height h at x = 0
    lifts as z = max(0, h - R + sqrt(R^2 - x^2)) for x < 0 and z = h beyond (geometry)."""
    R, h = 0.42, 0.02
    prof = road.RoadProfile(-1.0, 1e-4, np.where(np.arange(-1.0, 1.0, 1e-4) >= -1e-9, h, 0.0))
    z = road.basic_function(prof, R, R, 2.0)
    x = prof.x_m
    expect = np.where(x >= 0, h, np.maximum(0.0, h - R + np.sqrt(np.clip(R**2 - x**2, 0, None))))
    sel = (x > -0.9) & (x < 0.5)
    np.testing.assert_allclose(z[sel], expect[sel], atol=1e-9)


def test_effective_road_smooths_a_cleat_and_follows_long_waves():
    """Over a 20 mm cleat the two-point follower's height stays below the cleat and spreads
    over the cam's reach 2 sqrt(2 R h - h^2) plus the cleat and the tandem base; a long bump (8 m) is followed exactly up
    to the cam's curvature error ~ R (2 pi/L)^2 h / 2."""
    R, a = 0.42, 0.2645
    cl = road.effective_road(road.cleat(1.0, 0.02, 0.02, x_end_m=3.0), R_m=R, a_m=a)
    assert 0.0 < cl.w_m.max() < 0.02
    x = cl.x_m[cl.w_m > 1e-6]
    reach = 2 * math.sqrt(2 * R * 0.02 - 0.02**2)
    assert x.max() - x.min() == pytest.approx(0.02 + reach + 0.8 * 2 * a, abs=3e-3)
    assert np.abs(cl.beta_rad).max() < math.atan(0.02 / (0.8 * 2 * a)) + 1e-9
    L, h = 8.0, 0.05
    bp = road.bump(0.0, L, h, x_start_m=-2.0, x_end_m=10.0, dx_m=2e-3)
    eff = road.effective_road(bp, R_m=R, a_m=a)
    assert np.abs(eff.w_m - bp.h_m).max() < 2e-3 * h + R * (2 * math.pi / L) ** 2 * h
    raw = road.effective_road(bp, R_m=R, a_m=a, envelop=False)
    np.testing.assert_array_equal(raw.w_m, bp.h_m)


def test_simulation_csv_has_unit_columns_and_sidecar(params, tmp_path):
    model = RigidRingModel(params)
    x, u = model.steady_state(6000.0)
    sim = model.simulate(0.01, x, u, dt_s=1e-4)
    path = sim.to_csv(tmp_path / "run.csv", columns=["z_b_m", "F_axle_z_N"])
    lines = path.read_text().splitlines()
    assert lines[0] == "t_s,z_b_m,F_axle_z_N"
    assert len(lines) == 1 + 101
    meta = json.loads((tmp_path / "run.csv.json").read_text())
    assert meta["method"] == "rk4" and meta["dt_s"] == 1e-4


def test_bad_input_is_reported_by_name(params):
    model = RigidRingModel(params)
    with pytest.raises(ModelError, match=r"state vector: expected shape \(20,\)"):
        model.rhs(0.0, np.zeros(3), model.input_vector())
    with pytest.raises(ModelError, match="'F_q_N': not a model input"):
        model.input_vector(F_q_N=1.0)
    with pytest.raises(ModelError, match="rim: unknown DOF"):
        RigidRingModel(params, rim=("pitch",))
    with pytest.raises(ModelError, match="method"):
        model.simulate(0.01, model.state_vector(), method="euler")
    with pytest.raises(ParameterError, match="missing"):
        params_from_symbols({"m_b": 37.2})
    with pytest.raises(ParameterError, match="not rigid-ring parameter names"):
        params_from_symbols({**HLFS, "k_zz": 1.0})
    with pytest.raises(road.RoadError, match="h_m"):
        road.RoadProfile(0.0, 1e-3, np.array([0.0, np.nan]))

"""Compiled fixed-step RK4 integrator: free decay, energy conservation, order, solve_ivp."""

import math

import numpy as np
import pytest

from rigidring import linear, road
from rigidring.model import STATES, RigidRingModel, params_from_symbols

# HLFS 220/70B16 at 6 kN, 193 kPa (Sharifi 2020, Tables 6-2..6-20), SI; rigid ground.
HLFS = dict(m_a=30.0, m_b=37.2, I_ay=1.236, I_by=5.586, k_bx=11.7766e6, k_bz=11.7766e6,
            c_bx=1589.2, c_bz=1589.2, k_btheta=758130.0, c_btheta=17.0, k_vr=437800.0,
            c_vr=542.4, k_cx=91900.0, k_k=24300.0, R=0.42, R_e=0.329, a=0.2645, rrc=0.238,
            I_ax=0.739, I_bx=5.586, k_by=1.25e6, c_by=1437.0, k_bgamma=206557.0,
            c_bgamma=148.0, k_l=287913.0, c_l=962.0, k_f=27043.0, k_M=733.0, sigma=0.064)
UNDAMPED = {**HLFS, **{k: 0.0 for k in ("c_bx", "c_bz", "c_btheta", "c_vr", "c_by",
                                         "c_bgamma", "rrc")}}
I = {name: i for i, name in enumerate(STATES)}


@pytest.mark.parametrize("case,state,k,c,m,t_end", [
    ("ground", "z_b_m", ("k_bz", "k_vr"), ("c_bz", "c_vr"), "m_b", 0.4),
    ("lifted", "theta_b_rad", ("k_btheta",), ("c_btheta",), "I_by", 2.0),
    ("lifted", "y_b_m", ("k_by",), ("c_by",), "m_b", 0.6),
])
def test_free_decay_gives_closed_form_frequency_and_damping(case, state, k, c, m, t_end):
    """Rim fixed; a belt DOF released from an offset oscillates as a single-DOF system:
    f = sqrt(k/m)/(2 pi), zeta = c/(2 sqrt(k m)) (vertical on the ground: k = k_bz + k_vr,
    c = c_bz + c_vr; wind-up and lateral lifted off the ground). The compiled RK4 run at
    dt = 0.1 ms, identified by a damped-cosine fit, gives zeta within 1 % and f within 0.5 %."""
    model = RigidRingModel(params_from_symbols(HLFS), rim="fixed")
    _, u0 = model.steady_state(6000.0)
    if case == "ground":
        x_eq, _ = model.steady_state(6000.0)
    else:
        # lifted: static sag of the belt under its weight, no contact
        x_eq = model.state_vector(z_a_m=0.8, z_b_m=0.8 - HLFS["m_b"] * 9.81 / HLFS["k_bz"])
    amp = 1e-3
    x0 = x_eq.copy()
    x0[I[state]] += amp
    sim = model.simulate(t_end, x0, u0, dt_s=1e-4)
    f, zeta = linear.decay_estimate(sim.t_s, sim[state] - x_eq[I[state]])
    kk = sum(HLFS[n] for n in k)
    cc = sum(HLFS[n] for n in c)
    assert f == pytest.approx(math.sqrt(kk / HLFS[m]) / (2 * math.pi), rel=5e-3)
    assert zeta == pytest.approx(cc / (2 * math.sqrt(kk * HLFS[m])), rel=1e-2)


def _undamped_run(dt, t_end=10.0):
    """Undamped tire standing on the ground under a 6 kN spindle load, rim free in z, spin
    and y (x held at rest, so the slip dampers k/|V| are open): a multi-mode vibration."""
    model = RigidRingModel(params_from_symbols(UNDAMPED), rim=("z", "theta", "y"))
    x_eq, u0 = model.steady_state(6000.0)
    x0 = x_eq.copy()
    for name, dev in (("z_b_m", 1e-3), ("theta_b_rad", 1e-3), ("y_b_m", 1e-3),
                      ("gamma_b_rad", 1e-3), ("z_a_m", -5e-4)):
        x0[I[name]] += dev
    sim = model.simulate(t_end, x0, u0, dt_s=dt, stride=int(round(0.01 / dt)))
    E = np.array([model.energy(x, u0) for x in sim.x])
    E_osc = E[0] - model.energy(x_eq, u0)
    return np.abs(E - E[0]).max() / E_osc, E_osc


def test_undamped_energy_conserved_and_error_order():
    """With all dampers zero the mechanical energy (kinetic + springs + gravity - spindle load
    work) is conserved. RK4 on a linear oscillator multiplies each modal amplitude by
    |R(i omega dt)| = 1 - (omega dt)^6/144 + ... per step, so over a fixed time the relative
    energy error drifts as dt^5: below 1e-6 of the vibration energy over 10 s at dt = 20 us,
    and the fitted log-log slope over dt = 80, 40, 20 us is 5 +- 0.3."""
    dts = np.array([8e-5, 4e-5, 2e-5])
    errs = []
    for dt in dts:
        err, E_osc = _undamped_run(dt)
        errs.append(err)
    assert E_osc > 1.0  # J: the perturbation really vibrates
    assert errs[-1] < 1e-6
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert order == pytest.approx(5.0, abs=0.3)


def test_trajectory_error_is_fourth_order():
    """Global error of RK4 is O(dt^4): the axle-force error of a damped free vibration at
    t = 50 ms against a dt/16 reference, for dt = 0.4, 0.2, 0.1 ms, has log-log slope 4 +- 0.3."""
    model = RigidRingModel(params_from_symbols(HLFS), rim=("z", "theta"))
    x_eq, u0 = model.steady_state(6000.0)
    x0 = x_eq.copy()
    x0[I["z_b_m"]] += 2e-3
    x0[I["theta_b_rad"]] += 2e-3

    def final(dt):
        return model.simulate(0.05, x0, u0, dt_s=dt).x[-1]

    ref = final(0.1e-3 / 16)
    dts = np.array([0.4e-3, 0.2e-3, 0.1e-3])
    errs = [np.abs(final(dt) - ref)[[I["z_b_m"], I["theta_b_rad"]]].max() for dt in dts]
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert order == pytest.approx(4.0, abs=0.3)


def test_stable_at_0p1_ms_for_stiffest_modes():
    """dt = 0.1 ms is inside RK4's stability interval for the stiffest modes (rim-belt relative
    vertical and wind-up, ~850 rad/s, omega dt < 0.1 << 2.8): a 2 s free run of a wheel with
    every rim DOF free stays bounded and decays."""
    model = RigidRingModel(params_from_symbols(HLFS), rim="free")
    x_eq, u0 = model.steady_state(6000.0)
    x0 = x_eq.copy()
    x0[I["z_a_m"]] += 2e-3
    x0[I["theta_a_rad"]] += 5e-3
    sim = model.simulate(2.0, x0, u0, dt_s=1e-4)
    dz = np.abs(sim["z_a_m"] - x_eq[I["z_a_m"]])
    assert np.all(np.isfinite(sim.x))
    assert dz[-1000:].max() < 1e-2 * 2e-3


def test_compiled_and_solve_ivp_agree_on_cleat_run():
    """Rolling at 2 m/s over a 20 mm x 20 mm cleat (enveloped effective input), rim height and
    forward speed prescribed, spin free: the compiled RK4 (dt = 0.1 ms) and scipy's DOP853 on
    the same rhs (rtol 1e-10) agree to 1e-4 of each signal's range on axle forces and speed."""
    profile = road.cleat(1.0, 0.02, 0.02, x_end_m=3.0)
    model = RigidRingModel(params_from_symbols(HLFS), rim=("theta",), road=profile)
    x0, u0 = model.steady_state(6000.0, speed_m_per_s=2.0)
    a = model.simulate(0.8, x0, u0, dt_s=1e-4, stride=10)
    b = model.simulate(0.8, x0, u0, dt_s=1e-4, stride=10, method="solve_ivp")
    np.testing.assert_allclose(a.t_s, b.t_s, rtol=0, atol=1e-12)
    for name in ("F_axle_z_N", "F_axle_x_N", "omega_a_rad_per_s", "F_z_N", "F_x_N"):
        span = np.ptp(b[name])
        assert span > 0
        assert np.abs(a[name] - b[name]).max() < 1e-4 * span, name
    # the cleat really excites the tire: peak axle load rise of several hundred N
    assert np.ptp(a["F_axle_z_N"]) > 500.0


def test_damped_energy_balance():
    """Energy balance of a damped standing tire (x held, so only the dampers dissipate):
    E(t) - E(0) = -int_0^t [c_bx dv_x^2 + c_bz dv_z^2 + c_btheta dom_y^2 + c_by dv_y^2
    + c_bgamma om_x^2 + c_vr d'^2] dt (relative velocities across each damper; d' the contact
    compression rate). Trapezoidal quadrature of the simulated dissipation at 0.05 ms matches
    the energy drop to 1e-4 of it, and E never increases."""
    p = {**HLFS, "rrc": 0.0}
    model = RigidRingModel(params_from_symbols(p), rim=("z", "theta", "y"))
    x_eq, u0 = model.steady_state(6000.0)
    x0 = x_eq.copy()
    for name, dev in (("z_b_m", 1e-3), ("theta_b_rad", 1e-3), ("y_b_m", 1e-3),
                      ("gamma_b_rad", 1e-3), ("x_b_m", 5e-4)):
        x0[I[name]] += dev
    dt = 5e-5
    sim = model.simulate(0.2, x0, u0, dt_s=dt)
    X = sim.x
    E = np.array([model.energy(x, u0) for x in X])

    def rel(a, b):
        return X[:, I[a]] - (X[:, I[b]] if b else 0.0)

    power = (p["c_bx"] * rel("vx_b_m_per_s", "vx_a_m_per_s") ** 2
             + p["c_bz"] * rel("vz_b_m_per_s", "vz_a_m_per_s") ** 2
             + p["c_btheta"] * rel("omega_b_rad_per_s", "omega_a_rad_per_s") ** 2
             + p["c_by"] * rel("vy_b_m_per_s", "vy_a_m_per_s") ** 2
             + p["c_bgamma"] * X[:, I["omegax_b_rad_per_s"]] ** 2
             + p["c_vr"] * X[:, I["vz_b_m_per_s"]] ** 2)
    dissipated = np.concatenate([[0.0], np.cumsum(0.5 * dt * (power[1:] + power[:-1]))])
    drop = E[0] - E
    assert drop[-1] > 0.5 * (E[0] - model.energy(x_eq, u0))  # most of the energy is gone
    assert np.abs(drop - dissipated).max() < 1e-4 * drop[-1]
    assert np.all(np.diff(E) <= 1e-9 * abs(E[0]))

"""Real-time integrator (method="verlet"): order, stability, energy, free decay."""

import math

import numpy as np
import pytest

from rigidring import linear, road
from rigidring.model import STATES, RigidRingModel, params_from_symbols

from .test_integrate import HLFS, UNDAMPED

I = {name: i for i, name in enumerate(STATES)}
SOIL = {**HLFS, "k_soil": 66000.0, "k_l_soil": 914686.0}  # clayey loam, 6 kN / 193 kPa


def _rolling(params=HLFS, rim=("z", "theta", "y"), profile=None):
    """10 m/s, 200 N m drive torque, 2 deg slip angle, spindle load 6 kN: every term of the
    equations is active (dampers, tread relaxation in x and y, rolling resistance)."""
    model = RigidRingModel(params_from_symbols(params), rim=rim, road=profile)
    x_eq, u0 = model.steady_state(6000.0, speed_m_per_s=10.0, drive_torque_N_m=200.0,
                                  psi_rad=math.radians(2.0))
    return model, x_eq, u0


def test_global_error_is_second_order():
    """Velocity Verlet with the dampers at the predicted velocity v_n + h a_n and the exact
    exponential tread update is second order: the error at t = 50 ms of a perturbed rolling
    run (belt vertical, wind-up and lateral offsets; tread relaxation active) against RK4 at
    dt = 6.25 us, for dt = 0.4, 0.2, 0.1 ms, has log-log slope 2 +- 0.2 (measured 1.90; the
    same fit gives 4.13 for RK4)."""
    model, x_eq, u0 = _rolling()
    x0 = x_eq.copy()
    for name, dev in (("z_b_m", 1e-3), ("theta_b_rad", 1e-3), ("y_b_m", 1e-3)):
        x0[I[name]] += dev
    ref = model.simulate(0.05, x0, u0, dt_s=0.1e-3 / 16).x[-1]
    keys = [I[n] for n in ("z_b_m", "theta_b_rad", "y_b_m", "u_x_m", "u_y_m")]
    dts = np.array([0.4e-3, 0.2e-3, 0.1e-3])
    errs = []
    for dt in dts:
        x = model.simulate(0.05, x0, u0, dt_s=dt, method="verlet").x[-1]
        errs.append(np.abs(x - ref)[keys].max())
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert order == pytest.approx(2.0, abs=0.2)
    # at dt = 0.1 ms: below 0.2 % of the 1 mm perturbation (measured 1.03e-6 m or rad)
    assert errs[-1] < 2e-3 * 1e-3


@pytest.mark.parametrize("ground", ["rigid", "soil"])
def test_stable_over_10_s_of_rolling_and_matches_rk4(ground):
    """HLFS 6 kN / 193 kPa rolling at 10 m/s for 10 s (100 m) at dt = 0.1 ms over two 20 mm
    cleats (at 20 m and 60 m), on rigid ground and on clayey loam (k_soil, k_l_soil in
    series). The run stays finite; the steady state is kept exactly until the first cleat
    (F_z = 6000 N within 1 N at 1.9 s); afterwards the wheel hop (on soil a 4.7 Hz mode with
    zeta ~ 0.003, rings for seconds) oscillates about the static load (mean F_z over the last
    2 s within 0.5 % of 6000 N) and F_y returns to k_f tan(psi) within 1 %; the axle load
    follows RK4 at the same step within 1 % of its span over the whole run."""
    prof = road.from_points([-5.0, 19.99, 20.0, 20.02, 20.03, 59.99, 60.0, 60.02, 60.03, 110.0],
                            [0.0, 0.0, 0.02, 0.02, 0.0, 0.0, 0.02, 0.02, 0.0, 0.0], dx_m=2e-3)
    model, x_eq, u0 = _rolling(HLFS if ground == "rigid" else SOIL, rim=("z", "theta", "y"),
                               profile=prof)
    a = model.simulate(10.0, x_eq, u0, dt_s=1e-4, stride=10, method="verlet")
    b = model.simulate(10.0, x_eq, u0, dt_s=1e-4, stride=10)
    assert np.all(np.isfinite(a.x)) and np.all(np.isfinite(a.y))
    assert a["x_b_m"][-1] > 99.0
    assert np.ptp(a["F_axle_z_N"]) > 300.0  # the cleats really excite the tire
    assert a["F_z_N"][1900] == pytest.approx(6000.0, abs=1.0)
    assert a["F_z_N"][-2000:].mean() == pytest.approx(6000.0, rel=5e-3)
    assert a["F_y_N"][-1] == pytest.approx(HLFS["k_f"] * math.tan(math.radians(2.0)), rel=1e-2)
    span = np.ptp(b["F_axle_z_N"])
    assert np.abs(a["F_axle_z_N"] - b["F_axle_z_N"]).max() < 1e-2 * span


def _undamped_energy(dt, t_end=10.0):
    """Relative energy error max |E - E0| / E_osc of the undamped multi-mode vibration of
    test_integrate (standing tire, rim free in z, spin and y), and the maxima over the first
    and the last second."""
    model = RigidRingModel(params_from_symbols(UNDAMPED), rim=("z", "theta", "y"))
    x_eq, u0 = model.steady_state(6000.0)
    x0 = x_eq.copy()
    for name, dev in (("z_b_m", 1e-3), ("theta_b_rad", 1e-3), ("y_b_m", 1e-3),
                      ("gamma_b_rad", 1e-3), ("z_a_m", -5e-4)):
        x0[I[name]] += dev
    sim = model.simulate(t_end, x0, u0, dt_s=dt, method="verlet")
    E = np.array([model.energy(x, u0) for x in sim.x[::10]])
    rel = np.abs(E - E[0]) / (E[0] - model.energy(x_eq, u0))
    n1 = int(round(1.0 / (10 * dt)))
    return rel.max(), rel[:n1].max(), rel[-n1:].max()


def test_undamped_energy_bounded_without_drift():
    """Without dampers the scheme is velocity Verlet, symplectic: the energy error oscillates
    with amplitude O((omega h)^2) and does not grow. Over 10 s at dt = 0.1 ms the relative
    error stays below 2e-3 of the vibration energy (measured 1.70e-3, about
    (omega_max h)^2 / 4 for the stiffest mode, 865 rad/s), the last second's maximum exceeds
    the first second's by less than 5 % (measured ratio 0.999: no secular drift), and halving
    dt divides the bound by 4 +- 0.3 (second order; measured 4.00)."""
    err, first, last = _undamped_energy(1e-4)
    err2, _, _ = _undamped_energy(5e-5, t_end=2.0)
    assert err < 2e-3
    assert last < 1.05 * first
    assert err / err2 == pytest.approx(4.0, abs=0.3)


@pytest.mark.parametrize("case,state,k,c,m,t_end", [
    ("ground", "z_b_m", ("k_bz", "k_vr"), ("c_bz", "c_vr"), "m_b", 0.4),
    ("lifted", "theta_b_rad", ("k_btheta",), ("c_btheta",), "I_by", 2.0),
    ("lifted", "y_b_m", ("k_by",), ("c_by",), "m_b", 0.6),
])
def test_free_decay_frequency_and_damping(case, state, k, c, m, t_end):
    """Rim fixed; a belt DOF released from an offset is a single-DOF oscillator with
    f = sqrt(k/m)/(2 pi), zeta = c/(2 sqrt(k m)) (vertical on the ground: k = k_bz + k_vr,
    c = c_bz + c_vr). At dt = 0.1 ms the Verlet frequency error is (omega h)^2/24 < 2e-4 and
    the damping error O((omega h)^2); the fitted f is within 0.5 % and zeta within 1 %
    (measured: f within 1.4e-4, zeta within 1.5e-3 for the three modes)."""
    model = RigidRingModel(params_from_symbols(HLFS), rim="fixed")
    _, u0 = model.steady_state(6000.0)
    if case == "ground":
        x_eq, _ = model.steady_state(6000.0)
    else:
        x_eq = model.state_vector(z_a_m=0.8, z_b_m=0.8 - HLFS["m_b"] * 9.81 / HLFS["k_bz"])
    x0 = x_eq.copy()
    x0[I[state]] += 1e-3
    sim = model.simulate(t_end, x0, u0, dt_s=1e-4, method="verlet")
    f, zeta = linear.decay_estimate(sim.t_s, sim[state] - x_eq[I[state]])
    kk = sum(HLFS[n] for n in k)
    cc = sum(HLFS[n] for n in c)
    assert f == pytest.approx(math.sqrt(kk / HLFS[m]) / (2 * math.pi), rel=5e-3)
    assert zeta == pytest.approx(cc / (2 * math.sqrt(kk * HLFS[m])), rel=1e-2)


def test_stability_limit_is_omega_h_2():
    """The stability limit of the scheme is omega h = 2 / (1 + 2 zeta) roughly (1.81 at
    zeta = 0.05, the docstring's table) for the stiffest mode of the linearised model
    (standing tire, rim free in z, spin and y, omega_max ~ 870 rad/s, zeta < 0.07): at
    omega_max h = 1.6 a small perturbation decays over 4000 steps, at 2.1 (beyond the
    undamped Verlet limit 2) it grows by more than 1e3. At the real-time step dt = 0.1 ms,
    omega_max h < 0.1."""
    model = RigidRingModel(params_from_symbols(HLFS), rim=("z", "theta", "y"))
    x_eq, u0 = model.steady_state(6000.0)
    sys = linear.linearize(model, x_eq, u0)
    w_max = max(md.omega_n_rad_per_s for md in linear.modes(sys, model))
    assert 700.0 < w_max < 1000.0
    assert w_max * 1e-4 < 0.1
    x0 = x_eq.copy()
    x0[I["z_a_m"]] += 1e-6
    x0[I["theta_a_rad"]] += 1e-6
    growth = {}
    for wh in (1.6, 2.1):
        dt = wh / w_max
        sim = model.simulate(4000 * dt, x0, u0, dt_s=dt, stride=100, method="verlet")
        dev = np.abs(sim["theta_b_rad"] - sim["theta_a_rad"]
                     - (x_eq[I["theta_b_rad"]] - x_eq[I["theta_a_rad"]]))
        growth[wh] = dev[-1] / max(dev[1], 1e-30)
    assert growth[1.6] < 1.0
    assert not growth[2.1] < 1e3  # nan/inf (blown up) also counts as growth


def test_saturation_and_lift_off_follow_the_contact_laws():
    """Friction limit: a locked wheel sliding at 3 m/s keeps |F_x| <= mu_x F_z, reaches the
    limit, and its tread deflection never exceeds the largest clamp mu_x F_z / k_cx (the
    exponential tread step stops on the limit of the step's start). Lift-off: a wheel dropped
    from 50 mm (rim free in z, no spindle load) has F_z = 0 and a frozen tread deflection in
    flight; it lands at t = sqrt(2 h / g) (the belt's static sag is kept) within one output
    step of RK4, whose peak contact force it matches within 0.1 % (measured 5621.7 N vs
    5622.9 N)."""
    params = params_from_symbols(HLFS)
    model = RigidRingModel(params, rim=("z",))
    x, u = model.steady_state(6000.0, speed_m_per_s=3.0)
    x[I["omega_a_rad_per_s"]] = 0.0
    x[I["omega_b_rad_per_s"]] = 0.0
    sim = model.simulate(0.3, x, u, dt_s=1e-4, method="verlet")
    mu = params.in_plane.mu_x
    ratio = np.abs(sim["F_x_N"]) / np.maximum(sim["F_z_N"], 1e-9)
    assert ratio.max() <= mu * (1 + 1e-12)
    assert ratio[-500:].min() > 0.99 * mu
    assert np.abs(sim["u_x_m"]).max() <= mu * sim["F_z_N"].max() / HLFS["k_cx"] * (1 + 1e-12)

    x_eq, _ = model.steady_state(6000.0, speed_m_per_s=3.0)
    h = 0.05
    x0 = x_eq.copy()
    sag = HLFS["m_b"] * 9.81 / HLFS["k_bz"]
    x0[I["z_b_m"]] = HLFS["R"] + h
    x0[I["z_a_m"]] = HLFS["R"] + h + sag
    x0[I["u_x_m"]] = 2e-3
    u0 = model.input_vector()
    a = model.simulate(0.3, x0, u0, dt_s=1e-4, method="verlet")
    b = model.simulate(0.3, x0, u0, dt_s=1e-4)
    t_land = math.sqrt(2 * h / 9.81)
    flight = a.t_s < t_land - 1e-3
    assert np.all(a["F_z_N"][flight] == 0.0)
    assert np.all(a["u_x_m"][flight] == 2e-3)
    k_a = np.argmax(a["F_z_N"] > 0)
    k_b = np.argmax(b["F_z_N"] > 0)
    assert abs(a.t_s[k_a] - t_land) < 2e-3 and abs(k_a - k_b) <= 1
    assert a["F_z_N"].max() == pytest.approx(b["F_z_N"].max(), rel=1e-3)


@pytest.mark.parametrize("v_roll", [0.0, 0.5, 10.0, 200.0, 5e3])
def test_tread_step_is_the_exact_solution(v_roll):
    """For frozen v_s and |V|, du/dt = -v_s - lambda u (lambda = |V|/sigma) has the solution
    u(h) = u0 e^{-lambda h} - (v_s / lambda)(1 - e^{-lambda h}) (u0 - v_s h at standstill).
    The kernel's step (series branch for lambda h < 0.1, exponential beyond; here lambda h =
    0 ... 7.8) equals it to 1e-13 relative; far from the limit no saturation acts, a tread on
    the limit driven outward stays there, and one crossing it from inside stops on it."""
    from rigidring._integrate import tread_relaxation_step

    sigma, h, k, u0, v_s = 0.064, 1e-4, 1e5, 1e-3, -0.3
    lam = v_roll / sigma
    if lam == 0.0:
        exact = u0 - v_s * h
    else:
        exact = u0 * math.exp(-lam * h) - v_s / lam * (-math.expm1(-lam * h))
    got = tread_relaxation_step(u0, v_s, v_roll, 1.0 / sigma, k, 1e9, h)
    assert got == pytest.approx(exact, rel=1e-13, abs=0.0)
    # limit F_lim = k u0 (tread at the limit) and an outward drive (du/dt = +1 m/s at the
    # start, steady state u0 + 1/lambda beyond the limit): it stays on the limit
    v_out = -(lam * u0 + 1.0)
    assert tread_relaxation_step(u0, v_out, v_roll, 1.0 / sigma, k, k * u0, h) == u0
    # crossing the limit from inside stops on it
    lim = k * 0.5 * (u0 + exact) if exact > u0 else None
    if lim is not None:
        assert tread_relaxation_step(u0, v_s, v_roll, 1.0 / sigma, k, lim, h) == pytest.approx(
            lim / k, rel=1e-15)

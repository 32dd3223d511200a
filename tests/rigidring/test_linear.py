"""Linearised rigid-ring model: closed-form modes, FRF limits, relaxation, linear vs nonlinear."""

import math

import numpy as np
import pytest

from rigidring import linear
from rigidring._integrate import P_OMEPS
from rigidring.model import STATES, RigidRingModel, params_from_symbols

# HLFS 220/70B16 at 6 kN, 193 kPa (Sharifi 2020, Tables 6-2..6-20), SI; rigid ground.
HLFS = dict(m_a=30.0, m_b=37.2, I_ay=1.236, I_by=5.586, k_bx=11.7766e6, k_bz=11.7766e6,
            c_bx=1589.2, c_bz=1589.2, k_btheta=758130.0, c_btheta=17.0, k_vr=437800.0,
            c_vr=542.4, k_cx=91900.0, k_k=24300.0, R=0.42, R_e=0.329, a=0.2645, rrc=0.238,
            I_ax=0.739, I_bx=5.586, k_by=1.25e6, c_by=1437.0, k_bgamma=206557.0,
            c_bgamma=148.0, k_l=287913.0, c_l=962.0, k_f=27043.0, k_M=733.0, sigma=0.064)
SOIL = dict(k_soil=66000.0, k_l_soil=914686.0)


def _closest(modes, f_Hz):
    return min(modes, key=lambda m: abs(m.frequency_Hz - f_Hz))


def test_belt_vertical_mode_on_ground_closed_form():
    """Rim fixed, tire standing on rigid ground: the belt's vertical DOF sees the sidewall and
    residual springs in parallel, omega_n = sqrt((k_bz + k_vr)/m_b), and the dampers give
    zeta = (c_bz + c_vr) / (2 sqrt((k_bz + k_vr) m_b)) (z is decoupled from x, theta, y at
    standstill). Eigenvalues of the state-space model, 1e-6 relative."""
    model = RigidRingModel(params_from_symbols(HLFS), rim="fixed")
    x0, u0 = model.steady_state(6000.0)
    sys = linear.linearize(model, x0, u0)
    k, c, m = HLFS["k_bz"] + HLFS["k_vr"], HLFS["c_bz"] + HLFS["c_vr"], HLFS["m_b"]
    f = math.sqrt(k / m) / (2 * math.pi)
    mode = _closest(linear.modes(sys, model), f)
    assert mode.dominant_state == "z_b_m" and mode.name == "belt vertical"
    assert mode.frequency_Hz == pytest.approx(f, rel=1e-6)
    assert mode.damping_ratio == pytest.approx(c / (2 * math.sqrt(k * m)), rel=1e-6)


@pytest.mark.parametrize("state,k,c,m", [
    ("theta_b_rad", "k_btheta", "c_btheta", "I_by"),
    ("y_b_m", "k_by", "c_by", "m_b"),
    ("gamma_b_rad", "k_bgamma", "c_bgamma", "I_bx"),
    ("x_b_m", "k_bx", "c_bx", "m_b"),
])
def test_belt_modes_free_of_ground_closed_form(state, k, c, m):
    """Rim fixed, tire lifted off the ground (MF-Swift's FREQ_* definition): each belt DOF is a
    single-DOF oscillator on its sidewall spring, omega_n = sqrt(k/m) (sqrt(k_btheta/I_by),
    sqrt(k_by/m_b), sqrt(k_bgamma/I_bx), sqrt(k_bx/m_b)), zeta = c/(2 sqrt(k m)); 1e-6."""
    model = RigidRingModel(params_from_symbols(HLFS), rim="fixed")
    x = model.state_vector(z_b_m=0.8, z_a_m=0.8)  # belt 0.38 m above the ground
    _, u0 = model.steady_state(6000.0)
    sys = linear.linearize(model, x, u0)
    modes = [md for md in linear.modes(sys, model) if md.dominant_state == state]
    f = math.sqrt(HLFS[k] / HLFS[m]) / (2 * math.pi)
    assert len(modes) >= 1
    mode = _closest(modes, f)
    assert mode.frequency_Hz == pytest.approx(f, rel=1e-6)
    assert mode.damping_ratio == pytest.approx(HLFS[c] / (2 * math.sqrt(HLFS[k] * HLFS[m])),
                                               rel=1e-6)


def test_road_height_to_axle_force_static_gain_is_total_stiffness():
    """Rim fixed on clayey loam: at zero frequency a road rise w loads the axle by
    k_tot w with 1/k_tot = 1/k_bz + 1/k_vr + 1/k_soil (springs in series); at high frequency
    the belt mass isolates the axle (|H| falls below k_tot)."""
    p = params_from_symbols({**HLFS, **SOIL})
    model = RigidRingModel(p, rim="fixed")
    x0, u0 = model.steady_state(6000.0)
    sys = linear.linearize(model, x0, u0, inputs=["w_road_m", "wdot_road_m_per_s"],
                           outputs=["F_axle_z_N", "F_z_N"])
    k_tot = 1 / (1 / HLFS["k_bz"] + 1 / HLFS["k_vr"] + 1 / SOIL["k_soil"])
    # A is singular at standstill (the tread deflections plus the belt positions they follow
    # are conserved), so the static gain is taken at 1e-3 rad/s
    H0 = linear.frf(sys, "w_road_m", "F_axle_z_N", [1e-3])[0]
    assert H0.real == pytest.approx(k_tot, rel=1e-6) and abs(H0.imag) < 1e-5 * k_tot
    assert p.in_plane.k_tot == pytest.approx(k_tot, rel=1e-12)
    H_hi = linear.frf(sys, "w_road_m", "F_axle_z_N", [2 * math.pi * 500.0])[0]
    assert abs(H_hi) < 0.2 * k_tot


def test_brake_torque_to_wheel_speed_static_gain():
    """Rolling at V with the rim's spin free: in steady state a torque T adds F_x = T/R_e,
    carried by the slip k_k (omega R_e - V)/V, so d omega/dT = V / (k_k R_e^2) at zero
    frequency. The rolling-resistance moment -rrc F_z R_e w/sqrt(w^2 + eps^2) on the belt adds
    its slope rrc F_z R_e eps^2/(w^2 + eps^2)^(3/2) to the resistance, so
    d omega/dT = 1 / (k_k R_e^2 / V + that slope). Far above the wind-up mode (~140 Hz) the
    sidewall decouples the rim, which responds as a free inertia, H -> 1/(j omega I_ay)
    (within (omega_windup/omega)^2)."""
    V = 3.0
    model = RigidRingModel(params_from_symbols(HLFS), rim=("theta",))
    x0, u0 = model.steady_state(6000.0, speed_m_per_s=V)
    sys = linear.linearize(model, x0, u0, inputs=["T_a_N_m"], outputs=["omega_a_rad_per_s"])
    w_hi = 2 * math.pi * 2000.0
    H = linear.frf(sys, "T_a_N_m", "omega_a_rad_per_s", [1e-4, w_hi])
    w, eps = x0[STATES.index("omega_b_rad_per_s")], model.p[P_OMEPS]
    slope = HLFS["rrc"] * 6000.0 * HLFS["R_e"] * eps**2 / (w**2 + eps**2) ** 1.5
    gain = 1 / (HLFS["k_k"] * HLFS["R_e"] ** 2 / V + slope)
    assert H[0].real == pytest.approx(gain, rel=1e-5)
    assert H[1] == pytest.approx(1 / (1j * w_hi * HLFS["I_ay"]), rel=2e-2)


def test_lateral_relaxation_eigenvalue_and_step_final_value():
    """Slip-angle step at V = 1 m/s, rim fixed: F_y -> k_f psi (steady brush law, linear), and
    the slow real eigenvalue is -V / sigma with sigma = k_f / k_l,tot (series sidewall, camber
    and residual springs), up to the belt-mass correction O((V/(sigma omega_y))^2) < 1 %."""
    V = 1.0
    model = RigidRingModel(params_from_symbols({**HLFS, **SOIL}), rim="fixed")
    x0, u0 = model.steady_state(6000.0, speed_m_per_s=V)
    sys = linear.linearize(model, x0, u0, inputs=["psi_rad"], outputs=["F_y_N"])
    real = [md for md in linear.modes(sys, model) if md.dominant_state == "u_y_m"]
    assert len(real) == 1
    sigma = model.relaxation_length_m
    assert -real[0].eigenvalue.real == pytest.approx(V / sigma, rel=1e-2)
    t, Fy = linear.step(sys, "psi_rad", "F_y_N", np.linspace(0, 12 * sigma / V, 3001))
    assert Fy[-1] == pytest.approx(HLFS["k_f"], rel=1e-4)
    t63 = np.interp(1 - math.exp(-1), Fy / Fy[-1], t)
    assert t63 == pytest.approx(sigma / V, rel=0.03)


def test_linear_free_decay_matches_compiled_nonlinear_run():
    """A 0.1 mm belt-vertical and 1e-4 rad wind-up perturbation stays in the linear range
    (contact closed, no saturation): control.initial_response of the linearised model and the
    compiled RK4 run of the nonlinear model agree to 1e-5 of the amplitude. Rolling
    resistance is off here: at standstill its regularisation (|omega_b| < eps) is the one
    deliberately nonlinear element, a damper whose slope falls as the spin grows."""
    model = RigidRingModel(params_from_symbols({**HLFS, "rrc": 0.0}), rim="fixed")
    x0, u0 = model.steady_state(6000.0)
    sys = linear.linearize(model, x0, u0, outputs=["F_axle_z_N", "T_axle_N_m"])
    dev = {"z_b_m": 1e-4, "theta_b_rad": 1e-4}
    t = np.arange(0, 0.1 + 1e-12, 1e-4)
    _, y_lin = linear.free_decay(sys, dev, t)
    xs = x0.copy()
    for k, v in dev.items():
        xs[STATES.index(k)] += v
    sim = model.simulate(0.1, xs, u0, dt_s=1e-4)
    y0 = model.output(0.0, x0, u0)
    for i, name in enumerate(["F_axle_z_N", "T_axle_N_m"]):
        nl = sim[name] - y0[model.outputs.index(name)]
        scale = np.abs(nl).max()
        assert np.abs(nl - np.asarray(y_lin)[i]).max() < 1e-5 * scale

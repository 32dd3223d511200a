"""Contact-patch laws against their closed forms."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rigidring.contact import (aligning_moment, rolling_resistance_moment, saturated_tread_force,
                               saturated_tread_rate, series_stiffness, slip_ratio,
                               tread_deflection_rate, vertical_contact_force)

K_K = 24.3e3  # N per unit slip (HLFS 6 kN, 193 kPa on clayey loam)
A = 0.2645  # m, half contact length -> sigma_x = a
K_CX = K_K / A


def test_vertical_force_is_unilateral():
    """F_z = k d + c dd/dt in compression; zero when lifted; the damper never pulls."""
    k, c = 437.8e3, 542.4
    assert vertical_contact_force(0.01, 0.0, k, c) == pytest.approx(4378.0, rel=1e-14)
    assert vertical_contact_force(0.01, 0.2, k, c) == pytest.approx(4378.0 + 108.48, rel=1e-14)
    assert vertical_contact_force(-0.001, -5.0, k, c) == 0.0
    # fast rebound: k d + c dd/dt < 0 would pull the tire down; clipped to zero
    assert vertical_contact_force(1e-4, -10.0, k, c) == 0.0


def test_series_stiffness():
    """1/k = 1/k1 + 1/k2; a rigid partner (inf) leaves the other spring."""
    assert series_stiffness(437.8e3, 66e3) == pytest.approx(1 / (1 / 437.8e3 + 1 / 66e3), rel=1e-14)
    assert series_stiffness(437.8e3, math.inf) == 437.8e3
    assert series_stiffness(math.inf, 5.0) == 5.0
    assert series_stiffness(0.0, 5.0) == 0.0


def test_slip_ratio():
    """kappa = (omega R_e - v)/max(|v|, v_eps): locked wheel -1, free rolling 0."""
    assert slip_ratio(10.0, 0.0, 0.33, 0.1) == pytest.approx(-1.0)
    assert slip_ratio(10.0, 10.0 / 0.33, 0.33, 0.1) == pytest.approx(0.0, abs=1e-14)
    assert slip_ratio(10.0, 11.0 / 0.33, 0.33, 0.1) == pytest.approx(0.1)
    # standstill spinning: regularised denominator
    assert slip_ratio(0.0, 1.0, 0.33, 0.1) == pytest.approx(3.3)


@pytest.mark.parametrize("kappa", [-0.05, 0.02, 0.08])
def test_relaxation_steady_state_is_slip_stiffness(kappa):
    """Steady state of du/dt = -v_s - |V| u / sigma: k_cx u = k_k kappa with sigma = k_k/k_cx."""
    V = 5.0
    v_s = -kappa * V  # v_x - omega R_e
    sigma = K_K / K_CX
    sol = solve_ivp(lambda t, u: [tread_deflection_rate(u[0], v_s, V, sigma)],
                    (0.0, 30 * sigma / V), [0.0], rtol=1e-11, atol=1e-14)
    assert K_CX * sol.y[0, -1] == pytest.approx(K_K * kappa, rel=1e-8)


def test_relaxation_step_response_time_constant():
    """A slip step gives u(t) = u_ss (1 - exp(-t |V| / sigma)): time constant sigma/|V|."""
    V, sigma, v_s = 3.0, A, -0.15
    tau = sigma / V
    t = np.linspace(0, 5 * tau, 11)
    sol = solve_ivp(lambda t, u: [tread_deflection_rate(u[0], v_s, -V, sigma)], (0, t[-1]),
                    [0.0], t_eval=t, rtol=1e-11, atol=1e-15)
    u_ss = -sigma * v_s / V
    np.testing.assert_allclose(sol.y[0], u_ss * (1 - np.exp(-t / tau)), rtol=1e-7, atol=1e-12)


def test_relaxation_is_a_spring_at_standstill():
    """At V = 0 the tread deflection follows the contact point: du/dt = -v_s exactly."""
    assert tread_deflection_rate(0.003, 0.2, 0.0, A) == -0.2


def test_saturation_clamps_force_and_deflection():
    """|F| <= F_limit and the returned deflection is F/k (no wind-up)."""
    F, u = saturated_tread_force(0.02, K_CX, 1000.0)
    assert F == 1000.0 and u == pytest.approx(1000.0 / K_CX)
    F, u = saturated_tread_force(-0.02, K_CX, 1000.0)
    assert F == -1000.0 and u == pytest.approx(-1000.0 / K_CX)
    F, u = saturated_tread_force(0.001, K_CX, 1e6)
    assert F == pytest.approx(K_CX * 0.001) and u == pytest.approx(0.001, rel=1e-14)
    # sliding: outward rate removed, inward rate kept
    assert saturated_tread_rate(0.02, 0.5, K_CX, 1000.0) == 0.0
    assert saturated_tread_rate(0.02, -0.5, K_CX, 1000.0) == -0.5
    assert saturated_tread_rate(0.001, 0.5, K_CX, 1e6) == 0.5


def test_rolling_resistance_moment():
    """|M| -> rrc F_z R_e when rolling, opposes omega, linear and zero at omega = 0."""
    M = rolling_resistance_moment(0.238, 6000.0, 0.329, 20.0, 1e-3)
    assert M == pytest.approx(-0.238 * 6000 * 0.329, rel=1e-8)
    assert rolling_resistance_moment(0.238, 6000.0, 0.329, -20.0, 1e-3) == pytest.approx(-M)
    assert rolling_resistance_moment(0.238, 6000.0, 0.329, 0.0, 1e-3) == 0.0
    slope = rolling_resistance_moment(0.238, 6000.0, 0.329, 1e-6, 0.1) / 1e-6
    assert slope == pytest.approx(-0.238 * 6000 * 0.329 / 0.1, rel=1e-9)
    assert rolling_resistance_moment(0.238, 0.0, 0.329, 20.0, 1e-3) == 0.0


def test_aligning_moment_brush_limits():
    """M_z = -k_M alpha at small slip, zero beyond full sliding tan(alpha) = 3 F_lim / k_f."""
    k_M, k_f, F_lim = 733.0, 27.043e3, 0.8 * 6000
    small = 1e-5
    assert aligning_moment(k_M, small, 6000.0, F_lim, k_f) == pytest.approx(-k_M * small, rel=1e-4)
    alpha_sl = math.atan(3 * F_lim / k_f)
    assert aligning_moment(k_M, 1.01 * alpha_sl, 6000.0, F_lim, k_f) == 0.0
    # odd in alpha, peak inside the adhesion range (brush: at s = 1/4)
    a_pk = math.atan(0.25 * 3 * F_lim / k_f)
    m_pk = aligning_moment(k_M, a_pk, 6000.0, F_lim, k_f)
    assert aligning_moment(k_M, -a_pk, 6000.0, F_lim, k_f) == pytest.approx(-m_pk)
    assert abs(m_pk) > abs(aligning_moment(k_M, 0.8 * a_pk, 6000.0, F_lim, k_f))
    assert abs(m_pk) > abs(aligning_moment(k_M, 1.2 * a_pk, 6000.0, F_lim, k_f))
    assert aligning_moment(k_M, 0.01, 0.0, F_lim, k_f) == 0.0

"""Compiled kernels against closed forms and slow references."""

import math

import numpy as np
import pytest

from vehicle import _kernels as K
from vehicle.sim import TractorSim
from vehicle.terrain import SOILS, SoftSoil
from vehicle.tires import SCALE_EXPONENTS, scale_tire


def _samples(R, z0, width, n_half=K.N_HALF):
    L = 1.05 * math.sqrt(2 * R * z0)
    xs = (np.arange(2 * n_half + 1) - n_half) * (L / n_half)
    w = np.full(xs.size, L / n_half)
    w[0] = w[-1] = 0.5 * L / n_half
    wgt = w * width
    return xs, wgt


def test_soil_load_matches_bekker_closed_form():
    """Static rigid circle (radius R, width b) pressed to depth z0 into virgin Bekker soil,
    parabolic arc z(x) = z0 - x^2/2R, both halves loaded:
    W = b k_eq sqrt(2 R) z0^(n+1/2) int_{-1}^{1} (1 - s^2)^n ds,
    int = sqrt(pi) Gamma(n+1) / Gamma(n+3/2). The sampled integral of the kernel (21 points)
    is within 2 %; the horizontal force of a symmetric contact is 0."""
    soil = SOILS["clayey_loam"]
    R, b, z0 = 0.42, 0.22, 0.06
    k_eq = soil.k_eq(b)
    xs, wgt = _samples(R, z0, b)
    out = np.empty(5)
    K._soil_load(z0, z0, R, xs, wgt, np.zeros(wgt.size), k_eq, soil.n, soil.k_u, out)
    n = soil.n
    integral = math.sqrt(math.pi) * math.gamma(n + 1) / math.gamma(n + 1.5)
    W = b * k_eq * math.sqrt(2 * R) * z0 ** (n + 0.5) * integral
    assert out[0] == pytest.approx(W, rel=0.02)
    assert abs(out[2]) < 1e-9 * W
    # derivative by the kernel equals a finite difference of W
    out2 = np.empty(5)
    K._soil_load(z0 + 1e-6, z0, R, xs, wgt, np.zeros(wgt.size), k_eq, n, soil.k_u, out2)
    assert out[1] == pytest.approx((out2[0] - out[0]) / 1e-6, rel=1e-3)


def test_compaction_resistance_matches_bekker():
    """A rolling wheel: behind the bottom the soil is already at the wheel's depth z0 (its own
    rut), ahead it is virgin. The horizontal force of the pressure on the front arc is Bekker's
    compaction resistance R_c = b int_0^z0 p dz = b k_eq z0^(n+1) / (n+1), within 3 %."""
    soil = SOILS["lete_sand"]
    R, b, z0 = 0.6, 0.31, 0.03
    k_eq = soil.k_eq(b)
    xs, wgt = _samples(R, z0, b)
    sdep = np.where(xs < 0, z0 - xs ** 2 / (2 * R) + 1e-9, 0.0)
    out = np.empty(5)
    K._soil_load(z0, z0, R, xs, wgt, sdep, k_eq, soil.n, soil.k_u, out)
    Rc = b * k_eq * z0 ** (soil.n + 1) / (soil.n + 1)
    assert out[2] == pytest.approx(Rc, rel=0.03)


def test_soil_reloading_is_elastic_below_previous_depth():
    """Wong's repetitive loading: below the depth s already reached, p = k_u (z - s) until the
    virgin curve k_eq z^n; nothing above the surface, no tension."""
    k_eq, n, k_u = 3e5, 0.5, 2e7
    assert K.soil_pressure(0.05, 0.0, k_eq, n, k_u)[0] == pytest.approx(min(k_eq * 0.05 ** n,
                                                                           k_u * 0.05))
    p, dp = K.soil_pressure(0.0501, 0.05, k_eq, n, k_u)
    assert (p, dp) == pytest.approx((k_u * 1e-4, k_u))
    assert K.soil_pressure(0.2, 0.05, k_eq, n, k_u)[0] == pytest.approx(k_eq * 0.2 ** n)
    assert K.soil_pressure(0.04, 0.05, k_eq, n, k_u) == (0.0, 0.0)


def test_janosi_factor_limits():
    """1 - K/(i l)(1 - exp(-i l/K)): ~ i l/(2K) at small slip, -> 1 - K/(i l) at large."""
    assert K.janosi_factor(1e-4, 0.3, 0.025) == pytest.approx(1e-4 * 0.3 / 0.05, rel=1e-3)
    assert K.janosi_factor(1.0, 3.0, 0.025) == pytest.approx(1 - 0.025 / 3.0, rel=1e-9)


def test_interp_load_equals_numpy():
    """Linear in load, clamped: numpy.interp is the reference."""
    loads = np.array([3000.0, 6000.0, 9000.0])
    vals = np.array([1.0, 4.0, 2.0])
    for q in (0.0, 3000.0, 4500.0, 7000.0, 9000.0, 1e5):
        assert K.interp_load(loads, vals, q) == pytest.approx(np.interp(q, loads, vals))


def test_compiled_loop_equals_python_loop():
    """run_steps (mj_step1, kernel, mj_step2 in compiled code) reproduces the Python loop
    bit for bit on soft soil with steering and drive torque."""
    a = TractorSim(terrain=SoftSoil("clayey_loam"))
    b = TractorSim(terrain=SoftSoil("clayey_loam"))
    for s in (a, b):
        s.set_steer(0.1)
        s.set_drive_torque(1500.0)
    a.step(300)
    b.step_python(300)
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
    np.testing.assert_array_equal(a.ws, b.ws)
    np.testing.assert_array_equal(a.terrain.grid, b.terrain.grid)


def test_similarity_rule_scales_consistently():
    """Complete similarity at equal pressure (stress ~ 1, length ~ s, mass ~ s^3, time ~ s):
    the load scales as s^2, the static deflection F/k_tot at the scaled load as s, the sidewall
    vertical frequency sqrt(k_bz/m_b) as 1/s, and every exponent equals l + 3m + t of the
    field's SI unit (L^l M^m T^t)."""
    from rigidring.reference import hlfs

    p = hlfs().params(6000.0, 193e3, ground="rigid")
    s = 1.5
    q = scale_tire(p, s)
    assert q.condition.load == pytest.approx(6000.0 * s * s)
    assert (q.condition.load / q.in_plane.k_tot) == pytest.approx(
        s * 6000.0 / p.in_plane.k_tot, rel=1e-12)
    f = math.sqrt(p.in_plane.k_bz / p.in_plane.m_b)
    assert math.sqrt(q.in_plane.k_bz / q.in_plane.m_b) == pytest.approx(f / s, rel=1e-12)
    dims = {"kg": (0, 1, 0), "kg_m2": (2, 1, 0), "N_per_m": (0, 1, -2), "N_s_per_m": (0, 1, -1),
            "N_m_per_rad": (2, 1, -2), "N_m_s_per_rad": (2, 1, -1), "N_per_rad": (1, 1, -2),
            "N_per_unit_slip": (1, 1, -2), "m": (1, 0, 0), "1": (0, 0, 0)}
    from rigidring.params import SYMBOLS

    for name, e in SCALE_EXPONENTS.items():
        lmt = dims[SYMBOLS[name].unit]
        assert e == lmt[0] + 3 * lmt[1] + lmt[2], name

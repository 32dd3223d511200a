"""Compiled response kernels of the free-decay model extensions (flat arrays and scalars only).

Each kernel writes the displacement ``out[i]`` of a single-degree-of-freedom oscillator at the
sample times ``t[i]`` (s), starting from the state ``(x0, v0)`` at ``t[0]``. The response unit of
``x`` is the record's own (any unit); ``offset`` is the static equilibrium in that unit.
"""

from __future__ import annotations

import math

from rigidring._jit import njit_serial

__all__ = ["simulate_smooth", "simulate_coulomb"]

# Largest RK4 step as a fraction of 1/omega: phase error per cycle ~ (h omega)^4 / 120 < 1e-7.
_H_OMEGA = 0.06


@njit_serial
def _accel(u, v, omega, zeta, beta, q):
    """x'' = -2 zeta omega v - omega^2 (u + beta u^3) - q v |v|  (u = x - offset)."""
    return -2.0 * zeta * omega * v - omega * omega * (u + beta * u * u * u) - q * v * abs(v)


@njit_serial
def simulate_smooth(t, x0, v0, omega, zeta, beta, q, offset, out):
    """Viscous oscillator with cubic stiffness (Duffing) and quadratic (velocity-squared) damping.

    Integrates  u'' + 2 zeta omega u' + omega^2 (u + beta u^3) + q u'|u'| = 0,  u = x - offset,
    by classical fourth-order Runge-Kutta with sub-steps of at most 0.06/omega between samples.
    A run that escapes (softening beyond the potential barrier) is frozen at a large value so
    that a least-squares fit sees a large residual rather than NaN.

    References
    ----------
    Nayfeh A.H., Mook D.T. (1979) Nonlinear Oscillations, Wiley, ch. 4 (Duffing backbone).
    """
    n = t.shape[0]
    u = x0 - offset
    v = v0
    out[0] = x0
    limit = 1e3 * (abs(u) + abs(v) / omega + 1e-300)
    for i in range(1, n):
        span = t[i] - t[i - 1]
        m = int(math.ceil(span * omega / _H_OMEGA))
        if m < 1:
            m = 1
        h = span / m
        for _ in range(m):
            k1u = v
            k1v = _accel(u, v, omega, zeta, beta, q)
            k2u = v + 0.5 * h * k1v
            k2v = _accel(u + 0.5 * h * k1u, k2u, omega, zeta, beta, q)
            k3u = v + 0.5 * h * k2v
            k3v = _accel(u + 0.5 * h * k2u, k3u, omega, zeta, beta, q)
            k4u = v + h * k3v
            k4v = _accel(u + h * k3u, k4u, omega, zeta, beta, q)
            u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u)
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        if not (abs(u) < limit):
            for j in range(i, n):
                out[j] = offset + limit
            return
        out[i] = offset + u


@njit_serial
def simulate_coulomb(t, x0, v0, omega, zeta, d, offset, out):
    """Viscous oscillator with dry (Coulomb) friction, solved exactly half-cycle by half-cycle.

    u'' + 2 zeta omega u' + omega^2 u + omega^2 d sign(u') = 0 with u = x - offset and the
    friction displacement d = F_friction / k (same unit as x). Between velocity reversals the
    motion is a linear damped oscillation about the shifted equilibrium offset - d sign(u');
    at a reversal the mass sticks for good if |x - offset| <= d (static = kinetic friction).

    References
    ----------
    Den Hartog J.P. (1930) Forced vibrations with combined Coulomb and viscous friction,
    Trans. ASME 53, 107-115.
    """
    n = t.shape[0]
    sigma = zeta * omega
    wd = omega * math.sqrt(max(1.0 - zeta * zeta, 1e-12))
    x = x0
    v = v0
    ta = t[0]
    i = 0
    while i < n:
        # Direction of the coming motion; a mass at rest inside the dead band stays there.
        if v > 0.0:
            s = 1.0
        elif v < 0.0:
            s = -1.0
        else:
            if abs(x - offset) <= d:
                while i < n:
                    out[i] = x
                    i += 1
                return
            s = -1.0 if x > offset else 1.0
        e = offset - s * d
        u0 = x - e
        a = omega * omega * u0 + sigma * v
        b = v * wd
        theta = math.atan2(b, a) % math.pi
        if theta < 1e-12:
            theta = math.pi
        tau_end = theta / wd
        c1 = (v + sigma * u0) / wd
        while i < n and t[i] - ta < tau_end:
            tau = t[i] - ta
            out[i] = e + math.exp(-sigma * tau) * (u0 * math.cos(wd * tau)
                                                   + c1 * math.sin(wd * tau))
            i += 1
        decay = math.exp(-sigma * tau_end)
        x = e + decay * (u0 * math.cos(theta) + c1 * math.sin(theta))
        v = 0.0
        ta = ta + tau_end

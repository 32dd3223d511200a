"""Time integration of the SPH soil: symplectic Euler in two half-updates.

kick:  v^{n+1} = v^n + dt (a^n + g - c_d v^n)           (a^n from sigma^n at x^n)
drift: x^{n+1} = x^n + dt v^{n+1},  rho^{n+1} = rho^n + dt drho   (drho from v^{n+1} at x^n)

The stress is advanced between them with the velocity gradient of v^{n+1}
(:mod:`sph_constitutive`). ``c_d`` (1/s) is an optional mass-proportional damping used only to
settle a bed to rest.

References
----------
Bui, H.H., Fukagawa, R., Sako, K., Ohno, S. (2008). Int. J. Numer. Anal. Meth. Geomech. 32
(Sec. 4.5, explicit time stepping with dt <= CFL h / c).
Hairer, E., Lubich, C., Wanner, G. (2006). Geometric Numerical Integration, Sec. VI.3
(symplectic Euler).
"""

from __future__ import annotations

from rigidring._jit import njit_parallel, prange

__all__ = ["kick", "drift"]


@njit_parallel
def kick(n_real, v, dvdt, gravity, damping, dt):
    """v += dt (dvdt + gravity - damping v) for the first ``n_real`` particles; ``gravity``
    (3,) m/s^2, ``damping`` (1/s), ``dt`` (s)."""
    for i in prange(n_real):
        for a in range(3):
            v[i, a] += dt * (dvdt[i, a] + gravity[a] - damping * v[i, a])


@njit_parallel
def drift(n_real, x, v, rho, drho, dt):
    """x += dt v, rho += dt drho for the first ``n_real`` particles."""
    for i in prange(n_real):
        for a in range(3):
            x[i, a] += dt * v[i, a]
        rho[i] += dt * drho[i]

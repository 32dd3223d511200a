"""Time integration of the SPH soil: symplectic Euler in two half-updates.

kick:  v^{n+1} = v^n + dt (a^n + g - c_d v^n)           (a^n from sigma^n at x^n)
drift: x^{n+1} = x^n + dt v^{n+1},  rho^{n+1} = rho^n + dt drho   (drho from v^{n+1} at x^n)

A particle that crossed a wall face during the drift is reflected back through it with its
normal velocity reversed (an elastic particle-wall collision; the momentum change is
returned so that the wall impulse stays accounted for). The stress is advanced between them with the velocity gradient of v^{n+1}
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

__all__ = ["kick", "drift", "reflect_at_walls"]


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


@njit_parallel
def reflect_at_walls(n_real, x, v, m, lo, hi, wall_lo, wall_hi, impulse):
    """Reflect particles that left the box through a wall face back inside, reversing their
    normal velocity; ``impulse`` (n, 3) receives each particle's momentum change (N s).
    ``lo``, ``hi`` (3,) m; ``wall_lo``, ``wall_hi`` (3,) int 0/1."""
    for i in prange(n_real):
        for a in range(3):
            impulse[i, a] = 0.0
            if wall_lo[a] != 0 and x[i, a] < lo[a]:
                x[i, a] = 2.0 * lo[a] - x[i, a]
                if v[i, a] < 0.0:
                    impulse[i, a] = -2.0 * m[i] * v[i, a]
                    v[i, a] = -v[i, a]
            elif wall_hi[a] != 0 and x[i, a] > hi[a]:
                x[i, a] = 2.0 * hi[a] - x[i, a]
                if v[i, a] > 0.0:
                    impulse[i, a] = -2.0 * m[i] * v[i, a]
                    v[i, a] = -v[i, a]

"""Penalty contact between soil particles and rigid tools (a flat circular plate).

A particle of the soil is a sphere of radius d0 = dp / 2 (the contact thickness). It touches
the plate's flat bottom face at height z_b when it lies under the plate (horizontal distance
from the axis < R) and its centre is above z_b - d0 (and below the plate's top, z_b + height).
The penetration delta = z_i - (z_b - d0) > 0 gives a normal force on the particle

    f_i = -(k delta + c (v_i^z - v_plate)),  clipped to f_i <= 0 (the plate only pushes),

with penalty stiffness k (N/m) and damping c (N s/m). The plate is frictionless. The force the
plate receives is -sum_i f_i (summed by the caller, in a fixed order).

References
----------
Wriggers, P. (2006). Computational Contact Mechanics, 2nd ed., Springer, Sec. 2.1 and 6.3
(penalty method).
"""

from __future__ import annotations

from rigidring._jit import njit_parallel, prange

__all__ = ["plate_contact", "wall_contact"]


@njit_parallel
def plate_contact(n_real, x, v, m, cx, cy, radius, z_bottom, height, v_plate, d0, k, c,
                  dvdt, force_z):
    """Add the plate's penalty force to ``dvdt`` (m/s^2) of the first ``n_real`` particles and
    write each particle's vertical contact force (N, <= 0) into ``force_z``. ``cx``, ``cy``
    axis position (m); ``radius`` R (m); ``z_bottom`` bottom face (m); ``height`` (m);
    ``v_plate`` vertical plate velocity (m/s); ``d0`` contact thickness (m); ``k`` (N/m);
    ``c`` (N s/m)."""
    r2 = radius * radius
    for i in prange(n_real):
        force_z[i] = 0.0
        dx = x[i, 0] - cx
        dy = x[i, 1] - cy
        if dx * dx + dy * dy >= r2:
            continue
        delta = x[i, 2] - (z_bottom - d0)
        if delta <= 0.0 or x[i, 2] > z_bottom + height:
            continue
        f = -(k * delta + c * (v[i, 2] - v_plate))
        if f > 0.0:
            f = 0.0
        force_z[i] = f
        dvdt[i, 2] += f / m[i]


@njit_parallel
def wall_contact(n_real, x, v, m, axis, position, side, range_axis, range_lo, range_hi,
                 v_wall, d0, k, c, dvdt, force):
    """Penalty contact with a rigid plane ``x[axis] = position`` (m) that keeps the soil on
    the side ``side`` (+1: soil at larger coordinates, -1: smaller), for the particles whose
    coordinate along ``range_axis`` lies in [``range_lo``, ``range_hi``) (m). The penetration
    delta = side (position - x[axis]) + d0 > 0 gives the normal force
    side (k delta - c (v[axis] - v_wall[axis])), clipped so that the wall only pushes; it is
    added to ``dvdt`` and written to ``force`` (n,) (N, along ``axis``)."""
    for i in prange(n_real):
        force[i] = 0.0
        s = x[i, range_axis]
        if s < range_lo or s >= range_hi:
            continue
        delta = side * (position - x[i, axis]) + d0
        if delta <= 0.0:
            continue
        f = k * delta - side * c * (v[i, axis] - v_wall[axis])
        if f < 0.0:
            f = 0.0
        f *= side
        force[i] = f
        dvdt[i, axis] += f / m[i]

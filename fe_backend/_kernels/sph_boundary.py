"""Rigid box walls of the SPH soil by mirror (ghost) particles.

Each soil particle near a wall face gets a ghost mirrored through that face (and through the
edges and the corner where several faces are near: up to 7 ghosts; in a box thinner than
twice the reach a particle can be near both faces of one axis and is mirrored through each:
up to 26). "Near" is closer than ``reach - d_min`` (m), ``reach`` the neighbour search radius 2 h + skin and ``d_min`` the
distance of the soil particle closest to that face at the build: a ghost of a parent at
``d_p`` is at least ``d_p + d_min`` from every soil particle, and until the next build
(no particle moves more than skin / 2) at least ``d_p + d_min - skin``; so a ghost with
``d_p >= reach - d_min`` never enters the kernel support 2 h of a soil particle, contributes
to no sum, and is not made. On a lattice bed (``d_min`` = dp / 2) this drops the ghost layer
that only ever sits in the skin shell (coarse coupled bed, dp 40 mm, h 48 mm, skin 12 mm:
4122 -> 2652 ghosts for 2520 soil particles). Results are bit-identical with and without the
dropped ghosts: the in-support pairs of every row, and their order, are unchanged. A ghost
carries its parent's mass and density, the parent's velocity reflected (free-slip face: normal
component reversed; no-slip face: all components reversed, v_g = 2 v_wall - v with v_wall = 0, and the
shear stresses across that face kept, not mirrored, so the wall carries shear traction),
and the parent's stress reflected (R sigma R, R the reflection), with the normal stress
continued linearly through the wall by the body force so that a column at rest is in
equilibrium up to the wall: sigma_g^{aa} = sigma^{aa} - rho g^a (x_g^a - x^a)
(the stress form of Adami et al. 2012, Eq. 27, for a wall at rest).

A ghost's code packs, for axes 0, 1, 2, a digit 0 (not mirrored), 1 (mirrored through the
low face), 2 (through the high face): code = c_0 + 3 c_1 + 9 c_2.

References
----------
Libersky, L.D., Petschek, A.G., Carney, T.C., Hipp, J.R., Allahdadi, F.A. (1993). High strain
Lagrangian hydrodynamics. J. Comput. Phys. 109, 67-75 (ghost particles).
Adami, S., Hu, X.Y., Adams, N.A. (2012). A generalized wall boundary condition for smoothed
particle hydrodynamics. J. Comput. Phys. 231, 7057-7075.
"""

from __future__ import annotations

import numpy as np

from rigidring._jit import njit_parallel, njit_serial, prange

__all__ = ["make_ghosts", "face_reach", "update_ghosts", "update_sources", "update_ghost_velocities"]


@njit_serial
def _near_axis(xa, lo, hi, wall_lo, wall_hi, reach_lo, reach_hi):
    """Bit 0: near the low wall, bit 1: near the high wall, for one axis (both in a box
    thinner than twice the reach)."""
    flags = 0
    if wall_lo != 0 and xa - lo < reach_lo:
        flags |= 1
    if wall_hi != 0 and hi - xa < reach_hi:
        flags |= 2
    return flags


@njit_serial
def _near(x, i, lo, hi, wall_lo, wall_hi, reach_lo, reach_hi):
    """Per axis (a 3-tuple): the :func:`_near_axis` flags."""
    return (_near_axis(x[i, 0], lo[0], hi[0], wall_lo[0], wall_hi[0], reach_lo[0],
                       reach_hi[0]),
            _near_axis(x[i, 1], lo[1], hi[1], wall_lo[1], wall_hi[1], reach_lo[1],
                       reach_hi[1]),
            _near_axis(x[i, 2], lo[2], hi[2], wall_lo[2], wall_hi[2], reach_lo[2],
                       reach_hi[2]))


@njit_serial
def _images(flags):
    """Mirror choices of one axis: 1 (itself) plus one per near face."""
    return 1 + (flags & 1) + (flags >> 1)


@njit_serial
def _digit(flags, j):
    """The j-th mirror choice of one axis (0 itself, 1 low face, 2 high face), in that order
    over the faces that are near."""
    if j == 0:
        return 0
    if j == 1 and (flags & 1):
        return 1
    return 2


@njit_serial
def face_reach(x, n_real, lo, hi, reach):
    """Mirror distance (m) of each face, ``(reach_lo, reach_hi)`` (3,) each: ``reach``
    minus the distance of the closest of the first ``n_real`` particles to that face (not
    less than 0), so that no ghost is made that can never come within ``reach - skin`` of a
    soil particle before the next build (see the module docstring)."""
    d_lo = np.full(3, np.inf)
    d_hi = np.full(3, np.inf)
    for i in range(n_real):
        for a in range(3):
            d_lo[a] = min(d_lo[a], x[i, a] - lo[a])
            d_hi[a] = min(d_hi[a], hi[a] - x[i, a])
    reach_lo = np.empty(3)
    reach_hi = np.empty(3)
    for a in range(3):
        reach_lo[a] = reach - max(min(d_lo[a], reach), 0.0)
        reach_hi[a] = reach - max(min(d_hi[a], reach), 0.0)
    return reach_lo, reach_hi


@njit_serial
def make_ghosts(x, n_real, lo, hi, wall_lo, wall_hi, reach):
    """Ghost parents (int64) and codes (int64) of the first ``n_real`` particles of ``x``,
    in parent order. ``lo``, ``hi`` (3,) m box corners; ``wall_lo``, ``wall_hi`` (3,) int 0/1
    face present; ``reach`` (m) the neighbour search radius (2 h + skin): a face is mirrored
    for the particles closer to it than ``reach`` minus the smallest distance of a soil
    particle to it (:func:`face_reach`)."""
    reach_lo, reach_hi = face_reach(x, n_real, lo, hi, reach)
    total = 0
    for i in range(n_real):
        f0, f1, f2 = _near(x, i, lo, hi, wall_lo, wall_hi, reach_lo, reach_hi)
        total += _images(f0) * _images(f1) * _images(f2) - 1
    parent = np.empty(total, dtype=np.int64)
    code = np.empty(total, dtype=np.int64)
    g = 0
    for i in range(n_real):
        f0, f1, f2 = _near(x, i, lo, hi, wall_lo, wall_hi, reach_lo, reach_hi)
        if f0 == 0 and f1 == 0 and f2 == 0:
            continue
        # axis 0 varies fastest: with one near face per axis the order is x, y, xy, z, xz,
        # yz, xyz as before
        for j2 in range(_images(f2)):
            for j1 in range(_images(f1)):
                for j0 in range(_images(f0)):
                    c = _digit(f0, j0) + 3 * _digit(f1, j1) + 9 * _digit(f2, j2)
                    if c == 0:
                        continue
                    parent[g] = i
                    code[g] = c
                    g += 1
    return parent, code


@njit_serial
def _ghost_row(g, n_real, parent, code, x, v, m, rho, sigma, lo, hi, noslip_lo, noslip_hi,
               gravity):
    """Write ghost ``n_real + g`` from its parent (see the module docstring)."""
    i = parent[g]
    k = n_real + g
    c = code[g]
    for a in range(3):
        x[k, a] = x[i, a]
        v[k, a] = v[i, a]
    for q in range(6):
        sigma[k, q] = sigma[i, q]
    m[k] = m[i]
    rho[k] = rho[i]
    noslip = False
    for a in range(3):
        d = c % 3
        c //= 3
        if d == 0:
            continue
        wall = lo[a] if d == 1 else hi[a]
        x[k, a] = 2.0 * wall - x[i, a]
        v[k, a] = -v[k, a]
        face_noslip = (d == 1 and noslip_lo[a] != 0) or (d == 2 and noslip_hi[a] != 0)
        if face_noslip:
            noslip = True
        # A free-slip mirror flips the shear components with exactly one index a (the
        # reflected tensor R sigma R^T). A no-slip ghost extends the velocity antisymmetrically
        # (v -> -v), so the shear strain rate across the face, and with it the shear stress, is
        # symmetric: keeping its sign is what lets the wall carry shear traction.
        if not face_noslip:
            if a == 0:
                sigma[k, 3] = -sigma[k, 3]
                sigma[k, 4] = -sigma[k, 4]
            elif a == 1:
                sigma[k, 3] = -sigma[k, 3]
                sigma[k, 5] = -sigma[k, 5]
            else:
                sigma[k, 4] = -sigma[k, 4]
                sigma[k, 5] = -sigma[k, 5]
        sigma[k, a] -= rho[i] * gravity[a] * (x[k, a] - x[i, a])
    if noslip:
        for a in range(3):
            v[k, a] = -v[i, a]


@njit_parallel
def update_ghosts(n_real, parent, code, x, v, m, rho, sigma, lo, hi, noslip_lo, noslip_hi,
                  gravity):
    """Write ghosts ``n_real + g`` of ``x``, ``v``, ``m``, ``rho``, ``sigma`` from their parents
    (see the module docstring). ``gravity`` (3,) m/s^2."""
    for g in prange(parent.shape[0]):
        _ghost_row(g, n_real, parent, code, x, v, m, rho, sigma, lo, hi, noslip_lo,
                   noslip_hi, gravity)


@njit_parallel
def update_sources(n_real, parent, code, x, v, m, rho, sigma, lo, hi, noslip_lo, noslip_hi,
                   gravity, sig_r, vol):
    """:func:`update_ghosts` and, for every particle (soil and ghost), ``sig_r`` = sigma /
    rho^2 (n, 6) Pa m^6/kg^2 (the stress term of the momentum equation, formed once per
    particle instead of once per pair) and ``vol`` = m/rho (m^3), in one parallel loop."""
    n_all = n_real + parent.shape[0]
    for k in prange(n_all):
        if k >= n_real:
            _ghost_row(k - n_real, n_real, parent, code, x, v, m, rho, sigma, lo, hi,
                       noslip_lo, noslip_hi, gravity)
        r2 = 1.0 / (rho[k] * rho[k])
        for q in range(6):
            sig_r[k, q] = sigma[k, q] * r2
        vol[k] = m[k] / rho[k]


@njit_parallel
def update_ghost_velocities(n_real, parent, code, v, noslip_lo, noslip_hi):
    """Only the ghosts' velocities from their parents' (positions and stresses unchanged), as
    in :func:`update_ghosts`."""
    for g in prange(parent.shape[0]):
        i = parent[g]
        k = n_real + g
        c = code[g]
        noslip = False
        for a in range(3):
            v[k, a] = v[i, a]
        for a in range(3):
            d = c % 3
            c //= 3
            if d == 0:
                continue
            v[k, a] = -v[k, a]
            if (d == 1 and noslip_lo[a] != 0) or (d == 2 and noslip_hi[a] != 0):
                noslip = True
        if noslip:
            for a in range(3):
                v[k, a] = -v[i, a]

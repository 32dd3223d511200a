"""Race-free assembly of per-element nodal forces, and the explicit central-difference update.

Element kernels write the force on each of their nodes into their own slot
``fe[e, a, :]``; :func:`gather_forces` then sums, for each node, the slots listed in a
node-to-slot map (CSR: ``ptr``, ``slot`` with ``slot = e * nodes_per_element + a``). Each node
is written by one thread only, and the summation order is fixed, so results do not depend on
the thread count.

References
----------
Belytschko, T., Liu, W. K. and Moran, B. (2000). Nonlinear Finite Elements for Continua and
Structures, Wiley, sec. 6.2 (central difference with lumped mass, box 6.1).
"""

from __future__ import annotations

from .._jit import njit_parallel, njit_serial, prange


@njit_parallel
def gather_forces(fe_flat, ptr, slot, sign, f):
    """``f[n] += sign * sum_{s in slot[ptr[n]:ptr[n+1]]} fe_flat[s]``.

    Parameters
    ----------
    fe_flat : (n_slots, 3) float64, N
        Per-element node forces, flattened (``fe.reshape(-1, 3)``).
    ptr : (n_nodes + 1,) int64
    slot : (n_slots,) int64
    sign : float
        ``+1`` for external loads, ``-1`` for internal forces.
    f : (n_nodes, 3) float64, N (in/out)
    """
    for n in prange(ptr.shape[0] - 1):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for k in range(ptr[n], ptr[n + 1]):
            s = slot[k]
            s0 += fe_flat[s, 0]
            s1 += fe_flat[s, 1]
            s2 += fe_flat[s, 2]
        f[n, 0] += sign * s0
        f[n, 1] += sign * s1
        f[n, 2] += sign * s2


@njit_parallel
def central_difference_update(x, v, f_ext, f_int, f_con, inv_mass, mass, alpha, free, dt, out):
    """One central-difference step of the free nodes with mass-proportional damping.

    ``m (v+ - v-)/dt = f - alpha m (v+ + v-)/2`` and ``x += dt v+``, i.e.
    ``v+ = ((1 - alpha dt/2) v- + dt f/m) / (1 + alpha dt/2)`` with
    ``f = f_ext - f_int + f_con``. Multiplying by ``vbar = (v+ + v-)/2`` gives the discrete
    energy identity ``dKE = dt f.vbar - dt alpha m vbar^2`` that the solver's balance uses.

    Parameters
    ----------
    x, v : (n_nodes, 3) float64, m and m/s (in/out)
        Positions at step n (-> n+1) and velocities at n-1/2 (-> n+1/2).
    f_ext, f_int, f_con : (n_nodes, 3) float64, N
        External load, internal (element) force and contact force at step n.
    inv_mass, mass : (n_nodes,) float64, 1/kg and kg
    alpha : (n_nodes,) float64, 1/s
        Mass-proportional damping coefficient ``alpha = 2 zeta omega``.
    free : (n_nodes, 3) bool
        Degrees of freedom integrated here (others are set by the caller).
    dt : float, s
    out : (5,) float64, J (out)
        Over the free dofs: work of ``f_ext``, of ``f_int`` (as ``f_int . dx``), of
        ``f_con`` during the step, energy dissipated by damping, and
        ``f_int . (x^(n+1) - x^n) / 2``, the increment that carries the stored energy from
        step n to n+1/2 (where the accumulated work and the kinetic energy are known).

    Returns
    -------
    float
        Kinetic energy (J) of the free dofs at n+1/2.
    """
    wext = 0.0
    wint = 0.0
    wcon = 0.0
    diss = 0.0
    half = 0.0
    kin = 0.0
    for n in prange(x.shape[0]):
        h = 0.5 * alpha[n] * dt
        for i in range(3):
            if free[n, i]:
                vm = v[n, i]
                fn = f_ext[n, i] - f_int[n, i] + f_con[n, i]
                vp = ((1.0 - h) * vm + dt * fn * inv_mass[n]) / (1.0 + h)
                dx = 0.5 * dt * (vm + vp)
                wext += f_ext[n, i] * dx
                wint += f_int[n, i] * dx
                wcon += f_con[n, i] * dx
                diss += alpha[n] * mass[n] * dx * dx / dt
                kin += 0.5 * mass[n] * vp * vp
                half += 0.5 * dt * f_int[n, i] * vp
                v[n, i] = vp
                x[n, i] += dt * vp
    out[0] = wext
    out[1] = wint
    out[2] = wcon
    out[3] = diss
    out[4] = half
    return kin


@njit_parallel
def power_of(f, v, mask):
    """``sum f . v`` over the dofs where ``mask`` is true (W)."""
    s = 0.0
    for n in prange(f.shape[0]):
        for i in range(3):
            if mask[n, i]:
                s += f[n, i] * v[n, i]
    return s


@njit_serial
def rigid_body_resultants(x, f_ext, f_int, f_con, nodes, c, out):
    """Force and moment about ``c`` (m) of the node forces on the tied ``nodes``.

    ``out`` (3, 6) (N, N m, out): rows external, internal (as ``-f_int``: the force the
    elements exert), contact; columns force x, y, z then moment x, y, z.
    """
    for r in range(3):
        for k in range(6):
            out[r, k] = 0.0
    for k in range(nodes.shape[0]):
        n = nodes[k]
        rx = x[n, 0] - c[0]
        ry = x[n, 1] - c[1]
        rz = x[n, 2] - c[2]
        for r in range(3):
            if r == 0:
                fx, fy, fz = f_ext[n, 0], f_ext[n, 1], f_ext[n, 2]
            elif r == 1:
                fx, fy, fz = -f_int[n, 0], -f_int[n, 1], -f_int[n, 2]
            else:
                fx, fy, fz = f_con[n, 0], f_con[n, 1], f_con[n, 2]
            out[r, 0] += fx
            out[r, 1] += fy
            out[r, 2] += fz
            out[r, 3] += ry * fz - rz * fy
            out[r, 4] += rz * fx - rx * fz
            out[r, 5] += rx * fy - ry * fx


@njit_serial
def rigid_body_place(x, v, nodes, r0, R, c, vc, w):
    """Tied nodes follow the body: ``x = c + R r0``, ``v = v_c + w x (R r0)``."""
    for k in range(nodes.shape[0]):
        n = nodes[k]
        a0 = R[0, 0] * r0[k, 0] + R[0, 1] * r0[k, 1] + R[0, 2] * r0[k, 2]
        a1 = R[1, 0] * r0[k, 0] + R[1, 1] * r0[k, 1] + R[1, 2] * r0[k, 2]
        a2 = R[2, 0] * r0[k, 0] + R[2, 1] * r0[k, 1] + R[2, 2] * r0[k, 2]
        x[n, 0] = c[0] + a0
        x[n, 1] = c[1] + a1
        x[n, 2] = c[2] + a2
        v[n, 0] = vc[0] + w[1] * a2 - w[2] * a1
        v[n, 1] = vc[1] + w[2] * a0 - w[0] * a2
        v[n, 2] = vc[2] + w[0] * a1 - w[1] * a0

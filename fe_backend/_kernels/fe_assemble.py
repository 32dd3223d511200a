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

import numpy as np

from rigidring._jit import njit_inline

from .._jit import njit_parallel, njit_serial, prange


@njit_inline
def csr_sum(ptr, rows, n):
    """``sum_{j = ptr[n]}^{ptr[n+1]-1} rows[j]`` (3 floats) in row order: the sum of node
    ``n``'s slots when they are the contiguous rows ``ptr[n]:ptr[n+1]`` of ``rows``
    (n_rows, 3) (the fused step's node-ordered slot layout)."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for j in range(ptr[n], ptr[n + 1]):
        s0 += rows[j, 0]
        s1 += rows[j, 1]
        s2 += rows[j, 2]
    return s0, s1, s2


@njit_inline
def csr_sum_indirect(ptr, slot, rows, n):
    """``sum_{j = ptr[n]}^{ptr[n+1]-1} rows[slot[j]]`` (3 floats) in map order: the sum of
    node ``n``'s slots through the node-to-slot map ``ptr``, ``slot`` (CSR)."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for j in range(ptr[n], ptr[n + 1]):
        s = slot[j]
        s0 += rows[s, 0]
        s1 += rows[s, 1]
        s2 += rows[s, 2]
    return s0, s1, s2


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
        s0, s1, s2 = csr_sum_indirect(ptr, slot, fe_flat, n)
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


@njit_serial
def _solve_small(A, b, idx, m, out):
    """Solve ``A[idx][:, idx] y = b`` (first ``m`` entries of ``idx``, m <= 3) by Gaussian
    elimination with partial pivoting; ``y`` goes into ``out[idx[k]]``."""
    M = np.empty((3, 4))
    for r in range(m):
        for c in range(m):
            M[r, c] = A[idx[r], idx[c]]
        M[r, 3] = b[r]
    for col in range(m):
        piv = col
        for r in range(col + 1, m):
            if abs(M[r, col]) > abs(M[piv, col]):
                piv = r
        if piv != col:
            for c in range(4):
                tmp = M[col, c]
                M[col, c] = M[piv, c]
                M[piv, c] = tmp
        for r in range(col + 1, m):
            fct = M[r, col] / M[col, col]
            for c in range(col, 4):
                M[r, c] -= fct * M[col, c]
    for r in range(m - 1, -1, -1):
        s = M[r, 3]
        for c in range(r + 1, m):
            s -= M[r, c] * out[idx[c]]
        out[idx[r]] = s / M[r, r]


@njit_serial
def rigid_body_advance(x, v, f_ext, f_int, f_con, nodes, r0, inertia0, offset0, fixed, masses,
                       g, load, presc, c, vb, w, L, R, rot, res, spindle, acc, dt):
    """One central-difference step of the rigid body (the rim) and its tied nodes.

    Newton for the translation, ``m (v+ - v-) = dt F``, and the angular momentum for the
    rotation, ``L+ = L- + dt M`` with ``omega+ = I(R)^-1 L+``, ``I(R) = R I0 R^T``; the
    prescribed components take ``presc`` and their reactions are the forces and moments that
    impose them. The attitude is updated by the rotation ``dt omega+`` (Rodrigues), the tied
    nodes are placed rigidly.

    Parameters
    ----------
    x, v, f_ext, f_int, f_con : (n_nodes, 3) float64 (m, m/s, N)
        Node state and the forces of the step (``v`` and ``x`` of the tied nodes are set).
    nodes : (n_tied,) int64
    r0 : (n_tied, 3) float64, m
        Tied node positions relative to the mass centre at t = 0.
    inertia0 : (3, 3) float64, kg m^2
        Inertia about the mass centre at t = 0 (body and tied nodes).
    offset0 : (3,) float64, m
        Wheel centre minus mass centre at t = 0.
    fixed : (6,) bool
        Prescribed dofs (x, y, z, rx, ry, rz).
    masses : (2,) float64, kg
        Total mass (body + tied nodes) and the body's own mass.
    g : (3,) float64, m/s^2
    load, presc : (6,) float64 (N, N m; m/s, rad/s)
        Spindle load of the step and the prescribed velocity at ``t + dt/2``.
    c, vb, w, L : (3,) float64 (in/out)
        Mass centre (m), velocity (m/s), angular velocity (rad/s) and angular momentum
        (kg m^2/s).
    R : (3, 3) float64 (in/out)
        Attitude.
    rot : (3,) float64, rad (in/out)
        Accumulated rotation vector (small-angle sum).
    res : (3, 6) float64 (work array); spindle : (6,) float64, N and N m (out)
        Force and moment the tire exerts on the rim.
    acc : (7,) float64, J (in/out)
        Energy sums of the solver: ``acc[0]`` external work, ``[1]`` internal work, ``[2]``
        contact work, ``[4]`` reaction work, ``[5]`` the n -> n+1/2 stored-energy increment,
        ``[6]`` kinetic energy (the body's is added).
    dt : float, s
    """
    rigid_body_resultants(x, f_ext, f_int, f_con, nodes, c, res)
    M = masses[0]
    mb = masses[1]
    arm = np.empty(3)
    for i in range(3):
        arm[i] = R[i, 0] * offset0[0] + R[i, 1] * offset0[1] + R[i, 2] * offset0[2]
    Fe = np.empty(3)
    Me = np.empty(3)
    for i in range(3):
        Fe[i] = (res[0, i] + mb * g[i]) + load[i]
    mg0, mg1, mg2 = mb * g[0], mb * g[1], mb * g[2]
    Me[0] = ((res[0, 3] + (arm[1] * mg2 - arm[2] * mg1)) + load[3]
             + (arm[1] * load[2] - arm[2] * load[1]))
    Me[1] = ((res[0, 4] + (arm[2] * mg0 - arm[0] * mg2)) + load[4]
             + (arm[2] * load[0] - arm[0] * load[2]))
    Me[2] = ((res[0, 5] + (arm[0] * mg1 - arm[1] * mg0)) + load[5]
             + (arm[0] * load[1] - arm[1] * load[0]))
    F = np.empty(3)
    Mo = np.empty(3)
    for i in range(3):
        F[i] = Fe[i] + res[1, i] + res[2, i]
        Mo[i] = Me[i] + res[1, 3 + i] + res[2, 3 + i]
    for k in range(6):
        spindle[k] = res[0, k] + res[1, k] + res[2, k]
    v_old = vb.copy()
    w_old = w.copy()
    v_new = np.empty(3)
    Rr = np.empty(3)
    for i in range(3):
        v_new[i] = v_old[i] + dt * F[i] / M
        if fixed[i]:
            v_new[i] = presc[i]
        Rr[i] = M * (v_new[i] - v_old[i]) / dt - F[i]
    # I_w = R I0 R^T
    Iw = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            s = 0.0
            for a in range(3):
                ra = 0.0
                for b in range(3):
                    ra += R[i, b] * inertia0[b, a]
                s += ra * R[j, a]
            Iw[i, j] = s
    Lt = np.empty(3)
    for i in range(3):
        Lt[i] = L[i] + dt * Mo[i]
    w_new = np.empty(3)
    idx = np.empty(3, dtype=np.int64)
    m = 0
    for i in range(3):
        if fixed[3 + i]:
            w_new[i] = presc[3 + i]
        else:
            idx[m] = i
            m += 1
    if m > 0:
        rhs = np.empty(3)
        for r in range(m):
            s = Lt[idx[r]]
            for j in range(3):
                if fixed[3 + j]:
                    s -= Iw[idx[r], j] * w_new[j]
            rhs[r] = s
        _solve_small(Iw, rhs, idx, m, w_new)
    L_new = np.empty(3)
    for i in range(3):
        L_new[i] = Iw[i, 0] * w_new[0] + Iw[i, 1] * w_new[1] + Iw[i, 2] * w_new[2]
    e_ext = 0.0
    e_int = 0.0
    e_con = 0.0
    e_rea = 0.0
    e_half = 0.0
    for i in range(3):
        vbar = 0.5 * (v_old[i] + v_new[i])
        wbar = 0.5 * (w_old[i] + w_new[i])
        Mr = (L_new[i] - Lt[i]) / dt
        e_ext += Fe[i] * vbar + Me[i] * wbar
        e_int += res[1, i] * vbar + res[1, 3 + i] * wbar
        e_con += res[2, i] * vbar + res[2, 3 + i] * wbar
        e_rea += Rr[i] * vbar + Mr * wbar
        e_half += res[1, i] * v_new[i] + res[1, 3 + i] * w_new[i]
    acc[0] += dt * e_ext
    acc[1] -= dt * e_int
    acc[2] += dt * e_con
    acc[4] += dt * e_rea
    acc[5] -= 0.5 * dt * e_half
    for i in range(3):
        vb[i] = v_new[i]
        w[i] = w_new[i]
        L[i] = L_new[i]
        c[i] += dt * v_new[i]
    if w_new[0] != 0.0 or w_new[1] != 0.0 or w_new[2] != 0.0:
        p0, p1, p2 = dt * w_new[0], dt * w_new[1], dt * w_new[2]
        th = np.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        if th >= 1e-300:
            k0, k1, k2 = p0 / th, p1 / th, p2 / th
            K = np.zeros((3, 3))
            K[0, 1] = -k2
            K[0, 2] = k1
            K[1, 0] = k2
            K[1, 2] = -k0
            K[2, 0] = -k1
            K[2, 1] = k0
            sn = np.sin(th)
            cs = 1.0 - np.cos(th)
            Q = np.empty((3, 3))
            for i in range(3):
                for j in range(3):
                    kk = K[i, 0] * K[0, j] + K[i, 1] * K[1, j] + K[i, 2] * K[2, j]
                    Q[i, j] = (1.0 if i == j else 0.0) + sn * K[i, j] + cs * kk
            Rn = np.empty((3, 3))
            for i in range(3):
                for j in range(3):
                    Rn[i, j] = Q[i, 0] * R[0, j] + Q[i, 1] * R[1, j] + Q[i, 2] * R[2, j]
            for i in range(3):
                for j in range(3):
                    R[i, j] = Rn[i, j]
        for i in range(3):
            rot[i] += dt * w_new[i]
    rigid_body_place(x, v, nodes, r0, R, c, v_new, w_new)
    ke = 0.0
    for i in range(3):
        ke += 0.5 * M * v_new[i] * v_new[i]
    acc[6] += ke + 0.5 * (w_new[0] * L_new[0] + w_new[1] * L_new[1] + w_new[2] * L_new[2])

"""Fused explicit step of the FE tire: many central-difference steps in one compiled call.

Each step runs, in two parallel phases and one serial part:

A. producers, over a fixed partition of every kind of work: one-point hexahedra (in SIMD
   batches of :data:`fe_backend._kernels.fe_hex.LANES` elements), selectively integrated
   hexahedra, membrane forces, follower-pressure faces and node-to-rigid-surface contact
   slots, each writing only its own slots (``fe[e, a, :]``, ``cf[k, :]``);
B. nodes, over a fixed partition of the nodes: gather of the slots through the node-to-slot
   maps (internal, pressure, contact), gravity, held external and coupling forces, and the
   central-difference update with mass-proportional damping and its energy increments;
C. serial: the partition sums of the energy increments (in partition order), the rigid
   body (rim) step, the motion of the rigid surfaces.

The partitions do not depend on the thread count (``PARTS`` parts, shared among the threads),
and every slot and node is written by one iteration only, so the state and the energy sums
are bit-identical for any number of threads. Time-dependent inputs (pressure, rim load and
prescribed velocity, surface velocities) come tabulated per step from the caller, so no
Python runs between the steps of a call.

References
----------
Belytschko, T., Liu, W. K. and Moran, B. (2000). Nonlinear Finite Elements for Continua and
Structures, Wiley, box 6.1 (central difference with lumped mass) and sec. 6.2.3 (energy
balance).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit_parallel, njit_serial, prange
from .fe_assemble import csr_sum, csr_sum_indirect, rigid_body_advance
from .fe_contact import drum_slot, plane_slot
from .fe_hex import (LANES, LANES_ROWS, SCRATCH_SHAPE, hex_element_selective,
                     hex_one_point_lanes)
from .fe_membrane import pressure_range, tri_range

#: Number of parts each kind of work is cut into (shared among the threads; fixed so that the
#: energy sums do not depend on the thread count).
PARTS = 8

PLANE = 0
DRUM = 1


def bounds(n: int, parts: int = PARTS) -> np.ndarray:
    """``parts + 1`` bounds cutting ``range(n)`` into nearly equal contiguous parts."""
    return (np.arange(parts + 1, dtype=np.int64) * n) // parts


@njit_serial
def contact_range(k0, k1, x, v, c_node, c_surf, c_kind, c_par, vel_tab, geo, c_mu, c_kn, c_cn,
                  c_kt, dt, c_ft, c_gap, c_f, c_e):
    """Contact slots ``k0:k1`` against their rigid surfaces (``PLANE``: :func:`plane_slot`,
    ``DRUM``: :func:`drum_slot`), with the surface velocities ``vel_tab`` (n_surf, 3) of the
    step and the drums' cleat centres ``geo`` (n_surf, 2) (m)."""
    for k in range(k0, k1):
        s = c_surf[k]
        vel = vel_tab[s]
        if c_kind[s] == PLANE:
            c_e[k] = plane_slot(k, c_node[k], x, v, c_par[s, 0:3], c_par[s, 3:6], vel, c_kn,
                                c_cn, c_kt, c_mu[s], dt, c_ft, c_gap, c_f)
        else:
            c_e[k] = drum_slot(k, c_node[k], x, v, c_par[s, 0], c_par[s, 2], c_par[s, 3],
                               vel[0], geo[s, 0], geo[s, 1], c_par[s, 5], c_kn, c_cn, c_kt,
                               c_mu[s], dt, c_ft, c_gap, c_f)


@njit_serial
def nodes_range(n0, n1, x, v, f_int, f_ext, f_con, inv_mass, mass, phys_mass, alpha, free, g0,
                g1, g2, grav, use_ext, use_con, p, hfe, h_ptr, tfe, t_ptr, pfe, p_ptr, c_f,
                c_ptr, c_slot, py_ext, py_con, dt, out):
    """Phase B on the nodes ``n0:n1``: gather of the slots (internal, pressure, contact),
    gravity, held forces, the central-difference update with mass-proportional damping, and
    the energy increments of the part into ``out`` (6,) (J: external, internal and contact
    work, damping dissipation, the stored-energy half-step increment, kinetic energy)."""
    wext = 0.0
    wint = 0.0
    wcon = 0.0
    diss = 0.0
    half = 0.0
    kin = 0.0
    for n in range(n0, n1):
        i0, i1, i2 = csr_sum(h_ptr, hfe, n)
        s0, s1, s2 = csr_sum(t_ptr, tfe, n)
        i0 += s0
        i1 += s1
        i2 += s2
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        if p != 0.0:
            e0, e1, e2 = csr_sum(p_ptr, pfe, n)
        if grav:
            pm = phys_mass[n]
            e0 += pm * g0
            e1 += pm * g1
            e2 += pm * g2
        if use_ext:
            e0 += py_ext[n, 0]
            e1 += py_ext[n, 1]
            e2 += py_ext[n, 2]
        c0, c1, c2 = csr_sum_indirect(c_ptr, c_slot, c_f, n)
        if use_con:
            c0 += py_con[n, 0]
            c1 += py_con[n, 1]
            c2 += py_con[n, 2]
        f_int[n, 0] = i0
        f_int[n, 1] = i1
        f_int[n, 2] = i2
        f_ext[n, 0] = e0
        f_ext[n, 1] = e1
        f_ext[n, 2] = e2
        f_con[n, 0] = c0
        f_con[n, 1] = c1
        f_con[n, 2] = c2
        h = 0.5 * alpha[n] * dt
        for i in range(3):
            if free[n, i]:
                vm = v[n, i]
                fe_i = f_ext[n, i]
                fi_i = f_int[n, i]
                fc_i = f_con[n, i]
                fn = fe_i - fi_i + fc_i
                vp = ((1.0 - h) * vm + dt * fn * inv_mass[n]) / (1.0 + h)
                dx = 0.5 * dt * (vm + vp)
                wext += fe_i * dx
                wint += fi_i * dx
                wcon += fc_i * dx
                diss += alpha[n] * mass[n] * dx * dx / dt
                kin += 0.5 * mass[n] * vp * vp
                half += 0.5 * dt * fi_i * vp
                v[n, i] = vp
                x[n, i] += dt * vp
    out[0] = wext
    out[1] = wint
    out[2] = wcon
    out[3] = diss
    out[4] = half
    out[5] = kin


@njit_parallel
def explicit_steps(n_steps, dt, x, v, f_int, f_ext, f_con, inv_mass, mass, phys_mass, alpha,
                   free, g, hexd, trid, presd, cond, bodyd, p_tab, load_tab, presc_tab,
                   surf_tab, py_ext, py_con, flags, part_b, part_acc, acc, spindle):
    """Advance ``n_steps`` central-difference steps of size ``dt`` (s).

    Parameters
    ----------
    x, v : (n_nodes, 3) float64, m and m/s (in/out)
        Positions at step n and velocities at n-1/2.
    f_int, f_ext, f_con : (n_nodes, 3) float64, N (out)
        Internal, external and contact forces of the last step.
    inv_mass, mass, phys_mass : (n_nodes,) float64 (1/kg, kg, kg)
        Lumped (possibly scaled) mass, its inverse, and the physical mass gravity acts on.
    alpha : (n_nodes,) float64, 1/s
    free : (n_nodes, 3) bool
    g : (3,) float64, m/s^2
    hexd : tuple
        ``(conn, B, vol0, hX, mat, C10, C01, K, kappa, fe, rows, energy, jac, ptr, slot, G,
        wdet, one_point, selective)`` of the hexahedra (:mod:`fe_backend._kernels.fe_hex`;
        ``slot, G, wdet`` carry the selectively integrated ones, ``one_point`` and
        ``selective`` list the elements of each rule): element node ``(e, a)`` writes its
        force into row ``rows[e, a]`` of ``fe`` (n_slots, 3), placed so that node ``n``
        gathers the contiguous rows ``ptr[n]:ptr[n+1]`` (in the order of the node-to-slot
        map: the sums are those of the per-element layout, bit for bit).
    trid : tuple
        ``(conn, b, area0, mat, A, fe, rows, energy, ptr)`` of the membranes.
    presd : tuple
        ``(conn, fe, rows, ptr)`` of the pressure faces.
    cond : tuple
        ``(node, surf, kind, par, mu, k_n, c_n, k_t, ft, gap, cf, ce, ptr, slot)`` of the
        contact slots: the node and surface of each slot, each surface's kind (``PLANE``:
        ``par[s, 0:3]`` point, ``par[s, 3:6]`` normal; ``DRUM``: ``par[s, 0:3]`` centre,
        ``par[s, 3]`` radius, ``par[s, 4]`` cleat angle, ``par[s, 5]`` cleat radius) and
        friction coefficient, per-slot penalty data (N/m, N s/m, N/m), friction state ``ft``
        (N), gap (m), force ``cf`` (N) and stored energy ``ce`` (J) of the last step; ``ptr,
        slot`` the node-to-slot map.
    bodyd : tuple
        ``(nodes, r0, inertia0, offset0, fixed, masses, c, vb, w, L, R, rot, res)`` of the
        rigid body (see :func:`fe_backend._kernels.fe_assemble.rigid_body_advance`).
    p_tab : (n_steps,) float64, Pa
        Pressure at each step.
    load_tab, presc_tab : (n_steps, 6) float64
        Spindle load (N, N m) at each step and prescribed rim velocity (m/s, rad/s) at each
        half step.
    surf_tab : (n_steps, n_surf, 3) float64
        Velocity (m/s) of each plane, spin (rad/s, first entry) of each drum, per step.
    py_ext, py_con : (n_nodes, 3) float64, N
        Forces held over the call: external loads and coupling (contact) forces computed in
        Python.
    flags : (4,) int64
        ``[gravity on, py_ext on, py_con on, rigid body on]``.
    part_b : (6, PARTS + 1) int64
        Partition bounds of the one-point hexahedra (positions in ``one_point``), membranes,
        pressure faces, contact slots, nodes and the selective hexahedra (positions in
        ``selective``).
    part_acc : (PARTS, 6) float64 (work array)
    acc : (7,) float64, J (in/out)
        Accumulated external, internal, contact work, damping dissipation, reaction work;
        then the n -> n+1/2 stored-energy increment and the kinetic energy of the last step.
    spindle : (6,) float64, N and N m (out)
        Force and moment the tire exerts on the rim at the last step.
    """
    (h_conn, h_B, h_vol0, h_hX, h_mat, h_C10, h_C01, h_K, h_kappa, hfe, h_rows, h_energy,
     h_jac, h_ptr, h_slot, h_G, h_wdet, h_one, h_sel) = hexd
    t_conn, t_b, t_area0, t_mat, t_A, tfe, t_rows, t_energy, t_ptr = trid
    p_conn, pfe, p_rows, p_ptr = presd
    (c_node, c_surf, c_kind, c_par, c_mu, c_kn, c_cn, c_kt, c_ft, c_gap, c_f, c_e, c_ptr,
     c_slot) = cond
    (b_nodes, b_r0, b_I0, b_off0, b_fixed, b_masses, b_c, b_v, b_w, b_L, b_R, b_rot,
     b_res) = bodyd
    n_surf = c_kind.shape[0]
    geo = np.zeros((max(n_surf, 1), 2))
    grav = flags[0] != 0
    use_ext = flags[1] != 0
    use_con = flags[2] != 0
    use_body = flags[3] != 0
    g0, g1, g2 = g[0], g[1], g[2]
    P = part_acc.shape[0]
    for step in range(n_steps):
        p = p_tab[step]
        for s in range(n_surf):
            if c_kind[s] == DRUM:
                geo[s, 0] = c_par[s, 0] + c_par[s, 3] * np.sin(c_par[s, 4])
                geo[s, 1] = c_par[s, 2] + c_par[s, 3] * np.cos(c_par[s, 4])
        # A: producers
        for q in prange(P):
            # hexahedra inline: in a parallel region the one-point lane loops vectorise (as
            # a separate serial function they did not: checked on the assembly), and the
            # selective elements ran up to 2 times faster inline (benchmarks, CPU time)
            lanes = np.empty(LANES_ROWS * LANES)
            end = part_b[0, q + 1]
            for i0 in range(part_b[0, q], end, LANES):
                hex_one_point_lanes(h_one, i0, min(LANES, end - i0), x, h_conn, h_B, h_vol0,
                                    h_hX, h_mat, h_C10, h_C01, h_K, h_kappa, hfe, h_rows,
                                    h_energy, h_jac, lanes)
            sc = np.empty(SCRATCH_SHAPE)
            for k in range(part_b[5, q], part_b[5, q + 1]):
                hex_element_selective(h_sel[k], k, x, h_conn, h_B, h_vol0, h_G, h_wdet, h_mat,
                                      h_C10, h_C01, h_K, hfe, h_rows, h_energy, h_jac, sc)
            tri_range(part_b[1, q], part_b[1, q + 1], x, t_conn, t_b, t_area0, t_mat, t_A, tfe,
                      t_rows, t_energy)
            if p != 0.0:
                pressure_range(part_b[2, q], part_b[2, q + 1], x, p_conn, p, pfe, p_rows)
            contact_range(part_b[3, q], part_b[3, q + 1], x, v, c_node, c_surf, c_kind, c_par,
                          surf_tab[step], geo, c_mu, c_kn, c_cn, c_kt, dt, c_ft, c_gap, c_f,
                          c_e)
        # B: nodes
        for q in prange(P):
            nodes_range(part_b[4, q], part_b[4, q + 1], x, v, f_int, f_ext, f_con, inv_mass,
                        mass, phys_mass, alpha, free, g0, g1, g2, grav, use_ext, use_con, p,
                        hfe, h_ptr, tfe, t_ptr, pfe, p_ptr, c_f, c_ptr, c_slot, py_ext,
                        py_con, dt, part_acc[q])
        # C: serial
        s_half = 0.0
        s_kin = 0.0
        for q in range(P):
            acc[0] += part_acc[q, 0]
            acc[1] += part_acc[q, 1]
            acc[2] += part_acc[q, 2]
            acc[3] += part_acc[q, 3]
            s_half += part_acc[q, 4]
            s_kin += part_acc[q, 5]
        acc[5] = s_half
        acc[6] = s_kin
        if use_body:
            rigid_body_advance(x, v, f_ext, f_int, f_con, b_nodes, b_r0, b_I0, b_off0, b_fixed,
                               b_masses, g, load_tab[step], presc_tab[step], b_c, b_v, b_w, b_L,
                               b_R, b_rot, b_res, spindle, acc, dt)
        for s in range(n_surf):
            if c_kind[s] == PLANE:
                c_par[s, 0] += dt * surf_tab[step, s, 0]
                c_par[s, 1] += dt * surf_tab[step, s, 1]
                c_par[s, 2] += dt * surf_tab[step, s, 2]
            else:
                c_par[s, 4] += surf_tab[step, s, 0] * dt

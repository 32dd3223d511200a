"""The SPH soil's pair loops: acceleration, then density rate and velocity gradient.

Stress ``sigma`` is stored per particle in Voigt order (xx, yy, zz, xy, xz, yz), tension
positive (Pa). For destination ``i`` (a soil particle) and every source ``j`` (soil or wall
ghost) within the support, with grad_i W_ij = F(r_ij) x_ij, x_ij = x_i - x_j, v_ij = v_i - v_j:

    d rho_i / dt      = sum_j m_j v_ij . grad_i W_ij
    L_i^{ab}          = sum_j (m_j / rho_j) (v_j^a - v_i^a) d_b W_ij          (dv^a / dx^b)
    d v_i^a / dt      = sum_j m_j (sigma_i^{ab} / rho_i^2 + sigma_j^{ab} / rho_j^2
                                   - Pi_ij delta^{ab} + (R_i^{ab} + R_j^{ab}) f_ij^n) d_b W_ij

Pi_ij is Monaghan's artificial viscosity, Pi_ij = (-alpha c mu_ij + beta mu_ij^2) / rho_bar_ij
with mu_ij = h v_ij . x_ij / (r_ij^2 + 0.01 h^2) where v_ij . x_ij < 0 (else 0); R is the
artificial stress of Monaghan (2000) / Gray et al. (2001) with f_ij = W(r_ij) / W(dp).
The bracket is symmetric in i, j and grad_i W_ij = -grad_j W_ji, so soil-soil forces cancel
in pairs and linear momentum changes only by gravity and wall forces. Wall ghosts' forces
are also summed separately in ``a_wall``.

The two loops are separate so that the stress is advanced with the velocity gradient of the
*new* velocity (symplectic Euler: v^{n+1} from sigma^n, then sigma^{n+1} from grad v^{n+1}); a
single loop would be forward Euler for the (v, sigma) wave system, which is unconditionally
unstable without heavy artificial viscosity. The force loop stores, for each destination,
the sources inside the support and their kernel factors F(r) (``pair_j``, ``pair_f``, in the
rows of the neighbour list, ``pair_n`` of them), so the second loop, at the same positions,
visits only those pairs and evaluates no kernel.

References
----------
Bui, H.H., Fukagawa, R., Sako, K., Ohno, S. (2008). Lagrangian meshfree particles method (SPH)
for large deformation and failure flows of geomaterial using elastic-plastic soil constitutive
model. Int. J. Numer. Anal. Meth. Geomech. 32, 1537-1570 (Eqs. 4, 5, 23, 30, 33).
Monaghan, J.J. (1992). Smoothed particle hydrodynamics. Annu. Rev. Astron. Astrophys. 30.
Monaghan, J.J. (2000). SPH without a tensile instability. J. Comput. Phys. 159, 290-311.
Gray, J.P., Monaghan, J.J., Swift, R.P. (2001). SPH elastic dynamics. Comput. Methods Appl.
Mech. Eng. 190, 6641-6662.
"""

from __future__ import annotations

import math

from rigidring._jit import njit_parallel, njit_serial, prange

from .sph_kernel import stress_weight, wendland_norm

__all__ = ["pair_forces", "pair_velocity_gradient"]


@njit_serial
def _force_row(i, n_real, x, v, m, rho, sig_r, rstress, has_r, start, nbr, h, c0,
               alpha, beta, weight_table, h2, support2, hinv, c_f, dvdt, a_wall,
               pair_j, pair_f, pair_n):
    """One destination row of :func:`pair_forces` (a serial function: Numba optimises it
    better than the same code written inside the ``prange`` loop). The row is looped
    over zero-based views (``nbr[start[i]:start[i+1]]``) of unsigned indices, so no access
    needs Numba's negative-index test (see :mod:`fe_backend._kernels.sph_neighbours`).
    A three-phase variant (gather the support into contiguous scratch columns, pair terms
    in a loop that LLVM vectorises to AVX2, sum in row order; the same bits) was measured
    slower than this loop (0.91 vs 0.87 of the old loop's CPU time on the benchmark bed,
    0.99 vs 0.85 with artificial stress on 2 % of the particles), and dropped."""
    xi0 = x[i, 0]
    xi1 = x[i, 1]
    xi2 = x[i, 2]
    vi0 = v[i, 0]
    vi1 = v[i, 1]
    vi2 = v[i, 2]
    rhoi = rho[i]
    si0 = sig_r[i, 0]
    si1 = sig_r[i, 1]
    si2 = sig_r[i, 2]
    si3 = sig_r[i, 3]
    si4 = sig_r[i, 4]
    si5 = sig_r[i, 5]
    hri = has_r[i]
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    row = nbr[start[i]:start[i + 1]]
    row_j = pair_j[start[i]:start[i + 1]]
    row_f = pair_f[start[i]:start[i + 1]]
    k = 0
    for p in range(row.shape[0]):
        j = row[p]
        dx0 = xi0 - x[j, 0]
        dx1 = xi1 - x[j, 1]
        dx2 = xi2 - x[j, 2]
        r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
        if r2 >= support2:
            continue
        t = 1.0 - 0.5 * math.sqrt(r2) * hinv
        fr = c_f * t * t * t
        gw0 = fr * dx0
        gw1 = fr * dx1
        gw2 = fr * dx2
        row_j[k] = j
        row_f[k] = fr
        k += 1
        t0 = si0 + sig_r[j, 0]
        t1 = si1 + sig_r[j, 1]
        t2 = si2 + sig_r[j, 2]
        t3 = si3 + sig_r[j, 3]
        t4 = si4 + sig_r[j, 4]
        t5 = si5 + sig_r[j, 5]
        vx = (vi0 - v[j, 0]) * dx0 + (vi1 - v[j, 1]) * dx1 + (vi2 - v[j, 2]) * dx2
        # branch-free: mu = 0 (so Pi = 0 exactly) for separating pairs; a branch here is
        # taken at random for about half of the pairs and its mispredictions cost more
        # than the division. One division serves mu = h vx / d and Pi = (...) / rho_bar.
        d_mu = r2 + 0.01 * h2
        rho_bar = 0.5 * (rhoi + rho[j])
        inv = 1.0 / (d_mu * rho_bar)
        mu = h * min(vx, 0.0) * inv * rho_bar
        pi_ij = (-alpha * c0 + beta * mu) * mu * inv * d_mu
        t0 -= pi_ij
        t1 -= pi_ij
        t2 -= pi_ij
        if hri != 0 or has_r[j] != 0:
            fn = stress_weight(t, weight_table)
            t0 += (rstress[i, 0] + rstress[j, 0]) * fn
            t1 += (rstress[i, 1] + rstress[j, 1]) * fn
            t2 += (rstress[i, 2] + rstress[j, 2]) * fn
            t3 += (rstress[i, 3] + rstress[j, 3]) * fn
            t4 += (rstress[i, 4] + rstress[j, 4]) * fn
            t5 += (rstress[i, 5] + rstress[j, 5]) * fn
        mj = m[j]
        f0 = mj * (t0 * gw0 + t3 * gw1 + t4 * gw2)
        f1 = mj * (t3 * gw0 + t1 * gw1 + t5 * gw2)
        f2 = mj * (t4 * gw0 + t5 * gw1 + t2 * gw2)
        a0 += f0
        a1 += f1
        a2 += f2
        if j >= n_real:
            w0 += f0
            w1 += f1
            w2 += f2
    pair_n[i] = k
    dvdt[i, 0] = a0
    dvdt[i, 1] = a1
    dvdt[i, 2] = a2
    a_wall[i, 0] = w0
    a_wall[i, 1] = w1
    a_wall[i, 2] = w2


@njit_parallel
def pair_forces(n_real, x, v, m, rho, sig_r, rstress, has_r, start, nbr, h, c0,
                alpha, beta, weight_table, dvdt, a_wall, pair_j, pair_f, pair_n):
    """Fill ``dvdt`` (m/s^2, without gravity) and ``a_wall`` (m/s^2 from wall ghosts) of the
    first ``n_real`` particles, and the in-support pairs ``pair_j`` (uint32), ``pair_f``
    (F(r_ij), 1/m^5, so grad_i W_ij = F x_ij) and their number per particle ``pair_n``.

    ``x``, ``v`` (n, 3) m and m/s; ``m`` (kg), ``rho`` (kg/m^3) (n,); ``sig_r`` (n, 6)
    sigma / rho^2 (Pa m^6/kg^2, from :func:`fe_backend._kernels.sph_boundary.update_sources`);
    ``rstress`` (n, 6) Pa m^6/kg^2; ``has_r`` (n,) int8, 1 where rstress is
    not zero; ``start``/``nbr`` the neighbour rows; ``h`` (m); ``c0`` sound speed (m/s);
    ``alpha``, ``beta`` viscosity coefficients (1); ``weight_table`` the artificial-stress
    weight f^n = (W(r) / W(dp))^n tabulated by
    :func:`fe_backend._kernels.sph_kernel.stress_weight_table`."""
    h2 = h * h
    support2 = 4.0 * h2
    hinv = 1.0 / h
    c_f = -5.0 * wendland_norm(h) / h2
    for i in prange(n_real):
        _force_row(i, n_real, x, v, m, rho, sig_r, rstress, has_r, start, nbr, h,
                   c0, alpha, beta, weight_table, h2, support2, hinv, c_f, dvdt,
                   a_wall, pair_j, pair_f, pair_n)


@njit_parallel
def pair_velocity_gradient(n_real, x, v, m, vol, start, pair_j, pair_f, pair_n, drho, grad_v):
    """Fill ``drho`` (kg/m^3/s) and ``grad_v`` (1/s, 9 components row-major dv^a/dx^b) of
    the first ``n_real`` particles over the in-support pairs stored by :func:`pair_forces`
    (positions must not have moved since); ``vol`` = m / rho (m^3)."""
    for i in prange(n_real):
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2]
        vi0 = v[i, 0]
        vi1 = v[i, 1]
        vi2 = v[i, 2]
        d_rho = 0.0
        g00 = 0.0
        g01 = 0.0
        g02 = 0.0
        g10 = 0.0
        g11 = 0.0
        g12 = 0.0
        g20 = 0.0
        g21 = 0.0
        g22 = 0.0
        row_j = pair_j[start[i]:start[i] + pair_n[i]]
        row_f = pair_f[start[i]:start[i] + pair_n[i]]
        for p in range(row_j.shape[0]):
            j = row_j[p]
            fr = row_f[p]
            gw0 = fr * (xi0 - x[j, 0])
            gw1 = fr * (xi1 - x[j, 1])
            gw2 = fr * (xi2 - x[j, 2])
            dv0 = vi0 - v[j, 0]
            dv1 = vi1 - v[j, 1]
            dv2 = vi2 - v[j, 2]
            d_rho += m[j] * (dv0 * gw0 + dv1 * gw1 + dv2 * gw2)
            vj = vol[j]
            g00 -= vj * dv0 * gw0
            g01 -= vj * dv0 * gw1
            g02 -= vj * dv0 * gw2
            g10 -= vj * dv1 * gw0
            g11 -= vj * dv1 * gw1
            g12 -= vj * dv1 * gw2
            g20 -= vj * dv2 * gw0
            g21 -= vj * dv2 * gw1
            g22 -= vj * dv2 * gw2
        drho[i] = d_rho
        grad_v[i, 0] = g00
        grad_v[i, 1] = g01
        grad_v[i, 2] = g02
        grad_v[i, 3] = g10
        grad_v[i, 4] = g11
        grad_v[i, 5] = g12
        grad_v[i, 6] = g20
        grad_v[i, 7] = g21
        grad_v[i, 8] = g22

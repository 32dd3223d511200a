"""Compiled kernels of the rigid-ring tire: right-hand side, outputs, fixed-step RK4 integrator.

Flat arrays and scalars only; :mod:`rigidring.model` owns the parameter packing, names and the
Python API. Index constants below are the single definition of the layouts.

Integration scheme: classical 4th-order Runge-Kutta with a fixed step. Its stability interval on
the imaginary axis is ``|omega dt| < 2.83``; the stiffest HLFS modes (rim-belt relative
translation ~850 rad/s, belt vertical ~570 rad/s) give ``omega dt < 0.1`` at ``dt = 0.1 ms``,
far inside it, and the tread relaxation (real eigenvalue ``-|V|/sigma``) is slow. Global error
O(dt^4); the energy drift of an undamped oscillation per unit time is O(omega^6 dt^5).

References
----------
Hairer, E., Norsett, S.P., Wanner, G. (1993). Solving Ordinary Differential Equations I, 2nd ed.,
Springer, sec. II.1 (RK4) and IV.2 (stability domains).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit_serial
from .contact import (aligning_moment, rolling_resistance_moment, saturated_tread_force,
                      saturated_tread_rate, tread_deflection_rate, vertical_contact_force)

# ---- state layout (SI): positions, velocities, tread deflections
X_A, Z_A, TH_A, Y_A, X_B, Z_B, TH_B, Y_B, GA_B = 0, 1, 2, 3, 4, 5, 6, 7, 8
VX_A, VZ_A, OM_A, VY_A, VX_B, VZ_B, OM_B, VY_B, OMX_B = 9, 10, 11, 12, 13, 14, 15, 16, 17
U_X, U_Y = 18, 19
N_STATE = 20

# ---- input layout
IN_FXA, IN_FZA, IN_TA, IN_FYA = 0, 1, 2, 3  # spindle forces / drive torque (free rim DOFs)
IN_AXA, IN_AZA, IN_ALA, IN_AYA = 4, 5, 6, 7  # prescribed rim accelerations
IN_PSI, IN_GAMMA = 8, 9  # slip (steer) angle, rim camber
IN_W, IN_WDOT, IN_BETA = 10, 11, 12  # road height, its rate, road slope (added to the profile)
N_INPUT = 13

# ---- output layout
(OUT_FX, OUT_FY, OUT_FZ, OUT_MZ, OUT_MRR, OUT_FAX, OUT_FAZ, OUT_FAY, OUT_TA, OUT_OMA, OUT_OMB,
 OUT_KAPPA, OUT_ALPHA, OUT_DEFL) = range(14)
N_OUTPUT = 14

# ---- parameter layout
(P_MA, P_MB, P_IAY, P_IBY, P_KBX, P_CBX, P_KBZ, P_CBZ, P_KBTH, P_CBTH, P_KC, P_CC, P_KCX,
 P_SIGX, P_R, P_RE, P_MUX, P_RRC, P_IBX, P_KBY, P_CBY, P_KBGA, P_CBGA, P_KCY, P_SIGY, P_KF,
 P_KM, P_MUY, P_G, P_VEPS, P_OMEPS, P_RLAT) = range(32)
N_PARAM = 32

# ---- flags: rim DOF free (1, driven by spindle force/torque) or prescribed (0, by acceleration)
F_X, F_Z, F_TH, F_Y = 0, 1, 2, 3
N_FLAG = 4


@njit_serial
def road_at(x_m, x0_m, dx_m, table):
    """Linear interpolation of a uniformly tabulated road quantity; constant beyond the ends."""
    n = table.shape[0]
    if n == 0:
        return 0.0
    s = (x_m - x0_m) / dx_m
    if s <= 0.0:
        return table[0]
    if s >= n - 1:
        return table[n - 1]
    i = int(s)
    f = s - i
    return table[i] * (1.0 - f) + table[i + 1] * f


@njit_serial
def _forces(x, u, p, road_x0, road_dx, road_w, road_dw, road_beta, out):
    """Contact and sidewall forces; fills ``out`` (len 16), see the unpacking in ``rhs_kernel``.

    out: 0 F_sx, 1 F_sz, 2 M_sth, 3 F_sy, 4 M_sga (sidewall on belt), 5 F_z, 6 F_xt (tread),
    7 F_yt, 8 M_rr, 9 beta, 10 d, 11 du_x/dt, 12 du_y/dt, 13 v_roll, 14 F_y limit.
    """
    # sidewall: rim -> belt (force on the belt)
    f_sx = -p[P_KBX] * (x[X_B] - x[X_A]) - p[P_CBX] * (x[VX_B] - x[VX_A])
    f_sz = -p[P_KBZ] * (x[Z_B] - x[Z_A]) - p[P_CBZ] * (x[VZ_B] - x[VZ_A])
    m_sth = -p[P_KBTH] * (x[TH_B] - x[TH_A]) - p[P_CBTH] * (x[OM_B] - x[OM_A])
    f_sy = -p[P_KBY] * (x[Y_B] - x[Y_A]) - p[P_CBY] * (x[VY_B] - x[VY_A])
    m_sga = -p[P_KBGA] * (x[GA_B] - u[IN_GAMMA]) - p[P_CBGA] * x[OMX_B]

    # effective road under the belt centre
    xc = x[X_B]
    w = road_at(xc, road_x0, road_dx, road_w) + u[IN_W]
    dw = road_at(xc, road_x0, road_dx, road_dw) * x[VX_B] + u[IN_WDOT]
    beta = road_at(xc, road_x0, road_dx, road_beta) + u[IN_BETA]

    # residual vertical spring (+ soil in series)
    d = w - (x[Z_B] - p[P_R])
    fz = vertical_contact_force(d, dw - x[VZ_B], p[P_KC], p[P_CC])

    # transient longitudinal and lateral slip; rolling speed from the spindle
    v_roll = abs(x[VX_A])
    fx_lim = p[P_MUX] * fz
    fy_lim = p[P_MUY] * fz
    fxt, _ = saturated_tread_force(x[U_X], p[P_KCX], fx_lim)
    fyt, _ = saturated_tread_force(x[U_Y], p[P_KCY], fy_lim)
    if fz > 0.0:
        v_sx = x[VX_B] - p[P_RE] * x[OM_B]
        du_x = tread_deflection_rate(x[U_X], v_sx, v_roll, p[P_SIGX])
        du_x = saturated_tread_rate(x[U_X], du_x, p[P_KCX], fx_lim)
        v_sy = x[VY_B] + p[P_RLAT] * x[OMX_B] - x[VX_A] * math.tan(u[IN_PSI])
        du_y = tread_deflection_rate(x[U_Y], v_sy, v_roll, p[P_SIGY])
        du_y = saturated_tread_rate(x[U_Y], du_y, p[P_KCY], fy_lim)
    else:
        # lifted: tread deflection frozen until contact resumes
        du_x = 0.0
        du_y = 0.0
    # rolling resistance follows the rolling speed of the wheel (spindle speed / R_e), so that
    # belt spin oscillations at standstill are not damped by its regularisation
    m_rr = rolling_resistance_moment(p[P_RRC], fz, p[P_RE], x[VX_A] / p[P_RE], p[P_OMEPS])

    out[0] = f_sx
    out[1] = f_sz
    out[2] = m_sth
    out[3] = f_sy
    out[4] = m_sga
    out[5] = fz
    out[6] = fxt
    out[7] = fyt
    out[8] = m_rr
    out[9] = beta
    out[10] = d
    out[11] = du_x
    out[12] = du_y
    out[13] = v_roll
    out[14] = fy_lim


@njit_serial
def rhs_kernel(x, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, dxdt):
    """Equations of motion ``dx/dt = f(x, u)`` of the rigid-ring tire (autonomous in t).

    Belt (mass m_b, inertias I_by, I_bx), with the contact force tilted by the road slope beta::

        m_b  dv_xb/dt = F_sx + F_xt cos(beta) - F_z sin(beta)
        m_b  dv_zb/dt = F_sz + F_xt sin(beta) + F_z cos(beta) - m_b g
        I_by dom_b/dt = M_sth - R_e F_xt + M_rr
        m_b  dv_yb/dt = F_sy + F_yt
        I_bx domx_b/dt = M_sgamma + R F_yt

    Rim: free DOFs ``m_a dv_a/dt = -F_s + F_spindle (- m_a g)``, ``I_ay dom_a/dt = -M_sth + T``;
    prescribed DOFs take the input acceleration. Tread deflections follow
    :func:`rigidring.contact.tread_deflection_rate` with saturation.
    """
    _forces(x, u, p, road_x0, road_dx, road_w, road_dw, road_beta, work)
    f_sx = work[0]
    f_sz = work[1]
    m_sth = work[2]
    f_sy = work[3]
    m_sga = work[4]
    fz = work[5]
    fxt = work[6]
    fyt = work[7]
    m_rr = work[8]
    beta = work[9]
    if beta == 0.0:
        cb = 1.0
        sb = 0.0
    else:
        cb = math.cos(beta)
        sb = math.sin(beta)
    g = p[P_G]

    for i in range(9):
        dxdt[i] = x[9 + i]
    # belt
    dxdt[VX_B] = (f_sx + fxt * cb - fz * sb) / p[P_MB]
    dxdt[VZ_B] = (f_sz + fxt * sb + fz * cb) / p[P_MB] - g
    dxdt[OM_B] = (m_sth - p[P_RE] * fxt + m_rr) / p[P_IBY]
    dxdt[VY_B] = (f_sy + fyt) / p[P_MB]
    dxdt[OMX_B] = (m_sga + p[P_RLAT] * fyt) / p[P_IBX]
    # rim
    if flags[F_X] != 0:
        dxdt[VX_A] = (-f_sx + u[IN_FXA]) / p[P_MA]
    else:
        dxdt[VX_A] = u[IN_AXA]
    if flags[F_Z] != 0:
        dxdt[VZ_A] = (-f_sz + u[IN_FZA]) / p[P_MA] - g
    else:
        dxdt[VZ_A] = u[IN_AZA]
    if flags[F_TH] != 0:
        dxdt[OM_A] = (-m_sth + u[IN_TA]) / p[P_IAY]
    else:
        dxdt[OM_A] = u[IN_ALA]
    if flags[F_Y] != 0:
        dxdt[VY_A] = (-f_sy + u[IN_FYA]) / p[P_MA]
    else:
        dxdt[VY_A] = u[IN_AYA]
    dxdt[U_X] = work[11]
    dxdt[U_Y] = work[12]


@njit_serial
def outputs_kernel(x, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, y):
    """Outputs: contact forces and moments, axle (spindle) loads, wheel speeds, slips.

    Axle loads are the forces the tire exerts on the rim (minus the sidewall force on the belt).
    """
    _forces(x, u, p, road_x0, road_dx, road_w, road_dw, road_beta, work)
    y[OUT_FX] = work[6]
    y[OUT_FY] = work[7]
    y[OUT_FZ] = work[5]
    y[OUT_MZ] = aligning_moment(p[P_KM], x[U_Y] / p[P_SIGY], work[5], work[14], p[P_KF])
    y[OUT_MRR] = work[8]
    y[OUT_FAX] = -work[0]
    y[OUT_FAZ] = -work[1]
    y[OUT_FAY] = -work[3]
    y[OUT_TA] = -work[2]
    y[OUT_OMA] = x[OM_A]
    y[OUT_OMB] = x[OM_B]
    den = abs(x[VX_A])
    if den < p[P_VEPS]:
        den = p[P_VEPS]
    y[OUT_KAPPA] = (x[OM_A] * p[P_RE] - x[VX_A]) / den
    y[OUT_ALPHA] = x[U_Y] / p[P_SIGY]
    y[OUT_DEFL] = work[10]


@njit_serial
def input_at(t, u_t0, u_dt, u_table, out):
    """Inputs at time t: linear interpolation in a uniformly sampled table (rows = times)."""
    n = u_table.shape[0]
    m = u_table.shape[1]
    if n == 1:
        for j in range(m):
            out[j] = u_table[0, j]
        return
    s = (t - u_t0) / u_dt
    if s <= 0.0:
        i = 0
        f = 0.0
    elif s >= n - 1:
        i = n - 2
        f = 1.0
    else:
        i = int(s)
        f = s - i
    for j in range(m):
        out[j] = u_table[i, j] * (1.0 - f) + u_table[i + 1, j] * f


@njit_serial
def integrate_rk4(x0, t0, dt, n_steps, stride, p, flags, road_x0, road_dx, road_w, road_dw,
                  road_beta, u_t0, u_dt, u_table, x_out, y_out):
    """Fixed-step RK4 from ``x0`` at ``t0``; stores state and outputs every ``stride`` steps.

    ``x_out`` has shape ``(n_steps // stride + 1, N_STATE)``, ``y_out`` ``(..., N_OUTPUT)``;
    row 0 is the initial state. Inputs are sampled at the RK4 stage times.
    """
    n = x0.shape[0]
    x = x0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    work = np.empty(16)
    u = np.empty(u_table.shape[1])
    y = np.empty(N_OUTPUT)
    input_at(t0, u_t0, u_dt, u_table, u)
    outputs_kernel(x, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, y)
    x_out[0, :] = x
    y_out[0, :] = y
    row = 1
    h2 = 0.5 * dt
    for step in range(n_steps):
        t = t0 + step * dt
        input_at(t, u_t0, u_dt, u_table, u)
        rhs_kernel(x, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, k1)
        for i in range(n):
            xt[i] = x[i] + h2 * k1[i]
        input_at(t + h2, u_t0, u_dt, u_table, u)
        rhs_kernel(xt, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, k2)
        for i in range(n):
            xt[i] = x[i] + h2 * k2[i]
        rhs_kernel(xt, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, k3)
        for i in range(n):
            xt[i] = x[i] + dt * k3[i]
        input_at(t + dt, u_t0, u_dt, u_table, u)
        rhs_kernel(xt, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, k4)
        for i in range(n):
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if (step + 1) % stride == 0:
            outputs_kernel(x, u, p, flags, road_x0, road_dx, road_w, road_dw, road_beta, work, y)
            x_out[row, :] = x
            y_out[row, :] = y
            row += 1
    return row

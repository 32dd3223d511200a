"""Compiled kernels of the rigid-ring tire: right-hand side, outputs, fixed-step integrators.

Flat arrays and scalars only; :mod:`rigidring.model` owns the parameter packing, names and the
Python API. Index constants below are the single definition of the layouts.

Integration schemes (``RigidRingModel.simulate(method=...)``):

* ``integrate_rk4`` (``"rk4"``, the accurate default): classical 4th-order Runge-Kutta with a
  fixed step, 4 rhs evaluations per step. Its stability interval on the imaginary axis is
  ``|omega dt| < 2.83``; the stiffest HLFS modes (rim-belt relative translation ~850 rad/s,
  belt vertical ~570 rad/s) give ``omega dt < 0.1`` at ``dt = 0.1 ms``, far inside it, and the
  tread relaxation (real eigenvalue ``-|V|/sigma``) is slow. Global error O(dt^4); the energy
  drift of an undamped oscillation per unit time is O(omega^6 dt^5).
* ``integrate_verlet`` (``"verlet"``, real time): velocity Verlet for the mechanical DOFs with
  the damper forces at a predicted velocity and an exact exponential step of the tread
  relaxation, one rhs evaluation per step; second order, symplectic without damping, stable
  for ``omega dt < 2 / (1 + 2 zeta)`` roughly (table in its docstring).

References
----------
Hairer, E., Norsett, S.P., Wanner, G. (1993). Solving Ordinary Differential Equations I, 2nd ed.,
Springer, sec. II.1 (RK4) and IV.2 (stability domains).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit_inline, njit_serial
from .contact import (aligning_moment, rolling_resistance_moment, saturated_tread_force,
                      saturated_tread_rate, slip_ratio, vertical_contact_force)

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
# optional slot after the inputs: tan(psi), precomputed by the integrator (constant inputs)
IN_TANPSI = 13

# optional slots after the state rates, filled by evaluate when dxdt is that long: normal force
# and tread force limits (N), read by integrate_verlet's tread update
D_FZ, D_FXLIM, D_FYLIM = 20, 21, 22
N_DXDT_EXT = 23

# ---- output layout
(OUT_FX, OUT_FY, OUT_FZ, OUT_MZ, OUT_MRR, OUT_FAX, OUT_FAZ, OUT_FAY, OUT_TA, OUT_OMA, OUT_OMB,
 OUT_KAPPA, OUT_ALPHA, OUT_DEFL) = range(14)
N_OUTPUT = 14

# ---- parameter layout (derived values and reciprocals precomputed by rigidring.model.pack)
(P_MA, P_MB, P_IAY, P_IBY, P_KBX, P_CBX, P_KBZ, P_CBZ, P_KBTH, P_CBTH, P_KC, P_CC, P_KCX,
 P_SIGX, P_R, P_RE, P_MUX, P_RRC, P_IBX, P_KBY, P_CBY, P_KBGA, P_CBGA, P_KCY, P_SIGY, P_KF,
 P_KM, P_MUY, P_G, P_VEPS, P_OMEPS, P_RLAT,
 P_INV_MA, P_INV_MB, P_INV_IAY, P_INV_IBY, P_INV_IBX,
 P_FREE_X, P_FREE_Z, P_FREE_TH, P_FREE_Y,
 P_ROAD_X0, P_ROAD_INV_DX,
 P_INV_RE, P_INV_SIGX, P_INV_SIGY) = range(46)
N_PARAM = 46

# rim DOF order of the free/prescribed flags
F_X, F_Z, F_TH, F_Y = 0, 1, 2, 3
N_FLAG = 4
P_FREE = (P_FREE_X, P_FREE_Z, P_FREE_TH, P_FREE_Y)

# rows of the road table (3, n): effective height (m), dw/dx (-), slope beta (rad)
ROAD_W, ROAD_DW, ROAD_BETA = 0, 1, 2


@njit_serial
def road_at(x_m, x0_m, inv_dx_per_m, row):
    """Linear interpolation of a uniformly tabulated road quantity; constant beyond the ends.

    ``row`` (1-D) holds the values at ``x0 + i / inv_dx``; an empty row is a flat road (0).
    """
    n = row.shape[0]
    if n == 0:
        return 0.0
    s = (x_m - x0_m) * inv_dx_per_m
    if s <= 0.0:
        return row[0]
    if s >= n - 1:
        return row[n - 1]
    i = int(s)
    f = s - i
    return row[i] * (1.0 - f) + row[i + 1] * f


@njit_inline
def evaluate(x, u, p, road, dxdt, y):
    """Equations of motion and outputs of the rigid-ring tire at state ``x``, input ``u``.

    Fills ``dxdt`` (N_STATE, plus ``F_z, F_x,lim, F_y,lim`` in the slots ``D_FZ, D_FXLIM,
    D_FYLIM`` when it is longer) and, when ``y.shape[0] > 0``, the outputs ``y`` (N_OUTPUT). One
    function without array-argument calls, so that the integrator's hot loop stays free of
    reference-count traffic.

    Sidewall forces on the belt (rim -> belt), e.g. ``F_sz = -k_bz (z_b - z_a) - c_bz (v_zb -
    v_za)``, ``M_sgamma = -k_bgamma (gamma_b - gamma_a) - c_bgamma omega_xb``. Contact: road
    ``w, dw/dx, beta`` under the belt centre plus the road inputs; deflection
    ``d = w - (z_b - R)``, ``F_z`` unilateral; tread forces ``F_xt = k_cx u_x``,
    ``F_yt = k_cy u_y`` saturated at ``mu F_z``. Belt (mass m_b, inertias I_by, I_bx), contact
    force tilted by the road slope beta::

        m_b  dv_xb/dt = F_sx + F_xt cos(beta) - F_z sin(beta)
        m_b  dv_zb/dt = F_sz + F_xt sin(beta) + F_z cos(beta) - m_b g
        I_by dom_b/dt = M_sth - R_e F_xt + M_rr
        m_b  dv_yb/dt = F_sy + F_yt
        I_bx domx_b/dt = M_sgamma + R F_yt

    Rim: free DOFs ``m_a dv_a/dt = -F_s + F_spindle (- m_a g)``, ``I_ay dom_a/dt = -M_sth + T``;
    prescribed DOFs take the input acceleration. Tread deflections follow
    :func:`rigidring.contact.tread_deflection_rate` (rolling speed ``|v_xa|``) with the
    saturation of :func:`rigidring.contact.saturated_tread_rate`, frozen while lifted.
    """
    # sidewall: rim -> belt (force on the belt)
    f_sx = -p[P_KBX] * (x[X_B] - x[X_A]) - p[P_CBX] * (x[VX_B] - x[VX_A])
    f_sz = -p[P_KBZ] * (x[Z_B] - x[Z_A]) - p[P_CBZ] * (x[VZ_B] - x[VZ_A])
    m_sth = -p[P_KBTH] * (x[TH_B] - x[TH_A]) - p[P_CBTH] * (x[OM_B] - x[OM_A])
    f_sy = -p[P_KBY] * (x[Y_B] - x[Y_A]) - p[P_CBY] * (x[VY_B] - x[VY_A])
    m_sga = -p[P_KBGA] * (x[GA_B] - u[IN_GAMMA]) - p[P_CBGA] * x[OMX_B]

    # effective road under the belt centre (inline interpolation of the three rows)
    w = u[IN_W]
    dw = u[IN_WDOT]
    beta = u[IN_BETA]
    n = road.shape[1]
    if n > 0:
        s = (x[X_B] - p[P_ROAD_X0]) * p[P_ROAD_INV_DX]
        if s <= 0.0:
            i = 0
            f = 0.0
        elif s >= n - 1:
            i = n - 2 if n > 1 else 0
            f = 1.0 if n > 1 else 0.0
        else:
            i = int(s)
            f = s - i
        j = i + 1 if n > 1 else i
        w += road[ROAD_W, i] * (1.0 - f) + road[ROAD_W, j] * f
        dw += (road[ROAD_DW, i] * (1.0 - f) + road[ROAD_DW, j] * f) * x[VX_B]
        beta += road[ROAD_BETA, i] * (1.0 - f) + road[ROAD_BETA, j] * f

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
        # tread_deflection_rate with the precomputed 1/sigma
        du_x = -v_sx - v_roll * x[U_X] * p[P_INV_SIGX]
        du_x = saturated_tread_rate(x[U_X], du_x, p[P_KCX], fx_lim)
        v_sy = x[VY_B] + p[P_RLAT] * x[OMX_B]
        if u.shape[0] > N_INPUT:
            v_sy -= x[VX_A] * u[IN_TANPSI]
        elif u[IN_PSI] != 0.0:
            v_sy -= x[VX_A] * math.tan(u[IN_PSI])
        du_y = -v_sy - v_roll * x[U_Y] * p[P_INV_SIGY]
        du_y = saturated_tread_rate(x[U_Y], du_y, p[P_KCY], fy_lim)
    else:
        # lifted: tread deflection frozen until contact resumes
        du_x = 0.0
        du_y = 0.0
    # Rolling resistance opposes the spin of the belt it acts on: collocated, so the moment's
    # power M_rr * omega_b is never positive. (Signed by the spindle speed instead, its steep
    # regularisation through v = 0 fed energy into the belt wind-up mode of a standing wheel
    # with the rim free in x: eigenvalue +44.6 +- 93.2i 1/s.)
    m_rr = rolling_resistance_moment(p[P_RRC], fz, p[P_RE], x[OM_B], p[P_OMEPS])

    if beta == 0.0:
        cb = 1.0
        sb = 0.0
    else:
        cb = math.cos(beta)
        sb = math.sin(beta)
    g = p[P_G]
    for k in range(9):
        dxdt[k] = x[9 + k]
    # belt
    dxdt[VX_B] = (f_sx + fxt * cb - fz * sb) * p[P_INV_MB]
    dxdt[VZ_B] = (f_sz + fxt * sb + fz * cb) * p[P_INV_MB] - g
    dxdt[OM_B] = (m_sth - p[P_RE] * fxt + m_rr) * p[P_INV_IBY]
    dxdt[VY_B] = (f_sy + fyt) * p[P_INV_MB]
    dxdt[OMX_B] = (m_sga + p[P_RLAT] * fyt) * p[P_INV_IBX]
    # rim: free (spindle force / torque) or prescribed (input acceleration)
    if p[P_FREE_X] != 0.0:
        dxdt[VX_A] = (-f_sx + u[IN_FXA]) * p[P_INV_MA]
    else:
        dxdt[VX_A] = u[IN_AXA]
    if p[P_FREE_Z] != 0.0:
        dxdt[VZ_A] = (-f_sz + u[IN_FZA]) * p[P_INV_MA] - g
    else:
        dxdt[VZ_A] = u[IN_AZA]
    if p[P_FREE_TH] != 0.0:
        dxdt[OM_A] = (-m_sth + u[IN_TA]) * p[P_INV_IAY]
    else:
        dxdt[OM_A] = u[IN_ALA]
    if p[P_FREE_Y] != 0.0:
        dxdt[VY_A] = (-f_sy + u[IN_FYA]) * p[P_INV_MA]
    else:
        dxdt[VY_A] = u[IN_AYA]
    dxdt[U_X] = du_x
    dxdt[U_Y] = du_y
    if dxdt.shape[0] > N_STATE:
        # optional slots for integrate_verlet's tread update
        dxdt[D_FZ] = fz
        dxdt[D_FXLIM] = fx_lim
        dxdt[D_FYLIM] = fy_lim

    if y.shape[0] > 0:
        # outputs; axle loads are the forces the tire exerts on the rim
        # transient slip angle: tan(alpha_t) = F_y,linear / k_f = u_y / sigma_c
        alpha_t = math.atan(x[U_Y] * p[P_INV_SIGY])
        y[OUT_FX] = fxt
        y[OUT_FY] = fyt
        y[OUT_FZ] = fz
        y[OUT_MZ] = aligning_moment(p[P_KM], alpha_t, fz, fy_lim, p[P_KF])
        y[OUT_MRR] = m_rr
        y[OUT_FAX] = -f_sx
        y[OUT_FAZ] = -f_sz
        y[OUT_FAY] = -f_sy
        y[OUT_TA] = -m_sth
        y[OUT_OMA] = x[OM_A]
        y[OUT_OMB] = x[OM_B]
        y[OUT_KAPPA] = slip_ratio(x[VX_A], x[OM_A], p[P_RE], p[P_VEPS])
        y[OUT_ALPHA] = alpha_t
        y[OUT_DEFL] = d
    # Single exit, every array used up to it and no division that can raise: Numba's
    # reference-count pruning then removes the incref/decref pairs of the array arguments,
    # which otherwise cost about half of the integrator's time.
    _keep = x.shape[0] + u.shape[0] + p.shape[0] + road.shape[0] + dxdt.shape[0] + y.shape[0]


@njit_serial
def rhs_kernel(x, u, p, road, dxdt):
    """``dx/dt = f(x, u)`` (see :func:`evaluate`); the model is autonomous in t."""
    evaluate(x, u, p, road, dxdt, np.empty(0))


@njit_serial
def outputs_kernel(x, u, p, road, y):
    """Outputs ``y = g(x, u)`` (see :func:`evaluate`)."""
    evaluate(x, u, p, road, np.empty(N_STATE), y)


@njit_serial
def input_at(t, u_t0, u_dt, u_table, out):
    """Inputs at time t: linear interpolation in a uniformly sampled table (rows = times).

    Fills the first ``u_table.shape[1]`` entries of ``out``.
    """
    n = u_table.shape[0]
    m = u_table.shape[1]
    if n == 1:
        for j in range(m):
            out[j] = u_table[0, j]
        return
    s = np.divide(t - u_t0, u_dt)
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
def integrate_rk4(x0, t0, dt, n_steps, stride, p, road, u_t0, u_dt, u_table, x_out, y_out):
    """Fixed-step RK4 from ``x0`` at ``t0``; stores state and outputs every ``stride`` steps.

    ``x_out`` has shape ``(n_steps // stride + 1, N_STATE)``, ``y_out`` ``(..., N_OUTPUT)``;
    row 0 is the initial state. Inputs are sampled at the RK4 stage times (once, if constant).
    """
    n = x0.shape[0]
    x = x0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    u = np.empty(N_INPUT + 1)
    y = np.empty(N_OUTPUT)
    no_y = np.empty(0)
    varying = u_table.shape[0] > 1
    input_at(t0, u_t0, u_dt, u_table, u)
    u[IN_TANPSI] = math.tan(u[IN_PSI])
    evaluate(x, u, p, road, k1, y)
    for i in range(n):
        x_out[0, i] = x[i]
    for i in range(N_OUTPUT):
        y_out[0, i] = y[i]
    row = 1
    h2 = 0.5 * dt
    h6 = dt * (1.0 / 6.0)
    count = 0
    for step in range(n_steps):
        t = t0 + step * dt
        if varying:
            input_at(t, u_t0, u_dt, u_table, u)
            u[IN_TANPSI] = math.tan(u[IN_PSI])
        evaluate(x, u, p, road, k1, no_y)
        for i in range(n):
            xt[i] = x[i] + h2 * k1[i]
        if varying:
            input_at(t + h2, u_t0, u_dt, u_table, u)
            u[IN_TANPSI] = math.tan(u[IN_PSI])
        evaluate(xt, u, p, road, k2, no_y)
        for i in range(n):
            xt[i] = x[i] + h2 * k2[i]
        evaluate(xt, u, p, road, k3, no_y)
        for i in range(n):
            xt[i] = x[i] + dt * k3[i]
        if varying:
            input_at(t + dt, u_t0, u_dt, u_table, u)
            u[IN_TANPSI] = math.tan(u[IN_PSI])
        evaluate(xt, u, p, road, k4, no_y)
        for i in range(n):
            x[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        count += 1
        if count == stride:
            count = 0
            evaluate(x, u, p, road, k1, y)
            for i in range(n):
                x_out[row, i] = x[i]
            for i in range(N_OUTPUT):
                y_out[row, i] = y[i]
            row += 1
    return row


@njit_inline
def tread_relaxation_step(u_m, v_slip_m_per_s, v_roll_abs_m_per_s, inv_sigma_per_m,
                          k_tread_N_per_m, F_limit_N, h_s):
    """One step of ``du/dt = -v_s - |V| u / sigma`` with ``v_s`` and ``|V|`` frozen, exact.

    ``u(h) = u e^{-lambda h} - v_s (1 - e^{-lambda h}) / lambda`` with ``lambda = |V|/sigma``
    (``u - v_s h`` at standstill), with ``(1 - e^{-z})/z`` from its series for small ``z``, so
    the update is exact to ~1e-13 relative for any ``lambda h``.
    Saturation as :func:`rigidring.contact.saturated_tread_rate`: a tread at or beyond
    ``F_limit / k`` does not move further out, one that crosses the limit stops on it.

    Parameters
    ----------
    u_m : float (m)
    v_slip_m_per_s, v_roll_abs_m_per_s : float (m/s)
        Slip velocity and rolling speed over the step.
    inv_sigma_per_m : float (1/m)
        ``1 / sigma``.
    k_tread_N_per_m, F_limit_N : float (N/m, N)
    h_s : float (s)
    """
    lam = abs(v_roll_abs_m_per_s) * inv_sigma_per_m
    z = lam * h_s
    if z < 0.1:
        # phi / h = (1 - e^{-z}) / z = sum_k (-z)^k / (k+1)!, truncated after k = 7: relative
        # error < z^8 / 9! < 3e-14 (math.expm1 costs ~50 ns in compiled code, this ~2 ns)
        phi = h_s * (1.0 - z * (1.0 / 2.0 - z * (1.0 / 6.0 - z * (1.0 / 24.0 - z * (
            1.0 / 120.0 - z * (1.0 / 720.0 - z * (1.0 / 5040.0 - z * (1.0 / 40320.0))))))))
    else:
        phi = np.divide(1.0 - math.exp(-z), lam)  # (1 - e^{-z}) / lambda, cancellation-free
    u_new = u_m - (lam * u_m + v_slip_m_per_s) * phi  # e^{-z} = 1 - lambda phi
    lim = F_limit_N if F_limit_N > 0.0 else 0.0
    if abs(k_tread_N_per_m * u_new) > lim and abs(u_new) > abs(u_m):
        if abs(k_tread_N_per_m * u_m) >= lim:
            u_new = u_m
        else:
            u_new = math.copysign(np.divide(lim, k_tread_N_per_m), u_new)
    return u_new


@njit_serial
def integrate_verlet(x0, t0, dt, n_steps, stride, p, road, u_t0, u_dt, u_table, x_out, y_out):
    """Real-time fixed-step scheme, one rhs evaluation per step; same arguments as
    :func:`integrate_rk4`.

    Velocity Verlet (kick-drift-kick) for the 9 mechanical DOFs ``q`` with velocities ``v``,
    the damper forces evaluated at the predicted end-of-step velocity, and the exact
    exponential update of the tread relaxation (:func:`tread_relaxation_step`) driven by the
    mid-step slip velocities::

        v+ = v_n + h/2 a_n                          (half kick)
        q_{n+1} = q_n + h v+                        (drift)
        u_{n+1} = relax(u_n; v_s(v+), |v_xa+|, F_lim,n)
        a_{n+1} = a(q_{n+1}, u_{n+1}, v+ + h/2 a_n, t_{n+1})   (the one evaluation)
        v_{n+1} = v+ + h/2 a_{n+1}                  (half kick)

    The predictor ``v+ + h/2 a_n = v_n + h a_n`` is O(h^2) from ``v_{n+1}``, so the damper
    forces carry an O(h^2) error and the scheme is second order (global error O(h^2)); without
    dampers it is exactly velocity Verlet (symplectic: bounded energy error O((omega h)^2),
    no secular drift). ``u`` moves like a position: on a tread that is a pure spring
    (``|V| = 0``) ``u_{n+1} - u_n = -h v_s(v+)`` is the Verlet drift of the contact point.

    Stability: an undamped mode needs ``omega h < 2``; the velocity predictor lowers the limit
    with the damping ratio ``zeta`` of the mode. Spectral radius of the one-step map of
    ``a = -omega^2 q - 2 zeta omega v`` (state ``q, v, a``) <= 1 up to ``omega h`` =
    2.00, 1.96, 1.92, 1.81, 1.64, 1.35, 1.13, 0.83, 0.47 at ``zeta`` =
    0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 1 (about ``2 / (1 + 2 zeta)`` for small zeta).
    The stiffest HLFS modes (~870 rad/s, rim-belt relative wind-up and vertical, zeta < 0.06)
    give ``omega h = 0.09`` at ``h = 0.1 ms``, 20x inside; the tread relaxation is exact for
    any step. Numerical
    frequency error ``(omega h)^2 / 24``, damping-ratio error ``O((omega h)^2)``.

    Outputs are evaluated at the stored (synchronous) states, one extra evaluation every
    ``stride`` steps. Inputs are sampled at the step times.

    References
    ----------
    Hairer, E., Lubich, C., Wanner, G. (2006). Geometric Numerical Integration, 2nd ed.,
    Springer, sec. I.1.4 (Stoermer-Verlet) and IX.3 (modified energy).
    Hochbruck, M., Ostermann, A. (2010). Exponential integrators. Acta Numerica 19, 209-286.
    """
    n = x0.shape[0]
    x = x0.copy()
    a = np.empty(N_DXDT_EXT)
    a_old = np.empty(9)
    scratch = np.empty(N_STATE)
    u = np.empty(N_INPUT + 1)
    y = np.empty(N_OUTPUT)
    no_y = np.empty(0)
    varying = u_table.shape[0] > 1
    input_at(t0, u_t0, u_dt, u_table, u)
    u[IN_TANPSI] = math.tan(u[IN_PSI])
    evaluate(x, u, p, road, a, y)
    for i in range(n):
        x_out[0, i] = x[i]
    for i in range(N_OUTPUT):
        y_out[0, i] = y[i]
    row = 1
    h2 = 0.5 * dt
    count = 0
    for step in range(n_steps):
        # half kick and drift
        for i in range(9):
            a_old[i] = a[9 + i]
            x[9 + i] += h2 * a_old[i]
            x[i] += dt * x[9 + i]
        # tread relaxation over the step, mid-step slip velocities (as in evaluate)
        if a[D_FZ] > 0.0:
            v_roll = abs(x[VX_A])
            v_sx = x[VX_B] - p[P_RE] * x[OM_B]
            v_sy = x[VY_B] + p[P_RLAT] * x[OMX_B] - x[VX_A] * u[IN_TANPSI]
            x[U_X] = tread_relaxation_step(x[U_X], v_sx, v_roll, p[P_INV_SIGX], p[P_KCX],
                                           a[D_FXLIM], dt)
            x[U_Y] = tread_relaxation_step(x[U_Y], v_sy, v_roll, p[P_INV_SIGY], p[P_KCY],
                                           a[D_FYLIM], dt)
        # predicted end-of-step velocities for the dampers; the one evaluation
        for i in range(9):
            x[9 + i] += h2 * a_old[i]
        if varying:
            input_at(t0 + (step + 1) * dt, u_t0, u_dt, u_table, u)
            u[IN_TANPSI] = math.tan(u[IN_PSI])
        evaluate(x, u, p, road, a, no_y)
        # second half kick: v_{n+1} = v+ + h/2 a_{n+1}
        for i in range(9):
            x[9 + i] += h2 * (a[9 + i] - a_old[i])
        count += 1
        if count == stride:
            count = 0
            evaluate(x, u, p, road, scratch, y)
            for i in range(n):
                x_out[row, i] = x[i]
            for i in range(N_OUTPUT):
                y_out[row, i] = y[i]
            row += 1
    return row

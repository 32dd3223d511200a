"""Compiled tire-terrain forces of the tractor: one call per MuJoCo step over all wheels.

Called between ``mj_step1`` (positions, velocities, ``cvel`` known) and ``mj_step2``
(actuation, acceleration, integration), :func:`tire_forces` reads the belt body states of the
four wheels from MjData arrays, computes the contact-patch forces of the rigid-ring model on
the current terrain, writes them to ``xfrc_applied`` and writes the drive, steering and
drawbar inputs. Only flat arrays and scalars cross the boundary; nothing calls back into Python.

Per wheel (Zegelaar & Pacejka 1997; Pacejka 2012 ch. 7, 9; Wong 2008 ch. 2, 4):

* residual spring ``k_vr`` (damper ``c_vr``) between the belt and the ground, unilateral
  (:func:`rigidring.contact.vertical_contact_force`); on a profile the ground is the rigid-wheel
  envelope of the belt circle (nearest profile point to the belt centre);
* on soft soil the residual spring is in series with the soil: the contact depth ``z`` below
  the original surface solves ``k_vr (e - z) = W(z)``, ``W`` the Bekker pressure
  ``p = (k_c/b + k_phi) z^n`` integrated over the arc of the deflected tire (approximated as a
  circle of radius ``R`` through the contact point), with elastic reloading ``k_u`` where the
  soil was pressed before (rut memory on a height grid, Wong 2008 sec. 2.5);
* longitudinal and lateral tread springs ``k_k/a`` and ``k_f/sigma`` with first-order slip
  relaxation (:func:`rigidring.contact.tread_deflection_rate`, exact exponential update per step),
  saturated by friction (rigid ground) or by the Janosi-Hanamoto shear force with the
  Mohr-Coulomb limit ``A c + W tan(phi)`` (soil);
* aligning moment (:func:`rigidring.contact.aligning_moment`), rolling resistance moment
  (:func:`rigidring.contact.rolling_resistance_moment`) and, on soil, the compaction resistance
  ``b int p dz`` from the horizontal component of the pressure on the front arc (Bekker 1956).

Load-dependent parameters (``KERNEL_SYMBOLS`` of :mod:`vehicle.tires`) are interpolated linearly
in the vertical load of the previous step from arrays ``tab_loads``, ``tab`` (the pressure was
fixed when the arrays were built).

Layers (as in FBPIC): scalar functions (:func:`interp_load`, :func:`grid_depth`,
:func:`soil_pressure`, :func:`janosi_factor`, :func:`profile_envelope`, :func:`soil_contact`,
:func:`write_rut`), the per-step loop over wheels :func:`tire_forces`, and the compiled step
loop :func:`run_steps`; :class:`vehicle.sim.TractorSim` owns the arrays.

Simplifications (stated, not hidden): the residual deflection on flat ground and soil is taken
along the vertical (camber changes it to second order only); the deflected tire meets the soil
as a circle of radius ``R`` through its contact point (no flat patch); the effective rolling
radius is ``R - deflection / 3``; lateral soil bulldozing is not modelled; the soil's own
rebound on unloading is neglected (plastic soil).

References
----------
Bekker, M.G. (1956). Theory of Land Locomotion. University of Michigan Press.
Janosi, Z., Hanamoto, B. (1961). The analytical determination of drawbar pull as a function of
slip for tracked vehicles in deformable soils. Proc. 1st ISTVS Conf., Turin.
Wong, J.Y. (2008). Theory of Ground Vehicles, 4th ed., Wiley: eqs. 2.39-2.44 (repetitive
loading), 2.56 (shear), 4.1-4.16 (rigid wheel).
Zegelaar, P.W.A., Pacejka, H.B. (1997). Vehicle System Dynamics 27(S1), 65-79.
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., ch. 7 and 9.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from rigidring._jit import njit_serial
from rigidring.contact import (aligning_moment, rolling_resistance_moment,
                               tread_deflection_rate, vertical_contact_force)

# ---- integer wheel data wi[w, :]
WI_BELT, WI_RIM, WI_MOTOR, WI_TYPE, WI_DRIVEN, WI_AXLE, WI_SERVO = range(7)
N_WI = 7
# ---- float wheel data wc[w, :]
WC_R, WC_WIDTH, WC_RRC, WC_MU = range(4)
N_WC = 4
# ---- kernel table rows (same order as vehicle.tires.KERNEL_SYMBOLS)
T_KVR, T_CVR, T_KK, T_A, T_KF, T_KM, T_SIGMA, T_MUX, T_MUY = range(9)
# ---- wheel state ws[w, :] (S_DZ: change of the soil contact depth over the last step, the
# predictor of the next step's Newton start)
S_U, S_V, S_FZ, S_Z, S_DZ = range(5)
N_WS = 5
# ---- wheel outputs wo[w, :]
(O_FX, O_FY, O_FZ, O_MZ, O_MRR, O_H, O_KAPPA, O_ALPHA, O_DEFL, O_SINK, O_PX, O_PY, O_PZ,
 O_RE, O_FLIM, O_SPIN, O_VX, O_VY, O_TORQUE, O_LC, O_FMC) = range(21)
N_WO = 21
# ---- terrain parameters tp[:]
(P_KIND, P_H0, P_N, P_KC, P_KPHI, P_C, P_TANPHI, P_K, P_KU, P_WRITE, P_GX0, P_GY0, P_GDX,
 P_PX0, P_PDX) = range(15)
N_TP = 15
FLAT, PROFILE, SOIL = 0, 1, 2
# ---- vehicle controls vc[:]
(C_STEER, C_MODE, C_DRIVE, C_DRAWBAR, C_GAIN, C_TMAX, C_WHEELBASE, C_TRACK, C_DT, C_VEPS,
 C_HX, C_HY, C_HZ) = range(13)
N_VC = 13
MODE_TORQUE, MODE_SPEED = 0, 1
# ---- vehicle integer data vi[:]
V_CHASSIS, V_STEER_L, V_STEER_R, V_NDRIVEN = range(4)
N_VI = 4

N_LINES = 3      # sample lines across the tread width on soil
N_HALF = 10      # samples on each side of the contact centre along the tread
N_PROFILE = 61   # samples of the rigid-wheel envelope on a profile


@njit_serial
def interp_load(loads, values, load):
    """Linear interpolation of ``values`` over the increasing grid ``loads`` at ``load``
    (N), clamped to the grid ends."""
    n = loads.shape[0]
    if load <= loads[0]:
        return values[0]
    if load >= loads[n - 1]:
        return values[n - 1]
    i = 0
    while i < n - 2 and load > loads[i + 1]:
        i += 1
    t = (load - loads[i]) / (loads[i + 1] - loads[i])
    return (1.0 - t) * values[i] + t * values[i + 1]


@njit_serial
def profile_height(prof, x0, dx, x):
    """Height (m) of a 1-D road profile sampled every ``dx`` from ``x0``, linear between
    samples, held constant beyond the ends."""
    n = prof.shape[0]
    f = (x - x0) / dx
    if f <= 0.0:
        return prof[0]
    if f >= n - 1:
        return prof[n - 1]
    i = int(f)
    t = f - i
    return (1.0 - t) * prof[i] + t * prof[i + 1]


@njit_serial
def grid_depth(grid, x0, y0, dx, x, y):
    """Rut depth (m, positive down) of the soil at (x, y): bilinear on the cell-centred grid
    (cell (i, j) centred at ``x0 + i dx, y0 + j dx``); 0 (virgin soil) outside."""
    inv = 1.0 / dx
    fx = (x - x0) * inv
    fy = (y - y0) * inv
    nx, ny = grid.shape
    if fx < 0.0 or fy < 0.0 or fx > nx - 1 or fy > ny - 1:
        return 0.0
    i = min(int(fx), nx - 2)
    j = min(int(fy), ny - 2)
    tx = fx - i
    ty = fy - j
    return ((1 - tx) * (1 - ty) * grid[i, j] + tx * (1 - ty) * grid[i + 1, j]
            + (1 - tx) * ty * grid[i, j + 1] + tx * ty * grid[i + 1, j + 1])


@njit_serial
def soil_pressure(z, s, k_eq, n, k_u):
    """Normal pressure (Pa) and its derivative (Pa/m) under a point of the tire at depth ``z``
    (m) below the original surface, where the soil was already pressed to depth ``s``.

    Virgin loading follows Bekker, ``p = k_eq z^n`` (``k_eq = k_c/b + k_phi``); below the
    previous maximum the soil reloads elastically, ``p = k_u (z - s)``, until it meets the virgin
    curve (Wong 2008, eq. 2.41 with a constant unloading-reloading modulus ``k_u``). No tension.
    """
    if z <= s or z <= 0.0:
        return 0.0, 0.0
    pv = k_eq * z ** n
    pe = k_u * (z - s)
    if pe < pv:
        return pe, k_u
    return pv, n * pv / z


@njit_serial
def janosi_factor(slip, length, K):
    """Janosi-Hanamoto ratio of developed to maximum shear force over a contact of length
    ``length`` (m) at slip ``slip`` (-), shear modulus ``K`` (m):
    ``1 - K/(i l) (1 - exp(-i l / K))`` (Wong 2008, eq. 4.13 for uniform pressure)."""
    x = abs(slip) * length / K
    if x < 1e-6:
        return 0.5 * x
    return 1.0 - (1.0 - math.exp(-x)) / x


@njit_serial
def _soil_load(zw, e, R, xs, wgt, sdep, k_eq, n, k_u, out):
    """Bekker load W (N), dW/dz, horizontal force H (N) on the front/back arcs, contact
    length (m) and dH/dz at contact depth ``zw``; samples at ``xs`` (m) with weights ``wgt``
    (m^2) and rut depths ``sdep``. Writes ``out[0:5]``."""
    W = 0.0
    dW = 0.0
    H = 0.0
    dH = 0.0
    xmin = 1e9
    xmax = -1e9
    m = xs.shape[0]
    inv_R = 1.0 / R
    half_inv_R = 0.5 * inv_R
    j = 0  # k % m without an integer division per sample
    for k in range(sdep.shape[0]):
        x = xs[j]
        j += 1
        if j == m:
            j = 0
        z = zw - x * x * half_inv_R
        p, dp = soil_pressure(z, sdep[k], k_eq, n, k_u)
        if p > 0.0:
            wk = wgt[k]
            W += p * wk
            dW += dp * wk
            H += p * wk * x * inv_R
            dH += dp * wk * x * inv_R
            if x < xmin:
                xmin = x
            if x > xmax:
                xmax = x
    out[0] = W
    out[1] = dW
    out[2] = H
    out[3] = xmax - xmin if xmax >= xmin else 0.0
    out[4] = dH


@njit_serial
def profile_envelope(prof, x0, dx, cx, cy, cz, ax, ay, R):
    """Rigid-wheel envelope of a road profile: the profile point nearest to the belt centre
    (cx, cy, cz) within +-0.95 R along the wheel heading (horizontal, ``axis x z``).

    Returns
    -------
    defl : float (m)
        ``R`` minus the distance to that point (penetration of the belt circle).
    nx, ny, nz : float
        Unit vector from that point to the centre (contact normal).
    """
    hx = ay
    hy = -ax
    hn = math.sqrt(hx * hx + hy * hy)
    hx /= hn
    hy /= hn
    best = -1e9
    bx = cx
    by = cy
    bz = 0.0
    for j in range(N_PROFILE):
        s = R * 0.95 * (2.0 * j / (N_PROFILE - 1) - 1.0)
        px = cx + s * hx
        py = cy + s * hy
        pz = profile_height(prof, x0, dx, px)
        pen = R - math.sqrt((cx - px) ** 2 + (cy - py) ** 2 + (cz - pz) ** 2)
        if pen > best:
            best = pen
            bx = px
            by = py
            bz = pz
    dist = R - best
    if dist > 1e-9:
        return best, (cx - bx) / dist, (cy - by) / dist, (cz - bz) / dist
    return best, 0.0, 0.0, 1.0


@njit_serial
def soil_contact(grid, tp, cx, cy, e, R, width, hx, hy, qx, qy, z_prev, k_vr, xs, wgt, sdep,
                 res):
    """Contact depth ``z`` (m below the original surface) of a tire whose undeformed circle
    reaches depth ``e``, on Bekker soil with the rut grid: the root of
    ``k_vr (e - z) = W(z)`` (residual spring in series with the soil), by Newton from
    ``z_prev`` (the caller passes the last depth plus the last step's change), safeguarded by
    bisection inside the bracket found so far (g(e) >= 0). Once a Newton step is below 1 um it
    is taken without a further evaluation: ``W``, ``H`` move along their derivatives, and the
    depth error left is of second order in the step (about 1e-11 m where W is smooth; at most
    the step, 1 um or k_vr * 1 um < 1 N, where a sample crosses the reloading kink).

    The soil is sampled along the tread (heading (hx, hy), lateral (qx, qy), horizontal unit
    vectors) over +-1.05 sqrt(2 R e), the rut depth at each sample the mean over ``N_LINES``
    points across the width. ``res`` receives :func:`_soil_load` at the returned depth.
    """
    k_eq = tp[P_KC] / width + tp[P_KPHI]
    nexp = tp[P_N]
    k_u = tp[P_KU]
    Lh = 1.05 * math.sqrt(2.0 * R * max(e, 1e-4))
    dxs = Lh / N_HALF
    for j in range(2 * N_HALF + 1):
        xs[j] = (j - N_HALF) * dxs
        wgt[j] = (dxs if 0 < j < 2 * N_HALF else 0.5 * dxs) * width
        acc_s = 0.0
        for li in range(N_LINES):
            yo = width * (li - 0.5 * (N_LINES - 1)) / N_LINES
            px = cx + xs[j] * hx + yo * qx
            py = cy + xs[j] * hy + yo * qy
            acc_s += grid_depth(grid, tp[P_GX0], tp[P_GY0], tp[P_GDX], px, py)
        sdep[j] = acc_s / N_LINES
    z = min(z_prev, e)
    _soil_load(z, e, R, xs, wgt, sdep, k_eq, nexp, k_u, res)
    g = res[0] - k_vr * (e - z)
    hi = e
    lo = -1e9
    for it in range(30):
        if g > 0.0:
            hi = z
        else:
            lo = z
        step = g / (res[1] + k_vr)
        if abs(step) < 1e-6:
            # last Newton step taken to first order: res follows its derivatives
            z -= step
            res[0] -= res[1] * step
            res[2] -= res[4] * step
            break
        zn = z - step
        if zn >= hi or zn <= lo:
            zn = 0.5 * (lo + hi)
        z = zn
        _soil_load(z, e, R, xs, wgt, sdep, k_eq, nexp, k_u, res)
        g = res[0] - k_vr * (e - z)
    return z


@njit_serial
def write_rut(grid, tp, cx, cy, hx, hy, qx, qy, width, R, z):
    """Rut memory: the cells under the tread (within one cell ahead and behind the contact
    centre) are left at the tire's depth ``z - x^2/2R`` where that is deeper than before."""
    gdx = tp[P_GDX]
    inv_gdx = 1.0 / gdx
    # spacing <= one cell, so every cell under the tread is reached
    nlat = int(math.ceil(width / gdx)) + 1
    gnx, gny = grid.shape
    for li in range(nlat):
        yo = -0.5 * width + width * li / max(nlat - 1, 1)
        for s3 in range(-1, 2):
            xo = s3 * gdx
            px = cx + xo * hx + yo * qx
            py = cy + xo * hy + yo * qy
            gi = int(math.floor((px - tp[P_GX0]) * inv_gdx + 0.5))
            gj = int(math.floor((py - tp[P_GY0]) * inv_gdx + 0.5))
            if 0 <= gi < gnx and 0 <= gj < gny:
                zz = z - xo * xo / (2.0 * R)
                if zz > grid[gi, gj]:
                    grid[gi, gj] = zz


@njit_serial
def tire_forces(xpos, xipos, xmat, cvel, subtree_com, xfrc, ctrl, wi, wc, tab_loads, tab, ws,
                wo, tp, prof, grid, vc, vi):
    """Contact forces of all wheels and the vehicle inputs, for one MuJoCo step.

    Parameters
    ----------
    xpos, xipos, xmat, cvel, subtree_com : MjData arrays (read)
    xfrc, ctrl : MjData arrays (written: belt and chassis ``xfrc_applied``, motor and steering
        controls)
    wi, wc : wheel integer and float data (see ``WI_*``, ``WC_*``)
    tab_loads : (n_types, n_load) grid loads (N); tab : (n_types, n_sym, n_load) SI values
    ws : (n_wheel, N_WS) wheel state (tread deflections u, v (m), last load (N), soil contact
        depth (m)), advanced by one step
    wo : (n_wheel, N_WO) outputs of the step (forces N, moments N m, slips, m, m/s)
    tp, prof, grid : terrain parameters, road profile heights (m), soil rut-depth grid (m)
    vc, vi : vehicle controls and indices (see ``C_*``, ``V_*``)
    """
    dt = vc[C_DT]
    veps = vc[C_VEPS]
    kind = int(tp[P_KIND])
    ch = vi[V_CHASSIS]
    com = subtree_com[ch]
    nw = wi.shape[0]
    nlin = 2 * N_HALF + 1
    xs = np.empty(2 * N_HALF + 1)
    wgt = np.empty(nlin)
    sdep = np.empty(nlin)
    res = np.empty(5)
    # ---- steering: Ackermann angles of the two front wheels from the single-track angle
    d = vc[C_STEER]
    Lw = vc[C_WHEELBASE]
    half_t = 0.5 * vc[C_TRACK]
    if abs(d) > 1e-9:
        Rt = Lw / math.tan(d)
        ctrl[vi[V_STEER_L]] = math.atan(Lw / (Rt - half_t))
        ctrl[vi[V_STEER_R]] = math.atan(Lw / (Rt + half_t))
    else:
        ctrl[vi[V_STEER_L]] = 0.0
        ctrl[vi[V_STEER_R]] = 0.0
    for w in range(nw):
        b = wi[w, WI_BELT]
        typ = wi[w, WI_TYPE]
        R = wc[w, WC_R]
        width = wc[w, WC_WIDTH]
        cx = xipos[b, 0]
        cy = xipos[b, 1]
        cz = xipos[b, 2]
        # spin axis (body y) in world
        ax = xmat[b, 1]
        ay = xmat[b, 4]
        az = xmat[b, 7]
        ox = cvel[b, 0]
        oy = cvel[b, 1]
        oz = cvel[b, 2]
        rx = cx - com[0]
        ry = cy - com[1]
        rz = cz - com[2]
        vx = cvel[b, 3] + oy * rz - oz * ry
        vy = cvel[b, 4] + oz * rx - ox * rz
        vz = cvel[b, 5] + ox * ry - oy * rx
        spin = ox * ax + oy * ay + oz * az
        # load-dependent parameters at the last load
        Fq = ws[w, S_FZ]
        k_vr = interp_load(tab_loads[typ], tab[typ, T_KVR], Fq)
        c_vr = interp_load(tab_loads[typ], tab[typ, T_CVR], Fq)
        k_k = interp_load(tab_loads[typ], tab[typ, T_KK], Fq)
        a_c = interp_load(tab_loads[typ], tab[typ, T_A], Fq)
        k_f = interp_load(tab_loads[typ], tab[typ, T_KF], Fq)
        k_M = interp_load(tab_loads[typ], tab[typ, T_KM], Fq)
        sig = interp_load(tab_loads[typ], tab[typ, T_SIGMA], Fq)
        mux = interp_load(tab_loads[typ], tab[typ, T_MUX], Fq) * wc[w, WC_MU]
        muy = interp_load(tab_loads[typ], tab[typ, T_MUY], Fq) * wc[w, WC_MU]
        # ---- contact normal n, deflection, normal force
        nx = 0.0
        ny = 0.0
        nz = 1.0
        H = 0.0
        lc = 0.0
        sink = 0.0
        defl = 0.0
        Fz = 0.0
        if kind == PROFILE:
            defl, nx, ny, nz = profile_envelope(prof, tp[P_PX0], tp[P_PDX], cx, cy, cz, ax, ay,
                                                R)
            rate = -(vx * nx + vy * ny + vz * nz)
            Fz = vertical_contact_force(defl, rate, k_vr, c_vr)
        elif kind == FLAT:
            defl = R - (cz - tp[P_H0])
            Fz = vertical_contact_force(defl, -vz, k_vr, c_vr)
        # wheel heading and lateral directions in the contact plane
        ex = ay * nz - az * ny
        ey = az * nx - ax * nz
        ez = ax * ny - ay * nx
        en = math.sqrt(ex * ex + ey * ey + ez * ez)
        ex /= en
        ey /= en
        ez /= en
        lx = ny * ez - nz * ey
        ly = nz * ex - nx * ez
        lz = nx * ey - ny * ex
        if kind == SOIL:
            # depth of the undeformed belt circle's bottom below the original surface
            e = R - (cz - tp[P_H0])
            hxn = math.sqrt(ex * ex + ey * ey)
            hx = ex / hxn
            hy = ey / hxn
            lxn = math.sqrt(lx * lx + ly * ly)
            qx = lx / lxn
            qy = ly / lxn
            z = soil_contact(grid, tp, cx, cy, e, R, width, hx, hy, qx, qy,
                             ws[w, S_Z] + ws[w, S_DZ], k_vr, xs, wgt, sdep, res)
            ws[w, S_DZ] = z - ws[w, S_Z]
            Fz = res[0]
            H = res[2]
            lc = res[3]
            defl = e - z
            sink = z
            ws[w, S_Z] = z
            if tp[P_WRITE] > 0.0 and Fz > 0.0:
                write_rut(grid, tp, cx, cy, hx, hy, qx, qy, width, R, z)
        if Fz < 0.0:
            Fz = 0.0
        R_e = R - max(defl, 0.0) / 3.0
        v_x = vx * ex + vy * ey + vz * ez
        v_y = vx * lx + vy * ly + vz * lz
        v_sx = v_x - spin * R_e
        v_sy = v_y
        kap_den = max(abs(v_x), veps)
        kappa = -v_sx / kap_den
        alpha = math.atan2(-v_y, max(abs(v_x), veps))
        # ---- tread forces with saturation
        k_tx = k_k / a_c
        k_ty = k_f / sig
        u = ws[w, S_U]
        v = ws[w, S_V]
        Fx = 0.0
        Fy = 0.0
        Mz = 0.0
        Mrr = 0.0
        flim = 0.0
        if Fz > 0.0:
            Fxl = k_tx * u
            Fyl = k_ty * v
            Fx = Fxl
            Fy = Fyl
            if kind == SOIL:
                Fmax = width * lc * tp[P_C] + Fz * tp[P_TANPHI]
                islip = math.sqrt(kappa * kappa + math.tan(alpha) ** 2)
                flim = Fmax * janosi_factor(islip, max(lc, 1e-3), tp[P_K])
                mag = math.sqrt(Fx * Fx + Fy * Fy)
                if mag > flim:
                    sc = flim / mag
                    Fx *= sc
                    Fy *= sc
                lim_y = Fmax
            else:
                flim = mux * Fz
                lim_y = muy * Fz
                r2 = (Fx / flim) ** 2 + (Fy / lim_y) ** 2
                if r2 > 1.0:
                    sc = 1.0 / math.sqrt(r2)
                    Fx *= sc
                    Fy *= sc
            u = Fx / k_tx
            v = Fy / k_ty
            Mz = aligning_moment(k_M, Fyl / k_f, Fz, lim_y, k_f)
            Mrr = rolling_resistance_moment(wc[w, WC_RRC], Fz, R_e, spin, 0.5)
            # exact update of du/dt = -v_s - |V| u / sigma over the step (V frozen)
            lam_x = abs(v_x) / a_c
            lam_y = abs(v_x) / sig
            if lam_x * dt > 1e-9:
                uss = -v_sx / lam_x
                u = uss + (u - uss) * math.exp(-lam_x * dt)
            else:
                u += dt * tread_deflection_rate(u, v_sx, 0.0, a_c)
            if lam_y * dt > 1e-9:
                vss = -v_sy / lam_y
                v = vss + (v - vss) * math.exp(-lam_y * dt)
            else:
                v += dt * tread_deflection_rate(v, v_sy, 0.0, sig)
        else:
            u = 0.0
            v = 0.0
        ws[w, S_U] = u
        ws[w, S_V] = v
        ws[w, S_FZ] = Fz
        # ---- force on the belt: tread forces at the contact point (lever R_e below the
        # centre along n); the soil pressure resultant (W, H) is radial, through the centre
        Fxt = Fx - H
        fx = Fxt * ex + Fy * lx + Fz * nx
        fy = Fxt * ey + Fy * ly + Fz * ny
        fz = Fxt * ez + Fy * lz + Fz * nz
        qx = -R_e * nx
        qy = -R_e * ny
        qz = -R_e * nz
        gx = Fx * ex + Fy * lx
        gy = Fx * ey + Fy * ly
        gz = Fx * ez + Fy * lz
        xfrc[b, 0] = fx
        xfrc[b, 1] = fy
        xfrc[b, 2] = fz
        xfrc[b, 3] = qy * gz - qz * gy + Mz * nx + Mrr * ax
        xfrc[b, 4] = qz * gx - qx * gz + Mz * ny + Mrr * ay
        xfrc[b, 5] = qx * gy - qy * gx + Mz * nz + Mrr * az
        # ---- drive torque on the rim
        # torque mode: open differentials, equal torque per driven wheel; speed mode: the
        # (implicitly integrated) velocity servo holds omega = v_drive / R_e
        T = 0.0
        om_t = 0.0
        if wi[w, WI_DRIVEN] > 0:
            if int(vc[C_MODE]) == MODE_TORQUE:
                T = vc[C_DRIVE] / vi[V_NDRIVEN]
            else:
                om_t = vc[C_DRIVE] / R_e
        ctrl[wi[w, WI_MOTOR]] = T
        ctrl[wi[w, WI_SERVO]] = om_t
        wo[w, O_FX] = Fx
        wo[w, O_FY] = Fy
        wo[w, O_FZ] = Fz
        wo[w, O_MZ] = Mz
        wo[w, O_MRR] = Mrr
        wo[w, O_H] = H
        wo[w, O_KAPPA] = kappa
        wo[w, O_ALPHA] = alpha
        wo[w, O_DEFL] = defl
        wo[w, O_SINK] = sink
        wo[w, O_PX] = cx + qx
        wo[w, O_PY] = cy + qy
        wo[w, O_PZ] = cz + qz
        wo[w, O_RE] = R_e
        wo[w, O_FLIM] = flim
        wo[w, O_SPIN] = spin
        wo[w, O_VX] = v_x
        wo[w, O_VY] = v_y
        wo[w, O_TORQUE] = T
        wo[w, O_LC] = lc
        wo[w, O_FMC] = width * lc * tp[P_C] + Fz * tp[P_TANPHI] if kind == SOIL else flim
    # ---- drawbar: horizontal pull backwards along the chassis heading, at the hitch
    F = vc[C_DRAWBAR]
    hxw = xmat[ch, 0]
    hyw = xmat[ch, 3]
    hn = math.sqrt(hxw * hxw + hyw * hyw)
    fxw = -F * hxw / hn
    fyw = -F * hyw / hn
    px = xpos[ch, 0] + xmat[ch, 0] * vc[C_HX] + xmat[ch, 1] * vc[C_HY] + xmat[ch, 2] * vc[C_HZ]
    py = xpos[ch, 1] + xmat[ch, 3] * vc[C_HX] + xmat[ch, 4] * vc[C_HY] + xmat[ch, 5] * vc[C_HZ]
    pz = xpos[ch, 2] + xmat[ch, 6] * vc[C_HX] + xmat[ch, 7] * vc[C_HY] + xmat[ch, 8] * vc[C_HZ]
    rx = px - xipos[ch, 0]
    ry = py - xipos[ch, 1]
    rz = pz - xipos[ch, 2]
    xfrc[ch, 0] = fxw
    xfrc[ch, 1] = fyw
    xfrc[ch, 2] = 0.0
    xfrc[ch, 3] = -rz * fyw
    xfrc[ch, 4] = rz * fxw
    xfrc[ch, 5] = rx * fyw - ry * fxw


# ---------------------------------------------------------------------------- compiled loop
@intrinsic
def _call_c2(typingctx, fn_addr, arg0, arg1):
    """Call the C function at address ``fn_addr`` as ``void f(void*, void*)`` (used for
    ``mj_step1(m, d)`` and ``mj_step2(m, d)``; addresses from :func:`mujoco_step_addresses`)."""
    sig = types.void(types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):
        fa, a0, a1 = args
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp])
        fptr = builder.inttoptr(fa, fnty.as_pointer())
        builder.call(fptr, [builder.inttoptr(a0, vp), builder.inttoptr(a1, vp)])
        return context.get_dummy_value()

    return sig, codegen


@njit_serial
def run_steps(n, step1, step2, m_addr, d_addr, xpos, xipos, xmat, cvel, subtree_com, xfrc,
              ctrl, wi, wc, tab_loads, tab, ws, wo, tp, prof, grid, vc, vi):
    """``n`` MuJoCo steps with the tire forces in between, entirely in compiled code:
    ``mj_step1``; :func:`tire_forces`; ``mj_step2``. The MjData arrays are views of the
    ``mjData`` at ``d_addr``, so they follow the steps."""
    for _ in range(n):
        _call_c2(step1, m_addr, d_addr)
        tire_forces(xpos, xipos, xmat, cvel, subtree_com, xfrc, ctrl, wi, wc, tab_loads, tab,
                    ws, wo, tp, prof, grid, vc, vi)
        _call_c2(step2, m_addr, d_addr)


def mujoco_step_addresses() -> tuple[int, int]:
    """Addresses of ``mj_step1`` and ``mj_step2`` in the MuJoCo library the Python bindings
    loaded (the same shared object, so the same code and globals)."""
    import ctypes
    import glob
    import os

    import mujoco

    libs = sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so*")))
    libs += sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco*.dylib")))
    if not libs:
        raise RuntimeError("libmujoco not found beside the mujoco Python package")
    lib = ctypes.CDLL(libs[0])
    return (ctypes.cast(lib.mj_step1, ctypes.c_void_p).value,
            ctypes.cast(lib.mj_step2, ctypes.c_void_p).value)

"""Linear pitch-plane model of the parked tractor (python-control), for the bounce and pitch
modes.

The model is built from the same data as the MuJoCo model (body masses and inertias of the
compiled MjModel, tire parameters at the static loads), linearised about the static state on
rigid level ground with the wheels free to roll:

* the rigid assembly (chassis, front axle, knuckles, rims' and carriers' translation):
  surge ``x``, heave ``z`` and pitch ``theta`` of the rear-axle-centre frame;
* per axle (left and right lumped, so every mass and spring counts twice): belt translation
  ``x_b, z_b`` relative to the rim (sidewall springs ``k_bx, k_bz``, dampers ``c_bx, c_bz``),
  the rim spin ``phi_a`` and belt spin ``phi_b`` (absolute), joined by ``k_btheta, c_btheta``;
* contact: residual spring ``k_vr`` and damper ``c_vr`` vertically under the belt; the tread
  spring ``k_k / a`` on the contact slip displacement ``x_b,abs - R_e phi_b`` at standstill
  (the relaxation element is a pure spring at zero speed); the rolling-resistance moment
  linearised at zero spin (``rrc F_z R_e / omega_eps``).

``M q'' + C q' + K q = 0``; the state space is ``x = [q, q']`` (python-control ``ss``).

References
----------
Zegelaar, P.W.A., Pacejka, H.B. (1997). Vehicle System Dynamics 27(S1), 65-79.
Gillespie, T.D. (1992). Fundamentals of Vehicle Dynamics, SAE, ch. 5 (bounce and pitch).
"""

from __future__ import annotations

import numpy as np

from .build import WHEELS

__all__ = ["pitch_plane_matrices", "pitch_plane_ss", "bounce_pitch_modes"]

STATES = ("x", "z", "theta", "xb_f", "zb_f", "phia_f", "phib_f", "xb_r", "zb_r", "phia_r",
          "phib_r")


def pitch_plane_matrices(sim):
    """``(M, C, K)`` of the 11-DOF pitch-plane model of ``sim`` (a :class:`TractorSim`) at its
    static loads, coordinates :data:`STATES` (m, rad)."""
    import mujoco

    m = sim.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    ch = m.body("chassis").id
    front, rear = sim.tire_sets
    Ff, Fr = sim.axle_loads_static
    p = {0: front.at(Ff / 2), 1: rear.at(Fr / 2)}
    # rigid assembly: every body except belts; rims and carriers translate with it
    belts = {m.body(f"belt_{n}").id for n, _, _ in WHEELS}
    rims = {m.body(f"rim_{n}").id for n, _, _ in WHEELS}
    origin = d.xpos[ch].copy()
    Mrb = 0.0
    Sx = 0.0
    Sz = 0.0
    Iy = 0.0
    for b in range(1, m.nbody):
        if b in belts:
            continue
        mb = m.body_mass[b]
        c = d.xipos[b] - origin
        Mrb += mb
        Sx += mb * c[0]
        Sz += mb * c[2]
        # pitch inertia about the origin; a rim's own spin inertia belongs to phi_a
        Iy += mb * (c[0] ** 2 + c[2] ** 2)
        if b not in rims:
            Iy += (d.ximat[b].reshape(3, 3) @ np.diag(m.body_inertia[b])
                   @ d.ximat[b].reshape(3, 3).T)[1, 1]
    n = len(STATES)
    M = np.zeros((n, n))
    C = np.zeros((n, n))
    Kmat = np.zeros((n, n))
    M[0, 0] = M[1, 1] = Mrb
    M[0, 2] = M[2, 0] = Sz      # x = x0 + theta z  (rotation about +y)
    M[1, 2] = M[2, 1] = -Sx     # z = z0 - theta x
    M[2, 2] = Iy
    for ax in (0, 1):
        tp = p[ax]
        ip = tp.in_plane
        F = (Ff if ax == 0 else Fr) / 2
        n_b = f"belt_{'fl' if ax == 0 else 'rl'}"
        bc = d.xpos[m.body(n_b).id] - origin
        i0 = 3 + 4 * ax
        ixb, izb, ipa, ipb = i0, i0 + 1, i0 + 2, i0 + 3
        mcar = 2 * m.body_mass[m.body(f"carrier_{'fl' if ax == 0 else 'rl'}").id]
        mb = 2 * ip.m_b + mcar
        # belt absolute translation = rim translation + relative (x_b, z_b)
        # rim translation: (x + theta zc, z - theta xc); build T so that X_abs = T q
        Tx = np.zeros(n)
        Tz = np.zeros(n)
        Tx[0], Tx[2], Tx[ixb] = 1.0, bc[2], 1.0
        Tz[1], Tz[2], Tz[izb] = 1.0, -bc[0], 1.0
        M += mb * (np.outer(Tx, Tx) + np.outer(Tz, Tz))
        # the carriers were counted in the rigid assembly already; remove their double count
        Tx0 = Tx.copy()
        Tx0[ixb] = 0.0
        Tz0 = Tz.copy()
        Tz0[izb] = 0.0
        M -= mcar * (np.outer(Tx0, Tx0) + np.outer(Tz0, Tz0))
        I_ay = m.body_inertia[m.body(f"rim_{'fl' if ax == 0 else 'rl'}").id][1]
        M[ipa, ipa] += 2 * I_ay
        M[ipb, ipb] += 2 * ip.I_by
        # sidewall springs and dampers (relative coordinates)
        Kmat[ixb, ixb] += 2 * ip.k_bx
        Kmat[izb, izb] += 2 * ip.k_bz
        C[ixb, ixb] += 2 * ip.c_bx
        C[izb, izb] += 2 * ip.c_bz
        t = np.zeros(n)
        t[ipb], t[ipa] = 1.0, -1.0
        Kmat += 2 * ip.k_btheta * np.outer(t, t)
        C += 2 * ip.c_btheta * np.outer(t, t)
        # rim bearing damping (relative to the hub, which pitches with theta)
        t = np.zeros(n)
        t[ipa], t[2] = 1.0, -1.0
        C += 2 * m.dof_damping[m.joint(f"spin_rim_{'fl' if ax == 0 else 'rl'}").dofadr[0]] \
            * np.outer(t, t)
        # residual vertical spring and damper to the ground
        Kmat += 2 * ip.k_vr * np.outer(Tz, Tz)
        C += 2 * ip.c_vr * np.outer(Tz, Tz)
        # tread spring on the slip displacement s = x_b,abs - R_e phi_b
        R_e = ip.R - F / ip.k_vr / 3.0
        s = Tx.copy()
        s[ipb] -= R_e
        Kmat += 2 * (ip.k_k / ip.a) * np.outer(s, s)
        # rolling resistance moment linearised at zero spin (kernel: omega_eps = 0.5 rad/s)
        C[ipb, ipb] += 2 * sim.params.rrc_rigid * F * R_e / 0.5
    return M, C, Kmat


def pitch_plane_ss(sim):
    """python-control state-space model ``x' = A x`` of :func:`pitch_plane_matrices` with the
    heave and pitch as outputs."""
    import control

    M, C, Kmat = pitch_plane_matrices(sim)
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kmat, -Minv @ C]])
    B = np.zeros((2 * n, 1))
    Cout = np.zeros((2, 2 * n))
    Cout[0, 1] = 1.0
    Cout[1, 2] = 1.0
    names = list(STATES) + ["d" + s for s in STATES]
    return control.ss(A, B, Cout, np.zeros((2, 1)), states=names, inputs=["none"],
                      outputs=["z", "theta"], name="tractor_pitch_plane")


def bounce_pitch_modes(sim):
    """Bounce and pitch modes of the linear model.

    Returns
    -------
    list of dict
        For the two lowest oscillatory modes with chassis heave or pitch participation:
        ``{"name": "bounce" | "pitch", "f_Hz": damped frequency, "zeta": damping ratio,
        "shape": real mode shape of the coordinates (normalised)}``; "bounce" is the mode with
        the larger heave-to-pitch ratio measured at the wheelbase midpoint.
    """
    import control

    sys = pitch_plane_ss(sim)
    A = sys.A
    w, V = np.linalg.eig(A)
    n = A.shape[0] // 2
    L = sim.params.wheelbase_m
    modes = []
    for k in range(w.size):
        if w[k].imag <= 1e-6:
            continue
        v = V[:n, k]
        # phase so that the chassis motion is real
        ref = v[1] if abs(v[1]) > abs(v[2]) * L / 2 else v[2]
        v = v / ref
        heave = abs(v[1] - v[2] * L / 2)  # vertical motion at the wheelbase midpoint
        pitch = abs(v[2]) * L / 2
        chassis = heave + pitch
        belt = max(abs(v[4]), abs(v[8]))
        if chassis < 0.5 * belt or abs(v[0]) > 5 * chassis:
            continue
        modes.append({"f_Hz": abs(w[k].imag) / (2 * np.pi), "zeta": -w[k].real / abs(w[k]),
                      "omega_n": abs(w[k]), "shape": v.real, "heave": heave, "pitch": pitch})
    modes.sort(key=lambda m: m["f_Hz"])
    modes = modes[:2]
    if len(modes) < 2:
        raise RuntimeError("linear model: bounce and pitch modes not found")
    b = max(modes, key=lambda m: m["heave"] / max(m["pitch"], 1e-12))
    for m in modes:
        m["name"] = "bounce" if m is b else "pitch"
    del control
    return modes

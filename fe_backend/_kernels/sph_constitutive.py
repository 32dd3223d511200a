"""Elastic-perfectly plastic Drucker-Prager soil: stress update and artificial stress kernels.

Stress in Voigt order (xx, yy, zz, xy, xz, yz), tension positive (Pa). One step of length
``dt`` (s) from the velocity gradient L (dv^a/dx^b) of :mod:`sph_rates`:

1. Elastic predictor with the Jaumann rate (Bui et al. 2008, Eq. 29 without the plastic term):
   sigma* = sigma + dt (W sigma - sigma W + 2 G dev(D) + K tr(D) I),
   D = (L + L^T) / 2, W = (L - L^T) / 2.
2. Return mapping onto f = sqrt(J2) + alpha_phi I1 - k_c = 0 with the non-associated potential
   g = sqrt(J2) + alpha_psi I1: if f(sigma*) > 0, dgamma = f / (G + 9 K alpha_phi alpha_psi),
   s = s* (1 - G dgamma / sqrt(J2*)), I1 = I1* - 9 K alpha_psi dgamma (closed form for a cone;
   de Souza Neto et al. 2008, Sec. 8.3.3). A return past the apex, or a trial state beyond the
   apex in tension (I1* > k_c / alpha_phi), goes to the apex s = 0, I1 = k_c / alpha_phi
   (Bui et al. 2008's tension-cracking treatment).

3. Optional compaction cap (:func:`update_stress_cap`): a flat cap on the mean pressure
   p = -I1 / 3 (compression positive), f_cap = p - p_c(kappa) <= 0, hardening with the
   compactive plastic volumetric strain kappa: p_c(kappa) = p_c0 + H kappa^m. The cap's flow
   is associated (purely volumetric), so a cap return changes only p:
   p = p* - K dkappa with p* - K dkappa = p_c(kappa + dkappa), a scalar equation solved by a
   safeguarded Newton iteration (:func:`cap_return`). The cap is the limit of DiMaggio and
   Sandler's (1971) elliptical cap for a vanishing aspect ratio; its hardening on the plastic
   volumetric strain is theirs (and Simo et al. 1988, LS-DYNA MAT_025); the power law in kappa
   gives the compaction curve a free exponent (a plate's pressure-sinkage exponent also
   depends on the progressive shear failure around the plate, so it is not m). The cone
   (shear strength c, phi) is returned after the cap; cone flow with psi = 0 is purely
   deviatoric, so the cap then stays satisfied and the pair of returns is the exact corner
   return. Cone dilation (psi > 0) does not soften the cap (kappa only grows).
   The law is an integer code ``cap_law`` (:data:`CAP_LAW_CODES`, from the card's named
   ``cap_law``) with one shape parameter ``cap_param``: besides the power law (code 0,
   ``cap_param`` m), the exponential law p_c = p_c0 exp(H kappa / p_c0) (code 1; the
   log-linear normal compression line of critical-state soil mechanics, Schofield and Wroth
   1968) and DiMaggio and Sandler's (1971) own hardening kappa = W (1 - exp(-(p_c - p_c0) /
   (H W))) (code 2, ``cap_param`` W), which locks at kappa = W (:func:`cap_pressure`). The last compacts a loose soil mostly at low pressure, so a soil
   consolidated under the normal load of a shear box compacts little more when shearing
   raises its mean pressure, while the loose bed under a plate compacts by up to W.

4. Optional Mohr-Coulomb surface instead of the cone (:func:`update_stress_mc`,
   :func:`mc_return`): the hexagonal pyramid (s1 - s3) + (s1 + s3) sin(phi) = 2 c cos(phi) in
   ordered principal stresses, non-associated flow with psi, closed-form returns to the main
   plane, the two edges (triaxial compression and extension) and the apex (de Souza Neto et
   al. 2008, Sec. 8.2, Boxes 8.4-8.5, perfect plasticity), the principal axes of the trial
   stress kept. It has the angle phi at every Lode angle; the cone below has one radius, so a
   cone matched in plane strain is weaker in triaxial compression (see
   :func:`fe_backend.soil.rigs.compression_strength`).

Drucker-Prager is matched to Mohr-Coulomb (c, phi) in plane strain (Bui et al. 2008, Eq. 22):
alpha_phi = tan(phi) / sqrt(9 + 12 tan^2 phi), k_c = 3 c / sqrt(9 + 12 tan^2 phi), and alpha_psi
alike with psi.

References
----------
Bui, H.H., Fukagawa, R., Sako, K., Ohno, S. (2008). Int. J. Numer. Anal. Meth. Geomech. 32,
1537-1570.
de Souza Neto, E.A., Peric, D., Owen, D.R.J. (2008). Computational Methods for Plasticity.
Wiley, Sec. 8.3.
Monaghan, J.J. (2000). SPH without a tensile instability. J. Comput. Phys. 159, 290-311.
Gray, J.P., Monaghan, J.J., Swift, R.P. (2001). Comput. Methods Appl. Mech. Eng. 190, 6641.
DiMaggio, F.L., Sandler, I.S. (1971). Material model for granular soils. J. Eng. Mech. Div.
ASCE 97, 935-950.
Schofield, A.N., Wroth, C.P. (1968). Critical State Soil Mechanics. McGraw-Hill, Ch. 5.
Simo, J.C., Ju, J.W., Pister, K.S., Taylor, R.L. (1988). Assessment of cap model: consistent
return algorithms and rate-dependent extension. J. Eng. Mech. 114, 191-218.
"""

from __future__ import annotations

import math

import numpy as np

from rigidring._jit import njit_parallel, njit_serial, prange

__all__ = ["CAP_POWER", "CAP_EXPONENTIAL", "CAP_DIMAGGIO_SANDLER", "CAP_LAW_CODES",
           "dp_return", "cap_pressure", "cap_slope", "cap_return", "update_stress",
           "update_stress_cap", "artificial_stress", "tension_part_sym3", "eig_sym3",
           "mc_return", "mc_principal_return", "mohr_coulomb_constants", "update_stress_mc"]


@njit_serial
def dp_return(s, bulk, shear, alpha_phi, alpha_psi, k_c):
    """Return the trial stress ``s`` (6,) Pa onto the Drucker-Prager cone in place; returns
    the plastic multiplier dgamma (1) (0 for an elastic state, -1 for an apex return)."""
    i1 = s[0] + s[1] + s[2]
    p = i1 / 3.0
    d0 = s[0] - p
    d1 = s[1] - p
    d2 = s[2] - p
    j2 = 0.5 * (d0 * d0 + d1 * d1 + d2 * d2) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]
    sj2 = math.sqrt(j2)
    f = sj2 + alpha_phi * i1 - k_c
    if f <= 0.0:
        return 0.0
    if alpha_phi > 0.0 and i1 > k_c / alpha_phi:
        pa = k_c / (3.0 * alpha_phi)
        s[0] = pa
        s[1] = pa
        s[2] = pa
        s[3] = 0.0
        s[4] = 0.0
        s[5] = 0.0
        return -1.0
    dgamma = f / (shear + 9.0 * bulk * alpha_phi * alpha_psi)
    sj2_new = sj2 - shear * dgamma
    if sj2_new < 0.0 and alpha_phi > 0.0:
        pa = k_c / (3.0 * alpha_phi)
        s[0] = pa
        s[1] = pa
        s[2] = pa
        s[3] = 0.0
        s[4] = 0.0
        s[5] = 0.0
        return -1.0
    scale = sj2_new / sj2 if sj2 > 0.0 else 0.0
    p_new = (i1 - 9.0 * bulk * alpha_psi * dgamma) / 3.0
    s[0] = p_new + d0 * scale
    s[1] = p_new + d1 * scale
    s[2] = p_new + d2 * scale
    s[3] *= scale
    s[4] *= scale
    s[5] *= scale
    return dgamma


@njit_serial
def jaumann_predict(i, sigma, grad_v, dt, bulk, shear):
    """Elastic predictor of particle ``i`` in place: sigma[i] += dt (W sigma - sigma W +
    2 G dev(D) + K tr(D) I) with D, W the symmetric and skew parts of ``grad_v[i]`` (1/s);
    ``sigma`` Pa, ``dt`` s, ``bulk`` and ``shear`` Pa (Bui et al. 2008, Eq. 29)."""
    l00 = grad_v[i, 0]
    l01 = grad_v[i, 1]
    l02 = grad_v[i, 2]
    l10 = grad_v[i, 3]
    l11 = grad_v[i, 4]
    l12 = grad_v[i, 5]
    l20 = grad_v[i, 6]
    l21 = grad_v[i, 7]
    l22 = grad_v[i, 8]
    # strain rate D and spin W = (L - L^T)/2
    e00 = l00
    e11 = l11
    e22 = l22
    e01 = 0.5 * (l01 + l10)
    e02 = 0.5 * (l02 + l20)
    e12 = 0.5 * (l12 + l21)
    w01 = 0.5 * (l01 - l10)
    w02 = 0.5 * (l02 - l20)
    w12 = 0.5 * (l12 - l21)
    s00 = sigma[i, 0]
    s11 = sigma[i, 1]
    s22 = sigma[i, 2]
    s01 = sigma[i, 3]
    s02 = sigma[i, 4]
    s12 = sigma[i, 5]
    # (W s - s W)_ab with W antisymmetric: w10 = -w01 etc.
    r00 = 2.0 * (w01 * s01 + w02 * s02)
    r11 = 2.0 * (-w01 * s01 + w12 * s12)
    r22 = 2.0 * (-w02 * s02 - w12 * s12)
    r01 = w01 * s11 + w02 * s12 - s00 * w01 + s02 * w12
    r02 = w01 * s12 + w02 * s22 - s00 * w02 - s01 * w12
    r12 = -w01 * s02 + w12 * s22 - s01 * w02 - s11 * w12
    tr = e00 + e11 + e22
    lam = bulk * tr - 2.0 * shear * tr / 3.0
    t = sigma[i]
    t[0] = s00 + dt * (r00 + 2.0 * shear * e00 + lam)
    t[1] = s11 + dt * (r11 + 2.0 * shear * e11 + lam)
    t[2] = s22 + dt * (r22 + 2.0 * shear * e22 + lam)
    t[3] = s01 + dt * (r01 + 2.0 * shear * e01)
    t[4] = s02 + dt * (r02 + 2.0 * shear * e02)
    t[5] = s12 + dt * (r12 + 2.0 * shear * e12)


@njit_parallel
def update_stress(n_real, sigma, grad_v, dt, bulk, shear, alpha_phi, alpha_psi, k_c, plastic,
                  yielded):
    """Advance ``sigma`` (n, 6) Pa of the first ``n_real`` particles by ``dt`` (s) from
    ``grad_v`` (n, 9) 1/s (Jaumann elastic predictor, then the Drucker-Prager return if
    ``plastic`` is 1). ``yielded`` (n,) int8 is set to 1 where the return was plastic."""
    for i in prange(n_real):
        jaumann_predict(i, sigma, grad_v, dt, bulk, shear)
        yielded[i] = 0
        if plastic != 0:
            if dp_return(sigma[i], bulk, shear, alpha_phi, alpha_psi, k_c) != 0.0:
                yielded[i] = 1


#: integer codes of the cap hardening laws passed to the kernels (:data:`CAP_LAW_CODES`)
CAP_POWER = 0
CAP_EXPONENTIAL = 1
CAP_DIMAGGIO_SANDLER = 2
#: card ``cap_law`` name -> kernel code
CAP_LAW_CODES = {"power": CAP_POWER, "exponential": CAP_EXPONENTIAL,
                 "dimaggio_sandler": CAP_DIMAGGIO_SANDLER}


@njit_serial
def cap_pressure(kappa, p_c0, cap_modulus, cap_law, cap_param):
    """Cap pressure (Pa) for the compactive plastic volumetric strain ``kappa`` (1, >= 0);
    ``p_c0`` and ``cap_modulus`` H in Pa; ``cap_law`` (int, :data:`CAP_LAW_CODES`) selects the
    law and ``cap_param`` (1) is its shape parameter:

    * ``CAP_POWER`` (0), power law: p_c = p_c0 + H kappa^m, ``cap_param`` = m > 0;
    * ``CAP_EXPONENTIAL`` (1): p_c = p_c0 exp(H kappa / p_c0), i.e. kappa = lambda*
      ln(p_c / p_c0), lambda* = p_c0 / H: the normal compression line of critical-state soil
      mechanics (Schofield and Wroth 1968; Wood 1990, Sec. 4.2); ``cap_param`` unused;
    * ``CAP_DIMAGGIO_SANDLER`` (2), DiMaggio and Sandler's (1971) law with the locking
      compaction W = ``cap_param`` > 0: kappa = W (1 - exp(-(p_c - p_c0) / (H W))), i.e.
      p_c = p_c0 - H W ln(1 - kappa / W); the soil compacts mostly below p_c0 + a few H W and
      locks at kappa = W (returned as 1e300 Pa there).

    H is the slope dp_c/dkappa at kappa = 0 for m = 1 and for the other two laws."""
    if kappa <= 0.0:
        return p_c0
    if cap_law == CAP_DIMAGGIO_SANDLER:
        w = cap_param
        if kappa >= w:
            return 1e300
        return p_c0 - cap_modulus * w * math.log1p(-kappa / w)
    if cap_law == CAP_EXPONENTIAL:
        return p_c0 * math.exp(min(cap_modulus * kappa / p_c0, 700.0))
    return p_c0 + cap_modulus * kappa ** cap_param


@njit_serial
def cap_slope(kappa, p_c0, cap_modulus, cap_law, cap_param):
    """dp_c / dkappa (Pa) of :func:`cap_pressure` at ``kappa`` (1, > 0) (1e300 at or past
    the locking compaction of the DiMaggio-Sandler law)."""
    if cap_law == CAP_DIMAGGIO_SANDLER:
        w = cap_param
        if kappa >= w:
            return 1e300
        return cap_modulus * w / (w - kappa)
    if cap_law == CAP_EXPONENTIAL:
        return cap_modulus * math.exp(min(cap_modulus * kappa / p_c0, 700.0))
    return cap_modulus * cap_param * kappa ** (cap_param - 1.0)


@njit_serial
def cap_return(s, kappa, bulk, p_c0, cap_modulus, cap_law, cap_param):
    """Return the trial stress ``s`` (6,) Pa onto the flat compaction cap in place.

    With p* = -(s0 + s1 + s2) / 3 > p_c(kappa), solves
    g(d) = p* - K d - p_c(kappa + d) = 0 for the compaction increment d > 0 (g decreases
    strictly; root bracketed by [0, (p* - p_c0) / K]) by Newton steps kept inside the bracket
    (bisection otherwise), then adds K d to the normal stresses. Returns d (1), 0 if the
    trial state is inside the cap."""
    p = -(s[0] + s[1] + s[2]) / 3.0
    pc = cap_pressure(kappa, p_c0, cap_modulus, cap_law, cap_param)
    if p <= pc:
        return 0.0
    lo = 0.0
    hi = (p - p_c0) / bulk
    if cap_law == CAP_DIMAGGIO_SANDLER:
        # DiMaggio-Sandler: the cap locks at kappa = W; within 1e-12 W of it p_c is past
        # what float64 resolves (p_c0 + 27.6 H W), so a trial state above that is "locked":
        # compaction to the lock, the rest of the increment elastic
        d_lock = cap_param * (1.0 - 1e-12) - kappa
        if d_lock <= 0.0:
            return 0.0
        if p - bulk * d_lock >= cap_pressure(kappa + d_lock, p_c0, cap_modulus, cap_law,
                                             cap_param):
            s[0] += bulk * d_lock
            s[1] += bulk * d_lock
            s[2] += bulk * d_lock
            return d_lock
        if hi > d_lock:
            hi = d_lock
    d = (p - pc) / bulk
    if d > hi:
        d = hi
    tol = 1e-14 * hi + 1e-300
    for _it in range(100):
        kd = kappa + d
        g = p - bulk * d - cap_pressure(kd, p_c0, cap_modulus, cap_law, cap_param)
        if g > 0.0:
            lo = d
        else:
            hi = d
        dg = bulk
        if kd > 0.0:
            dg += cap_slope(kd, p_c0, cap_modulus, cap_law, cap_param)
        dn = d + g / dg
        if not (lo < dn < hi):
            dn = 0.5 * (lo + hi)
        if abs(dn - d) <= tol or hi - lo <= tol:
            d = dn
            break
        d = dn
    shift = bulk * d
    s[0] += shift
    s[1] += shift
    s[2] += shift
    return d


@njit_parallel
def update_stress_cap(n_real, sigma, grad_v, dt, bulk, shear, alpha_phi, alpha_psi, k_c,
                      yielded, kappa, p_c0, cap_modulus, cap_law, cap_param):
    """As :func:`update_stress` with the plastic returns on, plus the compaction cap: after
    the elastic predictor, the cap return (:func:`cap_return`, which grows ``kappa`` (n,) by
    the compaction increment), then the cone return (:func:`dp_return`). ``yielded`` (n,) int8
    is 0 (elastic), 1 (cone or apex), 2 (cap) or 3 (both)."""
    for i in prange(n_real):
        jaumann_predict(i, sigma, grad_v, dt, bulk, shear)
        t = sigma[i]
        flag = 0
        dk = cap_return(t, kappa[i], bulk, p_c0, cap_modulus, cap_law, cap_param)
        if dk > 0.0:
            kappa[i] += dk
            flag = 2
        if dp_return(t, bulk, shear, alpha_phi, alpha_psi, k_c) != 0.0:
            flag += 1
        yielded[i] = flag


@njit_serial
def eig_sym3(a00, a11, a22, a01, a02, a12):
    """Eigenvalues (3,) and eigenvectors (3, 3; column k for value k) of a symmetric 3x3
    matrix by cyclic Jacobi rotations (Golub & Van Loan 2013, Alg. 8.5.3)."""
    a = np.empty((3, 3))
    a[0, 0] = a00
    a[1, 1] = a11
    a[2, 2] = a22
    a[0, 1] = a01
    a[1, 0] = a01
    a[0, 2] = a02
    a[2, 0] = a02
    a[1, 2] = a12
    a[2, 1] = a12
    q = np.eye(3)
    scale = abs(a00) + abs(a11) + abs(a22) + abs(a01) + abs(a02) + abs(a12)
    for _sweep in range(30):
        off = abs(a[0, 1]) + abs(a[0, 2]) + abs(a[1, 2])
        if off <= 1e-15 * scale:
            break
        for pq in range(3):
            p = 0 if pq < 2 else 1
            r = 1 if pq == 0 else 2
            apq = a[p, r]
            if apq == 0.0:
                continue
            theta = (a[r, r] - a[p, p]) / (2.0 * apq)
            tt = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
            c = 1.0 / math.sqrt(tt * tt + 1.0)
            sn = tt * c
            for k in range(3):
                akp = a[k, p]
                akr = a[k, r]
                a[k, p] = c * akp - sn * akr
                a[k, r] = sn * akp + c * akr
            for k in range(3):
                apk = a[p, k]
                ark = a[r, k]
                a[p, k] = c * apk - sn * ark
                a[r, k] = sn * apk + c * ark
            for k in range(3):
                qkp = q[k, p]
                qkr = q[k, r]
                q[k, p] = c * qkp - sn * qkr
                q[k, r] = sn * qkp + c * qkr
    lam = np.empty(3)
    for k in range(3):
        lam[k] = a[k, k]
    return lam, q


@njit_serial
def _cross(a0, a1, a2, b0, b1, b2):
    """a x b (3 floats) and its squared length."""
    c0 = a1 * b2 - a2 * b1
    c1 = a2 * b0 - a0 * b2
    c2 = a0 * b1 - a1 * b0
    return c0, c1, c2, c0 * c0 + c1 * c1 + c2 * c2


@njit_serial
def _eigvec_sym3(a00, a11, a22, a01, a02, a12, lam):
    """Unit eigenvector (3 floats) of the symmetric matrix for its simple eigenvalue ``lam``
    (the longest cross product of two rows of A - lam I), and that product's squared length
    (0 or tiny where ``lam`` is not simple: the caller falls back)."""
    r00 = a00 - lam
    r11 = a11 - lam
    r22 = a22 - lam
    c0, c1, c2, n = _cross(r00, a01, a02, a01, r11, a12)
    e0, e1, e2, ne = _cross(r00, a01, a02, a02, a12, r22)
    if ne > n:
        c0, c1, c2, n = e0, e1, e2, ne
    e0, e1, e2, ne = _cross(a01, r11, a12, a02, a12, r22)
    if ne > n:
        c0, c1, c2, n = e0, e1, e2, ne
    if n <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    inv = 1.0 / math.sqrt(n)
    return c0 * inv, c1 * inv, c2 * inv, n


@njit_serial
def tension_part_sym3(a00, a11, a22, a01, a02, a12):
    """Positive part sum_{lam_k > 0} lam_k v_k v_k^T of a symmetric 3x3 matrix (6 Voigt floats,
    order 00, 11, 22, 01, 02, 12) and the number of positive eigenvalues.

    Eigenvalues in closed form (Smith 1961: trigonometric roots of the characteristic
    cubic); with one positive root the part is lam_1 v_1 v_1^T, with two it is
    A - lam_3 v_3 v_3^T, so one eigenvector (cross product of two rows of A - lam I) is
    enough, and its eigenvalue is refined by the Rayleigh quotient (the closed-form roots
    lose digits next to a double root). No allocation; a double root where an eigenvector is
    needed (rare: a vanishing gap) falls back to :func:`eig_sym3`."""
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    q = (a00 + a11 + a22) / 3.0
    d0 = a00 - q
    d1 = a11 - q
    d2 = a22 - q
    p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1
    if p2 <= 1e-30 * q * q:  # isotropic
        if q > 0.0:
            return a00, a11, a22, a01, a02, a12, 3
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    pp = math.sqrt(p2 / 6.0)
    inv = 1.0 / pp
    b00 = d0 * inv
    b11 = d1 * inv
    b22 = d2 * inv
    b01 = a01 * inv
    b02 = a02 * inv
    b12 = a12 * inv
    r = 0.5 * (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
               + b02 * (b01 * b12 - b11 * b02))
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    l1 = q + 2.0 * pp * math.cos(phi)
    l3 = q + 2.0 * pp * math.cos(phi + 2.0 * math.pi / 3.0)
    l2 = 3.0 * q - l1 - l3
    if l1 <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    if l3 > 0.0:
        return a00, a11, a22, a01, a02, a12, 3
    one = l2 <= 0.0
    lam = l1 if one else l3
    v0, v1, v2, nv = _eigvec_sym3(a00, a11, a22, a01, a02, a12, lam)
    if nv <= 1e-16 * p2 * p2:  # no simple root to take a vector from
        vals, vecs = eig_sym3(a00, a11, a22, a01, a02, a12)
        t = np.zeros(6)
        npos = 0
        for k in range(3):
            if vals[k] > 0.0:
                npos += 1
                t[0] += vals[k] * vecs[0, k] * vecs[0, k]
                t[1] += vals[k] * vecs[1, k] * vecs[1, k]
                t[2] += vals[k] * vecs[2, k] * vecs[2, k]
                t[3] += vals[k] * vecs[0, k] * vecs[1, k]
                t[4] += vals[k] * vecs[0, k] * vecs[2, k]
                t[5] += vals[k] * vecs[1, k] * vecs[2, k]
        return t[0], t[1], t[2], t[3], t[4], t[5], npos
    lam = (v0 * (a00 * v0 + a01 * v1 + a02 * v2) + v1 * (a01 * v0 + a11 * v1 + a12 * v2)
           + v2 * (a02 * v0 + a12 * v1 + a22 * v2))
    if one:
        return (lam * v0 * v0, lam * v1 * v1, lam * v2 * v2, lam * v0 * v1, lam * v0 * v2,
                lam * v1 * v2, 1)
    return (a00 - lam * v0 * v0, a11 - lam * v1 * v1, a22 - lam * v2 * v2,
            a01 - lam * v0 * v1, a02 - lam * v0 * v2, a12 - lam * v1 * v2, 2)


@njit_parallel
def artificial_stress(n, sigma, rho, eps, rstress, has_r):
    """Monaghan (2000) artificial stress R (n, 6) (Pa m^6/kg^2) from ``sigma`` (n, 6) Pa and
    ``rho`` (n,) kg/m^3: in principal axes R'_k = -eps sigma'_k / rho^2 where sigma'_k > 0,
    else 0, rotated back (-eps / rho^2 times the tension part of sigma,
    :func:`tension_part_sym3`); ``has_r`` (n,) int8 is 1 where R is not zero. A Gershgorin
    test skips the eigenvalues of compressive states."""
    for i in prange(n):
        s0 = sigma[i, 0]
        s1 = sigma[i, 1]
        s2 = sigma[i, 2]
        s3 = sigma[i, 3]
        s4 = sigma[i, 4]
        s5 = sigma[i, 5]
        b0 = s0 + abs(s3) + abs(s4)
        b1 = s1 + abs(s3) + abs(s5)
        b2 = s2 + abs(s4) + abs(s5)
        if b0 <= 0.0 and b1 <= 0.0 and b2 <= 0.0:
            for k in range(6):
                rstress[i, k] = 0.0
            has_r[i] = 0
            continue
        t0, t1, t2, t3, t4, t5, npos = tension_part_sym3(s0, s1, s2, s3, s4, s5)
        c = -eps / (rho[i] * rho[i])
        has_r[i] = 1 if npos > 0 else 0
        rstress[i, 0] = c * t0
        rstress[i, 1] = c * t1
        rstress[i, 2] = c * t2
        rstress[i, 3] = c * t3
        rstress[i, 4] = c * t4
        rstress[i, 5] = c * t5


# ---- Mohr-Coulomb (hexagonal cone) --------------------------------------------------------

@njit_serial
def _mc_f(s1, s2, s3, sin_phi, c_cos2):
    """Mohr-Coulomb function of ordered principal stresses (tension positive, s1 >= s3):
    (s1 - s3) + (s1 + s3) sin(phi) - 2 c cos(phi) (Pa)."""
    return (s1 - s3) + (s1 + s3) * sin_phi - c_cos2


@njit_serial
def mc_principal_return(sp, bulk, shear, sin_phi, sin_psi, c_cos2):
    """Return ordered principal trial stresses ``sp`` (3,) Pa (sp[0] >= sp[1] >= sp[2],
    tension positive) onto the Mohr-Coulomb surface in place (de Souza Neto et al. 2008,
    Sec. 8.2, perfect plasticity).

    Main plane: f_a = (s1 - s3) + (s1 + s3) sin(phi) - 2 c cos(phi), flow N_a = (1 + sin(psi),
    0, -(1 - sin(psi))) (non-associated potential with psi); in principal space the elastic
    operator is D = K 1 x 1 + 2 G (I - 1 x 1 / 3), so s = s* - dgamma D N_a with
    dgamma = f_a* / (n_a . D N_a). If this breaks the order, the return is to an edge: s1 = s2
    (triaxial extension, second plane (s2 - s3) + (s2 + s3) sin(phi) - 2 c cos(phi)) or s2 = s3
    (triaxial compression, second plane (s1 - s2) + (s1 + s2) sin(phi) - 2 c cos(phi)), two
    multipliers from a 2 x 2 linear system; if that fails (a negative multiplier or a broken
    order), or the trial mean stress is beyond the apex (p* > c cot phi), the stress goes to
    the apex s1 = s2 = s3 = c cot(phi) (the tension cut of :func:`dp_return`).

    Returns 0 (elastic), 1 (main plane), 2 (edge) or 3 (apex)."""
    s1 = sp[0]
    s2 = sp[1]
    s3 = sp[2]
    f = _mc_f(s1, s2, s3, sin_phi, c_cos2)
    if f <= 0.0:
        return 0
    lam = bulk - 2.0 * shear / 3.0
    if sin_phi > 0.0:
        apex = 0.5 * c_cos2 / sin_phi
        if (s1 + s2 + s3) / 3.0 >= apex:
            sp[0] = apex
            sp[1] = apex
            sp[2] = apex
            return 3
    # D N for N = (a0, a1, a2): 2 G N + lam tr(N) 1
    na0 = 1.0 + sin_psi
    na2 = -(1.0 - sin_psi)
    tr_a = na0 + na2
    dn0 = 2.0 * shear * na0 + lam * tr_a
    dn1 = lam * tr_a
    dn2 = 2.0 * shear * na2 + lam * tr_a
    fa0 = 1.0 + sin_phi
    fa2 = -(1.0 - sin_phi)
    a = fa0 * dn0 + fa2 * dn2
    dg = f / a
    t1 = s1 - dg * dn0
    t2 = s2 - dg * dn1
    t3 = s3 - dg * dn2
    if t1 >= t2 and t2 >= t3:
        sp[0] = t1
        sp[1] = t2
        sp[2] = t3
        return 1
    # edge: second plane b with gradient fb and flow nb
    if t2 > t1:
        # extension edge s1 = s2: plane (s2 - s3) + (s2 + s3) sin(phi)
        fb0, fb1, fb2 = 0.0, 1.0 + sin_phi, -(1.0 - sin_phi)
        nb0, nb1, nb2 = 0.0, 1.0 + sin_psi, -(1.0 - sin_psi)
        fb = (s2 - s3) + (s2 + s3) * sin_phi - c_cos2
    else:
        # compression edge s2 = s3: plane (s1 - s2) + (s1 + s2) sin(phi)
        fb0, fb1, fb2 = 1.0 + sin_phi, -(1.0 - sin_phi), 0.0
        nb0, nb1, nb2 = 1.0 + sin_psi, -(1.0 - sin_psi), 0.0
        fb = (s1 - s2) + (s1 + s2) * sin_phi - c_cos2
    tr_b = nb0 + nb1 + nb2
    db0 = 2.0 * shear * nb0 + lam * tr_b
    db1 = 2.0 * shear * nb1 + lam * tr_b
    db2 = 2.0 * shear * nb2 + lam * tr_b
    a11 = a
    a12 = fa0 * db0 + fa2 * db2
    a21 = fb0 * dn0 + fb1 * dn1 + fb2 * dn2
    a22 = fb0 * db0 + fb1 * db1 + fb2 * db2
    det = a11 * a22 - a12 * a21
    if det != 0.0:
        ga = (a22 * f - a12 * fb) / det
        gb = (a11 * fb - a21 * f) / det
        t1 = s1 - ga * dn0 - gb * db0
        t2 = s2 - ga * dn1 - gb * db1
        t3 = s3 - ga * dn2 - gb * db2
        tol = 1e-9 * (abs(t1) + abs(t3) + c_cos2)
        if ga >= 0.0 and gb >= 0.0 and t1 + tol >= t2 and t2 + tol >= t3:
            sp[0] = t1
            sp[1] = t2
            sp[2] = t3
            return 2
    if sin_phi > 0.0:
        apex = 0.5 * c_cos2 / sin_phi
        sp[0] = apex
        sp[1] = apex
        sp[2] = apex
        return 3
    # Tresca (phi = 0) without an apex: keep the main-plane result
    sp[0] = s1 - dg * dn0
    sp[1] = s2 - dg * dn1
    sp[2] = s3 - dg * dn2
    return 1


@njit_serial
def mc_return(s, bulk, shear, sin_phi, sin_psi, c_cos2, inner_alpha, inner_k):
    """Return the trial stress ``s`` (6,) Pa (Voigt, tension positive) onto the Mohr-Coulomb
    surface in place: principal stresses by :func:`eig_sym3`, :func:`mc_principal_return`,
    rotation back with the trial eigenvectors (isotropic elasticity keeps the axes). A state
    inside the Drucker-Prager cone inscribed in the hexagon (tangent to its faces: the
    plane-strain match of Bui et al. 2008, alpha = sin(phi) / (sqrt(3) sqrt(3 + sin^2 phi)),
    k = sqrt(3) c cos(phi) / sqrt(3 + sin^2 phi); ``inner_alpha``, ``inner_k``) is inside the
    hexagon, so elastic, and skips the eigen-solve.
    Returns the flag of :func:`mc_principal_return`."""
    i1 = s[0] + s[1] + s[2]
    p = i1 / 3.0
    d0 = s[0] - p
    d1 = s[1] - p
    d2 = s[2] - p
    j2 = 0.5 * (d0 * d0 + d1 * d1 + d2 * d2) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]
    if math.sqrt(j2) + inner_alpha * i1 - inner_k <= 0.0:
        return 0
    lam, q = eig_sym3(s[0], s[1], s[2], s[3], s[4], s[5])
    # order descending
    i_a, i_b, i_c = 0, 1, 2
    if lam[i_a] < lam[i_b]:
        i_a, i_b = i_b, i_a
    if lam[i_b] < lam[i_c]:
        i_b, i_c = i_c, i_b
    if lam[i_a] < lam[i_b]:
        i_a, i_b = i_b, i_a
    sp = np.empty(3)
    sp[0] = lam[i_a]
    sp[1] = lam[i_b]
    sp[2] = lam[i_c]
    flag = mc_principal_return(sp, bulk, shear, sin_phi, sin_psi, c_cos2)
    if flag == 0:
        return 0
    new = np.empty(3)
    new[i_a] = sp[0]
    new[i_b] = sp[1]
    new[i_c] = sp[2]
    s[0] = q[0, 0] * q[0, 0] * new[0] + q[0, 1] * q[0, 1] * new[1] + q[0, 2] * q[0, 2] * new[2]
    s[1] = q[1, 0] * q[1, 0] * new[0] + q[1, 1] * q[1, 1] * new[1] + q[1, 2] * q[1, 2] * new[2]
    s[2] = q[2, 0] * q[2, 0] * new[0] + q[2, 1] * q[2, 1] * new[1] + q[2, 2] * q[2, 2] * new[2]
    s[3] = q[0, 0] * q[1, 0] * new[0] + q[0, 1] * q[1, 1] * new[1] + q[0, 2] * q[1, 2] * new[2]
    s[4] = q[0, 0] * q[2, 0] * new[0] + q[0, 1] * q[2, 1] * new[1] + q[0, 2] * q[2, 2] * new[2]
    s[5] = q[1, 0] * q[2, 0] * new[0] + q[1, 1] * q[2, 1] * new[1] + q[1, 2] * q[2, 2] * new[2]
    return flag


def mohr_coulomb_constants(cohesion, friction_angle, dilatancy_angle):
    """(sin phi, sin psi, 2 c cos phi, inner_alpha, inner_k) of :func:`mc_return` for c (Pa),
    phi, psi (rad)."""
    sp = math.sin(friction_angle)
    c2 = 2.0 * cohesion * math.cos(friction_angle)
    root = math.sqrt(3.0) * math.sqrt(3.0 + sp * sp)
    return (sp, math.sin(dilatancy_angle), c2, sp / root,
            3.0 * cohesion * math.cos(friction_angle) / root)


@njit_parallel
def update_stress_mc(n_real, sigma, grad_v, dt, bulk, shear, sin_phi, sin_psi, c_cos2,
                     inner_alpha, inner_k, yielded, kappa, use_cap, p_c0, cap_modulus,
                     cap_law, cap_param):
    """Stress update with the Mohr-Coulomb surface (:func:`mc_return`; constants from
    :func:`mohr_coulomb_constants`): Jaumann elastic predictor, then (if ``use_cap`` is 1) the
    flat compaction cap (:func:`cap_return`, growing ``kappa``), then the Mohr-Coulomb
    return. ``yielded`` (n,) int8 as in :func:`update_stress_cap`: 0 elastic, 1 shear surface,
    2 cap, 3 both."""
    for i in prange(n_real):
        jaumann_predict(i, sigma, grad_v, dt, bulk, shear)
        t = sigma[i]
        flag = 0
        if use_cap != 0:
            dk = cap_return(t, kappa[i], bulk, p_c0, cap_modulus, cap_law, cap_param)
            if dk > 0.0:
                kappa[i] += dk
                flag = 2
        if mc_return(t, bulk, shear, sin_phi, sin_psi, c_cos2, inner_alpha, inner_k) != 0:
            flag += 1
        yielded[i] = flag

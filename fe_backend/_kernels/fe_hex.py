"""Numba kernels of the 8-node hexahedron: total Lagrangian, one-point (uniform-gradient)
integration, nearly incompressible Mooney-Rivlin rubber, Flanagan-Belytschko hourglass stiffness.

Flat arrays only; the classes in ``fe_backend.tire`` own them. Node order of an element is the
usual one: corners (xi, eta, zeta) = (-,-,-), (+,-,-), (+,+,-), (-,+,-), (-,-,+), (+,-,+),
(+,+,+), (-,+,+).

Strain energy per unit reference volume (decoupled, nearly incompressible Mooney-Rivlin)::

    W = C10 (J^-2/3 I1 - 3) + C01 (J^-4/3 I2 - 3) + K/2 (J - 1)^2

with ``C = F^T F``, ``I1 = tr C``, ``I2 = (I1^2 - tr C^2)/2``, ``J = det F``. The second
Piola-Kirchhoff stress ``S = 2 dW/dC`` is::

    S = 2 C10 J^-2/3 (I - I1/3 C^-1) + 2 C01 J^-4/3 (I1 I - C - 2/3 I2 C^-1) + K J (J-1) C^-1

The uniform gradient ``B_a = (1/V0) int dN_a/dX dV`` (Flanagan and Belytschko 1981, eq. 14)
makes ``sum_a x_a (x) B_a = F`` exact for every linear field, so the element passes the patch
test; the hourglass base vectors ``gamma_alpha = (h_alpha - sum_i (h_alpha . X_i) B_i)/8`` are
orthogonal to all linear fields, so rigid motions and uniform strains feel no hourglass force.
The hourglass energy ``kappa/2 sum_alpha |q_alpha|^2`` with ``q_alpha = sum_a x_a gamma_alpha,a``
is invariant under rigid rotations (``|R q| = |q|``).

Integration rule per element (``rule[e]``): ``RULE_ONE_POINT`` (0) is the element above;
``RULE_SELECTIVE`` (1) is selectively reduced integration of the decoupled energy: the
isochoric part at the 2x2x2 Gauss points, the volumetric part at the centre (uniform
gradient)::

    E_e = sum_g det J_g W_iso(F_g) + V0 U(J_0),   U(J) = K/2 (J - 1)^2

with ``F_g = sum_a x_a (x) dN_a/dX(g)`` and ``J_0 = det(sum_a x_a (x) B_a)``. The isochoric
stiffness is then of full rank (no spurious zero-energy mode: no hourglass control needed),
while the one-point volumetric constraint keeps the nearly incompressible rubber from locking
(one constraint per element). For a decoupled energy it is the F-bar element of de Souza Neto
et al. (1996) with ``J_bar = J_0``: ``W_iso(F_bar_g) = W_iso(F_g)``. Forces are the exact
gradient of ``E_e`` (hyperelastic, energy-consistent), and a linear field gives ``F_g = F_0``
at every point (patch test).

References
----------
Flanagan, D. P. and Belytschko, T. (1981). A uniform strain hexahedron and quadrilateral with
orthogonal hourglass control. Int. J. Numer. Meth. Eng. 17, 679-706.
Holzapfel, G. A. (2000). Nonlinear Solid Mechanics, Wiley, sec. 6.4-6.5 (decoupled
Mooney-Rivlin).
Hughes, T. J. R. (1980). Generalization of selective integration procedures to anisotropic
and nonlinear media. Int. J. Numer. Meth. Eng. 15, 1413-1418.
de Souza Neto, E. A., Peric, D., Dutko, M. and Owen, D. R. J. (1996). Design of simple low
order finite elements for large strain analysis of nearly incompressible solids. Int. J.
Solids Struct. 33, 3277-3296.
"""

from __future__ import annotations

import numpy as np

from rigidring._jit import njit_inline

from .._jit import njit_parallel, njit_serial, prange

# Corner signs (xi, eta, zeta) of the 8 nodes.
HEX_SIGNS = np.array(
    [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
     [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=np.float64)

# Hourglass base vectors h = (xi eta, eta zeta, zeta xi, xi eta zeta) at the nodes.
HEX_HOURGLASS = np.array(
    [[1, -1, 1, -1, 1, -1, 1, -1],
     [1, 1, -1, -1, -1, -1, 1, 1],
     [1, -1, -1, 1, -1, 1, 1, -1],
     [-1, 1, -1, 1, 1, -1, 1, -1]], dtype=np.float64)

_G = 1.0 / np.sqrt(3.0)

#: Integration rules of ``rule[e]``: one point with hourglass stiffness; selectively reduced
#: (2x2x2 isochoric, one-point volumetric).
RULE_ONE_POINT = 0
RULE_SELECTIVE = 1
RULES = {"one_point": RULE_ONE_POINT, "selective": RULE_SELECTIVE}

#: Scratch of the selective kernel (one per chunk of elements): Gauss-point lanes of F, P,
#: J, J^-1/3 and W.
SCRATCH_SHAPE = (21, 8)
#: Elements per parallel chunk of :func:`hex_forces`.
CHUNK = 64

#: Natural coordinates of the 2x2x2 Gauss points (weights 1), in the node order's pattern.
GAUSS_POINTS = HEX_SIGNS * _G


@njit_serial
def _hex_uniform_gradient(Xe, signs, B):
    """Uniform gradient ``B`` (8, 3) (1/m) and volume (m^3) of one hexahedron with corner
    coordinates ``Xe`` (8, 3), by 2x2x2 Gauss quadrature of ``dN/dX det J`` (exact: the
    integrand is at most quadratic in each natural coordinate)."""
    for a in range(8):
        for i in range(3):
            B[a, i] = 0.0
    vol = 0.0
    dN = np.empty((8, 3))
    J = np.empty((3, 3))
    for gx in range(2):
        for gy in range(2):
            for gz in range(2):
                p = (2.0 * gx - 1.0) * _G, (2.0 * gy - 1.0) * _G, (2.0 * gz - 1.0) * _G
                for a in range(8):
                    sx, sy, sz = signs[a, 0], signs[a, 1], signs[a, 2]
                    dN[a, 0] = 0.125 * sx * (1.0 + sy * p[1]) * (1.0 + sz * p[2])
                    dN[a, 1] = 0.125 * sy * (1.0 + sx * p[0]) * (1.0 + sz * p[2])
                    dN[a, 2] = 0.125 * sz * (1.0 + sx * p[0]) * (1.0 + sy * p[1])
                # J[k, i] = d X_i / d xi_k
                for k in range(3):
                    for i in range(3):
                        s = 0.0
                        for a in range(8):
                            s += dN[a, k] * Xe[a, i]
                        J[k, i] = s
                det = (J[0, 0] * (J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1])
                       - J[0, 1] * (J[1, 0] * J[2, 2] - J[1, 2] * J[2, 0])
                       + J[0, 2] * (J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]))
                vol += det
                # dN/dX det J = dN/dxi . adj(J)^T  (cofactor matrix of J)
                c00 = J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1]
                c01 = J[1, 2] * J[2, 0] - J[1, 0] * J[2, 2]
                c02 = J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]
                c10 = J[0, 2] * J[2, 1] - J[0, 1] * J[2, 2]
                c11 = J[0, 0] * J[2, 2] - J[0, 2] * J[2, 0]
                c12 = J[0, 1] * J[2, 0] - J[0, 0] * J[2, 1]
                c20 = J[0, 1] * J[1, 2] - J[0, 2] * J[1, 1]
                c21 = J[0, 2] * J[1, 0] - J[0, 0] * J[1, 2]
                c22 = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
                for a in range(8):
                    B[a, 0] += dN[a, 0] * c00 + dN[a, 1] * c10 + dN[a, 2] * c20
                    B[a, 1] += dN[a, 0] * c01 + dN[a, 1] * c11 + dN[a, 2] * c21
                    B[a, 2] += dN[a, 0] * c02 + dN[a, 1] * c12 + dN[a, 2] * c22
    for a in range(8):
        for i in range(3):
            B[a, i] /= vol
    return vol


@njit_parallel
def hex_reference_geometry(X, conn, signs, hourglass, B, vol0, gamma):
    """Reference-configuration data of every hexahedron.

    Parameters
    ----------
    X : (n_nodes, 3) float64, m
        Reference node coordinates.
    conn : (n_hex, 8) int64
        Element connectivity.
    signs, hourglass : HEX_SIGNS, HEX_HOURGLASS
    B : (n_hex, 8, 3) float64, 1/m (out)
        Uniform gradient of the shape functions.
    vol0 : (n_hex,) float64, m^3 (out)
        Reference volume (negative if the element is inverted: the caller checks).
    gamma : (n_hex, 4, 8) float64 (out)
        Flanagan-Belytschko hourglass base vectors.
    """
    for e in prange(conn.shape[0]):
        Xe = np.empty((8, 3))
        for a in range(8):
            for i in range(3):
                Xe[a, i] = X[conn[e, a], i]
        vol0[e] = _hex_uniform_gradient(Xe, signs, B[e])
        for al in range(4):
            hx0 = 0.0
            hx1 = 0.0
            hx2 = 0.0
            for a in range(8):
                hx0 += hourglass[al, a] * Xe[a, 0]
                hx1 += hourglass[al, a] * Xe[a, 1]
                hx2 += hourglass[al, a] * Xe[a, 2]
            for a in range(8):
                gamma[e, al, a] = 0.125 * (hourglass[al, a] - hx0 * B[e, a, 0]
                                           - hx1 * B[e, a, 1] - hx2 * B[e, a, 2])


@njit_parallel
def hex_gauss_gradients(X, conn, elems, signs, points, G, wdet):
    """Shape-function gradients at the 2x2x2 Gauss points of the hexahedra ``elems``.

    Parameters
    ----------
    X : (n_nodes, 3) float64, m
    conn : (n_hex, 8) int64
    elems : (n_sel,) int64
        Elements to compute (those with ``RULE_SELECTIVE``).
    signs, points : HEX_SIGNS, GAUSS_POINTS
    G : (n_sel, 8, 3, 8) float64, 1/m (out)
        ``G[k, a, :, g] = dN_a/dX`` at Gauss point ``g`` of element ``elems[k]`` (the Gauss
        point last: the selective kernel's loops over the 8 points are SIMD lanes).
    wdet : (n_sel, 8) float64, m^3 (out)
        ``det(dX/dxi)`` at each Gauss point (unit weights: ``sum_g wdet = V0``).
    """
    for k in prange(elems.shape[0]):
        e = elems[k]
        dN = np.empty((8, 3))
        J = np.empty((3, 3))
        for g in range(8):
            p0, p1, p2 = points[g, 0], points[g, 1], points[g, 2]
            for a in range(8):
                sx, sy, sz = signs[a, 0], signs[a, 1], signs[a, 2]
                dN[a, 0] = 0.125 * sx * (1.0 + sy * p1) * (1.0 + sz * p2)
                dN[a, 1] = 0.125 * sy * (1.0 + sx * p0) * (1.0 + sz * p2)
                dN[a, 2] = 0.125 * sz * (1.0 + sx * p0) * (1.0 + sy * p1)
            for r in range(3):
                for i in range(3):
                    acc = 0.0
                    for a in range(8):
                        acc += dN[a, r] * X[conn[e, a], i]
                    J[r, i] = acc
            det = (J[0, 0] * (J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1])
                   - J[0, 1] * (J[1, 0] * J[2, 2] - J[1, 2] * J[2, 0])
                   + J[0, 2] * (J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]))
            wdet[k, g] = det
            # dN/dX = dN/dxi . J^-T with J^-1 = adj(J) / det
            c00 = J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1]
            c01 = J[1, 2] * J[2, 0] - J[1, 0] * J[2, 2]
            c02 = J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]
            c10 = J[0, 2] * J[2, 1] - J[0, 1] * J[2, 2]
            c11 = J[0, 0] * J[2, 2] - J[0, 2] * J[2, 0]
            c12 = J[0, 1] * J[2, 0] - J[0, 0] * J[2, 1]
            c20 = J[0, 1] * J[1, 2] - J[0, 2] * J[1, 1]
            c21 = J[0, 2] * J[1, 0] - J[0, 0] * J[1, 2]
            c22 = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
            rd = 1.0 / det
            for a in range(8):
                G[k, a, 0, g] = (dN[a, 0] * c00 + dN[a, 1] * c10 + dN[a, 2] * c20) * rd
                G[k, a, 1, g] = (dN[a, 0] * c01 + dN[a, 1] * c11 + dN[a, 2] * c21) * rd
                G[k, a, 2, g] = (dN[a, 0] * c02 + dN[a, 1] * c12 + dN[a, 2] * c22) * rd


def hourglass_reference(X, conn):
    """``hX[e, alpha] = sum_a h_alpha,a X_a`` (n_hex, 4, 3) (m): the reference-configuration
    part of the Flanagan-Belytschko hourglass vectors (``gamma = (h - hX . B) / 8``)."""
    return np.ascontiguousarray(np.einsum("ka,eai->eki", HEX_HOURGLASS, X[conn]))


@njit_serial
def mooney_rivlin_pk2(F, C10, C01, K, S):
    """Second Piola-Kirchhoff stress ``S`` (3, 3) (Pa, out) and strain energy density (J/m^3)
    of the decoupled nearly incompressible Mooney-Rivlin solid at deformation gradient ``F``.

    ``C10``, ``C01`` (Pa) are the Mooney-Rivlin constants, ``K`` (Pa) the bulk modulus.
    Returns ``(W, J)``.
    """
    C = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = F[0, i] * F[0, j] + F[1, i] * F[1, j] + F[2, i] * F[2, j]
    J = (F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
         - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
         + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]))
    I1 = C[0, 0] + C[1, 1] + C[2, 2]
    trC2 = 0.0
    for i in range(3):
        for j in range(3):
            trC2 += C[i, j] * C[j, i]
    I2 = 0.5 * (I1 * I1 - trC2)
    detC = J * J
    # C^-1 from the adjugate
    Ci00 = (C[1, 1] * C[2, 2] - C[1, 2] * C[2, 1]) / detC
    Ci01 = (C[0, 2] * C[2, 1] - C[0, 1] * C[2, 2]) / detC
    Ci02 = (C[0, 1] * C[1, 2] - C[0, 2] * C[1, 1]) / detC
    Ci11 = (C[0, 0] * C[2, 2] - C[0, 2] * C[2, 0]) / detC
    Ci12 = (C[0, 2] * C[1, 0] - C[0, 0] * C[1, 2]) / detC
    Ci22 = (C[0, 0] * C[1, 1] - C[0, 1] * C[1, 0]) / detC
    Cinv = np.empty((3, 3))
    Cinv[0, 0] = Ci00
    Cinv[0, 1] = Ci01
    Cinv[0, 2] = Ci02
    Cinv[1, 0] = Ci01
    Cinv[1, 1] = Ci11
    Cinv[1, 2] = Ci12
    Cinv[2, 0] = Ci02
    Cinv[2, 1] = Ci12
    Cinv[2, 2] = Ci22
    j23 = abs(J) ** (-2.0 / 3.0)
    j43 = j23 * j23
    a1 = 2.0 * C10 * j23
    a2 = 2.0 * C01 * j43
    vol = K * J * (J - 1.0)
    for i in range(3):
        for j in range(3):
            d = 1.0 if i == j else 0.0
            S[i, j] = (a1 * (d - I1 / 3.0 * Cinv[i, j])
                       + a2 * (I1 * d - C[i, j] - 2.0 / 3.0 * I2 * Cinv[i, j])
                       + vol * Cinv[i, j])
    W = C10 * (j23 * I1 - 3.0) + C01 * (j43 * I2 - 3.0) + 0.5 * K * (J - 1.0) ** 2
    return W, J


#: Range of ``J`` where :func:`inv_cbrt` uses its polynomial guess and Newton steps (outside
#: it calls ``cbrt``), and the guess: a degree-4 Chebyshev fit of ``J^-1/3`` on the range
#: (relative error 2.3e-3, highest power first).
INV_CBRT_RANGE = (0.5, 2.0)
_JLO, _JHI = INV_CBRT_RANGE
_IC4 = 0.0851452723
_IC3 = -0.5407810063
_IC2 = 1.3553029033
_IC1 = -1.7616964176
_IC0 = 1.8612987966
_THIRD = 1.0 / 3.0


@njit_inline
def inv_cbrt_newton(J):
    """``J^-1/3`` for ``J`` in :data:`INV_CBRT_RANGE` without a library call: the polynomial
    guess ``y0`` (relative error ``e0 <= 2.3e-3``) and three Newton steps on
    ``f(y) = y^-3 - J`` written as corrections, ``y <- y + y (1 - J y^3) / 3`` (the error
    goes as ``e <- 2 e^2``: 1e-5, 2e-10, below round-off); largest relative error 1.9e-16
    over the range (``1 / cbrt(J)``: 1.7e-16). No branch: the loops over Gauss points and
    elements stay SIMD loops; the caller sends ``J`` outside the range to ``cbrt``.

    References
    ----------
    Press, W. H. et al. (2007). Numerical Recipes, 3rd ed., Cambridge, sec. 9.4 (Newton).
    """
    y = (((_IC4 * J + _IC3) * J + _IC2) * J + _IC1) * J + _IC0
    y = y + y * (1.0 - J * (y * y * y)) * _THIRD
    y = y + y * (1.0 - J * (y * y * y)) * _THIRD
    y = y + y * (1.0 - J * (y * y * y)) * _THIRD
    return y


@njit_inline
def inv_cbrt(J):
    """``|J|^-1/3`` (the ``J^-1/3`` of the isochoric invariants): :func:`inv_cbrt_newton`
    in :data:`INV_CBRT_RANGE` (the nearly incompressible rubber's whole working range),
    ``1 / cbrt(|J|)`` outside."""
    if J > _JLO and J < _JHI:
        return inv_cbrt_newton(J)
    return 1.0 / np.cbrt(abs(J))


@njit_inline
def _mooney_rivlin_scalar(f00, f01, f02, f10, f11, f12, f20, f21, f22, C10, C01, K):
    """Scalar form of :func:`mooney_rivlin_pk2` (no allocation): returns the six components
    ``S00, S11, S22, S01, S02, S12`` (Pa), the energy density ``W`` (J/m^3) and ``J``."""
    c00 = f00 * f00 + f10 * f10 + f20 * f20
    c11 = f01 * f01 + f11 * f11 + f21 * f21
    c22 = f02 * f02 + f12 * f12 + f22 * f22
    c01 = f00 * f01 + f10 * f11 + f20 * f21
    c02 = f00 * f02 + f10 * f12 + f20 * f22
    c12 = f01 * f02 + f11 * f12 + f21 * f22
    J = (f00 * (f11 * f22 - f12 * f21) - f01 * (f10 * f22 - f12 * f20)
         + f02 * (f10 * f21 - f11 * f20))
    I1 = c00 + c11 + c22
    trC2 = c00 * c00 + c11 * c11 + c22 * c22 + 2.0 * (c01 * c01 + c02 * c02 + c12 * c12)
    I2 = 0.5 * (I1 * I1 - trC2)
    rdetC = 1.0 / (J * J)
    i00 = (c11 * c22 - c12 * c12) * rdetC
    i11 = (c00 * c22 - c02 * c02) * rdetC
    i22 = (c00 * c11 - c01 * c01) * rdetC
    i01 = (c02 * c12 - c01 * c22) * rdetC
    i02 = (c01 * c12 - c02 * c11) * rdetC
    i12 = (c01 * c02 - c00 * c12) * rdetC
    j13 = inv_cbrt(J)
    j23 = j13 * j13
    j43 = j23 * j23
    a1 = 2.0 * C10 * j23
    a2 = 2.0 * C01 * j43
    vol = K * J * (J - 1.0)
    # S = a1 (I - I1/3 C^-1) + a2 (I1 I - C - 2/3 I2 C^-1) + vol C^-1
    d = a1 + a2 * I1
    g = -a1 * I1 / 3.0 - a2 * 2.0 / 3.0 * I2 + vol
    S00 = d - a2 * c00 + g * i00
    S11 = d - a2 * c11 + g * i11
    S22 = d - a2 * c22 + g * i22
    S01 = -a2 * c01 + g * i01
    S02 = -a2 * c02 + g * i02
    S12 = -a2 * c12 + g * i12
    W = C10 * (j23 * I1 - 3.0) + C01 * (j43 * I2 - 3.0) + 0.5 * K * (J - 1.0) ** 2
    return S00, S11, S22, S01, S02, S12, W, J


@njit_inline
def hex_gather(e, x, conn, B):
    """The node sums of hexahedron ``e`` that its one-point forces need, in one pass over
    its nodes (each coordinate read once): ``F = sum_a x_a (x) B_a`` (rows ``f00 .. f22``)
    and the hourglass sums ``g_alpha = sum_a h_alpha,a x_a`` (m; ``g00 .. g32``, alpha
    first). Returns the 21 sums, ``F`` row by row then ``g_alpha`` mode by mode; shared by
    :func:`hex_element` and :func:`hex_one_point_lanes` (same order of operations: the
    batched and the scalar element agree to the last bit)."""
    f00 = 0.0
    f01 = 0.0
    f02 = 0.0
    f10 = 0.0
    f11 = 0.0
    f12 = 0.0
    f20 = 0.0
    f21 = 0.0
    f22 = 0.0
    g00 = 0.0
    g01 = 0.0
    g02 = 0.0
    g10 = 0.0
    g11 = 0.0
    g12 = 0.0
    g20 = 0.0
    g21 = 0.0
    g22 = 0.0
    g30 = 0.0
    g31 = 0.0
    g32 = 0.0
    for a in range(8):
        n = conn[e, a]
        x0 = x[n, 0]
        x1 = x[n, 1]
        x2 = x[n, 2]
        b0 = B[e, a, 0]
        b1 = B[e, a, 1]
        b2 = B[e, a, 2]
        f00 += x0 * b0
        f01 += x0 * b1
        f02 += x0 * b2
        f10 += x1 * b0
        f11 += x1 * b1
        f12 += x1 * b2
        f20 += x2 * b0
        f21 += x2 * b1
        f22 += x2 * b2
        h0 = HEX_HOURGLASS[0, a]
        h1 = HEX_HOURGLASS[1, a]
        h2 = HEX_HOURGLASS[2, a]
        h3 = HEX_HOURGLASS[3, a]
        g00 += h0 * x0
        g01 += h0 * x1
        g02 += h0 * x2
        g10 += h1 * x0
        g11 += h1 * x1
        g12 += h1 * x2
        g20 += h2 * x0
        g21 += h2 * x1
        g22 += h2 * x2
        g30 += h3 * x0
        g31 += h3 * x1
        g32 += h3 * x2
    return (f00, f01, f02, f10, f11, f12, f20, f21, f22,
            g00, g01, g02, g10, g11, g12, g20, g21, g22, g30, g31, g32)


@njit_inline
def hex_element(e, x, conn, B, vol0, hX, mat, C10, C01, K, kappa_hg, fe, dest, energy, jac):
    """Internal nodal forces (N) of hexahedron ``e`` into rows ``dest[e, a]`` of ``fe``
    (n_rows, 3), its energy ``energy[e]`` (J) and volume ratio ``jac[e]`` (other arguments
    as :func:`hex_forces`). ``dest[e, a] = 8 e + a`` gives the per-element layout; the fused
    step writes each force where the node's gather reads it (rows in node order).

    The hourglass modes use ``gamma_alpha,a = (h_alpha,a - (h_alpha . X) . B_a) / 8``
    without forming ``gamma``: with ``g_alpha = sum_a h_alpha,a x_a`` (sums and differences:
    ``h = +-1``) and ``hX_alpha = sum_a h_alpha,a X_a`` (reference),
    ``q_alpha = sum_a x_a gamma_alpha,a = (g_alpha - F hX_alpha) / 8``, and the hourglass
    force ``kappa sum_alpha q_alpha gamma_alpha,a = sum_alpha h_alpha,a r_alpha - R B_a``
    with ``r_alpha = kappa q_alpha / 8`` and ``R = sum_alpha r_alpha (x) hX_alpha``, so a
    node's whole force is ``(V0 P - R) B_a + sum_alpha h_alpha,a r_alpha``. One pass over the
    nodes gathers their coordinates once; a second writes each node's force once.
    """
    (f00, f01, f02, f10, f11, f12, f20, f21, f22,
     g00, g01, g02, g10, g11, g12, g20, g21, g22, g30, g31, g32) = hex_gather(e, x, conn, B)
    k = kappa_hg[e]
    m = mat[e]
    S00, S11, S22, S01, S02, S12, W, J = _mooney_rivlin_scalar(
        f00, f01, f02, f10, f11, f12, f20, f21, f22, C10[m], C01[m], K[m])
    jac[e] = J
    V = vol0[e]
    # V0 P = V0 F S (first Piola-Kirchhoff times volume)
    p00 = V * (f00 * S00 + f01 * S01 + f02 * S02)
    p01 = V * (f00 * S01 + f01 * S11 + f02 * S12)
    p02 = V * (f00 * S02 + f01 * S12 + f02 * S22)
    p10 = V * (f10 * S00 + f11 * S01 + f12 * S02)
    p11 = V * (f10 * S01 + f11 * S11 + f12 * S12)
    p12 = V * (f10 * S02 + f11 * S12 + f12 * S22)
    p20 = V * (f20 * S00 + f21 * S01 + f22 * S02)
    p21 = V * (f20 * S01 + f21 * S11 + f22 * S12)
    p22 = V * (f20 * S02 + f21 * S12 + f22 * S22)
    # hourglass modes q_alpha = (g_alpha - F hX_alpha) / 8
    ehg = 0.0
    r00 = 0.0
    r01 = 0.0
    r02 = 0.0
    r10 = 0.0
    r11 = 0.0
    r12 = 0.0
    r20 = 0.0
    r21 = 0.0
    r22 = 0.0
    r30 = 0.0
    r31 = 0.0
    r32 = 0.0
    if k > 0.0:
        c = 0.125 * k
        for al in range(4):
            hx0 = hX[e, al, 0]
            hx1 = hX[e, al, 1]
            hx2 = hX[e, al, 2]
            if al == 0:
                ga0, ga1, ga2 = g00, g01, g02
            elif al == 1:
                ga0, ga1, ga2 = g10, g11, g12
            elif al == 2:
                ga0, ga1, ga2 = g20, g21, g22
            else:
                ga0, ga1, ga2 = g30, g31, g32
            q0 = 0.125 * (ga0 - (f00 * hx0 + f01 * hx1 + f02 * hx2))
            q1 = 0.125 * (ga1 - (f10 * hx0 + f11 * hx1 + f12 * hx2))
            q2 = 0.125 * (ga2 - (f20 * hx0 + f21 * hx1 + f22 * hx2))
            ehg += 0.5 * k * (q0 * q0 + q1 * q1 + q2 * q2)
            s0 = c * q0
            s1 = c * q1
            s2 = c * q2
            # R = sum_alpha r_alpha (x) hX_alpha goes into V0 P - R
            p00 -= s0 * hx0
            p01 -= s0 * hx1
            p02 -= s0 * hx2
            p10 -= s1 * hx0
            p11 -= s1 * hx1
            p12 -= s1 * hx2
            p20 -= s2 * hx0
            p21 -= s2 * hx1
            p22 -= s2 * hx2
            if al == 0:
                r00, r01, r02 = s0, s1, s2
            elif al == 1:
                r10, r11, r12 = s0, s1, s2
            elif al == 2:
                r20, r21, r22 = s0, s1, s2
            else:
                r30, r31, r32 = s0, s1, s2
    for a in range(8):
        b0 = B[e, a, 0]
        b1 = B[e, a, 1]
        b2 = B[e, a, 2]
        h0 = HEX_HOURGLASS[0, a]
        h1 = HEX_HOURGLASS[1, a]
        h2 = HEX_HOURGLASS[2, a]
        h3 = HEX_HOURGLASS[3, a]
        r = dest[e, a]
        fe[r, 0] = (p00 * b0 + p01 * b1 + p02 * b2) + (h0 * r00 + h1 * r10 + h2 * r20
                                                       + h3 * r30)
        fe[r, 1] = (p10 * b0 + p11 * b1 + p12 * b2) + (h0 * r01 + h1 * r11 + h2 * r21
                                                       + h3 * r31)
        fe[r, 2] = (p20 * b0 + p21 * b1 + p22 * b2) + (h0 * r02 + h1 * r12 + h2 * r22
                                                       + h3 * r32)
    energy[e] = W * V + ehg


@njit_inline
def hex_element_selective(e, k, x, conn, B, vol0, G, wdet, mat, C10, C01, K, fe, dest,
                          energy, jac, sc):
    """Internal nodal forces (N) of hexahedron ``e`` with selectively reduced integration
    (``RULE_SELECTIVE``; ``k`` its row in ``G``, ``wdet``), into rows ``dest[e, a]`` of
    ``fe``; its energy ``energy[e]`` (J) and ``jac[e]``, the smallest of ``J_0`` and the
    Gauss-point ``J_g`` (``<= 0``: inversion somewhere in the element).

    Volumetric part at the centre: ``f_a = V0 U'(J_0) cof(F_0) B_a`` (``dJ/dF = cof F``).
    Isochoric part: ``f_a += sum_g det J_g F_g S_iso(F_g) dN_a/dX(g)`` with ``S_iso`` the
    Mooney-Rivlin stress of :func:`_mooney_rivlin_scalar` at ``K = 0`` (the same
    arithmetic, written out). The loops over the 8 Gauss points run on the rows of the
    scratch ``sc`` (``SCRATCH_SHAPE``: F_ij, then det J_g P_ij, J, J^-1/3, W per point),
    so that they are SIMD loops (the cube roots too: :func:`inv_cbrt_newton`, with a scalar
    ``cbrt`` only for a ``J_g`` outside :data:`INV_CBRT_RANGE`).
    """
    m = mat[e]
    c10 = C10[m]
    c01 = C01[m]
    for r in range(9):
        for g in range(8):
            sc[r, g] = 0.0
    f00 = 0.0
    f01 = 0.0
    f02 = 0.0
    f10 = 0.0
    f11 = 0.0
    f12 = 0.0
    f20 = 0.0
    f21 = 0.0
    f22 = 0.0
    for a in range(8):
        n = conn[e, a]
        x0 = x[n, 0]
        x1 = x[n, 1]
        x2 = x[n, 2]
        b0 = B[e, a, 0]
        b1 = B[e, a, 1]
        b2 = B[e, a, 2]
        f00 += x0 * b0
        f01 += x0 * b1
        f02 += x0 * b2
        f10 += x1 * b0
        f11 += x1 * b1
        f12 += x1 * b2
        f20 += x2 * b0
        f21 += x2 * b1
        f22 += x2 * b2
        for g in range(8):
            d0 = G[k, a, 0, g]
            d1 = G[k, a, 1, g]
            d2 = G[k, a, 2, g]
            sc[0, g] += x0 * d0
            sc[1, g] += x0 * d1
            sc[2, g] += x0 * d2
            sc[3, g] += x1 * d0
            sc[4, g] += x1 * d1
            sc[5, g] += x1 * d2
            sc[6, g] += x2 * d0
            sc[7, g] += x2 * d1
            sc[8, g] += x2 * d2
    for g in range(8):
        sc[18, g] = (sc[0, g] * (sc[4, g] * sc[8, g] - sc[5, g] * sc[7, g])
                     - sc[1, g] * (sc[3, g] * sc[8, g] - sc[5, g] * sc[6, g])
                     + sc[2, g] * (sc[3, g] * sc[7, g] - sc[4, g] * sc[6, g]))
    for g in range(8):
        sc[19, g] = inv_cbrt_newton(sc[18, g])
    for g in range(8):
        jg = sc[18, g]
        if not (jg > _JLO and jg < _JHI):
            sc[19, g] = 1.0 / np.cbrt(abs(jg))
    for g in range(8):
        a00 = sc[0, g]
        a01 = sc[1, g]
        a02 = sc[2, g]
        a10 = sc[3, g]
        a11 = sc[4, g]
        a12 = sc[5, g]
        a20 = sc[6, g]
        a21 = sc[7, g]
        a22 = sc[8, g]
        J = sc[18, g]
        c00 = a00 * a00 + a10 * a10 + a20 * a20
        c11 = a01 * a01 + a11 * a11 + a21 * a21
        c22 = a02 * a02 + a12 * a12 + a22 * a22
        k01 = a00 * a01 + a10 * a11 + a20 * a21
        k02 = a00 * a02 + a10 * a12 + a20 * a22
        k12 = a01 * a02 + a11 * a12 + a21 * a22
        I1 = c00 + c11 + c22
        trC2 = c00 * c00 + c11 * c11 + c22 * c22 + 2.0 * (k01 * k01 + k02 * k02 + k12 * k12)
        I2 = 0.5 * (I1 * I1 - trC2)
        rdetC = 1.0 / (J * J)
        i00 = (c11 * c22 - k12 * k12) * rdetC
        i11 = (c00 * c22 - k02 * k02) * rdetC
        i22 = (c00 * c11 - k01 * k01) * rdetC
        i01 = (k02 * k12 - k01 * c22) * rdetC
        i02 = (k01 * k12 - k02 * c11) * rdetC
        i12 = (k01 * k02 - c00 * k12) * rdetC
        j13 = sc[19, g]
        j23 = j13 * j13
        j43 = j23 * j23
        q1 = 2.0 * c10 * j23
        q2 = 2.0 * c01 * j43
        dd = q1 + q2 * I1
        gg = -q1 * I1 / 3.0 - q2 * 2.0 / 3.0 * I2
        S00 = dd - q2 * c00 + gg * i00
        S11 = dd - q2 * c11 + gg * i11
        S22 = dd - q2 * c22 + gg * i22
        S01 = -q2 * k01 + gg * i01
        S02 = -q2 * k02 + gg * i02
        S12 = -q2 * k12 + gg * i12
        sc[20, g] = c10 * (j23 * I1 - 3.0) + c01 * (j43 * I2 - 3.0)
        d = wdet[k, g]
        sc[9, g] = d * (a00 * S00 + a01 * S01 + a02 * S02)
        sc[10, g] = d * (a00 * S01 + a01 * S11 + a02 * S12)
        sc[11, g] = d * (a00 * S02 + a01 * S12 + a02 * S22)
        sc[12, g] = d * (a10 * S00 + a11 * S01 + a12 * S02)
        sc[13, g] = d * (a10 * S01 + a11 * S11 + a12 * S12)
        sc[14, g] = d * (a10 * S02 + a11 * S12 + a12 * S22)
        sc[15, g] = d * (a20 * S00 + a21 * S01 + a22 * S02)
        sc[16, g] = d * (a20 * S01 + a21 * S11 + a22 * S12)
        sc[17, g] = d * (a20 * S02 + a21 * S12 + a22 * S22)
    V = vol0[e]
    J0 = (f00 * (f11 * f22 - f12 * f21) - f01 * (f10 * f22 - f12 * f20)
          + f02 * (f10 * f21 - f11 * f20))
    kv = K[m] * (J0 - 1.0) * V
    # V0 U'(J0) cof(F0)
    p00 = kv * (f11 * f22 - f12 * f21)
    p01 = kv * (f12 * f20 - f10 * f22)
    p02 = kv * (f10 * f21 - f11 * f20)
    p10 = kv * (f02 * f21 - f01 * f22)
    p11 = kv * (f00 * f22 - f02 * f20)
    p12 = kv * (f01 * f20 - f00 * f21)
    p20 = kv * (f01 * f12 - f02 * f11)
    p21 = kv * (f02 * f10 - f00 * f12)
    p22 = kv * (f00 * f11 - f01 * f10)
    for a in range(8):
        b0 = B[e, a, 0]
        b1 = B[e, a, 1]
        b2 = B[e, a, 2]
        s0 = p00 * b0 + p01 * b1 + p02 * b2
        s1 = p10 * b0 + p11 * b1 + p12 * b2
        s2 = p20 * b0 + p21 * b1 + p22 * b2
        for g in range(8):
            d0 = G[k, a, 0, g]
            d1 = G[k, a, 1, g]
            d2 = G[k, a, 2, g]
            s0 += sc[9, g] * d0 + sc[10, g] * d1 + sc[11, g] * d2
            s1 += sc[12, g] * d0 + sc[13, g] * d1 + sc[14, g] * d2
            s2 += sc[15, g] * d0 + sc[16, g] * d1 + sc[17, g] * d2
        r = dest[e, a]
        fe[r, 0] = s0
        fe[r, 1] = s1
        fe[r, 2] = s2
    w = 0.5 * K[m] * (J0 - 1.0) ** 2 * V
    jmin = J0
    for g in range(8):
        w += wdet[k, g] * sc[20, g]
        if sc[18, g] < jmin:
            jmin = sc[18, g]
    energy[e] = w
    jac[e] = jmin


@njit_serial
def hex_forces_by_element(x, conn, B, vol0, hX, mat, C10, C01, K, kappa_hg, fe, energy, jac,
                          dest, one_point):
    """The one-point elements ``one_point`` one at a time with the scalar
    :func:`hex_element` (arguments as :func:`hex_forces`): the reference the SIMD batches of
    :func:`hex_one_point_lanes` are tested against, bit for bit."""
    fe_rows = fe.reshape(-1, 3)
    for k in range(one_point.shape[0]):
        hex_element(one_point[k], x, conn, B, vol0, hX, mat, C10, C01, K, kappa_hg, fe_rows,
                    dest, energy, jac)


#: Elements per SIMD batch of :func:`hex_one_point_lanes` (one AVX-512 register of float64).
LANES = 8
#: Rows of the scratch of :func:`hex_one_point_lanes` (``LANES_ROWS * LANES`` floats).
LANES_ROWS = 64


@njit_inline
def hex_one_point_lanes(ids, i0, nl, x, conn, B, vol0, hX, mat, C10, C01, K, kappa_hg, fe,
                        dest, energy, jac, sc):
    """The one-point hexahedra ``ids[i0:i0 + nl]`` (``nl <= LANES``) as one batch: the same
    arithmetic as :func:`hex_element`, in three passes over the lanes of the scratch ``sc``
    (``(LANES_ROWS * LANES,)``: a row of ``LANES`` per quantity, a lane per element; flat, so
    that the row offsets are compile-time constants and the compiler proves the rows
    disjoint):

    1. gather (scalar, per element): ``F`` and the hourglass sums ``g_alpha`` by
       :func:`hex_gather`, the material constants, ``V0``, ``kappa`` and ``hX``;
    2. constitutive update (SIMD over the lanes: no call, no branch): ``J``, ``J^-1/3``
       (:func:`inv_cbrt_newton`; a scalar fix-up sends a ``J`` outside
       :data:`INV_CBRT_RANGE` to ``cbrt``), the Mooney-Rivlin stress, ``V0 P`` less the
       hourglass term ``R``, the mode forces ``r_alpha`` and the energies;
    3. forces (scalar, per element): ``f_a = (V0 P - R) B_a + sum_alpha h_alpha,a r_alpha``
       into rows ``dest[e, a]`` of ``fe``.

    Each lane's operations and their order are those of :func:`hex_element` (no reduction
    crosses lanes and Numba does not contract to FMA), so the batch and the element-by-element
    kernel agree to the last bit whatever the batching; unused lanes carry ``F = I``.
    """
    for l in range(LANES):
        if l < nl:
            e = ids[i0 + l]
            (f00, f01, f02, f10, f11, f12, f20, f21, f22,
             g00, g01, g02, g10, g11, g12, g20, g21, g22, g30, g31, g32) = hex_gather(
                e, x, conn, B)
            sc[0 * LANES + l] = f00
            sc[1 * LANES + l] = f01
            sc[2 * LANES + l] = f02
            sc[3 * LANES + l] = f10
            sc[4 * LANES + l] = f11
            sc[5 * LANES + l] = f12
            sc[6 * LANES + l] = f20
            sc[7 * LANES + l] = f21
            sc[8 * LANES + l] = f22
            sc[9 * LANES + l] = g00
            sc[10 * LANES + l] = g01
            sc[11 * LANES + l] = g02
            sc[12 * LANES + l] = g10
            sc[13 * LANES + l] = g11
            sc[14 * LANES + l] = g12
            sc[15 * LANES + l] = g20
            sc[16 * LANES + l] = g21
            sc[17 * LANES + l] = g22
            sc[18 * LANES + l] = g30
            sc[19 * LANES + l] = g31
            sc[20 * LANES + l] = g32
            m = mat[e]
            sc[21 * LANES + l] = C10[m]
            sc[22 * LANES + l] = C01[m]
            sc[23 * LANES + l] = K[m]
            sc[24 * LANES + l] = vol0[e]
            sc[25 * LANES + l] = kappa_hg[e]
            for al in range(4):
                sc[(26 + 3 * al) * LANES + l] = hX[e, al, 0]
                sc[(27 + 3 * al) * LANES + l] = hX[e, al, 1]
                sc[(28 + 3 * al) * LANES + l] = hX[e, al, 2]
        else:
            for r in range(LANES_ROWS):
                sc[r * LANES + l] = 0.0
            sc[0 * LANES + l] = 1.0
            sc[4 * LANES + l] = 1.0
            sc[8 * LANES + l] = 1.0
    # 2a. J and J^-1/3 (SIMD), rows 38 and 39
    for l in range(LANES):
        f00 = sc[0 * LANES + l]
        f01 = sc[1 * LANES + l]
        f02 = sc[2 * LANES + l]
        f10 = sc[3 * LANES + l]
        f11 = sc[4 * LANES + l]
        f12 = sc[5 * LANES + l]
        f20 = sc[6 * LANES + l]
        f21 = sc[7 * LANES + l]
        f22 = sc[8 * LANES + l]
        J = (f00 * (f11 * f22 - f12 * f21) - f01 * (f10 * f22 - f12 * f20)
             + f02 * (f10 * f21 - f11 * f20))
        sc[38 * LANES + l] = J
        sc[39 * LANES + l] = inv_cbrt_newton(J)
    for l in range(LANES):
        J = sc[38 * LANES + l]
        if not (J > _JLO and J < _JHI):
            sc[39 * LANES + l] = 1.0 / np.cbrt(abs(J))
    # 2b. stress, V0 P - R, hourglass mode forces, energy (SIMD)
    for l in range(LANES):
        f00 = sc[0 * LANES + l]
        f01 = sc[1 * LANES + l]
        f02 = sc[2 * LANES + l]
        f10 = sc[3 * LANES + l]
        f11 = sc[4 * LANES + l]
        f12 = sc[5 * LANES + l]
        f20 = sc[6 * LANES + l]
        f21 = sc[7 * LANES + l]
        f22 = sc[8 * LANES + l]
        C10e = sc[21 * LANES + l]
        C01e = sc[22 * LANES + l]
        Ke = sc[23 * LANES + l]
        J = sc[38 * LANES + l]
        c00 = f00 * f00 + f10 * f10 + f20 * f20
        c11 = f01 * f01 + f11 * f11 + f21 * f21
        c22 = f02 * f02 + f12 * f12 + f22 * f22
        c01 = f00 * f01 + f10 * f11 + f20 * f21
        c02 = f00 * f02 + f10 * f12 + f20 * f22
        c12 = f01 * f02 + f11 * f12 + f21 * f22
        I1 = c00 + c11 + c22
        trC2 = c00 * c00 + c11 * c11 + c22 * c22 + 2.0 * (c01 * c01 + c02 * c02 + c12 * c12)
        I2 = 0.5 * (I1 * I1 - trC2)
        rdetC = 1.0 / (J * J)
        i00 = (c11 * c22 - c12 * c12) * rdetC
        i11 = (c00 * c22 - c02 * c02) * rdetC
        i22 = (c00 * c11 - c01 * c01) * rdetC
        i01 = (c02 * c12 - c01 * c22) * rdetC
        i02 = (c01 * c12 - c02 * c11) * rdetC
        i12 = (c01 * c02 - c00 * c12) * rdetC
        j13 = sc[39 * LANES + l]
        j23 = j13 * j13
        j43 = j23 * j23
        a1 = 2.0 * C10e * j23
        a2 = 2.0 * C01e * j43
        vol = Ke * J * (J - 1.0)
        d = a1 + a2 * I1
        g = -a1 * I1 / 3.0 - a2 * 2.0 / 3.0 * I2 + vol
        S00 = d - a2 * c00 + g * i00
        S11 = d - a2 * c11 + g * i11
        S22 = d - a2 * c22 + g * i22
        S01 = -a2 * c01 + g * i01
        S02 = -a2 * c02 + g * i02
        S12 = -a2 * c12 + g * i12
        W = C10e * (j23 * I1 - 3.0) + C01e * (j43 * I2 - 3.0) + 0.5 * Ke * ((J - 1.0) * (J - 1.0))
        V = sc[24 * LANES + l]
        p00 = V * (f00 * S00 + f01 * S01 + f02 * S02)
        p01 = V * (f00 * S01 + f01 * S11 + f02 * S12)
        p02 = V * (f00 * S02 + f01 * S12 + f02 * S22)
        p10 = V * (f10 * S00 + f11 * S01 + f12 * S02)
        p11 = V * (f10 * S01 + f11 * S11 + f12 * S12)
        p12 = V * (f10 * S02 + f11 * S12 + f12 * S22)
        p20 = V * (f20 * S00 + f21 * S01 + f22 * S02)
        p21 = V * (f20 * S01 + f21 * S11 + f22 * S12)
        p22 = V * (f20 * S02 + f21 * S12 + f22 * S22)
        k = sc[25 * LANES + l]
        c = 0.125 * k
        ehg = 0.0
        for al in range(4):
            hx0 = sc[(26 + 3 * al) * LANES + l]
            hx1 = sc[(27 + 3 * al) * LANES + l]
            hx2 = sc[(28 + 3 * al) * LANES + l]
            q0 = 0.125 * (sc[(9 + 3 * al) * LANES + l] - (f00 * hx0 + f01 * hx1 + f02 * hx2))
            q1 = 0.125 * (sc[(10 + 3 * al) * LANES + l] - (f10 * hx0 + f11 * hx1 + f12 * hx2))
            q2 = 0.125 * (sc[(11 + 3 * al) * LANES + l] - (f20 * hx0 + f21 * hx1 + f22 * hx2))
            ehg += 0.5 * k * (q0 * q0 + q1 * q1 + q2 * q2)
            s0 = c * q0
            s1 = c * q1
            s2 = c * q2
            p00 -= s0 * hx0
            p01 -= s0 * hx1
            p02 -= s0 * hx2
            p10 -= s1 * hx0
            p11 -= s1 * hx1
            p12 -= s1 * hx2
            p20 -= s2 * hx0
            p21 -= s2 * hx1
            p22 -= s2 * hx2
            sc[(50 + 3 * al) * LANES + l] = s0
            sc[(51 + 3 * al) * LANES + l] = s1
            sc[(52 + 3 * al) * LANES + l] = s2
        sc[40 * LANES + l] = W * V + ehg
        sc[41 * LANES + l] = p00
        sc[42 * LANES + l] = p01
        sc[43 * LANES + l] = p02
        sc[44 * LANES + l] = p10
        sc[45 * LANES + l] = p11
        sc[46 * LANES + l] = p12
        sc[47 * LANES + l] = p20
        sc[48 * LANES + l] = p21
        sc[49 * LANES + l] = p22
    # 3. node forces (scalar)
    for l in range(nl):
        e = ids[i0 + l]
        p00 = sc[41 * LANES + l]
        p01 = sc[42 * LANES + l]
        p02 = sc[43 * LANES + l]
        p10 = sc[44 * LANES + l]
        p11 = sc[45 * LANES + l]
        p12 = sc[46 * LANES + l]
        p20 = sc[47 * LANES + l]
        p21 = sc[48 * LANES + l]
        p22 = sc[49 * LANES + l]
        r00 = sc[50 * LANES + l]
        r01 = sc[51 * LANES + l]
        r02 = sc[52 * LANES + l]
        r10 = sc[53 * LANES + l]
        r11 = sc[54 * LANES + l]
        r12 = sc[55 * LANES + l]
        r20 = sc[56 * LANES + l]
        r21 = sc[57 * LANES + l]
        r22 = sc[58 * LANES + l]
        r30 = sc[59 * LANES + l]
        r31 = sc[60 * LANES + l]
        r32 = sc[61 * LANES + l]
        for a in range(8):
            b0 = B[e, a, 0]
            b1 = B[e, a, 1]
            b2 = B[e, a, 2]
            h0 = HEX_HOURGLASS[0, a]
            h1 = HEX_HOURGLASS[1, a]
            h2 = HEX_HOURGLASS[2, a]
            h3 = HEX_HOURGLASS[3, a]
            r = dest[e, a]
            fe[r, 0] = (p00 * b0 + p01 * b1 + p02 * b2) + (h0 * r00 + h1 * r10 + h2 * r20
                                                           + h3 * r30)
            fe[r, 1] = (p10 * b0 + p11 * b1 + p12 * b2) + (h0 * r01 + h1 * r11 + h2 * r21
                                                           + h3 * r31)
            fe[r, 2] = (p20 * b0 + p21 * b1 + p22 * b2) + (h0 * r02 + h1 * r12 + h2 * r22
                                                           + h3 * r32)
        energy[e] = sc[40 * LANES + l]
        jac[e] = sc[38 * LANES + l]


@njit_parallel
def hex_forces(x, conn, B, vol0, hX, mat, C10, C01, K, kappa_hg, fe, energy, jac, dest, slot,
               G, wdet, one_point, selective):
    """Internal nodal forces of every hexahedron, per element (race-free: no scatter here),
    each by its integration rule: the one-point elements in SIMD batches of ``LANES``
    (:func:`hex_one_point_lanes`), the selectively integrated ones one by one
    (:func:`hex_element_selective`).

    Parameters
    ----------
    x : (n_nodes, 3) float64, m
        Current node coordinates.
    conn, B, vol0 : from :func:`hex_reference_geometry`.
    hX : (n_hex, 4, 3) float64, m
        Reference hourglass vectors ``hX[e, alpha] = sum_a h_alpha,a X_a`` (see
        :func:`hourglass_reference`).
    mat : (n_hex,) int64
        Material index of each element into ``C10``, ``C01``, ``K`` (Pa).
    kappa_hg : (n_hex,) float64, N/m
        Hourglass stiffness of each element.
    fe : (n_hex, 8, 3) float64, N (out)
        Internal force on each element node (the force the element exerts is ``-fe``).
    energy : (n_hex,) float64, J (out)
        Strain energy plus hourglass energy of each element.
    jac : (n_hex,) float64 (out)
        Volume ratio ``J = det F`` at the element centre (``<= 0`` means inversion); for a
        selectively integrated element the smallest of the centre and Gauss-point values.
    dest : (n_hex, 8) int64
        Row of ``fe.reshape(-1, 3)`` receiving each element node's force (``8 e + a`` for
        the per-element layout ``fe[e, a]``).
    slot : (n_hex,) int64
        ``-1`` for a one-point element, else the element's row in ``G`` and ``wdet``
        (selectively reduced integration).
    G, wdet : from :func:`hex_gauss_gradients` (layout ``(n_sel, 8, 3, 8)``).
    one_point, selective : (n_one,), (n_sel,) int64
        The elements of each rule (``selective[k]`` has row ``k`` of ``G``).
    """
    fe_rows = fe.reshape(-1, 3)
    n1 = one_point.shape[0]
    for q in prange((n1 + CHUNK - 1) // CHUNK):
        sc = np.empty(LANES_ROWS * LANES)
        end = min(n1, (q + 1) * CHUNK)
        for i0 in range(q * CHUNK, end, LANES):
            hex_one_point_lanes(one_point, i0, min(LANES, end - i0), x, conn, B, vol0, hX,
                                mat, C10, C01, K, kappa_hg, fe_rows, dest, energy, jac, sc)
    ns = selective.shape[0]
    for q in prange((ns + CHUNK - 1) // CHUNK):
        sc = np.empty(SCRATCH_SHAPE)
        for k in range(q * CHUNK, min(ns, (q + 1) * CHUNK)):
            hex_element_selective(selective[k], k, x, conn, B, vol0, G, wdet, mat, C10, C01,
                                  K, fe_rows, dest, energy, jac, sc)


@njit_parallel
def hex_deformation_gradient(x, conn, B, F):
    """Deformation gradient ``F`` (n_hex, 3, 3) at the centre of every hexahedron (out)."""
    for e in prange(conn.shape[0]):
        for i in range(3):
            for j in range(3):
                s = 0.0
                for a in range(8):
                    s += x[conn[e, a], i] * B[e, a, j]
                F[e, i, j] = s

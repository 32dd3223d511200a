"""Selectively reduced integration of the Mooney-Rivlin hexahedron (isochoric part at the 2x2x2
Gauss points, volumetric part at the centre): patch test, uniaxial closed form, no spurious
zero-energy mode, bending convergence, the lug block that the one-point element lets fold,
NumPy reference, energy consistency, per-element rules."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from fe_backend._jit import get_threads, set_threads
from fe_backend._kernels import fe_hex
from fe_backend.tire.elements import HexSet, MeshError
from fe_backend.tire.materials import MooneyRivlin
from .fe_numpy_reference import hex_full_forces, hex_selective_forces
from .test_fe_hex import SHOULDER, box_mesh

# Neo-Hookean rubber (C01 = 0), mu = 1 MPa, nu = 0.499 (K / mu = 500)
RUBBER = MooneyRivlin(0.5e6, 0.0, 0.499, 1000.0, "rubber")


def stiffness(hexes, X, dofs=None):
    """Tangent stiffness (N/m) at the reference configuration, columns ``dofs`` (default
    all), by central differences of the internal forces (exact for the quadratic part)."""
    n = X.size
    dofs = np.arange(n) if dofs is None else dofs
    d = 1e-7 * np.ptp(X)
    K = np.zeros((n, len(dofs)))
    saved = get_threads()
    set_threads(1)  # thousands of tiny calls: a parallel launch costs more than the work
    try:
        for j, dof in enumerate(dofs):
            out = []
            for s in (1.0, -1.0):
                x = X.copy().ravel()
                x[dof] += s * d
                f = np.zeros_like(X)
                hexes.add_internal_forces(x.reshape(-1, 3), f)
                out.append(f.ravel())
            K[:, j] = (out[0] - out[1]) / (2 * d)
    finally:
        set_threads(saved)
    return K


def test_patch_test_uniform_finite_strain_is_exact_at_every_gauss_point():
    """Patch test: on distorted hexahedra, nodes on a linear field ``x = A X + c`` give
    ``F_g = A`` at all 8 Gauss points of every element and ``F_0 = A`` at the centre, the
    stored energy is ``V W(A)`` exactly, and every interior node is in equilibrium (zero net
    force) under the uniform stress. ``A``: large stretch, shear and rotation (J = 0.93)."""
    X, conn, boundary = box_mesh(3, 3, 3, jitter=0.3, seed=1)
    hexes = HexSet(X, conn, [SHOULDER], rule="selective")
    R = np.array([[np.cos(0.7), -np.sin(0.7), 0], [np.sin(0.7), np.cos(0.7), 0], [0, 0, 1]])
    A = R @ np.array([[1.3, 0.2, 0.0], [0.1, 0.8, 0.15], [0.0, 0.05, 0.9]])
    x = X @ A.T + np.array([0.3, -0.2, 1.0])
    Fg = np.einsum("kai,kajg->kgij", x[conn], hexes.G)
    assert np.allclose(Fg, A, rtol=0, atol=1e-13)
    assert np.allclose(hexes.wdet.sum(axis=1), hexes.vol0, rtol=1e-13)
    f = np.zeros_like(X)
    energy = hexes.add_internal_forces(x, f)
    S = np.empty((3, 3))
    W, _ = fe_hex.mooney_rivlin_pk2(A, SHOULDER.C10_Pa, SHOULDER.C01_Pa,
                                    SHOULDER.bulk_modulus_Pa, S)
    assert energy == pytest.approx(W * hexes.vol0.sum(), rel=1e-12)
    scale = np.abs(f[boundary]).max()
    assert scale > 1e3
    assert np.abs(f[~boundary]).max() < 1e-9 * scale


@pytest.mark.parametrize("stretch", [0.8, 1.2, 1.5, 2.0])
def test_uniaxial_stretch_matches_mooney_rivlin_closed_form(stretch):
    """Uniaxial stretch of one selectively integrated unit cube, lateral faces free: nominal
    stress ``P = 2 (lam - lam^-2) (C10 + C01 / lam)`` of the incompressible Mooney-Rivlin
    solid (Holzapfel 2000, eq. 6.140) within 0.5 % at nu = 0.499, volume change below 1 %."""
    X, conn, _ = box_mesh(1, 1, 1)
    hexes = HexSet(X, conn, [SHOULDER], rule="selective")

    def forces(lat):
        f = np.zeros_like(X)
        hexes.add_internal_forces(X * np.array([stretch, lat, lat]), f)
        return f

    lat = brentq(lambda t: forces(t)[X[:, 1] > 0.5, 1].sum(), 0.4, 1.4, xtol=1e-14)
    P_fe = forces(lat)[X[:, 0] > 0.5, 0].sum()
    P_exact = 2 * (stretch - stretch**-2) * (SHOULDER.C10_Pa + SHOULDER.C01_Pa / stretch)
    assert P_fe == pytest.approx(P_exact, rel=5e-3)
    assert abs(stretch * lat**2 - 1) < 1e-2


def test_hourglass_modes_have_strain_energy_and_no_spurious_zero_modes():
    """Hourglass mode ``u_x = a xi eta`` of a cube of side L: its strains
    ``e_xx = 2 a eta / L``, ``e_xy = a xi / L`` are orthogonal to every linear field, so the
    one-point element without stabilisation stores nothing, while the selective element
    stores the exact isochoric energy ``mu int |dev e|^2 dV = 14/9 mu a^2 L`` (2x2x2 Gauss
    points integrate the quadratic integrand exactly; small strain a = 1e-4 L: within
    1e-4). The fully integrated element stores that plus its locking volumetric energy
    ``K/2 int tr(e)^2 = 2/3 K a^2 L`` (nu = 0.3 here, so that both are of one order).

    The eigenvalues of the element stiffness: the one-point element (kappa = 0) has
    6 rigid + 12 hourglass zero modes, the selective one exactly the 6 rigid-body modes,
    its seventh eigenvalue above 0.1 mu L."""
    L, a = 1.0, 1e-4
    card = MooneyRivlin(0.5e6, 0.0, 0.3, 1000.0)
    mu, K = card.shear_modulus_Pa, card.bulk_modulus_Pa
    X, conn, _ = box_mesh(1, 1, 1, size=(L, L, L))
    x = X.copy()
    x[:, 0] += a * (2 * X[:, 0] / L - 1) * (2 * X[:, 1] / L - 1)
    sel = HexSet(X, conn, [card], rule="selective")
    one = HexSet(X, conn, [card], hourglass=0.0, rule="one_point")
    e_sel = sel.add_internal_forces(x, np.zeros_like(X))
    e_one = one.add_internal_forces(x, np.zeros_like(X))
    _, e_full = hex_full_forces(X, x, conn, card.C10_Pa, card.C01_Pa, K)
    assert e_sel == pytest.approx(14 / 9 * mu * a * a * L, rel=1e-4)
    assert abs(e_one) < 1e-7 * e_sel  # round-off of mu V eps
    assert e_full == pytest.approx(e_sel + 2 / 3 * K * a * a * L, rel=1e-4)
    ev_sel = np.linalg.eigvalsh(0.5 * (stiffness(sel, X) + stiffness(sel, X).T))
    ev_one = np.linalg.eigvalsh(stiffness(one, X))
    tiny = 1e-6 * ev_sel.max()
    assert np.sum(np.abs(ev_one) < tiny) == 18
    assert np.sum(np.abs(ev_sel) < tiny) == 6
    assert ev_sel[6] > 0.1 * mu * L


def _pure_bending_tip(rule, nx, ny, nz, L=0.2, h=0.02, w=0.02):
    """Tip deflection over ``M L^2 / (2 E I)`` of a beam (x axis) with the root face on
    symmetry supports and a linear axial traction ``M z / I`` (consistent nodal loads) on the
    free end; ``ny``, ``nz`` even (the root's centre lines carry the supports)."""
    X, conn, _ = box_mesh(nx, ny, nz, size=(L, w, h))
    hexes = HexSet(X, conn, [RUBBER], rule=rule)
    root = X[:, 0] < 1e-12
    fix = np.zeros_like(X, dtype=bool)
    fix[root, 0] = True
    fix[root & (np.abs(X[:, 2] - h / 2) < 1e-12), 2] = True
    fix[root & (np.abs(X[:, 1] - w / 2) < 1e-12), 1] = True
    free = np.where(~fix.ravel())[0]
    K = stiffness(hexes, X, free)[free]
    M, I = 1.0, w * h**3 / 12
    f = np.zeros_like(X)
    end = X[:, 0] > L - 1e-12
    dz = h / nz
    # consistent loads of sigma = M (z - h/2) / I: linear in z, exact with the 1D element
    # integrals int N_a sigma dz (two-point rule), times the tributary width
    wy = np.where((X[:, 1] < 1e-12) | (X[:, 1] > w - 1e-12), 0.5, 1.0) * w / ny
    for k in range(nz):
        z0, z1 = k * dz, (k + 1) * dz
        s0, s1 = M * (z0 - h / 2) / I, M * (z1 - h / 2) / I
        for z, load in ((z0, dz * (2 * s0 + s1) / 6), (z1, dz * (s0 + 2 * s1) / 6)):
            on = end & (np.abs(X[:, 2] - z) < 1e-12)
            f[on, 0] += load * wy[on]
    u = np.zeros(X.size)
    u[free] = np.linalg.solve(K, f.ravel()[free])
    u = u.reshape(-1, 3)
    tip = end & (np.abs(X[:, 1] - w / 2) < 1e-12) & (np.abs(X[:, 2] - h / 2) < 1e-12)
    E = 2 * RUBBER.shear_modulus_Pa * (1 + RUBBER.poisson)
    return float(u[tip, 2].mean() / (-M * L**2 / (2 * E * I)))


def test_pure_bending_converges_to_euler_bernoulli():
    """Pure bending of a slender rubber beam (L/h = 10, nu = 0.499): Saint-Venant's solution
    is exact in 3D linear elasticity and gives the Euler-Bernoulli tip deflection
    ``M L^2 / (2 E I)``, E = 2 mu (1 + nu). The selective element does not lock
    volumetrically (one constraint per element) but carries the fully integrated element's
    parasitic shear, so it converges from the stiff side: measured ratios 0.78 and 0.92 on
    10x2x2 and 20x2x4 (the error falls by a factor 2.8 for h/2: order 1.5 here,
    pre-asymptotic). Asserted: within 25 % and 10 %, error falling by more than 2.5."""
    r2 = _pure_bending_tip("selective", 10, 2, 2)
    r4 = _pure_bending_tip("selective", 20, 2, 4)
    assert 0.75 < r2 < 1.0 and 0.9 < r4 < 1.0
    assert (1 - r2) / (1 - r4) > 2.5


def _bonded_block_stiffness(rule, n, hourglass=0.05, height=0.030, thick=0.029,
                            width=0.028):
    """Stiffnesses of a rubber block bonded between a fixed base and a rigid top plate: the
    lug of the coarse HLFS mesh, 30 mm tall and 29 x 28 mm, meshed ``(2n, n, n)``. Returns
    ``{axis: ratio}`` for the plate moved along the height (axis 0: compression, over
    ``E A / h`` with E = 3 mu) and across it (axis 2: shear, over ``mu A / h``)."""
    X, conn, _ = box_mesh(2 * n, n, n, size=(height, width, thick))
    hexes = HexSet(X, conn, [RUBBER], hourglass=hourglass, rule=rule)
    K = stiffness(hexes, X)
    top = X[:, 0] > height - 1e-12
    held = np.repeat((X[:, 0] < 1e-12) | top, 3)
    fr = ~held
    out = {}
    for axis, modulus in ((0, 3.0), (2, 1.0)):
        u = np.zeros(X.size)
        u[3 * np.where(top)[0] + axis] = 1.0
        u[fr] = np.linalg.solve(K[np.ix_(fr, fr)], -K[np.ix_(fr, held)] @ u[held])
        force = (K @ u)[3 * np.where(top)[0] + axis].sum()
        out[axis] = float(force / (modulus * RUBBER.shear_modulus_Pa * width * thick / height))
    return out


def test_coarse_lug_block_does_not_fold():
    """The lug of the coarse tire mesh is one element across the shear direction and two
    along its height. Bonded between the ground and the tread base:

    * sheared, its stiffness over ``mu A / h`` converges to about 0.73 (one-point 0.751,
      0.729 and selective 0.830, 0.763 on the 4x2x2 and 8x4x4 refinements; the bending of
      the short block takes the rest). On the coarse 2x1x1 block the one-point element with
      the default hourglass coefficient gives 0.035 (the hourglass mode carries the bending:
      the lug folds), the selective element 0.666. Asserted: selective coarse within 12 % of
      the refined (8x4x4) mean, one-point coarse below a tenth of it.
    * compressed, its stiffness over ``E A / h`` is the shape-factor gain of a bonded
      incompressible block, about 1.22 (one-point 1.178, 1.203; selective 1.272, 1.249 on
      4x2x2, 8x4x4). Coarse: one-point 1.005 (the bulge is an hourglass mode), selective
      1.236. Asserted: selective coarse within 3 % of the refined (8x4x4) mean, one-point
      more than 10 % below it."""
    fine = [_bonded_block_stiffness(rule, 4) for rule in ("one_point", "selective")]
    sel = _bonded_block_stiffness("selective", 1)
    one = _bonded_block_stiffness("one_point", 1)
    for axis, tol_sel, one_below in ((2, 0.12, 0.1), (0, 0.03, 0.9)):
        ref = 0.5 * (fine[0][axis] + fine[1][axis])
        assert (0.70 < ref < 0.80) if axis == 2 else (1.15 < ref < 1.30)
        assert sel[axis] == pytest.approx(ref, rel=tol_sel)
        assert one[axis] < one_below * ref


def test_numba_forces_equal_numpy_reference_with_mixed_rules():
    """A distorted mesh with a random large deformation, half the elements selective and half
    one-point: the kernel equals the NumPy references (``np.linalg`` Jacobians at each Gauss
    point, ``np.add.at`` scatter) to round-off, forces and energy."""
    from .fe_numpy_reference import hex_internal_forces

    X, conn, _ = box_mesh(2, 2, 3, size=(0.1, 0.05, 0.08), jitter=0.25, seed=3)
    rng = np.random.default_rng(7)
    x = X @ np.array([[1.1, 0.1, 0], [-0.05, 0.95, 0.1], [0.02, 0, 1.05]]).T
    x += 0.004 * rng.standard_normal(x.shape)
    rule = np.arange(len(conn)) % 2
    hexes = HexSet(X, conn, [SHOULDER], hourglass=0.1, rule=rule)
    f = np.zeros_like(X)
    energy = hexes.add_internal_forces(x, f)
    c = (SHOULDER.C10_Pa, SHOULDER.C01_Pa, SHOULDER.bulk_modulus_Pa)
    f1, e1 = hex_selective_forces(X, x, conn[rule == 1], *c)
    f0, e0 = hex_internal_forces(X, x, conn[rule == 0], *c, 0.1)
    assert np.allclose(f, f0 + f1, rtol=1e-10, atol=1e-10 * np.abs(f).max())
    assert energy == pytest.approx(e0 + e1, rel=1e-10)


def test_internal_force_is_gradient_of_stored_energy():
    """``f_int = dE/dx`` for the selective element (volumetric at the centre, isochoric at
    the Gauss points), by central finite differences (relative 1e-6)."""
    X, conn, _ = box_mesh(2, 1, 1, size=(0.02, 0.01, 0.01), jitter=0.0)
    rng = np.random.default_rng(11)
    x = X * 1.05 + 2e-4 * rng.standard_normal(X.shape)
    hexes = HexSet(X, conn, [MooneyRivlin(0.4e6, 0.1e6, 0.45, 1100.0)], rule="selective")
    f = np.zeros_like(X)
    hexes.add_internal_forces(x, f)
    h = 1e-8
    fd = np.zeros_like(X)
    for n in range(X.shape[0]):
        for i in range(3):
            xp, xm = x.copy(), x.copy()
            xp[n, i] += h
            xm[n, i] -= h
            fd[n, i] = (hexes.add_internal_forces(xp, np.zeros_like(X))
                        - hexes.add_internal_forces(xm, np.zeros_like(X))) / (2 * h)
    assert np.allclose(f, fd, rtol=0, atol=1e-6 * np.abs(f).max())


def test_rigid_rotation_stores_nothing_and_threads_agree_bitwise():
    """Objectivity: a 120 deg rotation of a distorted selective mesh stores no energy and
    gives no force; and the forces of a deformed mesh are bit-identical on 1 and 2 threads."""
    X, conn, _ = box_mesh(3, 2, 2, jitter=0.3, seed=5)
    axis = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    Kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    th = np.radians(120)
    R = np.eye(3) + np.sin(th) * Kx + (1 - np.cos(th)) * Kx @ Kx
    hexes = HexSet(X, conn, [SHOULDER], rule=np.arange(len(conn)) % 2)
    f = np.zeros_like(X)
    assert abs(hexes.add_internal_forces(X @ R.T + 5.0, f)) < 1e-6
    assert np.abs(f).max() < 1e-3
    x = X * 1.1 + 0.01 * np.sin(7 * X)
    saved = get_threads()
    out = []
    try:
        for n in (1, min(2, saved)):
            set_threads(n)
            f = np.zeros_like(X)
            hexes.add_internal_forces(x, f)
            out.append(f)
    finally:
        set_threads(saved)
    assert np.array_equal(out[0], out[1])


def test_time_step_bound_and_bad_rules():
    """The selective element's stable-step bound is within 1 % of the one-point step for
    rubber (K/mu = 500: the volumetric mode dominates) and never above it; a rule outside
    {0, 1} or of the wrong shape is refused naming the element or the expected shape."""
    X, conn, _ = box_mesh(1, 1, 1, size=(0.01, 0.01, 0.01))
    dt_one = HexSet(X, conn, [SHOULDER]).element_dt()[0]
    dt_sel = HexSet(X, conn, [SHOULDER], rule="selective").element_dt()[0]
    assert 0.99 * dt_one < dt_sel <= dt_one
    X, conn, _ = box_mesh(2, 1, 1)
    with pytest.raises(MeshError, match="hexahedron 1 has integration rule 3"):
        HexSet(X, conn, [SHOULDER], rule=[0, 3])
    with pytest.raises(MeshError, match=r"shape \(2,\)"):
        HexSet(X, conn, [SHOULDER], rule=[0, 1, 1])
    with pytest.raises(MeshError, match="one_point"):
        HexSet(X, conn, [SHOULDER], rule="full")


@pytest.mark.slow
def test_lugged_coarse_tire_reaches_the_longitudinal_load():
    """Longitudinal tread stiffness rig on the coarse HLFS mesh with its 42 lugs (193 kPa,
    5898 N, 1500 N; 10 us mass scaling, short hold, no release, as the calibration's cheap
    settings). With one-point lugs the force softens with displacement and never reaches
    1500 N (measured: about -40 N/mm, the lugs fold). With selectively integrated lugs the
    loading branch is stiff and the force is reached: measured k_cx 202 N/mm (hold), slope
    199 N/mm; the smooth tire (no lugs) gives 558 N/mm, and the lugs in series with the
    belt can only lower it. Asserted: reached, slope and hold value between 100 and 558 N/mm,
    energy balance within 2 %, and the vertical force over the hold between 80 % and 102 % of
    the load: the rim's height is held while the tread is sheared, so the pressed load eases
    (outline-lug coarse mesh, 24 Dec 2026: 5258 N here, 5347 N with the calibration's relaxed
    4 us rig, against 5898 N pressed)."""
    from fe_backend.rigs.longitudinal import LongitudinalStiffnessRig
    from fe_backend.tire.model import hlfs_tire

    out = LongitudinalStiffnessRig(target_dt_s=1e-5, hold_s=0.015, release_s=0.0).run(
        hlfs_tire("coarse", integration="lugs"))
    run = out["run"]
    assert run["reached_force"]
    assert 100e3 < out["k_cx_slope_N_per_m"] < 558e3
    assert 100e3 < out["k_cx_N_per_m"] < 558e3
    assert 0.80 * 5898.0 < run["ground_fz_hold_N"] < 1.02 * 5898.0
    assert run["energy_balance_error_1"] < 0.02

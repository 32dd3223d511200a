"""Layered fibre membrane triangles and follower pressure: patch test, lamination theory,
NumPy reference, energy consistency, pressure virtual work."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend.tire.elements import MembraneSet, PressureSet
from fe_backend.tire.materials import FibreLayer, IsotropicSheet, Laminate, transformed_stiffness
from .fe_numpy_reference import tri_internal_forces

# Sidewall card 6 of Table 3-2 (parent 800 MPa / 0.46, cords 800 MPa at 0 and 90 deg, G 1 MPa)
# with assumed thicknesses 0.5 mm each (the study does not print them).
CARCASS = Laminate((IsotropicSheet(800e6, 0.46, 0.5e-3), FibreLayer(800e6, 1e6, 0.0, 0.5e-3),
                    FibreLayer(800e6, 1e6, 90.0, 0.5e-3)), 1650.0, "sidewall carcass")
BIAS = Laminate((IsotropicSheet(5e6, 0.46, 0.5e-3), FibreLayer(600e6, 2e6, 35.0, 0.7e-3),
                 FibreLayer(600e6, 2e6, -35.0, 0.7e-3)), 1850.0, "bias plies")


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def plate_mesh(n=4, jitter=0.25, seed=0):
    """Triangulated unit square in the XY plane with jittered interior nodes."""
    g = np.linspace(0, 1, n + 1)
    X = np.array(np.meshgrid(g, g, indexing="ij")).reshape(2, -1).T
    idx = np.arange(X.shape[0]).reshape(n + 1, n + 1)
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            tris += [[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]]
    inner = np.all((X > 1e-9) & (X < 1 - 1e-9), axis=1)
    rng = np.random.default_rng(seed)
    X[inner] += jitter / n * rng.uniform(-1, 1, (inner.sum(), 2))
    return np.column_stack([X, np.zeros(len(X))]), np.array(tris), inner


def test_transformed_stiffness_of_isotropic_sheet_is_invariant_and_fibre_rotates():
    """Jones (1999) eq. 2.85: an isotropic Q is unchanged by any rotation; a cord layer at
    90 deg has its stiffness along axis 2; +/-theta balanced plies have no 11-12 coupling."""
    Q = IsotropicSheet(10e6, 0.3, 1e-3).stiffness()
    assert np.allclose(transformed_stiffness(Q, 0.61), Q, rtol=1e-12, atol=1e-6)
    q90 = FibreLayer(800e6, 1e6, 90.0, 1e-3).stiffness()
    assert q90[1, 1] == pytest.approx(800e6) and abs(q90[0, 0]) < 1e-6 * 800e6
    A = BIAS.membrane_stiffness()
    assert abs(A[0, 2]) < 1e-9 * A[0, 0] and abs(A[1, 2]) < 1e-9 * A[0, 0]
    # cords at 35 deg from axis 1: cos^4 share on 11
    c, s = np.cos(np.radians(35)), np.sin(np.radians(35))
    Ec = 2 * 0.7e-3 * 600e6
    Gc = 2 * 0.7e-3 * 2e6
    assert A[0, 0] - 0.5e-3 * 5e6 / (1 - 0.46**2) == pytest.approx(Ec * c**4 + 4 * Gc * s**2 * c**2)


@pytest.mark.parametrize("laminate", [CARCASS, BIAS], ids=["cross-ply", "bias"])
def test_patch_test_uniform_membrane_strain_in_a_tilted_plane(laminate):
    """Patch test: a distorted triangulated plate in an oblique plane, moved by a uniform
    in-plane stretch/shear followed by a 3-D rotation, has the same membrane force resultant
    ``N = A : E`` (second Piola-Kirchhoff, reference frame) in every element and zero net
    force on interior nodes."""
    X2, conn, inner = plate_mesh(4, seed=3)
    Q0 = rotation([1, 1, 0.3], 0.8)
    X = X2 @ Q0.T
    e1 = Q0 @ np.array([1.0, 0.0, 0.0])  # element axis 1 = plate x axis
    G = np.array([[1.04, 0.01, 0], [0.02, 0.97, 0], [0, 0, 1.0]])  # in-plane map
    x = (X2 @ G.T) @ rotation([0.2, -1, 0.5], 1.1).T @ Q0.T + 0.1
    mem = MembraneSet(X, conn, [laminate], direction=e1)
    f = np.zeros_like(X)
    mem.add_internal_forces(x, f)
    E = 0.5 * (G[:2, :2].T @ G[:2, :2] - np.eye(2))
    N_exact = laminate.membrane_stiffness() @ np.array([E[0, 0], E[1, 1], 2 * E[0, 1]])
    # recover N from the per-element energies: energy = A0/2 E.N
    assert np.allclose(mem.energy / mem.area0, 0.5 * N_exact @ [E[0, 0], E[1, 1], 2 * E[0, 1]],
                       rtol=1e-10)
    scale = np.abs(f[~inner]).max()
    assert scale > 1.0
    assert np.abs(f[inner]).max() < 1e-9 * scale


def test_numba_membrane_forces_equal_numpy_reference():
    """Kernel + gather equal an independent NumPy reference (frames and shape functions by
    ``np.linalg.inv``, ``np.add.at`` scatter) on a randomly deformed curved patch."""
    X2, conn, _ = plate_mesh(3, seed=4)
    X = X2.copy()
    X[:, 2] = 0.2 * np.sin(2 * X[:, 0]) * np.cos(X[:, 1])  # curved reference surface
    rng = np.random.default_rng(8)
    x = X * 1.02 + 0.003 * rng.standard_normal(X.shape)
    d = np.array([0.3, 1.0, 0.0])
    mem = MembraneSet(X, conn, [BIAS], direction=d)
    f = np.zeros_like(X)
    e = mem.add_internal_forces(x, f)
    f_ref, e_ref = tri_internal_forces(X, x, conn, d, BIAS.membrane_stiffness())
    assert np.allclose(f, f_ref, rtol=1e-10, atol=1e-10 * np.abs(f_ref).max())
    assert e == pytest.approx(e_ref, rel=1e-10)


def test_membrane_force_is_gradient_of_stored_energy():
    """``f_int = dE/dx`` by central differences (relative 1e-6)."""
    X2, conn, _ = plate_mesh(2, seed=5)
    rng = np.random.default_rng(9)
    x = X2 * 1.01 + 1e-3 * rng.standard_normal(X2.shape)
    mem = MembraneSet(X2, conn, [BIAS], direction=[1, 0, 0])
    f = np.zeros_like(x)
    mem.add_internal_forces(x, f)
    fd = np.zeros_like(x)
    h = 1e-7
    for n in range(x.shape[0]):
        for i in range(3):
            xp, xm = x.copy(), x.copy()
            xp[n, i] += h
            xm[n, i] -= h
            fd[n, i] = (mem.add_internal_forces(xp, np.zeros_like(x))
                        - mem.add_internal_forces(xm, np.zeros_like(x))) / (2 * h)
    assert np.allclose(f, fd, rtol=0, atol=1e-6 * np.abs(f).max())


def sphere_mesh(n_theta=12, n_phi=24, radius=0.3):
    """Closed triangulated sphere (poles + latitude rings), faces oriented outwards."""
    pts = [[0, 0, radius]]
    for i in range(1, n_theta):
        th = np.pi * i / n_theta
        for j in range(n_phi):
            ph = 2 * np.pi * j / n_phi
            pts.append([radius * np.sin(th) * np.cos(ph), radius * np.sin(th) * np.sin(ph),
                        radius * np.cos(th)])
    pts.append([0, 0, -radius])
    pts = np.array(pts)
    ring = lambda i, j: 1 + (i - 1) * n_phi + (j % n_phi)  # noqa: E731
    tris = [[0, ring(1, j), ring(1, j + 1)] for j in range(n_phi)]
    for i in range(1, n_theta - 1):
        for j in range(n_phi):
            a, b, c, d = ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)
            tris += [[a, b, c], [a, c, d]]
    s = len(pts) - 1
    tris += [[s, ring(n_theta - 1, j + 1), ring(n_theta - 1, j)] for j in range(n_phi)]
    return pts, np.array(tris)


def test_pressure_on_closed_surface_is_self_equilibrated_with_virtual_work_p_dV():
    """A uniform pressure on any closed surface has zero resultant force and moment, and its
    virtual work on a uniform dilation ``dx = eps x`` is ``p dV = 3 eps p V``, so
    ``sum_a f_a . x_a = 3 p V`` exactly for the faceted volume."""
    X, faces = sphere_mesh()
    rng = np.random.default_rng(1)
    x = X * np.array([1.0, 1.3, 0.8]) + 0.005 * rng.standard_normal(X.shape)
    ps = PressureSet(len(X), faces)
    f = np.zeros_like(x)
    p = 193e3
    ps.add_forces(x, p, f)
    V = ps.enclosed_volume(x)
    assert V > 0
    assert np.abs(f.sum(axis=0)).max() < 1e-9 * np.abs(f).sum()
    assert np.abs(np.cross(x, f).sum(axis=0)).max() < 1e-9 * np.abs(f).sum()
    assert np.einsum("ij,ij->", f, x) == pytest.approx(3 * p * V, rel=1e-12)

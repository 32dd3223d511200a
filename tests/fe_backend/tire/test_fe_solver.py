"""Explicit solver: energy conservation, inflated torus against shell theory, rigid body,
mass scaling, instability stop."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend.tire.elements import HexSet, MembraneSet, PressureSet
from fe_backend.tire.materials import FibreLayer, IsotropicSheet, Laminate, MooneyRivlin
from fe_backend.tire.solver import (ExplicitModel, ExplicitSolver, InstabilityError, RigidBody,
                                    smooth_ramp)
from .test_fe_hex import box_mesh

RUBBER = MooneyRivlin(0.3e6, 0.1e6, 0.45, 1100.0, "soft rubber")


def cylinder_mesh(R=0.2, L=0.6, n_theta=48, n_z=12):
    """Triangulated open tube, faces oriented outwards; returns nodes, faces and the hoop
    direction of each face."""
    th = 2 * np.pi * np.arange(n_theta) / n_theta
    z = np.linspace(0.0, L, n_z + 1)
    T, Z = np.meshgrid(th, z, indexing="ij")
    X = np.column_stack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), Z.ravel()])
    idx = np.arange(X.shape[0]).reshape(n_theta, n_z + 1)
    faces = []
    for i in range(n_theta):
        for j in range(n_z):
            a0, a1 = idx[i, j], idx[(i + 1) % n_theta, j]
            b0, b1 = idx[i, j + 1], idx[(i + 1) % n_theta, j + 1]
            faces += [[a0, a1, b1], [a0, b1, b0]] if (i + j) % 2 else [[a0, a1, b0], [a1, b1, b0]]
    faces = np.array(faces)
    c = X[faces].mean(axis=1)
    hoop = np.column_stack([-c[:, 1], c[:, 0], np.zeros(len(c))])
    return X, faces, hoop


def test_pressurised_closed_cylinder_membrane_stresses_match_thin_shell_theory():
    """Thin-walled closed cylinder (radius R, internal pressure p): hoop resultant
    ``N_theta = p R`` and axial (meridional) resultant ``N_z = p R / 2`` (Timoshenko and
    Woinowsky-Krieger 1959, sec. 124), whatever the wall material. A tube of the sidewall
    carcass card (Table 3-2: parent sheet 800 MPa, two cord layers 800 MPa, here at 30 and
    120 deg to the hoop, so the laminate has extension-shear coupling A16 != 0; 1 mm per
    layer assumed) carries a ramped follower pressure of 193 kPa on its wall and the end-cap
    thrust ``p pi r^2`` on its end rings (r the current ring radius); it is relaxed with
    mass-proportional damping. Every element's Cauchy resultants agree with the theory on the
    deformed radius within 2 %, and the energy balance of the run (external work = kinetic +
    stored + damped) closes within 2 %."""
    R, L, p = 0.2, 0.6, 193e3
    X, faces, hoop = cylinder_mesh(R, L)
    lam = Laminate((IsotropicSheet(800e6, 0.46, 1e-3), FibreLayer(800e6, 1e6, 30.0, 1e-3),
                    FibreLayer(800e6, 1e6, 120.0, 1e-3)), 1650.0)
    mem = MembraneSet(X, faces, [lam], direction=hoop)
    pressure = smooth_ramp(p, 6e-3)
    ends = [np.where(X[:, 2] < 1e-9)[0], np.where(X[:, 2] > L - 1e-9)[0]]

    def end_thrust(t, x, f_ext):
        for sign, ring in zip((-1.0, 1.0), ends):
            r = np.hypot(x[ring, 0], x[ring, 1]).mean()
            f_ext[ring, 2] += sign * pressure(t) * np.pi * r**2 / len(ring)

    model = ExplicitModel(X=X, element_sets=[mem], pressure_faces=PressureSet(len(X), faces),
                          pressure_Pa=pressure, nodal_load=end_thrust,
                          alpha_per_s=np.full(len(X), 3e3))
    nrm = np.cross(X[faces[:, 1]] - X[faces[:, 0]], X[faces[:, 2]] - X[faces[:, 0]])
    assert np.all(np.einsum("ij,ij->i", nrm, X[faces].mean(axis=1) * [1, 1, 0]) > 0)  # outwards
    solver = ExplicitSolver(model)
    res = solver.run(16e-3)
    assert res.max_energy_balance_error < 0.02
    assert res.history["kinetic_J"][-1] < 1e-6 * res.history["internal_J"][-1]  # at rest
    n = mem.resultants(solver.x)
    r = np.hypot(solver.x[:, 0], solver.x[:, 1]).mean()
    assert 0.01 < r / R - 1 < 0.05  # a few per cent strain, as in tire cords
    assert np.allclose(n[:, 0], p * r, rtol=0.02)
    assert np.allclose(n[:, 1], p * r / 2, rtol=0.02)
    assert np.abs(n[:, 2]).max() < 0.02 * p * r


def test_undamped_free_vibration_conserves_energy():
    """Undamped central difference conserves energy for a linear-ish free vibration:
    a rubber cantilever (4x1x1 hexahedra, 0.2 x 0.05 x 0.05 m, one end held) released with a
    bending velocity field keeps KE + stored energy within 1 % of its initial kinetic energy
    over several periods (no external work, no damping)."""
    X, conn, _ = box_mesh(8, 2, 2, size=(0.2, 0.05, 0.05))
    hexes = HexSet(X, conn, [RUBBER], hourglass=0.1)
    fixed = np.zeros((len(X), 3), bool)
    fixed[X[:, 0] < 1e-9] = True
    model = ExplicitModel(X=X, element_sets=[hexes], fixed=fixed)
    solver = ExplicitSolver(model)
    xi = X[:, 0] / 0.2
    solver.v[:, 2] = 0.5 * (xi**2) * ~fixed[:, 2]  # m/s, root at rest
    solver.v[:, 1] = 0.2 * xi * ~fixed[:, 1]
    e0 = 0.5 * np.sum(solver.mass[:, None] * solver.v**2)
    res = solver.run(0.1, output_interval_s=1e-3)
    h = res.history
    total = h["kinetic_J"] + h["internal_J"]
    assert h["internal_J"].max() > 0.5 * e0  # energy really exchanged between KE and strain
    assert np.abs(total - e0).max() < 0.01 * e0
    assert res.max_energy_balance_error < 0.01


def test_rigid_body_falls_and_spins_as_newton_euler_predict():
    """A rigid body carrying a small rubber block (tied) under gravity falls as ``g t^2 / 2``,
    and a free spin about a principal axis keeps its angular velocity; energy balance closes
    within 1e-3."""
    X, conn, _ = box_mesh(1, 1, 1, size=(0.1, 0.1, 0.1))
    hexes = HexSet(X, conn, [RUBBER])
    body = RigidBody(nodes=np.arange(8), mass_kg=10.0, inertia_kg_m2=np.diag([1.0, 2.0, 3.0]),
                     centre_m=[0.05, 0.05, 0.05])
    g = np.array([0.0, 0.0, -9.81])
    model = ExplicitModel(X=X, element_sets=[hexes], gravity_m_per_s2=g, body=body)
    solver = ExplicitSolver(model, dt_s=2e-4)
    solver.body_w[:] = [0.0, 0.0, 5.0]
    solver.body_L[:] = solver.body_inertia0 @ solver.body_w
    res = solver.run(0.3)
    z = res.history["rim_z_m"]
    t = res.history["t_s"]
    assert z[-1] - 0.05 == pytest.approx(-0.5 * 9.81 * t[-1] ** 2, rel=1e-3)
    assert res.history["rim_wz_rad_per_s"][-1] == pytest.approx(5.0, rel=1e-9)
    assert res.history["rim_rz_rad"][-1] == pytest.approx(5.0 * t[-1], rel=1e-6)
    assert res.max_energy_balance_error < 1e-3


def test_mass_scaling_reaches_target_step_and_reports_added_mass():
    """Mass scaling to a target step raises the density of the elements whose stable step is
    too short by (dt_target / dt_e)^2; the solver uses the target and reports the added mass."""
    X, conn, _ = box_mesh(2, 1, 1, size=(0.02, 0.01, 0.01))
    hexes = HexSet(X, conn, [RUBBER])
    model = ExplicitModel(X=X, element_sets=[hexes])
    base = ExplicitSolver(model)
    target = 4 * base.dt
    scaled = ExplicitSolver(model, target_dt_s=target, dt_s=target)
    assert scaled.dt == pytest.approx(target)
    assert scaled.mass_scaling["added_mass_fraction"] == pytest.approx(15.0, rel=1e-9)
    assert 0.8 * hexes.element_dt().min() == pytest.approx(target)


def test_unstable_run_stops_early_with_a_clear_error():
    """A step three times the stable limit diverges; the solver stops early with
    InstabilityError instead of running to the end with garbage."""
    X, conn, _ = box_mesh(4, 1, 1, size=(0.1, 0.025, 0.025))
    hexes = HexSet(X, conn, [RUBBER])
    fixed = np.zeros((len(X), 3), bool)
    fixed[X[:, 0] < 1e-9] = True
    solver = ExplicitSolver(ExplicitModel(X=X, element_sets=[hexes], fixed=fixed))
    solver.dt *= 3.0
    solver.v[:, 2] = 0.1 * X[:, 0] / 0.1
    t_end = 2000 * solver.dt
    with pytest.raises(InstabilityError, match="unstable|NaN|inverted"):
        solver.run(t_end, check_every=10)
    assert solver.t < 0.5 * t_end


def test_dt_above_stable_limit_is_refused():
    X, conn, _ = box_mesh(1, 1, 1, size=(0.01, 0.01, 0.01))
    model = ExplicitModel(X=X, element_sets=[HexSet(X, conn, [RUBBER])])
    with pytest.raises(ValueError, match="stable step"):
        ExplicitSolver(model, dt_s=1.0)

"""Penalty contact with Coulomb friction on analytic rigid surfaces, and the soil coupling
adapter."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend.contact import (NodalForceCoupling, PenaltyParameters, RigidPlane, RotatingDrum,
                                SurfaceInteraction, stable_penalty)
from fe_backend.tire.elements import HexSet
from fe_backend.tire.materials import MooneyRivlin
from fe_backend.tire.solver import ExplicitModel, ExplicitSolver
from .test_fe_hex import box_mesh

STIFF_RUBBER = MooneyRivlin(2.0e6, 0.5e6, 0.45, 1200.0)


def block_on_plane(normal, friction, alpha=0.0, zeta=0.3):
    X, conn, _ = box_mesh(2, 2, 1, size=(0.1, 0.1, 0.05))
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    # rotate the block so that its bottom face lies on the plane through the origin
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, n)
    s, c = np.linalg.norm(v), z @ n
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    R = np.eye(3) + K + K @ K * ((1 - c) / s**2 if s > 0 else 0.0)
    Xr = (X + [0, 0, 1e-4]) @ R.T
    hexes = HexSet(Xr, conn, [STIFF_RUBBER])
    bottom = np.where(X[:, 2] < 1e-9)[0]
    model = ExplicitModel(X=Xr, element_sets=[hexes], gravity_m_per_s2=np.array([0, 0, -9.81]),
                          alpha_per_s=np.full(len(X), alpha))
    probe = ExplicitSolver(model)
    k = stable_penalty(probe.mass[bottom], probe.dt)
    plane = RigidPlane(bottom, PenaltyParameters(k, probe.mass[bottom], zeta=zeta),
                       friction=friction, point_m=(0, 0, 0), normal=n)
    model.contacts = [plane]
    return model, plane, hexes


def test_block_resting_on_ground_carries_its_weight():
    """A rubber block dropped 0.1 mm onto flat rigid ground settles (nodal damping) with a
    total contact force equal to its weight m g within 0.5 %, a penetration far below its
    size, and an energy balance (gravity work = kinetic + stored + damped + contact) closing
    within 2 %."""
    model, plane, hexes = block_on_plane([0, 0, 1], friction=0.8, alpha=200.0)
    solver = ExplicitSolver(model)
    res = solver.run(0.15)
    weight = solver.physical_mass.sum() * 9.81
    assert plane.force_on_tire()[2] == pytest.approx(weight, rel=5e-3)
    assert abs(plane.force_on_tire()[0]) < 1e-3 * weight
    assert -plane.gap.min() < 1e-4
    assert res.max_energy_balance_error < 0.02


@pytest.mark.parametrize("mu", [0.2, 0.35])
def test_block_slides_down_an_incline_at_coulomb_acceleration(mu):
    """On a rigid plane inclined at 30 deg, with mu < tan 30 deg = 0.577 the block slides
    with ``a = g (sin 30 - mu cos 30)`` (rigid-block Coulomb sliding), within 2 %."""
    th = np.radians(30)
    normal = [np.sin(th), 0.0, np.cos(th)]
    model, plane, hexes = block_on_plane(normal, friction=mu)
    solver = ExplicitSolver(model)
    m = solver.mass

    def com_velocity(s):
        return (m[:, None] * s.v).sum(0) / m.sum()

    solver.run(0.02)
    v1, t1 = com_velocity(solver), solver.t
    res = solver.run(0.06)
    v2, t2 = com_velocity(solver), solver.t
    down = np.array([-np.cos(th), 0, np.sin(th)])  # down-slope
    down = -down if down[2] > 0 else down
    a = (v2 - v1) @ down / (t2 - t1)
    assert a == pytest.approx(9.81 * (np.sin(th) - mu * np.cos(th)), rel=0.02)
    assert res.max_energy_balance_error < 0.02


def test_block_sticks_when_friction_exceeds_the_slope():
    """With mu = 0.8 > tan 30 deg the block stays put: down-slope velocity below 1 mm/s after
    settling, the friction force equals m g sin 30 deg within 2 %."""
    th = np.radians(30)
    model, plane, hexes = block_on_plane([np.sin(th), 0.0, np.cos(th)], friction=0.8, alpha=200)
    solver = ExplicitSolver(model)
    solver.run(0.1)
    m = solver.mass
    vcom = (m[:, None] * solver.v).sum(0) / m.sum()
    assert np.linalg.norm(vcom) < 1e-3
    f = plane.force_on_tire()
    n = np.array([np.sin(th), 0.0, np.cos(th)])
    ft = f - (f @ n) * n
    assert np.linalg.norm(ft) == pytest.approx(solver.physical_mass.sum() * 9.81 * np.sin(th),
                                               rel=0.02)


def test_drum_and_cleat_geometry_and_friction_direction():
    """A node 1 mm inside the drum surface at the top feels the penalty force along +z; on a
    drum spinning with omega > 0 (top surface moving towards +x) sliding friction drags it
    towards +x with magnitude mu f_n. A node 1 mm inside the cleat (radius 15 mm) straight
    above its centre feels the cleat's normal (+z), not the drum's."""
    x = np.array([[0.0, 0.0, 2.5 - 1e-3], [2.5 * np.sin(0.3), 0.0, 2.5 * np.cos(0.3) + 0.014]])
    v = np.zeros_like(x)
    pen = PenaltyParameters(np.full(2, 1e6), np.full(2, 1.0), zeta=0.0, k_t_ratio=1e-3)
    drum = RotatingDrum(np.array([0, 1]), pen, friction=0.5, centre_m=(0, 0, 0), radius_m=2.5,
                        omega_rad_per_s=1.0, cleat_radius_m=0.015, cleat_angle0_rad=0.3)
    f = np.zeros_like(x)
    drum.add_forces(x, v, 0.0, 1.0, f)  # dt = 1 s: the tangential trial force saturates
    assert f[0, 2] == pytest.approx(1e3, rel=1e-9)
    assert f[0, 0] == pytest.approx(0.5e3, rel=1e-6)
    # node 1 sits 14 mm straight above the cleat centre: the cleat normal there is +z
    assert drum.gap[1] == pytest.approx(-1e-3, abs=1e-9)
    assert f[1, 2] == pytest.approx(1e3, rel=1e-6)
    assert abs(f[1, 0]) == pytest.approx(0.5e3, rel=1e-6)


def test_soil_coupling_adapter_subcycles_and_satisfies_the_protocol():
    """The adapter calls the soil every k tire steps with dt_soil = k dt and holds its
    forces in between; wrong force shapes are refused."""
    calls = []

    def soil(xn, vn, t, dt):
        calls.append(dt)
        return np.tile([0.0, 0.0, 1.0], (len(xn), 1)) * (1 + len(calls)), 0.0

    c = NodalForceCoupling(np.array([1, 3]), soil, every=3)
    assert isinstance(c, SurfaceInteraction)
    f = np.zeros((5, 3))
    for step in range(6):
        c.add_forces(np.zeros((5, 3)), np.zeros((5, 3)), step * 1e-5, 1e-5, f)
    assert calls == pytest.approx([3e-5, 3e-5], rel=1e-12)
    assert f[1, 2] == pytest.approx(3 * 2 + 3 * 3) and f[0, 2] == 0.0
    bad = NodalForceCoupling(np.array([1]), lambda *a: (np.zeros(3), 0.0))
    with pytest.raises(ValueError, match="shape"):
        bad.add_forces(np.zeros((5, 3)), np.zeros((5, 3)), 0.0, 1e-5, f)

"""Tractor model: Ackermann steering, driveline split, oscillating front axle with stops."""

import math

import numpy as np
import pytest

from vehicle import _kernels as K
from vehicle.build import TractorParams
from vehicle.sim import TractorSim


@pytest.fixture(scope="module")
def sim():
    return TractorSim()


def test_ackermann_geometry(sim):
    """For a single-track angle delta the kernel sets cot(d_right) - cot(d_left) = t / L (left
    turn: the left wheel is inner) and the mean of the cotangents equals cot(delta); the knuckles
    follow the servo within 2 % after 1 s at rest."""
    m, d = sim.model, sim.data
    sim.place(0.0)
    sim.set_steer(0.25)
    sim.step(1000)
    dl = d.ctrl[m.actuator("steer_fl").id]
    dr = d.ctrl[m.actuator("steer_fr").id]
    t, L = sim.params.track_front_m, sim.params.wheelbase_m
    assert dl > dr > 0
    assert 1 / math.tan(dr) - 1 / math.tan(dl) == pytest.approx(t / L, rel=1e-12)
    assert 0.5 * (1 / math.tan(dl) + 1 / math.tan(dr)) == pytest.approx(1 / math.tan(0.25))
    assert d.qpos[m.joint("steer_fl").qposadr[0]] == pytest.approx(dl, rel=0.02)
    assert d.qpos[m.joint("steer_fr").qposadr[0]] == pytest.approx(dr, rel=0.02)
    sim.set_steer(0.0)


@pytest.mark.parametrize("drive, front, rear", [("4WD", 500.0, 500.0), ("2WD", 0.0, 1000.0)])
def test_driveline_split(drive, front, rear):
    """Open differentials: the total torque is split equally over the driven wheels; 2WD drives
    only the rear axle."""
    s = TractorSim(TractorParams(drive=drive))
    s.set_drive_torque(2000.0)
    s.step(2)
    ctrl = s.data.ctrl[s.wi[:, K.WI_MOTOR]]
    np.testing.assert_allclose(ctrl, [front, front, rear, rear])
    assert np.all(s.wheel_torques() == ctrl)


def test_front_axle_oscillation_stops():
    """A roll torque of 15 kN m on the front axle turns it about its pivot until the stop at
    +-8 deg holds it (MuJoCo joint limit, soft constraint: within 0.5 deg)."""
    s = TractorSim()
    m, d = s.model, s.data
    axle = m.body("front_axle").id
    q = m.joint("oscillation").qposadr[0]
    for sign in (1.0, -1.0):
        s.place(0.0)
        d.xfrc_applied[axle, 3] = sign * 1.5e4
        s.step(1500)
        assert abs(math.degrees(d.qpos[q])) == pytest.approx(8.0, abs=0.5)
        assert np.sign(d.qpos[q]) == sign
    d.xfrc_applied[axle, :] = 0.0
    assert np.all(np.isfinite(d.qpos))

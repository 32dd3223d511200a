"""A standing tire with every rim DOF free is stable: no mode of the linearised model grows.

Rolling resistance is a moment on the belt signed by the belt's spin, so its power
``M_rr omega_b`` is never positive and it cannot feed a mode. (Signed by the spindle speed
instead, its regularisation through zero speed made the belt wind-up mode grow at
+44.6 1/s.)
"""

import warnings

import numpy as np
import pytest

from rigidring import linear
from rigidring.model import RigidRingModel
from rigidring.reference import hlfs


@pytest.fixture(scope="module")
def params():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return hlfs().params(6000.0, 193e3)


def test_standing_wheel_with_free_rim_has_no_growing_mode(params):
    model = RigidRingModel(params, rim="free")
    x0, u0 = model.steady_state(6000.0)
    eig = np.linalg.eigvals(linear.linearize(model, x0, u0).A)
    assert eig.real.max() < 1e-6


def test_perturbed_standing_wheel_settles(params):
    """A 1 mrad wind-up kick decays: the belt spin after 1 s is far below its initial rate."""
    model = RigidRingModel(params, rim="free")
    x0, u0 = model.steady_state(6000.0)
    x = x0.copy()
    x[model.states.index("omega_b_rad_per_s")] += 1.0
    sim = model.simulate(1.0, x, u0, dt_s=1e-4)
    w = sim["omega_b_rad_per_s"]
    assert np.all(np.isfinite(w))
    assert np.abs(w[-100:]).max() < 0.05 * np.abs(w[:100]).max()

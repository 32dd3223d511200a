"""Parked tractor on rigid level ground: statics and the bounce/pitch modes."""

import mujoco
import numpy as np
import pytest

from vehicle import _kernels as K
from vehicle.linear import bounce_pitch_modes
from vehicle.sim import TractorSim


@pytest.fixture(scope="module")
def parked():
    sim = TractorSim()
    sim.step(3000)
    return sim


def test_static_axle_loads_equal_statics(parked):
    """Rigid-body statics: the front axle carries W (x_G - x_r) / (x_f - x_r), the rear the rest,
    with W the weight of the whole compiled model and x_G its centre of mass. The tire normal
    forces of the kernel, summed per axle, must equal these within 1 %."""
    Ff, Fr = parked.static_axle_loads()
    Fz = parked.wo[:, K.O_FZ]
    assert Fz[0] + Fz[1] == pytest.approx(Ff, rel=0.01)
    assert Fz[2] + Fz[3] == pytest.approx(Fr, rel=0.01)
    assert Fz.sum() == pytest.approx(parked.total_mass_kg() * 9.81, rel=1e-3)


def test_tire_deflection_is_load_over_k_tot(parked):
    """Each tire is the sidewall spring k_bz in series with the residual spring k_vr
    (k_tot = k_bz k_vr / (k_bz + k_vr)); its deflection, the unloaded radius minus the height of
    the rim centre above the ground, must equal F_z / k_tot at the table values for that load,
    within 2 % (the belt's own weight, m_b g / k_bz, is a 0.3 % correction)."""
    m, d = parked.model, parked.data
    front, rear = parked.tire_sets
    for w, name in enumerate(("fl", "fr", "rl", "rr")):
        tire = (front if w < 2 else rear)
        Fz = parked.wo[w, K.O_FZ]
        ip = tire.at(Fz).in_plane
        defl = ip.R - d.xpos[m.body(f"rim_{name}").id, 2]
        assert defl == pytest.approx(Fz / ip.k_tot, rel=0.02), name


def _modal_start(sim, q0, shape, amplitude_m=0.005):
    d = sim.data
    d.qpos[:] = q0
    d.qvel[:] = 0.0
    sc = amplitude_m / max(abs(shape[1]), abs(shape[2]))
    d.qpos[0] += sc * shape[0]
    d.qpos[2] += sc * shape[1]
    th = sc * shape[2]
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, q0[3:7].copy(), np.array([np.cos(th / 2), 0, np.sin(th / 2), 0]))
    d.qpos[3:7] = out
    mujoco.mj_forward(sim.model, d)


def _frequency(t, sig):
    sig = sig - sig.mean()
    i = np.where(np.diff(np.sign(sig)) != 0)[0]
    tz = t[i] - sig[i] * (t[i + 1] - t[i]) / (sig[i + 1] - sig[i])
    return 1.0 / (2.0 * np.mean(np.diff(tz[1:])))


def test_bounce_and_pitch_frequencies_match_linear_model(parked):
    """Free vibration of the parked tractor started in each mode shape of the linear 11-DOF
    pitch-plane model (python-control, vehicle.linear): the MuJoCo response's frequency
    (zero crossings of heave for the bounce mode, of pitch for the pitch mode, over 3 s) equals
    the linear model's damped frequency within 3 %."""
    modes = bounce_pitch_modes(parked)
    q0 = parked.data.qpos.copy()
    n = 3000
    t = np.arange(1, n + 1) * parked.model.opt.timestep
    for mode in modes:
        _modal_start(parked, q0, mode["shape"])
        z = np.empty(n)
        p = np.empty(n)
        for i in range(n):
            parked.step(1)
            z[i] = parked.data.qpos[2]
            q = parked.data.qpos[3:7]
            p[i] = 2 * np.arctan2(q[2], q[0])
        f = _frequency(t, z if mode["name"] == "bounce" else p)
        assert f == pytest.approx(mode["f_Hz"], rel=0.03), mode["name"]
        assert 1.0 < mode["f_Hz"] < 10.0
    assert {m["name"] for m in modes} == {"bounce", "pitch"}

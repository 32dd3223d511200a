"""Parked tractor on rigid level ground: statics and the bounce/pitch modes."""

import mujoco
import numpy as np
import pytest

from vehicle import _kernels as K
from vehicle.build import TractorParams
from vehicle.linear import bounce_pitch_modes
from vehicle.sim import TractorSim


@pytest.fixture(scope="module", params=[193e3, 103e3, 275e3], ids=["193kPa", "103kPa", "275kPa"])
def parked(request):
    sim = TractorSim(TractorParams(pressure_Pa=request.param))
    # 6 s: the slow surge-pitch motion of the free-rolling tractor has died out
    sim.step(6000)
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
    (k_tot = k_bz k_vr / (k_bz + k_vr)), as in a static stiffness test: the wheel load L on the
    rim (the contact force F_z less the belt weight m_b g) deflects the tire, from its unloaded
    state resting on the ground (belt weight on k_vr only), by L / k_tot at the table values for
    that load; the deflection is measured as R minus the height of the rim centre minus the
    resting deflection m_b g / k_vr. Within 2 %."""
    m, d = parked.model, parked.data
    front, rear = parked.tire_sets
    for w, name in enumerate(("fl", "fr", "rl", "rr")):
        tire = (front if w < 2 else rear)
        Fz = parked.wo[w, K.O_FZ]
        ip = tire.at(Fz).in_plane
        load = Fz - ip.m_b * 9.81
        defl = ip.R - d.xpos[m.body(f"rim_{name}").id, 2] - ip.m_b * 9.81 / ip.k_vr
        assert defl == pytest.approx(load / ip.k_tot, rel=0.02), name


def _modal_start(sim, q0, shape, amplitude_m=0.001):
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
    """Free vibration of the parked tractor started by displacing the chassis (surge, heave,
    pitch) along each of the two lowest chassis modes of the linear 11-DOF pitch-plane model
    (python-control, vehicle.linear). The same initial condition is given to the linear model
    (control.initial_response; rim and belt spins turn with the chassis pitch, the sidewall
    coordinates start at their static values) and to MuJoCo; the frequency of the heave
    (bounce start) or pitch (pitch start) response, from its zero crossings over 3 s, agrees
    within 3 %. Where the mode is lightly damped this is the mode's frequency (checked at
    193 kPa: within 3 % of the eigenvalue)."""
    import control

    from vehicle.linear import STATES, pitch_plane_ss

    modes = bounce_pitch_modes(parked)
    sys = pitch_plane_ss(parked)
    q0 = parked.data.qpos.copy()
    n = 3000
    dt = parked.model.opt.timestep
    t = np.arange(1, n + 1) * dt
    nq = len(STATES)
    for mode in modes:
        sh = mode["shape"]
        amp = 0.001 / max(abs(sh[1]), abs(sh[2]))
        _modal_start(parked, q0, sh)
        z = np.empty(n)
        p = np.empty(n)
        for i in range(n):
            parked.step(1)
            z[i] = parked.data.qpos[2]
            q = parked.data.qpos[3:7]
            p[i] = 2 * np.arctan2(q[2], q[0])
        x0 = np.zeros(2 * nq)
        x0[0], x0[1], x0[2] = amp * sh[0], amp * sh[1], amp * sh[2]
        for k in ("phia_f", "phib_f", "phia_r", "phib_r"):
            x0[STATES.index(k)] = amp * sh[2]
        resp = control.initial_response(sys, timepts=np.concatenate([[0.0], t]), initial_state=x0)
        y = np.asarray(resp.outputs)[:, 1:]
        if mode["name"] == "bounce":
            f_mj, f_lin = _frequency(t, z), _frequency(t, y[0])
        else:
            f_mj, f_lin = _frequency(t, p), _frequency(t, y[1])
        assert f_mj == pytest.approx(f_lin, rel=0.03), mode["name"]
        if mode["zeta"] < 0.05:
            assert f_mj == pytest.approx(mode["f_Hz"], rel=0.03), mode["name"]
        assert 1.0 < mode["f_Hz"] < 10.0
    assert {m["name"] for m in modes} == {"bounce", "pitch"}

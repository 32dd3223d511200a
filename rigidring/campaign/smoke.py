"""The ``rigid-ring-smoke`` virtual tests: the rigid-ring model stands in for the FE/SPH rigs.

Until the FE tire and SPH soil rigs land, the campaign machinery (store, resume, distribution,
identification, tables) is exercised end to end on these tests. Each one simulates the
rigid-ring model (:class:`rigidring.model.RigidRingModel`, compiled RK4) with the tire's
reference parameters at the task's operating condition, adds seeded Gaussian measurement noise
and returns a :class:`rigidring.records.Record` that :mod:`identify.procedures` reads like a
measured one. Identification must then recover the parameters the model was given: the smoke
campaign is a closed-loop check of the whole chain.

========================  =========================================================  ============
function                  test (rim fixed unless stated)                              identifies
========================  =========================================================  ============
vertical_ramp             rim pushed down at constant speed onto rigid ground; contact  k_tot
                          force against rim travel from first contact (Eq. 6-1)
vertical_free_decay       standing at the load, belt released from a vertical offset;  f, zeta of
                          spindle force decay (belt on sidewall and residual springs)  the mode
rotational_step_release   tire lifted; moment on the belt held, then released          k_btheta,
                          (hold: static equilibrium M / k_btheta; decay simulated)     zeta, omega_n
translational_step_       tire lifted; lateral force on the belt held, then released   k_by, zeta,
release                   (hold: F / k_by; decay simulated)                            omega_n
========================  =========================================================  ============

Every function takes the task's inputs (``tire``, ``condition`` with ``load_N`` and
``pressure_Pa``, ``rig`` settings with units in their keys, ``seed``) and is named in a preset by
its dotted name (``"rigidring.campaign.smoke:vertical_ramp"``).

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, ch. 6 (the virtual tests these mimic).
"""

from __future__ import annotations

import math
import warnings
from typing import Mapping

import numpy as np

from ..records import Record

__all__ = ["tire_params", "masses", "vertical_ramp", "vertical_free_decay",
           "rotational_step_release", "translational_step_release",
           "identify_vertical_free_decay", "TIRES"]

#: Tire name -> dotted name of a function returning its reference data set (``.params``).
TIRES = {"hlfs": "rigidring.reference:hlfs"}


def tire_params(tire: str, load_N: float, pressure_Pa: float):
    """Reference :class:`rigidring.params.TireParams` of ``tire`` on rigid ground."""
    from .tasks import resolve

    if tire not in TIRES:
        raise ValueError(f"tire: unknown {tire!r}; known: {', '.join(sorted(TIRES))}")
    with warnings.catch_warnings():
        # the HLFS loader announces its unit reinterpretations once; they do not matter here
        warnings.simplefilter("ignore")
        return resolve(TIRES[tire])().params(float(load_N), float(pressure_Pa), ground="rigid")


def masses(tire: str, load_N: float, pressure_Pa: float) -> dict:
    """Masses and inertias of the oscillating bodies in the smoke tests (kg, kg m^2), keyed as
    ``identify.derive.MASSES``: the rim is fixed, so the belt alone oscillates in every test
    (``m_translational`` is the belt mass ``m_b``)."""
    p = tire_params(tire, load_N, pressure_Pa)
    ip, op = p.in_plane, p.out_of_plane
    return {"m_b": ip.m_b, "m_a": ip.m_a, "m_wheel": ip.m_a + ip.m_b, "m_translational": ip.m_b,
            "I_by": ip.I_by, "I_bx": op.I_bx}


def _rng(task: Mapping) -> np.random.Generator:
    return np.random.default_rng(int(task["seed"]))


def _rig(task: Mapping, key: str) -> float:
    try:
        return float(task["rig"][key])
    except KeyError:
        raise ValueError(f"rig: missing {key!r} for {task.get('kind')!r}") from None


def _cond(task: Mapping) -> tuple[float, float]:
    c = task["condition"]
    return float(c["load_N"]), float(c["pressure_Pa"])


def _lifted(model):
    """Rim fixed 2R above the ground, belt hanging on its sidewall under its weight."""
    from .._integrate import P_G

    ip = model.params.in_plane
    return model.state_vector(z_a_m=2 * ip.R, z_b_m=2 * ip.R - ip.m_b * model.p[P_G] / ip.k_bz)


def _source(task: Mapping) -> str:
    from .. import __version__

    return f"rigidring.campaign.smoke.{task['kind']} (rigid-ring model) {__version__}"


def vertical_ramp(task: Mapping) -> Record:
    """Ramp load-deflection on rigid ground: the rim descends at ``ramp_speed_m_per_s`` from
    first contact to ``max_deflection_m``; force is the vertical contact force ``F_z``,
    deflection the rim travel since first contact. Noise: ``noise_force_N``,
    ``noise_deflection_m`` (standard deviations)."""
    from ..model import RigidRingModel

    load, pres = _cond(task)
    p = tire_params(task["tire"], load, pres)
    model = RigidRingModel(p, rim="fixed")
    v = _rig(task, "ramp_speed_m_per_s")
    d_max = _rig(task, "max_deflection_m")
    dt = _rig(task, "dt_s")
    stride = max(1, int(round(_rig(task, "sample_dt_s") / dt)))
    x0 = _lifted(model)
    # start at first contact: belt bottom at the ground
    ip = p.in_plane
    shift = x0[model.states.index("z_b_m")] - ip.R
    x0[model.states.index("z_a_m")] -= shift
    x0[model.states.index("z_b_m")] -= shift
    x0[model.states.index("vz_a_m_per_s")] = -v
    x0[model.states.index("vz_b_m_per_s")] = -v
    sim = model.simulate(d_max / v, x0, dt_s=dt, stride=stride)
    rng = _rng(task)
    defl = x0[model.states.index("z_a_m")] - sim["z_a_m"]
    force = sim["F_z_N"]
    n = sim.t_s.size
    return Record.from_columns(
        "vertical_stiffness",
        {"t_s": sim.t_s, "deflection_m": defl + rng.normal(0, _rig(task, "noise_deflection_m"), n),
         "force_N": force + rng.normal(0, _rig(task, "noise_force_N"), n)},
        condition={"load_N": load, "pressure_Pa": pres}, rig=dict(task["rig"]),
        source=_source(task),
        descriptions={"t_s": "time", "deflection_m": "rim travel since first contact",
                      "force_N": "vertical contact force"})


def vertical_free_decay(task: Mapping) -> Record:
    """Vertical free decay standing at the load: the belt is released from
    ``offset_m`` above its loaded equilibrium; the record is the spindle force ``F_axle_z``
    for ``duration_s``. Noise: ``noise_force_N``."""
    from ..model import RigidRingModel

    load, pres = _cond(task)
    model = RigidRingModel(tire_params(task["tire"], load, pres), rim="fixed")
    x_eq, u0 = model.steady_state(load)
    x0 = x_eq.copy()
    x0[model.states.index("z_b_m")] += _rig(task, "offset_m")
    dt = _rig(task, "dt_s")
    stride = max(1, int(round(_rig(task, "sample_dt_s") / dt)))
    sim = model.simulate(_rig(task, "duration_s"), x0, u0, dt_s=dt, stride=stride)
    f = sim["F_axle_z_N"]
    f = f + _rng(task).normal(0, _rig(task, "noise_force_N"), f.size)
    return Record.from_columns(
        "vertical_free_decay", {"t_s": sim.t_s, "force_N": f},
        condition={"load_N": load, "pressure_Pa": pres}, rig=dict(task["rig"]),
        source=_source(task),
        descriptions={"t_s": "time from release", "force_N": "vertical spindle force"})


def _step_release(task: Mapping, coordinate: str, load_key: str, stiffness: str, kind: str,
                  load_col: str, resp_col: str, noise_load: str, noise_resp: str) -> Record:
    from ..model import RigidRingModel

    load, pres = _cond(task)
    p = tire_params(task["tire"], load, pres)
    model = RigidRingModel(p, rim="fixed")
    q = _rig(task, load_key)
    k = getattr(p.in_plane if coordinate == "theta_b_rad" else p.out_of_plane, stiffness)
    x0 = _lifted(model)
    i = model.states.index(coordinate)
    x_eq = x0[i]
    # hold: the static equilibrium of the sidewall spring under the applied load
    x0[i] = x_eq + q / k
    dt = _rig(task, "dt_s")
    stride = max(1, int(round(_rig(task, "sample_dt_s") / dt)))
    sim = model.simulate(_rig(task, "decay_s"), x0, dt_s=dt, stride=stride)
    hold_dt = dt * stride
    t_hold = np.arange(-_rig(task, "hold_s"), 0.0 - 0.5 * hold_dt, hold_dt)
    t = np.concatenate([t_hold, sim.t_s]) - t_hold[0]
    resp = np.concatenate([np.full(t_hold.size, x0[i]), sim[coordinate]]) - x_eq
    applied = np.concatenate([np.full(t_hold.size, q), np.zeros(sim.t_s.size)])
    rng = _rng(task)
    resp = resp + rng.normal(0, _rig(task, noise_resp), t.size)
    applied = applied + rng.normal(0, _rig(task, noise_load), t.size)
    return Record.from_columns(
        kind, {"t_s": t, load_col: applied, resp_col: resp},
        condition={"load_N": load, "pressure_Pa": pres}, rig=dict(task["rig"]),
        source=_source(task),
        descriptions={"t_s": "time", load_col: "applied load (held, then released)",
                      resp_col: "belt displacement relative to the fixed rim"})


def rotational_step_release(task: Mapping) -> Record:
    """In-plane rotational step release of the lifted belt: moment ``moment_N_m`` held for
    ``hold_s``, released, decay for ``decay_s``. Noise: ``noise_moment_N_m``,
    ``noise_theta_rad``. The rig's ``inertia_kg_m2`` tells identification the oscillating
    inertia."""
    return _step_release(task, "theta_b_rad", "moment_N_m", "k_btheta",
                         "rotational_step_release", "moment_N_m", "theta_rad",
                         "noise_moment_N_m", "noise_theta_rad")


def translational_step_release(task: Mapping) -> Record:
    """Out-of-plane translational step release of the lifted belt: lateral force
    ``force_N`` held for ``hold_s``, released, decay for ``decay_s``. Noise: ``noise_force_N``,
    ``noise_y_m``. The rig's ``mass_kg`` is the oscillating (belt) mass."""
    return _step_release(task, "y_b_m", "force_N", "k_by", "translational_step_release",
                         "force_N", "y_m", "noise_force_N", "noise_y_m")


def identify_vertical_free_decay(record: Record):
    """First vertical mode from a vertical free-decay record: ``f = omega_n / 2 pi`` (Hz) and
    the modal damping ratio ``zeta_vertical`` of a damped-sine fit
    (:func:`identify.signals.free_decay`) of the spindle force about its mean."""
    from identify.procedures import ProcedureResult
    from identify.signals import free_decay

    record.require(force="N")
    y = record.columns["force"]
    summ = free_decay(record.t, y - np.median(y[y.size // 2:]))
    fit = summ.fit
    f = fit.omega_n / (2 * math.pi)
    f_std = None if fit.omega_n_std is None else fit.omega_n_std / (2 * math.pi)
    return ProcedureResult("vertical_free_decay", {"f": f, "zeta_vertical": fit.zeta},
                           {"f": f_std, "zeta_vertical": fit.zeta_std},
                           {"f": "Hz", "zeta_vertical": "1"},
                           {"estimator": "damped_sine_fit"}, (),
                           {"offset": fit.offset, "n_used": fit.n_used})

"""Driving over a cleat on rigid ground: spindle forces and chassis vertical acceleration.

The tractor rolls at a constant wheel speed (locked driveline) over a rectangular cleat across
the road (:meth:`vehicle.terrain.RoadProfile.with_obstacles`). The belt rides on the
rigid-wheel envelope of the profile (nearest profile point to the belt centre), so the cleat
load starts ahead of the contact centre and pushes back as well as up. Recorded every step:

* spindle forces of the front-left and rear-left wheels: the force the sidewall transmits from
  the belt to the rim, ``k_bx q_bx + c_bx q_bx'`` (longitudinal) and ``k_bz q_bz + c_bz q_bz'``
  (vertical), in the hub frame (N);
* the contact normal force of those wheels (N);
* the vertical acceleration at the seat (accelerometer, gravity removed) (m/s^2).

References
----------
Zegelaar, P.W.A. (1998). The dynamic response of tyres to brake torque variations and road
unevennesses. PhD thesis, TU Delft (cleat experiments, ch. 5).
Schmeitz, A.J.C. (2004). A semi-empirical three-dimensional model of the pneumatic tyre rolling
over arbitrarily uneven road surfaces. PhD thesis, TU Delft.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import _kernels as K
from ..build import TractorParams
from ..sim import TractorSim
from ..terrain import RoadProfile
from ._common import plot, run, write_csv

__all__ = ["cleat_study"]


def cleat_study(params: TractorParams | None = None, *, speed_m_per_s: float = 1.0,
                cleat_height_m: float = 0.03, cleat_length_m: float = 0.05,
                cleat_x_m: float = 4.0, duration_s: float = 5.0,
                out_dir: str | Path | None = None) -> dict:
    """Cleat run on rigid ground.

    Parameters
    ----------
    params : TractorParams, optional
    speed_m_per_s : float (m/s)
        Circumferential wheel speed (default 1 m/s).
    cleat_height_m, cleat_length_m : float (m)
        Cleat size (default 30 mm x 50 mm).
    cleat_x_m : float (m)
        Position of the cleat's leading edge (the rear axle starts at x = 0).
    duration_s : float (s)
    out_dir : path, optional
        Where to write ``cleat.csv`` and ``cleat.png``.

    Returns
    -------
    dict
        Time series (``t_s``, spindle forces ``Fx_spindle_fl_N``, ``Fz_spindle_fl_N``,
        ``Fx_spindle_rl_N``, ``Fz_spindle_rl_N``, contact ``Fz_contact_fl_N``,
        ``Fz_contact_rl_N``, ``seat_acceleration_z_m_s2``) and peaks (``peak_*``).
    """
    params = params or TractorParams()
    for name, v in (("speed", speed_m_per_s), ("cleat height", cleat_height_m),
                    ("cleat length", cleat_length_m), ("duration", duration_s)):
        if not v > 0:
            raise ValueError(f"{name}: must be > 0 (SI), got {v!r}")
    road = RoadProfile.with_obstacles([("cleat", cleat_x_m, cleat_height_m, cleat_length_m)],
                                      x_start_m=-3.0,
                                      x_end_m=cleat_x_m + speed_m_per_s * duration_s + 5.0)
    sim = TractorSim(params, road, sensors=True)
    m, d = sim.model, sim.data
    # rolling start at the test speed, then settle before the cleat
    sim.place(0.0, speed_m_per_s=speed_m_per_s)
    sim.set_wheel_speed(speed_m_per_s)
    run(sim, 1.0)
    joints = {}
    for n in ("fl", "rl"):
        for q in ("bx", "bz"):
            j = m.joint(f"{q}_{n}")
            joints[(n, q)] = (j.qposadr[0], j.dofadr[0], m.jnt_stiffness[j.id],
                              m.dof_damping[j.dofadr[0]])
    acc_adr = m.sensor("seat_acc").adr[0]
    rec = {k: [] for k in ("t_s", "x_m", "Fx_spindle_fl_N", "Fz_spindle_fl_N",
                           "Fx_spindle_rl_N", "Fz_spindle_rl_N", "Fz_contact_fl_N",
                           "Fz_contact_rl_N", "seat_acceleration_z_m_s2")}
    ch = sim.vi[K.V_CHASSIS]

    def record(s):
        rec["t_s"].append(s.time)
        rec["x_m"].append(float(d.qpos[0]))
        for n in ("fl", "rl"):
            for q, key in (("bx", "Fx"), ("bz", "Fz")):
                qa, da, k, c = joints[(n, q)]
                # the sidewall pulls the belt back with -(k q + c q'), the rim with +(k q + c q')
                rec[f"{key}_spindle_{n}_N"].append(k * d.qpos[qa] + c * d.qvel[da])
        rec["Fz_contact_fl_N"].append(float(s.wo[0, K.O_FZ]))
        rec["Fz_contact_rl_N"].append(float(s.wo[2, K.O_FZ]))
        a = d.sensordata[acc_adr:acc_adr + 3]
        R = d.xmat[ch].reshape(3, 3)
        rec["seat_acceleration_z_m_s2"].append(float((R @ a)[2] - 9.81))

    run(sim, duration_s, every_steps=1, record=record)
    if sim.warnings():
        raise RuntimeError(f"MuJoCo warnings in the cleat run: {sim.warnings()}")
    arr = {k: np.array(v) for k, v in rec.items()}
    n0 = max(1, int(0.3 / m.opt.timestep))
    out = {k: v.tolist() for k, v in arr.items()}
    for k in ("Fz_spindle_fl_N", "Fz_spindle_rl_N", "Fz_contact_fl_N", "Fz_contact_rl_N"):
        base = float(np.median(arr[k][:n0]))
        out[f"peak_{k}"] = float(arr[k].max())
        out[f"static_{k}"] = base
    out["peak_Fx_spindle_fl_N"] = float(np.abs(arr["Fx_spindle_fl_N"]).max())
    out["peak_seat_acceleration_m_s2"] = float(np.abs(arr["seat_acceleration_z_m_s2"]).max())
    out.update(speed_m_per_s=speed_m_per_s, cleat_height_m=cleat_height_m,
               cleat_length_m=cleat_length_m, pressure_Pa=params.pressure_Pa)
    if out_dir is not None:
        o = Path(out_dir)
        write_csv(o / "cleat.csv", rec)
        plot(o / "cleat.png", arr["t_s"],
             {"Fz spindle FL (kN)": arr["Fz_spindle_fl_N"] / 1e3,
              "Fx spindle FL (kN)": arr["Fx_spindle_fl_N"] / 1e3,
              "Fz spindle RL (kN)": arr["Fz_spindle_rl_N"] / 1e3,
              "seat acc. z (m/s^2)": arr["seat_acceleration_z_m_s2"]},
             "time (s)", "kN  /  m/s^2",
             f"Cleat {cleat_height_m * 1e3:g} x {cleat_length_m * 1e3:g} mm at "
             f"{speed_m_per_s:g} m/s")
    return out

"""Drum-cleat test: the tire rolls on a rotating drum (radius 2.5 m) over a semicircular cleat
(radius 15 mm); the vertical spindle force is recorded for the FFT that gives the first
vertical mode (Sharifi 2020, Sec. 3.3.1, Fig. 3-8).

Stages: inflate with the rim held; place the drum ``gap_m`` under the tread; press the rim
down at constant speed until the drum force reaches ``load_N`` [10 kN, as in the study];
switch the vertical dof to the constant load ``load_N`` and free the spin; start the drum at
``drum_speed_rad_per_s`` [5.55 rad/s] with the wheel given the matching rigid spin (no
spin-up transient); the cleat, ``cleat_lead_s`` [0.02 s] ahead of the contact at the start,
strikes the tire; record for ``roll_s`` [0.12 s]. Longitudinal and lateral translation and the
rotations about x and z stay held, as in the study.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..contact import PenaltyParameters, RotatingDrum, stable_penalty
from ..tire.model import SIDEWALL_PARTS, TireFEModel, hlfs_sidewall_damping
from ..tire.solver import ExplicitSolver, smooth_ramp
from .vertical import _jsonable, _make_record

__all__ = ["DrumCleatRig"]


@dataclass
class DrumCleatRig:
    """Drum-cleat test.

    Parameters
    ----------
    pressure_Pa : float (Pa), default 193e3
    load_N : float (N), default 10000
    drum_speed_rad_per_s : float (rad/s), default 5.55
    drum_radius_m, cleat_radius_m : float (m), defaults 2.5, 0.015
    cleat_lead_s : float (s), default 0.02
    roll_s : float (s), default 0.12
    press_speed_m_per_s : float (m/s), default 0.25
    inflation_s, settle_s : float (s), defaults 0.02, 0.01
    friction_1 : float (1), default 0.8
    gap_m : float (m), default 5e-4
    target_dt_s : float (s), optional (mass scaling)
    threads : int, optional
    output_interval_s : float (s), default 2.5e-4
    """

    pressure_Pa: float = 193e3
    load_N: float = 10000.0
    drum_speed_rad_per_s: float = 5.55
    drum_radius_m: float = 2.5
    cleat_radius_m: float = 0.015
    cleat_lead_s: float = 0.02
    roll_s: float = 0.12
    press_speed_m_per_s: float = 0.25
    inflation_s: float = 0.02
    settle_s: float = 0.01
    friction_1: float = 0.8
    gap_m: float = 5e-4
    target_dt_s: float | None = None
    threads: int | None = None
    output_interval_s: float = 2.5e-4

    def __post_init__(self) -> None:
        for name in ("pressure_Pa", "load_N", "drum_speed_rad_per_s", "drum_radius_m",
                     "roll_s", "press_speed_m_per_s", "inflation_s", "output_interval_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"DrumCleatRig.{name} must be > 0, got {v!r}")

    def run(self, tire: TireFEModel) -> dict:
        rim_v = np.zeros(6)
        rim_load = np.zeros(6)
        model = tire.explicit_model(pressure_Pa=smooth_ramp(self.pressure_Pa, self.inflation_s),
                                    alpha_all_per_s=150.0, rim_fixed=(True,) * 6,
                                    rim_velocity=lambda t: rim_v, rim_load=lambda t: rim_load)
        s = ExplicitSolver(model, target_dt_s=self.target_dt_s, dt_s=self.target_dt_s,
                           threads=self.threads)
        surf = tire.mesh.surface_nodes
        m = s.mass[surf]
        omega = {"w": 0.0}
        drum = RotatingDrum(surf, PenaltyParameters(stable_penalty(m, s.dt), m), self.friction_1,
                            centre_m=(0.0, 0.0, -100.0), radius_m=self.drum_radius_m,
                            omega_rad_per_s=lambda t: omega["w"],
                            cleat_radius_m=self.cleat_radius_m, cleat_angle0_rad=-1.0)
        model.contacts.append(drum)
        infl = s.run(self.inflation_s + self.settle_s, output_interval_s=2e-3)
        alpha_sw = hlfs_sidewall_damping(self.pressure_Pa, self.drum_speed_rad_per_s)
        alpha = np.zeros(tire.mesh.n_nodes)
        alpha[tire.part_nodes(SIDEWALL_PARTS)] = alpha_sw
        s.alpha[:] = alpha
        z_low = float(s.x[surf, 2].min())
        drum.centre = np.array([0.0, 0.0, z_low - self.gap_m - self.drum_radius_m])
        # keep the cleat out of the way while pressing
        drum.cleat_angle = -math.pi / 2
        # press to the load (displacement control)
        t0 = s.t
        ramp = smooth_ramp(self.press_speed_m_per_s, 0.01)
        state = {"done": False}

        def stop(sv):
            if state["done"]:
                return True
            rim_v[2] = -ramp(sv.t - t0)
            if drum.force_on_tire()[2] >= self.load_N:
                state["done"] = True
                rim_v[2] = 0.0
                return True
            return False

        press = s.run(t0 + 0.4, output_interval_s=10 * s.dt, stop_when=stop)
        # roll: constant vertical load, free spin, drum at speed, wheel spun to match
        s.body.fixed[2] = False
        s.body.fixed[4] = False
        rim_load[2] = -self.load_N
        r_eff = float(s.body_centre()[2] - (drum.centre[2] + self.drum_radius_m))
        w_d = self.drum_speed_rad_per_s
        w_w = -w_d * self.drum_radius_m / r_eff
        c = s.body_centre()
        rr = s.x - c
        s.v[:, 0] += w_w * rr[:, 2]
        s.v[:, 2] += -w_w * rr[:, 0]
        s.body_w[1] = w_w
        s.body_L[:] = (s.body_R @ s.body_inertia0 @ s.body_R.T) @ s.body_w
        omega["w"] = w_d
        drum.cleat_angle = -w_d * self.cleat_lead_s
        # the spin energy given here enters the balance as initial kinetic energy
        s.energy["initial_kinetic_J"] += 0.5 * float(np.sum(
            s.mass[:, None] * (np.column_stack([w_w * rr[:, 2], np.zeros(len(rr)),
                                                -w_w * rr[:, 0]]) ** 2) * s.free))
        s.energy["initial_kinetic_J"] += 0.5 * s.body_w @ s.body_L
        probes = {"force_N": lambda sv: float(sv.spindle_force[2]),
                  "drum_force_N": lambda sv: float(drum.force_on_tire()[2]),
                  "cleat_angle_rad": lambda sv: float(drum.cleat_angle)}
        res = s.run(s.t + self.roll_s, output_interval_s=self.output_interval_s, probes=probes)
        h = res.history
        cols = {"t_s": h["t_s"], "force_N": h["force_N"], "drum_force_N": h["drum_force_N"],
                "rim_wy_rad_per_s": h["rim_wy_rad_per_s"], "rim_z_m": h["rim_z_m"]}
        rig = {k: v for k, v in asdict(self).items() if v is not None and k != "threads"}
        rig["wheel_radius_m"] = r_eff
        rig["sidewall_alpha_per_s"] = alpha_sw
        rig["mesh"] = asdict(tire.mesh.resolution)
        run = {"dt_s": s.dt, "steps": infl.steps + press.steps + res.steps,
               "wall_s": infl.wall_s + press.wall_s + res.wall_s,
               "energy_balance_error_1": max(infl.max_energy_balance_error,
                                             press.max_energy_balance_error,
                                             res.max_energy_balance_error),
               "reached_load": state["done"], "wheel_spin_rad_per_s": w_w,
               "mass_scaling": s.mass_scaling, "threads": s.threads}
        record = _make_record("drum_cleat", cols,
                              {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa,
                               "speed_m_per_s": w_d * self.drum_radius_m}, _jsonable(rig),
                              {"force_N": "vertical force of the tire on the rim (spindle)",
                               "drum_force_N": "vertical force of the drum on the tire",
                               "rim_wy_rad_per_s": "wheel spin", "rim_z_m": "wheel centre "
                               "height"}, run)
        return {"record": record, "run": run, "history": h}

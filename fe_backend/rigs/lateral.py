"""Lateral stiffness on rigid ground: lateral spindle load, hold, release (Sharifi 2020,
Sec. 3.3.1 and Sec. 6.3, Eq. 6-36 to 6-43).

Stages: inflate (rim held), press to the vertical load (rim pressed at constant speed), then
the rim is held vertically by the constant load (free in z), freed laterally (y), and a
lateral force ramps smoothly to ``lateral_force_N`` over ``ramp_s``, is held for ``hold_s``
and released (set to zero) for ``release_s`` while the wheel oscillates laterally. Rotations
and the longitudinal dof stay held, as in the study. ``k_l`` = force / steady lateral
displacement at the end of the hold; the record (kind ``lateral_step_release``: ``force``,
``y``; rig ``mass_kg`` = the oscillating wheel mass) gives ``k_l`` and ``c_l`` through
``identify``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..tire.model import TireFEModel
from ..tire.solver import smooth_ramp
from ._ground import GroundSession
from .vertical import _jsonable, _make_record

__all__ = ["LateralStiffnessRig"]


@dataclass
class LateralStiffnessRig:
    """Lateral step-release test on rigid ground.

    Parameters
    ----------
    pressure_Pa : float (Pa), default 193e3
    load_N : float (N), default 5895 (the study's validation load)
    lateral_force_N : float (N), default 1500 (Sec. 6.3; Sec. 3.3 validation uses 400)
    ramp_s, hold_s, release_s : float (s), defaults 0.03, 0.10, 0.15
    friction_1 : float (1), default 0.8
    target_dt_s : float (s), optional (mass scaling)
    threads : int, optional
    output_interval_s : float (s), default 5e-4
    """

    pressure_Pa: float = 193e3
    load_N: float = 5895.0
    lateral_force_N: float = 1500.0
    ramp_s: float = 0.03
    hold_s: float = 0.10
    release_s: float = 0.15
    friction_1: float = 0.8
    target_dt_s: float | None = None
    threads: int | None = None
    output_interval_s: float = 5e-4

    def __post_init__(self) -> None:
        for name in ("pressure_Pa", "load_N", "lateral_force_N", "ramp_s", "hold_s",
                     "release_s", "output_interval_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"LateralStiffnessRig.{name} must be > 0, got {v!r}")

    def run(self, tire: TireFEModel) -> dict:
        sess = GroundSession(tire, self.pressure_Pa, friction=self.friction_1,
                             target_dt_s=self.target_dt_s, threads=self.threads)
        sess.inflate()
        sess.press(self.load_N)
        sess.to_load_control(self.load_N)
        s = sess.solver
        s.body.fixed[1] = False
        t0 = s.t
        ramp = smooth_ramp(self.lateral_force_N, self.ramp_s, t_start_s=t0)
        t_rel = t0 + self.ramp_s + self.hold_s
        y0 = float(s.body_centre()[1])

        def lateral(t):
            return np.array([0.0, ramp(t) if t < t_rel else 0.0, 0.0, 0.0, 0.0, 0.0])

        sess.load_fn = lateral
        probes = {"force_N": lambda sv: float(lateral(sv.t)[1]),
                  "y_m": lambda sv: float(sv.body_centre()[1]) - y0,
                  "ground_fz_N": lambda sv: float(sess.ground_force()[2]),
                  "ground_fy_N": lambda sv: float(sess.ground_force()[1])}
        res = s.run(t_rel + self.release_s, output_interval_s=self.output_interval_s,
                    probes=probes)
        sess.runs.append(res)
        h = res.history
        hold_end = (h["t_s"] > t_rel - 0.2 * self.hold_s) & (h["t_s"] < t_rel)
        y_hold = float(h["y_m"][hold_end].mean())
        k_l = self.lateral_force_N / y_hold if y_hold != 0 else float("nan")
        cols = {"t_s": h["t_s"], "force_N": h["force_N"], "y_m": h["y_m"],
                "ground_fz_N": h["ground_fz_N"], "ground_fy_N": h["ground_fy_N"]}
        rig = {k: v for k, v in asdict(self).items() if v is not None and k != "threads"}
        rig["mass_kg"] = float(s.body_mass)
        rig["sidewall_alpha_per_s"] = sess.alpha_sw
        rig["mesh"] = asdict(tire.mesh.resolution)
        run = {"dt_s": s.dt, "steps": sum(r.steps for r in sess.runs),
               "wall_s": sum(r.wall_s for r in sess.runs),
               "energy_balance_error_1": sess.energy_balance_error(),
               "reached_load": sess.reached_load, "mass_scaling": s.mass_scaling,
               "threads": s.threads, "y_hold_m": y_hold,
               "ground_fz_hold_N": float(h["ground_fz_N"][hold_end].mean())}
        record = _make_record("lateral_step_release", cols,
                              {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa,
                               "speed_m_per_s": 0.0}, _jsonable(rig),
                              {"force_N": "lateral force applied to the rim",
                               "y_m": "rim lateral displacement",
                               "ground_fz_N": "vertical ground force",
                               "ground_fy_N": "lateral ground force"}, run)
        return {"record": record, "k_l_N_per_m": k_l, "run": run, "history": h}

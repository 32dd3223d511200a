"""Shared stages of the rigid-ground rigs: inflate with the rim held, place the ground, press
the rim down at constant speed to a vertical load, then hand the running solver to the rig.
"""

from __future__ import annotations

import numpy as np

from ..contact import PenaltyParameters, RigidPlane, stable_penalty
from ..tire.model import SIDEWALL_PARTS, TireFEModel, hlfs_sidewall_damping
from ..tire.solver import ExplicitSolver, smooth_ramp


class GroundSession:
    """A tire on rigid flat ground, driven through the standard stages.

    The rim's motion is given by ``self.rim_velocity`` (6,) (m/s, rad/s) on its fixed dofs
    and ``self.rim_load`` (6,) (N, N m) on its free dofs; stages change them and
    ``solver.body.fixed``.
    """

    def __init__(self, tire: TireFEModel, pressure_Pa: float, *, friction: float = 0.8,
                 penalty_factor: float = 0.1, inflation_s: float = 0.02,
                 settle_s: float = 0.01, inflation_alpha_per_s: float = 150.0,
                 sidewall_alpha_per_s: float | None = None, target_dt_s: float | None = None,
                 threads: int | None = None, gap_m: float = 5e-4):
        self.tire = tire
        self.pressure_Pa = pressure_Pa
        self.alpha_sw = (hlfs_sidewall_damping(pressure_Pa) if sidewall_alpha_per_s is None
                         else sidewall_alpha_per_s)
        self.inflation_s, self.settle_s = inflation_s, settle_s
        self.gap_m = gap_m
        self.rim_velocity = np.zeros(6)
        self.rim_load = np.zeros(6)
        self.load_fn = None  # optional t_s -> (6,) added to rim_load
        model = tire.explicit_model(pressure_Pa=smooth_ramp(pressure_Pa, inflation_s),
                                    alpha_all_per_s=inflation_alpha_per_s,
                                    rim_fixed=(True,) * 6,
                                    rim_velocity=lambda t: self.rim_velocity,
                                    rim_load=self._load)
        self.solver = ExplicitSolver(model, target_dt_s=target_dt_s, dt_s=target_dt_s,
                                     threads=threads)
        surf = tire.mesh.surface_nodes
        m = self.solver.mass[surf]
        self.plane = RigidPlane(surf, PenaltyParameters(
            stable_penalty(m, self.solver.dt, penalty_factor), m), friction,
            point_m=(0.0, 0.0, -10.0), normal=(0.0, 0.0, 1.0))
        model.contacts.append(self.plane)
        self.runs = []

    def _load(self, t: float) -> np.ndarray:
        if self.load_fn is None:
            return self.rim_load
        return self.rim_load + np.asarray(self.load_fn(t), dtype=np.float64)

    def ground_force(self) -> np.ndarray:
        """Force of the ground on the tire (N)."""
        return self.plane.force_on_tire()

    def inflate(self) -> None:
        """Inflate with the rim held; then place the ground ``gap_m`` under the tread and put
        the study's sidewall damping in place of the inflation damping."""
        s = self.solver
        self.runs.append(s.run(s.t + self.inflation_s + self.settle_s,
                               output_interval_s=2e-3))
        z_low = float(s.x[self.tire.mesh.surface_nodes, 2].min())
        self.plane.point = np.array([0.0, 0.0, z_low - self.gap_m])
        alpha = np.zeros(self.tire.mesh.n_nodes)
        alpha[self.tire.part_nodes(SIDEWALL_PARTS)] = self.alpha_sw
        s.alpha[:] = alpha
        self.z_contact = float(s.body_centre()[2]) - self.gap_m

    def deflection(self) -> float:
        """Rim travel (m) since first contact."""
        return self.z_contact - float(self.solver.body_centre()[2])

    def press(self, load_N: float, speed_m_per_s: float = 0.25, blend_s: float = 0.01,
              max_s: float = 0.3, output_interval_s: float = 5e-4, probes=None):
        """Press the rim down (smooth start to ``speed``) until the ground force reaches
        ``load_N``; the rim then stops (vertical dof still prescribed). Returns the run."""
        s = self.solver
        t0 = s.t
        ramp = smooth_ramp(speed_m_per_s, blend_s)
        state = {"done": False}

        def stop(sv):
            self.rim_velocity[2] = 0.0 if state["done"] else -ramp(sv.t - t0)
            if not state["done"] and self.ground_force()[2] >= load_N:
                state["done"] = True
                self.rim_velocity[2] = 0.0
                return True
            return False

        self.rim_velocity[2] = 0.0
        allp = {"deflection_m": lambda sv: self.deflection(),
                "ground_force_N": lambda sv: float(self.ground_force()[2])}
        allp.update(probes or {})
        res = s.run(t0 + max_s, output_interval_s=min(output_interval_s, 10 * s.dt),
                    probes=allp, stop_when=stop)
        self.reached_load = state["done"]
        self.runs.append(res)
        return res

    def to_load_control(self, load_N: float) -> None:
        """Free the rim's vertical dof and hold it with the constant load ``load_N`` (down)."""
        self.solver.body.fixed[2] = False
        self.rim_load[2] = -load_N

    def energy_balance_error(self) -> float:
        return max(r.max_energy_balance_error for r in self.runs)

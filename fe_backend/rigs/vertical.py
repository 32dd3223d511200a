"""Vertical stiffness on flat rigid ground under a ramp load (Sharifi 2020, Sec. 3.3.1).

Procedure (times in s, defaults in brackets):

1. Inflate: the rim is held in all six dofs; the pressure ramps smoothly to ``pressure_Pa``
   over ``inflation_s`` [0.02] and is held for ``settle_s`` [0.01], with extra mass-
   proportional damping ``inflation_alpha_per_s`` [150 1/s] on all nodes to reach the
   inflated shape quickly (the study inflates the same way, statically).
2. The ground (a rigid plane, friction ``friction_1`` [0.8]) is placed ``gap_m`` [0.5 mm] below
   the lowest tread node.
3. Load: the rim (longitudinal, lateral and all rotations held, as in the study) is pressed
   down at a speed that rises smoothly over ``blend_s`` [0.01] to ``press_speed_m_per_s``
   [0.25 m/s] until the ground force reaches ``load_N`` [6000 N]; the rim then stops and is
   held for ``hold_s`` [0.02]. The sidewall carries the study's mass-proportional damping
   (Table 3-5 at the inflation pressure). The study ramps the load on a free rim instead; on
   a free rim the whole wheel mass rides on the tire (about 12 Hz for the HLFS), so a
   quasi-static load ramp would need several tenths of a second; pressing the rim at constant
   speed keeps the test quasi-static (the belt's own first mode is near 80 Hz) at a fraction
   of the cost, and gives the same force-deflection curve.
4. Record: time, rim deflection from the first contact (m), ground force (N), spindle load
   (N); ``k_tot`` is the slope of force against deflection (``identify`` does it from the
   record, kind ``vertical_stiffness``).

The energy balance of the loading phase is checked by the solver at every output.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..contact import PenaltyParameters, RigidPlane, stable_penalty
from ..tire.model import TireFEModel, hlfs_sidewall_damping
from ..tire.solver import ExplicitSolver, smooth_ramp

__all__ = ["VerticalStiffnessRig", "linear_ramp"]


def linear_ramp(value: float, t_start_s: float, t_ramp_s: float, t_blend_s: float):
    """0 until ``t_start``, then a linear rise to ``value`` over ``t_ramp`` whose two ends are
    rounded over ``t_blend`` (continuous rate: no shock), then ``value``."""
    rate = value / (t_ramp_s - t_blend_s)

    def f(t: float) -> float:
        tau = t - t_start_s
        if tau <= 0:
            return 0.0
        if tau >= t_ramp_s:
            return value
        if tau < t_blend_s:  # rate rises linearly: quadratic start
            return 0.5 * rate * tau * tau / t_blend_s
        if tau > t_ramp_s - t_blend_s:
            s = t_ramp_s - tau
            return value - 0.5 * rate * s * s / t_blend_s
        return rate * (tau - 0.5 * t_blend_s)

    return f


@dataclass
class VerticalStiffnessRig:
    """Ramp-load vertical stiffness test on rigid ground.

    Parameters
    ----------
    pressure_Pa : float (Pa), default 193e3
    load_N : float (N), default 6000
        Largest vertical load (ground force) of the test.
    press_speed_m_per_s : float (m/s), default 0.25
    inflation_s, settle_s, blend_s, hold_s : float (s)
        Phase durations (see the module docstring).
    max_press_s : float (s), default 0.3
        Give up pressing after this long (the record says so).
    inflation_alpha_per_s : float (1/s), default 150
        Damping on all nodes while inflating.
    sidewall_alpha_per_s : float (1/s), optional
        Sidewall damping while loading; default Table 3-5 at ``pressure_Pa``.
    friction_1 : float (1), default 0.8
        Coulomb coefficient tread-ground.
    gap_m : float (m), default 5e-4
    penalty_factor_1 : float (1), default 0.1
        Contact stiffness ``factor * m_node / dt^2`` (see ``stable_penalty``).
    target_dt_s : float (s), optional
        Mass scaling target (reported in the record).
    output_interval_s : float (s), default 5e-4
    threads : int, optional
        Kernel threads (default: the solver's choice).
    """

    pressure_Pa: float = 193e3
    load_N: float = 6000.0
    press_speed_m_per_s: float = 0.25
    inflation_s: float = 0.02
    settle_s: float = 0.01
    blend_s: float = 0.01
    hold_s: float = 0.02
    max_press_s: float = 0.3
    inflation_alpha_per_s: float = 150.0
    sidewall_alpha_per_s: float | None = None
    friction_1: float = 0.8
    gap_m: float = 5e-4
    penalty_factor_1: float = 0.1
    target_dt_s: float | None = None
    output_interval_s: float = 5e-4
    threads: int | None = None

    def __post_init__(self) -> None:
        for name in ("pressure_Pa", "load_N", "inflation_s", "blend_s", "press_speed_m_per_s",
                     "max_press_s", "output_interval_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"VerticalStiffnessRig.{name} must be > 0, got {v!r}")

    def run(self, tire: TireFEModel) -> dict:
        """Run the test on ``tire``; return ``{"record": Record or dict, "k_tot_N_per_m": ...,
        "run": {...}}``."""
        alpha_sw = (hlfs_sidewall_damping(self.pressure_Pa) if self.sidewall_alpha_per_s is None
                    else self.sidewall_alpha_per_s)
        t_infl = self.inflation_s + self.settle_s
        mesh = tire.mesh
        surf = mesh.surface_nodes
        state = {"pressing": True, "t_stop": None}
        speed = smooth_ramp(self.press_speed_m_per_s, self.blend_s, t_start_s=t_infl)

        def rim_velocity(t):
            v = speed(t) if state["pressing"] else 0.0
            return np.array([0.0, 0.0, -v, 0.0, 0.0, 0.0])

        model = tire.explicit_model(pressure_Pa=smooth_ramp(self.pressure_Pa, self.inflation_s),
                                    alpha_all_per_s=self.inflation_alpha_per_s,
                                    rim_fixed=(True,) * 6, rim_velocity=rim_velocity)
        solver = ExplicitSolver(model, target_dt_s=self.target_dt_s,
                                dt_s=self.target_dt_s, threads=self.threads)
        # ground far below during inflation; placed under the tread afterwards
        k = stable_penalty(solver.mass[surf], solver.dt, self.penalty_factor_1)
        plane = RigidPlane(surf, PenaltyParameters(k, solver.mass[surf]), self.friction_1,
                           point_m=(0.0, 0.0, -10.0), normal=(0.0, 0.0, 1.0))
        model.contacts.append(plane)
        state["pressing"] = False
        infl = solver.run(t_infl, output_interval_s=self.output_interval_s * 4)
        state["pressing"] = True
        z_low = float(solver.x[surf, 2].min())
        plane.point = np.array([0.0, 0.0, z_low - self.gap_m])
        alpha = np.zeros(mesh.n_nodes)
        alpha[tire.part_nodes((4, 5, 6))] = alpha_sw
        solver.alpha[:] = alpha
        z0 = float(solver.body_centre()[2])

        def ground_force(s):
            return float(plane.force_on_tire()[2])

        def stop(s):
            if state["pressing"] and ground_force(s) >= self.load_N:
                state["pressing"] = False
                state["t_stop"] = s.t
            return state["t_stop"] is not None and s.t >= state["t_stop"] + self.hold_s

        probes = {"ground_force_N": ground_force,
                  "rim_force_N": lambda s: float(s.spindle_force[2]),
                  "contact_nodes_1": lambda s: float(plane.n_in_contact())}
        res = solver.run(t_infl + self.max_press_s + self.hold_s,
                         output_interval_s=self.output_interval_s, probes=probes,
                         stop_when=stop)
        h = res.history
        deflection = (z0 - h["rim_z_m"]) - self.gap_m
        cols = {"t_s": h["t_s"], "deflection_m": deflection, "force_N": h["ground_force_N"],
                "rim_force_N": h["rim_force_N"]}
        t_stop = state["t_stop"] if state["t_stop"] is not None else h["t_s"][-1]
        sel = (h["ground_force_N"] > 0.2 * self.load_N) & (h["t_s"] <= t_stop)
        k_fit = (float(np.polyfit(deflection[sel], h["ground_force_N"][sel], 1)[0])
                 if sel.sum() >= 3 else float("nan"))
        run = {"dt_s": solver.dt, "steps": infl.steps + res.steps,
               "wall_s": infl.wall_s + res.wall_s,
               "element_updates_per_s": (infl.element_updates + res.element_updates)
               / (infl.wall_s + res.wall_s),
               "energy_balance_error_inflation_1": infl.max_energy_balance_error,
               "energy_balance_error_loading_1": res.max_energy_balance_error,
               "mass_scaling": solver.mass_scaling, "threads": solver.threads,
               "tire_mass_kg": tire.tire_mass_kg(),
               "inflated_outer_radius_m": float(-z_low),
               "sidewall_alpha_per_s": alpha_sw,
               "reached_load": state["t_stop"] is not None,
               "max_deflection_m": float(deflection.max())}
        rig = {k: v for k, v in asdict(self).items() if v is not None and k != "threads"}
        rig["sidewall_alpha_per_s"] = alpha_sw
        rig["mesh"] = asdict(mesh.resolution)
        condition = {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa,
                     "speed_m_per_s": 0.0}
        record = _make_record("vertical_stiffness", cols, condition, rig,
                              {"deflection_m": "rim travel from first contact",
                               "force_N": "vertical ground force on the tire",
                               "rim_force_N": "vertical force the tire exerts on the rim "
                                              "(spindle dynamometer)"},
                              run)
        return {"record": record, "k_tot_N_per_m": k_fit, "run": run, "history": h}


def _make_record(kind, cols, condition, rig, descriptions, run):
    """A :class:`rigidring.records.Record` (or a plain dict if the record module is absent)."""
    try:
        from rigidring.records import Record
    except ImportError:  # pragma: no cover - the base package provides it
        return {"kind": kind, "columns": cols, "condition": condition, "rig": rig,
                "meta": {"run": run}}
    desc = {"t_s": "time"}
    desc.update(descriptions)
    return Record.from_columns(kind, cols, condition=condition, rig=_jsonable(rig),
                               source="fe_backend.rigs", descriptions=desc,
                               run=_jsonable(run))


def _jsonable(d):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out[k] = _jsonable(v)
        elif isinstance(v, (np.floating, np.integer)):
            out[k] = v.item()
        else:
            out[k] = v
    return out

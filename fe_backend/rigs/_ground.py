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
        self.unrelax()
        self.z_contact = float(s.body_centre()[2]) - self.gap_m

    def deflection(self) -> float:
        """Rim travel (m) since first contact."""
        return self.z_contact - float(self.solver.body_centre()[2])

    def press(self, load_N: float, speed_m_per_s: float = 0.25, blend_s: float = 0.01,
              max_s: float = 0.3, output_interval_s: float = 5e-4, probes=None):
        """Press the rim down (smooth start to ``speed``) until the ground force reaches
        ``load_N`` (:func:`press_until_load`); the rim then stops (vertical dof still
        prescribed). Returns the run."""
        allp = {"deflection_m": lambda sv: self.deflection(),
                "ground_force_N": lambda sv: float(self.ground_force()[2])}
        allp.update(probes or {})
        res, self.reached_load = press_until_load(
            self.solver, self.rim_velocity, lambda: float(self.ground_force()[2]), load_N,
            speed_m_per_s=speed_m_per_s, blend_s=blend_s, max_s=max_s,
            output_interval_s=min(output_interval_s, 10 * self.solver.dt), probes=allp)
        self.runs.append(res)
        return res

    def relax(self, alpha_per_s: float) -> None:
        """Dynamic relaxation for a quasi-static measurement: mass-proportional damping
        ``alpha_per_s`` (1/s) on every node (at least the sidewall damping where that is
        higher). A node at rest feels no damping force, so a held state converges to the
        static equilibrium, faster, instead of ringing in the tire's slow, lightly damped
        modes (the pressed tire's vertical bounce, its lateral mode on the sidewall)."""
        a = np.maximum(self.solver.alpha, float(alpha_per_s))
        self.solver.alpha[:] = a

    def unrelax(self) -> None:
        """Back to the sidewall damping alone (before a free release)."""
        alpha = np.zeros(self.tire.mesh.n_nodes)
        alpha[self.tire.part_nodes(SIDEWALL_PARTS)] = self.alpha_sw
        self.solver.alpha[:] = alpha

    def to_load_control(self, load_N: float) -> None:
        """Free the rim's vertical dof and hold it with the constant load ``load_N`` (down)."""
        self.solver.body.fixed[2] = False
        self.rim_load[2] = -load_N

    def energy_balance_error(self) -> float:
        return max(r.max_energy_balance_error for r in self.runs)

    def rim_position(self, axis: int) -> float:
        """Rim centre coordinate ``axis`` (0 x, 1 y, 2 z) (m)."""
        return float(self.solver.body_centre()[axis])

    def drive(self, axis: int, force_N: float, speed_m_per_s: float, *, blend_s: float = 0.005,
              hold_s: float = 0.02, max_s: float = 0.3, output_interval_s: float = 5e-4,
              filter_s: float = 2e-3, baseline_s: float = 5e-3):
        """Move the rim along ``axis`` (0 x, 1 y; the dof stays prescribed, the ground stays
        put) at a speed that rises smoothly over ``blend_s`` (s) to ``speed_m_per_s`` (m/s)
        until the ground's reaction along the axis, averaged exponentially over ``filter_s``
        (s) against contact chatter, reaches ``force_N`` (N) in magnitude; the rim then stops and is held for ``hold_s`` (s). Every other rim dof keeps its state.

        Before moving, the rim is held for ``baseline_s`` (s) and the mean ground force along
        the axis taken as the zero of the applied force (the inclined lugs leave a small
        tangential ground force on the pressed tire; a force-controlled test would start from
        the free wheel's equilibrium instead). The history carries ``displacement_m`` (rim
        travel along the axis since the start, i.e. rim-to-ground displacement),
        ``force_N`` (the force the rig applies to the tire through the rim along the axis,
        measured at the ground plate: minus the ground force on the tire, less the baseline), ``ground_fz_N`` and ``ground_f{x,y}_N``. Returns ``(run, t_stop_s)``;
        ``t_stop_s`` is None if the force was not reached within ``max_s``.
        """
        if axis not in (0, 1):
            raise ValueError(f"drive: axis must be 0 (x) or 1 (y), got {axis!r}")
        s = self.solver
        s.body.fixed[axis] = True
        sign = 1.0 if speed_m_per_s >= 0 else -1.0
        self.rim_velocity[axis] = 0.0
        # the ground's tangential force on the pressed, held tire is not zero (the lugs are
        # inclined): measure it at rest and count the applied force from it, as a force-
        # controlled test counts from the free wheel's equilibrium
        pre = s.run(s.t + baseline_s, output_interval_s=min(output_interval_s, 10 * s.dt),
                    probes={"f_N": lambda sv: -sign * float(self.ground_force()[axis])})
        self.runs.append(pre)
        f0 = float(np.mean(pre.history["f_N"])) if len(pre.history["f_N"]) else 0.0
        self.drive_baseline_N = f0
        t0 = s.t
        x0 = self.rim_position(axis)
        ramp = smooth_ramp(abs(speed_m_per_s), blend_s)
        state = {"t_stop": None, "ema": 0.0, "t": t0}

        def force(sv):
            return -sign * float(self.ground_force()[axis]) - f0

        def stop(sv):
            # the contact force of a meshed tread chatters (nodes entering and leaving
            # contact); the stop test uses its exponential moving average over filter_s
            w = min(1.0, (sv.t - state["t"]) / filter_s)
            state["ema"] += w * (force(sv) - state["ema"])
            state["t"] = sv.t
            if state["t_stop"] is None:
                if state["ema"] >= force_N:
                    state["t_stop"] = sv.t
                    self.rim_velocity[axis] = 0.0
                else:
                    self.rim_velocity[axis] = sign * ramp(sv.t - t0)
            return state["t_stop"] is not None and sv.t >= state["t_stop"] + hold_s - 0.5 * sv.dt

        self.rim_velocity[axis] = 0.0
        probes = {"displacement_m": lambda sv: sign * (self.rim_position(axis) - x0),
                  "force_N": force,
                  "ground_fx_N": lambda sv: float(self.ground_force()[0]),
                  "ground_fy_N": lambda sv: float(self.ground_force()[1]),
                  "ground_fz_N": lambda sv: float(self.ground_force()[2])}
        res = s.run(t0 + max_s + hold_s, output_interval_s=min(output_interval_s, 10 * s.dt),
                    probes=probes, stop_when=stop)
        self.rim_velocity[axis] = 0.0
        self.runs.append(res)
        return res, state["t_stop"]

    def release(self, axis: int, release_s: float, *, output_interval_s: float = 5e-4,
                x0_m: float = 0.0, sign: float = 1.0):
        """Free the rim's dof ``axis`` with no load on it and let the wheel oscillate for
        ``release_s`` (s). ``displacement_m`` in the history is ``sign * (position - x0_m)``;
        ``force_N`` is zero (the applied force is removed)."""
        s = self.solver
        s.body.fixed[axis] = False
        self.rim_load[axis] = 0.0
        probes = {"displacement_m": lambda sv: sign * (self.rim_position(axis) - x0_m),
                  "force_N": lambda sv: 0.0,
                  "ground_fx_N": lambda sv: float(self.ground_force()[0]),
                  "ground_fy_N": lambda sv: float(self.ground_force()[1]),
                  "ground_fz_N": lambda sv: float(self.ground_force()[2])}
        res = s.run(s.t + release_s, output_interval_s=output_interval_s, probes=probes)
        self.runs.append(res)
        return res


def press_until_load(solver: ExplicitSolver, rim_velocity: np.ndarray, force_z, load_N: float,
                     *, speed_m_per_s: float = 0.25, blend_s: float = 0.01, max_s: float = 0.3,
                     output_interval_s: float = 5e-4, probes=None):
    """Press a rim down until a vertical force reaches a load: the press stage every rig and
    coupled session shares.

    Parameters
    ----------
    solver : ExplicitSolver
        Its rim's vertical dof must be prescribed, with velocity read from ``rim_velocity``.
    rim_velocity : (6,) float array (m/s, rad/s)
        The array the solver's prescribed rim velocity reads; its ``[2]`` is set here (a
        speed rising smoothly over ``blend_s`` (s) to ``speed_m_per_s`` (m/s), downwards) and
        left at 0 when the load is reached.
    force_z : callable ``() -> float`` (N)
        The upward force that stops the press (ground plate, soil block force), checked at
        every output time (``output_interval_s``, s).
    load_N : float (N)
    max_s : float (s)
        Longest press; the run ends there if the load is not reached.
    probes : dict, optional
        Record probes of the run.

    Returns
    -------
    (RunResult, bool)
        The run and whether the load was reached.
    """
    t0 = solver.t
    ramp = smooth_ramp(speed_m_per_s, blend_s)
    state = {"done": False}

    def stop(sv):
        rim_velocity[2] = 0.0 if state["done"] else -ramp(sv.t - t0)
        if not state["done"] and force_z() >= load_N:
            state["done"] = True
            rim_velocity[2] = 0.0
            return True
        return False

    rim_velocity[2] = 0.0
    res = solver.run(t0 + max_s, output_interval_s=output_interval_s, probes=probes,
                     stop_when=stop)
    return res, state["done"]


def pressed_session(rig, tire: TireFEModel, relax: bool = False) -> GroundSession:
    """A :class:`GroundSession` on ``tire`` built from a rigid-ground rig's fields (pressure,
    ``friction_1``, inflation and settle phases and damping, sidewall damping, target step,
    threads), inflated and pressed to ``rig.load_N`` at ``rig.press_speed_m_per_s``: the
    common start of the lateral and longitudinal rigs. With ``relax`` and a rig field
    ``relaxation_alpha_per_s`` set, :meth:`GroundSession.relax` from the end of the press on
    (quasi-static, displacement-controlled measurements only)."""
    sess = GroundSession(tire, rig.pressure_Pa, friction=rig.friction_1,
                         inflation_s=rig.inflation_s, settle_s=rig.settle_s,
                         inflation_alpha_per_s=rig.inflation_alpha_per_s,
                         sidewall_alpha_per_s=rig.sidewall_alpha_per_s,
                         target_dt_s=rig.target_dt_s, threads=rig.threads)
    sess.inflate()
    sess.press(rig.load_N, speed_m_per_s=rig.press_speed_m_per_s)
    alpha = getattr(rig, "relaxation_alpha_per_s", None)
    if relax and alpha:
        sess.relax(alpha)
    return sess


def join_histories(*runs) -> dict:
    """Concatenate the histories of consecutive runs (same columns)."""
    keys = runs[0].history.keys()
    return {k: np.concatenate([r.history[k] for r in runs]) for k in keys}


def steady_hold(t_s: np.ndarray, y: np.ndarray, t_from_s: float, t_to_s: float) -> float:
    """Mean of ``y`` over the hold ``t_from_s <= t <= t_to_s``, its start transient cut by
    :func:`identify.procedures.steady_mean` (MSER) when the window has enough samples."""
    sel = (t_s >= t_from_s - 1e-12) & (t_s <= t_to_s + 1e-12)
    if sel.sum() >= 20:
        from identify.procedures import steady_mean

        return steady_mean(t_s[sel], y[sel])[0]
    if not sel.any():
        raise ValueError("steady_hold: no sample in the hold window")
    return float(np.mean(y[sel]))

"""Step-release tests of the belt with the rim held, tire in the air (Sharifi 2020, Sec. 6.2.4
and 6.3): in-plane rotation (``k_btheta``, ``c_btheta``), out-of-plane translation (``k_by``,
``c_by``) and out-of-plane rotation (``k_bgamma``, ``c_bgamma``).

Stages: inflate with the rim held in all six dofs; then a load on the belt nodes (tread,
under tread, shoulder, crown plies: parts 1, 2, 3, 7) ramps smoothly over ``ramp_s``, is held
for ``hold_s`` and is removed at once; the belt oscillates for ``release_s``.

The held state is a static equilibrium, so how it is reached does not matter: with
``hold_alpha_per_s > 0`` every node carries that extra mass-proportional damping during the
ramp and the hold (dynamic relaxation: the oscillation the ramp excites dies out within a
fraction of a period, and the hold can be short), and it is removed at the release, so the
free decay shows the tire's own damping. Choose ``release_s`` to hold several periods of the
mode (the identification fits a damped sine over at least two cycles).

Loads (``force_N`` is the total force, default 6000 N as in the study's Fig. 6-3):

* ``"rotational"``: tangential (circumferential) force on every belt node, in proportion to
  its mass: a pure moment ``M = force_N * r_mean`` about the spin axis. Response: the belt's
  mass-weighted mean rotation about y (rad).
* ``"translational"``: lateral force (+y) on the belt nodes within ``patch_deg`` [10 deg] of
  the top and of the bottom of the tread, half on each. Response: mass-weighted mean lateral
  displacement of the belt (m).
* ``"camber"``: opposite lateral forces at the top (+y) and bottom (-y): a moment about the
  longitudinal axis x. Response: the belt's least-squares rotation about x (rad).

The study made its tread rigid for the rotational test; here the belt deforms as the FE model
says, and the response is the belt's mean motion. The record's rig entries carry the belt mass
and inertias from the mesh (``mass_kg``, ``inertia_kg_m2``) for ``identify``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..tire.model import SIDEWALL_PARTS, TireFEModel, hlfs_sidewall_damping
from ..tire.solver import ExplicitSolver, smooth_ramp
from .vertical import _jsonable, _make_record

__all__ = ["BeltStepReleaseRig", "BELT_PARTS"]

BELT_PARTS = (1, 2, 3, 7)
_KINDS = {"rotational": "rotational_step_release", "translational": "translational_step_release",
          "camber": "camber_step_release"}


@dataclass
class BeltStepReleaseRig:
    """Belt step-release test, rim held, no ground.

    Parameters
    ----------
    mode : ``"rotational"``, ``"translational"`` or ``"camber"``
    pressure_Pa : float (Pa), default 193e3
    force_N : float (N), default 6000
    ramp_s, hold_s, release_s : float (s), defaults 0.02, 0.06, 0.10
    inflation_s, settle_s : float (s), defaults 0.02, 0.01
    inflation_alpha_per_s : float (1/s), default 150 (all nodes, inflation only)
    sidewall_alpha_per_s : float (1/s), optional; default Table 3-5 at the pressure
    patch_deg : float (deg), default 10
    hold_alpha_per_s : float (1/s), default 0 (extra damping on every node during the ramp and
        the hold, removed at the release; ``alpha = 2 zeta omega``)
    target_dt_s : float (s), optional (mass scaling)
    threads : int, optional
    output_interval_s : float (s), default 2.5e-4
    """

    mode: str = "rotational"
    pressure_Pa: float = 193e3
    force_N: float = 6000.0
    ramp_s: float = 0.02
    hold_s: float = 0.06
    release_s: float = 0.10
    inflation_s: float = 0.02
    settle_s: float = 0.01
    inflation_alpha_per_s: float = 150.0
    sidewall_alpha_per_s: float | None = None
    patch_deg: float = 10.0
    hold_alpha_per_s: float = 0.0
    target_dt_s: float | None = None
    threads: int | None = None
    output_interval_s: float = 2.5e-4

    def __post_init__(self) -> None:
        if self.mode not in _KINDS:
            raise ValueError(f"BeltStepReleaseRig.mode must be one of {sorted(_KINDS)}, got "
                             f"{self.mode!r}")
        for name in ("pressure_Pa", "force_N", "ramp_s", "hold_s", "release_s", "inflation_s",
                     "patch_deg", "output_interval_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"BeltStepReleaseRig.{name} must be > 0, got {v!r}")
        if not (math.isfinite(self.hold_alpha_per_s) and self.hold_alpha_per_s >= 0):
            raise ValueError("BeltStepReleaseRig.hold_alpha_per_s must be >= 0 (1/s), got "
                             f"{self.hold_alpha_per_s!r}")

    def run(self, tire: TireFEModel) -> dict:
        model = tire.explicit_model(pressure_Pa=smooth_ramp(self.pressure_Pa, self.inflation_s),
                                    alpha_all_per_s=self.inflation_alpha_per_s)
        s = ExplicitSolver(model, target_dt_s=self.target_dt_s, dt_s=self.target_dt_s,
                           threads=self.threads)
        infl = s.run(self.inflation_s + self.settle_s, output_interval_s=2e-3)
        alpha = np.zeros(tire.mesh.n_nodes)
        alpha_sw = (hlfs_sidewall_damping(self.pressure_Pa) if self.sidewall_alpha_per_s is None
                    else self.sidewall_alpha_per_s)
        alpha[tire.part_nodes(SIDEWALL_PARTS)] = alpha_sw
        s.alpha[:] = alpha

        belt = np.setdiff1d(tire.part_nodes(BELT_PARTS), tire.mesh.bead_nodes)
        m = s.physical_mass[belt]
        x0 = s.x[belt].copy()
        th0 = np.arctan2(x0[:, 0], -x0[:, 2])
        r0 = np.hypot(x0[:, 0], x0[:, 2])
        mass = float(m.sum())
        I_y = float(np.sum(m * r0**2))
        I_x = float(np.sum(m * (x0[:, 1] ** 2 + x0[:, 2] ** 2)))
        t0 = s.t
        t_rel = t0 + self.ramp_s + self.hold_s
        ramp = smooth_ramp(1.0, self.ramp_s, t_start_s=t0)
        half = math.radians(self.patch_deg)
        near_bottom = np.abs(np.angle(np.exp(1j * th0))) <= half
        near_top = np.abs(np.angle(np.exp(1j * (th0 - np.pi)))) <= half
        mode = self.mode
        if mode == "rotational":
            w = m / mass
        else:
            w = np.zeros(len(belt))
            for sel, sign in ((near_bottom, 1.0), (near_top, 1.0 if mode == "translational"
                                                   else -1.0)):
                w[sel] = sign * 0.5 * m[sel] / m[sel].sum()
        state = {"scale": 0.0, "moment": 0.0}

        def belt_load(t, x, f_ext):
            a = ramp(t) if t < t_rel else 0.0
            state["scale"] = a
            if a == 0.0:
                state["moment"] = 0.0
                return
            F = self.force_N * a
            xb = x[belt]
            if mode == "rotational":
                r = np.hypot(xb[:, 0], xb[:, 2])
                # direction of a positive rotation about +y: e_y x r = (z, 0, -x) / r
                et = np.column_stack([xb[:, 2] / r, np.zeros(len(r)), -xb[:, 0] / r])
                fb = (F * w)[:, None] * et
                state["moment"] = float(np.sum(xb[:, 2] * fb[:, 0] - xb[:, 0] * fb[:, 2]))
            else:
                fb = np.zeros_like(xb)
                fb[:, 1] = F * w
                state["moment"] = float(np.sum(xb[:, 1] * fb[:, 2] - xb[:, 2] * fb[:, 1]))
            f_ext[belt] += fb

        model.nodal_load = belt_load

        def theta(sv):
            xb = sv.x[belt]
            d = np.angle(np.exp(1j * (np.arctan2(xb[:, 0], -xb[:, 2]) - th0)))
            # the angle from -z towards +x decreases under a positive rotation about +y
            return float(-np.sum(m * d) / mass)

        def y_mean(sv):
            return float(np.sum(m * (sv.x[belt, 1] - x0[:, 1])) / mass)

        def gamma(sv):
            dy = sv.x[belt, 1] - x0[:, 1]
            return float(-np.sum(m * x0[:, 2] * dy) / np.sum(m * x0[:, 2] ** 2))

        if mode == "rotational":
            probes = {"moment_N_m": lambda sv: state["moment"], "theta_rad": theta}
        elif mode == "translational":
            probes = {"force_N": lambda sv: self.force_N * state["scale"], "y_m": y_mean}
        else:
            probes = {"moment_N_m": lambda sv: state["moment"], "gamma_rad": gamma}
        s.alpha[:] = alpha + self.hold_alpha_per_s
        held = s.run(t_rel, output_interval_s=self.output_interval_s, probes=probes)
        s.alpha[:] = alpha
        # released: no load is left, and without a nodal-load callback the solver runs its
        # fused steps in whole output intervals instead of one step per call
        model.nodal_load = None
        state["scale"] = state["moment"] = 0.0
        res = s.run(t_rel + self.release_s, output_interval_s=self.output_interval_s,
                    probes=probes)
        h0, h = held.history, res.history
        after = h["t_s"] > h0["t_s"][-1]
        h = {k: np.concatenate([np.asarray(h0[k]), np.asarray(h[k])[after]]) for k in h}
        resp_name = [k for k in probes if k not in ("moment_N_m", "force_N")][0]
        load_name = "force_N" if mode == "translational" else "moment_N_m"
        hold = (h["t_s"] > t_rel - 0.25 * self.hold_s) & (h["t_s"] < t_rel)
        ss = float(h[resp_name][hold].mean())
        stiffness = float(h[load_name][hold].mean()) / ss if ss != 0 else float("nan")
        cols = {"t_s": h["t_s"], load_name: h[load_name], resp_name: h[resp_name]}
        rig = {k: v for k, v in asdict(self).items()
               if v is not None and k not in ("threads", "mode")}
        rig["mode"] = mode
        rig["sidewall_alpha_per_s"] = alpha_sw
        rig["mass_kg"] = mass
        rig["inertia_kg_m2"] = I_y if mode == "rotational" else I_x
        rig["mesh"] = asdict(tire.mesh.resolution)
        run = {"dt_s": s.dt, "steps": infl.steps + held.steps + res.steps,
               "wall_s": infl.wall_s + held.wall_s + res.wall_s,
               "energy_balance_error_1": max(infl.max_energy_balance_error,
                                             held.max_energy_balance_error,
                                             res.max_energy_balance_error),
               "steady_response": ss, "belt_mass_kg": mass, "belt_inertia_y_kg_m2": I_y,
               "belt_inertia_x_kg_m2": I_x, "mass_scaling": s.mass_scaling,
               "threads": s.threads}
        record = _make_record(_KINDS[mode], cols,
                              {"load_N": 0.0, "pressure_Pa": self.pressure_Pa,
                               "speed_m_per_s": 0.0}, _jsonable(rig),
                              {load_name: "load applied to the belt",
                               resp_name: "belt response (mass-weighted mean)"}, run)
        return {"record": record, "stiffness": stiffness, "run": run, "history": h}

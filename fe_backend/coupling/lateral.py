"""Lateral stiffness of the tire on soil: lateral spindle load, hold, release (Sharifi 2020,
Sec. 6.3.4, Eq. 6-44 to 6-51), the same procedure as on rigid ground
(:class:`fe_backend.rigs.LateralStiffnessRig`) with the rigid surface replaced by the SPH bed.

Stages (defaults in brackets):

1. Inflate with the rim held, place the settled bed ``gap_m`` under the tread, press the rim
   down at ``press_speed_m_per_s`` [0.2 m/s] until the soil force reaches ``load_N``
   [5895 N]; then the vertical dof is load-controlled by the constant load (``vertical=
   "load"``; ``"held"`` keeps the pressed height, as the rigid rig's displacement control
   does) and the wheel rests for ``rest_s`` [0.03 s] (the soil creeps under the load). The
   mean lateral soil force over the second half of the rest is the zero of the applied force
   (the tire pressed into a lattice is not exactly centred).
2. Lateral load. ``control="displacement"`` [default]: the rim (rotations held, no spin)
   moves along +y at a speed rising smoothly over ``blend_s`` [5 ms] to ``speed_m_per_s``
   [0.05 m/s] until the lateral soil reaction, averaged exponentially over ``filter_s``
   [2 ms], reaches ``lateral_force_N`` [1500 N]; the rim is then held for ``hold_s``.
   ``control="force"`` (the study's procedure): the rim is freed laterally and a force
   rising smoothly over ``ramp_s`` [0.03 s] to ``lateral_force_N`` is applied and held for
   ``hold_s`` [0.05 s].
3. Release: the lateral dof is freed with no load for ``release_s`` [0.15 s]; the wheel
   oscillates back on the tire and soil, and the decay gives the damping.

``k_l_tot_soil`` = steady hold force / held lateral displacement (MSER mean of the hold,
:func:`fe_backend.rigs._ground.steady_hold`), the definition of the rigid-ground rig, so the
two compare directly; the loading slope over 20-100 % of the force
(:func:`identify.slopes.ols_line`) is ``k_l_tot_soil_slope_N_per_m``. The record (kind
``lateral_step_release_soil``: ``force``, ``y``; rig ``mass_kg`` the oscillating wheel mass
and, when given, ``k_l_N_per_m`` the rigid-ground value) gives ``k_l_tot_soil``,
``c_l_soil`` and the series soil spring of Eq. 6-44 through
:func:`identify.procedures.from_record`. :func:`lateral_soil_vs_rigid` runs the same procedure
on soil and on rigid ground (:func:`rigid_ground_lateral`) with the same tire and settings.

A soil spring in series with the tire can only lower the total stiffness; the study's Table
6-13 has the total on clayey loam above its rigid-ground value at all nine conditions, so its
Eq. 6-44 yields a negative soil spring (printed as its absolute value). On soil the tire also
gains parallel paths the flat rigid surface lacks: the rut walls and the soil heaped against
the sidewall and shoulder resist the lateral motion in bearing, not only by friction; the rig
measures how these compete with the soil's compliance.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from rigidring.params import ParameterError
from rigidring.records import Record

from ..tire.solver import smooth_ramp
from .rigs import _CoupledRig, _jsonable, _positive
from .session import forces_from_impulse

__all__ = ["LateralOnSoilRig", "lateral_soil_vs_rigid", "rigid_ground_lateral", "rigid_ground_rig"]


@dataclass
class LateralOnSoilRig(_CoupledRig):
    """Lateral step-release test on a soil bed.

    Parameters
    ----------
    load_N : float (N), vertical load, default 5895 (the rigid rig's)
    lateral_force_N : float (N), default 1500 (Sec. 6.3.4)
    control : ``"displacement"`` (default) or ``"force"``, see the module docstring
    speed_m_per_s, blend_s : float (m/s, s), lateral rim speed and its smooth start
        (displacement control), defaults 0.05, 0.005
    ramp_s : float (s), force ramp (force control), default 0.03
    hold_s, release_s : float (s), defaults 0.05, 0.15
    rest_s : float (s), rest under the vertical load before the lateral stage, default 0.03
    vertical : ``"load"`` (default: constant vertical load) or ``"held"`` (pressed height)
    filter_s : float (s), averaging of the stop test on the force, default 0.002
    max_s : float (s), longest lateral loading before giving up, default 0.5
    press_speed_m_per_s, max_press_s : lowering onto the soil (m/s, s), 0.2 and 1.0
    k_l_rigid_N_per_m : float (N/m), optional, rigid-ground k_l at the same condition
        (written in the record for Eq. 6-44)
    output_interval_s : float (s), default 5e-4
    pressure_Pa, soil, bed, friction_angle_deg, inflation_s, settle_s, target_dt_s,
    cache_dir : see :class:`fe_backend.coupling.SoilSinkageRig`
    """

    load_N: float = 5895.0
    lateral_force_N: float = 1500.0
    control: str = "displacement"
    speed_m_per_s: float = 0.05
    blend_s: float = 0.005
    ramp_s: float = 0.03
    hold_s: float = 0.05
    release_s: float = 0.15
    rest_s: float = 0.03
    vertical: str = "load"
    filter_s: float = 2e-3
    max_s: float = 0.5
    press_speed_m_per_s: float = 0.2
    max_press_s: float = 1.0
    k_l_rigid_N_per_m: float | None = None
    output_interval_s: float = 5e-4

    def __post_init__(self):
        _positive(self, ("pressure_Pa", "load_N", "lateral_force_N", "speed_m_per_s",
                         "blend_s", "ramp_s", "hold_s", "rest_s", "filter_s", "max_s",
                         "press_speed_m_per_s", "max_press_s", "output_interval_s"))
        if not (math.isfinite(self.release_s) and self.release_s >= 0):
            raise ParameterError(f"LateralOnSoilRig.release_s must be >= 0 s, got "
                                 f"{self.release_s!r}")
        if self.control not in ("displacement", "force"):
            raise ParameterError(f"LateralOnSoilRig.control must be 'displacement' or 'force', "
                                 f"got {self.control!r}")
        if self.vertical not in ("load", "held"):
            raise ParameterError(f"LateralOnSoilRig.vertical must be 'load' or 'held', got "
                                 f"{self.vertical!r}")
        if self.k_l_rigid_N_per_m is not None:
            _positive(self, ("k_l_rigid_N_per_m",))

    def run(self, tire, bed=None) -> dict:
        """Run on ``tire`` (and ``bed``, default the cached virgin bed); returns ``{"record",
        "k_l_tot_soil_N_per_m", "k_l_tot_soil_slope_N_per_m", "bed", "run"}``."""
        from identify.slopes import ols_line

        from ..rigs._ground import steady_hold

        wall = time.perf_counter()
        bed, source = self._bed(bed)
        ses = self._session(tire, bed, x_start_m=0.5 * bed.spec.length_m)
        ses.inflate()
        ses.press(self.load_N, speed_m_per_s=self.press_speed_m_per_s,
                  max_s=self.max_press_s, output_interval_s=self.output_interval_s)
        if not ses.reached_load:
            raise RuntimeError(f"LateralOnSoilRig: the soil force did not reach "
                               f"{self.load_N:g} N within max_press_s = {self.max_press_s} s")
        if self.vertical == "load":
            ses.to_load_control(self.load_N)
        s, c = ses.solver, ses.coupling
        y0 = float(s.body_centre()[1])
        # rest under the load: the zero of the lateral force
        t_rest, j_rest = s.t, c.tire_impulse.copy()
        rest = ses.move(lambda tau: (0.0, 0.0, 0.0), self.rest_s,
                        output_interval_s=self.output_interval_s, sidewall_alpha_per_s=None)
        fy_rest = forces_from_impulse(rest.history["t_s"], rest.history["impulse_y_N_s"],
                                      t_rest, j_rest[1])
        f0 = float(-fy_rest[fy_rest.size // 2:].mean()) if fy_rest.size >= 2 else 0.0
        t_load = s.t
        j0 = c.tire_impulse.copy()
        state = {"t_stop": None, "ema": 0.0, "t": t_load}

        def applied(sv):
            return -float(c.force_on_tire[1]) - f0

        if self.control == "displacement":
            ramp = smooth_ramp(self.speed_m_per_s, self.blend_s)

            def velocity(tau):
                return (0.0, 0.0 if state["t_stop"] is not None else ramp(tau), 0.0)

            def stop(sv, tau):
                w = min(1.0, (sv.t - state["t"]) / self.filter_s)
                state["ema"] += w * (applied(sv) - state["ema"])
                state["t"] = sv.t
                if state["t_stop"] is None and state["ema"] >= self.lateral_force_N:
                    state["t_stop"] = sv.t
                return (state["t_stop"] is not None
                        and sv.t >= state["t_stop"] + self.hold_s - 0.5 * sv.dt)

            load_run = ses.move(velocity, self.max_s + self.hold_s, stop=stop,
                                output_interval_s=self.output_interval_s,
                                sidewall_alpha_per_s=None)
        else:
            ramp = smooth_ramp(self.lateral_force_N, self.ramp_s)
            s.body.fixed[1] = False
            t_hold_end = t_load + self.ramp_s + self.hold_s

            def stop(sv):
                ses.rim_load[1] = ramp(sv.t - t_load + sv.dt)
                return False

            stop(s)
            load_run = s.run(t_hold_end, output_interval_s=self.output_interval_s,
                             probes={**ses.probes(),
                                     "wheel_y_m": lambda sv: float(sv.body_centre()[1])},
                             stop_when=stop)
            ses.runs.append(load_run)
            state["t_stop"] = t_load + self.ramp_s
        reached = state["t_stop"] is not None
        t_rel = s.t
        runs = [load_run]
        if self.release_s > 0:
            s.body.fixed[1] = False
            ses.rim_load[1] = 0.0
            ses.rim_velocity[1] = 0.0
            rel = s.run(t_rel + self.release_s, output_interval_s=self.output_interval_s,
                        probes={**ses.probes(),
                                "wheel_y_m": lambda sv: float(sv.body_centre()[1])})
            ses.runs.append(rel)
            runs.append(rel)
        h = {k: np.concatenate([r.history[k] for r in runs])
             for k in ("t_s", "impulse_y_N_s", "impulse_z_N_s", "wheel_y_m", "sinkage_m",
                       "contacts_1")}
        fy = forces_from_impulse(h["t_s"], h["impulse_y_N_s"], t_load, j0[1])
        fz = forces_from_impulse(h["t_s"], h["impulse_z_N_s"], t_load, j0[2])
        y = h["wheel_y_m"] - y0
        t = h["t_s"]
        if self.control == "displacement":
            force = np.where(t <= t_rel + 1e-12, -fy - f0, 0.0)
        else:
            force = np.where(t <= t_rel + 1e-12, ramp(t - t_load), 0.0)
        k = k_slope = y_hold = f_hold = float("nan")
        if reached:
            t_from = state["t_stop"] if self.control == "displacement" else t_load + self.ramp_s
            y_hold = steady_hold(t, y, t_from, t_rel)
            f_hold = steady_hold(t, force, t_from, t_rel)
            k = f_hold / y_hold if y_hold > 0 else float("nan")
            up = (t <= state["t_stop"] + 1e-12) & (force >= 0.2 * self.lateral_force_N)
            if up.sum() >= 3:
                k_slope = float(ols_line(y[up], force[up])[0])
        # apply the pending block of impulses: the soil's work is then complete
        bed_out = ses.final_bed({"rig": "LateralOnSoilRig", "load_N": self.load_N})
        run = {"reached_load": bool(ses.reached_load), "reached_force": reached,
               "wall_s": time.perf_counter() - wall,
               "energy_balance_error_1": ses.energy_balance_error(),
               "coupling_energy_J": dict(c.energy), "card_source": source,
               "soil_steps_1": c.soil_steps, "tire_steps_1": s.steps,
               "force_baseline_N": f0, "y_hold_m": y_hold, "force_hold_N": f_hold,
               "k_l_tot_soil_N_per_m": k, "k_l_tot_soil_slope_N_per_m": k_slope,
               "t_release_s": t_rel - t_load,
               "t_hold_start_s": (state["t_stop"] - t_load) if reached else None,
               "soil_fz_hold_N": (steady_hold(t, fz, state["t_stop"], t_rel) if reached
                                  else float("nan")),
               "residual_y_after_release_m": float(y[-1]) if self.release_s > 0 else None,
               "sinkage_before_lateral_m": float(h["sinkage_m"][0])}
        rig = {**self._rig_dict(bed), **ses.settings(), "mass_kg": float(s.body_mass)}
        if self.k_l_rigid_N_per_m is not None:
            rig["k_l_N_per_m"] = rig.pop("k_l_rigid_N_per_m")
        cond = {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa, "speed_m_per_s": 0.0}
        cols = {"t_s": t - t_load, "force_N": force, "y_m": y, "soil_fy_N": fy,
                "soil_fz_N": fz, "sinkage_m": h["sinkage_m"], "contacts_1": h["contacts_1"]}
        run["release"] = _release_summary(cols, float(s.body_mass), self.k_l_rigid_N_per_m)
        rec = Record.from_columns(
            "lateral_step_release_soil",
            cols, condition=cond, rig=_jsonable(rig), source="fe_backend.coupling.LateralOnSoilRig",
            descriptions={"t_s": "time from the start of the lateral loading",
                          "force_N": "lateral force applied to the tire through the rim "
                                     "(minus the soil's lateral reaction, less its value at "
                                     "rest, in displacement control); 0 after the release",
                          "y_m": "rim lateral displacement from its rest position",
                          "soil_fy_N": "lateral soil force on the tire (mean over the sample)",
                          "soil_fz_N": "vertical soil force on the tire",
                          "sinkage_m": "lowest tread point below the virgin soil surface",
                          "contacts_1": "soil particles in contact with the tire"},
            run=_jsonable(run), soil_card=bed.card.as_dict())
        return {"record": rec, "k_l_tot_soil_N_per_m": k, "k_l_tot_soil_slope_N_per_m": k_slope,
                "bed": bed_out, "run": run}


def _release_summary(cols: dict, mass_kg: float, k_l_rigid) -> dict:
    """Damping from the release transient (:func:`identify.procedures.lateral_stiffness_soil`
    with the wheel mass), or why it cannot be identified (e.g. no oscillation: the soil
    holds the wheel, or the decay is overdamped)."""
    from identify.procedures import lateral_stiffness_soil
    from identify.signals import IdentificationError

    try:
        r = lateral_stiffness_soil(cols["t_s"], cols["force_N"], cols["y_m"], mass_kg=mass_kg,
                                   k_l_N_per_m=k_l_rigid if k_l_rigid else 1e30)
    except IdentificationError as exc:
        return {"identified": False, "reason": str(exc)}
    keep = ("k_l_tot_soil", "c_l_soil", "zeta", "omega_n")
    return {"identified": True, **{f"{k}": float(r.value[k]) for k in keep if k in r.value},
            "notes": list(r.notes)}


def rigid_ground_rig(rig: LateralOnSoilRig, threads: int | None = 1):
    """The rigid-ground lateral rig (:class:`fe_backend.rigs.LateralStiffnessRig`) with the
    soil rig's settings: pressure, loads, ramp, hold, release, speeds, inflation phases, mass
    scaling, ``control``, and Coulomb friction ``tan(rig.friction_angle_deg)`` (the
    soil-rubber one)."""
    from ..rigs.lateral import LateralStiffnessRig

    return LateralStiffnessRig(
        pressure_Pa=rig.pressure_Pa, load_N=rig.load_N, lateral_force_N=rig.lateral_force_N,
        ramp_s=rig.ramp_s, hold_s=rig.hold_s, release_s=max(rig.release_s, 1e-9),
        friction_1=math.tan(math.radians(rig.friction_angle_deg)),
        target_dt_s=rig.target_dt_s, threads=threads, output_interval_s=rig.output_interval_s,
        control=rig.control, speed_m_per_s=rig.speed_m_per_s, blend_s=rig.blend_s,
        press_speed_m_per_s=rig.press_speed_m_per_s, inflation_s=rig.inflation_s,
        settle_s=rig.settle_s, max_s=rig.max_s)


def rigid_ground_lateral(tire, rig: LateralOnSoilRig, threads: int | None = 1,
                         damped_rest_s: float = 0.1, rest_alpha_per_s: float = 150.0) -> dict:
    """The soil rig's procedure on flat rigid ground: inflate and press to ``rig.load_N`` as
    the rigid-ground rigs do (:func:`fe_backend.rigs._ground.pressed_session` on
    :func:`rigid_ground_rig`), load
    control of the vertical dof (as the soil rig's default), a rest of ``damped_rest_s``
    (s) with mass-proportional damping ``rest_alpha_per_s`` (1/s) on all nodes (freed under
    the load, the wheel bounces on the tire at about 10 Hz, barely damped: undamped it is
    still at 2.1 kN for a 1.5 kN load when the lateral stage starts; the soil damps that
    bounce itself), the study's sidewall damping back, then the lateral rim drive
    to ``rig.lateral_force_N`` and hold (:meth:`fe_backend.rigs._ground.GroundSession.drive`,
    which zeroes the force on a rest of ``rig.rest_s`` first); Coulomb friction
    ``tan(rig.friction_angle_deg)``. Returns ``{"k_l_N_per_m" (hold force / held
    displacement), "k_l_slope_N_per_m" (loading slope over 20-100 %), "force_hold_N",
    "displacement_hold_m", "ground_fz_hold_N", "energy_balance_error_1", "wall_s"}``."""
    from identify.slopes import ols_line

    from ..rigs._ground import pressed_session, steady_hold

    wall = time.perf_counter()
    sess = pressed_session(rigid_ground_rig(rig, threads), tire)
    sess.to_load_control(rig.load_N)
    s = sess.solver
    alpha = s.alpha.copy()
    s.alpha[:] = rest_alpha_per_s
    sess.runs.append(s.run(s.t + damped_rest_s, output_interval_s=rig.output_interval_s))
    s.alpha[:] = alpha
    res, t_stop = sess.drive(1, rig.lateral_force_N, rig.speed_m_per_s, blend_s=rig.blend_s,
                             hold_s=rig.hold_s, max_s=rig.max_s, baseline_s=rig.rest_s,
                             output_interval_s=rig.output_interval_s,
                             filter_s=rig.filter_s)
    out = {"k_l_N_per_m": float("nan"), "k_l_slope_N_per_m": float("nan"),
           "force_hold_N": float("nan"), "displacement_hold_m": float("nan"),
           "ground_fz_hold_N": float("nan"), "reached_force": t_stop is not None}
    if t_stop is not None:
        h = res.history
        t_end = t_stop + rig.hold_s
        y = steady_hold(h["t_s"], h["displacement_m"], t_stop, t_end)
        f = steady_hold(h["t_s"], h["force_N"], t_stop, t_end)
        up = (h["t_s"] <= t_stop + 1e-12) & (h["force_N"] >= 0.2 * rig.lateral_force_N)
        out.update({"k_l_N_per_m": f / y if y > 0 else float("nan"), "force_hold_N": f,
                    "displacement_hold_m": y,
                    "ground_fz_hold_N": steady_hold(h["t_s"], h["ground_fz_N"], t_stop, t_end)})
        if up.sum() >= 3:
            out["k_l_slope_N_per_m"] = float(ols_line(h["displacement_m"][up],
                                                      h["force_N"][up])[0])
    out["energy_balance_error_1"] = sess.energy_balance_error()
    out["wall_s"] = time.perf_counter() - wall
    return out


def lateral_soil_vs_rigid(tire, rig: LateralOnSoilRig | None = None, bed=None,
                          threads: int | None = 1) -> dict:
    """Lateral stiffness of ``tire`` on soil and on rigid ground with the same procedure.

    ``rigid`` is :func:`rigid_ground_lateral`: the soil rig's stages on flat rigid ground
    (same pressure, loads, speeds, hold, rest, inflation phases, mass scaling, vertical load
    control, Coulomb friction ``tan(friction_angle_deg)`` equal to the soil-rubber one).
    ``rigid_held`` is the standard rigid-ground rig (:class:`fe_backend.rigs.
    LateralStiffnessRig`, ``control`` as the soil rig's), which in displacement control holds
    the rim at its pressed height: its vertical force then drifts (9 kN -> 7.9 kN at the
    hold on the tiny tire), so it is reported, not compared. Returns ``{"soil", "rigid",
    "rigid_held", "k_l_tot_soil_N_per_m", "k_l_N_per_m", "ratio_1"}`` (ratio = soil / rigid;
    the soil record carries ``k_l_N_per_m`` for Eq. 6-44).
    """
    from dataclasses import replace

    rig = rig or LateralOnSoilRig()
    rigid = rigid_ground_lateral(tire, rig, threads)
    held = rigid_ground_rig(rig, threads).run(tire)
    k_rigid = float(rigid["k_l_N_per_m"])
    soil = replace(rig, k_l_rigid_N_per_m=k_rigid if k_rigid > 0 else None).run(tire, bed)
    k_soil = float(soil["k_l_tot_soil_N_per_m"])
    return {"soil": soil, "rigid": rigid, "rigid_held": held, "k_l_tot_soil_N_per_m": k_soil,
            "k_l_N_per_m": k_rigid, "ratio_1": k_soil / k_rigid}

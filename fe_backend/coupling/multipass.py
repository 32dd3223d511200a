"""FE-SPH multi-pass rolling resistance: the towed tire three times over the same clayey-loam
bed at 193 kPa, for each load of the measurements (2, 3, 4 kN), and its validation case.

For each load a fresh settled bed is taken (:func:`~fe_backend.coupling.bed.cached_bed`) and
the tire rolls over it ``passes`` times with :class:`~fe_backend.coupling.RollingResistanceRig`
(towed at 1 m/s, spin free, rrc = |F_x| / F_z of the soil force over the steady part of each
pass, Sharifi 2020 Eq. 6-55); every pass after the first starts from the soil the previous
pass left (rut, compaction and stresses kept), as in the soil bin. :func:`run_multipass`
returns the coefficient and the rut depth per pass and load with what each run measured
(settings, wall time, energy balance); :func:`multipass_result` turns it into the validation
runner's case result against ``multipass_rrc_measured.csv`` (measured passes 1 and 2; pass 3
is not measured there and is predicted for the record). The error the study quotes for its own
FE-SPH model is the mean absolute error of pass 2 over the three loads, 0.031; the same figure
is computed here, with the one over passes 1-2.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, Sec. 6.3 (rolling resistance, multi-pass).
Holm, I.C. (1969). Multi-pass behaviour of pneumatic tires. J. Terramechanics 6(3), 47-71.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from rigidring.params import ParameterError

__all__ = ["MultipassSettings", "run_multipass", "multipass_result", "measured_multipass",
           "multipass_cause"]

#: the study's own FE-SPH pass-2 mean absolute error (Sharifi 2020, Sec. 6.3; issue 8)
STUDY_PASS2_MAE = 0.031


@dataclass(frozen=True)
class MultipassSettings:
    """Settings of the FE-SPH multi-pass case (SI; every field is recorded).

    Parameters
    ----------
    loads_N : tuple of float (N), one bed per load, default (2000, 3000, 4000) (the
        measurements' loads)
    pressure_Pa : float (Pa), inflation, default 193e3
    passes : int, passes over the same soil, default 3
    speed_m_per_s : float (m/s), towing speed, default 1.0
    bed : dict, :class:`~fe_backend.coupling.BedSpec` fields; default the ``coarse`` preset
        (1.4 x 0.48 x 0.24 m, 40 mm particles)
    x_start_m : float (m), wheel centre from the bed's rear wall at the start, default 0.3
    distance_m : float (m) or None, rolled distance per pass; default the bed length minus
        the start and a 0.3 m margin (0.8 m on ``coarse``)
    steady_after_m : float (m), the steady part of a pass starts after this distance, 0.25
    target_dt_s : float (s), tire mass scaling, default 2e-5 (the coupled rigs' CI setting)
    inflation_s, settle_s : float (s), inflation ramp and hold, defaults 0.02 and 0.01
    friction_angle_deg : float (deg), soil-rubber friction angle, default 25 (assumed)
    """

    loads_N: tuple = (2000.0, 3000.0, 4000.0)
    pressure_Pa: float = 193e3
    passes: int = 3
    speed_m_per_s: float = 1.0
    bed: dict = field(default_factory=dict)
    x_start_m: float = 0.3
    distance_m: float | None = None
    steady_after_m: float = 0.25
    target_dt_s: float | None = 2e-5
    inflation_s: float = 0.02
    settle_s: float = 0.01
    friction_angle_deg: float = 25.0

    def __post_init__(self):
        object.__setattr__(self, "loads_N", tuple(float(w) for w in self.loads_N))
        if not self.loads_N or min(self.loads_N) <= 0:
            raise ParameterError(f"MultipassSettings.loads_N must be loads > 0 N, got "
                                 f"{self.loads_N!r}")
        if int(self.passes) != self.passes or self.passes < 2:
            raise ParameterError(f"MultipassSettings.passes must be a whole number >= 2, got "
                                 f"{self.passes!r}")
        for name in ("pressure_Pa", "speed_m_per_s", "x_start_m", "steady_after_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"MultipassSettings.{name} must be > 0, got {v!r}")

    def bed_spec(self):
        """The :class:`~fe_backend.coupling.BedSpec` of :attr:`bed` (``coarse`` if empty)."""
        from .bed import BED_PRESETS, BedSpec

        if not self.bed:
            return BED_PRESETS["coarse"]
        try:
            return BedSpec(**self.bed)
        except TypeError as exc:
            raise ParameterError(f"MultipassSettings.bed: {exc}; expected BedSpec fields "
                                 "(length_m, width_m, depth_m, spacing_m, ...)") from None

    def as_dict(self) -> dict:
        d = asdict(self)
        d["loads_N"] = list(self.loads_N)
        d["bed"] = asdict(self.bed_spec())
        return d


def run_multipass(tire, card, settings: MultipassSettings | None = None, *,
                  cache_dir=None, log=None) -> dict:
    """Roll the towed ``tire`` ``settings.passes`` times over one fresh bed of soil ``card``
    per load.

    Parameters
    ----------
    tire : fe_backend.tire.model.TireFEModel
    card : fe_backend.soil.SoilCard, the soil (e.g. the calibrated clayey loam)
    settings : MultipassSettings, default ``MultipassSettings()``
    cache_dir : path, optional, settled-bed cache (default the coupling's)
    log : callable(str), optional, progress messages

    Returns
    -------
    dict
        ``{"per_load": [{"load_N", "rrc_per_pass_1", "rut_depth_per_pass_m",
        "sinkage_steady_per_pass_m", "wall_s", "energy_balance_error_1", "coupling_energy_J",
        "soil_steps_1", "tire_steps_1"}, ...], "settings", "card", "wall_s", "coupling"}``
        (SI; the rut is the mean surface drop over the wheel centre's path, inner half of the
        tire width; the steady sinkage is the mean lowest tread point below the virgin
        surface over the steady part of the pass).
    """
    from .bed import cached_bed
    from .rigs import RollingResistanceRig

    st = settings or MultipassSettings()
    spec = st.bed_spec()
    log = log or (lambda msg: None)
    wall = time.perf_counter()
    per_load, coupling = [], None
    for load in st.loads_N:
        w0 = time.perf_counter()
        bed = cached_bed(card, spec, cache_dir)
        rig = RollingResistanceRig(
            pressure_Pa=st.pressure_Pa, load_N=load, speed_m_per_s=st.speed_m_per_s,
            passes=int(st.passes), distance_m=st.distance_m, steady_after_m=st.steady_after_m,
            x_start_m=st.x_start_m, bed=spec, friction_angle_deg=st.friction_angle_deg,
            target_dt_s=st.target_dt_s, inflation_s=st.inflation_s, settle_s=st.settle_s)
        out = rig.run(tire, bed=bed)
        run, rec = out["run"], out["record"]
        c = rec.columns
        sink = []
        for p in range(1, int(st.passes) + 1):
            sel = c["pass"] == p
            steady = sel & (c["wheel_x"] >= st.steady_after_m)
            sink.append(float(np.mean(c["sinkage"][steady if steady.any() else sel])))
        coupling = rec.rig.get("coupling", coupling)
        passes = run["passes"]
        entry = {"load_N": load, "rrc_per_pass_1": [float(r) for r in out["rrc"]],
                 "rut_depth_per_pass_m": [float(r) for r in out["rut_depth_m"]],
                 "sinkage_steady_per_pass_m": sink, "wall_s": time.perf_counter() - w0,
                 "energy_balance_error_1": max(p["energy_balance_error_1"] for p in passes),
                 "coupling_energy_J": [p["coupling_energy_J"] for p in passes],
                 "soil_steps_1": [p["soil_steps_1"] for p in passes],
                 "tire_steps_1": [p["tire_steps_1"] for p in passes],
                 "distance_m": run["distance_m"]}
        per_load.append(entry)
        log(f"multipass {load:g} N: rrc {', '.join(f'{r:.3f}' for r in entry['rrc_per_pass_1'])}"
            f"; rut {', '.join(f'{1e3 * r:.1f}' for r in entry['rut_depth_per_pass_m'])} mm; "
            f"{entry['wall_s']:.0f} s")
    return {"per_load": per_load, "settings": st.as_dict(), "card": card.as_dict(),
            "coupling": coupling, "wall_s": time.perf_counter() - wall}


def measured_multipass() -> list:
    """The measured rolling-resistance coefficients (``multipass_rrc_measured.csv``, read
    and checked by :func:`identify.diagnose.multipass.read_multipass`) as
    ``[{"load_N", "pressure_Pa", "pass", "rrc"}]`` (passes 1-2 at 2, 3, 4 kN, 193 kPa)."""
    from identify.diagnose.multipass import read_multipass
    from rigidring.reference import data_path

    cols = read_multipass(data_path("multipass_rrc_measured.csv"))
    return [{"load_N": float(w), "pressure_Pa": 1e3 * float(p), "pass": int(k), "rrc": float(r)}
            for w, p, k, r in zip(cols["load_N"], cols["pressure_kPa"], cols["pass"],
                                  cols["rrc_measured"])]


def multipass_result(sim: dict, measured: list | None = None) -> dict:
    """The validation runner's case result (``{"value", "details"}`` or ``{"value": None,
    "reason", "details"}``) of a :func:`run_multipass` output.

    ``value`` is the mean simulated pass-2 coefficient over the measured loads (the case's
    measured value is the mean measured pass-2 coefficient); ``details`` holds per load and
    pass the simulated and measured coefficients, the mean absolute errors over pass 2 (the
    study's own FE-SPH figure: 0.031) and over passes 1-2, the pass-3 predictions (not
    measured), the rut depths, and the run settings, wall times and energy balance.
    """
    measured = measured_multipass() if measured is None else measured
    by = {(float(e["load_N"]), p + 1): r for e in sim["per_load"]
          for p, r in enumerate(e["rrc_per_pass_1"])}
    pairs = [(m, by.get((m["load_N"], m["pass"]))) for m in measured
             if math.isclose(m["pressure_Pa"], sim["settings"]["pressure_Pa"], rel_tol=1e-6)]
    rows = [{"load_N": m["load_N"], "pass": m["pass"], "rrc_measured": m["rrc"],
             "rrc_simulated": s, "error": None if s is None else s - m["rrc"]}
            for m, s in pairs]
    details = {
        "definition": "towed tire, spin free, rrc = |F_x| / F_z over the steady part of each "
                      "pass; one fresh bed per load, passes on the same soil",
        "per_point": rows,
        "pass3_predicted": [{"load_N": e["load_N"], "rrc_simulated": e["rrc_per_pass_1"][2]}
                            for e in sim["per_load"] if len(e["rrc_per_pass_1"]) >= 3],
        "per_load": sim["per_load"], "settings": sim["settings"], "card": sim["card"],
        "coupling": sim.get("coupling"), "rig_wall_s": sim["wall_s"],
        "energy_balance_error_1": max(e["energy_balance_error_1"] for e in sim["per_load"]),
        "mae_reference_study_fe_sph_pass2": STUDY_PASS2_MAE}
    done = [r for r in rows if r["error"] is not None]
    if not done:
        return {"value": None, "details": details, "reason": (
            "no simulated pass at a measured load and pressure (measured at "
            f"{sorted({m['load_N'] for m in measured})} N)")}
    p2 = [r for r in done if r["pass"] == 2]
    details["mae_passes_1_2"] = float(np.mean([abs(r["error"]) for r in done]))
    details["mae_pass2"] = float(np.mean([abs(r["error"]) for r in p2])) if p2 else None
    details["mae_pass1"] = _mae([r for r in done if r["pass"] == 1])
    if not p2:
        return {"value": None, "details": details,
                "reason": "no simulated second pass at a measured load"}
    return {"value": float(np.mean([r["rrc_simulated"] for r in p2])), "details": details}


def _mae(rows):
    return float(np.mean([abs(r["error"]) for r in rows])) if rows else None


def multipass_cause(base: dict, ext: dict) -> tuple:
    """(cause, extended description) of the multi-pass case from the two variants' results
    (study card, calibrated card), composed from what the runs measured."""
    def prof(res):
        d = res["details"]
        per = ", ".join(
            f"{e['load_N'] / 1e3:g} kN " + "/".join(f"{r:.3f}" for r in e["rrc_per_pass_1"])
            + " (rut " + "/".join(f"{1e3 * z:.0f}" for z in e["rut_depth_per_pass_m"]) + " mm)"
            for e in d["per_load"])
        mae = d.get("mae_pass2")
        return per + (f"; pass-2 MAE {mae:.3f}" if mae is not None else "")

    meas = ", ".join(f"{r['load_N'] / 1e3:g} kN pass {r['pass']} {r['rrc_measured']:.3f}"
                     for r in base["details"]["per_point"])
    return (f"rrc per pass (FE-SPH, towed tire on one bed per load): study card {prof(base)}; "
            f"calibrated card {prof(ext)}; measured {meas}; the study's own FE-SPH pass-2 "
            f"MAE {STUDY_PASS2_MAE}",
            "calibrated clayey-loam card (compaction cap) under the same tire")

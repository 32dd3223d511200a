"""Coupled FE tire - SPH soil virtual tests, each writing a :class:`rigidring.records.Record`.

* :class:`SoilSinkageRig` (kind ``soil_vertical_stiffness``): the inflated tire is pressed
  into a settled bed at a slow constant rim speed up to the largest load (default 3, 6, 9 kN,
  Sharifi 2020, Sec. 6.2.5); the record holds the soil force, the sinkage (lowest tread point
  below the virgin surface), the rim travel and the tire deflection; ``k_soil = load /
  sinkage`` (Eq. 6-16) and the total stiffness on soil ``load / rim travel`` are read at each
  load. :func:`identify.procedures.from_record` runs ``soil_vertical_stiffness`` on it.
* :class:`RollingResistanceRig` (kind ``rolling_resistance``, or
  ``rolling_resistance_multipass`` with a ``pass`` column for several passes): the tire is
  lowered onto the bed to the load, then towed at constant speed (default 1 m/s) with its spin
  free; rrc = |F_x| / F_z of the soil force on the tire over the steady part of each pass
  (Eq. 6-55). Every pass after the first starts from the soil the previous pass left (rut,
  compaction and stresses kept); the rut depth of each pass is measured on the track.
* :class:`StressAtDepthRig` (kind ``soil_stress_at_depth``): the tire at 2 kN rolls at 1 m/s
  over probes buried at 100-400 mm under the middle of its track (Sharifi 2020, Ch. 5); a
  probe is the set of particles in a 100 x 100 mm square one spacing thick, and reads their
  mean vertical stress (compression positive). The peak of the tire-induced stress (the
  reading minus its value in the settled bed before the tire touches the soil, as a buried
  pressure cell zeroed after burial reads it) is reported per depth, with the total. The study's box (400 x 200 x 240 mm) is narrower
  than the tire and shallower than its deepest plate: its depths 300 and 400 mm cannot be in
  it, so the bed here is wider and 600 mm deep.

Defaults are those of the study where it gives them; the soil-rubber friction angle (25 deg),
the tire mass scaling and the bed sizes are stated assumptions, written in every record.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, Ch. 5 and Sec. 6.2.5, 6.3.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from rigidring.params import ParameterError
from rigidring.records import Record

from .bed import BED_PRESETS, BedSpec, SoilBed, cached_bed
from .session import SoilTireSession, forces_from_impulse

__all__ = ["SoilSinkageRig", "RollingResistanceRig", "StressAtDepthRig", "soil_card",
           "MEASURED_FRICTION_DEG", "froehlich_stress", "froehlich_rectangle",
           "contact_footprint"]

#: Mohr-Coulomb friction angles (deg) used with the study's cards (which do not hold one):
#: clayey loam measured 30.51 (soil_calibration_targets.csv), LETE sand 31.1 (published)
MEASURED_FRICTION_DEG = {"clayey_loam": 30.51, "lete_sand": 31.1}


def soil_card(name: str, friction_angle_deg: float | None = None):
    """The SPH card of soil ``name`` and where it comes from.

    The calibrated card shipped by :mod:`fe_backend.soil.calibrate`
    (:func:`~fe_backend.soil.calibrate.load_calibrated_card`) is used when it exists and no
    ``friction_angle_deg`` is given; otherwise the study's card
    (``soil_sph_material_cards.csv``) mapped to an admissible card
    (``negative_poisson="keep_bulk"``) with the friction angle ``friction_angle_deg``
    (default :data:`MEASURED_FRICTION_DEG`).

    Returns
    -------
    (SoilCard, str) : the card and its source ("calibrated" or "study card ...").
    """
    if friction_angle_deg is None:
        try:
            from fe_backend.soil.calibrate import load_calibrated_card

            return load_calibrated_card(name), "calibrated (fe_backend/soil/data)"
        except (ImportError, ParameterError, KeyError, OSError, ValueError):
            pass
    from fe_backend.soil.materials import load_study_cards

    cards = load_study_cards()
    if name not in cards:
        raise ValueError(f"soil: no SPH card {name!r}; known: {', '.join(sorted(cards))}")
    phi = (MEASURED_FRICTION_DEG.get(name, 30.0) if friction_angle_deg is None
           else float(friction_angle_deg))
    card = cards[name].to_soil_card(math.radians(phi), negative_poisson="keep_bulk")
    return card, f"study card, keep_bulk, phi {phi:g} deg (not calibrated)"


def froehlich_stress(points_m, load_points_m, loads_N, nu: float = 3.0) -> np.ndarray:
    """Vertical stress (Pa, compression positive) at ``points_m`` (n, 3) under vertical point
    loads ``loads_N`` (k,) (N, pushing down) applied at ``load_points_m`` (k, 3) on a
    half-space, with Froehlich's concentration factor ``nu``:

        sigma_z = sum_i nu F_i dz_i^nu / (2 pi R_i^(nu + 2))

    ``dz_i`` the depth of the point below load i (a load not above the point adds nothing),
    ``R_i`` their distance. ``nu = 3`` is Boussinesq's linear-elastic solution; Froehlich's
    larger values (4 firm, 5-6 soft and wet agricultural soils, Soehne 1958) concentrate the
    stress under the load.

    References
    ----------
    Boussinesq, J. (1885). Application des potentiels a l'etude de l'equilibre et du
    mouvement des solides elastiques. Gauthier-Villars, Paris.
    Froehlich, O.K. (1934). Druckverteilung im Baugrunde. Springer, Wien.
    Soehne, W. (1958). Fundamentals of pressure distribution and soil compaction under
    tractor tires. Agricultural Engineering 39, 276-281, 290.
    """
    p = np.atleast_2d(np.asarray(points_m, dtype=float))
    q = np.atleast_2d(np.asarray(load_points_m, dtype=float))
    f = np.asarray(loads_N, dtype=float).ravel()
    if q.shape[0] == 0:
        return np.zeros(p.shape[0])
    dz = q[None, :, 2] - p[:, None, 2]
    r = np.sqrt(np.sum((q[None, :, :] - p[:, None, :]) ** 2, axis=-1))
    below = dz > 0
    term = np.where(below, nu * f[None, :] * np.where(below, dz, 0.0) ** nu
                    / (2.0 * math.pi * np.where(below, r, 1.0) ** (nu + 2.0)), 0.0)
    return term.sum(axis=1)


def froehlich_rectangle(depth_m: float, load_N: float, length_m: float, width_m: float,
                        nu: float = 3.0, n: int = 64) -> float:
    """Vertical stress (Pa) at ``depth_m`` under the centre of a rectangle ``length_m`` x
    ``width_m`` carrying ``load_N`` uniformly (Froehlich's point solution of
    :func:`froehlich_stress` integrated by the midpoint rule on ``n`` x ``n`` cells)."""
    gx = (np.arange(n) + 0.5) / n * length_m - 0.5 * length_m
    gy = (np.arange(n) + 0.5) / n * width_m - 0.5 * width_m
    xx, yy = np.meshgrid(gx, gy, indexing="ij")
    pts = np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])
    return float(froehlich_stress([[0.0, 0.0, -depth_m]], pts,
                                  np.full(xx.size, load_N / xx.size), nu)[0])


def contact_footprint(x_m, force_N, spacing_m: float) -> dict:
    """Size of the loaded patch from the soil particles' contact forces (force on the soil,
    (k, 3) N, at ``x_m`` (k, 3) m): ``load_N`` (downward sum), ``length_m`` and
    ``width_m`` (x and y extent of the uniform rectangle with the same second moments of the
    vertical load: sqrt(12 var)), ``area_m2`` (lattice columns dp x dp holding a loaded
    particle), ``mean_pressure_Pa`` (load / area) and ``centroid_x_m``."""
    x = np.asarray(x_m, dtype=float)
    w = np.clip(-np.asarray(force_N, dtype=float)[:, 2], 0.0, None) if len(x) else np.zeros(0)
    load = float(w.sum())
    if load <= 0:
        return {"load_N": 0.0, "length_m": 0.0, "width_m": 0.0, "area_m2": 0.0,
                "mean_pressure_Pa": 0.0, "centroid_x_m": float("nan")}
    c = (w[:, None] * x).sum(axis=0) / load
    var = (w[:, None] * (x - c) ** 2).sum(axis=0) / load
    cells = np.unique(np.floor(x[w > 0, :2] / spacing_m).astype(np.int64), axis=0)
    area = cells.shape[0] * spacing_m ** 2
    return {"load_N": load, "length_m": float(math.sqrt(12.0 * var[0])),
            "width_m": float(math.sqrt(12.0 * var[1])), "area_m2": float(area),
            "mean_pressure_Pa": load / area, "centroid_x_m": float(c[0])}


def _bed_spec(bed) -> BedSpec:
    if isinstance(bed, BedSpec):
        return bed
    if bed not in BED_PRESETS:
        raise ParameterError(f"bed: unknown preset {bed!r}; expected one of "
                             f"{sorted(BED_PRESETS)} or a BedSpec")
    return BED_PRESETS[bed]


def _positive(obj, names):
    for name in names:
        v = getattr(obj, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{type(obj).__name__}.{name} must be > 0, got {v!r}")


@dataclass
class _CoupledRig:
    """Fields shared by the coupled rigs (see each rig)."""

    pressure_Pa: float = 193e3
    soil: str = "clayey_loam"
    bed: object = "coarse"
    friction_angle_deg: float = 25.0
    inflation_s: float = 0.02
    settle_s: float = 0.01
    target_dt_s: float | None = None
    output_interval_s: float = 1e-3
    cache_dir: str | None = None

    def _bed(self, bed: SoilBed | None):
        if bed is not None:
            return bed, f"given bed (card {bed.card.name!r}, {bed.passes} passes before)"
        card, source = soil_card(self.soil)
        return cached_bed(card, _bed_spec(self.bed), self.cache_dir), source

    def _session(self, tire, bed, **kw):
        return SoilTireSession(tire, self.pressure_Pa, bed,
                               friction_angle_deg=self.friction_angle_deg,
                               inflation_s=self.inflation_s, settle_s=self.settle_s,
                               target_dt_s=self.target_dt_s, **kw)

    def _rig_dict(self, bed: SoilBed) -> dict:
        d = {k: v for k, v in asdict(self).items()
             if v is not None and k not in ("bed", "cache_dir", "soil")}
        if "passes" in d:
            d["passes_1"] = d.pop("passes")
        d["bed"] = asdict(bed.spec)
        return d


@dataclass
class SoilSinkageRig(_CoupledRig):
    """Tire pressed into the soil: force-sinkage and k_soil at each load.

    Parameters
    ----------
    loads_N : tuple of float (N), default (3000, 6000, 9000)
    press_speed_m_per_s : float (m/s), rim speed while pressing, default 0.1
    max_press_s : float (s), give up after this long, default 2
    pressure_Pa, soil, bed, friction_angle_deg, inflation_s, settle_s, target_dt_s,
    output_interval_s, cache_dir :
        inflation (Pa, default 193 kPa), soil card name (default ``clayey_loam``), bed preset
        name or :class:`BedSpec` (default ``coarse``), soil-rubber friction angle (deg,
        default 25), inflation phases (s), tire mass-scaling target step (s, default none),
        sampling interval (s, default 1 ms), bed cache directory.
    """

    loads_N: tuple = (3000.0, 6000.0, 9000.0)
    press_speed_m_per_s: float = 0.1
    max_press_s: float = 2.0

    def __post_init__(self):
        _positive(self, ("pressure_Pa", "press_speed_m_per_s", "max_press_s",
                         "output_interval_s"))
        if not self.loads_N or min(self.loads_N) <= 0:
            raise ParameterError(f"SoilSinkageRig.loads_N must be loads > 0 N, got "
                                 f"{self.loads_N!r}")

    def run(self, tire, bed: SoilBed | None = None) -> dict:
        """Run on ``tire`` (and ``bed``, default the cached virgin bed); returns
        ``{"record", "k_soil_N_per_m", "k_tot_soil_N_per_m", "bed", "run"}``."""
        wall = time.perf_counter()
        bed, source = self._bed(bed)
        ses = self._session(tire, bed, x_start_m=0.5 * bed.spec.length_m)
        ses.inflate()
        t0 = ses.solver.t
        load = float(max(self.loads_N))
        res = ses.press(load, speed_m_per_s=self.press_speed_m_per_s,
                        max_s=self.max_press_s, output_interval_s=self.output_interval_s)
        h = res.history
        fz = forces_from_impulse(h["t_s"], h["impulse_z_N_s"], t0)
        sink, travel = h["sinkage_m"], h["travel_m"] - ses.gap_m
        k_soil, k_tot, at = {}, {}, {}
        for L in self.loads_N:
            i = np.flatnonzero(fz >= L)
            if i.size == 0 and not (L == load and ses.reached_load):
                continue
            # the largest load stops the press: its sample is the last one
            j = int(i[0]) if i.size else fz.size - 1
            key = f"{L:g}"
            at[key] = {"sinkage_m": float(sink[j]), "rim_travel_m": float(travel[j])}
            k_soil[key] = L / sink[j] if sink[j] > 0 else float("nan")
            k_tot[key] = L / travel[j] if travel[j] > 0 else float("nan")
        run = {"reached_load": bool(ses.reached_load), "wall_s": time.perf_counter() - wall,
               "energy_balance_error_1": ses.energy_balance_error(),
               "coupling_energy_J": dict(ses.coupling.energy), "card_source": source,
               "soil_steps_1": ses.coupling.soil_steps, "tire_steps_1": ses.solver.steps,
               "at_load": at}
        rig = {**self._rig_dict(bed), **ses.settings()}
        cond = {"load_N": load, "pressure_Pa": self.pressure_Pa, "speed_m_per_s": 0.0}
        t = h["t_s"] - t0
        rec = Record.from_columns(
            "soil_vertical_stiffness",
            {"t_s": t, "sinkage_m": sink, "force_N": fz, "travel_m": travel,
             "tire_deflection_m": travel - sink, "contacts_1": h["contacts_1"]},
            condition=cond, rig=_jsonable(rig), source="fe_backend.coupling.SoilSinkageRig",
            descriptions={"t_s": "time from the soil's placement",
                          "sinkage_m": "lowest tread point below the virgin soil surface",
                          "force_N": "vertical soil force on the tire (mean over the sample)",
                          "travel_m": "rim travel down from first contact",
                          "tire_deflection_m": "rim travel minus sinkage",
                          "contacts_1": "soil particles in contact with the tire"},
            run=_jsonable(run), soil_card=bed.card.as_dict())
        return {"record": rec, "k_soil_N_per_m": k_soil, "k_tot_soil_N_per_m": k_tot,
                "bed": ses.final_bed({"rig": "SoilSinkageRig", "load_N": load}), "run": run}


def _lower_and_roll(rig, ses, load_N, distance, probes=None):
    """Shared: press to the load, free the rim's vertical dof under the load, roll."""
    ses.inflate()
    t0 = ses.solver.t
    ses.press(load_N, speed_m_per_s=rig.press_speed_m_per_s, max_s=rig.max_press_s,
              output_interval_s=rig.output_interval_s)
    if not ses.reached_load:
        raise RuntimeError(f"{type(rig).__name__}: the soil force did not reach {load_N:g} N "
                           f"within max_press_s = {rig.max_press_s} s")
    ses.to_load_control(load_N)
    j0 = ses.coupling.tire_impulse.copy()
    t_roll = ses.solver.t
    res = ses.roll(rig.speed_m_per_s, distance, ramp_s=rig.ramp_s,
                   output_interval_s=rig.output_interval_s, probes=probes,
                   sidewall_alpha_per_s=rig.rolling_alpha_per_s)
    h = res.history
    fx = forces_from_impulse(h["t_s"], h["impulse_x_N_s"], t_roll, j0[0])
    fz = forces_from_impulse(h["t_s"], h["impulse_z_N_s"], t_roll, j0[2])
    return t0, t_roll, h, fx, fz


def _steady(h, x_from):
    sel = h["wheel_x_m"] >= x_from
    if sel.sum() < 5:
        sel = np.arange(h["wheel_x_m"].size) >= h["wheel_x_m"].size // 2
    return sel


@dataclass
class RollingResistanceRig(_CoupledRig):
    """Towed tire rolling over the bed, one or several passes on the same soil.

    Parameters
    ----------
    load_N : float (N), vertical load on the rim, default 2000 (the multipass
        measurements' lowest load)
    speed_m_per_s : float (m/s), towing speed, default 1.0
    passes : int, passes over the same soil, default 1
    distance_m : float (m), rolled distance per pass; default the bed length minus the start
        and a 0.3 m margin
    ramp_s : float (s), smooth rise of the towing speed, default 0.05
    steady_after_m : float (m), the steady part of a pass starts after this distance,
        default 0.25 (ramp and the bulldozing of the first contact)
    press_speed_m_per_s, max_press_s : lowering onto the soil (m/s, s), 0.2 and 1.0
    rolling_alpha_per_s : float (1/s), sidewall mass-proportional damping while rolling,
        default 0 (the study's damping acts on absolute velocities and would brake the
        rolling tire, see :meth:`SoilTireSession.roll`); None keeps Table 3-5's value
    other fields : see :class:`SoilSinkageRig`
    """

    load_N: float = 2000.0
    speed_m_per_s: float = 1.0
    passes: int = 1
    distance_m: float | None = None
    ramp_s: float = 0.05
    steady_after_m: float = 0.25
    press_speed_m_per_s: float = 0.2
    max_press_s: float = 1.0
    x_start_m: float = 0.3
    rolling_alpha_per_s: float | None = 0.0
    output_interval_s: float = 2e-3

    def __post_init__(self):
        _positive(self, ("pressure_Pa", "load_N", "speed_m_per_s", "ramp_s",
                         "press_speed_m_per_s", "max_press_s", "x_start_m",
                         "output_interval_s"))
        if int(self.passes) != self.passes or self.passes < 1:
            raise ParameterError(f"RollingResistanceRig.passes must be a whole number >= 1, "
                                 f"got {self.passes!r}")

    def run(self, tire, bed: SoilBed | None = None) -> dict:
        """Run every pass; returns ``{"record", "rrc", "rut_depth_m", "bed", "run"}`` with
        the bed the last pass left."""
        wall = time.perf_counter()
        bed, source = self._bed(bed)
        L = bed.spec.length_m
        distance = (L - self.x_start_m - 0.3) if self.distance_m is None else self.distance_m
        if distance <= 0 or self.x_start_m + distance > L:
            raise ParameterError(f"RollingResistanceRig: start {self.x_start_m} m plus distance "
                                 f"{distance} m does not fit the bed length {L} m")
        w = 0.25 * tire.mesh.geometry.section_width_m
        # rut: mean surface drop over the wheel centre's path, inner half of the tire width
        track = (self.x_start_m, self.x_start_m + distance)
        virgin = bed.top_heights(track, (-w, w)).mean()
        cols = {k: [] for k in ("t_s", "pass_1", "fx_N", "fz_N", "wheel_x_m", "sinkage_m",
                                "spin_rad_per_s")}
        rrc, ruts, t_end, runs = [], [], 0.0, []
        soil = offset = None
        for p in range(1, int(self.passes) + 1):
            ses = self._session(tire, bed, x_start_m=self.x_start_m, soil=soil, offset=offset)
            _, t_roll, h, fx, fz = _lower_and_roll(self, ses, self.load_N, distance)
            soil, offset = ses.soil, ses.offset
            sel = _steady(h, self.steady_after_m)
            rrc.append(float(abs(fx[sel].mean()) / fz[sel].mean()))
            bed = ses.final_bed({"rig": "RollingResistanceRig", "pass_1": p,
                                 "rrc_1": rrc[-1]})
            ruts.append(float(virgin - bed.top_heights(track, (-w, w)).mean()))
            t = h["t_s"] - t_roll + t_end
            t_end = float(t[-1]) + self.output_interval_s
            for k, v in (("t_s", t), ("pass_1", np.full(t.size, float(p))), ("fx_N", fx),
                         ("fz_N", fz), ("wheel_x_m", h["wheel_x_m"]),
                         ("sinkage_m", h["sinkage_m"]), ("spin_rad_per_s",
                                                         h["rim_wy_rad_per_s"])):
                cols[k].append(v)
            runs.append({"pass_1": p, "energy_balance_error_1": ses.energy_balance_error(),
                         "coupling_energy_J": dict(ses.coupling.energy),
                         "soil_steps_1": ses.coupling.soil_steps,
                         "tire_steps_1": ses.solver.steps})
        data = {k: np.concatenate(v) for k, v in cols.items()}
        kind = "rolling_resistance" if self.passes == 1 else "rolling_resistance_multipass"
        if self.passes == 1:
            data.pop("pass_1")
        run = {"wall_s": time.perf_counter() - wall, "passes": runs, "card_source": source,
               "rrc_per_pass_1": rrc, "rut_depth_per_pass_m": ruts,
               "distance_m": distance, "track_x_m": list(track)}
        rig = {**self._rig_dict(bed), **ses.settings()}
        cond = {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa,
                "speed_m_per_s": self.speed_m_per_s}
        rec = Record.from_columns(
            kind, data, condition=cond, rig=_jsonable(rig),
            source="fe_backend.coupling.RollingResistanceRig",
            descriptions={"t_s": "time from the start of the first pass's roll",
                          "pass_1": "pass number over the same soil",
                          "fx_N": "longitudinal soil force on the tire (negative: resisting)",
                          "fz_N": "vertical soil force on the tire",
                          "wheel_x_m": "wheel centre travel from its start",
                          "sinkage_m": "lowest tread point below the virgin surface",
                          "spin_rad_per_s": "rim spin about the axle"},
            run=_jsonable(run), soil_card=bed.card.as_dict())
        return {"record": rec, "rrc": rrc, "rut_depth_m": ruts, "bed": bed, "run": run}


@dataclass
class StressAtDepthRig(_CoupledRig):
    """Vertical stress at depth under a rolling tire (probes at 100-400 mm).

    Parameters
    ----------
    load_N : float (N), default 2000
    speed_m_per_s : float (m/s), default 1.0
    depths_m : tuple of float (m), probe depths below the virgin surface, default
        (0.1, 0.2, 0.3, 0.4)
    probe_size_m : float (m), side of the square probe, default 0.1 (the study's plate)
    bed : default ``"stress"`` (1.4 x 0.6 x 0.6 m, 40 mm particles)
    other fields : see :class:`RollingResistanceRig`
    """

    load_N: float = 2000.0
    speed_m_per_s: float = 1.0
    depths_m: tuple = (0.1, 0.2, 0.3, 0.4)
    probe_size_m: float = 0.1
    bed: object = "stress"
    ramp_s: float = 0.05
    press_speed_m_per_s: float = 0.2
    max_press_s: float = 1.0
    x_start_m: float = 0.3
    rolling_alpha_per_s: float | None = 0.0
    output_interval_s: float = 2e-3

    def __post_init__(self):
        _positive(self, ("pressure_Pa", "load_N", "speed_m_per_s", "probe_size_m", "ramp_s",
                         "press_speed_m_per_s", "max_press_s", "x_start_m",
                         "output_interval_s"))
        if not self.depths_m or min(self.depths_m) <= 0:
            raise ParameterError(f"StressAtDepthRig.depths_m must be depths > 0 m, got "
                                 f"{self.depths_m!r}")

    def run(self, tire, bed: SoilBed | None = None) -> dict:
        """Run the pass; returns ``{"record", "peak_stress_Pa", "bed", "run"}`` with the
        peak tire-induced vertical stress per depth (keys ``"0.2"`` etc., m)."""
        wall = time.perf_counter()
        bed, source = self._bed(bed)
        spec = bed.spec
        dp = spec.spacing_m
        if max(self.depths_m) > bed.surface_z_m - dp:
            raise ParameterError(f"StressAtDepthRig: deepest probe {max(self.depths_m)} m needs "
                                 f"a bed deeper than {max(self.depths_m) + dp} m; bed "
                                 f"{spec.depth_m} m")
        L = spec.length_m
        distance = L - self.x_start_m - 0.3
        x_probe = self.x_start_m + 0.6 * distance
        half = 0.5 * self.probe_size_m
        p0 = bed.particles
        probes_ids, baseline = [], []
        for d in self.depths_m:
            z = bed.surface_z_m - d
            sel = ((np.abs(p0.x[:, 0] - x_probe) < half) & (np.abs(p0.x[:, 1]) < half)
                   & (np.abs(p0.x[:, 2] - z) <= 0.5 * dp))
            if not sel.any():
                raise ParameterError(f"StressAtDepthRig: no particles in the probe at depth "
                                     f"{d} m (probe {self.probe_size_m} m, spacing {dp} m)")
            probes_ids.append(p0.ids[sel])
            baseline.append(float(-p0.sigma[sel, 2].mean()))
        ses = self._session(tire, bed, x_start_m=self.x_start_m)
        state = {}

        def rows(k):
            soil = ses.soil
            n = soil.n
            if state.get("step") != soil.steps:
                pos = np.empty(int(soil.ids.max()) + 1, dtype=np.int64)
                pos[soil.ids[:n]] = np.arange(n)
                xc, fc = ses.coupling.soil_contact_forces()
                state.update(pos=pos, step=soil.steps, xc=xc, fzc=np.clip(-fc[:, 2], 0, None),
                             foot=contact_footprint(xc, fc, dp))
            return state["pos"][probes_ids[k]]

        def reader(k):
            def f(sv):
                return float(-ses.soil.sigma[rows(k), 2].mean())
            return f

        def closed_form(k):
            # Boussinesq's half-space stress of the contact forces of the last soil step,
            # at the probe's particles, averaged like the probe
            def f(sv):
                r = rows(k)
                return float(froehlich_stress(ses.soil.x[r], state["xc"], state["fzc"]).mean())
            return f

        def foot(key):
            def f(sv):
                rows(0)
                return float(state["foot"][key])
            return f

        names = [f"stress_{1000 * d:.0f}mm_Pa" for d in self.depths_m]
        closed = [f"boussinesq_{1000 * d:.0f}mm_Pa" for d in self.depths_m]
        extra = {n: reader(k) for k, n in enumerate(names)}
        extra.update({n: closed_form(k) for k, n in enumerate(closed)})
        feet = {"contact_load_N": "load_N", "contact_length_m": "length_m",
                "contact_width_m": "width_m", "contact_area_m2": "area_m2"}
        extra.update({n: foot(key) for n, key in feet.items()})
        _, t_roll, h, fx, fz = _lower_and_roll(self, ses, self.load_N, distance, probes=extra)
        peaks, peaks_total, peaks_closed = {}, {}, {}
        for d, n, c, s0 in zip(self.depths_m, names, closed, baseline):
            peaks[f"{d:g}"] = float(h[n].max() - s0)
            peaks_total[f"{d:g}"] = float(h[n].max())
            peaks_closed[f"{d:g}"] = float(h[c].max())
        # the contact patch while the wheel is within 0.15 m of the probe
        near = np.abs(h["wheel_x_m"] - (x_probe - self.x_start_m)) <= 0.15
        if not near.any():
            near = np.ones(h["wheel_x_m"].size, dtype=bool)
        patch = {k: float(np.median(h[n][near])) for n, k in feet.items()}
        patch["mean_pressure_Pa"] = (patch["load_N"] / patch["area_m2"]
                                     if patch["area_m2"] > 0 else float("nan"))
        rect = {}
        if patch["length_m"] > 0 and patch["width_m"] > 0:
            rect = {f"nu_{nu:g}": {f"{d:g}": froehlich_rectangle(d, self.load_N,
                                                                  patch["length_m"],
                                                                  patch["width_m"], nu)
                                   for d in self.depths_m} for nu in (3.0, 4.0, 5.0)}
        bed_out = ses.final_bed({"rig": "StressAtDepthRig"})
        run = {"wall_s": time.perf_counter() - wall, "card_source": source,
               "peak_stress_increment_Pa": peaks, "peak_stress_total_Pa": peaks_total,
               "stress_before_tire_Pa": dict(zip((f"{d:g}" for d in self.depths_m),
                                                 baseline)),
               "boussinesq_of_contact_forces_peak_Pa": peaks_closed,
               "contact_patch_at_probe": patch, "froehlich_rectangle_Pa": rect,
               "probe_x_m": x_probe, "probe_particles_1": [int(len(i)) for i in probes_ids],
               "energy_balance_error_1": ses.energy_balance_error(),
               "coupling_energy_J": dict(ses.coupling.energy),
               "measured_200mm_Pa": 16592.0}
        rig = {**self._rig_dict(bed), **ses.settings()}
        cond = {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa,
                "speed_m_per_s": self.speed_m_per_s}
        data = {"t_s": h["t_s"] - t_roll, "wheel_x_m": h["wheel_x_m"],
                "fx_N": fx, "fz_N": fz}
        desc = {"t_s": "time from the start of the roll",
                "wheel_x_m": "wheel centre travel from its start",
                "fx_N": "longitudinal soil force on the tire", "fz_N": "vertical soil force"}
        for d, n, c in zip(self.depths_m, names, closed):
            data[n] = h[n]
            desc[n] = (f"mean vertical stress (compression positive) of the particles in the "
                       f"{self.probe_size_m * 1000:.0f} mm probe at {d * 1000:.0f} mm depth")
            data[c] = h[c]
            desc[c] = (f"Boussinesq half-space stress of the soil contact forces of the last "
                       f"soil step at the {d * 1000:.0f} mm probe's particles (their mean)")
        for n in feet:
            data[n] = h[n]
        desc.update({"contact_load_N": "vertical contact force on the soil",
                     "contact_length_m": "uniform-equivalent contact length (x), "
                                         "sqrt(12 var) of the load",
                     "contact_width_m": "uniform-equivalent contact width (y)",
                     "contact_area_m2": "lattice columns (dp x dp) holding a loaded particle"})
        rec = Record.from_columns("soil_stress_at_depth", data, condition=cond,
                                  rig=_jsonable({**rig, "depths_m": list(self.depths_m),
                                                 "probe_x_m": x_probe}),
                                  source="fe_backend.coupling.StressAtDepthRig",
                                  descriptions=desc, run=_jsonable(run),
                                  soil_card=bed.card.as_dict())
        return {"record": rec, "peak_stress_Pa": peaks, "bed": bed_out, "run": run}


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return obj


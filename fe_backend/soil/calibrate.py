"""Automatic calibration of an SPH soil card to target soil parameters or measured points.

A calibration *spec* (a JSON object, :func:`parse_spec`) names a base card, the card fields to
vary (with bounds), the targets and the virtual rigs that measure them:

* ``bekker``: a pressure-sinkage curve p = (k_c / b + k_phi) z^n for a plate of radius b up to
  ``max_pressure_Pa``; measured by :class:`~fe_backend.soil.rigs.PressureSinkageRig`, the error
  is the relative sinkage error z_sim(p) / z_Bekker(p) - 1 at ten pressures from 10 % to 100 %
  of the maximum (the first tenth is left out: there the coarse plate is still seating);
* ``sinkage`` points: sinkage (m) at a pressure (Pa) under a plate of a given radius;
* ``mohr_coulomb``: cohesion and friction angle, or ``friction_angle`` alone, measured by
  :class:`~fe_backend.soil.rigs.ShearBoxRig` runs at several normal pressures (peak shear
  stress against the normal stress on the split plane, :func:`identify.soil.mohr_coulomb_fit`;
  with ``"strength": "ultimate"`` in the box settings the mean shear and normal stress over
  the last half of the shear displacement instead, :func:`identify.soil.ultimate_shear_stress`:
  a loose sand's strength is its plateau, and at low normal stress the peak of a record that
  oscillates about it reads as cohesion: LETE card, 25 kPa, peak 23.2 kPa, plateau 18.3 kPa).
  With a compaction cap, let the box samples start consolidated under their normal load
  (``"preconsolidated": true``, the laboratory procedure): a sample set geostatic under its own
  weight consolidates against the plate's damping for longer than the rig waits and is sheared
  while still settling (clayey loam, DiMaggio-Sandler cap, 20 kPa: peak 9.9 kPa instead of
  28.3 kPa).

Both rigs start slowly (half-cosine velocity ramps, ``ramp_time_s`` in the rig settings,
default 8 p-wave transits of the bed or box height), so the first samples carry no impact
stress rho c v. A card may use the Drucker-Prager cone or the Mohr-Coulomb surface
(``card.yield_surface``); the closed-form box strength and its inverse follow the surface.

The search works in blocks, since each rig depends mainly on its own parameters: the
strength fields (``friction_angle``, and ``cohesion`` if the strength target gives one; a free
cohesion without a target is fitted on the plate rig as an effective cohesion) start from the closed-form inverse of the
box's strength (:func:`~fe_backend.soil.rigs.box_strength`, Davis 1968; no rig run); then the
compaction block (cap and elastic fields) is a Levenberg-Marquardt search with
forward-difference Jacobians in bounded, optionally logarithmic, coordinates on the plate
rig; last, the strength is corrected by the measured box error (a fixed-point iteration on
the target, ``max_strength_iterations`` sets of box runs), and the final residuals are those
of the final card. The blocks aim the box at its target exactly; when the plate needs some of
the strength tolerance (LETE sand: a Mohr-Coulomb soil with exactly the box strength, c 1.3 kPa
and 31.1 deg, fails under the 150 mm plate near 200 kPa, while Bekker's curve still rises),
``"fit": "joint"`` searches every free field, the card's own c and phi among them, against the
plate rows and the box's c and phi errors at once (each over its tolerance; one evaluation is a
plate run and a box set). Every rig run is stored in a
cache folder under the SHA-256 of its card, rig settings and the source of the soil code
(:func:`code_hash`: SPH kernels, solver, rigs, tools, cards), so an interrupted calibration
resumes without rerunning anything, a finished one is reproduced from the cache, and a code
change invalidates the cached runs instead of reusing them.

References
----------
Bekker, M.G. (1969). Introduction to terrain-vehicle systems. University of Michigan Press.
Davis, E.H. (1968). Theories of plasticity and the failure of soil masses. In: Lee, I.K.
(ed.), Soil Mechanics: Selected Topics. Butterworths, 341-380.
Marquardt, D.W. (1963). An algorithm for least-squares estimation of nonlinear parameters.
J. SIAM 11, 431-441.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rigidring.params import ParameterError

from .materials import SoilCard, load_study_cards
from .rigs import box_strength

__all__ = ["CalibrationError", "Parameter", "CalibrationSpec", "CalibrationResult",
           "parse_spec", "calibrate", "load_preset", "load_calibrated_card", "PRESET_NAMES"]

PRESET_NAMES = ("clayey_loam", "lete_sand")
_DATA = Path(__file__).parent / "data"


class CalibrationError(ParameterError):
    """A malformed calibration spec (names the key and the expected form)."""


#: free card fields: JSON key -> (card field, scale from the JSON unit to SI, log search)
_FREE = {
    "cap_modulus_Pa": ("cap_modulus", 1.0, True),
    "cap_pressure_Pa": ("cap_pressure", 1.0, True),
    "cap_exponent_1": ("cap_exponent", 1.0, False),
    "cap_locking_strain_1": ("cap_locking_strain", 1.0, False),
    "bulk_modulus_Pa": ("bulk_modulus", 1.0, True),
    "shear_modulus_Pa": ("shear_modulus", 1.0, True),
    "cohesion_Pa": ("cohesion", 1.0, False),
    "friction_angle_deg": ("friction_angle", math.pi / 180.0, False),
}
_STRENGTH = ("cohesion", "friction_angle")
#: what a shear-box run's strength is: its largest shear stress, or the mean over the last
#: half of its shear displacement (:func:`identify.soil.ultimate_shear_stress`)
BOX_STRENGTHS = ("peak", "ultimate")
#: search modes: rig by rig in blocks (strength by closed form and box correction, then the
#: plate), or every free field against every target at once
FITS = ("sequential", "joint")

_PLATE_KEYS = {"spacing_m": "spacing", "box_width_m": "box_width", "box_depth_m": "box_depth",
               "plate_speed_m_per_s": "plate_speed", "settle_time_s": "settle_time",
               "sample_interval_s": "sample_interval", "max_sinkage_m": "max_sinkage",
               "ramp_time_s": "ramp_time"}
_BOX_KEYS = {"spacing_m": "spacing", "shear_speed_m_per_s": "shear_speed",
             "max_displacement_m": "max_displacement",
             "consolidation_time_s": "consolidation_time",
             "max_consolidation_time_s": "max_consolidation_time",
             "sample_interval_s": "sample_interval", "length_m": "length", "width_m": "width",
             "height_m": "height", "ramp_time_s": "ramp_time",
             "preconsolidated": "preconsolidated"}


@dataclass(frozen=True)
class Parameter:
    """A free card field searched in [lo, hi] (SI), on a log scale if ``log``
    (after MuJoCo sysid's ``Parameter(name, nominal, min, max)``)."""

    name: str
    lo: float
    hi: float
    log: bool = False

    def to_unit(self, value: float) -> float:
        if self.log:
            return (math.log(value) - math.log(self.lo)) / (math.log(self.hi) - math.log(self.lo))
        return (value - self.lo) / (self.hi - self.lo)

    def from_unit(self, u: float) -> float:
        u = min(max(u, 0.0), 1.0)
        if self.log:
            return math.exp(math.log(self.lo) + u * (math.log(self.hi) - math.log(self.lo)))
        return self.lo + u * (self.hi - self.lo)


@dataclass(frozen=True)
class CalibrationSpec:
    """A parsed calibration spec (SI); see :func:`parse_spec`."""

    name: str
    card: SoilCard
    free: tuple
    bekker: dict | None
    sinkage_points: tuple
    strength: dict | None
    plate_rig: dict
    box_rig: dict
    normal_pressures: tuple
    max_evaluations: int
    max_strength_iterations: int
    box_strength: str = "peak"
    fit: str = "sequential"


def _num(obj, key, where, *, positive=False, default=None):
    if key not in obj:
        if default is not None:
            return default
        raise CalibrationError(f"{where}: missing key {key!r}")
    value = obj[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CalibrationError(f"{where}.{key}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise CalibrationError(f"{where}.{key}: must be > 0, got {value!r}")
    return float(value)


def _check_keys(obj, allowed, where):
    if not isinstance(obj, dict):
        raise CalibrationError(f"{where}: expected a JSON object")
    unknown = sorted(set(obj) - set(allowed))
    if unknown:
        raise CalibrationError(f"{where}: unknown key(s) {unknown}; expected some of "
                               f"{sorted(allowed)}")


def _base_card(obj, where) -> SoilCard:
    _check_keys(obj, {"study_card", "friction_angle_deg", "dilatancy_angle_deg",
                      "negative_poisson", "target_poisson", "direct", "cap_pressure_Pa",
                      "cap_modulus_Pa", "cap_exponent_1", "cap_law", "cap_locking_strain_1",
                      "cohesion_Pa", "shear_modulus_Pa", "yield_surface"}, where)
    if "direct" in obj:
        card = SoilCard.from_dict(obj["direct"], where=f"{where}.direct")
    elif "study_card" in obj:
        cards = load_study_cards()
        name = obj["study_card"]
        if name not in cards:
            raise CalibrationError(f"{where}.study_card: {name!r} is not a study card; "
                                   f"expected one of {sorted(cards)}")
        phi = math.radians(_num(obj, "friction_angle_deg", where))
        psi = math.radians(_num(obj, "dilatancy_angle_deg", where, default=0.0))
        try:
            card = cards[name].to_soil_card(
                phi, psi, negative_poisson=obj.get("negative_poisson", "refuse"),
                target_poisson=_num(obj, "target_poisson", where, default=0.3))
        except ParameterError as exc:
            raise CalibrationError(f"{where}: {exc}") from None
    else:
        raise CalibrationError(f"{where}: give 'study_card' (with friction_angle_deg) or "
                               "'direct' (a card object with SI keys)")
    changes = {}
    for key, field in (("cap_pressure_Pa", "cap_pressure"), ("cap_modulus_Pa", "cap_modulus"),
                       ("cap_exponent_1", "cap_exponent"), ("cohesion_Pa", "cohesion"),
                       ("shear_modulus_Pa", "shear_modulus")):
        if key in obj:
            changes[field] = _num(obj, key, where)
    if "yield_surface" in obj:
        changes["yield_surface"] = obj["yield_surface"]
    if "cap_law" in obj:
        changes["cap_law"] = obj["cap_law"]
        changes["cap_locking_strain"] = (_num(obj, "cap_locking_strain_1", where)
                                         if "cap_locking_strain_1" in obj else None)
        if obj["cap_law"] != "power" and "cap_exponent_1" not in obj:
            changes["cap_exponent"] = 1.0
    elif "cap_exponent_1" in obj:
        # the older encoding of the law in the sign of cap_exponent_1 (SoilCard, cap_law None)
        changes["cap_law"] = None
        changes["cap_locking_strain"] = None
    elif "cap_locking_strain_1" in obj:
        changes["cap_locking_strain"] = _num(obj, "cap_locking_strain_1", where)
    try:
        return dataclasses.replace(card, **changes) if changes else card
    except ParameterError as exc:
        raise CalibrationError(f"{where}: {exc}") from None


def parse_spec(obj: dict, where: str = "spec") -> CalibrationSpec:
    """Check and convert a calibration spec (a JSON object).

    Keys (units in the names)::

        name            label
        card            base card: {"study_card": "lete_sand", "friction_angle_deg": 31.1,
                        "negative_poisson": "keep_bulk", "target_poisson": 0.3} or
                        {"direct": {SoilCard.as_dict() keys}}; optional "cap_pressure_Pa",
                        "cap_modulus_Pa", "cap_law" ("power", "exponential" or
                        "dimaggio_sandler"), "cap_exponent_1" (m of the power law),
                        "cap_locking_strain_1" (W of DiMaggio-Sandler), "cohesion_Pa",
                        "shear_modulus_Pa" (the bulk modulus kept) override the card ("cap_exponent_1" without "cap_law": the older
                        encoding, 0 exponential, -W DiMaggio-Sandler);
                        "yield_surface": "drucker_prager" (default) or "mohr_coulomb"
        free            {"cap_modulus_Pa": [lo, hi], "cap_exponent_1": [lo, hi] (power law),
                        "cap_locking_strain_1": [lo, hi] (DiMaggio-Sandler),
                        "friction_angle_deg": [lo, hi], "cohesion_Pa": [lo, hi], ...}
        targets         {"bekker": {"n_1", "k_c_kN_per_m_n1" or "k_c_N_per_m_n1",
                                    "k_phi_kN_per_m_n2" or "k_phi_N_per_m_n2",
                                    "plate_radius_m" (0.15), "max_pressure_Pa" (200e3),
                                    "tolerance_rel" (0.05)},
                         "sinkage": [{"sinkage_m", "pressure_Pa", "plate_radius_m" (0.15),
                                      "tolerance_rel" (0.05)}],
                         "mohr_coulomb": {"cohesion_Pa" (optional), "friction_angle_deg",
                                          "tolerance_Pa" (1000), "tolerance_deg" (1)}}
        plate           PressureSinkageRig settings: spacing_m, box_width_m, box_depth_m,
                        plate_speed_m_per_s, settle_time_s, sample_interval_s, max_sinkage_m,
                        ramp_time_s (slow start; default 8 p-wave transits of the bed)
        shear_box       {"normal_pressures_Pa": [...], plus ShearBoxRig settings spacing_m,
                        shear_speed_m_per_s, max_displacement_m, consolidation_time_s, ...,
                        "preconsolidated": true/false (start consolidated under the normal
                        pressure; default false), "strength": "peak" (default) or
                        "ultimate" (what a run's strength is, :data:`BOX_STRENGTHS`)}
        fit             "sequential" (default: strength fields by the closed-form inverse of
                        the box target and the box correction, the other fields on the
                        plate) or "joint" (every free field against all targets at once,
                        the card's own c and phi as the start; see :func:`calibrate`)
        max_evaluations           plate-rig runs of the compaction block, or evaluations
                                  (plate and box) of the joint fit (default 16)
        max_strength_iterations   box corrections of the strength block (default 3)

    Raises
    ------
    CalibrationError
        A missing or unknown key, a value of the wrong form, or a refused card, naming the
        key path.
    """
    _check_keys(obj, {"name", "card", "free", "targets", "plate", "shear_box",
                      "max_evaluations", "max_strength_iterations", "description", "fit"},
                where)
    card = _base_card(obj.get("card", {}), f"{where}.card")
    free = []
    free_obj = obj.get("free", {})
    _check_keys(free_obj, _FREE, f"{where}.free")
    for key, bounds in free_obj.items():
        field, scale, log = _FREE[key]
        if not (isinstance(bounds, list) and len(bounds) == 2
                and all(isinstance(b, (int, float)) and math.isfinite(b) for b in bounds)
                and bounds[0] < bounds[1]):
            raise CalibrationError(f"{where}.free.{key}: expected [lo, hi] with lo < hi, got "
                                   f"{bounds!r}")
        lo, hi = bounds[0] * scale, bounds[1] * scale
        if log and lo <= 0:
            raise CalibrationError(f"{where}.free.{key}: bounds must be > 0 (log search)")
        if field.startswith("cap_") and not card.has_cap and field != "cap_pressure":
            raise CalibrationError(f"{where}.free.{key}: the base card has no cap; give "
                                   f"{where}.card.cap_pressure_Pa")
        need = {"cap_exponent": "power", "cap_locking_strain": "dimaggio_sandler"}
        if field in need and card.has_cap and card.cap_law != need[field]:
            raise CalibrationError(f"{where}.free.{key}: a parameter of the {need[field]!r} "
                                   f"cap law, but the base card's cap_law is "
                                   f"{card.cap_law!r} (set {where}.card.cap_law)")
        if field == "cap_exponent" and lo <= 0:
            raise CalibrationError(f"{where}.free.{key}: the power-law exponent m must stay "
                                   f"> 0, got [{lo}, {hi}] (the DiMaggio-Sandler law is "
                                   "cap_law 'dimaggio_sandler' with a free "
                                   "cap_locking_strain_1 = W)")
        free.append(Parameter(field, lo, hi, log))
    tg = obj.get("targets")
    if not tg:
        raise CalibrationError(f"{where}.targets: give at least one of 'bekker', 'sinkage', "
                               "'mohr_coulomb'")
    _check_keys(tg, {"bekker", "sinkage", "mohr_coulomb"}, f"{where}.targets")
    bekker = None
    if "bekker" in tg:
        b = tg["bekker"]
        w = f"{where}.targets.bekker"
        _check_keys(b, {"n_1", "k_c_kN_per_m_n1", "k_c_N_per_m_n1", "k_phi_kN_per_m_n2",
                        "k_phi_N_per_m_n2", "plate_radius_m", "max_pressure_Pa",
                        "tolerance_rel"}, w)
        kc = (_num(b, "k_c_kN_per_m_n1", w) * 1e3 if "k_c_kN_per_m_n1" in b
              else _num(b, "k_c_N_per_m_n1", w))
        kp = (_num(b, "k_phi_kN_per_m_n2", w) * 1e3 if "k_phi_kN_per_m_n2" in b
              else _num(b, "k_phi_N_per_m_n2", w))
        bekker = {"n": _num(b, "n_1", w, positive=True), "k_c": kc, "k_phi": kp,
                  "radius": _num(b, "plate_radius_m", w, positive=True, default=0.15),
                  "max_pressure": _num(b, "max_pressure_Pa", w, positive=True, default=200e3),
                  "tol": _num(b, "tolerance_rel", w, positive=True, default=0.05)}
        if bekker["k_c"] / bekker["radius"] + bekker["k_phi"] <= 0:
            raise CalibrationError(f"{w}: k_c / b + k_phi must be > 0")
    points = []
    pts = tg.get("sinkage", [])
    if not isinstance(pts, list):
        raise CalibrationError(f"{where}.targets.sinkage: expected a list of objects")
    for i, pt in enumerate(pts):
        w = f"{where}.targets.sinkage[{i}]"
        _check_keys(pt, {"sinkage_m", "pressure_Pa", "plate_radius_m", "tolerance_rel"}, w)
        points.append({"sinkage": _num(pt, "sinkage_m", w, positive=True),
                       "pressure": _num(pt, "pressure_Pa", w, positive=True),
                       "radius": _num(pt, "plate_radius_m", w, positive=True, default=0.15),
                       "tol": _num(pt, "tolerance_rel", w, positive=True, default=0.05)})
    strength = None
    if "mohr_coulomb" in tg:
        m = tg["mohr_coulomb"]
        w = f"{where}.targets.mohr_coulomb"
        _check_keys(m, {"cohesion_Pa", "friction_angle_deg", "tolerance_Pa", "tolerance_deg"},
                    w)
        phi = _num(m, "friction_angle_deg", w, positive=True)
        if phi >= 40.0:
            raise CalibrationError(f"{w}.friction_angle_deg: a plane-strain Drucker-Prager "
                                   f"box with psi = 0 measures at most 40.9 deg, got {phi}")
        strength = {"phi": math.radians(phi),
                    "c": _num(m, "cohesion_Pa", w) if "cohesion_Pa" in m else None,
                    "tol_c": _num(m, "tolerance_Pa", w, positive=True, default=1e3),
                    "tol_phi": math.radians(_num(m, "tolerance_deg", w, positive=True,
                                                 default=1.0))}
    plate = obj.get("plate", {})
    _check_keys(plate, _PLATE_KEYS, f"{where}.plate")
    plate_rig = {_PLATE_KEYS[k]: _num(plate, k, f"{where}.plate", positive=k != "ramp_time_s")
                 for k in plate}
    if plate_rig.get("ramp_time", 0.0) < 0:
        raise CalibrationError(f"{where}.plate.ramp_time_s: must be >= 0 s")
    box = dict(obj.get("shear_box", {}))
    pressures = box.pop("normal_pressures_Pa", [50e3, 100e3, 200e3])
    pre = box.pop("preconsolidated", None)
    box_strength = box.pop("strength", "peak")
    if box_strength not in BOX_STRENGTHS:
        raise CalibrationError(f"{where}.shear_box.strength: expected one of "
                               f"{list(BOX_STRENGTHS)}, got {box_strength!r}")
    fit = obj.get("fit", "sequential")
    if fit not in FITS:
        raise CalibrationError(f"{where}.fit: expected one of {list(FITS)}, got {fit!r}")
    _check_keys(box, _BOX_KEYS, f"{where}.shear_box")
    box_rig = {_BOX_KEYS[k]: _num(box, k, f"{where}.shear_box", positive=k != "ramp_time_s")
               for k in box}
    if pre is not None:
        if not isinstance(pre, bool):
            raise CalibrationError(f"{where}.shear_box.preconsolidated: expected true or "
                                   f"false, got {pre!r}")
        box_rig["preconsolidated"] = pre
    if box_rig.get("ramp_time", 0.0) < 0:
        raise CalibrationError(f"{where}.shear_box.ramp_time_s: must be >= 0 s")
    if strength is not None:
        if not (isinstance(pressures, list) and len(pressures) >= 3 and all(
                isinstance(p, (int, float)) and p > 0 for p in pressures)):
            raise CalibrationError(f"{where}.shear_box.normal_pressures_Pa: expected a list of "
                                   f"3 or more pressures > 0 (Pa), got {pressures!r}")
    me = obj.get("max_evaluations", 16)
    ms = obj.get("max_strength_iterations", 3)
    for key, val in (("max_evaluations", me), ("max_strength_iterations", ms)):
        if isinstance(val, bool) or not isinstance(val, int) or val < 0:
            raise CalibrationError(f"{where}.{key}: expected an integer >= 0, got {val!r}")
    return CalibrationSpec(str(obj.get("name", card.name)), card, tuple(free), bekker,
                           tuple(points), strength, plate_rig, box_rig,
                           tuple(float(p) for p in pressures), me, ms, box_strength, fit)


# ---- rigs with a cache --------------------------------------------------------------------

#: source files whose text enters every cache key: the SPH kernels, the soil solver, rigs,
#: tools and card code (a change in any of them gives new keys, so no stale run is reused)
_CODE_FILES = ("fe_backend/soil/materials.py", "fe_backend/soil/rigs.py",
               "fe_backend/soil/box.py", "fe_backend/soil/tools.py",
               "fe_backend/soil/solver.py", "fe_backend/soil/particles.py",
               "fe_backend/soil/neighbours.py", "fe_backend/_kernels/sph_*.py",
               "rigidring/_jit.py")


def code_hash(root: str | Path | None = None) -> str:
    """SHA-256 (hex) of the source files that decide a rig run's result
    (:data:`_CODE_FILES`: the SPH kernels, solver, rigs, tools and cards), path and bytes in
    sorted path order, under ``root`` (default: the installed packages' parent folder);
    part of every cache key of :class:`RigRunner`."""
    root = Path(__file__).resolve().parents[2] if root is None else Path(root)
    h = hashlib.sha256()
    paths = sorted({p for pattern in _CODE_FILES for p in root.glob(pattern)})
    if not paths:
        raise CalibrationError(f"no soil source files found under {root} for the cache key")
    for path in paths:
        h.update(path.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()


def _key(kind: str, card: SoilCard, rig: dict, code: str | None = None) -> str:
    text = json.dumps({"kind": kind, "card": card.as_dict(), "rig": rig,
                       "code": code_hash() if code is None else code}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


class RigRunner:
    """Runs the plate and shear-box rigs for cards, caching each run in ``cache_dir``
    (one JSON file per run, written atomically; None: in memory only).

    A run's key is the SHA-256 of its kind, card, rig settings and :func:`code_hash` (the
    source of the SPH kernels, solver, rigs, tools and cards, read once per runner), so a
    code change never serves a stale run: after one, the cache simply misses.

    Attributes
    ----------
    runs : int, rig runs made (cache misses)
    hits : int, runs served from the cache
    """

    def __init__(self, cache_dir=None):
        self.cache_dir = Path(cache_dir) if cache_dir is not None else None
        if self.cache_dir is not None:
            self.cache_dir.mkdir(parents=True, exist_ok=True)
        self._memory: dict = {}
        self.runs = 0
        self.hits = 0
        self.code = code_hash()

    def _cached(self, kind, card, rig, compute):
        key = _key(kind, card, rig, self.code)
        if key in self._memory:
            self.hits += 1
            return self._memory[key]
        path = self.cache_dir / f"{kind}-{key[:32]}.json" if self.cache_dir else None
        if path is not None and path.exists():
            try:
                out = json.loads(path.read_text())
                self.hits += 1
                self._memory[key] = out
                return out
            except json.JSONDecodeError:
                pass  # a damaged entry is recomputed
        out = compute()
        self.runs += 1
        self._memory[key] = out
        if path is not None:
            from rigidring._io import atomic_write
            atomic_write(path, lambda fh: json.dump(out, fh))
        return out

    def plate(self, card: SoilCard, radius: float, max_pressure: float, rig: dict) -> dict:
        """Pressure-sinkage curve {"sinkage_m": [...], "pressure_Pa": [...]}."""
        from .rigs import PressureSinkageRig

        # ramp_time always in the key: runs cached before the slow start are not reused
        settings = {"plate_radius": radius, "max_pressure": max_pressure, "ramp_time": None,
                    **rig}

        def run():
            rec = PressureSinkageRig(card, **settings).run()
            return {"sinkage_m": rec.columns["sinkage"].tolist(),
                    "pressure_Pa": rec.columns["pressure"].tolist()}
        return self._cached("plate", card, settings, run)

    def shear(self, card: SoilCard, pressure: float, rig: dict) -> dict:
        """Peak shear stress and the normal stress on the split plane of one box run."""
        from .rigs import ShearBoxRig

        from identify.soil import ultimate_shear_stress

        settings = {"normal_pressure": pressure, "ramp_time": None, **rig}

        def run():
            rec = ShearBoxRig(card, **settings).run()
            tau = rec.columns["shear_stress"]
            sigma = rec.columns["split_normal_stress"]
            disp = rec.columns["shear_displacement"]
            k = int(np.argmax(tau))
            ult = ultimate_shear_stress(disp, tau, sigma)
            return {"peak_shear_stress_Pa": float(tau[k]),
                    "split_normal_stress_Pa": float(sigma[k]),
                    "peak_displacement_m": float(disp[k]),
                    "peak_at_end": bool(k == tau.size - 1),
                    "ultimate_shear_stress_Pa": ult.tau,
                    "ultimate_normal_stress_Pa": ult.sigma,
                    "ultimate_shear_stress_std_Pa": ult.tau_std,
                    "consolidation_settlement_m": rec.rig["consolidation_settlement_m"],
                    "consolidation_time_s": rec.rig["consolidation_time_used_s"]}
        # "summary" in the key: runs cached before the ultimate stress was kept are not reused
        return self._cached("shear", card, {**settings, "summary": "peak_ultimate"}, run)


# ---- residuals ----------------------------------------------------------------------------

def sinkage_at(curve: dict, pressure: float) -> float:
    """Sinkage (m) at which the plate first carried ``pressure`` (Pa), linear between samples
    of the running maximum of the pressure; beyond the last pressure reached, the last
    sinkage scaled by the pressure ratio (a continuous penalty for a plate that failed)."""
    z = np.asarray(curve["sinkage_m"], dtype=float)
    p = np.maximum.accumulate(np.asarray(curve["pressure_Pa"], dtype=float))
    if p[-1] < pressure:
        return float(z[-1] * pressure / max(p[-1], 1.0))
    k = int(np.searchsorted(p, pressure))
    if k == 0:
        return float(z[0] * pressure / max(p[0], 1.0))
    f = (pressure - p[k - 1]) / max(p[k] - p[k - 1], 1e-30)
    return float(z[k - 1] + f * (z[k] - z[k - 1]))


def _plate_jobs(spec: CalibrationSpec) -> dict:
    jobs: dict = {}
    if spec.bekker is not None:
        b = spec.bekker
        jobs[b["radius"]] = max(jobs.get(b["radius"], 0.0), b["max_pressure"])
    for pt in spec.sinkage_points:
        jobs[pt["radius"]] = max(jobs.get(pt["radius"], 0.0), pt["pressure"])
    return jobs


def plate_residuals(spec: CalibrationSpec, runner: RigRunner, card: SoilCard) -> list:
    """Per-target rows {target, pressure_Pa, sinkage_m, want_m, error_rel, tolerance_rel}."""
    rows = []
    curves = {r: runner.plate(card, r, p, spec.plate_rig) for r, p in _plate_jobs(spec).items()}
    if spec.bekker is not None:
        b = spec.bekker
        k = b["k_c"] / b["radius"] + b["k_phi"]
        for frac in np.linspace(0.1, 1.0, 10):
            p = float(frac * b["max_pressure"])
            want = (p / k) ** (1.0 / b["n"])
            got = sinkage_at(curves[b["radius"]], p)
            rows.append({"target": "bekker", "pressure_Pa": p, "sinkage_m": got,
                         "want_m": want, "error_rel": got / want - 1.0,
                         "tolerance_rel": b["tol"]})
    for pt in spec.sinkage_points:
        got = sinkage_at(curves[pt["radius"]], pt["pressure"])
        rows.append({"target": "sinkage", "pressure_Pa": pt["pressure"], "sinkage_m": got,
                     "want_m": pt["sinkage"], "error_rel": got / pt["sinkage"] - 1.0,
                     "tolerance_rel": pt["tol"]})
    return rows


def box_measurement(spec: CalibrationSpec, runner: RigRunner, card: SoilCard) -> dict:
    """Mohr-Coulomb fit of the box strengths (``spec.box_strength``: the peaks, or the
    ultimate stresses with their normal stresses): {c_Pa, phi_deg, strength, runs: [...]}."""
    from identify.soil import mohr_coulomb_fit

    runs = [runner.shear(card, p, spec.box_rig) for p in spec.normal_pressures]
    tau, sigma = {"peak": ("peak_shear_stress_Pa", "split_normal_stress_Pa"),
                  "ultimate": ("ultimate_shear_stress_Pa", "ultimate_normal_stress_Pa")
                  }[spec.box_strength]
    fit = mohr_coulomb_fit([r[sigma] for r in runs], [r[tau] for r in runs])
    return {"c_Pa": fit.c, "phi_deg": math.degrees(fit.phi), "strength": spec.box_strength,
            "runs": [{"normal_pressure_Pa": p, **r} for p, r in zip(spec.normal_pressures, runs)]}


def invert_box_strength(c_ds: float, phi_ds: float,
                        yield_surface: str = "drucker_prager") -> tuple[float, float]:
    """Card (c, phi) (Pa, rad) whose plane-strain Drucker-Prager cone with psi = 0 gives the
    box strength (c_ds, phi_ds): 3 alpha_phi = tan(phi_ds), k_c = c_ds, and Bui's match
    inverted, tan(phi) = 3 alpha / sqrt(1 - 12 alpha^2), c = k_c sqrt(9 + 12 tan^2 phi) / 3
    (inverse of :func:`fe_backend.soil.rigs.box_strength`). For a Mohr-Coulomb card
    (``yield_surface="mohr_coulomb"``) Davis's psi = 0 strength inverted: sin(phi) =
    tan(phi_ds), c = c_ds / cos(phi)."""
    if yield_surface == "mohr_coulomb":
        t = math.tan(phi_ds)
        if t >= 1.0:
            raise CalibrationError(f"box friction angle {math.degrees(phi_ds):.2f} deg is beyond "
                                   "what a Mohr-Coulomb soil with psi = 0 gives (45 deg)")
        phi = math.asin(t)
        return max(c_ds, 0.0) / math.cos(phi), phi
    alpha = math.tan(phi_ds) / 3.0
    if 12.0 * alpha * alpha >= 1.0:
        raise CalibrationError(f"box friction angle {math.degrees(phi_ds):.2f} deg is beyond "
                               "what a plane-strain Drucker-Prager cone with psi = 0 gives "
                               "(40.9 deg)")
    tp = 3.0 * alpha / math.sqrt(1.0 - 12.0 * alpha * alpha)
    return max(c_ds, 0.0) * math.sqrt(9.0 + 12.0 * tp * tp) / 3.0, math.atan(tp)


# ---- the search ---------------------------------------------------------------------------

@dataclass
class CalibrationResult:
    """Calibrated card, residuals per target, the evaluations made, and the run counts."""

    name: str
    card: SoilCard
    residuals: list
    strength: dict | None
    evaluations: list
    rig_runs: int
    cache_hits: int
    converged: bool

    def as_dict(self) -> dict:
        worst = max((abs(r["error_rel"]) / r["tolerance_rel"] for r in self.residuals
                     if "error_rel" in r), default=0.0)
        return {"name": self.name, "card": self.card.as_dict(), "residuals": self.residuals,
                "strength": self.strength, "worst_error_over_tolerance_1": worst,
                "within_tolerance": self.converged, "evaluations": self.evaluations,
                "rig_runs": self.rig_runs, "cache_hits": self.cache_hits}


def _with(card: SoilCard, params, values) -> SoilCard:
    return dataclasses.replace(card, **{p.name: v for p, v in zip(params, values)})


def _strength_fields(spec) -> tuple:
    """Card fields set by the box: the friction angle if there is a strength target, and
    the cohesion if that target gives one (otherwise a free cohesion is fitted on the plate,
    an effective cohesion)."""
    if spec.strength is None:
        return ()
    return _STRENGTH if spec.strength["c"] is not None else ("friction_angle",)


def _strength_free(spec):
    fields = _strength_fields(spec)
    return {p.name: p for p in spec.free if p.name in fields}


def _strength_set(spec, card, aim_c, aim_phi):
    """Card whose closed-form box strength is (aim_c, aim_phi) in the free strength fields
    (clipped to their bounds); aim_c None keeps the cohesion."""
    free = _strength_free(spec)
    c_now = box_strength(card)[0] if aim_c is None else aim_c
    c_new, phi_new = invert_box_strength(c_now, aim_phi, card.yield_surface)
    changes = {}
    if "friction_angle" in free:
        p = free["friction_angle"]
        changes["friction_angle"] = min(max(phi_new, p.lo), p.hi)
    if "cohesion" in free and aim_c is not None:
        p = free["cohesion"]
        changes["cohesion"] = min(max(c_new, p.lo), p.hi)
    return dataclasses.replace(card, **changes)


def _strength_block(spec, runner, card, evaluations, log):
    """Correct the strength fields by the measured box error: aim the closed form beside
    the target by the error (a fixed-point iteration, ``max_strength_iterations`` box sets)."""
    st = spec.strength
    if st is None or not _strength_free(spec):
        return card
    aim_c, aim_phi = st["c"], st["phi"]
    for it in range(spec.max_strength_iterations):
        meas = box_measurement(spec, runner, card)
        err_phi = math.radians(meas["phi_deg"]) - st["phi"]
        err_c = meas["c_Pa"] - st["c"] if st["c"] is not None else 0.0
        evaluations.append({"block": "strength", "iteration": it,
                            "friction_angle_deg": math.degrees(card.friction_angle),
                            "cohesion_Pa": card.cohesion, "box_phi_deg": meas["phi_deg"],
                            "box_c_Pa": meas["c_Pa"]})
        if log:
            log(f"strength {it}: phi {math.degrees(card.friction_angle):.3f} deg, c "
                f"{card.cohesion:.1f} Pa -> box phi {meas['phi_deg']:.3f} deg, c "
                f"{meas['c_Pa']:.1f} Pa")
        if abs(err_phi) < 0.25 * st["tol_phi"] and abs(err_c) < 0.25 * st["tol_c"]:
            break
        aim_phi = min(max(aim_phi - err_phi, math.radians(1.0)), math.radians(40.5))
        if aim_c is not None:
            aim_c = max(aim_c - err_c, 0.0)
        card = _strength_set(spec, card, aim_c, aim_phi)
    return card


def _unit_coordinates(params, card):
    """Start point of a search in the unit box of ``params`` and the map back to values
    (the start is kept exactly: no round trip through the unit coordinates)."""
    start = np.array([min(max(p.to_unit(getattr(card, p.name)), 0.0), 1.0) for p in params])
    start_values = [getattr(card, p.name) for p in params]

    def values_at(u):
        if np.array_equal(u, start):
            return start_values
        return [p.from_unit(x) for p, x in zip(params, u)]
    return start, values_at


def _levenberg_marquardt(resid, u0, budget, good=0.5):
    """Minimise |r(u)|^2 over the unit box [0, 1]^k (Marquardt 1963): forward-difference
    Jacobians (step 0.03, backwards at the upper bound), a damped Gauss-Newton step clipped
    to the box, accepted only if it lowers the cost. Stops after ``budget`` evaluations of
    ``resid``, once every |r| <= ``good``, or when no step improves; returns the best u."""
    u = u0.copy()
    r = resid(u)
    lam, h = 1e-2, 0.03
    used = 1
    while used < budget and np.abs(r).max() > good:
        jac = np.empty((r.size, u.size))
        for k in range(u.size):
            du = h if u[k] + h <= 1.0 else -h
            e = u.copy()
            e[k] += du
            jac[:, k] = (resid(e) - r) / du
            used += 1
        improved = False
        while used < budget:
            a = jac.T @ jac
            step = np.linalg.solve(a + lam * np.diag(np.diag(a) + 1e-12), -jac.T @ r)
            un = np.clip(u + step, 0.0, 1.0)
            rn = resid(un)
            used += 1
            if rn @ rn < r @ r:
                u, r, lam = un, rn, max(lam / 10.0, 1e-6)
                improved = True
                break
            lam *= 10.0
        if not improved:
            break
    return u


def _record(evaluations, log, block, params, values, r, extra=None):
    """Append one evaluation (its values, cost and worst error over tolerance) and log it."""
    worst = float(np.abs(r).max())
    evaluations.append({"block": block, **{p.name: v for p, v in zip(params, values)},
                        **(extra or {}), "cost": float(r @ r),
                        "worst_error_over_tolerance_1": worst})
    if log:
        log(f"{block}: " + ", ".join(f"{p.name} {v:.6g}" for p, v in zip(params, values))
            + f" -> worst |error| / tolerance {worst:.3f}")


def _plate_block(spec, runner, card, evaluations, log):
    params = [p for p in spec.free if p.name not in _strength_fields(spec)]
    if not params or not _plate_jobs(spec):
        return card
    start, values_at = _unit_coordinates(params, card)

    def resid(u):
        values = values_at(u)
        c = _with(card, params, values)
        rows = plate_residuals(spec, runner, c)
        r = np.array([row["error_rel"] / row["tolerance_rel"] for row in rows])
        _record(evaluations, log, "compaction", params, values, r)
        return r

    u = _levenberg_marquardt(resid, start, spec.max_evaluations)
    return _with(card, params, values_at(u))


def _box_rows(spec, meas) -> list:
    """Box errors over their tolerances: friction angle, and cohesion if targeted."""
    st = spec.strength
    rows = [(math.radians(meas["phi_deg"]) - st["phi"]) / st["tol_phi"]]
    if st["c"] is not None:
        rows.append((meas["c_Pa"] - st["c"]) / st["tol_c"])
    return rows


def _joint_block(spec, runner, card, evaluations, log):
    """Every free field (strength fields included, as the card's own c and phi) against
    every target at once: the residual holds the plate rows and the box's c and phi errors,
    each over its tolerance, and one evaluation runs the plate and the box."""
    params = list(spec.free)
    if not params:
        return card
    start, values_at = _unit_coordinates(params, card)

    def resid(u):
        values = values_at(u)
        c = _with(card, params, values)
        r = [row["error_rel"] / row["tolerance_rel"] for row in plate_residuals(spec, runner, c)]
        box = {}
        if spec.strength is not None:
            meas = box_measurement(spec, runner, c)
            r += _box_rows(spec, meas)
            box = {"box_phi_deg": meas["phi_deg"], "box_c_Pa": meas["c_Pa"]}
        r = np.array(r)
        _record(evaluations, log, "joint", params, values, r, box)
        return r

    u = _levenberg_marquardt(resid, start, spec.max_evaluations)
    return _with(card, params, values_at(u))


def calibrate(spec: CalibrationSpec | dict, cache_dir=None, log=None) -> CalibrationResult:
    """Find a card whose virtual tests reproduce the spec's targets.

    Parameters
    ----------
    spec : CalibrationSpec or a spec dict (:func:`parse_spec`)
    cache_dir : folder of the rig-run cache (resumable), or None
    log : callable(str) or None, progress messages

    Returns
    -------
    CalibrationResult
        ``residuals`` rows: plate targets (sinkage error relative to the target, tolerance)
        and the strength target (box c and phi against the targets); ``converged`` if every
        row is within its tolerance.
    """
    if isinstance(spec, dict):
        spec = parse_spec(spec)
    runner = RigRunner(cache_dir)
    evaluations: list = []
    card = dataclasses.replace(spec.card, name=spec.name)
    if spec.fit == "joint":
        card = _joint_block(spec, runner, card, evaluations, log)
    else:
        if spec.strength is not None and _strength_free(spec):
            card = _strength_set(spec, card, spec.strength["c"], spec.strength["phi"])
        card = _plate_block(spec, runner, card, evaluations, log)
        card = _strength_block(spec, runner, card, evaluations, log)
    residuals = plate_residuals(spec, runner, card) if _plate_jobs(spec) else []
    ok = all(abs(r["error_rel"]) <= r["tolerance_rel"] for r in residuals)
    strength = None
    if spec.strength is not None:
        meas = box_measurement(spec, runner, card)
        st = spec.strength
        strength = {"box_c_Pa": meas["c_Pa"], "box_phi_deg": meas["phi_deg"],
                    "box_strength": meas["strength"],
                    "want_phi_deg": math.degrees(st["phi"]), "want_c_Pa": st["c"],
                    "error_phi_deg": meas["phi_deg"] - math.degrees(st["phi"]),
                    "error_c_Pa": meas["c_Pa"] - st["c"] if st["c"] is not None else None,
                    "tolerance_deg": math.degrees(st["tol_phi"]), "tolerance_Pa": st["tol_c"],
                    "runs": meas["runs"]}
        ok = ok and abs(strength["error_phi_deg"]) <= strength["tolerance_deg"]
        if st["c"] is not None:
            ok = ok and abs(strength["error_c_Pa"]) <= st["tol_c"]
    return CalibrationResult(spec.name, card, residuals, strength, evaluations, runner.runs,
                             runner.hits, ok)


# ---- presets and shipped cards ------------------------------------------------------------

def load_preset(name: str) -> dict:
    """The shipped calibration spec ``name`` (``clayey_loam`` or ``lete_sand``) as a dict."""
    if name not in PRESET_NAMES:
        raise CalibrationError(f"preset {name!r}: expected one of {list(PRESET_NAMES)}")
    return json.loads((_DATA / f"calibration_{name}.json").read_text())


def load_calibrated_card(name: str) -> SoilCard:
    """The shipped calibrated card of soil ``name`` (``clayey_loam``, ``lete_sand``), as
    written by ``rigidring soil calibrate --preset NAME --write-card``; its residuals are in
    the same file (``fe_backend/soil/data/card_NAME.json``)."""
    if name not in PRESET_NAMES:
        raise CalibrationError(f"calibrated card {name!r}: expected one of "
                               f"{list(PRESET_NAMES)}")
    path = _DATA / f"card_{name}.json"
    if not path.exists():
        raise CalibrationError(f"no calibrated card shipped for {name!r} ({path})")
    data = json.loads(path.read_text())
    return SoilCard.from_dict(data["card"], where=str(path))

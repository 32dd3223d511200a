"""Validation runner: the FE/SPH cases of the validation report from real back-end simulations
(issue 8, item 4).

Each case of :data:`identify.diagnose.validate.CASE_UNITS` that needs the back end is simulated
at the measured conditions, twice:

* **baseline**: the model as the reference study built it: the FE tire with the printed
  material cards (``hlfs_tire(material_set="printed")``), and the study's printed soil card
  (``soil_sph_material_cards.csv``) converted by :meth:`fe_backend.soil.StudyCard.to_soil_card`
  (Poisson's ratio mapped to 0.3 keeping the bulk modulus, cohesion from the yield stress, the
  measured friction angle 30.51 deg, since the card holds none);
* **extended**: our calibrated set where one is shipped: the tire's
  ``material_set="calibrated"`` (``fe_backend/tire/data/hlfs_calibrated.json``) and the
  calibrated clayey-loam card (``fe_backend/soil/data/card_clayey_loam.json``).

Cases and what is measured (conditions from ``hlfs_tire_validation_measured.csv``,
``soil_calibration_targets.csv``, ``soil_stress_at_depth.csv``):

=========================== ==================================================================
vertical_stiffness          ramp load to ``vertical_load_N`` at 103 kPa on rigid ground,
                            k_tot = the load over the rim deflection at which it is reached
                            (the study's Eq. 6-1, a secant; :class:`~fe_backend.rigs.
                            VerticalStiffnessRig`, :func:`~fe_backend.tire.calibrate.
                            vertical_result`); the slope over 20-100 % of the load and below
                            2 kN are details (the FE curve is progressive)
lateral_stiffness           193 kPa, 5895 N, 400 N lateral, displacement control, k_l = steady
                            hold force / held displacement (:class:`~fe_backend.rigs.
                            LateralStiffnessRig`)
longitudinal_stiffness      193 kPa, 5898 N, 1500 N, wheel locked, k_cx likewise
                            (:class:`~fe_backend.rigs.LongitudinalStiffnessRig`)
clayey_loam_sinkage_80kPa   150 mm plate, sinkage where the plate first carries 80 kPa
                            (:class:`~fe_backend.soil.PressureSinkageRig`, settings of the
                            shipped clayey-loam calibration preset)
clayey_loam_friction_angle  shear box at the preset's normal pressures, Mohr-Coulomb fit of
                            the peaks on the split-plane normal stress (deg)
soil_stress_200mm           2 kN, 1 m/s, 193 kPa tire rolling over clayey loam, peak
                            tire-induced vertical stress at 200 mm
                            (:class:`~fe_backend.coupling.StressAtDepthRig`)
lateral_stiffness_on_soil   193 kPa, 5895 N, 1500 N lateral on the clayey-loam bed and on
                            rigid ground with the same tire and settings
                            (:func:`~fe_backend.coupling.lateral_soil_vs_rigid`): the total
                            on soil and its ratio to the rigid-ground value
multipass_rrc               towed tire at 1 m/s, 193 kPa, three passes over one fresh
                            clayey-loam bed per measured load (2, 3, 4 kN): the mean pass-2
                            coefficient, with every pass, the pass-2 mean absolute error and
                            the pass-3 prediction in the details
                            (:mod:`~fe_backend.coupling.multipass`)
=========================== ==================================================================

A case whose simulation cannot give the quantity (no rig, a load never reached, a plate that
fails in bearing) is written with ``simulated: null`` and the measured reason. The ``cause``
is composed from what the runs measured (the parameters the calibration moved and the change
they made; the shape of the pressure-sinkage curve; the box strength against Davis's closed
form), never a fixed sentence.

Every case variant runs in a fresh process and goes through the content-hash store
(:class:`rigidring.store.Store`): its key holds the case, the variant, the settings and
:data:`VERSION`; its stored result holds the SHA-256 of every source file the run loaded and
of the data files (:func:`provenance`). A rerun takes a stored result only while those files
are unchanged, so it computes only what is missing or stale, and a killed run resumes. The
output is a ``rigidring-simulated/1`` document (:func:`identify.diagnose.validate.
read_simulated`) whose cases carry that ``provenance``; ``rigidring validate`` reports a case
whose files no longer match the installed code and data as stale instead of using it.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, Sec. 3.3, 4.2, Ch. 5.
Davis, E.H. (1968). Theories of plasticity and the failure of soil masses. In: Lee, I.K. (ed.),
Soil Mechanics: Selected Topics. Butterworths, 341-380.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

__all__ = ["ValidationSettings", "PRESETS", "CASES", "provenance", "run_validation",
           "write_simulated", "default_store_dir", "DEFAULT_OUTPUT", "VERSION"]

#: version of the case definitions and result extraction in this module (part of every store
#: key; this file is left out of the code fingerprint, so bump it when a result would change)
VERSION = 3  # 3: vertical k_tot is the Eq. 6-1 secant at the applied load

#: where the committed result file lives
DEFAULT_OUTPUT = Path(__file__).parent / "data" / "validation_simulated.json"

#: cases this runner simulates, in report order
CASES = ("vertical_stiffness", "lateral_stiffness", "longitudinal_stiffness",
         "clayey_loam_sinkage_80kPa", "clayey_loam_friction_angle", "soil_stress_200mm",
         "lateral_stiffness_on_soil", "multipass_rrc")

_TIRE_CASES = {"vertical_stiffness": "k_tot", "lateral_stiffness": "k_l",
               "longitudinal_stiffness": "k_cx"}
_MEASURED_PHI_DEG = 30.51  # soil_calibration_targets.csv, MEASURED (shear test)


@dataclass(frozen=True)
class ValidationSettings:
    """Settings of one validation run (SI; every field is part of the store key).

    Parameters
    ----------
    name : str, preset name (recorded)
    rigs : dict of :class:`fe_backend.tire.calibrate.RigSettings` fields (or a RigSettings)
        The FE tire and its rigid-ground stiffness rigs (mesh, lugs, hexahedron rule, mass
        scaling, vertical ramp load, rim speeds, hold, inflation phases): the same settings
        the calibration (:func:`fe_backend.tire.calibrate.evaluate`) runs, so a calibrated
        set validates to the numbers it was fitted to; empty (default): ``RigSettings()``
        (coarse, selective lugs, 10 us). Kept as a dict so that a soil case's process never
        imports the tire code (its provenance lists only what it ran);
        :meth:`rig_settings` builds the RigSettings.
    plate : dict, :class:`~fe_backend.soil.PressureSinkageRig` settings (``spacing``,
        ``box_width``, ...; SI); default the clayey-loam calibration preset's
    shear_box : dict, :class:`~fe_backend.soil.ShearBoxRig` settings; default the preset's
    normal_pressures_Pa : tuple of float (Pa), box normal pressures; default the preset's
    coupled_mesh : str or dict, tire of the coupled runs (``"tiny"``: 24 x 8 without lugs)
    stress_mesh : str or dict or None, tire of the stress-at-depth case (None: coupled_mesh);
        its contact patch sets the stress under it
    coupled_target_dt_s : float (s), tire mass scaling of the coupled runs, default 2e-5
    coupled_inflation_s, coupled_settle_s : float (s), inflation phases of the coupled runs
    stress_bed : dict, :class:`~fe_backend.coupling.BedSpec` fields, default the ``stress``
        preset (1.4 x 0.6 x 0.6 m, 40 mm particles)
    stress_depths_m : tuple of float (m), probe depths (must include 0.2)
    stress_x_start_m : float (m), where the tire is lowered onto the bed
    lateral_soil_bed, lateral_soil_load_N, lateral_soil_force_N : the lateral test on soil
        (bed fields, default the ``coarse`` preset; N; N)
    multipass : dict, :class:`~fe_backend.coupling.multipass.MultipassSettings` fields
        (``loads_N``, ``passes``, ``bed``, ...); the coupled tire's mass scaling and
        inflation phases come from the ``coupled_*`` fields; default the measurements' loads
        on the ``coarse`` bed
    """

    name: str = "coarse"
    rigs: dict = field(default_factory=dict)
    plate: dict = field(default_factory=dict)
    shear_box: dict = field(default_factory=dict)
    normal_pressures_Pa: tuple = ()
    coupled_mesh: object = "tiny"
    stress_mesh: object = None
    coupled_target_dt_s: float = 2e-5
    coupled_inflation_s: float = 0.02
    coupled_settle_s: float = 0.01
    stress_bed: dict = field(default_factory=dict)
    stress_depths_m: tuple = (0.1, 0.2, 0.3, 0.4)
    stress_x_start_m: float = 0.3
    lateral_soil_bed: dict = field(default_factory=dict)
    lateral_soil_load_N: float = 5895.0
    lateral_soil_force_N: float = 1500.0
    multipass: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        rigs = self.rigs
        if not isinstance(rigs, dict):
            if not hasattr(rigs, "__dataclass_fields__"):
                raise ValueError(f"ValidationSettings.rigs must be a RigSettings or a dict of "
                                 f"its fields, got {type(rigs).__name__}")
            rigs = asdict(rigs)
        object.__setattr__(self, "rigs", dict(rigs))
        for name in ("normal_pressures_Pa", "stress_depths_m"):  # JSON gives lists
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def rig_settings(self):
        """The :class:`fe_backend.tire.calibrate.RigSettings` of :attr:`rigs` (ValueError on
        an unknown field or a bad value)."""
        from .tire.calibrate import RigSettings

        try:
            return RigSettings(**self.rigs)
        except TypeError as exc:
            raise ValueError(f"ValidationSettings.rigs: {exc}; expected fields of "
                             "fe_backend.tire.calibrate.RigSettings") from None

    def resolved(self) -> "ValidationSettings":
        """A copy with the soil settings filled from the shipped clayey-loam calibration
        preset and the ``stress`` bed preset where left empty."""
        from .coupling.bed import BED_PRESETS
        from .soil.calibrate import _BOX_KEYS, _PLATE_KEYS, load_preset

        pre = load_preset("clayey_loam")
        plate = self.plate or {_PLATE_KEYS[k]: v for k, v in pre["plate"].items()
                               if k in _PLATE_KEYS}
        box = self.shear_box or {_BOX_KEYS[k]: v for k, v in pre["shear_box"].items()
                                 if k in _BOX_KEYS}
        normal = self.normal_pressures_Pa or tuple(pre["shear_box"]["normal_pressures_Pa"])
        bed = self.stress_bed or asdict(BED_PRESETS["stress"])
        lat_bed = self.lateral_soil_bed or asdict(BED_PRESETS["coarse"])
        if not any(abs(d - 0.2) < 1e-9 for d in self.stress_depths_m):
            raise ValueError("ValidationSettings.stress_depths_m must include 0.2 m (the "
                             f"measured depth), got {self.stress_depths_m!r}")
        return replace(self, plate=dict(plate), shear_box=dict(box),
                       normal_pressures_Pa=tuple(float(p) for p in normal), stress_bed=dict(bed),
                       lateral_soil_bed=dict(lat_bed))

    def as_dict(self) -> dict:
        d = asdict(self)
        d["normal_pressures_Pa"] = list(self.normal_pressures_Pa)
        d["stress_depths_m"] = list(self.stress_depths_m)
        return d


#: the mesh the shipped calibrated tire set was fitted on (``rigidring fe calibrate --mesh
#: 84,26,3,3``): two layers through the lugs and the rubber (the ``coarse`` preset) leave
#: the lateral stiffness 9 % high (84 x 26: 243.3 against 221.1 N/mm with three layers;
#: 168 x 32 with three: 218.7), see :mod:`fe_backend.tire.calibrate`
CALIBRATION_MESH = {"n_theta": 84, "n_section": 26, "n_rubber": 3, "n_lug": 3}

#: ``tiny``: the smallest configuration that measures each quantity at all (tests);
#: ``quick``: the 48 x 12 lugged tire on rigid ground; ``coarse``: the calibration mesh
#: (:data:`CALIBRATION_MESH`: the coarse 84 x 26 grid with three hexahedron layers through
#: the rubber and the lugs) with the calibration's rig settings (4 us mass scaling), the
#: calibration's soil settings, the coupled runs on the 24 x 8 tire at 20 us (the coupled
#: rigs' CI setting)
PRESETS = {
    "tiny": ValidationSettings(
        name="tiny", rigs={"mesh": {"n_theta": 24, "n_section": 8, "n_rubber": 1, "n_lug": 1},
                           "lug_count": 0, "target_dt_s": 2e-5, "vertical_load_N": 2000.0,
                           "hold_s": 0.01, "inflation_s": 0.006, "settle_s": 0.003},
        plate={"spacing": 0.08, "box_width": 0.8, "box_depth": 0.48, "plate_speed": 0.25,
               "settle_time": 0.05, "max_sinkage": 0.15},
        shear_box={"spacing": 0.04, "shear_speed": 0.2, "max_displacement": 0.018,
                   "max_consolidation_time": 0.1},
        normal_pressures_Pa=(10e3, 20e3, 40e3),
        coupled_inflation_s=0.006, coupled_settle_s=0.003,
        stress_bed={"length_m": 0.7, "width_m": 0.32, "depth_m": 0.28, "spacing_m": 0.04,
                    "settle_s": 0.03},
        stress_depths_m=(0.2,), stress_x_start_m=0.25,
        lateral_soil_bed={"length_m": 0.6, "width_m": 0.32, "depth_m": 0.12,
                          "spacing_m": 0.04, "settle_s": 0.03},
        lateral_soil_load_N=1500.0, lateral_soil_force_N=400.0,
        multipass={"loads_N": (2000.0,), "passes": 2, "distance_m": 0.25,
                   "steady_after_m": 0.1, "x_start_m": 0.25,
                   "bed": {"length_m": 0.6, "width_m": 0.32, "depth_m": 0.12,
                           "spacing_m": 0.04, "settle_s": 0.03}}),
    "quick": ValidationSettings(
        name="quick", rigs={"mesh": {"n_theta": 48, "n_section": 12, "n_rubber": 1,
                                     "n_lug": 1}}),
    # the stress case rolls the lugged 48 x 12 tire: its patch carries the 2 kN as the real
    # tire's does (calibrated card: 17.2 kPa at 200 mm against 21.6 under the 24 x 8 tire
    # without lugs, measured 16.6)
    "coarse": ValidationSettings(rigs={"mesh": dict(CALIBRATION_MESH)},
                                 stress_mesh={"n_theta": 48, "n_section": 12, "n_rubber": 1,
                                              "n_lug": 1}),
}


# ---- provenance ---------------------------------------------------------------------------

_CODE_PACKAGES = ("rigidring", "identify", "fe_backend")
#: left out of a run's code fingerprint: reporting, and this module (its result-relevant
#: content is versioned by VERSION)
_CODE_EXCLUDED = ("identify/diagnose/", "fe_backend/validation.py")
#: data files the results read (package-relative); a missing one is recorded as absent, so
#: that shipping it later (e.g. the calibrated tire set) makes a stored result stale
_DATA_FILES = ("fe_backend/soil/data/card_clayey_loam.json",
               "fe_backend/tire/data/hlfs_calibrated.json")
#: data a case does not read (the soil preset's rig settings are part of the store key)
_NOT_READ = {"vertical_stiffness": ("fe_backend/soil/",),
             "lateral_stiffness": ("fe_backend/soil/",),
             "longitudinal_stiffness": ("fe_backend/soil/",),
             "clayey_loam_sinkage_80kPa": ("fe_backend/tire/data/",),
             "clayey_loam_friction_angle": ("fe_backend/tire/data/",),
             # the coupled cases roll the printed tire (_coupled_tire(st, "printed"))
             "soil_stress_200mm": ("fe_backend/tire/data/",),
             "lateral_stiffness_on_soil": ("fe_backend/tire/data/",),
             "multipass_rrc": ("fe_backend/tire/data/",)}


def _case_files(case: str, files: dict) -> dict:
    """The provenance table of one case: source files, and the data files it reads."""
    skip = _NOT_READ.get(case, ())
    return {k: v for k, v in files.items()
            if k.endswith(".py") or not any(k.startswith(x) for x in skip)
            and (k in _DATA_FILES or k.startswith(_DATA_DIRS))}
_DATA_DIRS = ("rigidring/data/hlfs",)


def _package_root(name: str) -> Path:
    import importlib.util

    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError(f"package {name!r} is not importable")
    return Path(list(spec.submodule_search_locations)[0]).parent


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def provenance(modules=None) -> dict:
    """Fingerprint of what a run depends on: ``{"sha256": ..., "files": {path: sha256 or
    None}}``, paths relative to the folder holding the packages.

    ``files`` holds the source file of every loaded module of ``rigidring``, ``identify`` and
    ``fe_backend`` (``modules``: names, default every module loaded in this process;
    ``identify.diagnose`` and this module left out), the study's data files
    (``rigidring/data/hlfs/``) and the shipped calibrated sets (None where absent).
    The runner computes each case variant in a fresh process and records the modules that
    run loaded, so a change to the soil code does not make a tire result stale.
    ``sha256`` hashes the sorted table.
    """
    import sys

    names = sorted(sys.modules) if modules is None else sorted(modules)
    roots = {pkg: _package_root(pkg) for pkg in _CODE_PACKAGES}
    files: dict = {}
    for name in names:
        top = name.split(".")[0]
        mod = sys.modules.get(name)
        if top not in roots or mod is None or not getattr(mod, "__file__", None):
            continue
        path = Path(mod.__file__)
        try:
            rel = path.resolve().relative_to(roots[top].resolve()).as_posix()
        except ValueError:
            continue
        if any(rel.startswith(x) for x in _CODE_EXCLUDED) or not path.is_file():
            continue
        files[rel] = _sha256(path)
    for d in _DATA_DIRS:
        base = roots[d.split("/")[0]]
        for path in sorted((base / d).iterdir()):
            if path.is_file() and path.suffix in (".csv", ".json"):
                files[path.relative_to(base).as_posix()] = _sha256(path)
    for rel in _DATA_FILES:
        path = roots[rel.split("/")[0]] / rel
        files[rel] = _sha256(path) if path.is_file() else None
    digest = hashlib.sha256(json.dumps(files, sort_keys=True).encode()).hexdigest()
    return {"sha256": digest, "files": dict(sorted(files.items()))}


def default_store_dir() -> Path:
    """Store of validation runs: ``RIGIDRING_VALIDATION_STORE`` or
    ``~/.cache/rigidring/validation``."""
    env = os.environ.get("RIGIDRING_VALIDATION_STORE")
    return Path(env) if env else Path.home() / ".cache" / "rigidring" / "validation"


# ---- models -------------------------------------------------------------------------------

def _calibrated_tire_available() -> tuple[bool, str]:
    from rigidring.errors import DataFileError

    from .tire.model import CALIBRATED_PATH, calibrated_set

    try:
        calibrated_set()
    except DataFileError as exc:
        return False, (f"no calibrated FE material set is shipped ({CALIBRATED_PATH.name} "
                       f"missing or unreadable: {exc})")
    return True, ""


def _rig_settings(st: ValidationSettings, integration: str | None = None):
    """The rigid-ground rig settings of ``st``, with another hexahedron rule if given."""
    rs = st.rig_settings()
    return rs if integration is None else replace(rs, integration=integration)


def _coupled_tire(st: ValidationSettings, material_set: str, mesh=None):
    """The tire of a coupled case: ``mesh`` (default ``st.coupled_mesh``), ``"tiny"`` being
    the 24 x 8 tire without lugs, a preset name or MeshResolution fields otherwise."""
    from .tire.mesh import MeshResolution, TireGeometry
    from .tire.model import hlfs_tire

    mesh = st.coupled_mesh if mesh is None else mesh
    if mesh == "tiny":
        return hlfs_tire(resolution=MeshResolution(24, 8), geometry=TireGeometry.hlfs(
            lug_count=0), material_set=material_set)
    res = mesh if isinstance(mesh, str) else MeshResolution(**mesh)
    return hlfs_tire(res, material_set=material_set)


def _stress_mesh(st: ValidationSettings):
    return st.coupled_mesh if st.stress_mesh is None else st.stress_mesh


def _soil_card(variant: str):
    """(SoilCard, description): the study's printed card converted (baseline) or the
    shipped calibrated card (extended)."""
    from .soil.calibrate import load_calibrated_card
    from .soil.materials import load_study_cards

    if variant == "baseline":
        card = load_study_cards()["clayey_loam"].to_soil_card(
            math.radians(_MEASURED_PHI_DEG), negative_poisson="keep_bulk")
        return card, ("the study's printed clayey-loam card (soil_sph_material_cards.csv) "
                      "converted by StudyCard.to_soil_card: K kept, nu 0.3, c from the yield "
                      f"stress, phi {_MEASURED_PHI_DEG} deg (measured; the card has none), "
                      "no compaction cap")
    return load_calibrated_card("clayey_loam"), ("the shipped calibrated clayey-loam card "
                                                 "(fe_backend/soil/data/card_clayey_loam.json)")


def _targets():
    from .tire.calibrate import measured_targets

    return measured_targets()


# ---- case runs (one variant each) ---------------------------------------------------------

#: the structural extension of the FE tire, validated where no calibrated set is shipped
#: (issue 8): the printed tire with the structural assumptions that the structure study
#: (``examples/fe_lateral_structure.py``, variant ``extension_flank3_w8``; the belt rigs'
#: k_by and k_bgamma, :mod:`fe_backend.tire.calibrate` "Status, session 7") measured to move
#: the lateral and longitudinal shares. Card 2 (under tread: printed shear modulus 0.47 MPa,
#: density 596 kg/m^3 against the text's 1224: a suspect card) given the tread compound's
#: modulus, on an 8 mm tread base (15 mm assumed); the tread compound x0.6 (G 3.8 MPa, still
#: above a typical lug compound's 1.5-2.3 MPa) to give back vertical stiffness; the flank's
#: carcass stack x3 (ply turn-ups, chafers, fillers; the crown's carcass unchanged), the bead
#: region tied to the rim up to 50 mm (25 mm assumed) and an 8.00 in rim (7.00 in assumed):
#: the sidewall share; the carcass cords as a balanced bias-ply pair at 35 deg (the printed
#: 0/90 deg layers carry no in-plane shear).
TIRE_EXTENSION = {"carcass_crown_angle_deg": 35.0, "under_tread_modulus_scale": 13.0,
                  "tread_base_m": 0.008, "tread_rubber_modulus_scale": 0.6,
                  "flank_carcass_thickness_scale": 3.0, "rim_flange_height_m": 0.050,
                  "rim_width_m": 0.2032}


def _extension_text(adjustments) -> str:
    from .tire.calibrate import card_change_table

    rows = card_change_table(adjustments)
    out = []
    for r in rows:
        unit, a, b = r["unit"], r["printed"], r["calibrated"]
        if unit == "Pa":
            a, b, unit = a / 1e6, b / 1e6, "MPa"
        elif unit == "m":
            a, b, unit = a * 1e3, b * 1e3, "mm"
        if r["quantity"] == "C01_Pa":
            continue  # moves with C10
        out.append(f"{r['card']} {r['quantity'].replace('_Pa', '')} {a:.4g} -> {b:.4g} {unit}")
    return "; ".join(out)


def _run_vertical(st, material_set, adjustments=None):
    from .tire.calibrate import vertical_result, vertical_rig

    tv = _targets()["k_tot"]
    rs = _rig_settings(st)
    out = vertical_rig(tv, rs).run(rs.tire(adjustments, material_set=material_set))
    v = vertical_result(out, rs.vertical_load_N)
    run = out["run"]
    if not v["reached_load"]:
        return {"value": None, "reason": f"the ramp did not reach {rs.vertical_load_N:g} N "
                f"(largest ground force {v['largest_force_N']:.0f} N)",
                "details": _run_info(run)}
    return {"value": v["k_tot_N_per_m"], "details": {
        "pressure_Pa": tv.pressure_Pa, "load_N": rs.vertical_load_N,
        "integration": _rule_name(rs.integration),
        "fit": "Eq. 6-1: applied load / rim deflection at which the ground force reaches it",
        "k_tot_slope_N_per_m": _finite(v["k_tot_slope_N_per_m"]),
        "k_tot_below_2kN_N_per_m": _finite(v["k_tot_below_2kN_N_per_m"]),
        "deflection_at_load_m": v["deflection_at_load_m"], **_run_info(run)}}


def _rule_name(integration: str) -> str:
    return "selective lugs" if integration == "lugs" else integration


def _run_tangential(st, material_set, symbol, integration=None, adjustments=None):
    import numpy as np

    from .tire.calibrate import tangential_rig

    tg = _targets()[symbol]
    rs = _rig_settings(st, integration)
    out = tangential_rig(symbol, tg, rs).run(rs.tire(adjustments, material_set=material_set))
    run, h = out["run"], out["history"]
    info = {"pressure_Pa": tg.pressure_Pa, "load_N": tg.load_N, "force_N": tg.force_N,
            "integration": _rule_name(rs.integration),
            "fit": "steady hold force / held rim-to-ground displacement (MSER means)",
            "displacement_hold_m": _finite(run["displacement_hold_m"]),
            "ground_fz_hold_N": _finite(run["ground_fz_hold_N"]),
            f"{symbol}_slope_N_per_m": _finite(run[f"{symbol}_slope_N_per_m"]),
            "series_shares": run.get("series_shares"),
            **_run_info(run)}
    if not run["reached_force"]:
        f = np.asarray(h["force_N"], dtype=float)
        x = np.asarray(h["displacement_m"], dtype=float)
        i = int(np.argmax(f))
        info.update({"peak_force_N": float(f[i]), "displacement_at_peak_m": float(x[i]),
                     "largest_displacement_m": float(x.max())})
        return {"value": None, "details": info, "reason": _unreached(info)}
    k = float(out[f"{symbol}_N_per_m"])
    if not math.isfinite(k):
        return {"value": None, "details": info, "reason": "the held displacement was not "
                "positive: no stiffness"}
    return {"value": k, "details": info}


def _unreached(d: dict) -> str:
    """Why a tangential rig gave no stiffness, from its force history: the force peaked and
    fell (softening), or was still rising when the rig's travel ended."""
    f, x, xmax = d["peak_force_N"], d["displacement_at_peak_m"], d["largest_displacement_m"]
    head = (f"the rim never carried {d['force_N']:g} N within the rig's travel: the ground's "
            f"reaction reached {f:.0f} N at {1e3 * x:.1f} mm")
    if xmax - x <= 0.05 * xmax:
        return (head + f" and was still rising when the travel ended at {1e3 * xmax:.1f} mm "
                f"(secant stiffness {f / x / 1e3:.1f} N/mm)")
    return (head + f", then fell while the rim moved on to {1e3 * xmax:.1f} mm (the tread "
            "softens instead of stiffening)")


def _run_info(run: dict) -> dict:
    ms = run.get("mass_scaling") or {}
    return {"dt_s": run.get("dt_s"), "steps": run.get("steps"),
            "rig_wall_s": run.get("wall_s"),
            "added_mass_fraction": ms.get("added_mass_fraction") if isinstance(ms, dict) else None,
            "energy_balance_error_1": max(
                [v for k, v in run.items() if k.startswith("energy_balance_error")
                 and isinstance(v, (int, float))] or [float("nan")])}


def _finite(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _run_sinkage(st, variant):
    import numpy as np

    from .soil.calibrate import RigRunner, sinkage_at

    card, desc = _soil_card(variant)
    settings = dict(st.plate)
    curve = RigRunner().plate(card, 0.15, 100e3, settings)
    z = np.asarray(curve["sinkage_m"])
    p = np.maximum.accumulate(np.asarray(curve["pressure_Pa"]))
    info = {"card": card.as_dict(), "card_source": desc, "plate_radius_m": 0.15,
            "plate_settings": settings, "largest_pressure_Pa": float(p.max()),
            "largest_sinkage_m": float(z.max())}
    if p.max() < 80e3:
        return {"value": None, "details": info, "reason": (
            f"the plate never carried 80 kPa: pressure peaked at {p.max() / 1e3:.1f} kPa by "
            f"{1e3 * z.max():.0f} mm of sinkage (bearing failure)")}
    z80, z40 = sinkage_at(curve, 80e3), sinkage_at(curve, 40e3)
    info.update({"sinkage_40kPa_m": z40,
                 # p ~ z^n between 40 and 80 kPa (Bekker's exponent of the simulated curve)
                 "exponent_40_80kPa_1": (math.log(2.0) / math.log(z80 / z40)
                                         if z40 > 0 and z80 > z40 else None)})
    return {"value": z80, "details": info}


def _run_friction(st, variant):
    from identify.soil import mohr_coulomb_fit

    from .soil.calibrate import RigRunner
    from .soil.rigs import box_strength

    card, desc = _soil_card(variant)
    runner = RigRunner()
    runs = [runner.shear(card, p, dict(st.shear_box)) for p in st.normal_pressures_Pa]
    fit = mohr_coulomb_fit([r["split_normal_stress_Pa"] for r in runs],
                           [r["peak_shear_stress_Pa"] for r in runs])
    c_ds, phi_ds = box_strength(card)
    return {"value": math.degrees(fit.phi), "details": {
        "card": card.as_dict(), "card_source": desc, "box_settings": dict(st.shear_box),
        "box_cohesion_Pa": float(fit.c), "davis_phi_ds_deg": math.degrees(phi_ds),
        "davis_c_ds_Pa": c_ds,
        "runs": [{"normal_pressure_Pa": p, **r} for p, r in zip(st.normal_pressures_Pa, runs)]}}


def _run_stress(st, variant, cache_dir):
    from .coupling.bed import BedSpec, cached_bed
    from .coupling.rigs import StressAtDepthRig

    card, desc = _soil_card(variant)
    spec = BedSpec(**st.stress_bed)
    bed = cached_bed(card, spec, cache_dir)
    tire = _coupled_tire(st, "printed", _stress_mesh(st))
    rig = StressAtDepthRig(pressure_Pa=193e3, load_N=2000.0, speed_m_per_s=1.0,
                           depths_m=tuple(st.stress_depths_m), bed=spec,
                           x_start_m=st.stress_x_start_m, target_dt_s=st.coupled_target_dt_s,
                           inflation_s=st.coupled_inflation_s, settle_s=st.coupled_settle_s)
    out = rig.run(tire, bed=bed)
    run = out["run"]
    peaks = {k: float(v) for k, v in out["peak_stress_Pa"].items()}
    return {"value": peaks["0.2"], "details": {
        "card": card.as_dict(), "card_source": desc, "tire": "printed cards",
        "peak_stress_increment_Pa": peaks,
        "stress_before_tire_Pa": run["stress_before_tire_Pa"],
        "probe_particles_1": run["probe_particles_1"], "rig_wall_s": run["wall_s"],
        "energy_balance_error_1": run["energy_balance_error_1"]}}


def _run_lateral_on_soil(st, variant, cache_dir):
    from .coupling.bed import BedSpec, cached_bed
    from .coupling.lateral import LateralOnSoilRig, lateral_soil_vs_rigid

    card, desc = _soil_card(variant)
    spec = BedSpec(**st.lateral_soil_bed)
    rig = LateralOnSoilRig(pressure_Pa=193e3, load_N=st.lateral_soil_load_N,
                           lateral_force_N=st.lateral_soil_force_N, bed=spec,
                           target_dt_s=st.coupled_target_dt_s,
                           inflation_s=st.coupled_inflation_s, settle_s=st.coupled_settle_s)
    out = lateral_soil_vs_rigid(_coupled_tire(st, "printed"), rig,
                                bed=cached_bed(card, spec, cache_dir))
    k_soil, k_rigid = out["k_l_tot_soil_N_per_m"], out["k_l_N_per_m"]
    srun = out["soil"]["run"]
    info = {"card": card.as_dict(), "card_source": desc, "tire": "printed cards",
            "pressure_Pa": 193e3, "load_N": st.lateral_soil_load_N,
            "lateral_force_N": st.lateral_soil_force_N,
            "definition": "steady hold force / held lateral rim displacement, soil and rigid "
                          "ground with the same tire and settings (lateral_soil_vs_rigid)",
            "k_l_rigid_same_tire_N_per_m": _finite(k_rigid),
            "ratio_soil_over_rigid_1": _finite(out["ratio_1"]),
            "sinkage_before_lateral_m": _finite(srun["sinkage_before_lateral_m"]),
            "soil_fz_hold_N": _finite(srun["soil_fz_hold_N"]),
            "rig_wall_s": srun["wall_s"], "energy_balance_error_1": srun["energy_balance_error_1"],
            "release": srun.get("release")}
    if not srun["reached_force"] or not math.isfinite(k_soil):
        return {"value": None, "details": info, "reason": (
            f"the lateral soil reaction did not reach {st.lateral_soil_force_N:g} N within "
            f"max_s (or the held displacement was not positive)")}
    return {"value": float(k_soil), "details": info}


def _multipass_settings(st):
    from .coupling.multipass import MultipassSettings

    mp = dict(st.multipass)
    if "loads_N" in mp:
        mp["loads_N"] = tuple(mp["loads_N"])
    return MultipassSettings(target_dt_s=st.coupled_target_dt_s,
                             inflation_s=st.coupled_inflation_s, settle_s=st.coupled_settle_s,
                             **mp)


def _run_multipass(st, variant, cache_dir):
    from .coupling.multipass import multipass_result, run_multipass

    card, desc = _soil_card(variant)
    sim = run_multipass(_coupled_tire(st, "printed"), card, _multipass_settings(st),
                        cache_dir=cache_dir)
    res = multipass_result(sim)
    res["details"].update({"card_source": desc, "tire": "printed cards"})
    return res


# ---- the store ----------------------------------------------------------------------------

def _inputs(case: str, variant: str, st: ValidationSettings) -> dict:
    if case in _TIRE_CASES:
        # the fields of the shared rig settings that this case's rig reads
        rigs = st.rig_settings().key((_TIRE_CASES[case],))
        if variant == "selective_lugs":
            rigs["integration"] = "lugs"
        if variant == "structural":
            rigs["adjustments"] = dict(sorted(TIRE_EXTENSION.items()))
        return {"task": "fe_backend.validation", "version": VERSION, "case": case,
                "variant": variant, "settings": {"rigs": rigs}}
    keep = {"clayey_loam_sinkage_80kPa": ("plate",),
            "clayey_loam_friction_angle": ("shear_box", "normal_pressures_Pa"),
            "soil_stress_200mm": ("coupled_mesh", "coupled_target_dt_s", "coupled_inflation_s",
                                  "coupled_settle_s", "stress_bed", "stress_depths_m",
                                  "stress_x_start_m"),
            "lateral_stiffness_on_soil": ("coupled_mesh", "coupled_target_dt_s",
                                          "coupled_inflation_s", "coupled_settle_s",
                                          "lateral_soil_bed", "lateral_soil_load_N",
                                          "lateral_soil_force_N"),
            "multipass_rrc": ("coupled_mesh", "coupled_target_dt_s", "coupled_inflation_s",
                              "coupled_settle_s", "multipass")}[case]
    d = st.as_dict()
    if case == "soil_stress_200mm":  # the tire this case rolls (see stress_mesh)
        d["coupled_mesh"] = _stress_mesh(st)
    return {"task": "fe_backend.validation", "version": VERSION, "case": case,
            "variant": variant, "settings": {k: d[k] for k in keep}}


def _compute(case, variant, st, cache_dir):
    if case in _TIRE_CASES:
        if variant == "selective_lugs":
            return _run_tangential(st, "printed", _TIRE_CASES[case], integration="lugs")
        # (material set, further adjustments, what the extended model is: its adjustments
        # on the printed cards go into the details for the cause)
        if variant == "extended":
            from .tire.model import calibrated_set

            mset, adj = "calibrated", None
            model = ("calibrated set (hlfs_calibrated.json)", calibrated_set()["parameters"])
        elif variant == "structural":
            mset, adj = "printed", TIRE_EXTENSION
            model = ("structural extension (TIRE_EXTENSION)", TIRE_EXTENSION)
        else:
            mset, adj, model = "printed", None, None
        if _TIRE_CASES[case] == "k_tot":
            res = _run_vertical(st, mset, adj)
        else:
            res = _run_tangential(st, mset, _TIRE_CASES[case], adjustments=adj)
        if model is not None:
            res.setdefault("details", {}).update({"model": model[0],
                                                  "adjustments": dict(model[1])})
        return res
    if case == "clayey_loam_sinkage_80kPa":
        return _run_sinkage(st, variant)
    if case == "clayey_loam_friction_angle":
        return _run_friction(st, variant)
    if case == "soil_stress_200mm":
        return _run_stress(st, variant, cache_dir)
    if case == "multipass_rrc":
        return _run_multipass(st, variant, cache_dir)
    return _run_lateral_on_soil(st, variant, cache_dir)


def _child(case, variant, st, cache_dir):
    """Body of the fresh process computing one case variant: the result and the provenance
    of the modules that run loaded."""
    w0 = time.perf_counter()
    result = _compute(case, variant, st, cache_dir)
    result["wall_s"] = time.perf_counter() - w0
    prov = provenance()
    files = _case_files(case, prov["files"])
    result["provenance"] = {"files": files, "sha256": hashlib.sha256(
        json.dumps(files, sort_keys=True).encode()).hexdigest()}
    return _jsonable(result)


def _in_fresh_process(case, variant, st, cache_dir) -> dict:
    """Run :func:`_child` in a new interpreter (``python -c``), arguments and result passed
    as JSON files; its error output is passed through, a failure raises RuntimeError."""
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="rigidring-validation-") as tmp:
        args, res = Path(tmp) / "args.json", Path(tmp) / "result.json"
        args.write_text(json.dumps({"case": case, "variant": variant,
                                    "settings": st.as_dict(),
                                    "cache_dir": None if cache_dir is None else str(cache_dir)}))
        code = ("import sys; from fe_backend.validation import _child_main; "
                "_child_main(sys.argv[1], sys.argv[2])")
        env = dict(os.environ)
        env.setdefault("NUMBA_NUM_THREADS", "1")
        proc = subprocess.run([sys.executable, "-c", code, str(args), str(res)], env=env)
        if proc.returncode != 0 or not res.is_file():
            raise RuntimeError(f"{case} [{variant}]: the simulation process failed (exit code "
                               f"{proc.returncode}; its error is printed above)")
        return json.loads(res.read_text())


def _child_main(args_path, result_path) -> None:
    """Entry of the fresh process (see :func:`_in_fresh_process`)."""
    a = json.loads(Path(args_path).read_text())
    result = _child(a["case"], a["variant"], ValidationSettings(**a["settings"]),
                    a["cache_dir"])
    Path(result_path).write_text(json.dumps(result, allow_nan=False))


def _stored(store, case, variant, st, cache_dir, log, fresh_process=True,
            stored_only=False) -> dict:
    """The result of one case variant: from the store if verified there and computed with the
    installed code and data, else computed (in a fresh process, so that its provenance lists
    exactly the modules it loaded) and stored; claimed while running, so two runners do not
    compute it twice."""
    from identify.diagnose.validate import check_provenance
    from rigidring.store import input_hash

    inputs = _inputs(case, variant, st)
    key = input_hash(inputs)
    d = store.get(key)
    if d is not None:
        out = json.loads((d / "result.json").read_text())
        out["provenance"] = {"files": _case_files(case, out.get("provenance", {}).get(
            "files", {}))}
        changed = check_provenance(out["provenance"])
        if not changed:
            out["store"] = {"key": key, "cached": True}
            log(f"{case} [{variant}]: stored ({key[:12]})")
            return out
        log(f"{case} [{variant}]: stored result is stale ({len(changed)} file(s) changed, "
            f"e.g. {changed[0]}): recomputing")
    if stored_only:
        why = "its stored result is stale" if d is not None else "no stored result"
        return {"value": None, "details": {}, "store": {"key": key, "cached": False},
                "reason": f"not computed: {why} for these settings and this code in the store "
                          f"(composed with stored_only; run `rigidring fe validation-run` "
                          f"without --stored-only to compute it)"}
    if not store.claim(key):
        raise RuntimeError(f"{case} [{variant}]: another live process is computing store key "
                           f"{key}; wait for it or use another --store")
    try:
        log(f"{case} [{variant}]: running")
        result = (_in_fresh_process(case, variant, st, cache_dir) if fresh_process
                  else _child(case, variant, st, cache_dir))
        text = json.dumps(result, indent=1, sort_keys=True, allow_nan=False)
        store.put(inputs, lambda folder: (folder / "result.json").write_text(text), key=key)
        store.log_event("finish", key, case=case, variant=variant, wall_s=result["wall_s"])
    except BaseException as exc:
        store.fail(key, exc)
        raise
    finally:
        store.release(key)
    log(f"{case} [{variant}]: {result.get('value')} in {result['wall_s']:.1f} s")
    out = json.loads(text)
    out["store"] = {"key": key, "cached": False}
    return out


def _jsonable(obj):
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


# ---- causes from the measurements ---------------------------------------------------------

_CARD_FIELDS = {"shear_modulus_Pa": ("G", 1e-6, "MPa"), "bulk_modulus_Pa": ("K", 1e-6, "MPa"),
                "cohesion_Pa": ("c", 1e-3, "kPa"), "friction_angle_rad": ("phi", None, "deg"),
                "dilatancy_angle_rad": ("psi", None, "deg"),
                "cap_pressure_Pa": ("cap p_c0", 1e-3, "kPa"),
                "cap_modulus_Pa": ("cap H", 1e-3, "kPa"), "cap_law": ("cap law", "text", ""),
                "cap_exponent_1": ("cap m", 1.0, ""), "cap_locking_strain_1": ("cap W", 1.0, "")}


def _card_moves(a: dict, b: dict) -> str:
    """The card fields that differ between two card dicts, 'name from -> to unit'."""
    out = []
    for key, (name, scale, unit) in _CARD_FIELDS.items():
        va, vb = a.get(key), b.get(key)
        if scale == "text":
            if va != vb:
                out.append(f"{name} {va or 'none'} -> {vb or 'none'}")
            continue
        if va == vb or (va is not None and vb is not None and math.isclose(va, vb,
                                                                           rel_tol=1e-9)):
            continue

        def fmt(v):
            if v is None:
                return "none"
            return f"{math.degrees(v):.2f}" if scale is None else f"{v * scale:.4g}"
        out.append(f"{name} {fmt(va)} -> {fmt(vb)} {unit}".rstrip())
    return "; ".join(out) if out else "no card field"


def _cause(case, base, ext, measured):
    """(cause, extended description) from the two runs, or (None, None)."""
    bv, ev = base.get("value"), ext.get("value") if ext else None
    bd, ed = base.get("details", {}), (ext or {}).get("details", {})
    if ev is None or "card" not in ed and case not in _TIRE_CASES:
        return None, None
    if bv is None and not (case == "clayey_loam_sinkage_80kPa" and "card" in bd) \
            and case != "longitudinal_stiffness":
        return None, None
    if case == "clayey_loam_sinkage_80kPa" and ext is not None:
        moves = _card_moves(bd["card"], ed["card"])
        if bv is None:
            shape = base["reason"]
        else:
            n = bd.get("exponent_40_80kPa_1")
            shape = (f"on it the plate carries 80 kPa at {1e3 * bv:.1f} mm (40 kPa at "
                     f"{1e3 * bd['sinkage_40kPa_m']:.1f} mm, pressure ~ sinkage^"
                     f"{n:.2f} between them)" if n else
                     f"on it the plate carries 80 kPa at {1e3 * bv:.1f} mm")
        return (f"the study's card has no compaction: the soil under the plate deforms "
                f"elastically and yields in shear only; {shape}, measured "
                f"{1e3 * measured:.0f} mm. The calibration moved: {moves}; with it the sinkage "
                f"is {_mm(ev)} mm"
                + (f" (pressure ~ sinkage^{ed['exponent_40_80kPa_1']:.2f})"
                   if ed.get("exponent_40_80kPa_1") else ""),
                f"calibrated clayey-loam card with a compaction cap ({moves})")
    if case == "clayey_loam_friction_angle" and ext is not None:
        def box(v, d):
            at_end = sum(bool(r.get("peak_at_end")) for r in d["runs"])
            settle = ", ".join("%.1f" % (1e3 * r["consolidation_settlement_m"])
                               for r in d["runs"])
            return (f"box {v:.1f} deg (Davis's closed form for the card's cone, psi = 0: "
                    f"{d['davis_phi_ds_deg']:.1f} deg; peak at the end of the travel in "
                    f"{at_end} of {len(d['runs'])} runs; consolidation settlement "
                    f"{settle} mm)")
        return (f"study card: {box(bv, bd)}: the shear box measures tan(phi_ds) = 3 alpha_phi "
                f"of the plane-strain Drucker-Prager cone (non-associated, psi = 0), below the "
                f"card's phi {math.degrees(bd['card']['friction_angle_rad']):.2f} deg; "
                f"calibrated card: {box(ev, ed)}; it moved {_card_moves(bd['card'], ed['card'])}"
                , f"calibrated clayey-loam card ({_card_moves(bd['card'], ed['card'])})")
    if case == "soil_stress_200mm" and ext is not None:
        def prof(d):
            return ", ".join(f"{float(k) * 1e3:.0f} mm {v / 1e3:.1f}"
                             for k, v in sorted(d["peak_stress_increment_Pa"].items(),
                                                key=lambda kv: float(kv[0])))
        return (f"peak tire-induced stress by depth (kPa): study card {prof(bd)}; calibrated "
                f"card {prof(ed)}; measured {measured / 1e3:.1f} kPa at 200 mm. The two cards "
                f"differ by {_card_moves(bd['card'], ed['card'])}",
                f"calibrated clayey-loam card under the same tire ({ed.get('tire')})")
    if case == "multipass_rrc" and ext is not None and bv is not None:
        from .coupling.multipass import multipass_cause

        return multipass_cause(base, ext)
    if case == "lateral_stiffness_on_soil" and ext is not None and bv is not None \
            and ev is not None:
        def one(v, d):
            r = d["ratio_soil_over_rigid_1"]
            return (f"{v / 1e3:.1f} N/mm on soil vs {d['k_l_rigid_same_tire_N_per_m'] / 1e3:.1f}"
                    f" on rigid ground, same tire (ratio {r:.2f}; sinkage "
                    f"{_mm(d['sinkage_before_lateral_m'])} mm)")
        rb = bd["ratio_soil_over_rigid_1"]
        verdict = ("above the rigid-ground value: a series soil spring cannot do that, the "
                   "sunk tread and sidewall meet a parallel soil path" if rb > 1 else
                   "below the rigid-ground value: the soil acts as a compliance in series")
        return (f"our FE-SPH lateral test at {bd['load_N']:g} N, 193 kPa: study card "
                f"{one(bv, bd)}; calibrated card {one(ev, ed)}: on the study card the total is "
                f"{verdict}",
                f"calibrated clayey-loam card under the same tire ({ed.get('tire')})")
    if case == "longitudinal_stiffness" and ext is not None and bd.get(
            "integration") == "one_point" and "selective" in str(ed.get("integration", "")) \
            and ev is not None:
        got = (f"{bv / 1e3:.1f} N/mm" if bv is not None else base.get("reason"))
        return (f"printed cards with one-point lug hexahedra: {got}; a one-point hexahedron "
                f"has zero-energy (hourglass) modes, and the lugs' longitudinal shear excites "
                f"them. With the lugs selectively integrated (2x2x2 isochoric, one-point "
                f"volumetric: no hourglass mode) the rim carries {ed['force_N']:g} N at "
                f"{_mm(ed.get('displacement_hold_m'))} mm: k_cx {ev / 1e3:.1f} N/mm, measured "
                f"{measured / 1e3:.0f}",
                "printed cards, lug hexahedra selectively integrated "
                "(hlfs_tire(integration='lugs'))")
    if case in _TIRE_CASES and ext is not None and bv is not None and ev is not None \
            and ed.get("adjustments") is not None:
        return _structural_cause(case, bv, bd, ev, ed, measured)
    if case in _TIRE_CASES and ext is not None and bv is not None and ev is not None:
        from .tire.model import calibrated_set

        par = calibrated_set()["parameters"]
        moves = ", ".join(f"{k} {v:g}" for k, v in sorted(par.items()))
        return (f"printed cards give {bv / 1e3:.1f} N/mm, measured {measured / 1e3:.1f}; the "
                f"calibration set {moves} and gives {ev / 1e3:.1f} N/mm",
                f"calibrated FE material set ({moves})")
    return None, None


_SHARE_NAMES = (("sidewall", "k_sidewall_N_per_m"), ("tread", "k_tread_N_per_m"),
                ("contact", "k_contact_N_per_m"))


def _shares_text(ss) -> str:
    return ", ".join(f"{name} {ss[key] / 1e3:.0f}" for name, key in _SHARE_NAMES
                     if math.isfinite(ss.get(key, float("nan")))) + " N/mm"


def _structural_cause(case, bv, bd, ev, ed, measured):
    """(cause, extended) of a tire case whose extension is the structural one: for the
    tangential cases, where the printed tire's compliance sits (its series shares, the
    weakest named) and what the extension changed in each share."""
    what = ("calibrated set" if str(ed.get("model", "")).startswith("calibrated") else
            "structural extension")
    ext = f"{what} of the printed tire ({_extension_text(ed['adjustments'])})"
    head = (f"printed cards: {bv / 1e3:.1f} N/mm ({100 * (bv / measured - 1):+.1f} %), "
            f"measured {measured / 1e3:.0f}")
    sb, se = bd.get("series_shares"), ed.get("series_shares")
    if case == "vertical_stiffness" or not sb or not se:
        return (f"{head}; with the {ext}: {ev / 1e3:.1f} N/mm "
                f"({100 * (ev / measured - 1):+.1f} %)", ext)
    finite = [(n, k) for n, k in _SHARE_NAMES[:2] if math.isfinite(sb.get(k, float("nan")))]
    weak, wk = min(finite, key=lambda nk: sb[nk[1]])
    gains = ", ".join(f"{n} x{se[k] / sb[k]:.2f}" for n, k in finite
                      if math.isfinite(se.get(k, float("nan"))))
    need = 1.0 / (1.0 / measured - 1.0 / sb[wk]) if sb[wk] > measured else float("inf")
    other = ("; even a rigid other share leaves the total below the measurement"
             if not math.isfinite(need) else
             f"; with the {weak} share as it is, the measured total needs the other share at "
             f"{need / 1e3:.0f} N/mm")
    return (f"{head}: the rim-to-ground displacement splits into series shares ("
            f"{_shares_text(sb)}), the weakest the {weak} ({sb[wk] / 1e3:.0f} N/mm){other}. "
            f"The printed under-tread card (G 0.47 MPa under 30 mm lugs) carries the tread "
            f"share, the membrane flank and its bead tie the sidewall share. With the {ext}: "
            f"{_shares_text(se)} ({gains}), total {ev / 1e3:.1f} N/mm "
            f"({100 * (ev / measured - 1):+.1f} %)", ext)


def _evidence(case, res) -> str | None:
    """What the baseline run measured besides its value, in words (tire cases)."""
    d = res.get("details", {})
    v = res.get("value")
    if case == "vertical_stiffness" and v is not None:
        low = d.get("k_tot_below_2kN_N_per_m")
        slope = d.get("k_tot_slope_N_per_m")
        shape = ""
        if low and slope:
            shape = (" (progressive: stiffening with deflection)" if low < v < slope else
                     " (softening with deflection)" if slope < v < low else "")
        return (f"ramp to {d['load_N']:g} N at {d['pressure_Pa'] / 1e3:g} kPa: "
                f"{d['load_N']:g} N over the deflection at it "
                f"{_mm(d.get('deflection_at_load_m'))} mm = {v / 1e3:.1f} N/mm (Eq. 6-1); "
                "slope of the curve"
                + (f" {low / 1e3:.1f} N/mm below 2 kN" if low else "")
                + (f", {slope / 1e3:.1f} N/mm over 20-100 % of the load" if slope else "")
                + shape + "; mass "
                f"scaling added {100 * (d.get('added_mass_fraction') or 0):.0f} % mass; energy "
                f"balance error {d.get('energy_balance_error_1', float('nan')):.1e}")
    if case in ("lateral_stiffness", "longitudinal_stiffness"):
        sym = _TIRE_CASES[case]
        if v is None:
            return _unreached(d) if "peak_force_N" in d else res.get("reason")
        slope = d.get(f"{sym}_slope_N_per_m")
        return (f"{d['force_N']:g} N at {d['load_N']:g} N, {d['pressure_Pa'] / 1e3:g} kPa: "
                f"held displacement {_mm(d.get('displacement_hold_m'))} mm, hold stiffness "
                f"{v / 1e3:.1f} N/mm"
                + (f", loading slope {slope / 1e3:.1f} N/mm" if slope else "")
                + f"; vertical force at the hold {d.get('ground_fz_hold_N') or 0:.0f} N")
    return None


def _mm(v):
    return "-" if v is None else f"{1e3 * v:.1f}"


# ---- the runner ---------------------------------------------------------------------------

def run_validation(settings: ValidationSettings | str = "coarse", cases=None, store_dir=None,
                   bed_cache_dir=None, command: str | None = None, log=None,
                   fresh_process: bool = True, stored_only: bool = False) -> dict:
    """Simulate the validation cases and return the ``rigidring-simulated/1`` document.

    Parameters
    ----------
    settings : ValidationSettings or preset name (:data:`PRESETS`), default ``"coarse"``
    cases : iterable of str, optional
        Case names (default :data:`CASES`); the others are left out of the document.
    store_dir : path, optional, the results store (default :func:`default_store_dir`)
    bed_cache_dir : path, optional, cache of settled soil beds (default the coupling's)
    command : str, optional, the command line recorded in ``source``
    log : callable(str), optional, progress messages
    fresh_process : bool, default True
        Compute each case variant in a fresh (spawned) process, so that its provenance lists
        only the modules that run loaded; False computes in this process (its provenance
        then lists every module loaded here: a stricter staleness test).
    stored_only : bool, default False
        Compose the document from the store only: a variant without a current stored result
        is not computed and its case says so (``simulated: null`` with the reason).

    Returns
    -------
    dict : ``{"format", "source", "created", "settings", "cases": {...}}``.
    Each case holds ``simulated`` (baseline, SI, or None with ``reason``), ``unit``,
    ``source``, the measured ``cause`` with ``extended`` and ``simulated_after`` when an
    extended model exists, ``details`` (settings, per-variant measurements, store keys) and
    ``provenance`` (the files its runs loaded, with their SHA-256).
    """
    from identify.diagnose.validate import CASE_UNITS, SIMULATED_FORMAT, measured_values
    from rigidring import __version__
    from rigidring.store import Store

    if isinstance(settings, str):
        if settings not in PRESETS:
            raise ValueError(f"settings: unknown preset {settings!r}; expected one of "
                             f"{sorted(PRESETS)}")
        settings = PRESETS[settings]
    st = settings.resolved()
    st.rig_settings()  # bad tire-rig settings are refused before anything runs
    names = list(CASES) if cases is None else list(cases)
    bad = [c for c in names if c not in CASES]
    if bad:
        raise ValueError(f"cases: unknown {bad}; expected names from {', '.join(CASES)}")
    log = log or (lambda msg: None)
    store = Store(store_dir if store_dir is not None else default_store_dir())
    store.clean_tmp()
    commit = _git_commit()
    source = (f"{command or 'fe_backend.validation.run_validation'} (rigidring {__version__}"
              f"{', git ' + commit if commit else ''}, validation VERSION {VERSION}, "
              f"preset {st.name}; per-case code and data hashes in 'provenance')")
    measured = measured_values()
    tire_ok, tire_why = _calibrated_tire_available()
    out_cases = {}
    for case in CASES:
        if case not in names:
            continue
        base = _stored(store, case, "baseline", st, bed_cache_dir, log, fresh_process,
                       stored_only)
        ext, ext_why = None, None
        if case in _TIRE_CASES:
            if tire_ok:
                ext = _stored(store, case, "extended", st, bed_cache_dir, log,
                              fresh_process, stored_only)
            elif case == "longitudinal_stiffness" and \
                    st.rig_settings().integration == "one_point":
                # no calibrated set, one-point lugs: the element fix of the lugs' hourglass
                # mode instead
                ext = _stored(store, case, "selective_lugs", st, bed_cache_dir, log,
                              fresh_process, stored_only)
            else:
                # no calibrated set: the structural extension the structure study found
                ext = _stored(store, case, "structural", st, bed_cache_dir, log,
                              fresh_process, stored_only)
                ext_why = tire_why
        else:
            ext = _stored(store, case, "extended", st, bed_cache_dir, log, fresh_process,
                          stored_only)
        details = {"settings": _inputs(case, "baseline", st)["settings"],
                   "baseline": _variant(base, "printed tire cards; study soil card")}
        if ext is not None:
            details["extended"] = _variant(ext, "calibrated set" if tire_ok else (
                "selective lug integration" if ext_why is None else
                "structural extension (TIRE_EXTENSION)"))
        if ext_why:
            details["extension_status"] = ext_why
        evidence = _evidence(case, base)
        if evidence:
            details["evidence"] = evidence
        entry = {"unit": CASE_UNITS[case], "source": source}
        if base.get("value") is None and "peak_force_N" in base.get("details", {}):
            base["reason"] = _unreached(base["details"])
            details["baseline"]["reason"] = base["reason"]
        if base.get("value") is None:
            entry.update({"simulated": None, "reason": base["reason"]})
        else:
            entry["simulated"] = float(base["value"])
        cause, extended = _cause(case, base, ext, measured.get(case))
        if ext is not None and ext.get("value") is not None and cause:
            entry.update({"cause": cause, "extended": extended,
                          "simulated_after": float(ext["value"])})
        elif ext is not None and ext.get("value") is None:
            details["extension_status"] = f"extended model gave no value: {ext['reason']}"
        entry["details"] = details
        files = dict(base.get("provenance", {}).get("files", {}))
        files.update((ext or {}).get("provenance", {}).get("files", {}))
        entry["provenance"] = {"files": dict(sorted(files.items())), "sha256": hashlib.sha256(
            json.dumps(files, sort_keys=True).encode()).hexdigest()}
        out_cases[case] = entry
    return {"format": SIMULATED_FORMAT, "source": source,
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "settings": st.as_dict(), "cases": out_cases}


def _variant(res: dict, what: str) -> dict:
    d = {"value": res.get("value"), "what": what, "wall_s": res.get("wall_s"),
         "cached": res.get("store", {}).get("cached"),
         "store_key": res.get("store", {}).get("key"), **res.get("details", {})}
    if res.get("reason"):
        d["reason"] = res["reason"]
    return d


def _git_commit() -> str | None:
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def write_simulated(doc: dict, path) -> Path:
    """Write the document atomically as JSON (NaN refused)."""
    from rigidring._io import atomic_write

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(_jsonable(doc), indent=1, allow_nan=False) + "\n"
    atomic_write(path, lambda fh: fh.write(text))
    return path

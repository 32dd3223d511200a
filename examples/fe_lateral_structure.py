"""Which structural assumption makes the FE tire laterally soft? One variant at a time (issue #4).

Usage::

    python examples/fe_lateral_structure.py [--variants baseline,flange_50mm,...]
                                            [--mesh coarse] [--cache-dir DIR] [--json]

Every variant changes ONE structural assumption of the HLFS FE tire from the shipped model
(printed cards, carcass cords at a 35 deg crown angle, W7 rim, 25 mm flange tie, 8 mm sidewall
rubber, 15 mm tread base, 3 x 1 mm carcass stack, selectively integrated lugs) and runs the
three measured-condition rigs of the calibration (:class:`fe_backend.tire.calibrate.
RigSettings`, coarse mesh, 10 us mass scaling):

* ``k_tot``: 103 kPa ramp, Eq. 6-1 (6 kN over the deflection at it), with the 20-100 % slope;
* ``k_l`` and its split (:func:`fe_backend.rigs.lateral.lateral_compliance_split`: sidewall,
  tread, contact shares in series) at 193 kPa, 5895 N, 400 N, displacement control;
* ``k_cx`` at 193 kPa, 5898 N, 1500 N (wheel locked, displacement control).

:data:`VARIANTS` says for each what is printed in the study and what is ours. Each variant is
several minutes on one thread (coarse); results are stored in ``--cache-dir`` (one JSON per
variant, keyed by the variant, the settings and :data:`VERSION`), so a rerun prints the table
without running a model. :func:`run_variant` returns the figures (the slow test
``tests/fe_backend/tire/test_fe_lateral_rig.py`` checks the baseline's split).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

#: version of the variant definitions and the result extraction (part of the cache key)
VERSION = 1


@dataclass(frozen=True)
class Variant:
    """One structural change: ``geometry`` (:class:`fe_backend.tire.mesh.TireGeometry`
    fields), ``adjustments`` (card adjustments, on top of the 35 deg crown angle),
    ``thickness`` (:class:`fe_backend.tire.model.MembraneThickness` fields), ``integration``
    (hexahedron rule; None: the settings'), ``source`` (what the study prints about the
    assumption changed, and what is ours)."""

    meaning: str
    source: str
    geometry: dict = field(default_factory=dict)
    adjustments: dict = field(default_factory=dict)
    thickness: dict = field(default_factory=dict)
    integration: str | None = None


def _extension() -> tuple[dict, dict]:
    from fe_backend.tire.model import split_adjustments
    from fe_backend.validation import TIRE_EXTENSION

    # the crown angle comes from DEFAULT_FIXED (35 deg) unless a variant names another
    return split_adjustments({k: v for k, v in TIRE_EXTENSION.items()
                              if k != "carcass_crown_angle_deg"})


#: the validation's structural extension (:data:`fe_backend.validation.TIRE_EXTENSION`: under
#: tread x13 on an 8 mm base, tread x0.6, flank carcass x3, 50 mm tie, 8.00 in rim), split
#: into card adjustments and TireGeometry fields: variant ``extension_flank3_w8`` and the
#: base of the probes that name it
_EXT_CARDS, _EXT_GEOMETRY = _extension()

VARIANTS = {
    "baseline": Variant(
        "the shipped model: printed cards, crown 35 deg, W7 rim, 25 mm flange tie, 8 mm "
        "sidewall rubber, 15 mm tread base, 3 x 1 mm carcass stack, selective lugs",
        "cards printed (Tables 3-1..3-4) except the crown angle (ours: the printed 0/90 deg "
        "layers are no bias-ply carcass); every dimension below the designation is ours"),
    "flange_50mm": Variant(
        "lower sidewall tied to the rim up to 50 mm above the bead seat (25 mm shipped): a "
        "stiffer, taller bead region (apex, ply turn-ups)",
        "ours: the study gives no rim width, flange height or bead geometry",
        geometry={"rim_flange_height_m": 0.050}),
    "sidewall_rubber_16mm": Variant(
        "16 mm sidewall rubber outside the carcass (8 mm shipped): more rubber to carry the "
        "flank's bending",
        "ours: the study prints the sidewall card but no thickness",
        geometry={"sidewall_rubber_m": 0.016}),
    "tread_base_8mm": Variant(
        "8 mm tread base under the lugs (15 mm shipped): the lugs stand on a thinner layer "
        "of the soft under-tread card",
        "ours: the study prints the under-tread card, not its thickness",
        geometry={"tread_base_m": 0.008}),
    "under_tread_as_tread": Variant(
        "under-tread card 2 given the tread compound's modulus (x13.2: G 6.26 MPa instead "
        "of 0.47 MPa): the lugs rock on a base as stiff as themselves",
        "printed card 2 (G 0.47 MPa, density 596 kg/m^3 against 1224 in the text: suspect); "
        "the change is ours",
        adjustments={"under_tread_modulus_scale": 13.2}),
    "no_lugs": Variant(
        "no lugs (smooth 15 mm tread base): the lugs' share of the tread compliance",
        "the lug pattern is printed (42 lugs, 139 x 25 x 30 mm, 34 deg); removing it is a "
        "diagnostic, not a candidate",
        geometry={"lug_count": 0}),
    "carcass_x2": Variant(
        "carcass stack twice as thick (3 x 2 mm instead of 3 x 1 mm): membrane stiffness x2",
        "ours: the study prints the carcass moduli, not the layer thicknesses",
        adjustments={"carcass_thickness_scale": 2.0}),
    "rubber_selective": Variant(
        "every rubber hexahedron selectively integrated (no hourglass mode anywhere; the "
        "shipped model integrates only the lugs so): does the one-point sidewall and tread "
        "base soften the flank's bending or the lugs' base?",
        "numerical choice (ours)",
        integration="rubber"),
    "combined_ut13_flange50_tread06": Variant(
        "NOT one change: the calibration probe that the single variants point to: under "
        "tread as stiff as the tread card (x13), 50 mm flange tie, tread compound x0.6 "
        "(G 3.8 MPa, still above a typical lug compound's 1.5-2.3 MPa) to give back the "
        "vertical stiffness the under tread adds",
        "ours (see the single variants)",
        geometry={"rim_flange_height_m": 0.050},
        adjustments={"under_tread_modulus_scale": 13.0, "tread_rubber_modulus_scale": 0.6}),
    "combined_ut13_flange50_tread0385": Variant(
        "the same probe with the tread compound x0.385 (G 2.4 MPa, a typical lug compound): "
        "how much k_tot the lugs can give back, and what it costs k_cx",
        "ours (see the single variants)",
        geometry={"rim_flange_height_m": 0.050},
        adjustments={"under_tread_modulus_scale": 13.0, "tread_rubber_modulus_scale": 0.385}),
    "combined_ut13_flange50_lugs0385": Variant(
        "the probe with the lugs alone (card 1) x0.385 (G 2.4 MPa, a typical lug compound), "
        "the under tread and shoulder kept stiff: does softening only the lugs give back "
        "k_tot without costing k_l?",
        "ours (see the single variants)",
        geometry={"rim_flange_height_m": 0.050},
        adjustments={"under_tread_modulus_scale": 13.0, "lug_rubber_modulus_scale": 0.385}),
    "combined_ut13_flange50_base8": Variant(
        "NOT one change: the probe with a thinner stiff base: under tread x13, 50 mm flange "
        "tie, 8 mm tread base, tread compound as printed: a thin stiff base keeps the lugs "
        "from rocking (shear ~ G/t) while the crown band bends more easily (~ E t^3): a lever "
        "on the vertical that spares the lateral?",
        "ours (see the single variants)",
        geometry={"rim_flange_height_m": 0.050, "tread_base_m": 0.008},
        adjustments={"under_tread_modulus_scale": 13.0}),
    "combined_ut13_flange50_base8_tread06": Variant(
        "NOT one change: the thin-base probe with the tread compound x0.6",
        "ours (see the single variants)",
        geometry={"rim_flange_height_m": 0.050, "tread_base_m": 0.008},
        adjustments={"under_tread_modulus_scale": 13.0, "tread_rubber_modulus_scale": 0.6}),
    "combined_ut13_flange50_base8_tread075": Variant(
        "NOT one change: the thin-base probe with the tread compound x0.75",
        "ours (see the single variants)",
        geometry={"rim_flange_height_m": 0.050, "tread_base_m": 0.008},
        adjustments={"under_tread_modulus_scale": 13.0, "tread_rubber_modulus_scale": 0.75}),
    "extension_flank2": Variant(
        "NOT one change: the validation's structural extension (under tread x13 on an 8 mm "
        "base, 50 mm tie, tread x0.6) with the flank's carcass stack twice as thick (ply "
        "turn-ups, chafers: the crown's carcass unchanged)",
        "ours (see the single variants)",
        geometry={k: v for k, v in _EXT_GEOMETRY.items() if k != "rim_width_m"},
        adjustments={**_EXT_CARDS, "flank_carcass_thickness_scale": 2.0}),
    "extension_flank3_w8": Variant(
        "NOT one change: the structural extension with the flank's carcass stack x3 and the "
        "8.00 in rim",
        "ours (see the single variants)",
        geometry=_EXT_GEOMETRY,
        adjustments=_EXT_CARDS),
    "extension_flank3_w8_ut6": Variant(
        "NOT one change: extension_flank3_w8 with the under tread x6 instead of x13",
        "ours (see the single variants)",
        geometry=_EXT_GEOMETRY,
        adjustments={**_EXT_CARDS, "under_tread_modulus_scale": 6.0}),
    "extension_flank3_w8_sw05": Variant(
        "NOT one change: extension_flank3_w8 with the sidewall rubber (cards 4, 5) x0.5: a "
        "lever on the structural share of the vertical stiffness, which matters more at the "
        "vertical test's 103 kPa than at the lateral test's 193 kPa?",
        "ours (see the single variants)",
        geometry=_EXT_GEOMETRY,
        adjustments={**_EXT_CARDS, "sidewall_rubber_modulus_scale": 0.5}),
    "extension_flank3_w8_shape25": Variant(
        "NOT one change: extension_flank3_w8 with a rounder section (super-ellipse exponent "
        "2.5 instead of 3.5): the crown's transverse curvature sets how fast the contact "
        "patch, and with it the pressure's share of k_tot, grows with deflection",
        "ours: the study prints no section shape",
        geometry={**_EXT_GEOMETRY, "shape_exponent": 2.5},
        adjustments=_EXT_CARDS),
    "extension_flank3_w8_parent033": Variant(
        "NOT one change: extension_flank3_w8 with the card-6 parent sheet x1/3 (printed "
        "800 MPa, as stiff as the cords): a softer crown band for the vertical, the flank's "
        "thicker stack keeping the lateral?",
        "printed card 6 (parent sheet E 800 MPa); the change is ours",
        geometry=_EXT_GEOMETRY,
        adjustments={**_EXT_CARDS, "carcass_parent_modulus_scale": 1 / 3}),
    "extension_flank3_w8_crown45": Variant(
        "NOT one change: extension_flank3_w8 with the carcass cords at a 45 deg crown angle "
        "(35 deg shipped)",
        "ours: the study prints 0/90 deg layers",
        geometry=_EXT_GEOMETRY,
        adjustments={**_EXT_CARDS, "carcass_crown_angle_deg": 45.0}),
    "extension_flank3_w8_crown45_parent060_tread066": Variant(
        "NOT one change: extension_flank3_w8_crown45 with the card-6 parent sheet x0.6 and "
        "the tread compound x0.66",
        "ours (see the single variants)",
        geometry=_EXT_GEOMETRY,
        adjustments={**_EXT_CARDS, "tread_rubber_modulus_scale": 0.66,
                     "carcass_crown_angle_deg": 45.0, "carcass_parent_modulus_scale": 0.6}),
    "extension_flank3_w8_crown45_parent050_tread069": Variant(
        "NOT one change: extension_flank3_w8_crown45 with the card-6 parent sheet x0.5 and "
        "the tread compound x0.69",
        "ours (see the single variants)",
        geometry=_EXT_GEOMETRY,
        adjustments={**_EXT_CARDS, "tread_rubber_modulus_scale": 0.69,
                     "carcass_crown_angle_deg": 45.0, "carcass_parent_modulus_scale": 0.5}),
    "rim_w8": Variant(
        "8.00 in rim (7.00 in shipped): beads 25 mm further apart",
        "ours: the study gives no rim width",
        geometry={"rim_width_m": 0.2032}),
}


#: the tire's mass as printed (hlfs_tire.json, Sec. 3.2.2: 37.2 kg; the study's FE model 38.0)
PRINTED_MASS_KG = 37.2


def tire_mass_kg(name: str, settings=None) -> float:
    """Mass (kg) of the FE tire of variant ``name`` (rubber and membranes; the rim apart):
    the printed 37.2 kg bounds how much structure the unprinted thicknesses may hold."""
    from fe_backend.tire.calibrate import RigSettings

    st = settings if settings is not None else RigSettings()
    return build_tire(VARIANTS[name], st).tire_mass_kg()


def _key(name: str, variant: Variant, settings) -> str:
    doc = {"v": VERSION, "name": name, "variant": asdict(variant),
           "settings": settings.key()}
    return hashlib.sha1(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def build_tire(variant: Variant, settings):
    """The HLFS tire of ``settings`` (mesh, lugs, integration) with ``variant`` applied."""
    from fe_backend.tire.calibrate import DEFAULT_FIXED
    from fe_backend.tire.mesh import TireGeometry
    from fe_backend.tire.model import MembraneThickness, hlfs_tire

    geom = dict(variant.geometry)
    if settings.lug_count is not None:
        geom.setdefault("lug_count", settings.lug_count)
    adj = dict(DEFAULT_FIXED)
    adj.update(variant.adjustments)
    return hlfs_tire(settings.resolution(), geometry=TireGeometry.hlfs(**geom),
                     thickness=MembraneThickness(**variant.thickness),
                     card_adjustments=adj,
                     integration=variant.integration or settings.integration)


def run_variant(name: str, settings=None, cache_dir=None, log=None) -> dict:
    """Run the three rigs on variant ``name`` of :data:`VARIANTS`; returns ``k_tot_N_per_m``
    (Eq. 6-1), ``k_tot_slope_N_per_m`` (20-100 %), ``k_tot_below_2kN_N_per_m``, ``k_l_N_per_m``
    with the split ``k_sidewall_N_per_m``, ``k_tread_N_per_m``, ``k_contact_N_per_m``,
    ``sliding_fraction_1``, ``k_cx_N_per_m``, the largest energy-balance error and the wall
    time (s). Stored in ``cache_dir`` if given."""
    import time

    from fe_backend.rigs.lateral import lateral_compliance_split
    from fe_backend.tire.calibrate import (RigSettings, measured_targets, tangential_rig,
                                           vertical_result, vertical_rig)

    if name not in VARIANTS:
        raise ValueError(f"unknown variant {name!r}; expected one of {sorted(VARIANTS)}")
    st = settings if settings is not None else RigSettings()
    var = VARIANTS[name]
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"{name}-{_key(name, var, st)}.json"
        if path.is_file():
            return json.loads(path.read_text())["result"]
    say = log or (lambda m: None)
    tg = measured_targets()
    w0 = time.perf_counter()
    errs = []
    vert = vertical_rig(tg["k_tot"], st).run(build_tire(var, st))
    v = vertical_result(vert, st.vertical_load_N)
    errs += [vert["run"]["energy_balance_error_inflation_1"],
             vert["run"]["energy_balance_error_loading_1"]]
    say(f"{name}: k_tot {v['k_tot_N_per_m'] / 1e3:.1f} N/mm (Eq. 6-1)")
    rig = tangential_rig("k_l", tg["k_l"], st)
    split = lateral_compliance_split(rig, build_tire(var, st))
    errs.append(split["energy_balance_error_1"])
    say(f"{name}: k_l {split['k_l_N_per_m'] / 1e3:.1f} N/mm (sidewall "
        f"{split['k_sidewall_N_per_m'] / 1e3:.0f}, tread {split['k_tread_N_per_m'] / 1e3:.0f})")
    lon = tangential_rig("k_cx", tg["k_cx"], st).run(build_tire(var, st))
    errs.append(lon["run"]["energy_balance_error_1"])
    out = {"variant": name, "meaning": var.meaning, "source": var.source,
           "k_tot_N_per_m": v["k_tot_N_per_m"], "k_tot_slope_N_per_m": v["k_tot_slope_N_per_m"],
           "k_tot_below_2kN_N_per_m": v["k_tot_below_2kN_N_per_m"],
           "deflection_at_load_m": v["deflection_at_load_m"],
           **{k: split[k] for k in ("k_l_N_per_m", "k_sidewall_N_per_m", "k_tread_N_per_m",
                                    "k_contact_N_per_m", "sliding_fraction_1",
                                    "contact_half_angle_deg", "ground_fz_N")},
           "k_cx_N_per_m": float(lon["k_cx_N_per_m"]),
           "reached": bool(v["reached_load"] and lon["run"]["reached_force"]),
           "energy_balance_error_1": float(max(errs)),
           "added_mass_fraction": float(vert["run"]["mass_scaling"]["added_mass_fraction"]),
           "wall_s": time.perf_counter() - w0, "settings": st.key()}
    say(f"{name}: k_cx {out['k_cx_N_per_m'] / 1e3:.1f} N/mm ({out['wall_s']:.0f} s)")
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"variant": asdict(var), "result": out}, indent=1) + "\n")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default=",".join(VARIANTS),
                    help=f"comma-separated variants (default all: {', '.join(VARIANTS)})")
    ap.add_argument("--mesh", default="coarse", help="mesh preset (default coarse)")
    ap.add_argument("--cache-dir", default=".fe_lateral_structure_cache",
                    help="stored results (default .fe_lateral_structure_cache)")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args(argv)
    from fe_backend.tire.calibrate import RigSettings

    st = replace(RigSettings(), mesh=args.mesh)
    names = [n.strip() for n in args.variants.split(",") if n.strip()]
    rows = [run_variant(n, st, args.cache_dir,
                        log=lambda m: print(m, file=sys.stderr, flush=True)) for n in names]
    for r in rows:  # cheap: mesh and element masses only
        r["tire_mass_kg"] = tire_mass_kg(r["variant"], st)
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'variant':22s} {'k_tot':>6s} {'slope':>6s} {'k_l':>6s} {'sidew':>6s} "
          f"{'tread':>6s} {'k_cx':>6s} {'mass':>5s}  N/mm, kg (k_tot Eq. 6-1; slope 20-100 %)")
    for r in rows:
        print(f"{r['variant']:22s} " + " ".join(
            f"{r[k] / 1e3:6.1f}" for k in ("k_tot_N_per_m", "k_tot_slope_N_per_m",
                                           "k_l_N_per_m", "k_sidewall_N_per_m",
                                           "k_tread_N_per_m", "k_cx_N_per_m"))
            + f" {r['tire_mass_kg']:5.1f}")
    print(f"{'measured':22s}  250.0         305.0                302.0  {PRINTED_MASS_KG:5.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``rigidring soil ...``: soil material cards, the virtual pressure-sinkage test and the
automatic calibration of a card.

Only argparse is imported here; the solver is imported inside the handlers.
"""

from __future__ import annotations

_CARD_HELP = ("study card name from the card file (clayey_loam, lete_sand, "
              "loose_sand_starting_point) or 'direct' to give the values with --density etc.")


def _add_card_args(p) -> None:
    p.add_argument("--soil", default="lete_sand", help=_CARD_HELP + " (default lete_sand)")
    p.add_argument("--cards", metavar="FILE.csv", default=None,
                   help="study card file (columns soil, tangent_modulus_Et_MPa, "
                   "bulk_modulus_C1_MPa, shear_modulus_G_MPa, yield_stress_MPa, density_kg_m3); "
                   "default: the shipped soil_sph_material_cards.csv")
    p.add_argument("--friction-angle-deg", type=float, default=31.1, metavar="DEG",
                   help="Mohr-Coulomb friction angle phi in degrees (not part of the study's "
                   "card; default 31.1, LETE sand)")
    p.add_argument("--dilatancy-angle-deg", type=float, default=0.0, metavar="DEG",
                   help="dilatancy angle psi in degrees, 0 <= psi <= phi (default 0)")
    p.add_argument("--negative-poisson", choices=("refuse", "keep_bulk", "keep_shear"),
                   default="refuse",
                   help="a study card with Poisson's ratio < 0 (clayey loam: G = 7 MPa > "
                   "1.5 C1): 'refuse' (default), or map it to nu = --target-poisson keeping "
                   "the bulk ('keep_bulk') or the shear ('keep_shear') modulus")
    p.add_argument("--target-poisson", type=float, default=0.3, metavar="NU",
                   help="Poisson's ratio of a mapped card (default 0.3)")
    p.add_argument("--density", type=float, default=None, metavar="KG_PER_M3",
                   help="direct card: density in kg/m^3")
    p.add_argument("--bulk-modulus-MPa", type=float, default=None, metavar="MPA",
                   help="direct card: bulk modulus K in MPa")
    p.add_argument("--shear-modulus-MPa", type=float, default=None, metavar="MPA",
                   help="direct card: shear modulus G in MPa")
    p.add_argument("--calibrated", choices=("clayey_loam", "lete_sand"), default=None,
                   help="use the shipped calibrated card of this soil (cap included; "
                   "fe_backend/soil/data/card_NAME.json) instead of --soil")
    p.add_argument("--cohesion-kPa", type=float, default=None, metavar="KPA",
                   help="cohesion c in kPa: required for a direct card; for a study card it "
                   "replaces the cohesion derived from the yield stress")


def register(sub) -> None:
    soil = sub.add_parser("soil", help="SPH soil: material cards and virtual soil tests",
                          description="Drucker-Prager SPH soil (Bui et al. 2008), optionally "
                          "with a compaction cap. Inputs in the units named by each flag; "
                          "records and JSON output in SI.")
    ssub = soil.add_subparsers(dest="soil_command", metavar="ACTION")
    ssub.required = True

    c = ssub.add_parser("card", help="convert a soil card and print the solver's card",
                        description="Convert the reference study's card (tangent modulus, "
                        "bulk modulus C1, shear modulus G, yield stress, density) or a direct "
                        "card to the solver's card: K, G, E, nu, c, phi, psi and the "
                        "Drucker-Prager constants (see fe_backend.soil.materials). A card with "
                        "a negative Poisson's ratio is refused unless --negative-poisson maps it.")
    _add_card_args(c)
    c.add_argument("--json", action="store_true", help="print the card as JSON (SI keys)")
    c.set_defaults(handler=_card)

    s = ssub.add_parser("sinkage", help="run the virtual pressure-sinkage test, write a record",
                        description="Push a rigid circular plate at constant speed into a "
                        "settled SPH bed (quarter model by symmetry) and record plate pressure "
                        "against sinkage (record kind pressure_sinkage: t_s, sinkage_m, "
                        "pressure_Pa, force_N).")
    _add_card_args(s)
    s.add_argument("--preset", choices=("coarse", "quick", "fine"), default="coarse",
                   help="particle spacing: coarse 40 mm (default), quick 25 mm, fine 12.5 mm")
    s.add_argument("--plate-radius-mm", type=float, default=150.0, metavar="MM",
                   help="plate radius in mm (default 150)")
    s.add_argument("--box-mm", type=float, default=800.0, metavar="MM",
                   help="box width and soil depth in mm (default 800)")
    s.add_argument("--max-pressure-kPa", type=float, default=200.0, metavar="KPA",
                   help="stop at this mean plate pressure in kPa (default 200)")
    s.add_argument("--plate-speed-mm-per-s", type=float, default=100.0, metavar="MM_PER_S",
                   help="plate speed in mm/s (default 100)")
    s.add_argument("--out", required=True, metavar="FILE.csv",
                   help="record CSV (a JSON sidecar is written beside it)")
    s.add_argument("--json", action="store_true",
                   help="print {csv, json, final_sinkage_m, final_pressure_Pa} as JSON")
    s.set_defaults(handler=_sinkage)

    k = ssub.add_parser(
        "calibrate", help="find a soil card whose virtual tests reproduce target parameters",
        description="Calibrate an SPH soil card (Drucker-Prager cone or Mohr-Coulomb surface, "
        "with a compaction cap) by "
        "running the virtual pressure-sinkage and shear-box rigs: targets are a Bekker curve "
        "(n, k_c, k_phi, plate radius), measured sinkage points (sinkage at a pressure) and "
        "Mohr-Coulomb c, phi (or phi alone). The spec format is documented in "
        "fe_backend.soil.calibrate.parse_spec; presets: clayey_loam (48 mm at 80 kPa, "
        "phi 30.51 deg), lete_sand (n 0.79, k_c 102 kN/m^(n+1), k_phi 5301 kN/m^(n+2) "
        "over 0-200 kPa and box c 1.3 kPa, phi 31.1 deg at the box's ultimate strength, on "
        "the Mohr-Coulomb yield surface, fitted jointly: a card with exactly the box strength "
        "fails under the plate near 200 kPa). Output: the card, the residual per target, the "
        "evaluations. Rig runs are cached in --cache, so an interrupted run resumes.")
    src = k.add_mutually_exclusive_group(required=True)
    src.add_argument("--target", metavar="FILE.json",
                     help="calibration spec (JSON object: card, free, targets, plate, "
                     "shear_box; units in the key names)")
    src.add_argument("--preset", choices=("clayey_loam", "lete_sand"),
                     help="shipped spec of the reference study's soils")
    k.add_argument("--cache", metavar="DIR", default=None,
                   help="folder of cached rig runs (default: none, nothing is reused); a "
                   "run's key hashes its card, rig settings and the soil code (SPH kernels, "
                   "solver, rigs, cards), so runs made before a code change are not reused")
    k.add_argument("--max-evaluations", type=int, default=None, metavar="N",
                   help="override the spec's budget: plate-rig runs of the compaction block, "
                   "or evaluations (plate and box) of a joint fit")
    k.add_argument("--write-card", metavar="FILE.json", default=None,
                   help="write the result (card, residuals, evaluations) to this JSON file")
    k.add_argument("--json", action="store_true", help="print the result as JSON")
    k.set_defaults(handler=_calibrate)


def _make_card(args):
    import math

    from rigidring.params import ParameterError

    from .materials import SoilCard, load_study_cards

    if getattr(args, "calibrated", None):
        from .calibrate import load_calibrated_card
        return load_calibrated_card(args.calibrated)
    phi = math.radians(args.friction_angle_deg)
    psi = math.radians(args.dilatancy_angle_deg)
    if args.soil == "direct":
        missing = [f for f in ("density", "bulk_modulus_MPa", "shear_modulus_MPa",
                               "cohesion_kPa") if getattr(args, f) is None]
        if missing:
            raise ParameterError("--soil direct needs " + ", ".join(
                "--" + m.replace("_", "-") for m in missing))
        return SoilCard(args.density, args.bulk_modulus_MPa * 1e6, args.shear_modulus_MPa * 1e6,
                        args.cohesion_kPa * 1e3, phi, psi, name="direct")
    cards = load_study_cards(args.cards)
    if args.soil not in cards:
        raise ParameterError(f"--soil {args.soil!r}: not in the card file; expected one of "
                             f"{sorted(cards)} or 'direct'")
    card = cards[args.soil].to_soil_card(phi, psi, negative_poisson=args.negative_poisson,
                                         target_poisson=args.target_poisson)
    if args.cohesion_kPa is not None:
        card = SoilCard(card.density, card.bulk_modulus, card.shear_modulus,
                        args.cohesion_kPa * 1e3, phi, psi, name=card.name)
    return card


def _card(args) -> int:
    from rigidring.cli import print_json

    card = _make_card(args)
    a_phi, a_psi, k_c = card.drucker_prager()
    out = card.as_dict()
    out.update({"alpha_phi_1": a_phi, "alpha_psi_1": a_psi, "k_c_Pa": k_c,
                "p_wave_speed_m_per_s": card.p_wave_speed, "k0_jaky_1": card.k0_jaky})
    if args.json:
        print_json(out)
    else:
        for key, value in out.items():
            print(f"{key:24s} {value}")
    return 0


def _sinkage(args) -> int:
    from rigidring.cli import print_json
    from rigidring.records import write_record

    from .rigs import PRESETS, PressureSinkageRig

    card = _make_card(args)
    rig = PressureSinkageRig(card, plate_radius=args.plate_radius_mm / 1e3,
                             box_width=args.box_mm / 1e3, box_depth=args.box_mm / 1e3,
                             max_pressure=args.max_pressure_kPa * 1e3,
                             plate_speed=args.plate_speed_mm_per_s / 1e3,
                             spacing=PRESETS[args.preset])
    rec = rig.run()
    csv_path, json_path = write_record(args.out, rec)
    out = {"csv": str(csv_path), "json": str(json_path),
           "final_sinkage_m": float(rec.columns["sinkage"][-1]),
           "final_pressure_Pa": float(rec.columns["pressure"][-1])}
    if args.json:
        print_json(out)
    else:
        print(f"wrote {csv_path}: sinkage {out['final_sinkage_m'] * 1e3:.2f} mm at "
              f"{out['final_pressure_Pa'] / 1e3:.1f} kPa")
    return 0


def _calibrate(args) -> int:
    import json
    import sys

    from rigidring._io import read_json_object
    from rigidring.cli import print_json

    from .calibrate import CalibrationError, calibrate, load_preset, parse_spec

    if args.preset is not None:
        obj = load_preset(args.preset)
        where = f"preset {args.preset}"
    else:
        obj = read_json_object(args.target)
        where = str(args.target)
    if args.max_evaluations is not None:
        if args.max_evaluations < 0:
            raise CalibrationError("--max-evaluations must be >= 0")
        obj = {**obj, "max_evaluations": args.max_evaluations}
    spec = parse_spec(obj, where=where)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)
    result = calibrate(spec, cache_dir=args.cache, log=log)
    out = result.as_dict()
    if args.write_card:
        from pathlib import Path

        from rigidring._io import atomic_write
        atomic_write(Path(args.write_card), lambda fh: (json.dump(out, fh, indent=1),
                                                        fh.write("\n")))
    if args.json:
        print_json(out)
    else:
        print(f"{result.name}: within tolerance {result.converged}, rig runs "
              f"{result.rig_runs}, cache hits {result.cache_hits}")
        for row in result.residuals:
            print(f"  {row['target']:8s} p {row['pressure_Pa'] / 1e3:7.1f} kPa  z "
                  f"{row['sinkage_m'] * 1e3:7.2f} mm  want {row['want_m'] * 1e3:7.2f} mm  "
                  f"error {100 * row['error_rel']:+6.2f} %")
        if result.strength is not None:
            st = result.strength
            print(f"  box phi {st['box_phi_deg']:.2f} deg (want {st['want_phi_deg']:.2f}), "
                  f"c {st['box_c_Pa'] / 1e3:.2f} kPa")
    return 0

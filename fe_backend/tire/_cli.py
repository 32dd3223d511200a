"""``rigidring fe ...``: the explicit FE tire from the command line (mesh summary, virtual
vertical-stiffness test, calibration to the measured stiffnesses).

Only argparse is imported here; numpy, numba and the solver load inside the handlers.
"""

from __future__ import annotations

_PRESETS = ("coarse", "standard", "fine")


def register(sub) -> None:
    fe = sub.add_parser(
        "fe", help="explicit finite-element tire: mesh, virtual tests on rigid surfaces",
        description="The Numba explicit FE model of the HLFS 220/70B16 tire (Mooney-Rivlin "
        "hexahedra, layered cord membranes, rigid rim). SI units unless a flag names another.")
    fsub = fe.add_subparsers(dest="fe_command", metavar="FE_COMMAND")

    m = fsub.add_parser("mesh", help="build the tire mesh and print its summary",
                        description="Build the parametric HLFS mesh at a preset resolution and "
                        "print node/element counts by part, mass by part (kg), the stable time "
                        "step (s) and the geometry (m).")
    m.add_argument("--mesh", choices=_PRESETS, default="coarse",
                   help="mesh preset (default coarse; standard and fine are finer)")
    m.add_argument("--json", action="store_true", help="print the summary as JSON")
    m.set_defaults(handler=_mesh)

    v = fsub.add_parser(
        "vertical", help="virtual vertical-stiffness test on rigid ground (record CSV + JSON)",
        description="Inflate the tire with the rim held, press it on rigid ground at constant "
        "speed until the ground force reaches --load-N, hold, and write the record "
        "(t_s, deflection_m, force_N, rim_force_N) with its JSON sidecar. k_tot (N/m) is the "
        "study's Eq. 6-1: --load-N over the deflection at which the ground force reaches it "
        "(the value compared with the measured 250 N/mm); the slope of ground force against "
        "deflection above 20 %% of the load is printed beside it (the curve is progressive).")
    v.add_argument("--pressure-kPa", type=float, default=193.0, metavar="KPA",
                   help="inflation pressure in kPa (default 193; HLFS grid 103, 193, 275)")
    v.add_argument("--load-N", type=float, default=6000.0, metavar="N",
                   help="largest vertical load in N (default 6000)")
    v.add_argument("--press-speed-m-per-s", type=float, default=0.25, metavar="V",
                   help="rim pressing speed in m/s (default 0.25)")
    v.add_argument("--mesh", choices=_PRESETS, default="coarse",
                   help="mesh preset (default coarse)")
    v.add_argument("--target-dt-s", type=float, default=None, metavar="DT",
                   help="mass-scaling target time step in s (default: none, the stable step)")
    v.add_argument("--out", metavar="FILE.csv", default=None,
                   help="write the record here (and FILE.json beside it)")
    v.add_argument("--json", action="store_true", help="print the result as JSON")
    v.set_defaults(handler=_vertical)

    c = fsub.add_parser(
        "calibrate", help="fit card adjustments so that k_tot, k_l, k_cx match the measured "
        "HLFS stiffnesses (250 / 305 / 302 N/mm)",
        description="Damped Gauss-Newton on the log ratios of the model's vertical (103 kPa "
        "ramp to 6 kN; k_tot = 6 kN over the deflection at it, the study's Eq. 6-1), lateral (193 kPa, 5895 N, 400 N) and longitudinal (193 kPa, 5898 N, "
        "1500 N) stiffnesses to the measured ones (hlfs_tire_validation_measured.csv), "
        "varying by default the carcass stack thickness factor (not printed; 3 x 1 mm "
        "assumed), the under-tread modulus factor and the tread compound modulus factor, "
        "within physically defensible bounds (fe_backend.tire.calibrate.PARAMETER_BOUNDS), "
        "with the carcass cords held at a 35 deg crown angle. The rigs are the "
        "measured-condition rigs of the validation runner (RigSettings: selectively "
        "integrated lugs, 10 us mass scaling). Each evaluation runs the three "
        "rigs (minutes on the coarse mesh); evaluations are stored in --cache-dir so an "
        "interrupted run resumes. Prints the parameters, the achieved stiffnesses (N/mm) and "
        "the change from the printed cards.")
    c.add_argument("--mesh", default="coarse", metavar="MESH",
                   help="mesh preset (coarse, standard, fine; default coarse) or "
                   "N_THETA,N_SECTION,N_RUBBER,N_LUG divisions, e.g. 84,26,3,3 (the coarse "
                   "grid with three layers through the rubber and the lugs)")
    c.add_argument("--target-dt-s", type=float, default=None, metavar="DT",
                   help="mass-scaling target time step in s (default: the rig settings', "
                   "fe_backend.tire.calibrate.RigSettings.target_dt_s, 4e-6; 0 for none)")
    c.add_argument("--tolerance", type=float, default=0.05, metavar="FRAC",
                   help="stop when every |k / k_measured - 1| is below this (default 0.05)")
    c.add_argument("--max-evaluations", type=int, default=16, metavar="N",
                   help="budget of model evaluations, three rigs each (default 16)")
    c.add_argument("--cache-dir", default=".fe_calibration_cache", metavar="DIR",
                   help="folder for stored evaluations (default ./.fe_calibration_cache)")
    c.add_argument("--start", action="append", default=[], metavar="NAME=VALUE",
                   help="starting value of a parameter (repeatable), e.g. "
                   "carcass_crown_angle_deg=40 (deg); scales are factors (1)")
    c.add_argument("--write", metavar="FILE.json", nargs="?", const="package", default=None,
                   help="write the calibrated material set (default: the package's "
                   "fe_backend/tire/data/hlfs_calibrated.json)")
    c.add_argument("--threads", type=int, default=1, metavar="N",
                   help="kernel threads per evaluation (default 1)")
    c.add_argument("--symbols", default="k_tot,k_l,k_cx", metavar="LIST",
                   help="comma-separated stiffnesses to fit, from k_tot (vertical), k_l "
                   "(lateral), k_cx (longitudinal); only their rigs run (default all three)")
    c.add_argument("--parameters", default=None, metavar="LIST",
                   help="comma-separated card adjustments to vary, at most one per fitted "
                   "stiffness (default carcass_thickness_scale,under_tread_modulus_scale,"
                   "tread_rubber_modulus_scale; with two stiffnesses the first two)")
    c.add_argument("--fixed", action="append", default=None, metavar="NAME=VALUE",
                   help="card adjustment held constant in every evaluation (repeatable), "
                   "e.g. carcass_crown_angle_deg=35 (deg; the default when --fixed is not "
                   "given); --fixed none holds nothing")
    c.add_argument("--jacobian-mesh", default=None, metavar="MESH",
                   help="two-fidelity calibration: take the forward-difference Jacobian on "
                   "this cheaper mesh (a preset name, or N_THETA,N_SECTION,N_RUBBER,N_LUG "
                   "divisions, e.g. 48,12,2,2), every step-deciding residual on --mesh "
                   "(default: the Jacobian on --mesh too)")
    c.add_argument("--max-step", type=float, default=0.7, metavar="U",
                   help="largest Gauss-Newton step in each calibration coordinate (natural "
                   "log of a factor, 10 deg for an angle; default 0.7, a factor of 2)")
    c.add_argument("--json", action="store_true", help="print the result as JSON")
    c.set_defaults(handler=_calibrate)


class FECliError(ValueError):
    """Bad command-line input (exit code 2)."""


def _pairs(items, flag: str) -> dict:
    """``["NAME=VALUE", ...]`` -> ``{NAME: float(VALUE)}``."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep:
            raise FECliError(f"{flag} expects NAME=VALUE with a number, got {item!r}")
    return out


def _mesh_spec(text: str, flag: str = "--jacobian-mesh"):
    """``--mesh`` / ``--jacobian-mesh``: a preset name or ``N_THETA,N_SECTION,N_RUBBER,N_LUG``."""
    if text in _PRESETS:
        return text
    parts = text.split(",")
    try:
        n = [int(p) for p in parts]
    except ValueError:
        n = []
    if len(n) != 4:
        raise FECliError(f"{flag} expects a preset ({', '.join(_PRESETS)}) or four "
                         f"integers N_THETA,N_SECTION,N_RUBBER,N_LUG, got {text!r}")
    from .mesh import MeshResolution

    try:
        MeshResolution(*n)
    except ValueError as exc:
        raise FECliError(f"{flag}: {exc}") from None
    return dict(zip(("n_theta", "n_section", "n_rubber", "n_lug"), n))


def _mesh(args) -> int:
    from rigidring.cli import print_json

    from .model import hlfs_tire
    from .solver import ExplicitSolver

    tire = hlfs_tire(args.mesh)
    summary = tire.mesh.summary()
    summary["mass_by_part_kg"] = tire.mass_by_part()
    summary["tire_mass_kg"] = tire.tire_mass_kg()
    summary["stable_dt_s"] = ExplicitSolver(tire.explicit_model()).dt
    if args.json:
        print_json(summary)
    else:
        print(f"HLFS 220/70B16, mesh {args.mesh}: {summary['nodes']} nodes, "
              f"{summary['hexahedra']} hexahedra, {summary['membrane_triangles']} membrane "
              f"triangles; tire mass {summary['tire_mass_kg']:.1f} kg; stable dt "
              f"{summary['stable_dt_s']:.3e} s")
        for part, n in summary["elements_by_part"].items():
            print(f"  {part:18s} {n:7d} elements  {summary['mass_by_part_kg'][part]:6.2f} kg")
    return 0


def _vertical(args) -> int:
    if not args.pressure_kPa > 0 or not args.load_N > 0:
        raise FECliError("--pressure-kPa and --load-N must be > 0")
    if args.out is not None and not args.out.lower().endswith(".csv"):
        raise FECliError(f"--out must name a .csv file, got {args.out!r}")
    from rigidring.cli import print_json

    from ..rigs import VerticalStiffnessRig
    from .model import hlfs_tire

    rig = VerticalStiffnessRig(pressure_Pa=args.pressure_kPa * 1e3, load_N=args.load_N,
                               press_speed_m_per_s=args.press_speed_m_per_s,
                               target_dt_s=args.target_dt_s)
    out = rig.run(hlfs_tire(args.mesh))
    if args.out is not None:
        from rigidring.records import write_record

        write_record(args.out, out["record"])
    from .calibrate import vertical_result

    v = vertical_result(out, args.load_N)
    result = {"k_tot_N_per_m": v["k_tot_N_per_m"], "k_tot_slope_N_per_m": out["k_tot_N_per_m"],
              "deflection_at_load_m": v["deflection_at_load_m"], "run": out["run"],
              "record": args.out}
    if args.json:
        print_json(result)
    else:
        r = out["run"]
        print(f"k_tot = {v['k_tot_N_per_m'] / 1e3:.1f} N/mm at {args.pressure_kPa:g} kPa "
              f"(Eq. 6-1; slope above 20 % of the load {out['k_tot_N_per_m'] / 1e3:.1f} N/mm; "
              f"max deflection {r['max_deflection_m'] * 1e3:.1f} mm, energy balance error "
              f"{r['energy_balance_error_loading_1']:.1e}, {r['steps']} steps, "
              f"{r['wall_s']:.0f} s)")
    return 0


def _calibrate(args) -> int:
    if args.target_dt_s is not None and args.target_dt_s < 0:
        raise FECliError(f"--target-dt-s must be >= 0 (s), got {args.target_dt_s}")
    if not 0 < args.tolerance < 1:
        raise FECliError(f"--tolerance must be in (0, 1), got {args.tolerance}")
    if args.max_evaluations < 1 or args.threads < 1:
        raise FECliError("--max-evaluations and --threads must be >= 1")
    start = _pairs(args.start, "--start")
    if args.fixed is None:
        fixed = None
    elif args.fixed == ["none"]:
        fixed = {}
    else:
        fixed = _pairs(args.fixed, "--fixed")
    if not args.max_step > 0:
        raise FECliError(f"--max-step must be > 0, got {args.max_step}")
    if args.write not in (None, "package") and not args.write.lower().endswith(".json"):
        raise FECliError(f"--write must name a .json file, got {args.write!r}")
    import sys

    from rigidring.cli import print_json

    from .calibrate import (DEFAULT_PARAMETERS, CalibrationError, RigSettings, calibrate,
                            card_change_table, write_calibrated)
    from .calibrate import PARAMETERS

    symbols = [x.strip() for x in args.symbols.split(",") if x.strip()]
    bad = [x for x in symbols if x not in ("k_tot", "k_l", "k_cx")]
    if not symbols or bad:
        raise FECliError(f"--symbols: expected names from k_tot, k_l, k_cx, got {args.symbols!r}")
    if args.parameters is None:
        names = list(DEFAULT_PARAMETERS[:len(symbols)])
    else:
        names = [x.strip() for x in args.parameters.split(",") if x.strip()]
    for label, given in (("--parameters", names), ("--start", start),
                         ("--fixed", fixed or {})):
        unknown = set(given) - set(PARAMETERS)
        if unknown:
            raise FECliError(f"{label}: unknown parameter(s) {sorted(unknown)}; expected "
                             f"{sorted(PARAMETERS)}")
    if not names or len(names) > len(symbols):
        raise FECliError(f"--parameters: give one to {len(symbols)} names (one per fitted "
                         f"stiffness), got {names}")
    unknown = set(start) - set(names)
    if unknown:
        raise FECliError(f"--start: {sorted(unknown)} not among the varied parameters {names}")
    from dataclasses import replace

    settings = RigSettings(mesh=_mesh_spec(args.mesh, "--mesh"), threads=args.threads)
    if args.target_dt_s is not None:
        settings = replace(settings, target_dt_s=args.target_dt_s or None)
    jac = None
    if args.jacobian_mesh is not None:
        jac = replace(settings, mesh=_mesh_spec(args.jacobian_mesh))
    try:
        res = calibrate(names, start=start, settings=settings, tolerance=args.tolerance,
                        max_evaluations=args.max_evaluations, cache_dir=args.cache_dir,
                        fixed=fixed, symbols=symbols, max_step=args.max_step,
                        jacobian_settings=jac,
                        log=lambda m: print(m, file=sys.stderr, flush=True))
    except CalibrationError as exc:
        print(f"rigidring fe calibrate: {exc}", file=sys.stderr)
        return 1
    written = None
    if args.write is not None:
        written = str(write_calibrated(res, None if args.write == "package" else args.write))
    table = card_change_table(res.parameters)
    if args.json:
        print_json({"parameters": res.parameters, "achieved_N_per_m": res.achieved,
                    "residuals_1": res.residuals, "converged": res.converged,
                    "evaluations": len(res.evaluations), "card_changes": table,
                    "written": written})
        return 0
    print(f"calibration {'converged' if res.converged else 'NOT converged'} after "
          f"{len(res.evaluations)} evaluations")
    for s, k in res.achieved.items():
        tgt = res.targets[s]["value_N_per_m"]
        print(f"  {s:6s} {k / 1e3:7.1f} N/mm  measured {tgt / 1e3:6.1f}  "
              f"({100 * res.residuals[s]:+.1f} %)")
    for name, value in res.parameters.items():
        print(f"  {name} = {value:.4g}")
    print("card changes from the printed cards:")
    for row in table:
        ch = "" if row["change_1"] is None else f" ({100 * row['change_1']:+.0f} %)"
        print(f"  {row['card']:22s} {row['quantity']:18s} {row['printed']:.4g} -> "
              f"{row['calibrated']:.4g} {row['unit']}{ch}")
    if written:
        print(f"written: {written}")
    return 0

"""``rigidring fe validation-run``: simulate the FE/SPH cases of the validation report.

Only argparse is imported here; the runner (:mod:`fe_backend.validation`) loads in the handler.
"""

from __future__ import annotations

import argparse

_PRESETS = ("tiny", "quick", "coarse")
_CASES = ("vertical_stiffness", "lateral_stiffness", "longitudinal_stiffness",
          "clayey_loam_sinkage_80kPa", "clayey_loam_friction_angle", "soil_stress_200mm",
          "lateral_stiffness_on_soil", "multipass_rrc")


def _fe_subparsers(sub):
    """The subparsers of ``rigidring fe`` (made here if the tire's CLI did not make it)."""
    fe = sub.choices.get("fe")
    if fe is None:
        fe = sub.add_parser("fe", help="explicit finite-element tire and back-end runs")
        return fe.add_subparsers(dest="fe_command", metavar="FE_COMMAND")
    for action in fe._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action
    return fe.add_subparsers(dest="fe_command", metavar="FE_COMMAND")


def _run(args) -> int:
    import sys

    from rigidring.cli import print_json

    from .validation import run_validation, write_simulated

    def log(msg):
        if not args.quiet:
            print(f"validation-run: {msg}", file=sys.stderr, flush=True)

    command = f"rigidring fe validation-run --out {args.out} --mesh {args.mesh}" + (
        f" --cases {' '.join(args.cases)}" if args.cases else "")
    if args.stored_only:
        command += " --stored-only"
    doc = run_validation(args.mesh, cases=args.cases, store_dir=args.store,
                         bed_cache_dir=args.bed_cache, command=command, log=log,
                         stored_only=args.stored_only)
    path = write_simulated(doc, args.out)
    summary = {"out": str(path), "source": doc["source"], "cases": {
        name: {k: e.get(k) for k in ("simulated", "unit", "simulated_after", "reason")
               if k in e} for name, e in doc["cases"].items()}}
    if args.json:
        print_json(summary)
    else:
        for name, e in summary["cases"].items():
            val = e.get("simulated")
            text = (f"{val:.6g} {e['unit']}" if val is not None
                    else f"no value ({e.get('reason')})")
            if e.get("simulated_after") is not None:
                text += f"; extended {e['simulated_after']:.6g} {e['unit']}"
            print(f"{name}: {text}")
        print(f"written: {path}")
    return 0


def register(sub) -> None:
    fsub = _fe_subparsers(sub)
    p = fsub.add_parser(
        "validation-run", help="simulate the FE/SPH cases of `rigidring validate` and write "
        "a rigidring-simulated/1 file",
        description="Run the back-end simulations of the validation report at the measured "
        "conditions: vertical stiffness (103 kPa ramp to the preset's load), lateral (193 kPa, "
        "5895 N, 400 N) and longitudinal (193 kPa, 5898 N, 1500 N) stiffness on rigid ground, "
        "clayey-loam plate sinkage at 80 kPa (150 mm plate), shear-box friction angle, the "
        "peak soil stress at 200 mm under the 2 kN, 1 m/s, 193 kPa tire, and the lateral "
        "stiffness on soil beside rigid ground with the same tire (193 kPa, 5895 N, 1500 N). "
        "Each case runs the "
        "baseline (printed tire cards; the study's soil card) and the extended model (the "
        "shipped calibrated sets, where they exist). Every run is kept in a content-hash "
        "store, so a rerun computes only what is missing and a killed run resumes. Values in "
        "SI (N/m, m, Pa; angle in deg). Then: rigidring validate --simulated FILE --json.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--out", required=True, metavar="FILE.json",
                   help="output file (format rigidring-simulated/1)")
    p.add_argument("--mesh", choices=_PRESETS, default="coarse",
                   help="settings preset (fe_backend.validation.PRESETS): tiny = 24 x 8 tire "
                   "without lugs at 20 us mass scaling, 80/40 mm soil particles (tests); "
                   "quick = 48 x 12 lugged tire; coarse = the calibration's lugged tire "
                   "(84 x 26, three layers through rubber and lugs, 4 us mass scaling) and "
                   "the soil calibration's settings; the coupled runs use the 24 x 8 tire at "
                   "20 us (stress: the 40 mm stress bed; lateral on soil: the coarse bed) in "
                   "quick and coarse")
    p.add_argument("--cases", nargs="+", choices=_CASES, metavar="CASE",
                   help=f"cases to run (default all: {', '.join(_CASES)})")
    p.add_argument("--store", metavar="DIR", default=None,
                   help="results store (default $RIGIDRING_VALIDATION_STORE or "
                   "~/.cache/rigidring/validation)")
    p.add_argument("--bed-cache", metavar="DIR", default=None,
                   help="cache of settled soil beds (default $RIGIDRING_BED_CACHE or "
                   "~/.cache/rigidring/beds)")
    p.add_argument("--stored-only", action="store_true", help="compute nothing: write the "
                   "file from the results already in the store (a case without one is null "
                   "and says so)")
    p.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(handler=_run)

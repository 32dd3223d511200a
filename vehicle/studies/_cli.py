"""``rigidring vehicle cleat|drawbar|cornering|multipass|view``: full-vehicle studies of the
MuJoCo tractor on rigid-ring tires.

Only argparse is imported here; MuJoCo, Numba and the studies are imported inside the handlers.
"""

from __future__ import annotations

import argparse

_SOILS = ("clayey_loam", "lete_sand")


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"expected a value > 0, got {text!r}")
    return v


def _nonneg(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a value >= 0, got {text!r}")
    return v


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, e.g. 0.05,0.1,0.2, got {text!r}") from None


def _common(p: argparse.ArgumentParser, speed_default: float | None) -> None:
    p.add_argument("--pressure-kPa", type=_positive, default=193.0, metavar="KPA",
                   help="inflation pressure of all tires, kPa (default 193; the HLFS table "
                        "covers 103-275)")
    p.add_argument("--ballast-kg", type=_nonneg, default=0.0, metavar="KG",
                   help="extra mass at the chassis centre of mass, kg (default 0)")
    p.add_argument("--front-ballast-kg", type=_nonneg, default=0.0, metavar="KG",
                   help="front weights 0.6 m ahead of the front axle, kg (default 0)")
    p.add_argument("--drive", choices=("4WD", "2WD"), default="4WD",
                   help="driven wheels (default 4WD; 2WD drives the rear wheels)")
    if speed_default is not None:
        p.add_argument("--speed-m-per-s", type=_positive, default=speed_default, metavar="M/S",
                       help=f"wheel circumferential speed, m/s (default {speed_default:g})")
    p.add_argument("--out", default="vehicle_out", metavar="DIR",
                   help="directory for the CSV and PNG files (default ./vehicle_out)")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary on stdout (SI, units in the keys)")


def _soil(p: argparse.ArgumentParser) -> None:
    p.add_argument("--soil", choices=_SOILS, default="clayey_loam",
                   help="soil of vehicle.terrain.SOILS (default clayey_loam)")


def register(sub) -> None:
    veh = sub.add_parser(
        "vehicle", help="MuJoCo tractor on rigid-ring tires: cleat, drawbar, cornering, "
                        "multipass studies",
        description="Full-vehicle studies of a compact 4WD tractor (HLFS 220/70B16 front "
                    "tires, scaled rear tires) simulated in MuJoCo with the rigid-ring contact "
                    "forces computed in compiled code. Each study writes CSV + PNG into --out "
                    "and, with --json, prints a summary.")
    vsub = veh.add_subparsers(dest="vehicle_command", metavar="STUDY")
    vsub.required = True

    c = vsub.add_parser("cleat", help="drive over a cleat: spindle forces, seat acceleration",
                        description="Rigid road with one rectangular cleat across it; the "
                        "tractor rolls over it at constant wheel speed. Writes cleat.csv "
                        "(time series) and cleat.png.")
    _common(c, 1.0)
    c.add_argument("--cleat-height-mm", type=_positive, default=30.0, metavar="MM",
                   help="cleat height, mm (default 30)")
    c.add_argument("--cleat-length-mm", type=_positive, default=50.0, metavar="MM",
                   help="cleat length along the road, mm (default 50)")
    c.add_argument("--duration-s", type=_positive, default=5.0, metavar="S",
                   help="simulated time after settling, s (default 5)")
    c.set_defaults(handler=_cleat)

    d = vsub.add_parser("drawbar", help="drawbar pull and tractive efficiency versus slip",
                        description="Wheels servoed to a circumferential speed, drawbar force "
                        "controlled to hold the speed of each target slip, on soft soil. "
                        "Writes drawbar.csv and drawbar.png; --json prints slip, "
                        "drawbar_pull_N, tractive_efficiency (lists) and power_balance_error "
                        "(fraction).")
    _common(d, 1.5)
    _soil(d)
    d.add_argument("--slips", type=_floats, default=[0.05, 0.1, 0.2, 0.3, 0.5],
                   metavar="LIST", help="target slips, comma separated, each in (0, 1) "
                                        "(default 0.05,0.1,0.2,0.3,0.5)")
    d.set_defaults(handler=_drawbar)

    k = vsub.add_parser("cornering", help="steady-state circle: steer and slip angles",
                        description="Constant-radius circle on rigid ground (ISO 4138): steer "
                        "angle and slip angles versus lateral acceleration, with the "
                        "single-track prediction. Writes cornering.csv and cornering.png; "
                        "--json prints lateral_acceleration_m_s2, steer_angle_deg, "
                        "understeer_gradient_deg_per_g.")
    _common(k, None)
    k.add_argument("--radius-m", type=_positive, default=20.0, metavar="M",
                   help="circle radius, m (default 20)")
    k.add_argument("--lateral-accelerations", type=_floats, default=[0.5, 1.0, 1.5, 2.0],
                   metavar="LIST", help="target lateral accelerations, m/s^2, comma separated "
                                        "(default 0.5,1,1.5,2)")
    k.set_defaults(handler=_cornering)

    m = vsub.add_parser("multipass", help="rut depth and rolling resistance over passes",
                        description="Repeated passes in the same ruts on soft soil. Writes "
                        "multipass.csv and multipass.png.")
    _common(m, 1.5)
    _soil(m)
    m.add_argument("--passes", type=int, default=3, metavar="N",
                   help="number of passes (default 3)")
    m.add_argument("--no-memory", action="store_true",
                   help="soil forgets the ruts between passes (default: memory on)")
    m.set_defaults(handler=_multipass)

    v = vsub.add_parser("view", help="interactive viewer or offscreen image sequence",
                        description="Drive the tractor with the compiled tire forces and either "
                        "open the MuJoCo viewer (--interactive, needs a display) or render an "
                        "image sequence offscreen (needs a GL context: MUJOCO_GL=egl or osmesa).")
    _common(v, 1.5)
    v.add_argument("--terrain", choices=("flat", "cleats") + _SOILS, default="flat",
                   help="terrain (default flat)")
    v.add_argument("--duration-s", type=_positive, default=5.0, metavar="S",
                   help="simulated time, s (default 5)")
    v.add_argument("--fps", type=_positive, default=25.0, metavar="HZ",
                   help="frames per second of the image sequence (default 25)")
    v.add_argument("--interactive", action="store_true", help="open the MuJoCo viewer")
    v.set_defaults(handler=_view)


def _params(args):
    from vehicle.build import TractorParams

    return TractorParams(pressure_Pa=args.pressure_kPa * 1e3, ballast_kg=args.ballast_kg,
                         front_ballast_kg=args.front_ballast_kg, drive=args.drive)


def _finish(args, name: str, result: dict, summary_keys) -> int:
    from pathlib import Path

    from rigidring.cli import print_json
    from vehicle.studies._common import write_json

    out = Path(args.out)
    summary = {k: result[k] for k in summary_keys if k in result}
    write_json(out / f"{name}.json", summary)
    if args.json:
        print_json(summary)
    else:
        print(f"{name}: wrote {out / (name + '.csv')}, {out / (name + '.png')}, "
              f"{out / (name + '.json')}")
    return 0


def _cleat(args) -> int:
    from vehicle.studies.cleat import cleat_study

    r = cleat_study(_params(args), speed_m_per_s=args.speed_m_per_s,
                    cleat_height_m=args.cleat_height_mm / 1e3,
                    cleat_length_m=args.cleat_length_mm / 1e3, duration_s=args.duration_s,
                    out_dir=args.out)
    keys = [k for k in r if not isinstance(r[k], list)]
    return _finish(args, "cleat", r, keys)


def _drawbar(args) -> int:
    from vehicle.studies.drawbar import drawbar_study

    r = drawbar_study(_params(args), soil=args.soil, slips=args.slips,
                      wheel_speed_m_per_s=args.speed_m_per_s, out_dir=args.out)
    return _finish(args, "drawbar", r, list(r))


def _cornering(args) -> int:
    from vehicle.studies.cornering import cornering_study

    r = cornering_study(_params(args), radius_m=args.radius_m,
                        lateral_accelerations_m_s2=args.lateral_accelerations, out_dir=args.out)
    return _finish(args, "cornering", r, list(r))


def _multipass(args) -> int:
    from vehicle.studies.multipass import multipass_study

    if args.passes < 1:
        raise ValueError(f"--passes: expected >= 1, got {args.passes}")
    r = multipass_study(_params(args), soil=args.soil, passes=args.passes,
                        memory=not args.no_memory, speed_m_per_s=args.speed_m_per_s,
                        out_dir=args.out)
    return _finish(args, "multipass", r, list(r))


def _view(args) -> int:
    from vehicle.view import view

    return view(_params(args), terrain=args.terrain, speed_m_per_s=args.speed_m_per_s,
                duration_s=args.duration_s, fps=args.fps, interactive=args.interactive,
                out_dir=args.out)

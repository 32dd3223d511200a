"""``rigidring modes`` and ``rigidring simulate``: the rigid-ring model from the command line.

Only argparse is imported at start-up; numpy, numba and python-control load inside the handlers.
"""

from __future__ import annotations

import argparse


class CliInputError(ValueError):
    """Bad command-line input (reported with exit code 2)."""


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--load-N", type=float, default=6000.0, metavar="N",
                   help="vertical load in N (default 6000; HLFS grid 3000, 6000, 9000)")
    p.add_argument("--pressure-kPa", type=float, default=193.0, metavar="KPA",
                   help="inflation pressure in kPa (default 193; HLFS grid 103, 193, 275)")
    p.add_argument("--params", metavar="FILE.json", default=None,
                   help="flat JSON object of rigid-ring parameters {symbol: SI value} (m_b kg, "
                   "k_bz N/m, c_bz N s/m, k_btheta N m/rad, ...; the field names of "
                   "rigidring.params.InPlaneParams and OutOfPlaneParams). Default: the HLFS "
                   "reference tables at --load-N, --pressure-kPa")
    p.add_argument("--ground", choices=("soil", "rigid"), default="soil",
                   help="'soil' (default) keeps the soil springs k_soil and k_l_soil in series "
                   "with the tire; 'rigid' drops them")
    p.add_argument("--outside", choices=("error", "clamp", "extrapolate"), default="error",
                   help="policy for a load/pressure outside the reference grid (default "
                   "'error')")
    p.add_argument("--speed-m-per-s", type=float, default=0.0, metavar="V",
                   help="forward speed of the spindle in m/s (default 0: standing tire)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def register(sub) -> None:
    m = sub.add_parser(
        "modes", help="natural frequencies and damping ratios of the linearised rigid ring",
        description="Linearise the rigid-ring tire about steady rolling (or standing) on a flat "
        "road at the given load and print its modes: undamped natural frequency (Hz), damping "
        "ratio (-), time constant (s) and the dominant coordinate. The rim is fixed unless "
        "--rim frees some of its DOFs.")
    _common(m)
    m.add_argument("--rim", default="fixed", metavar="SPEC",
                   help="rim DOFs left free: 'fixed' (default), 'free', or a comma list of "
                   "x,z,theta,y")
    m.add_argument("--lifted", action="store_true",
                   help="tire free of the ground (MF-Swift's FREQ_* definition: rim fixed, "
                   "belt on its sidewall springs only)")
    m.set_defaults(handler=_modes)

    s = sub.add_parser(
        "simulate", help="simulate a cleat run or a free decay; CSV output",
        description="Simulate the rigid-ring tire with the compiled RK4 integrator (or "
        "scipy's solve_ivp) and write the states and outputs as CSV with name_unit columns "
        "(t_s, z_b_m, F_axle_z_N, ...) plus a JSON sidecar FILE.csv.json.")
    s.add_argument("case", choices=("cleat", "free-decay"),
                   help="'cleat': roll over a rectangular cleat with the rim height and speed "
                   "prescribed and the spin free; 'free-decay': release one belt coordinate "
                   "from an offset with the rim fixed")
    _common(s)
    s.add_argument("--cleat-height-mm", type=float, default=20.0, metavar="MM",
                   help="cleat height in mm (default 20)")
    s.add_argument("--cleat-length-mm", type=float, default=20.0, metavar="MM",
                   help="cleat length along the road in mm (default 20)")
    s.add_argument("--cleat-at-m", type=float, default=1.0, metavar="M",
                   help="cleat position ahead of the start in m (default 1.0)")
    s.add_argument("--no-envelop", action="store_true",
                   help="follow the raw profile instead of the enveloped effective road")
    s.add_argument("--state", default="z_b_m", metavar="NAME",
                   help="free decay: the belt state to offset (default z_b_m; e.g. "
                   "theta_b_rad, y_b_m, gamma_b_rad, x_b_m)")
    s.add_argument("--offset", type=float, default=1e-3, metavar="SI",
                   help="free decay: initial offset in the state's SI unit (default 1e-3)")
    s.add_argument("--lifted", action="store_true",
                   help="free decay with the tire lifted off the ground")
    s.add_argument("--t-end-s", type=float, default=None, metavar="S",
                   help="simulated time in s (default: cleat 2 m past the cleat at the given "
                   "speed; free decay 0.5 s)")
    s.add_argument("--dt-s", type=float, default=1e-4, metavar="S",
                   help="fixed step and output interval in s (default 1e-4)")
    s.add_argument("--stride", type=int, default=1, metavar="N",
                   help="write every N-th step (default 1)")
    s.add_argument("--method", choices=("rk4", "verlet", "solve_ivp"), default="rk4",
                   help="compiled fixed-step RK4 (default, accurate), 'verlet' (compiled "
                   "real-time scheme: one evaluation per step, second order) or scipy "
                   "solve_ivp DOP853 (reference)")
    s.add_argument("--out", metavar="FILE.csv", default=None,
                   help="CSV output file (default: no file, summary only)")
    s.set_defaults(handler=_simulate)


def _load_params(args):
    import json
    import math
    from pathlib import Path

    from rigidring.model import params_from_symbols

    if not (math.isfinite(args.load_N) and args.load_N > 0):
        raise CliInputError(f"--load-N: must be > 0 (N), got {args.load_N}")
    if not (math.isfinite(args.pressure_kPa) and args.pressure_kPa > 0):
        raise CliInputError(f"--pressure-kPa: must be > 0 (kPa), got {args.pressure_kPa}")
    if args.params:
        path = Path(args.params)
        try:
            values = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise CliInputError(f"{path}: not valid JSON ({exc})") from None
        if not isinstance(values, dict):
            raise CliInputError(f"{path}: expected a JSON object {{symbol: SI value}}")
        if args.ground == "rigid":
            values = {**values, "k_soil": None, "k_l_soil": None}
        return params_from_symbols(values), f"{path}"
    from rigidring import reference

    tire = reference.hlfs() if hasattr(reference, "hlfs") else None
    if tire is not None and hasattr(tire, "params"):
        p = tire.params(args.load_N, args.pressure_kPa * 1e3, outside=args.outside,
                        ground=args.ground)
        return p, "rigidring.reference.hlfs()"
    raise CliInputError("--params FILE.json is required (no reference tire available)")


def _rim(spec: str):
    if spec in ("fixed", "free"):
        return spec
    return tuple(s.strip() for s in spec.split(",") if s.strip())


def _modes(args) -> int:
    from rigidring import linear
    from rigidring.cli import print_json
    from rigidring.model import RigidRingModel

    params, source = _load_params(args)
    model = RigidRingModel(params, rim=_rim(args.rim))
    x0, u0 = model.steady_state(args.load_N, speed_m_per_s=args.speed_m_per_s)
    if args.lifted:
        lift = 0.5 * params.in_plane.R
        for k in ("z_a_m", "z_b_m"):
            x0[model.states.index(k)] += lift
    sys = linear.linearize(model, x0, u0)
    modes = linear.modes(sys, model)
    result = {"source": source, "load_N": args.load_N, "pressure_Pa": args.pressure_kPa * 1e3,
              "speed_m_per_s": args.speed_m_per_s, "ground": args.ground,
              "rim_free": list(model.rim), "lifted": bool(args.lifted),
              "relaxation_length_m": model.relaxation_length_m,
              "modes": [md.as_dict() for md in modes]}
    if args.json:
        print_json(result)
        return 0
    print(f"rigid-ring modes ({source}; {args.load_N:g} N, {args.pressure_kPa:g} kPa, "
          f"{args.speed_m_per_s:g} m/s, {args.ground}, rim free: {list(model.rim) or 'none'}"
          f"{', lifted' if args.lifted else ''})")
    print(f"{'mode':44s} {'f_n (Hz)':>10s} {'zeta (-)':>9s} {'tau (s)':>10s}")
    for md in modes:
        print(f"{md.name:44s} {md.frequency_Hz:10.3f} {md.damping_ratio:9.4f} "
              f"{md.time_constant_s:10.4g}")
    return 0


def _simulate(args) -> int:
    import time

    import numpy as np

    from rigidring import linear, road
    from rigidring._integrate import P_G
    from rigidring.cli import print_json
    from rigidring.model import RigidRingModel

    if not (args.dt_s > 0 and args.stride >= 1):
        raise CliInputError("--dt-s must be > 0 (s) and --stride >= 1")
    params, source = _load_params(args)
    V = args.speed_m_per_s
    summary = {"case": args.case, "source": source, "load_N": args.load_N,
               "pressure_Pa": args.pressure_kPa * 1e3, "speed_m_per_s": V,
               "ground": args.ground, "method": args.method, "dt_s": args.dt_s}
    if args.case == "cleat":
        if V <= 0:
            V = 2.0
            summary["speed_m_per_s"] = V
        if args.cleat_height_mm <= 0 or args.cleat_length_mm <= 0:
            raise CliInputError("--cleat-height-mm and --cleat-length-mm must be > 0 (mm)")
        t_end = args.t_end_s or (args.cleat_at_m + 2.0) / V
        profile = road.cleat(args.cleat_at_m, args.cleat_length_mm * 1e-3,
                             args.cleat_height_mm * 1e-3, x_end_m=args.cleat_at_m + 4.0 + V * t_end)
        model = RigidRingModel(params, rim=("theta",), road=profile,
                               envelop=not args.no_envelop)
        x0, u0 = model.steady_state(args.load_N, speed_m_per_s=V)
    else:
        model = RigidRingModel(params, rim="fixed")
        if args.state not in model.states:
            raise CliInputError(f"--state: {args.state!r} is not a state; expected one of "
                                f"{model.states}")
        x0, u0 = model.steady_state(args.load_N, speed_m_per_s=V)
        if args.lifted:
            for k in ("z_a_m", "z_b_m"):
                x0[model.states.index(k)] += 0.5 * params.in_plane.R
            u0 = model.input_vector()
        t_end = args.t_end_s or 0.5
    if not t_end > 0:
        raise CliInputError("--t-end-s must be > 0 (s)")
    if args.case == "free-decay":
        # offset about the static equilibrium (steady state, or the belt's sag when lifted)
        x_eq = x0.copy()
        if args.lifted:
            x_eq[model.states.index("z_b_m")] -= (params.in_plane.m_b * model.p[P_G]
                                                  / params.in_plane.k_bz)
            x0 = x_eq.copy()
        x0[model.states.index(args.state)] += args.offset
    wall = time.perf_counter()
    sim = model.simulate(t_end, x0, u0, dt_s=args.dt_s, stride=args.stride, method=args.method)
    wall = time.perf_counter() - wall
    summary.update({"t_end_s": float(sim.t_s[-1]), "n_samples": int(sim.t_s.size),
                    "wall_time_s": wall, "realtime_factor": float(sim.t_s[-1] / wall)})
    if args.case == "cleat":
        for name in ("F_axle_z_N", "F_axle_x_N", "F_z_N"):
            summary[f"{name[:-2]}_min_N"] = float(np.min(sim[name]))
            summary[f"{name[:-2]}_max_N"] = float(np.max(sim[name]))
    else:
        i = model.states.index(args.state)
        try:
            f, z = linear.decay_estimate(sim.t_s, sim[args.state] - x_eq[i])
            summary.update({"state": args.state, "identified_frequency_Hz": f,
                            "identified_damping_ratio": z})
        except (ValueError, RuntimeError) as exc:
            summary["identification_error"] = str(exc)
    if args.out:
        sim.meta.update({k: v for k, v in summary.items()})
        sim.meta["params"] = {**params.in_plane.as_dict(), **params.out_of_plane.as_dict()}
        summary["csv"] = str(sim.to_csv(args.out))
    if args.json:
        print_json(summary)
    else:
        for k, v in summary.items():
            print(f"{k}: {v}")
    return 0

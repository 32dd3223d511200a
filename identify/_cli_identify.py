"""``rigidring identify KIND RECORD``: run one identification procedure on a test record.

Only argparse and the standard library are imported here; the estimators are imported inside
the handler so that ``rigidring --help`` stays instant.
"""

from __future__ import annotations

import argparse

# kind -> (record kind accepted, required columns, help)
KINDS = {
    "free-decay": ("free_decay", "t + one response column (any unit; --column picks one)",
                   "free decay: log decrement, damped-sine fit, two-peak"),
    "vertical-stiffness": ("vertical_stiffness", "deflection (m), force (N)",
                           "k_tot from a ramp (Eq. 6-1)"),
    "drum-cleat": ("drum_cleat", "t, force (N); rig drum_speed_rad_per_s [drum_radius_m, "
                   "wheel_radius_m]", "first vertical mode (Sec. 3.3.1)"),
    "rotational-step-release": ("rotational_step_release", "t, moment (N m), theta (rad)",
                                "k_btheta, c_btheta (Eq. 6-8..6-15); needs --inertia-kg-m2"),
    "translational-step-release": ("translational_step_release", "t, force (N), y (m)",
                                   "k_by, c_by (Eq. 6-20..6-27); needs --mass-kg"),
    "camber-step-release": ("camber_step_release", "t, moment (N m), gamma (rad)",
                            "k_bgamma, c_bgamma (Eq. 6-28..6-35); needs --inertia-kg-m2"),
    "lateral-rigid": ("lateral_step_release", "t, force (N), y (m)",
                      "k_l, c_l on rigid ground (Eq. 6-36..6-43); needs --mass-kg"),
    "lateral-soil": ("lateral_step_release_soil", "t, force (N), y (m); k_l via --k-l-N-per-m "
                     "or rig k_l_N_per_m", "k_l_tot_soil, k_l_soil, c_l_soil (Eq. 6-44..6-51)"),
    "soil-vertical": ("soil_vertical_stiffness", "sinkage (m), force (N)", "k_soil (Eq. 6-16)"),
    "slip-sweep": ("slip_sweep", "t, v (m/s), omega (rad/s), fx (N); rig radius_m "
                   "[contact_half_length_m, tread_speed_m_per_s]", "k_k (Eq. 3-5, 3-6, 6-18)"),
    "cornering-sweep": ("cornering_sweep", "one row per slip angle: alpha (rad), fy (N) [, mz "
                        "(N m)]", "k_f, k_M (Eq. 6-52, 6-53)"),
    "rolling-resistance": ("rolling_resistance", "t, fx (N), fz (N)", "rrc (Eq. 6-55)"),
    "rolling-resistance-multipass": ("rolling_resistance_multipass", "t, fx (N), fz (N), pass "
                                     "(1: pass number 1, 2, ..., one block of rows per pass)",
                                     "rrc of each pass over the same soil (Table 6-18)"),
    "pressure-sinkage": ("pressure_sinkage", "z (m), p (Pa) [, b (m) per row]; or rig "
                         "plate_size_m", "Bekker k_c, k_phi, n (Eq. 4-1)"),
    "shear-box": ("shear_box", "sigma (Pa), j (m), tau (Pa), rows grouped by sigma",
                  "Mohr-Coulomb c, phi and Janosi K (Eq. 4-3, 4-4)"),
}


def register(sub) -> None:
    kinds = "\n".join(f"  {k:28s} {v[2]}; columns: {v[1]}" for k, v in KINDS.items())
    p = sub.add_parser(
        "identify",
        help="identify rigid-ring / soil parameters from one test record",
        description=(
            "Run one identification procedure on a test record (CSV with a header of "
            "name_unit columns, time first, plus a JSON sidecar; see rigidring.records). "
            "free-decay also accepts a bare CSV without sidecar, header 't_s,y' with y in any "
            "unit. Results are SI. With --json the output is one JSON object: for free-decay, "
            "top-level f_d_hz, f_n_hz, zeta, delta (damped-sine least squares, recommended) "
            "each with a '<key>_std' standard error, and the other estimates under "
            "'log_decrement' and 'two_peak'; for the other kinds, 'values' maps each symbol "
            "to {value, std, unit}."
        ),
        epilog="kinds:\n" + kinds,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("kind", choices=sorted(KINDS), metavar="KIND", help="test kind (see below)")
    p.add_argument("record", metavar="RECORD", help="record CSV path (sidecar: same stem .json)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--mass-kg", type=float, default=None,
                   help="oscillating mass (kg) for damping constants; default: rig mass_kg")
    g.add_argument("--inertia-kg-m2", type=float, default=None,
                   help="oscillating inertia (kg m^2) for rotational damping; default: rig "
                        "inertia_kg_m2")
    p.add_argument("--column", default=None,
                   help="free-decay: response column base name (default: the only non-time "
                        "column)")
    p.add_argument("--drift", action="store_true",
                   help="free-decay: also fit a linear drift of the equilibrium")
    p.add_argument("--baseline", type=float, default=0.0,
                   help="free-decay: equilibrium (unit of y) from which the two-peak method "
                        "reads its amplitudes; default 0, as the reference study")
    p.add_argument("--drum-speed-rad-per-s", type=float, default=None,
                   help="drum-cleat: drum speed (rad/s); default: rig drum_speed_rad_per_s")
    p.add_argument("--k-l-N-per-m", type=float, default=None, dest="k_l",
                   help="lateral-soil: lateral stiffness on rigid ground (N/m); default: rig "
                        "k_l_N_per_m")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", default=None, metavar="PATH",
                   help="also write the JSON result to PATH (only on success)")
    p.set_defaults(handler=run)


def _col(rec, name, path):
    if name not in rec.columns:
        raise ValueError(f"{path}: record has no column {name!r} (columns: "
                         f"{', '.join(rec.column_names())}); expected {name}_<unit>")
    return rec.columns[name]


def _identify(args):
    from rigidring.records import read_record

    from identify import procedures as P
    from identify.signals import free_decay

    kind = args.kind
    path = args.record
    if kind == "free-decay":
        rec = read_record(path, require_sidecar=False, allow_unitless=True)
        _check_kind(rec, kind, path)
        t = rec.t
        others = [k for k in rec.columns if k != "t"]
        if args.column is not None:
            name = args.column
            _col(rec, name, path)
        elif len(others) == 1:
            name = others[0]
        else:
            raise ValueError(f"{path}: {len(others)} response columns {others}; choose one "
                             "with --column")
        m = args.mass_kg if args.mass_kg is not None else args.inertia_kg_m2
        summ = free_decay(t, rec.columns[name], drift=args.drift, baseline=args.baseline)
        out = summ.as_dict(m)
        out.update({"kind": kind, "record": str(path), "column": name,
                    "column_unit": rec.units.get(name) or None})
        return out
    rec = read_record(path)
    _check_kind(rec, kind, path)
    if kind == "lateral-soil" and rec.kind == "lateral_step_release":
        rkind = "lateral_step_release_soil"
    else:
        rkind = KINDS[kind][0]
    r = P.from_record(rec, rkind, mass_kg=args.mass_kg, inertia_kg_m2=args.inertia_kg_m2,
                      k_l_N_per_m=args.k_l, drum_speed_rad_per_s=args.drum_speed_rad_per_s,
                      where=str(path))
    out = r.as_dict()
    out.update({"kind": kind, "record": str(path), "condition": rec.condition})
    return out


def _check_kind(rec, kind, path):
    expected = KINDS[kind][0]
    accepted = {expected, kind.replace("-", "_"), "unknown"}
    if kind == "lateral-soil":
        accepted.add("lateral_step_release")
    if rec.kind not in accepted:
        raise ValueError(f"{path}: the sidecar says kind {rec.kind!r}, but {kind!r} expects "
                         f"{expected!r}")


def _write_atomic(path, text):
    import os
    import tempfile
    from pathlib import Path

    target = Path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent if str(target.parent) else ".",
                               prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _human(out) -> str:
    lines = [f"{out['kind']}: {out['record']}"]
    if "values" in out:
        for k, v in out["values"].items():
            std = f" +/- {v['std']:.4g}" if v["std"] is not None else ""
            val = "n/a" if v["value"] is None else f"{v['value']:.6g}"
            lines.append(f"  {k} = {val}{std} {v['unit'] or ''}")
        for n in out.get("notes", []):
            lines.append(f"  note: {n}")
    else:
        for k in ("f_d_hz", "f_n_hz", "zeta", "delta"):
            lines.append(f"  {k} = {out[k]:.6g} +/- {out[k + '_std']:.2g}")
        tp = out["two_peak"]
        if "error" in tp:
            lines.append(f"  two-peak: {tp['error']}")
        else:
            lines.append(f"  two-peak: f_d_hz = {tp['f_d_hz']:.6g}, zeta = {tp['zeta']:.4g}, "
                         f"delta = {tp['delta']:.4g}")
    return "\n".join(lines)


def run(args) -> int:
    import json

    from rigidring.cli import print_json

    from identify.procedures import _jsonable

    out = _jsonable(_identify(args))
    if args.out:
        _write_atomic(args.out, json.dumps(out, indent=2, allow_nan=False) + "\n")
    if args.json:
        print_json(out)
    else:
        print(_human(out))
    return 0

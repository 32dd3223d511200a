"""``rigidring audit-tables`` and ``rigidring derive``: the table audit and the derivation chain.

Only argparse and the standard library are imported here; the audit and derivation modules are
imported inside the handlers so that ``rigidring --help`` stays instant.
"""

from __future__ import annotations

import argparse


def register(sub) -> None:
    a = sub.add_parser(
        "audit-tables", help="recompute and physically check printed rigid-ring tables",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Recompute every derived value of a set of printed rigid-ring parameter tables from "
            "its printed inputs through the reference study's relations (Eq. 6-1 to 6-55), and "
            "check series/parallel feasibility, k/omega^2 against the stated mass or inertia, "
            "units, copy errors, detail vs summary tables, the output interval implied by the "
            "periods, material cards and trends with pressure.\n\n"
            "Tolerance: half a unit of the last printed digit of each input, propagated "
            "(worst-case first order), plus one unit of the result's last digit; rounding is "
            "never a finding.\n\n"
            "Finding kinds: arithmetic_mismatch, unit_inconsistency, physically_infeasible, "
            "mass_inertia_inconsistency, copy_error, sampling_resolution, "
            "material_admissibility, cross_table_mismatch, implausible_trend.\n"
            "Exit code 0 with or without findings; 2 on a malformed file."))
    a.add_argument("--tables", metavar="PATH", default=None,
                   help="long-form table CSV (columns table, quantity, symbol, load_N, "
                   "pressure_kPa, value, unit_as_printed, note; load in N, empty = all loads; "
                   "pressure in kPa; values in the printed unit). Default: the reference "
                   "study's Tables 6-1 to 6-21 shipped in the package")
    a.add_argument("--materials", metavar="PATH", default=None,
                   help="tire material cards CSV (Tables 3-1 to 3-4 layout: density_kg_m3, "
                   "C10_MPa, C01_MPa, poisson, layer E/G in MPa, ...). Default: the shipped "
                   "cards when --tables is not given, else none")
    a.add_argument("--soil-cards", metavar="PATH", default=None,
                   help="SPH soil cards CSV (Table 4-1: tangent_modulus_Et_MPa, "
                   "bulk_modulus_C1_MPa, shear_modulus_G_MPa, yield_stress_MPa, "
                   "density_kg_m3). Default: the shipped cards when --tables is not given")
    a.add_argument("--no-cards", action="store_true",
                   help="skip the material and soil cards")
    a.add_argument("--masses", metavar="FILE.json", default=None,
                   help="stated masses and inertias, keys name_unit (m_b_kg, m_a_kg, "
                   "m_wheel_kg, m_translational_kg, I_by_kg_m2, I_bx_kg_m2). Default: the "
                   "study's (37.2, 30, 67.2, 67.2 kg; 5.586, 5.586 kg m^2)")
    a.add_argument("--json", action="store_true",
                   help='print {"checked", "values_read", "tolerance", "findings": [...]} as JSON')
    a.set_defaults(handler=_audit)

    d = sub.add_parser(
        "derive", help="derive the in-plane and out-of-plane tables from identification outputs",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Derive the complete in-plane and out-of-plane rigid-ring tables of a load x "
            "pressure grid through the reference study's relations (identify.derive).\n\n"
            "--inputs FILE.json: identification outputs, every key name_unit, e.g.\n"
            '  {"masses": {"m_b_kg": 37.2, "m_a_kg": 30, "m_wheel_kg": 67.2,\n'
            '              "m_translational_kg": 67.2, "I_by_kg_m2": 5.586, "I_bx_kg_m2": 5.586},\n'
            '   "common": {"zeta_vertical_1": 0.05, "F_l_N": 1500},\n'
            '   "conditions": [{"load_N": 3000, "pressure_kPa": 103, "k_tot_kN_per_m": 525.9,\n'
            '                   "f_Hz": 45.3, "delta_by_1": 0.332, "tau_d_by_s": 0.04, ...}]}\n'
            "--records DIR: test records (CSV + JSON sidecar, rigidring.records) of kinds "
            "vertical_stiffness, drum_cleat, rotational_step_release, "
            "translational_step_release, camber_step_release, lateral_step_release, "
            "lateral_step_release_soil, soil_vertical_stiffness, slip_sweep, cornering_sweep, "
            "rolling_resistance; each is identified by identify.procedures first.\n\n"
            "Every mass or inertia is an explicit input: in the inputs file, --masses, or "
            "--study-masses. Nothing is written on failure."))
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument("--inputs", metavar="FILE.json", help="identification outputs (JSON)")
    src.add_argument("--records", metavar="DIR", help="directory of test records")
    d.add_argument("--out", required=True, metavar="TABLE.csv",
                   help="output table; see --format")
    d.add_argument("--format", choices=("wide", "study"), default="wide",
                   help="'wide' (default): one row per condition, load_N, pressure_Pa and "
                   "<symbol>_<SI unit> columns (rigidring.tables.ParameterTable CSV); 'study': "
                   "long form in the layout of Tables 6-1 to 6-21, readable by audit-tables")
    d.add_argument("--significant", type=int, default=4, metavar="N",
                   help="significant digits of --format study (default 4)")
    d.add_argument("--variant", choices=("printed", "consistent"), default="printed",
                   help="'printed' (default): the study's relations as printed (c_vr with "
                   "m_b + m_a, c_c = 2 m omega_n with the study's masses, series lateral soil "
                   "spring, signed); 'consistent': stiffness-proportional vertical damping, "
                   "c_c = 2 k / omega_n, parallel soil spring when k_l_tot_soil > k_l")
    d.add_argument("--rotational-stiffness", choices=("static", "dynamic"), default="static",
                   help="k_btheta, k_bgamma from moment/angle (static, default) or from "
                   "I omega_n^2 (dynamic)")
    d.add_argument("--masses", metavar="FILE.json", default=None,
                   help="masses and inertias JSON (keys m_b_kg, m_a_kg, m_wheel_kg, "
                   "m_translational_kg, I_by_kg_m2, I_bx_kg_m2); override the inputs file's")
    d.add_argument("--study-masses", action="store_true",
                   help="use the study's stated masses (37.2, 30, 67.2, 67.2 kg; 5.586, "
                   "5.586 kg m^2) where no other is given")
    d.add_argument("--zeta-vertical", type=float, default=None, metavar="ZETA",
                   help="damping ratio of the first vertical mode for c_bz, c_vr (1); the "
                   "study assumed 0.05. Required unless the inputs give zeta_vertical_1")
    d.add_argument("--json", action="store_true",
                   help='print {"out", "format", "variant", "conditions", "notes"} as JSON')
    d.set_defaults(handler=_derive)


def _read_masses(path) -> dict:
    import json

    from rigidring.errors import DataFileError

    from identify.derive import MASSES, _si_entry

    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except json.JSONDecodeError as exc:
        raise DataFileError(path, f"not valid JSON: {exc}") from None
    if not isinstance(doc, dict):
        raise DataFileError(path, "expected an object {name_unit: value}")
    doc = doc.get("masses", doc)
    try:
        return dict(_si_entry(k, v, "masses", MASSES) for k, v in doc.items())
    except ValueError as exc:
        raise DataFileError(path, str(exc)) from None


def _audit(args) -> int:
    from rigidring.cli import print_json

    from identify.audit import audit_tables

    cards = False if args.no_cards else None
    masses = _read_masses(args.masses) if args.masses else None
    report = audit_tables(args.tables, materials=cards if cards is False else args.materials,
                          soil_cards=cards if cards is False else args.soil_cards,
                          masses=masses)
    if args.json:
        print_json(report.to_dict())
        return 0
    print(f"checked {report.checked} relations on {report.values_read} printed values: "
          f"{len(report.findings)} findings")
    for f in report.findings:
        conds = ", ".join(dict.fromkeys(
            (f"{c['load_N']:g} N/" if c["load_N"] is not None else "") + f"{c['pressure_kPa']:g} kPa"
            for c in f.conditions))
        print(f"- [{f.kind}] Table {', '.join(f.tables)} {', '.join(f.symbols)}"
              + (f" at {conds}" if conds else "") + f": {f.message}")
    return 0


def _write_atomic(path, write) -> None:
    import os
    import tempfile
    from pathlib import Path

    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=str(path.parent or "."))
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _derive(args) -> int:
    import csv
    import warnings
    from pathlib import Path

    from rigidring.cli import print_json

    from identify import derive as D
    from identify.audit import study_masses

    out = Path(args.out)
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: directory {out.parent} does not exist")
    masses: dict = {}
    if args.inputs:
        inputs, masses = D.read_inputs_json(args.inputs)
    if args.masses:
        masses.update(_read_masses(args.masses))
    if args.study_masses:
        masses = {**study_masses(), **masses}
    if args.records:
        inputs = D.records_to_inputs(args.records, masses)
    if args.zeta_vertical is not None:
        if not (0.0 < args.zeta_vertical < 1.0):
            raise ValueError(f"--zeta-vertical must be in (0, 1), got {args.zeta_vertical}")
        for vals in inputs.values():
            vals.setdefault("zeta_vertical", args.zeta_vertical)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", D.DerivationWarning)
            ip, oop = D.derive_tables(inputs, masses, variant=args.variant,
                                      rotational_stiffness=args.rotational_stiffness)
    except KeyError as exc:
        raise ValueError(str(exc.args[0]) if exc.args else str(exc)) from None
    if args.format == "wide":
        table = D.tables_to_parameter_table(ip, oop, name=out.stem)
        table.write_csv(out)
    else:
        if not 1 <= args.significant <= 12:
            raise ValueError(f"--significant must be 1..12, got {args.significant}")
        rows = D.to_study_rows(ip, oop, inputs, significant=args.significant)
        fields = ["table", "quantity", "symbol", "load_N", "pressure_kPa", "value",
                  "unit_as_printed", "note"]

        def write(fh):
            w = csv.DictWriter(fh, fieldnames=fields, lineterminator="\n")
            w.writeheader()
            w.writerows(rows)
        _write_atomic(out, write)
    notes = sorted({n for rows in (ip, oop) for r in rows for n in r.get("notes", [])})
    summary = {"out": str(out), "format": args.format, "variant": args.variant,
               "conditions": len(ip), "notes": notes}
    if args.json:
        print_json(summary)
    else:
        print(f"wrote {out} ({args.format}, {len(ip)} conditions, variant {args.variant})")
        for n in notes:
            print(f"note: {n}")
    return 0

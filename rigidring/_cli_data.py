"""``rigidring tir ...`` and ``rigidring tables ...``: tyre property files and parameter tables.

Only argparse is imported here; the data modules are imported inside the handlers.
"""

from __future__ import annotations

import argparse

_OUTSIDE_HELP = ("policy outside the table's load/pressure grid: 'error' (default) refuses, "
                 "'clamp' uses the nearest edge, 'extrapolate' extends the edge cell; both "
                 "warn")


def register(sub) -> None:
    tir = sub.add_parser("tir", help="write or read a .tir tyre property file (MF-Swift-style)",
                         description="Tyre property files of the rigid-ring parameters of one "
                         "operating condition. Sections and the mapping to MF-Swift keys are "
                         "documented in rigidring.tir. All values in the file are SI.")
    tsub = tir.add_subparsers(dest="tir_command", metavar="ACTION")
    tsub.required = True

    r = tsub.add_parser("read", help="print the rigid-ring parameters a .tir file implies",
                        description="Read FILE.tir and print every rigid-ring symbol it implies "
                        "with its SI value (m_b kg, I_bx/I_by kg m^2, k_bx/k_bz/k_by N/m, "
                        "k_btheta/k_bgamma N m/rad, c_bx/c_by N s/m, c_btheta/c_bgamma "
                        "N m s/rad, ...).")
    r.add_argument("file", metavar="FILE.tir", help="the tyre property file")
    r.add_argument("--json", action="store_true",
                   help="print a flat JSON object {symbol: SI value} instead of a table")
    r.set_defaults(handler=_tir_read)

    w = tsub.add_parser("write", help="write a .tir file for one load and pressure",
                        description="Write the rigid-ring parameters at one operating condition "
                        "as a .tir file. Default source: the HLFS reference tables "
                        "(rigidring.reference.hlfs). With --table, the table's symbols replace "
                        "the reference: the table gives the stiffness, damping and tread values "
                        "(as dataclass field names or the study's symbols), the reference its "
                        "masses, inertias and radius.")
    w.add_argument("--load-N", type=float, required=True, metavar="N",
                   help="vertical load in N (the HLFS grid: 3000, 6000, 9000)")
    w.add_argument("--pressure-kPa", type=float, required=True, metavar="KPA",
                   help="inflation pressure in kPa (the HLFS grid: 103, 193, 275)")
    w.add_argument("--table", metavar="FILE.csv", default=None, action="append",
                   help="a parameter table in wide CSV form (load_N, pressure_Pa, "
                   "<symbol>_<unit>...; see rigidring.tables); repeat for an in-plane and an "
                   "out-of-plane table; default: the HLFS reference")
    w.add_argument("--ground", choices=("soil", "rigid"), default="soil",
                   help="'soil' (default) keeps the soil springs k_soil, k_l_soil; 'rigid' "
                   "drops them")
    w.add_argument("--outside", choices=("error", "clamp", "extrapolate"), default="error",
                   help=_OUTSIDE_HELP)
    w.add_argument("--out", required=True, metavar="FILE.tir", help="output file")
    w.add_argument("--json", action="store_true",
                   help="print {path, from_table, from_reference} as JSON")
    w.set_defaults(handler=_tir_write)

    tab = sub.add_parser("tables", help="show or export the reference parameter tables",
                         description="The HLFS reference in-plane and out-of-plane tables over "
                         "3, 6, 9 kN and 103, 193, 275 kPa, values as printed by the study, in "
                         "SI.")
    tabsub = tab.add_subparsers(dest="tables_command", metavar="ACTION")
    tabsub.required = True
    s = tabsub.add_parser("show", help="list symbol, SI unit, source table and values",
                          description="List every symbol of the reference tables with its SI "
                          "unit, source table and values over the grid (rows: loads in N; "
                          "columns: pressures in kPa).")
    s.add_argument("--which", choices=("all", "in-plane", "out-of-plane"), default="all",
                   help="which table (default: all)")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(handler=_tables_show)
    e = tabsub.add_parser("export", help="write the reference tables as CSV or JSON files",
                          description="Write hlfs_in_plane.<fmt> and hlfs_out_of_plane.<fmt> "
                          "(SI units in the column names) into a folder.")
    e.add_argument("--out-dir", required=True, metavar="DIR", help="output folder (created)")
    e.add_argument("--format", choices=("csv", "json"), default="csv",
                   help="file format (default: csv)")
    e.set_defaults(handler=_tables_export)


def _tir_read(args: argparse.Namespace) -> int:
    from rigidring.cli import print_json
    from rigidring.params import SYMBOLS
    from rigidring.tir import read_tir

    values = read_tir(args.file).rigid_ring()
    if args.json:
        print_json(values)
        return 0
    for sym, v in values.items():
        unit = SYMBOLS[sym].unit if sym in SYMBOLS else ""
        print(f"{sym:<12s} {v!r:>24s}  {unit}")
    return 0


def _tir_write(args: argparse.Namespace) -> int:
    import warnings

    from rigidring.cli import print_json
    from rigidring.params import InPlaneParams, OperatingCondition, OutOfPlaneParams, \
        TireParams
    from rigidring.reference import ReferenceDataWarning, hlfs, table_symbol_to_fields
    from rigidring.tables import ParameterTable
    from rigidring.tir import write_tir

    load, pressure = args.load_N, args.pressure_kPa * 1e3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        ref = hlfs()
    from_table: list[str] = []
    if args.table is None:
        p = ref.params(load, pressure, outside=args.outside, ground=args.ground)
    else:
        values = dict(ref.constants())
        for table_path in args.table:
            table = ParameterTable.read_csv(table_path)
            for sym, v in table.at(load, pressure, outside=args.outside).items():
                for name, factor in table_symbol_to_fields(sym):
                    values[name] = v * factor
                    from_table.append(name)
        if args.ground == "rigid":
            values["k_soil"] = values["k_l_soil"] = None
        fields = list(InPlaneParams.__dataclass_fields__) + list(
            OutOfPlaneParams.__dataclass_fields__)
        missing = [f for f in ("k_bz", "k_vr", "k_by", "k_l") if f not in values]
        if missing:
            raise ValueError(f"{args.table}: the table(s) give none of {missing} (symbols are "
                             f"dataclass fields {sorted(set(fields))} or the study's symbols)")
        ip = InPlaneParams(**{k: values[k] for k in InPlaneParams.__dataclass_fields__
                              if k in values})
        op = OutOfPlaneParams(**{k: values[k] for k in OutOfPlaneParams.__dataclass_fields__
                                 if k in values})
        p = TireParams(ip, op, OperatingCondition(load, pressure))
    path = write_tir(args.out, p, name=ref.designation if args.table is None else ", ".join(args.table),
                     width_m=ref.section_width_m, rim_radius_m=ref.rim_diameter_m / 2)
    if args.json:
        fields = list(InPlaneParams.__dataclass_fields__) + list(
            OutOfPlaneParams.__dataclass_fields__)
        print_json({"path": str(path), "from_table": sorted(set(from_table)),
                    "from_reference": sorted(set(fields) - set(from_table))})
    else:
        print(path)
    return 0


def _tables_show(args: argparse.Namespace) -> int:
    import warnings

    from rigidring.cli import print_json
    from rigidring.reference import ReferenceDataWarning, hlfs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        ref = hlfs()
    tables = {"in-plane": ref.in_plane, "out-of-plane": ref.out_of_plane}
    if args.which != "all":
        tables = {args.which: tables[args.which]}
    if args.json:
        print_json({name: {"name": t.name, "loads_N": t.loads_N.tolist(),
                           "pressures_Pa": t.pressures_Pa.tolist(), "symbols": t.describe()}
                    for name, t in tables.items()}
                   | {"unit_reinterpretations": [
                       {"table": r.table, "symbol": r.symbol, "row": r.row,
                        "unit_printed": r.unit_printed, "unit_used": r.unit_used}
                       for r in ref.unit_reinterpretations]})
        return 0
    for name, t in tables.items():
        print(f"{t.name}: rows = load (N), columns = pressure (kPa), SI values")
        head = "".join(f"{p / 1e3:>14g}" for p in t.pressures_Pa)
        for d in t.describe():
            print(f"  {d['symbol']} [{d['unit']}] ({d['source']}) {d['meaning']}")
            print(f"  {'load_N':>10s}{head}")
            for load, row in zip(t.loads_N, d["values"]):
                print(f"  {load:>10g}" + "".join(f"{v:>14.6g}" for v in row))
        print()
    for r in ref.unit_reinterpretations:
        print(f"note: Table {r.table} row {r.row}: {r.symbol} printed in {r.unit_printed!r}, "
              f"read as {r.unit_used!r}")
    return 0


def _tables_export(args: argparse.Namespace) -> int:
    import warnings
    from pathlib import Path

    from rigidring.reference import ReferenceDataWarning, hlfs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        ref = hlfs()
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for stem, t in (("hlfs_in_plane", ref.in_plane), ("hlfs_out_of_plane", ref.out_of_plane)):
        path = out / f"{stem}.{args.format}"
        (t.write_csv if args.format == "csv" else t.write_json)(path)
        print(path)
    return 0

"""Rerun the calibration of the FE tire to the measured HLFS stiffnesses and print the table.

Usage::

    python examples/fe_calibration.py [--mesh coarse] [--cache-dir DIR] [--max-evaluations N]
                                      [--write]

Each evaluation runs three virtual tests on the coarse mesh (vertical ramp at 103 kPa to 6 kN,
lateral 400 N at 193 kPa and 5895 N, longitudinal 1500 N at 193 kPa and 5898 N), several
minutes on one thread; evaluations are stored in ``--cache-dir`` (default
``.fe_calibration_cache``), so a second run, or a run after an interruption, reuses them. With
a filled cache the example reproduces its last result without running a model. ``--write``
writes the result as the package's calibrated set ``fe_backend/tire/data/hlfs_calibrated.json``
(used by ``hlfs_tire(material_set="calibrated")``).
"""

from __future__ import annotations

import argparse
import sys

from fe_backend.tire.calibrate import (RigSettings, calibrate, card_change_table,
                                       write_calibrated)
from fe_backend.tire.model import calibrated_set
from rigidring.errors import DataFileError


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="coarse", help="mesh preset (default coarse)")
    ap.add_argument("--cache-dir", default=".fe_calibration_cache",
                    help="stored evaluations (default .fe_calibration_cache)")
    ap.add_argument("--max-evaluations", type=int, default=16,
                    help="model evaluations allowed (default 16)")
    ap.add_argument("--write", action="store_true",
                    help="rewrite fe_backend/tire/data/hlfs_calibrated.json")
    args = ap.parse_args(argv)
    try:  # start where the packaged calibration started, if there is one
        start = dict(calibrated_set().get("start", {}))
    except DataFileError:
        start = {}
    res = calibrate(start=start or None, settings=RigSettings(mesh=args.mesh),
                    max_evaluations=args.max_evaluations, cache_dir=args.cache_dir,
                    log=lambda m: print(m, file=sys.stderr, flush=True))
    print(f"{'quantity':8s} {'model N/mm':>11s} {'measured':>9s} {'error':>7s}")
    for s, k in res.achieved.items():
        print(f"{s:8s} {k / 1e3:11.1f} {res.targets[s]['value_N_per_m'] / 1e3:9.1f} "
              f"{100 * res.residuals[s]:+6.1f}%")
    print(f"\n{'card':24s} {'quantity':18s} {'printed':>10s} {'calibrated':>11s} change")
    for row in card_change_table(res.parameters):
        ch = "" if row["change_1"] is None else f"{100 * row['change_1']:+.0f} %"
        print(f"{row['card']:24s} {row['quantity']:18s} {row['printed']:10.4g} "
              f"{row['calibrated']:11.4g} {ch}")
    print(f"\nconverged: {res.converged} ({len(res.evaluations)} evaluations, "
          f"{sum(not e['cached'] for e in res.evaluations)} run now)")
    if args.write:
        print("written:", write_calibrated(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Campaign wall time and its split: simulation (virtual tests) vs identification and tables.

Runs the ``rigid-ring-smoke`` campaign (virtual tests simulated with the rigid-ring model) over
the 3 x 3 HLFS grid into a fresh folder, then runs it again (everything reused from the store),
and prints JSON::

    python benchmarks/campaign.py [--jobs N] [--preset NAME] [--loads-kN ...] [--pressures-kPa ...]

Fields: ``wall_s`` (first run), ``tasks_wall_s`` (time until every test is stored),
``tasks_sum_s`` (sum of the per-test compute times, as the workers measured them),
``identify_s`` (identification, derivation, tables, .tir and TYDEX files), ``report_s``
(Markdown/HTML report with plots), ``per_kind_s`` (mean compute time of each test kind),
``resume_wall_s`` (second run: nothing to compute, the report is redrawn, ``resume_report_s``).
When the FE and SPH rigs land, their presets report the same fields; the split by backend is
``per_kind_s``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=None, help="local workers (default: all cores)")
    ap.add_argument("--preset", default="rigid-ring-smoke", help="preset (default rigid-ring-smoke)")
    ap.add_argument("--loads-kN", type=float, nargs="+", default=[3.0, 6.0, 9.0])
    ap.add_argument("--pressures-kPa", type=float, nargs="+", default=[103.0, 193.0, 275.0])
    ap.add_argument("--out", default=None, help="campaign folder (default: a temporary one)")
    args = ap.parse_args(argv)

    from rigidring.campaign.runner import Campaign, run_campaign
    from rigidring.store import Store

    with tempfile.TemporaryDirectory(prefix="rigidring-bench-") as tmp:
        out = Path(args.out) if args.out else Path(tmp) / "campaign"
        c = Campaign("hlfs", "clayey_loam", args.preset, out,
                     loads_N=[x * 1e3 for x in args.loads_kN],
                     pressures_Pa=[x * 1e3 for x in args.pressures_kPa])
        t0 = time.perf_counter()
        first = run_campaign(c, jobs=args.jobs, quiet=True)
        wall = time.perf_counter() - t0
        kinds: dict = {}
        by_key = {t.key: t.kind for t in c.tasks()}
        for e in Store(out / "store").events():
            if e["event"] == "done" and e["key"] in by_key:
                kinds.setdefault(by_key[e["key"]], []).append(e["seconds"])
        t1 = time.perf_counter()
        second = run_campaign(c, jobs=args.jobs, quiet=True)
        resume = time.perf_counter() - t1
    res = {
        "benchmark": "campaign", "preset": args.preset,
        "grid": {"loads_kN": args.loads_kN, "pressures_kPa": args.pressures_kPa},
        "tasks": first.total, "ran": len(first.ran), "failed": len(first.failed),
        "jobs": args.jobs or os.cpu_count(), "wall_s": wall,
        "tasks_wall_s": first.simulate_s, "tasks_sum_s": first.simulate_cpu_s,
        "identify_s": first.identify_s, "report_s": first.report_s,
        "per_kind_s": {k: sum(v) / len(v) for k, v in sorted(kinds.items())},
        "resume_wall_s": resume, "resume_report_s": second.report_s,
        "resume_ran": len(second.ran),
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS"),
        "python": sys.version.split()[0], "machine": platform.machine(),
        "cpus": os.cpu_count(),
    }
    print(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    main()

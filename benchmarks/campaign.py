"""Campaign wall time and its split: FE, SPH, coupled and rigid-ring simulation vs identification.

Runs a campaign (default the ``rigid-ring-smoke`` preset: virtual tests simulated with the
rigid-ring model) over the HLFS grid into a fresh folder, then runs it again (everything reused
from the store), and prints JSON::

    python benchmarks/campaign.py [--jobs N] [--preset NAME] [--grid 3x3 | --loads-kN ...
                                  --pressures-kPa ...] [--soil clayey_loam] [--no-resume]

``--grid LxP`` takes the first L loads of 3, 6, 9 kN and the first P pressures of 103, 193,
275 kPa (``--grid 1x1``: 3 kN, 103 kPa; use ``--loads-kN 6 --pressures-kPa 193`` for the
reference condition).

Fields: ``wall_s`` (first run), ``tasks_wall_s`` (time until every test is stored),
``tasks_sum_s`` (sum of the per-test compute times, as the workers measured them),
``identify_s`` (identification, derivation, tables, .tir and TYDEX files), ``report_s``
(Markdown/HTML report with plots), ``per_kind_s`` (mean compute time of each test kind),
``per_kind_cpu_sum_s`` (CPU time of each kind's tasks, summed), ``resume_wall_s`` (second run: nothing to compute, the report is redrawn, ``resume_report_s``),
``backend_task_s``: the sum of the per-test compute times by back end (``fe``: simulators in
``fe_backend.rigs``/``fe_backend.tire``, ``sph``: ``fe_backend.soil``, ``coupled``:
``fe_backend.coupling``, ``rigid_ring``: ``rigidring``), each test counted once (a test that
does not depend on the load runs once per pressure), and ``per_kind_s``. The time per task is
recorded by the runner in the store's event log (``done`` events, ``seconds``).
``loadavg_1_5_15`` is the machine's load average at the start and the end (timings on a shared
machine are under contention).

Estimate without running (``--estimate-from DIR ...``): the per-test compute times measured in
the stores of earlier campaigns (``DIR/store/events.jsonl``, or a store folder itself) give
each task of the requested campaign its time: the time measured for the same test kind at the
same load and pressure if there is one, else the mean of that kind's measurements (listed in
``basis``); ``--task-seconds KIND=SECONDS`` gives or overrides a kind's time (e.g. a coupled
test measured outside a campaign); ``--task-scale KIND=FACTOR`` multiplies a kind's measured
times (e.g. the measured CPU ratio of a shorter bed for that test to the stored run). The wall time is the makespan of the runner's schedule
replayed on ``--jobs`` workers (tasks taken in the runner's submission order, most expensive
first by the preset's ``cost_s``, each by the
first free worker, as the process pool does) plus ``--post-s``: identification and report, and
a stale Numba cache's compilation if the measured tasks ran on a warm one::

    python benchmarks/campaign.py --preset quick --grid 3x3 --jobs 2 \
        --estimate-from /tmp/q33 --task-seconds slip_sweep=420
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


def _backend(simulate: str) -> str:
    mod = simulate.split(":")[0]
    for prefix, name in (("fe_backend.soil", "sph"), ("fe_backend.coupling", "coupled"),
                         ("fe_backend", "fe"), ("rigidring", "rigid_ring")):
        if mod.startswith(prefix):
            return name
    return mod.split(".")[0]


def _measured(dirs, clock: str = "wall") -> list:
    """``[(kind, load_N, pressure_Pa, seconds)]`` from the ``done`` events of the stores in
    ``dirs`` (campaign folders or store folders), joined with their ``submit`` events;
    ``clock="cpu"`` takes the task's CPU time where the event has it (``cpu_seconds``, logged
    since this session), its wall time otherwise."""
    out = []
    for d in dirs:
        d = Path(d)
        path = d / "events.jsonl" if (d / "events.jsonl").is_file() else d / "store" / "events.jsonl"
        if not path.is_file():
            raise SystemExit(f"--estimate-from: {d} has no store/events.jsonl")
        sub = {}
        for line in path.read_text().splitlines():
            if not line.strip():
                continue
            e = json.loads(line)
            if e.get("event") == "submit":
                sub[e["key"]] = e
            elif e.get("event") == "done" and e["key"] in sub:
                s = sub[e["key"]]
                sec = e.get("cpu_seconds") if clock == "cpu" else None
                out.append((s["kind"], float(s["load_N"]), float(s["pressure_Pa"]),
                            float(e["seconds"] if sec is None else sec)))
    return out


def schedule_makespan(seconds, jobs: int) -> float:
    """Makespan (s) of tasks of the given durations taken in order, each by the first worker
    that becomes free (a process pool fed in submission order)."""
    import heapq

    free = [0.0] * max(1, int(jobs))
    for s in seconds:
        heapq.heappush(free, heapq.heappop(free) + float(s))
    return max(free)


def estimate(campaign, measured: list, overrides: dict, jobs: int, post_s: float,
             scales: dict | None = None) -> dict:
    """Estimated task times and wall time of ``campaign`` (see the module docstring);
    ``scales`` ({kind: factor}) multiplies the measured (not the overridden) times of a kind,
    e.g. the measured ratio of a cheaper setting of that test to the one in the store."""
    scales = scales or {}
    exact, by_kind = {}, {}
    for kind, load, pres, sec in measured:
        exact.setdefault((kind, load, pres), []).append(sec)
        by_kind.setdefault(kind, []).append(sec)
    from rigidring.campaign.runner import submission_order

    rows, basis, missing = [], {}, []
    for t in submission_order(campaign.unique_tasks()):
        c = t.inputs["condition"]
        key = (t.kind, float(c["load_N"]), float(c["pressure_Pa"]))
        if t.kind in overrides:
            sec, how = overrides[t.kind], "--task-seconds"
        elif key in exact:
            sec, how = sum(exact[key]) / len(exact[key]), "same condition"
        elif t.kind in by_kind:
            v = by_kind[t.kind]
            sec, how = sum(v) / len(v), f"mean of {len(v)} measured"
        else:
            missing.append(t.kind)
            continue
        if t.kind in scales and t.kind not in overrides:
            sec, how = sec * scales[t.kind], f"{how} x {scales[t.kind]:g} (--task-scale)"
        basis.setdefault(t.kind, set()).add(how)
        rows.append((t.kind, sec, _backend(t.inputs["simulate"])))
    backends, kinds = {}, {}
    for kind, sec, b in rows:
        backends[b] = backends.get(b, 0.0) + sec
        kinds[kind] = kinds.get(kind, 0.0) + sec
    span = schedule_makespan([r[1] for r in rows], jobs)
    return {"tasks": len(rows), "unmeasured_kinds": sorted(set(missing)),
            "tasks_sum_s": sum(r[1] for r in rows), "per_kind_sum_s": dict(sorted(kinds.items())),
            "backend_task_s": dict(sorted(backends.items())),
            "basis": {k: sorted(v) for k, v in sorted(basis.items())},
            "jobs": jobs, "tasks_wall_s": span, "post_s": post_s, "wall_s": span + post_s,
            "wall_min": (span + post_s) / 60.0}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=None, help="local workers (default: all cores)")
    ap.add_argument("--preset", default="rigid-ring-smoke", help="preset (default rigid-ring-smoke)")
    ap.add_argument("--loads-kN", type=float, nargs="+", default=None,
                    help="loads (kN), default 3 6 9")
    ap.add_argument("--pressures-kPa", type=float, nargs="+", default=None,
                    help="pressures (kPa), default 103 193 275")
    ap.add_argument("--grid", default=None, help="LxP: the first L loads and P pressures of the "
                    "3 x 3 grid (e.g. 3x3, 1x1)")
    ap.add_argument("--soil", default="clayey_loam", help="soil (default clayey_loam)")
    ap.add_argument("--no-resume", action="store_true", help="skip the second (resumed) run")
    ap.add_argument("--out", default=None, help="campaign folder (default: a temporary one)")
    ap.add_argument("--estimate-from", nargs="+", default=None, metavar="DIR",
                    help="do not run: estimate from the task times in these campaign (or "
                    "store) folders")
    ap.add_argument("--task-seconds", nargs="+", default=[], metavar="KIND=SECONDS",
                    help="with --estimate-from: compute time (s) of one task of KIND")
    ap.add_argument("--task-scale", nargs="+", default=[], metavar="KIND=FACTOR",
                    help="with --estimate-from: multiply the measured times of KIND by FACTOR "
                    "(1), e.g. the measured CPU ratio of a shorter bed to the stored run's")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="with --estimate-from: the measured wall time per task (default) or "
                    "its CPU time (cpu_seconds, the time alone on one thread on a shared "
                    "machine; wall time where an event has none)")
    ap.add_argument("--post-s", type=float, default=0.0,
                    help="with --estimate-from: time (s) added to the schedule: identification, "
                    "report, compilation of a stale Numba cache; default 0")
    args = ap.parse_args(argv)
    loads, pressures = [3.0, 6.0, 9.0], [103.0, 193.0, 275.0]
    if args.grid:
        try:
            nl, np_ = (int(v) for v in args.grid.lower().split("x"))
            assert 1 <= nl <= 3 and 1 <= np_ <= 3
        except (ValueError, AssertionError):
            ap.error(f"--grid: expected LxP with L, P in 1..3, got {args.grid!r}")
        loads, pressures = loads[:nl], pressures[:np_]
    args.loads_kN = args.loads_kN or loads
    args.pressures_kPa = args.pressures_kPa or pressures

    from rigidring.campaign.runner import Campaign, run_campaign
    from rigidring.store import Store

    if args.estimate_from:
        over, scales = {}, {}
        for flag, items, into in (("--task-seconds", args.task_seconds, over),
                                  ("--task-scale", args.task_scale, scales)):
            for item in items:
                kind, _, sec = item.partition("=")
                try:
                    into[kind] = float(sec)
                except ValueError:
                    ap.error(f"{flag}: expected KIND=NUMBER, got {item!r}")
        with tempfile.TemporaryDirectory(prefix="rigidring-estimate-") as tmp:
            c = Campaign("hlfs", args.soil, args.preset, Path(tmp) / "campaign",
                         loads_N=[x * 1e3 for x in args.loads_kN],
                         pressures_Pa=[x * 1e3 for x in args.pressures_kPa])
            res = {"benchmark": "campaign-estimate", "preset": args.preset,
                   "grid": {"loads_kN": args.loads_kN, "pressures_kPa": args.pressures_kPa},
                   "from": [str(d) for d in args.estimate_from],
                   "clock": args.clock,
                   **estimate(c, _measured(args.estimate_from, args.clock), over,
                              args.jobs or os.cpu_count() or 1, args.post_s, scales),
                   "loadavg_1_5_15": list(os.getloadavg())}
        print(json.dumps(res, indent=2))
        return res
    load0 = list(os.getloadavg())
    with tempfile.TemporaryDirectory(prefix="rigidring-bench-") as tmp:
        out = Path(args.out) if args.out else Path(tmp) / "campaign"
        c = Campaign("hlfs", args.soil, args.preset, out,
                     loads_N=[x * 1e3 for x in args.loads_kN],
                     pressures_Pa=[x * 1e3 for x in args.pressures_kPa])
        t0 = time.perf_counter()
        first = run_campaign(c, jobs=args.jobs, quiet=True)
        wall = time.perf_counter() - t0
        kinds: dict = {}
        cpu: dict = {}
        backends: dict = {}
        by_key = {t.key: t for t in c.unique_tasks()}
        for e in Store(out / "store").events():
            if e["event"] == "done" and e["key"] in by_key:
                t = by_key[e["key"]]
                kinds.setdefault(t.kind, []).append(e["seconds"])
                if e.get("cpu_seconds") is not None:
                    cpu[t.kind] = cpu.get(t.kind, 0.0) + e["cpu_seconds"]
                b = _backend(t.inputs["simulate"])
                backends[b] = backends.get(b, 0.0) + e["seconds"]
        second, resume = None, None
        if not args.no_resume:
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
        "backend_task_s": dict(sorted(backends.items())),
        "per_kind_cpu_sum_s": dict(sorted(cpu.items())),
        "failures": first.failed,
        "resume_wall_s": resume, "resume_report_s": second.report_s if second else None,
        "resume_ran": len(second.ran) if second else None,
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS"),
        "loadavg_1_5_15": {"start": load0, "end": list(os.getloadavg())},
        "python": sys.version.split()[0], "machine": platform.machine(),
        "cpus": os.cpu_count(),
    }
    print(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    main()

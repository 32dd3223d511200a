"""Run a campaign: tasks -> store -> identification -> tables, ``.tir`` files and records.

A campaign is a tire x soil x preset x (loads x pressures) grid; each preset test at each
condition is one task (:mod:`rigidring.campaign.tasks`). :func:`run_campaign`:

1. writes ``<out>/campaign.json`` (the definition and every task's key, kind and condition);
2. runs every task whose store entry is missing or corrupt (a verified entry is reused;
   a task claimed by another live process is waited for), in-process (``jobs=1``), on a local
   process pool (default: all cores), or on a dask.distributed cluster (``scheduler=``); the
   workers only compute, this process commits each result to the store as it arrives, so a
   kill at any moment loses at most the tasks in flight;
3. identifies every record (its preset's ``identify`` function), derives the in-plane and
   out-of-plane tables (:func:`identify.derive.derive_tables`) and writes::

       <out>/store/                 the results store (rigidring.store; or ``store=``)
       <out>/records/<kind>_<load>N_<pressure>Pa.csv/.json    the test records
       <out>/records/<kind>_<load>N_<pressure>Pa.tdx          the same, as TYDEX
       <out>/identification.json    every procedure result, per record
       <out>/tables/in_plane.csv|json, out_of_plane.csv|json  (units in headers)
       <out>/tir/<tire>_<load>N_<pressure>Pa.tir               one per condition
       <out>/comparison.json        identified vs the tire's reference values
       <out>/logs/run-<UTC time>-<pid>.log                     one log per run
       <out>/report/report.md, report.html, img/*.png          the report (if matplotlib)

The ``.tir`` files take the identified parameters and, for those the preset does not
identify, the tire's reference values (the file's comment says which).
"""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from ..store import Store
from .presets import Preset, load_preset
from .progress import progress_bar
from .tasks import TaskError, compute, make_task, resolve, write_files

__all__ = ["Campaign", "CampaignError", "RunSummary", "run_campaign", "campaign_status",
           "CAMPAIGN_FORMAT"]

CAMPAIGN_FORMAT = "rigidring-campaign/1"
_LOG = "rigidring.campaign"


class CampaignError(ValueError):
    """Bad campaign input (unknown tire, soil, empty grid, a folder that is not a campaign)."""


SOILS = ("rigid", "clayey_loam", "lete_sand")


@dataclass(frozen=True)
class TaskRef:
    """One task of a campaign: its test, condition, inputs and store key."""

    kind: str
    load_N: float
    pressure_Pa: float
    inputs: dict
    key: str
    cost_s: float = 0.0

    @property
    def label(self) -> str:
        c = self.inputs["condition"]
        return f"{self.kind} @ {c['load_N']:g} N, {c['pressure_Pa']:g} Pa"

    @property
    def stem(self) -> str:
        """File stem of the test's record: kind and the task's own condition."""
        c = self.inputs["condition"]
        return _stem(self.kind, c["load_N"], c["pressure_Pa"])


@dataclass
class Campaign:
    """A campaign definition.

    Parameters
    ----------
    tire : str
        Tire data set (``"hlfs"``).
    soil : str
        Soil of the soil tests (``"clayey_loam"``, ``"lete_sand"``); rigid-ground tests ignore it.
    preset : str or Preset
        Preset name or path (:func:`rigidring.campaign.presets.load_preset`).
    loads_N, pressures_Pa : sequence of float (N, Pa), optional
        The grid; default the preset's.
    out : str or Path
        Output folder (the store lives in ``out/store``).
    code_version : str, optional
        Override of the computed code fingerprint in the store keys.
    store : str or Path, optional
        Results store folder (default ``out/store``). Campaigns that share a store share
        every test with the same inputs (e.g. the rigid-ground tests of campaigns on two
        soils).
    skip : sequence of str, optional
        Test kinds of the preset not to run (e.g. ``("rolling_resistance",
        "rolling_resistance_multipass")`` for a short demo); listed in ``campaign.json``.
    """

    tire: str
    soil: str
    preset: Preset | str
    out: Path
    loads_N: Sequence[float] | None = None
    pressures_Pa: Sequence[float] | None = None
    code_version: str | None = None
    store: Path | None = None
    skip: Sequence[str] = ()
    _tasks: list = field(default_factory=list, init=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.preset, Preset):
            self.preset = load_preset(self.preset)
        from .smoke import TIRES

        if self.tire not in TIRES:
            raise CampaignError(f"tire: unknown {self.tire!r}; known: {', '.join(sorted(TIRES))}")
        if self.soil not in SOILS:
            raise CampaignError(f"soil: unknown {self.soil!r}; known: {', '.join(SOILS)}")
        self.loads_N = _axis("loads_N", self.preset.loads_N if self.loads_N is None
                             else self.loads_N, "N")
        self.pressures_Pa = _axis("pressures_Pa", self.preset.pressures_Pa
                                  if self.pressures_Pa is None else self.pressures_Pa, "Pa")
        self.out = Path(self.out)
        self.store = (self.out / "store") if self.store is None else Path(self.store)
        kinds = [t.kind for t in self.preset.tests]
        self.skip = tuple(dict.fromkeys(str(k) for k in (self.skip or ())))
        unknown = [k for k in self.skip if k not in kinds]
        if unknown:
            raise CampaignError(f"skip: {unknown} are not tests of preset "
                                f"{self.preset.name!r}; its tests: {', '.join(kinds)}")
        if len(self.skip) == len(kinds):
            raise CampaignError("skip: every test of the preset is skipped; nothing to run")

    def tasks(self) -> list[TaskRef]:
        """Every task, ordered by condition (load, pressure) then preset test order."""
        if not self._tasks:
            from ..store import input_hash

            for load in self.loads_N:
                for pres in self.pressures_Pa:
                    for spec in self.preset.tests:
                        if spec.kind in self.skip or not spec.runs_at(load, pres):
                            continue
                        # a test that does not depend on a component runs once for all its
                        # values: 0 stands for "not applicable" (see presets.TestSpec)
                        inputs = make_task(
                            preset=self.preset.name, tire=self.tire,
                            soil=self.soil if spec.ground == "soil" else "rigid", kind=spec.kind,
                            load_N=load if "load" in spec.varies_with else 0.0,
                            pressure_Pa=pres if "pressure" in spec.varies_with else 0.0,
                            simulate=spec.simulate, rig=spec.rig,
                            preset_seed=self.preset.seed, code_version=self.code_version)
                        self._tasks.append(TaskRef(spec.kind, load, pres, inputs,
                                                   input_hash(inputs), spec.cost_s))
        return list(self._tasks)

    def unique_tasks(self) -> list[TaskRef]:
        """One task per store key (a test that does not vary with the load, say, serves every
        load of the grid), in :meth:`tasks` order."""
        seen, out = set(), []
        for t in self.tasks():
            if t.key not in seen:
                seen.add(t.key)
                out.append(t)
        return out

    def _store_ref(self) -> str:
        # inside the campaign folder: relative, so that a copied folder keeps its own store
        try:
            return str(self.store.resolve().relative_to(self.out.resolve()))
        except ValueError:
            return str(self.store.resolve())

    def definition(self) -> dict:
        return {"format": CAMPAIGN_FORMAT, "tire": self.tire, "soil": self.soil,
                "preset": self.preset.as_dict(), "loads_N": list(self.loads_N),
                "pressures_Pa": list(self.pressures_Pa), "store": self._store_ref(),
                "tasks": [{"key": t.key, "kind": t.kind,
                           "load_N": t.inputs["condition"]["load_N"],
                           "pressure_Pa": t.inputs["condition"]["pressure_Pa"],
                           "simulate": t.inputs["simulate"]} for t in self.unique_tasks()],
                "pending": [dict(p) for p in self.preset.pending],
                **({"skipped": list(self.skip)} if self.skip else {})}


def _axis(name, values, unit) -> tuple:
    try:
        vals = tuple(sorted({float(v) for v in values}))
    except (TypeError, ValueError):
        raise CampaignError(f"{name}: expected numbers ({unit}), got {values!r}") from None
    if not vals or not all(math.isfinite(v) and v > 0 for v in vals):
        raise CampaignError(f"{name}: expected positive finite values ({unit}), got {values!r}")
    return vals


@dataclass
class RunSummary:
    """What a run did: task counts, the keys it executed, timings (s) and output paths."""

    total: int = 0
    ran: list = field(default_factory=list)
    cached: int = 0
    failed: dict = field(default_factory=dict)
    simulate_s: float = 0.0
    simulate_cpu_s: float = 0.0
    identify_s: float = 0.0
    report_s: float = 0.0
    wall_s: float = 0.0
    log: str = ""
    outputs: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"total": self.total, "ran": len(self.ran), "cached": self.cached,
                "failed": len(self.failed), "failures": self.failed, "ran_keys": self.ran,
                "simulate_wall_s": self.simulate_s, "simulate_task_s": self.simulate_cpu_s,
                "identify_s": self.identify_s, "report_s": self.report_s,
                "wall_s": self.wall_s, "log": self.log,
                "outputs": self.outputs}


# ------------------------------------------------------------------------- execution
def _watch_parent(parent: int) -> None:
    # a pool worker whose campaign was killed (SIGKILL) must not linger
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(0.5)


def _worker_init(parent: int) -> None:
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def submission_order(tasks: list[TaskRef]) -> list[TaskRef]:
    """``tasks`` in the order they are submitted: the most expensive first by their test's
    ``cost_s`` (longest-processing-time first keeps the last task short, so that workers do
    not idle at the end), ties in :meth:`Campaign.tasks` order."""
    return sorted(tasks, key=lambda t: -t.cost_s)


def _execute(todo: list[TaskRef], *, jobs: int, scheduler, log: logging.Logger):
    """Yield ``(task, result or exception)`` as tasks finish."""
    if scheduler is not None:
        yield from _execute_dask(todo, scheduler, log)
        return
    if jobs == 1 or len(todo) <= 1:
        for t in todo:
            try:
                yield t, compute(t.inputs)
            except Exception as exc:  # recorded as a failure of this task
                yield t, exc
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_worker_init,
                             initargs=(os.getpid(),)) as pool:
        futs = {pool.submit(compute, t.inputs): t for t in todo}
        for fut in as_completed(futs):
            exc = fut.exception()
            yield futs[fut], (exc if exc is not None else fut.result())


def _execute_dask(todo, scheduler, log):
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise CampaignError("--scheduler needs dask.distributed: pip install "
                            "'rigidring[distributed]'") from None
    own = not hasattr(scheduler, "submit")
    client = Client(scheduler) if own else scheduler
    log.info("dask scheduler %s, %d workers", client.scheduler.address,
             len(client.scheduler_info().get("workers", {})))
    try:
        futs = {}
        for t in todo:
            fut = client.submit(compute, t.inputs, key=f"rigidring-task-{t.key}", pure=False)
            futs[fut.key] = (fut, t)
        for fut in as_completed([f for f, _ in futs.values()]):
            t = futs[fut.key][1]
            exc = fut.exception()
            yield t, (exc if exc is not None else fut.result())
    finally:
        if own:
            client.close()


def _logger(out: Path) -> tuple[logging.Logger, logging.Handler, Path]:
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    path = out / "logs" / f"run-{stamp}-{os.getpid()}.log"
    path.parent.mkdir(parents=True, exist_ok=True)
    log = logging.getLogger(f"{_LOG}.{os.getpid()}.{id(path)}")
    log.setLevel(logging.INFO)
    log.propagate = False
    h = logging.FileHandler(path, encoding="utf-8")
    h.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(h)
    return log, h, path


def run_campaign(campaign: Campaign, *, jobs: int | None = None, scheduler=None,
                 quiet: bool = False, wait_s: float = 0.2, report: bool = True) -> RunSummary:
    """Run (or resume) ``campaign``; see the module docstring.

    Parameters
    ----------
    jobs : int, optional
        Local worker processes (default ``os.cpu_count()``; 1 runs in this process).
    scheduler : str or dask.distributed.Client, optional
        ``"tcp://HOST:PORT"`` of a dask scheduler (or a connected client): the tasks go there.
    quiet : bool
        No progress bar (it is also off when stderr is not a terminal).
    wait_s : float (s)
        Poll interval while waiting for tasks claimed by another live process.
    report : bool
        Write the Markdown/HTML report (:mod:`rigidring.campaign.report`) if matplotlib is
        installed (default True).
    """
    t_start = time.perf_counter()
    out = campaign.out
    out.mkdir(parents=True, exist_ok=True)
    store = Store(campaign.store)
    log, handler, log_path = _logger(out)
    summary = RunSummary(log=str(log_path))
    try:
        for name in store.clean_tmp():
            log.info("removed a partial write left by a dead process: store/tmp/%s", name)
        _write_json(out / "campaign.json", campaign.definition())
        tasks = campaign.unique_tasks()
        summary.total = len(tasks)
        log.info("campaign %s: tire %s, soil %s, %d loads x %d pressures, %d tasks, store %s",
                 campaign.preset.name, campaign.tire, campaign.soil, len(campaign.loads_N),
                 len(campaign.pressures_Pa), len(tasks), store.root)
        t_sim = time.perf_counter()
        pending = [t for t in tasks]
        bar = progress_bar(len(tasks), desc=f"campaign {campaign.preset.name}", unit="test",
                           quiet=quiet)
        jobs = max(1, int(jobs if jobs is not None else (os.cpu_count() or 1)))
        while pending:
            todo, waiting = [], []
            for t in pending:
                ok, reason = store.verify(t.key)
                if ok:
                    summary.cached += 1
                    bar.update(1)
                    continue
                if reason != "missing":
                    log.warning("%s: stored entry %s is corrupt (%s): rerun", t.label, t.key,
                                reason)
                if store.claim(t.key):
                    todo.append(t)
                else:
                    waiting.append(t)
            todo = submission_order(todo)
            if todo:
                log.info("running %d tasks (%s)", len(todo),
                         f"dask {scheduler}" if scheduler is not None else f"{jobs} local jobs")
            for t in todo:
                store.log_event("submit", t.key, kind=t.kind,
                                load_N=t.inputs["condition"]["load_N"],
                                pressure_Pa=t.inputs["condition"]["pressure_Pa"])
            try:
                for t, res in _execute(todo, jobs=jobs, scheduler=scheduler, log=log):
                    if isinstance(res, BaseException):
                        store.fail(t.key, res)
                        store.log_event("failed", t.key, error=str(res))
                        summary.failed[t.key] = f"{t.label}: {type(res).__name__}: {res}"
                        log.error("%s failed: %s: %s", t.label, type(res).__name__, res)
                    else:
                        store.put(t.inputs, write_files(res["files"]), key=t.key)
                        store.log_event("done", t.key, seconds=res["seconds"],
                                        cpu_seconds=res.get("cpu_seconds"),
                                        worker=f"{res['host']}:{res['pid']}")
                        summary.ran.append(t.key)
                        summary.simulate_cpu_s += res["seconds"]
                        log.info("%s done in %.2f s on %s:%s", t.label, res["seconds"],
                                 res["host"], res["pid"])
                    store.release(t.key)
                    bar.update(1)
            finally:
                for t in todo:
                    store.release(t.key)
            pending = waiting
            if pending:
                log.info("%d tasks claimed by another live process: waiting", len(pending))
                time.sleep(wait_s)
        bar.close()
        summary.simulate_s = time.perf_counter() - t_sim
        log.info("tasks: %d ran, %d reused, %d failed", len(summary.ran), summary.cached,
                 len(summary.failed))
        if summary.failed:
            log.error("not identifying: %d tasks failed (see `rigidring campaign status %s`)",
                      len(summary.failed), out)
        else:
            t_id = time.perf_counter()
            summary.outputs = _finish(campaign, store, campaign.tasks(), log)
            summary.identify_s = time.perf_counter() - t_id
            if report:
                from .report import report_available, write_report

                if report_available():
                    t_rep = time.perf_counter()
                    summary.outputs["report"] = write_report(out)
                    summary.report_s = time.perf_counter() - t_rep
                    log.info("report: %s (%.2f s)", summary.outputs["report"]["html"],
                             summary.report_s)
                else:
                    log.warning("no report: matplotlib is not installed (pip install "
                                "'rigidring[plot]')")
        summary.wall_s = time.perf_counter() - t_start
        log.info("wall time %.2f s (tasks %.2f s, identification and tables %.2f s, report "
                 "%.2f s)", summary.wall_s, summary.simulate_s, summary.identify_s,
                 summary.report_s)
        _write_json(out / "logs" / (log_path.stem + ".summary.json"), summary.as_dict())
        return summary
    finally:
        log.removeHandler(handler)
        handler.close()


# ------------------------------------------------------------------------- outputs
def _write_json(path: Path, obj) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n")
    os.replace(tmp, path)


def _copy(src: Path, dst: Path) -> None:
    tmp = dst.with_name(f".{dst.name}.{os.getpid()}.tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def _stem(kind_or_tire: str, load: float, pres: float) -> str:
    return f"{kind_or_tire}_{load:g}N_{pres:g}Pa"


IDENTIFY_FORMAT = "rigidring-campaign-identify/1"


def _identify(campaign: Campaign, store: Store, t: TaskRef, spec, kw: dict, log) -> dict:
    """Identification of one stored record, itself a store entry (``result.json`` and the
    record as ``record.tdx``), keyed by the record's content hash, the identifying function,
    its arguments and the code of ``rigidring`` and the identifier's package (so a rerun
    test whose record changed is identified again)."""
    from ..records import read_record
    from ..store import code_fingerprint, input_hash
    from ..tydex import write_tdx

    pkg = spec.identify.split(":")[0].split(".")[0]
    record_files = store.manifest(t.key)["files"]
    code = campaign.code_version or os.environ.get("RIGIDRING_CODE_VERSION") or None
    inputs = {"format": IDENTIFY_FORMAT, "record": t.key,
              "record_sha256": {n: f["sha256"] for n, f in sorted(record_files.items())},
              "identify": spec.identify,
              "kwargs": kw, "code": code if code is not None
              else code_fingerprint(("rigidring", pkg))}
    key = input_hash(inputs)
    if store.get(key) is None:
        files = store.files(t.key)
        rec = read_record(files["record.csv"])
        try:
            res = resolve(spec.identify)(rec, **kw)
        except TaskError:
            raise
        except Exception as exc:
            raise CampaignError(f"identification of {t.label} (store entry {t.key}) failed: "
                                f"{type(exc).__name__}: {exc}") from exc
        doc = json.dumps(res.as_dict(), indent=1, sort_keys=True, allow_nan=False).encode()
        stem = t.stem

        def produce(folder):
            (folder / "result.json").write_bytes(doc)
            write_tdx(folder / "record.tdx", rec, measid=f"{campaign.tire} {stem}",
                      supplier=f"rigidring campaign {campaign.preset.name}", dated=False)

        store.put(inputs, produce, key=key)
        log.info("%s identified (%s)", t.label, spec.identify)
    files = store.files(key)
    return {"result": json.loads(files["result.json"].read_text()), "tdx": files["record.tdx"]}


def _finish(campaign: Campaign, store: Store, tasks: list[TaskRef], log) -> dict:
    out = campaign.out
    specs = {s.kind: s for s in campaign.preset.tests}
    masses_fn = resolve(campaign.preset.masses)
    rec_dir = out / "records"
    rec_dir.mkdir(exist_ok=True)
    inputs: dict = {}
    reported: dict = {}
    masses_at: dict = {}
    ident = []
    copied: set = set()
    for t in tasks:
        spec = specs[t.kind]
        cond = (t.load_N, t.pressure_Pa)
        if cond not in masses_at:
            extra = ({} if campaign.preset.masses_rig is None
                     else {"rig": dict(campaign.preset.masses_rig)})
            masses_at[cond] = {k: float(v) for k, v in
                               masses_fn(campaign.tire, t.load_N, t.pressure_Pa,
                                         **extra).items()}
        kw = {arg: masses_at[cond][m] for arg, m in spec.identify_masses.items()}
        kw.update(spec.identify_options)
        idr = _identify(campaign, store, t, spec, kw, log)
        stem = t.stem
        if t.key not in copied:
            copied.add(t.key)
            files = store.files(t.key)
            _copy(files["record.csv"], rec_dir / f"{stem}.csv")
            _copy(files["record.json"], rec_dir / f"{stem}.json")
            _copy(idr["tdx"], rec_dir / f"{stem}.tdx")
        values = idr["result"]["values"]
        vals = inputs.setdefault(cond, {})
        for sym, target in spec.outputs.items():
            if values.get(sym, {}).get("value") is None:
                raise CampaignError(f"{t.label}: identification gave no finite {sym!r} (has "
                                    f"{sorted(values)}); fix the preset's outputs")
            if target.startswith(REPORT_PREFIX):
                # identified, reported in tables/identified.*, not a derive_tables input
                unit = values[sym].get("unit") or "1"
                reported.setdefault(cond, {})[f"{target[len(REPORT_PREFIX):]}_{unit}"] = \
                    float(values[sym]["value"])
                continue
            vals[target] = float(values[sym]["value"])
        if any(e["key"] == t.key for e in ident):
            continue  # one entry per record; it serves every condition of the grid
        ident.append({"kind": t.kind, "load_N": t.inputs["condition"]["load_N"],
                      "pressure_Pa": t.inputs["condition"]["pressure_Pa"],
                      "key": t.key, "record": f"records/{stem}.csv", "result": idr["result"]})
    _write_json(out / "identification.json", ident)
    _add_relaxation_length(reported)
    from identify.derive import derive_tables, tables_to_parameter_table

    ip, oop = [], []
    for cond, vals in sorted(inputs.items()):
        a, b = derive_tables({cond: vals}, masses_at[cond], **campaign.preset.derive)
        ip += a
        oop += b
    tab_dir = out / "tables"
    tab_dir.mkdir(exist_ok=True)
    written = {}
    for name, rows in (("in_plane", ip), ("out_of_plane", oop)):
        if not any(len(r) > 3 for r in rows):
            continue
        table = (tables_to_parameter_table(rows, [], name=f"{campaign.tire} {name} "
                                           f"({campaign.preset.name})") if name == "in_plane"
                 else tables_to_parameter_table([], rows, name=f"{campaign.tire} {name} "
                                                f"({campaign.preset.name})"))
        table.write_csv(tab_dir / f"{name}.csv")
        table.write_json(tab_dir / f"{name}.json")
        written[name] = [str(tab_dir / f"{name}.csv"), str(tab_dir / f"{name}.json")]
    if reported:
        rows = [{"load_N": c[0], "pressure_Pa": c[1], **v} for c, v in sorted(reported.items())]
        written["identified"] = _write_reported(tab_dir, rows)
    log.info("tables written: %s", ", ".join(written))
    tirs, comparison = _tir_files(campaign, ip, oop, log)
    _write_json(out / "comparison.json", comparison)
    return {"tables": written, "tir": tirs, "identification": str(out / "identification.json"),
            "records": str(rec_dir), "comparison": str(out / "comparison.json")}


#: prefix of a preset ``outputs`` target that is reported, not derived (see _finish)
REPORT_PREFIX = "report:"


def _add_relaxation_length(reported: dict) -> None:
    """Where a condition reports both the cornering stiffness and the total lateral stiffness
    on soil, add the relaxation length on soil ``sigma_soil_m = k_f_soil / k_l_tot_soil``
    (Eq. 6-54, Table 6-16 of the study), as the derivation does for a full table."""
    from identify.relations import relaxation_length

    for values in reported.values():
        if "k_f_soil_N_per_rad" in values and "k_l_tot_soil_N_per_m" in values:
            values["sigma_soil_m"] = relaxation_length(values["k_f_soil_N_per_rad"],
                                                       values["k_l_tot_soil_N_per_m"])


def _write_reported(tab_dir: Path, rows: list) -> list:
    """``identified.csv`` and ``identified.json``: the values a preset maps to
    ``"report:<symbol>"`` (e.g. a soil's Bekker parameters, or ``k_tot`` when the preset has
    no vertical-mode test to derive ``k_bz``, ``k_vr`` with), one row per condition, columns
    ``<symbol>_<SI unit token>``."""
    import csv
    import io as _io

    cols = ["load_N", "pressure_Pa"] + sorted({k for r in rows for k in r} -
                                              {"load_N", "pressure_Pa"})
    buf = _io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: repr(r[k]) if k in r else "" for k in cols})
    csv_path, json_path = tab_dir / "identified.csv", tab_dir / "identified.json"
    tmp = csv_path.with_name(f".{csv_path.name}.{os.getpid()}.tmp")
    tmp.write_text(buf.getvalue())
    os.replace(tmp, csv_path)
    _write_json(json_path, {"columns": cols, "rows": rows})
    return [str(csv_path), str(json_path)]


def _tir_files(campaign: Campaign, ip_rows, oop_rows, log):
    import warnings

    from ..params import InPlaneParams, OutOfPlaneParams, ParameterError, SYMBOLS
    from ..tir import write_tir
    from .smoke import TIRES

    ref = resolve(TIRES[campaign.tire])()
    tir_dir = campaign.out / "tir"
    tir_dir.mkdir(exist_ok=True)
    fields = set(InPlaneParams.__dataclass_fields__) | set(OutOfPlaneParams.__dataclass_fields__)
    paths, comparison = [], []
    for r_ip, r_oop in zip(ip_rows, oop_rows):
        load, pres = r_ip["load_N"], r_ip["pressure_Pa"]
        row = {**r_ip, **r_oop}
        overrides = {}
        for name in sorted(fields):
            sym = SYMBOLS.get(name)
            col = f"{name}_{sym.unit}" if sym is not None else None
            if col in row and isinstance(row[col], float):
                overrides[name] = row[col]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            truth = ref.params(load, pres, ground="rigid")
        tv = {**truth.in_plane.as_dict(), **truth.out_of_plane.as_dict()}
        entry = {"load_N": load, "pressure_Pa": pres, "parameters": {
            k: {"identified": v, "reference": tv.get(k), "unit": SYMBOLS[k].unit,
                "relative_difference": (v / tv[k] - 1) if tv.get(k) else None}
            for k, v in overrides.items()}}
        comparison.append(entry)
        completed = _complete_lateral(truth, overrides)
        if completed:
            entry["completed"] = completed
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                p = ref.params(load, pres, ground="rigid", **overrides, **completed)
            except ParameterError as exc:
                # e.g. identified sidewall springs too soft for the reference k_l that fills
                # the parameters the preset does not identify: the comparison stays, no .tir
                log.error("condition %g N, %g Pa: identified parameters with the reference "
                          "values for the rest are invalid (%s): no .tir", load, pres, exc)
                entry["tir_error"] = str(exc)
                continue
        path = tir_dir / f"{_stem(campaign.tire, load, pres)}.tir"
        done = "; ".join(f"{k} = {v:.6g} ({SYMBOLS[k].unit}): the reference's residual tread "
                         "spring in series with the identified sidewall"
                         for k, v in sorted(completed.items()))
        write_tir(path, p, name=f"{campaign.tire} ({campaign.preset.name})",
                  comment=(f"identified by campaign preset {campaign.preset.name}: "
                           f"{', '.join(sorted(overrides))}; "
                           + (f"completed: {done}; " if done else "")
                           + f"other values: {campaign.tire} reference data"))
        paths.append(str(path))
    log.info("%d .tir files written", len(paths))
    return paths, comparison


def _complete_lateral(truth, overrides: dict) -> dict:
    """``{"k_l": value}`` when the preset identifies the sidewall (``k_by``, ``k_bgamma``) but
    not the total lateral stiffness ``k_l``: the reference's ``k_l`` belongs with the
    reference's sidewall, and with a softer identified sidewall it can exceed the sidewall
    alone, which no tread spring in series allows. The rigid-ring model's lateral path is the
    sidewall ``1/k_sw = 1/k_by + R^2/k_bgamma`` in series with a residual tread spring
    ``k_t``; ``k_t`` is taken from the reference (``1/k_t = 1/k_l - 1/k_sw`` with its values)
    and put in series with the identified sidewall. Empty when ``k_l`` is identified, the
    sidewall is not, or the reference has no positive tread spring."""
    if "k_l" in overrides or not ({"k_by", "k_bgamma"} & set(overrides)):
        return {}
    op = truth.out_of_plane
    R = op.R

    def sidewall(k_by, k_bgamma):
        return 1.0 / k_by + R * R / k_bgamma

    inv_tread = 1.0 / op.k_l - sidewall(op.k_by, op.k_bgamma)
    if not inv_tread > 0:
        return {}
    inv = sidewall(overrides.get("k_by", op.k_by), overrides.get("k_bgamma", op.k_bgamma))
    return {"k_l": 1.0 / (inv + inv_tread)}


# ------------------------------------------------------------------------- status
def campaign_status(out) -> dict:
    """State of every task of the campaign in folder ``out`` (from its ``campaign.json``).

    Returns ``{"counts": {state: n}, "tasks": [{"key", "kind", "load_N", "pressure_Pa",
    "state", "detail"}]}``; states: done, running, missing, failed, corrupt.
    """
    out = Path(out)
    path = out / "campaign.json"
    if not path.is_file():
        raise CampaignError(f"{out}: not a campaign folder (no campaign.json); run "
                            "`rigidring campaign run --out DIR` first")
    doc = json.loads(path.read_text())
    store = Store(out / doc.get("store", "store"))
    tasks = doc["tasks"]
    st = {s.key: s for s in store.status([t["key"] for t in tasks])}
    rows, counts = [], {k: 0 for k in ("done", "running", "missing", "failed", "corrupt")}
    for t in tasks:
        s = st[t["key"]]
        counts[s.state] += 1
        rows.append({**t, "state": s.state, "detail": s.detail})
    return {"campaign": {k: doc[k] for k in ("tire", "soil", "loads_N", "pressures_Pa")},
            "preset": doc["preset"]["name"], "counts": counts, "tasks": rows}

"""Speed of the explicit FE tire: element updates per second per mesh and thread count, the
1 -> 2 thread speed-up, a per-kernel profile of one step, and (``--vertical``,
``--rigid-set``) the wall time of one vertical-stiffness test and of the whole set of
rigid-surface tests of one operating condition.

Prints JSON. An "element update" is one element's internal-force evaluation within a full
solver step (hexahedra + membranes; pressure, contact, assembly, the rim and the update
included in the wall time). Per mesh and thread count:

* ``element_updates_per_s``: the solver (fused compiled steps, the default);
* ``reference_path_element_updates_per_s``: the per-step reference path (``fused=False``:
  one kernel per force term, the rim in NumPy; the solver's structure before the fused
  kernel);
* ``kernel_only_element_updates_per_s``: the element kernels + gather alone;
* the same per CPU-second of all threads (``..._per_cpu_s``): on a shared machine the wall
  figures depend on the other jobs, the CPU figures much less.

``profile_reference_step_us`` times each part of one reference-path step (hexahedra,
membranes, pressure, gathers, contact, update, rim in Python) on one thread; ``--profile``
gives the CPU time of each kernel of a step (one-point hexahedra, selective hexahedra,
membranes, pressure, gathers, contact, update) and its share of the fused step, for the
default tire and the one-point one.

The per-mesh figures use ``hlfs_tire``'s default integration (or ``--integration``); when it
is not ``one_point``, the one-point tire's figures are added under ``by_mesh[m]["one_point"]``.

``--ablate`` profiles the fused step itself: the step with each kind of work's partition
emptied in turn (one-point and selective hexahedra, membranes, pressure, contact, nodes), the
cost of a kind being the difference (the ``--profile`` figures time the reference path's
separate kernels, e.g. a ground contact that allocates and scatters, which the fused step
does not). ``--thread-probe`` runs a pure-compute loop on
1 and 2 threads: a throughput ratio near 2 means two cores, near 1-1.3 two hyperthreads of
one core (idle machine only).

``--baseline TREE`` measures before/after ratios in one run: ``TREE`` holds the packages of
another revision (``git archive <rev> fe_backend rigidring identify | tar -x -C TREE``);
child processes alternate between it and this tree ``--rounds`` times, at 1 and 2 threads,
and the fastest wall and CPU time per step of each are kept.

``--omp-wait-policy`` (default ``passive``) sets ``OMP_WAIT_POLICY`` for Numba's OpenMP
threads unless it is already set: with the OpenMP default (active: a thread that reaches a
barrier spins), a machine shared with other jobs makes every barrier wait for a descheduled
thread while the spinning one burns its core (measured at load 13 on 2 cores: 8.8 ms per
coarse step on 2 threads active, 2.9 ms passive, 3.0 ms on 1 thread).

``--rules`` (or ``--rules-only``) times the hexahedron integration choices of
``hlfs_tire(integration=...)`` on coarse in one run: wall time per step and its ratio to the
one-point element, and the hexahedron kernel's cost per element, selective over one-point.

    NUMBA_NUM_THREADS=2 python benchmarks/fe_tire_speed.py [--steps 300] [--vertical]
        [--rigid-set | --rigid-set-only] [--rules | --rules-only] [--meshes coarse standard]
        [--profile] [--integration lugs] [--baseline TREE [--rounds 3] [--baseline-only]]
        [--ablate] [--thread-probe]
        [--omp-wait-policy passive|active]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np


def _solver(tire, threads, fused=True, ground=True):
    from fe_backend.contact import PenaltyParameters, RigidPlane, stable_penalty
    from fe_backend.tire.solver import ExplicitSolver, smooth_ramp

    model = tire.explicit_model(pressure_Pa=smooth_ramp(193e3, 0.01), alpha_all_per_s=100.0)
    s = ExplicitSolver(model, threads=threads, fused=fused)
    if ground:
        # the rigs always carry a ground (or drum) on the tread surface
        surf = tire.mesh.surface_nodes
        m = s.mass[surf]
        z = float(s.x[surf, 2].min())
        model.contacts.append(RigidPlane(surf, PenaltyParameters(stable_penalty(m, s.dt), m),
                                         0.8, point_m=(0.0, 0.0, z - 1e-4)))
    return s


def _timed_run(solver, steps):
    solver.run(solver.t + 20 * solver.dt)  # compile / warm up
    t_end = solver.t + steps * solver.dt
    cpu0 = time.process_time()
    res = solver.run(t_end, output_interval_s=steps * solver.dt / 4)
    return res, time.process_time() - cpu0


def measure(tire, steps: int, threads: int) -> dict:
    from fe_backend._jit import get_threads, set_threads

    solver = _solver(tire, threads)
    res, cpu = _timed_run(solver, steps)
    ref = _solver(tire, threads, fused=False)
    ref_res, ref_cpu = _timed_run(ref, max(50, steps // 3))
    # element kernels and gather only
    saved = get_threads()
    set_threads(threads)
    try:
        x = solver.x.copy()
        f = np.zeros_like(x)
        n = max(20, steps // 5)
        t0 = time.perf_counter()
        c0 = time.process_time()
        for _ in range(n):
            tire.hexes.add_internal_forces(x, f)
            tire.membranes.add_internal_forces(x, f)
        kern = time.perf_counter() - t0
        kern_cpu = time.process_time() - c0
    finally:
        set_threads(saved)
    return {"n_elements": tire.n_elements, "n_hexahedra": tire.hexes.n_elements,
            "n_membranes": tire.membranes.n_elements, "n_nodes": tire.mesh.n_nodes,
            "dt_s": solver.dt, "steps": res.steps, "wall_s": res.wall_s,
            "us_per_step": 1e6 * res.wall_s / res.steps,
            "element_updates_per_s": res.element_updates_per_s,
            "cpu_s": cpu,
            "element_updates_per_cpu_s": res.element_updates / cpu,
            "reference_path_element_updates_per_s": ref_res.element_updates_per_s,
            "reference_path_element_updates_per_cpu_s": ref_res.element_updates / ref_cpu,
            "kernel_only_element_updates_per_s": n * tire.n_elements / kern,
            "kernel_only_element_updates_per_cpu_s": n * tire.n_elements / kern_cpu}


def profile_reference_step(tire, repeats: int = 100) -> dict:
    """Microseconds per call of each part of one reference-path step, one thread."""
    from fe_backend._jit import get_threads, set_threads
    from fe_backend._kernels import fe_assemble, fe_hex, fe_membrane

    s = _solver(tire, 1, fused=False)
    s.run(20 * s.dt)
    saved = get_threads()
    set_threads(1)
    h, m, p = tire.hexes, tire.membranes, tire.pressure_faces
    x = s.x.copy()
    f = np.zeros_like(x)
    plane = s.model.contacts[0]

    def tm(fn):
        fn()
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        return 1e6 * (time.perf_counter() - t0) / repeats

    try:
        out = {
            "hexahedra": tm(lambda: fe_hex.hex_forces(
                x, h.conn, h.B, h.vol0, h.hX, h.mat, h.C10, h.C01, h.K, h.kappa, h.fe,
                h.energy, h.jac, h.rows, h.rule_slot, h.G, h.wdet, h.one_point, h.selective)),
            "hexahedra_gather": tm(lambda: fe_assemble.gather_forces(
                h.fe.reshape(-1, 3), h.ptr, h.slot, 1.0, f)),
            "membranes": tm(lambda: fe_membrane.tri_forces(
                x, m.conn, m.b, m.area0, m.mat, m.A, m.fe, m.energy, m.rows)),
            "membranes_gather": tm(lambda: fe_assemble.gather_forces(
                m.fe.reshape(-1, 3), m.ptr, m.slot, 1.0, f)),
            "pressure_with_gather": tm(lambda: p.add_forces(x, 1e5, f)),
            "ground_contact": tm(lambda: plane.add_forces(s.x, s.v, s.t, s.dt, f)),
            "central_difference_update": tm(lambda: fe_assemble.central_difference_update(
                s.x.copy(), s.v.copy(), s.f_ext, s.f_int, s.f_con, s.inv_mass, s.mass,
                s.alpha, s.free, s.dt, s._out)),
            "rim_body_step_numpy": tm(lambda: s._body_step(s.dt)),
            "whole_reference_step": tm(s._reference_step),
        }
    finally:
        set_threads(saved)
    parts = sum(v for k, v in out.items() if k != "whole_reference_step")
    out["python_overhead"] = out["whole_reference_step"] - parts
    return out


def profile_step(tire, repeats: int = 20, rounds: int = 7) -> dict:
    """CPU microseconds per call of each kernel of a step on one thread (the fastest of
    ``rounds`` rounds of ``repeats`` calls, by ``time.process_time``: on a shared machine the
    CPU time of one thread depends much less on the other jobs than the wall time), and each
    one's share of the whole fused step. Kernels: the one-point hexahedra (SIMD batches),
    the selectively integrated ones, membranes, follower pressure, their gathers to the
    nodes, the ground contact and the central-difference update (the reference path's
    kernels, which the fused step runs inline); ``rest_of_fused_step`` is the whole fused
    step less their sum (rim body, serial energy sums, the loop itself)."""
    from fe_backend._jit import get_threads, set_threads
    from fe_backend._kernels import fe_assemble, fe_hex, fe_membrane

    saved = get_threads()
    set_threads(1)
    s = _solver(tire, 1)
    s.run(40 * s.dt)
    h, m, p = tire.hexes, tire.membranes, tire.pressure_faces
    x = s.x.copy()
    f = np.zeros_like(x)
    plane = s.model.contacts[0]
    none = np.zeros(0, dtype=np.int64)

    def tm(fn):
        fn()
        best = float("inf")
        for _ in range(rounds):
            c0 = time.process_time()
            for _ in range(repeats):
                fn()
            best = min(best, (time.process_time() - c0) / repeats)
        return 1e6 * best

    def hexes(one, sel):
        return lambda: fe_hex.hex_forces(x, h.conn, h.B, h.vol0, h.hX, h.mat, h.C10, h.C01,
                                         h.K, h.kappa, h.fe, h.energy, h.jac, h.rows,
                                         h.rule_slot, h.G, h.wdet, one, sel)

    def step():
        s.run(s.t + repeats * s.dt, output_interval_s=repeats * s.dt)

    try:
        us = {"hexahedra_one_point": tm(hexes(h.one_point, none)),
              "hexahedra_selective": tm(hexes(none, h.selective)) if h.selective.size else 0.0,
              "membranes": tm(lambda: fe_membrane.tri_forces(
                  x, m.conn, m.b, m.area0, m.mat, m.A, m.fe, m.energy, m.rows)),
              "pressure": tm(lambda: fe_membrane.tri_pressure_forces(
                  x, p.conn, p._p, p.fe, p.rows)),
              "gathers": tm(lambda: (
                  fe_assemble.gather_forces(h.fe.reshape(-1, 3), h.ptr, h.slot, 1.0, f),
                  fe_assemble.gather_forces(m.fe.reshape(-1, 3), m.ptr, m.slot, 1.0, f),
                  fe_assemble.gather_forces(p.fe.reshape(-1, 3), p.ptr, p.slot, 1.0, f))),
              "ground_contact": tm(lambda: plane.add_forces(s.x, s.v, s.t, s.dt, f)),
              "central_difference_update": tm(lambda: fe_assemble.central_difference_update(
                  s.x.copy(), s.v.copy(), s.f_ext, s.f_int, s.f_con, s.inv_mass, s.mass,
                  s.alpha, s.free, s.dt, s._out))}
        # a whole fused step: ``repeats`` steps per call
        whole = tm(step) / repeats
    finally:
        set_threads(saved)
    us["rest_of_fused_step"] = whole - sum(us.values())
    return {"cpu_us": us, "fused_step_cpu_us": whole,
            "share": {k: v / whole for k, v in us.items()},
            "n_one_point": int(h.one_point.size), "n_selective": int(h.selective.size),
            "hexahedron_ns_per_element": {
                "one_point": 1e3 * us["hexahedra_one_point"] / max(h.one_point.size, 1),
                "selective": 1e3 * us["hexahedra_selective"] / max(h.selective.size, 1)}}


#: Rows of the fused step's partition table ``ExplicitSolver._part_b`` per kind of work.
_PART_ROWS = {"one_point": (0,), "selective": (5,), "membranes": (1,), "pressure": (2,),
              "contact": (3,), "nodes": (4,)}


def ablation_profile(tire, threads: int, steps: int = 100, rounds: int = 5) -> dict:
    """Cost of each kind of work inside the fused step itself (not the reference path's
    separate kernels): CPU and wall microseconds per step of the whole fused step, and of
    the same step with one kind's partition emptied (one-point hexahedra, selective ones,
    membranes, pressure faces, contact slots, the node phase), or all of them (``empty``:
    the parallel-region launches, barriers and the serial part). Variants alternate
    ``rounds`` times from the same state (restored before each), the fastest of each is
    kept; a kind's cost is the full step less the step without it (on a loaded machine the
    differences carry its noise: repeat and compare)."""
    from fe_backend._jit import get_threads, set_threads

    saved = get_threads()
    set_threads(threads)
    try:
        s = _solver(tire, threads)
        s.run(40 * s.dt)
        x0, v0 = s.x.copy(), s.v.copy()
        full = s._part_b.copy()
        variants = {"full": ()} | {f"no_{k}": r for k, r in _PART_ROWS.items()}
        variants["empty"] = tuple(r for rr in _PART_ROWS.values() for r in rr)
        best = {k: [float("inf"), float("inf")] for k in variants}
        for _ in range(rounds):
            for k, rows in variants.items():
                s._part_b[:] = full
                for r in rows:
                    s._part_b[r] = 0
                s.x[:] = x0
                s.v[:] = v0
                s._advance(5, float("inf"))
                c0, w0 = time.process_time(), time.perf_counter()
                s._advance(steps, float("inf"))
                best[k][0] = min(best[k][0], 1e6 * (time.process_time() - c0) / steps)
                best[k][1] = min(best[k][1], 1e6 * (time.perf_counter() - w0) / steps)
        s._part_b[:] = full
    finally:
        set_threads(saved)
    f_cpu, f_wall = best["full"]
    cost = {k[3:]: f_cpu - v[0] for k, v in best.items() if k.startswith("no_")}
    return {"threads": threads, "full_cpu_us": f_cpu, "full_wall_us": f_wall,
            "cost_cpu_us": cost, "share_cpu": {k: v / f_cpu for k, v in cost.items()},
            "empty_cpu_us": best["empty"][0], "empty_wall_us": best["empty"][1],
            "counts": {"one_point": int(tire.hexes.one_point.size),
                       "selective": int(tire.hexes.selective.size),
                       "membranes": int(tire.membranes.n_elements),
                       "pressure_faces": int(tire.pressure_faces.conn.shape[0]),
                       "contact_slots": int(full[3, -1]), "nodes": int(tire.mesh.n_nodes)}}


def thread_probe(iters: int = 100_000_000, repeats: int = 2) -> dict:
    """Are the two CPUs two cores or two hyperthreads of one? Two independent pure-compute
    items (four dependent multiply-add chains each, no memory traffic) on one and on two
    threads: two cores run them ~2x faster on two threads, two hyperthreads of one core
    ~1.0-1.3x (they share the core's floating-point units). Meaningful on an idle machine
    only (``load_average_1min`` is reported). On a loaded one, ``cpu_2_over_1`` (CPU
    seconds for the same work on 2 threads over 1) hints: ~1 when the threads do not slow
    each other (two cores), above 1 when they share a core's units."""
    import numba

    @numba.njit(parallel=True, cache=False)
    def work(n_items, n, out):
        for q in numba.prange(n_items):
            a = 1.0 + q * 1e-9
            b = 0.5
            c = 0.25
            d = 0.125
            for _ in range(n):
                a = a * 0.9999999 + 1e-7
                b = b * 0.9999998 + 2e-7
                c = c * 0.9999997 + 3e-7
                d = d * 0.9999996 + 4e-7
            out[q] = a + b + c + d

    out = np.zeros(2)
    work(2, 10, out)
    saved = numba.get_num_threads()
    best = {}
    cpu = {}
    try:
        for _ in range(repeats):
            for th in sorted({1, min(2, saved)}):
                numba.set_num_threads(th)
                t0, c0 = time.perf_counter(), time.process_time()
                work(2, iters, out)
                best[th] = min(best.get(th, float("inf")), time.perf_counter() - t0)
                cpu[th] = min(cpu.get(th, float("inf")), time.process_time() - c0)
    finally:
        numba.set_num_threads(saved)
    return {"wall_s_by_threads": best, "cpu_s_by_threads": cpu,
            "throughput_2_over_1": best[1] / best.get(2, best[1]),
            "cpu_2_over_1": cpu.get(2, cpu[1]) / cpu[1],
            "load_average_1min": os.getloadavg()[0]}


def step_cost(mesh: str, integration: str | None, steps: int, threads: int) -> dict:
    """Wall and CPU microseconds per fused solver step (``threads`` threads) on ``mesh``."""
    from fe_backend.tire.model import hlfs_tire

    tire = hlfs_tire(mesh) if integration is None else hlfs_tire(mesh, integration=integration)
    s = _solver(tire, threads)
    s.run(s.t + 20 * s.dt)
    c0 = time.process_time()
    w0 = time.perf_counter()
    s.run(s.t + steps * s.dt, output_interval_s=steps * s.dt / 4)
    return {"wall_us_per_step": 1e6 * (time.perf_counter() - w0) / steps,
            "cpu_us_per_step": 1e6 * (time.process_time() - c0) / steps,
            "n_elements": tire.n_elements}


def compare_with_baseline(tree: str, mesh: str, integration: str | None, steps: int,
                          rounds: int) -> dict:
    """Per-step cost of this tree against the package tree ``tree`` (e.g. ``git archive
    <rev> fe_backend rigidring identify | tar -x -C tree``), measured in one run: child
    processes alternate between the two trees ``rounds`` times at 1 and 2 threads, and the
    fastest of each is kept; ratios are baseline over this tree (> 1: faster now)."""
    import subprocess

    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    best = {}
    for _ in range(rounds):
        for name, path in (("baseline", os.path.abspath(tree)), ("current", here)):
            env = dict(os.environ, PYTHONPATH=path)
            cmd = [sys.executable, os.path.abspath(__file__), "--step-cost-child", mesh,
                   "--steps", str(steps)]
            if integration is not None:
                cmd += ["--integration", integration]
            out = json.loads(subprocess.run(cmd, env=env, check=True, capture_output=True,
                                            text=True, cwd="/").stdout)
            for th, r in out.items():
                b = best.setdefault(name, {}).setdefault(th, dict(r))
                for k in ("wall_us_per_step", "cpu_us_per_step"):
                    b[k] = min(b[k], r[k])
    ratio = {th: {k: best["baseline"][th][k] / best["current"][th][k]
                  for k in ("wall_us_per_step", "cpu_us_per_step")} for th in best["current"]}
    return {"baseline_tree": os.path.abspath(tree), "mesh": mesh, "integration": integration,
            "steps": steps, "rounds": rounds, "best": best, "baseline_over_current": ratio}


def rule_costs(steps: int, threads: int, repeats: int = 2) -> dict:
    """Cost of the hexahedron integration rules on the coarse mesh with lugs, in one run:
    wall time per solver step (fused, ``threads``) for each ``hlfs_tire(integration=...)``
    and its ratio to ``"one_point"``; and the hexahedron kernel alone per element, all
    elements one-point against all selective (the ``SELECTIVE_COST`` partition weight).
    The cases alternate ``repeats`` times and the fastest of each is kept (a shared machine's
    load changes during the run)."""
    from fe_backend._jit import get_threads, set_threads
    from fe_backend._kernels import fe_hex
    from fe_backend.tire.model import INTEGRATION, hlfs_tire

    solvers = {k: _solver(hlfs_tire("coarse", integration=k), threads) for k in INTEGRATION}
    best = {k: float("inf") for k in solvers}
    for s in solvers.values():
        s.run(s.t + 20 * s.dt)  # compile / warm up
    for _ in range(repeats):
        for k, s in solvers.items():
            res = s.run(s.t + steps * s.dt, output_interval_s=steps * s.dt / 4)
            best[k] = min(best[k], res.wall_s / res.steps)
    out = {k: {"us_per_step": 1e6 * v, "ratio_to_one_point": v / best["one_point"],
               "selective_hexahedra": int(solvers[k].model.element_sets[0].selective.size)}
           for k, v in best.items()}
    saved = get_threads()
    set_threads(threads)
    try:
        per = {}
        for k in ("one_point", "rubber"):
            h = solvers[k].model.element_sets[0]
            x = solvers[k].x.copy()

            def call(h=h, x=x):
                fe_hex.hex_forces(x, h.conn, h.B, h.vol0, h.hX, h.mat, h.C10, h.C01, h.K,
                                  h.kappa, h.fe, h.energy, h.jac, h.rows, h.rule_slot, h.G,
                                  h.wdet, h.one_point, h.selective)

            call()
            t_best = float("inf")
            for _ in range(5):
                t0 = time.perf_counter()
                for _ in range(20):
                    call()
                t_best = min(t_best, (time.perf_counter() - t0) / 20)
            per[k] = 1e9 * t_best / h.n_elements
    finally:
        set_threads(saved)
    out["hex_kernel_ns_per_element"] = per
    out["selective_over_one_point_per_element"] = per["rubber"] / per["one_point"]
    out["threads"] = threads
    return out


def vertical_test(tire_factory) -> dict:
    from fe_backend.rigs import VerticalStiffnessRig

    t0 = time.perf_counter()
    res = VerticalStiffnessRig().run(tire_factory())
    return {"wall_s": time.perf_counter() - t0, "k_tot_N_per_m": res["k_tot_N_per_m"],
            "steps": res["run"]["steps"], "threads": res["run"]["threads"],
            "energy_balance_error_loading_1": res["run"]["energy_balance_error_loading_1"]}


def rigid_surface_set(tire_factory) -> dict:
    """Wall time (s) of every rigid-surface rig of one condition (193 kPa; the rigs' default
    loads and settings) on a fresh tire each."""
    out = {}
    total = 0.0
    for name, rig in _rig_cases().items():
        t0 = time.perf_counter()
        res = rig.run(tire_factory())
        wall = time.perf_counter() - t0
        total += wall
        out[name] = {"wall_s": wall, "steps": res["run"]["steps"],
                     "threads": res["run"].get("threads")}
        for key in ("k_tot_N_per_m", "k_l_N_per_m", "k_cx_N_per_m"):
            if isinstance(res.get(key), float):
                out[name][key] = res[key]
        # progress on stderr (the set takes many minutes): one JSON line per rig
        print(json.dumps({name: out[name], "load_average_1min": os.getloadavg()[0]}),
              file=sys.stderr, flush=True)
    out["total_s"] = total
    return out


def _rig_cases():
    from fe_backend import rigs

    cases = {"vertical_stiffness": rigs.VerticalStiffnessRig(),
             "drum_cleat": rigs.DrumCleatRig(),
             "lateral_stiffness": rigs.LateralStiffnessRig(),
             "belt_rotational": rigs.BeltStepReleaseRig(mode="rotational"),
             "belt_translational": rigs.BeltStepReleaseRig(mode="translational"),
             "belt_camber": rigs.BeltStepReleaseRig(mode="camber")}
    if hasattr(rigs, "LongitudinalStiffnessRig"):
        cases["longitudinal_stiffness"] = rigs.LongitudinalStiffnessRig()
    return cases


def rigid_set_estimate(dt_s: float, s_per_step: float, k_vertical_N_per_m: float = 250e3,
                       k_tangential_N_per_m: float = 300e3) -> dict:
    """Estimated wall time (s) of the rigid-surface set from the rigs' default phase
    durations: inflation + settle, pressing to the load at the press speed (deflection
    ``load / k_vertical``), a tangential drive to the force at the drive speed (``force /
    k_tangential``), ramps, holds, releases and rolls; steps of ``dt_s`` at ``s_per_step``."""
    out = {}
    total_steps = 0
    for name, rig in _rig_cases().items():
        g = lambda f, d=0.0: float(getattr(rig, f, d) or 0.0)  # noqa: E731
        t = g("inflation_s") + g("settle_s")
        if hasattr(rig, "load_N") and not name.startswith("belt"):
            t += g("load_N") / k_vertical_N_per_m / g("press_speed_m_per_s", 0.25)
            t += g("blend_s", 0.01)
        drive = g("longitudinal_force_N")
        if drive and hasattr(rig, "speed_m_per_s"):
            t += drive / k_tangential_N_per_m / g("speed_m_per_s", 0.1)
        t += g("ramp_s") + g("hold_s") + g("release_s") + g("roll_s") + g("baseline_s")
        steps = int(t / dt_s)
        total_steps += steps
        out[name] = {"simulated_s": t, "steps": steps}
    out["total_steps"] = total_steps
    out["s_per_step"] = s_per_step
    out["total_s"] = total_steps * s_per_step
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300, help="solver steps timed per case "
                    "(default 300)")
    ap.add_argument("--meshes", nargs="+", default=["coarse", "standard"],
                    help="mesh presets (default: coarse standard)")
    ap.add_argument("--vertical", action="store_true",
                    help="also time one vertical-stiffness test (coarse, 193 kPa, 6 kN)")
    ap.add_argument("--rigid-set", action="store_true",
                    help="also time the whole set of rigid-surface rigs of one condition on "
                         "coarse (several minutes)")
    ap.add_argument("--rigid-set-only", action="store_true",
                    help="only the --rigid-set measurement (no per-mesh figures)")
    ap.add_argument("--rules", action="store_true",
                    help="also time each hexahedron integration choice of hlfs_tire "
                         "(one_point, lugs, tread, rubber) on coarse, as ratios per step")
    ap.add_argument("--rules-only", action="store_true",
                    help="only the --rules measurement (no per-mesh figures)")
    ap.add_argument("--profile", action="store_true",
                    help="also the per-kernel CPU profile of one step on coarse (1 thread)")
    ap.add_argument("--integration", default=None,
                    help="hlfs_tire(integration=...) of the per-mesh figures, the profile and "
                         "--baseline (default: hlfs_tire's default; the one-point figures "
                         "are added as by_mesh[...]['one_point'])")
    ap.add_argument("--baseline", metavar="TREE", default=None,
                    help="also compare the step cost with the package tree TREE (a "
                         "directory holding fe_backend, rigidring, identify of another "
                         "revision), alternating child runs in one run")
    ap.add_argument("--baseline-only", action="store_true",
                    help="only the --baseline comparison (no per-mesh figures)")
    ap.add_argument("--ablate", action="store_true",
                    help="only the fused-step profile by emptying each kind of work's "
                         "partition (coarse, --integration), on 1 and 2 threads")
    ap.add_argument("--thread-probe", action="store_true",
                    help="only the two-thread pure-compute probe (two cores or two "
                         "hyperthreads?); run it on an idle machine")
    ap.add_argument("--rounds", type=int, default=3,
                    help="alternations of --baseline (default 3)")
    ap.add_argument("--step-cost-child", metavar="MESH", default=None,
                    help=argparse.SUPPRESS)
    ap.add_argument("--omp-wait-policy", choices=("passive", "active"), default="passive",
                    help="OMP_WAIT_POLICY of the OpenMP threads unless already set in the "
                         "environment (default passive)")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", args.omp_wait_policy.upper())
    from fe_backend._jit import get_threads
    from fe_backend.tire.model import hlfs_tire

    load0 = os.getloadavg()[0]
    max_threads = get_threads()
    if args.step_cost_child:
        print(json.dumps({f"threads_{th}": step_cost(args.step_cost_child, args.integration,
                                                     args.steps, th)
                          for th in sorted({1, min(2, max_threads)})}))
        return
    if args.rules_only:
        print(json.dumps({"rules": rule_costs(args.steps, min(2, max_threads)),
                          "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
                          "load_average_1min": [load0, os.getloadavg()[0]]}, indent=2))
        return
    if args.thread_probe:
        print(json.dumps({"thread_probe": thread_probe()}, indent=2))
        return
    if args.ablate:
        tire = (hlfs_tire("coarse") if args.integration is None
                else hlfs_tire("coarse", integration=args.integration))
        print(json.dumps({"integration": tire.integration, "ablation": [
            ablation_profile(tire, th, rounds=args.rounds)
            for th in sorted({1, min(2, max_threads)})],
            "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
            "load_average_1min": [load0, os.getloadavg()[0]]}, indent=2))
        return
    if args.baseline_only:
        if not args.baseline:
            raise SystemExit("--baseline-only needs --baseline TREE")
        print(json.dumps({"baseline_comparison": compare_with_baseline(
            args.baseline, args.meshes[0], args.integration, args.steps, args.rounds),
            "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
            "load_average_1min": [load0, os.getloadavg()[0]]}, indent=2))
        return
    if args.rigid_set_only:
        rs = rigid_surface_set(lambda: hlfs_tire("coarse"))
        print(json.dumps({"rigid_surface_set": rs, "rigid_surface_set_s": rs["total_s"],
                          "numba_num_threads": max_threads,
                          "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
                          "load_average_1min": [load0, os.getloadavg()[0]]}, indent=2))
        return
    def tire_of(mesh, integration=args.integration):
        return hlfs_tire(mesh) if integration is None else hlfs_tire(mesh, integration=integration)

    by_mesh = {}
    for mesh in args.meshes:
        tire = tire_of(mesh)
        entry = {"integration": tire.integration, "n_selective_hexahedra":
                 int(tire.hexes.selective.size)}
        for th in sorted({1, min(2, max_threads)}):
            entry[f"threads_{th}"] = measure(tire, args.steps, th)
        one = entry["threads_1"]
        two = entry.get("threads_2", one)
        entry["speedup_1_to_2"] = two["element_updates_per_s"] / one["element_updates_per_s"]
        entry["speedup_1_to_2_reference_path"] = (
            two["reference_path_element_updates_per_s"]
            / one["reference_path_element_updates_per_s"])
        entry["element_updates_per_s"] = two["element_updates_per_s"]
        entry["best_element_updates_per_s"] = max(one["element_updates_per_s"],
                                                  two["element_updates_per_s"])
        if mesh == args.meshes[0]:
            entry["profile_reference_step_us"] = profile_reference_step(tire)
        if tire.integration != "one_point":
            op = tire_of(mesh, "one_point")
            entry["one_point"] = {f"threads_{th}": measure(op, args.steps, th)
                                  for th in sorted({1, min(2, max_threads)})}
            entry["one_point"]["element_updates_per_s"] = entry["one_point"][
                f"threads_{min(2, max_threads)}"]["element_updates_per_s"]
        by_mesh[mesh] = entry
    first = by_mesh[args.meshes[0]]
    out = {"element_updates_per_s": first["element_updates_per_s"],
           "speedup_1_to_2": first["speedup_1_to_2"], "by_mesh": by_mesh,
           "numba_num_threads": max_threads,
           "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
           "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(),
                       "load_average_1min_start": load0,
                       "load_average_1min_end": os.getloadavg()[0]},
           "goal_element_updates_per_s": 1.0e7, "goal_rigid_surface_set_s": 600.0}
    coarse = by_mesh.get("coarse")
    if coarse is not None:
        best = min((coarse[k] for k in coarse if k.startswith("threads_")),
                   key=lambda e: e["us_per_step"])
        out["rigid_surface_set_estimate"] = rigid_set_estimate(best["dt_s"],
                                                               1e-6 * best["us_per_step"])
    if args.profile:
        out["profile_step"] = {"default": profile_step(tire_of("coarse")),
                               "one_point": profile_step(tire_of("coarse", "one_point"))}
    if args.baseline:
        out["baseline_comparison"] = compare_with_baseline(args.baseline, args.meshes[0],
                                                           args.integration, args.steps,
                                                           args.rounds)
    if args.rules:
        out["rules"] = rule_costs(args.steps, min(2, max_threads))
    if args.vertical:
        out["vertical_stiffness_test"] = vertical_test(lambda: hlfs_tire("coarse"))
    if args.rigid_set:
        out["rigid_surface_set"] = rigid_surface_set(lambda: hlfs_tire("coarse"))
        out["rigid_surface_set_s"] = out["rigid_surface_set"]["total_s"]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

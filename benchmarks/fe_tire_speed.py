"""Speed of the explicit FE tire: element updates per second per mesh and thread count, the
1 -> 2 thread speed-up, and (``--vertical``) the wall time of one vertical-stiffness test.

Prints JSON. An "element update" is one element's internal-force evaluation within a full
solver step (hexahedra + membranes; pressure, contact, assembly and the update included in the
wall time). ``kernel_only`` times the element kernels + gather alone.

    NUMBA_NUM_THREADS=2 python benchmarks/fe_tire_speed.py [--steps 300] [--vertical]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np


def _solver(tire, threads):
    from fe_backend.tire.solver import ExplicitSolver, smooth_ramp

    model = tire.explicit_model(pressure_Pa=smooth_ramp(193e3, 0.01), alpha_all_per_s=100.0)
    return ExplicitSolver(model, threads=threads)


def measure(mesh: str, steps: int, threads: int) -> dict:
    from fe_backend._jit import set_threads
    from fe_backend.tire.model import hlfs_tire

    tire = hlfs_tire(mesh)
    solver = _solver(tire, threads)
    solver.run(20 * solver.dt)  # compile / warm up
    t_end = solver.t + steps * solver.dt
    cpu0 = time.process_time()
    res = solver.run(t_end, output_interval_s=steps * solver.dt / 4)
    cpu = time.process_time() - cpu0
    # element kernels and gather only
    set_threads(threads)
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
    return {"n_elements": tire.n_elements, "n_hexahedra": tire.hexes.n_elements,
            "n_membranes": tire.membranes.n_elements, "n_nodes": tire.mesh.n_nodes,
            "dt_s": solver.dt, "steps": res.steps, "wall_s": res.wall_s,
            "element_updates_per_s": res.element_updates_per_s,
            "cpu_s": cpu,
            # per CPU-second of all threads: independent of how busy the machine is
            "element_updates_per_cpu_s": res.element_updates / cpu,
            "kernel_only_element_updates_per_s": n * tire.n_elements / kern,
            "kernel_only_element_updates_per_cpu_s": n * tire.n_elements / kern_cpu}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300, help="solver steps timed per case")
    ap.add_argument("--meshes", nargs="+", default=["coarse", "standard"],
                    help="mesh presets (default: coarse standard)")
    ap.add_argument("--vertical", action="store_true",
                    help="also time one vertical-stiffness test (coarse, 193 kPa, 6 kN)")
    args = ap.parse_args()
    from fe_backend._jit import get_threads

    max_threads = get_threads()
    by_mesh = {}
    for mesh in args.meshes:
        entry = {}
        for th in sorted({1, min(2, max_threads)}):
            entry[f"threads_{th}"] = measure(mesh, args.steps, th)
        t1 = entry["threads_1"]["element_updates_per_s"]
        t2 = entry.get("threads_2", entry["threads_1"])["element_updates_per_s"]
        entry["speedup_1_to_2"] = t2 / t1
        entry["element_updates_per_s"] = t2
        by_mesh[mesh] = entry
    first = by_mesh[args.meshes[0]]
    out = {"element_updates_per_s": first["element_updates_per_s"],
           "speedup_1_to_2": first["speedup_1_to_2"], "by_mesh": by_mesh,
           "numba_num_threads": max_threads,
           "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(),
                       "load_average_1min": os.getloadavg()[0]},
           "goal_element_updates_per_s": 1.0e7}
    if args.vertical:
        from fe_backend.rigs import VerticalStiffnessRig
        from fe_backend.tire.model import hlfs_tire

        t0 = time.perf_counter()
        res = VerticalStiffnessRig().run(hlfs_tire("coarse"))
        out["vertical_stiffness_test"] = {
            "wall_s": time.perf_counter() - t0, "k_tot_N_per_m": res["k_tot_N_per_m"],
            "steps": res["run"]["steps"], "threads": res["run"]["threads"]}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

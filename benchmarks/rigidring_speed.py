"""Speed of the rigid-ring tire: compiled real-time scheme and RK4 vs scipy solve_ivp, as JSON.

One tire with every part active (in-plane and out-of-plane, transient longitudinal and lateral
slip, rolling resistance): rolling at 10 m/s on a flat road with a 200 N m drive torque and a
2 deg slip angle, rim free in vertical (6 kN spindle load), spin and lateral, at dt = 0.1 ms,
released from a 1 mm belt offset (so the dampers, contact and tread terms all vary).

    python benchmarks/rigidring_speed.py [--method verlet] [--t-sim-s 10] [--t-ivp-s 0.5]
                                         [--repeat 15]

``integrator`` names the timed method (default ``verlet``, the real-time scheme: one rhs
evaluation per step); ``realtime_factor`` = simulated time / wall time of its run (best of
``--repeat``, after a warm-up call that compiles or loads the cache); ``realtime_factor_cpu``
uses the process CPU time instead, which is what one otherwise idle core would give when the
machine is shared (compare ``loadavg_1min`` with ``cpu_count``). ``rk4`` holds the same figures
for the accurate RK4 path, timed interleaved with the first. ``ratio_vs_solve_ivp`` = wall
time per simulated second of solve_ivp (DOP853, rtol 1e-8, same rhs) / that of the timed run.
``max_abs_dF_z_vs_rk4_N`` compares the two compiled runs (axle-load difference over the run).
Set ``NUMBA_NUM_THREADS=1`` for a one-core figure; the kernels are serial anyway.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time

import numpy as np


def _params():
    from rigidring.model import params_from_symbols

    # HLFS 220/70B16 at 6 kN, 193 kPa on clayey loam (Sharifi 2020, ch. 6), SI
    return params_from_symbols(dict(
        m_a=30.0, m_b=37.2, I_ay=1.236, I_by=5.586, k_bx=11.7766e6, k_bz=11.7766e6,
        c_bx=1589.2, c_bz=1589.2, k_btheta=758130.0, c_btheta=17.0, k_vr=437800.0, c_vr=542.4,
        k_cx=91900.0, k_k=24300.0, R=0.42, R_e=0.329, a=0.2645, rrc=0.238, k_soil=66000.0,
        I_ax=0.739, I_bx=5.586, k_by=1.25e6, c_by=1437.0, k_bgamma=206557.0, c_bgamma=148.0,
        k_l=287913.0, c_l=962.0, k_f=27043.0, k_M=733.0, sigma=0.064, k_l_soil=914686.0))


def _time(model, method, t_sim, x0, u0, dt):
    c0 = time.process_time()
    t0 = time.perf_counter()
    sim = model.simulate(t_sim, x0, u0, dt_s=dt, stride=10, method=method)
    return time.perf_counter() - t0, time.process_time() - c0, sim


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="verlet", choices=("verlet", "rk4"),
                    help="compiled integrator to time (default verlet, the real-time scheme)")
    ap.add_argument("--t-sim-s", type=float, default=10.0, help="simulated time, compiled (s)")
    ap.add_argument("--t-ivp-s", type=float, default=0.5, help="simulated time, solve_ivp (s)")
    ap.add_argument("--dt-s", type=float, default=1e-4, help="fixed step (s), default 1e-4")
    ap.add_argument("--repeat", type=int, default=15, help="best of N compiled runs (default 15)")
    args = ap.parse_args(argv)

    from rigidring.model import RigidRingModel

    model = RigidRingModel(_params(), rim=("z", "theta", "y"))
    x0, u0 = model.steady_state(6000.0, speed_m_per_s=10.0, drive_torque_N_m=200.0,
                                psi_rad=math.radians(2.0))
    # a small vertical offset so that the run is not a trivial steady state
    x0[model.states.index("z_b_m")] += 1e-3
    methods = (args.method, "rk4" if args.method != "rk4" else "verlet")
    t0 = time.perf_counter()
    for m in methods:
        model.simulate(0.01, x0, u0, dt_s=args.dt_s, method=m)
    warmup = time.perf_counter() - t0
    res = {m: ([], []) for m in methods}
    sims = {}
    for _ in range(max(1, args.repeat)):
        for m in methods:  # interleaved, so that both see the same machine load
            wall, cpu, sims[m] = _time(model, m, args.t_sim_s, x0, u0, args.dt_s)
            res[m][0].append(wall)
            res[m][1].append(cpu)
    wall = min(res[args.method][0])
    cpu = min(res[args.method][1])
    t0 = time.perf_counter()
    ivp = model.simulate(args.t_ivp_s, x0, u0, dt_s=args.dt_s, stride=10, method="solve_ivp",
                         rtol=1e-8, atol=1e-10)
    wall_ivp = time.perf_counter() - t0
    n_steps = round(args.t_sim_s / args.dt_s)
    sim = sims[args.method]
    other = methods[1]
    out = {
        "benchmark": "rigidring_speed",
        "case": "one tire, in- and out-of-plane, transient slip, flat road, 10 m/s",
        "integrator": args.method,
        "dt_s": args.dt_s,
        "t_sim_s": args.t_sim_s,
        "wall_s": wall,
        "wall_all_s": res[args.method][0],
        "warmup_s": warmup,
        "realtime_factor": args.t_sim_s / wall,
        "realtime_factor_cpu": args.t_sim_s / cpu,
        "cpu_s": cpu,
        "ns_per_step": wall / n_steps * 1e9,
        "ns_per_step_cpu": cpu / n_steps * 1e9,
        other: {
            "realtime_factor": args.t_sim_s / min(res[other][0]),
            "realtime_factor_cpu": args.t_sim_s / min(res[other][1]),
            "ns_per_step_cpu": min(res[other][1]) / n_steps * 1e9,
        },
        "max_abs_dF_z_vs_rk4_N": float(abs(sims["verlet"]["F_axle_z_N"]
                                           - sims["rk4"]["F_axle_z_N"]).max()),
        "span_F_z_N": float(np.ptp(sims["rk4"]["F_axle_z_N"])),
        "t_ivp_s": args.t_ivp_s,
        "wall_ivp_s": wall_ivp,
        "ivp_nfev": ivp.meta.get("nfev"),
        "ratio_vs_solve_ivp": (wall_ivp / args.t_ivp_s) / (wall / args.t_sim_s),
        "final_F_z_N": float(sim["F_z_N"][-1]),
        "final_F_y_N": float(sim["F_y_N"][-1]),
        "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS"),
        "loadavg_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
    }
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()

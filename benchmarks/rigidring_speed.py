"""Speed of the rigid-ring tire: compiled RK4 vs scipy solve_ivp, printed as JSON.

One tire with every part active (in-plane and out-of-plane, transient longitudinal and lateral
slip, rolling resistance): rolling at 10 m/s on a flat road with a 200 N m drive torque and a
2 deg slip angle, rim free in vertical (6 kN spindle load), spin and lateral, at dt = 0.1 ms.

    python benchmarks/rigidring_speed.py [--t-sim-s 10] [--t-ivp-s 0.5] [--repeat 3]

``realtime_factor`` = simulated time / wall time of the compiled run (best of ``--repeat``,
after a warm-up call that compiles or loads the cache); ``realtime_factor_cpu`` uses the
process CPU time instead, which is what one otherwise idle core would give when the machine is
shared (compare ``loadavg_1min`` with ``cpu_count``). ``ratio_vs_solve_ivp`` = wall time per
simulated second of solve_ivp (DOP853, rtol 1e-8, same rhs) / that of the compiled run.
Set ``NUMBA_NUM_THREADS=1`` for a one-core figure; the kernels are serial anyway.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time


def _params():
    from rigidring.model import params_from_symbols

    # HLFS 220/70B16 at 6 kN, 193 kPa on clayey loam (Sharifi 2020, ch. 6), SI
    return params_from_symbols(dict(
        m_a=30.0, m_b=37.2, I_ay=1.236, I_by=5.586, k_bx=11.7766e6, k_bz=11.7766e6,
        c_bx=1589.2, c_bz=1589.2, k_btheta=758130.0, c_btheta=17.0, k_vr=437800.0, c_vr=542.4,
        k_cx=91900.0, k_k=24300.0, R=0.42, R_e=0.329, a=0.2645, rrc=0.238, k_soil=66000.0,
        I_ax=0.739, I_bx=5.586, k_by=1.25e6, c_by=1437.0, k_bgamma=206557.0, c_bgamma=148.0,
        k_l=287913.0, c_l=962.0, k_f=27043.0, k_M=733.0, sigma=0.064, k_l_soil=914686.0))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-sim-s", type=float, default=10.0, help="simulated time, compiled (s)")
    ap.add_argument("--t-ivp-s", type=float, default=0.5, help="simulated time, solve_ivp (s)")
    ap.add_argument("--dt-s", type=float, default=1e-4, help="RK4 step (s), default 1e-4")
    ap.add_argument("--repeat", type=int, default=3, help="best of N compiled runs")
    args = ap.parse_args(argv)

    from rigidring.model import RigidRingModel

    model = RigidRingModel(_params(), rim=("z", "theta", "y"))
    x0, u0 = model.steady_state(6000.0, speed_m_per_s=10.0, drive_torque_N_m=200.0,
                                psi_rad=math.radians(2.0))
    # a small vertical offset so that the run is not a trivial steady state
    x0[model.states.index("z_b_m")] += 1e-3
    t0 = time.perf_counter()
    model.simulate(0.01, x0, u0, dt_s=args.dt_s)
    warmup = time.perf_counter() - t0
    walls, cpus = [], []
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        c0 = time.process_time()
        sim = model.simulate(args.t_sim_s, x0, u0, dt_s=args.dt_s, stride=10)
        cpus.append(time.process_time() - c0)
        walls.append(time.perf_counter() - t0)
    wall = min(walls)
    cpu = min(cpus)
    t0 = time.perf_counter()
    ivp = model.simulate(args.t_ivp_s, x0, u0, dt_s=args.dt_s, stride=10, method="solve_ivp",
                         rtol=1e-8, atol=1e-10)
    wall_ivp = time.perf_counter() - t0
    n_steps = round(args.t_sim_s / args.dt_s)
    out = {
        "benchmark": "rigidring_speed",
        "case": "one tire, in- and out-of-plane, transient slip, flat road, 10 m/s",
        "dt_s": args.dt_s,
        "t_sim_s": args.t_sim_s,
        "wall_s": wall,
        "wall_all_s": walls,
        "warmup_s": warmup,
        "realtime_factor": args.t_sim_s / wall,
        "realtime_factor_cpu": args.t_sim_s / cpu,
        "cpu_s": cpu,
        "ns_per_step": wall / n_steps * 1e9,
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

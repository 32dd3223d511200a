"""Speed of the tractor simulation: compiled rigid-ring tire forces vs MuJoCo's own contacts.

Prints JSON:

* ``realtime_factor``: simulated time / wall time of the 4-tire tractor on soft soil
  (clayey loam, rut grid on), 1 ms step, compiled loop (``mj_step1``, tire kernel,
  ``mj_step2`` in one Numba function), one thread;
* ``overhead_vs_plain_contacts``: wall time per step of that run divided by the wall time per
  step of the same tractor with MuJoCo's cylinder-plane tire contacts on a plane
  (``mj_step(m, d, nstep)``), same step;
* per-step times (us) of every variant, including the Python-loop reference.

Every variant runs with MuJoCo's sensors off (the :class:`vehicle.sim.TractorSim` default; the
seat accelerometer costs about 6 % of a step) and, for the rigid-ring model, with MuJoCo's
collision pipeline disabled (no geom collides there).

Run: ``NUMBA_NUM_THREADS=1 python benchmarks/vehicle_speed.py [--steps N]``. Timings depend on
the machine's load; the best of ``--repeat`` runs is reported.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
import warnings


def _best(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000, help="steps per timing (default 5000)")
    ap.add_argument("--repeat", type=int, default=5, help="timings, best reported (default 5)")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    import mujoco

    from rigidring._jit import set_threads
    from vehicle.sim import TractorSim
    from vehicle.terrain import SoftSoil

    set_threads(1)
    n = args.steps
    soil = TractorSim(terrain=SoftSoil("clayey_loam", x_range_m=(-3.0, 60.0)))
    soil.place(0.0, speed_m_per_s=1.5)
    soil.set_wheel_speed(1.5)
    soil.step(200)  # compile (cached) and settle
    flat = TractorSim()
    flat.set_drive_torque(500.0)
    flat.step(200)
    plain = TractorSim(plain_contacts=True)
    plain.set_drive_torque(500.0)
    plain.step(200)
    m, d = plain.model, plain.data

    dt = soil.model.opt.timestep
    # the bare MuJoCo step of the rigid-ring model (no tire forces, no contacts)
    mb, db = soil.model, mujoco.MjData(soil.model)
    runs = {"soil": (lambda: soil.step(n), n), "flat": (lambda: flat.step(n), n),
            "python": (lambda: soil.step_python(n // 5), n // 5),
            "plain": (lambda: mujoco.mj_step(m, d, n), n),
            "bare": (lambda: mujoco.mj_step(mb, db, n), n)}
    # interleaved, so that a change of machine load hits every variant alike; best kept
    best = {k: float("inf") for k in runs}
    for _ in range(args.repeat):
        for k, (fn, steps) in runs.items():
            best[k] = min(best[k], _best(fn, 1) / steps)
    t_soil, t_flat, t_py, t_plain, t_bare = (best[k] for k in
                                             ("soil", "flat", "python", "plain", "bare"))
    result = {
        "realtime_factor": dt / t_soil,
        "overhead_vs_plain_contacts": t_soil / t_plain,
        "step_s": dt,
        "us_per_step_soft_soil_compiled": t_soil * 1e6,
        "us_per_step_flat_compiled": t_flat * 1e6,
        "us_per_step_soft_soil_python_loop": t_py * 1e6,
        "us_per_step_plain_contacts": t_plain * 1e6,
        "us_per_step_bare_mujoco_no_tire_forces": t_bare * 1e6,
        "realtime_factor_plain_contacts": dt / t_plain,
        "steps": n,
        "repeat": args.repeat,
        "numba_threads": 1,
        "sensors_evaluated": bool(not soil.model.opt.disableflags
                                  & int(mujoco.mjtDisableBit.mjDSBL_SENSOR)),
        "mujoco": mujoco.__version__,
        "cpu_count": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
        "machine": platform.machine(),
    }
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()

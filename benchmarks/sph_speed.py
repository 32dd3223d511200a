"""Speed of the SPH soil solver: particle-steps and pair interactions per second.

A box of about 50 000 particles (37 x 37 x 37 lattice, 8 % jitter) of Drucker-Prager sand
with every term on (gravity, plastic return mapping with dilatancy, Jaumann rate, Monaghan
viscosity, artificial stress, mirror walls, cached neighbour lists with a skin, sorted by
cell), float64, h/dp = 1.1 (about 38 neighbours in the support). The bed starts from its
geostatic state and is stepped without damping. Prints JSON:

    {"n_particles", "neighbours_mean", "steps", "threads", "seconds", "cpu_seconds",
     "particle_steps_per_s", "particle_steps_per_cpu_s", "pair_interactions_per_s", "neighbour_builds",
     "rebuild_s", "profile_ms_per_step": {phase: ms}, "one_thread": {...same...},
     "load_average_1min", ...}

``pair_interactions_per_s`` counts each (destination, source) pair inside the support once
per step (the force and the velocity-gradient loops both visit it). ``rebuild_s`` is the
time of one neighbour-list rebuild (sort by cell, ghosts, list with skin), which the bed
here never needs within the timed steps (it barely moves); ``profile_ms_per_step`` times
each phase of a step separately (:meth:`SPHSolver.profile`; with ``--profile``), and
``one_thread`` also has ``cpu_profile_ms_per_step``, the same in CPU time (on a shared
machine the wall-clock phases are mostly waiting for a core; the CPU-time shares are not).
``particle_steps_per_cpu_s`` divides by the process's CPU time instead of the wall time: on
one thread it is the speed the solver would have on an idle core, a figure that stays
meaningful when other jobs share the machine (compare ``load_average_1min``).

Usage: ``python benchmarks/sph_speed.py [--n-side 37] [--steps 40] [--profile]
[--vs-pysph [--pysph-python PATH]]``.

``--vs-pysph`` also runs PySPH's ``solid_mech.impact3d`` example (3-D elastic-plastic,
OpenMP) in a subprocess of the interpreter that has PySPH (this one, or ``--pysph-python``)
and prints ``ratio_vs_pysph``, the ratio of our ``pair_interactions_per_s`` at 2 threads to
PySPH's (its neighbours within the kernel's support radius, counted once per step, times
steps per second from the difference of a short and a longer run, so that compilation and
set-up cancel). Without PySPH the JSON says so in ``pysph`` and the benchmark still runs.
PySPH 1.0b2 needs NumPy < 2, so it lives in its own venv (the recipe is in the message printed
when it is missing). Measured 2026-12-24 (idle 2-core machine, ``--steps 200 --vs-pysph
--pysph-python VENV/bin/python``): ours 73.2 M pair interactions/s (1.90 M particle-steps/s,
38.5 neighbours), PySPH impact3d 6.83 M (36 962 particles, 173 neighbours, 0.94 s per step):
``ratio_vs_pysph`` 10.7. The same machine on 24-25 Dec 2026 (idle, ``--steps 100``): 2.24 M
particle-steps/s at 2 threads, 1.18 M at 1 (22:17 UTC); two hours later 1.58-1.78 M and
1.0-1.03 M, and with ``--steps 200 --vs-pysph`` 1.77 M (68.3 M pairs/s) against PySPH's
7.24 M pairs/s: ``ratio_vs_pysph`` 9.4. The host's speed drifts by 20 % on one thread, so
the 2 M goal holds on a fast hour only.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np


def _solver(n_side: int, h_ratio: float):
    from fe_backend.soil import Box, SoilCard, SPHSettings, SPHSolver, lattice_block

    dp = 0.01
    card = SoilCard.from_young(1500.0, 5e6, 0.3, 1e3, math.radians(30.0), math.radians(5.0))
    size = n_side * dp
    parts = lattice_block((0, 0, 0), (size, size, size), dp, card.density, jitter=0.08,
                          seed=1)
    box = Box((0, 0, 0), (size, size, 1.2 * size))
    settings = SPHSettings(spacing=dp, h_ratio=h_ratio, artificial_stress=0.5,
                           alpha_viscosity=0.1, plastic=True)
    s = SPHSolver(card, parts, box, settings)
    s.set_geostatic()
    return s


def _measure(n_side: int, steps: int, threads: int, h_ratio: float, profile: bool) -> dict:
    from rigidring._jit import set_threads

    set_threads(threads)
    s = _solver(n_side, h_ratio)
    s.run(3)  # compile and warm up
    builds0 = s.neighbours.builds
    t0 = time.perf_counter()
    c0 = time.process_time()
    s.run(steps)
    elapsed = time.perf_counter() - t0
    cpu = time.process_time() - c0
    nb = s.neighbour_counts()
    out = {
        "threads": threads,
        "n_particles": int(s.n),
        "n_ghosts": int(s.n_ghost),
        "steps": steps,
        "seconds": elapsed,
        "cpu_seconds": cpu,
        "neighbours_mean": float(nb.mean()),
        "particle_steps_per_s": s.n * steps / elapsed,
        "pair_interactions_per_s": float(nb.sum()) * steps / elapsed,
        "particle_steps_per_cpu_s": s.n * steps / cpu,
        "neighbour_builds": int(s.neighbours.builds - builds0),
        "load_average_1min": round(os.getloadavg()[0], 2),
    }
    t0 = time.perf_counter()
    s._rebuild()
    out["rebuild_s"] = time.perf_counter() - t0
    if profile:
        k = max(5, steps // 2)
        times = s.profile(k)
        out["profile_ms_per_step"] = {name: round(1e3 * v / k, 3) for name, v in times.items()
                                      if name != "rebuilds"}
        if threads == 1:
            cpu = s.profile(k, clock="cpu")
            out["cpu_profile_ms_per_step"] = {name: round(1e3 * v / k, 3)
                                              for name, v in cpu.items() if name != "rebuilds"}
    return out


# Run by PySPH's interpreter: the example for --max-steps N, then its neighbour count.
_PYSPH_DRIVER = r"""
import json, sys, time
out_dir, steps = sys.argv[1], int(sys.argv[2])
from pysph.examples.solid_mech import impact3d as ex
app = ex.Impact(output_dir=out_dir)
t0 = time.perf_counter()
app.run(["--openmp", "--disable-output", "--max-steps", str(steps), "-d", out_dir])
seconds = time.perf_counter() - t0
from pysph.base.nnps import LinkedListNNPS
from cyarray.carray import UIntArray
pas = app.particles
nnps = LinkedListNNPS(dim=3, particles=pas, radius_scale=app.solver.kernel.radius_scale)
nbrs = UIntArray()
pairs = 0
n = 0
for d in range(len(pas)):
    n += pas[d].get_number_of_particles()
    for s in range(len(pas)):
        for i in range(pas[d].get_number_of_particles()):
            nnps.get_nearest_particles(s, d, i, nbrs)
            pairs += nbrs.length - (1 if s == d else 0)
print(json.dumps({"seconds": seconds, "pairs": pairs, "n_particles": n}))
"""


def _pysph_python(explicit: str | None) -> tuple[str | None, str]:
    """The interpreter that has PySPH, or None and the reason."""
    candidates = [explicit] if explicit else [sys.executable]
    for py in candidates:
        res = subprocess.run([py, "-c", "import pysph; print(pysph.__version__)"],
                             capture_output=True, text=True)
        if res.returncode == 0:
            return py, res.stdout.strip()
    return None, ("PySPH is not importable from " + ", ".join(candidates) + ": install "
                  "PySPH 1.0b2 (it builds from source against NumPy < 2: its extensions do "
                  "not compile against NumPy 2; in a separate venv: pip install 'numpy<2' "
                  "'cython<3.1' mako setuptools wheel, then pip install --no-build-isolation "
                  "cyarray compyle, then pip install --no-build-isolation pysph==1.0b2) and "
                  "pass --pysph-python VENV/bin/python; ratio_vs_pysph not computed")


def _pysph_rate(python: str, steps: int, threads: int) -> dict:
    """PySPH impact3d: pair interactions per second from a short and a long run."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        driver = os.path.join(tmp, "driver.py")
        with open(driver, "w") as f:
            f.write(_PYSPH_DRIVER)
        for k in (5, 5 + steps):
            res = subprocess.run([python, driver, os.path.join(tmp, f"out{k}"), str(k)],
                                 capture_output=True, text=True, env=env)
            if res.returncode != 0:
                raise RuntimeError("PySPH impact3d failed: " + res.stderr[-2000:])
            runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
    seconds = runs[1]["seconds"] - runs[0]["seconds"]
    pairs = runs[0]["pairs"]
    return {"example": "solid_mech.impact3d", "threads": threads, "steps": steps,
            "seconds": seconds, "n_particles": runs[0]["n_particles"],
            "neighbours_mean": pairs / runs[0]["n_particles"],
            "particle_steps_per_s": runs[0]["n_particles"] * steps / seconds,
            "pair_interactions_per_s": pairs * steps / seconds}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-side", type=int, default=37,
                        help="particles per box edge (default 37: 50 653 particles)")
    parser.add_argument("--steps", type=int, default=40, help="timed steps (default 40)")
    parser.add_argument("--h-ratio", type=float, default=1.1,
                        help="smoothing length / spacing (1; default 1.1)")
    parser.add_argument("--profile", action="store_true",
                        help="also time each phase of a step (ms per step)")
    parser.add_argument("--vs-pysph", action="store_true",
                        help="also run PySPH's solid_mech.impact3d if PySPH is installed")
    parser.add_argument("--pysph-python", default=None,
                        help="interpreter with PySPH (default: this one)")
    args = parser.parse_args(argv)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    result = _measure(args.n_side, args.steps, threads, args.h_ratio, args.profile)
    result["one_thread"] = _measure(args.n_side, args.steps, 1, args.h_ratio, args.profile)
    result["dtype"] = "float64"
    result["goal_particle_steps_per_s"] = 2.0e6
    if args.vs_pysph:
        python, info = _pysph_python(args.pysph_python)
        if python is None:
            result["pysph"] = {"available": False, "reason": info}
            print("sph_speed: " + info, file=sys.stderr)
        else:
            rate = _pysph_rate(python, args.steps, threads)
            rate.update(available=True, version=info)
            result["pysph"] = rate
            result["ratio_vs_pysph"] = (result["pair_interactions_per_s"]
                                        / rate["pair_interactions_per_s"])
    result["load_average_1min"] = float(np.round(os.getloadavg()[0], 2))
    json.dump(result, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

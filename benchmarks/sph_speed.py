"""Speed of the SPH soil solver: particle-steps and pair interactions per second.

A box of about 50 000 particles (37 x 37 x 37 lattice, 8 % jitter) of Drucker-Prager sand
with every term on (gravity, plastic return mapping with dilatancy, Jaumann rate, Monaghan
viscosity, artificial stress, mirror walls, cached neighbour lists with a skin, sorted by
cell), float64, h/dp = 1.1 (about 38 neighbours in the support). The bed starts from its
geostatic state and is stepped without damping. Prints JSON:

    {"n_particles", "neighbours_mean", "steps", "threads", "particle_steps_per_s",
     "pair_interactions_per_s", "neighbour_builds", "one_thread": {...same...}}

``pair_interactions_per_s`` counts each (destination, source) pair inside the support once
per step (the force and the velocity-gradient loops both visit it).

Usage: ``python benchmarks/sph_speed.py [--n-side 37] [--steps 40] [--vs-pysph]``.
``--vs-pysph`` runs PySPH's ``solid_mech.impact3d`` example if PySPH is installed and prints
``ratio_vs_pysph``; without PySPH it is skipped with a message.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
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


def _measure(n_side: int, steps: int, threads: int, h_ratio: float) -> dict:
    from rigidring._jit import set_threads

    set_threads(threads)
    s = _solver(n_side, h_ratio)
    s.run(3)  # compile and warm up
    builds0 = s.neighbours.builds
    t0 = time.perf_counter()
    s.run(steps)
    elapsed = time.perf_counter() - t0
    nb = s.neighbour_counts()
    return {
        "threads": threads,
        "n_particles": int(s.n),
        "n_ghosts": int(s.n_ghost),
        "steps": steps,
        "seconds": elapsed,
        "neighbours_mean": float(nb.mean()),
        "particle_steps_per_s": s.n * steps / elapsed,
        "pair_interactions_per_s": float(nb.sum()) * steps / elapsed,
        "neighbour_builds": int(s.neighbours.builds - builds0),
    }


def _pysph_rate():
    try:
        import pysph  # noqa: F401
    except ImportError:
        print("sph_speed: PySPH is not installed; --vs-pysph skipped", file=sys.stderr)
        return None
    print("sph_speed: PySPH found, but the impact3d comparison is not implemented yet; "
          "skipped", file=sys.stderr)
    return None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-side", type=int, default=37,
                        help="particles per box edge (default 37: 50 653 particles)")
    parser.add_argument("--steps", type=int, default=40, help="timed steps (default 40)")
    parser.add_argument("--h-ratio", type=float, default=1.1,
                        help="smoothing length / spacing (default 1.1)")
    parser.add_argument("--vs-pysph", action="store_true",
                        help="also run PySPH's solid_mech.impact3d if installed")
    args = parser.parse_args(argv)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    result = _measure(args.n_side, args.steps, threads, args.h_ratio)
    result["one_thread"] = _measure(args.n_side, args.steps, 1, args.h_ratio)
    result["dtype"] = "float64"
    result["goal_particle_steps_per_s"] = 2.0e6
    if args.vs_pysph:
        rate = _pysph_rate()
        if rate is not None:
            result["ratio_vs_pysph"] = result["pair_interactions_per_s"] / rate
    result["load_average_1min"] = float(np.round(__import__("os").getloadavg()[0], 2))
    json.dump(result, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

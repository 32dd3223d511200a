"""A soil column settling under its own weight in the SPH solver (Drucker-Prager sand).

Run: ``python examples/sph_column.py``. Prints, per layer, the settled vertical stress against
rho g depth and the lateral stress ratio against Jaky's K0 = 1 - sin(phi).
``result()`` returns the worst relative errors (checked by tests/fe_backend/soil).
"""

from __future__ import annotations

import math

import numpy as np

from fe_backend.soil import Box, SoilCard, SPHSettings, SPHSolver, lattice_block

SPACING = 0.02  # m
HEIGHT = 0.3  # m


def run():
    """Settled solver of a 80 x 80 x 300 mm sand column (phi 30 deg, E 5 MPa, nu 0.3)."""
    card = SoilCard.from_young(1500.0, 5e6, 0.3, 0.0, math.radians(30.0), name="sand")
    parts = lattice_block((0, 0, 0), (0.08, 0.08, HEIGHT), SPACING, card.density)
    solver = SPHSolver(card, parts, Box((0, 0, 0), (0.08, 0.08, 0.4)),
                       SPHSettings(spacing=SPACING, cfl=0.3))
    solver.set_geostatic()
    solver.settle(0.1)
    return solver


def profile(solver):
    """Rows (depth m, sigma_zz Pa, sigma_xx Pa) per particle layer, top layer last."""
    n = solver.n
    layer = np.round(solver.x[:n, 2] / SPACING - 0.5).astype(int)
    rows = []
    for k in range(layer.max() + 1):
        sel = layer == k
        rows.append((HEIGHT - (k + 0.5) * SPACING, solver.sigma[:n, 2][sel].mean(),
                     solver.sigma[:n, 0][sel].mean()))
    return np.array(rows)


def result() -> dict:
    """Worst relative errors below the top two layers: sigma_v vs rho g depth, K0 vs Jaky."""
    solver = run()
    rows = profile(solver)[:-2]
    analytic = -solver.card.density * 9.81 * rows[:, 0]
    return {"sigma_v_rel_error_1": float(np.abs(rows[:, 1] / analytic - 1).max()),
            "k0_rel_error_1": float(np.abs(rows[:, 2] / rows[:, 1] / solver.card.k0_jaky
                                           - 1).max())}


if __name__ == "__main__":
    s = run()
    for depth, szz, sxx in profile(s):
        print(f"depth {depth * 1e3:6.1f} mm  sigma_v {szz / 1e3:8.3f} kPa  "
              f"(rho g z {-s.card.density * 9.81 * depth / 1e3:8.3f})  K = {sxx / szz:.4f}")
    print(result())

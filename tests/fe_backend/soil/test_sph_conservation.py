"""Conservation of mass and linear momentum by the SPH soil.

Soil-soil pair forces are antisymmetric (symmetric bracket, grad_i W_ij = -grad_j W_ji), so
sum_i m_i dv_i/dt = sum_i m_i g + F_wall, and with symplectic Euler
P^{n} - P^0 = sum_steps dt (M g + F_wall) exactly up to round-off. Mass is carried by
particles that are never created or destroyed.
"""

import math

import numpy as np

from fe_backend.soil.box import Box, FACES
from fe_backend.soil.materials import SoilCard
from fe_backend.soil.particles import lattice_block
from fe_backend.soil.solver import SPHSettings, SPHSolver


def _card():
    return SoilCard.from_young(1500.0, 3e6, 0.3, 1e3, math.radians(30.0), math.radians(5.0))


def _random_state(parts, seed):
    rng = np.random.default_rng(seed)
    parts.v[:] = rng.normal(scale=0.2, size=parts.v.shape)
    parts.sigma[:] = rng.normal(scale=2e3, size=parts.sigma.shape)
    return parts


def test_closed_box_mass_exact_and_momentum_balance_to_round_off():
    """Closed box (all six faces walls, two no-slip), gravity, plasticity, viscosity and
    artificial stress on, random velocities and stresses: after 150 steps the mass is
    bit-identical, no particle left the box, and |P - P0 - (M g t + wall impulse)| is below
    1e-12 of the momentum scale sum m |v|."""
    card = _card()
    dp = 0.02
    parts = _random_state(lattice_block((0, 0, 0), (0.12, 0.1, 0.1), dp, card.density,
                                        jitter=0.1, seed=1), 2)
    box = Box((0, 0, 0), (0.12, 0.1, 0.12), open_faces=(), noslip_faces=("x-", "y+"))
    s = SPHSolver(card, parts, box, SPHSettings(spacing=dp, artificial_stress=0.5))
    mass0 = s.m[: s.n].sum()
    p0 = s.momentum()
    s.run(150)
    n = s.n
    assert s.m[:n].sum() == mass0
    assert np.all(s.x[:n] > -0.5 * dp) and np.all(s.x[:n] < np.array(box.hi) + 0.5 * dp)
    expected = p0 + mass0 * s.gravity * s.t + s.wall_impulse
    scale = (s.m[:n, None] * np.abs(s.v[:n])).sum()
    assert np.abs(s.momentum() - expected).max() < 1e-12 * scale
    # the walls did act (the check is not vacuous)
    assert np.abs(s.wall_impulse).max() > 1e3 * np.abs(s.momentum() - expected).max()


def test_free_cluster_conserves_momentum_to_round_off():
    """No walls, no gravity: total momentum stays at its initial value to 1e-13 of
    sum m |v| over 100 steps."""
    card = _card()
    dp = 0.02
    parts = _random_state(lattice_block((0, 0, 0), (0.1, 0.1, 0.1), dp, card.density,
                                        jitter=0.1, seed=4), 5)
    box = Box((-0.2, -0.2, -0.2), (0.3, 0.3, 0.3), open_faces=FACES)
    s = SPHSolver(card, parts, box, SPHSettings(spacing=dp, gravity=(0, 0, 0)))
    p0 = s.momentum()
    s.run(100)
    assert s.n_ghost == 0
    scale = (s.m[:, None] * np.abs(s.v)).sum()
    assert np.abs(s.momentum() - p0).max() < 1e-13 * scale

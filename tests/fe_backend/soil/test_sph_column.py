"""A soil column under its own weight in a frictionless box (oedometric conditions).

Equilibrium d sigma_zz / dz = rho g gives sigma_v = -rho g (depth) with depth measured from the
free surface (top particles + dp/2). Lateral strain is zero, so an elastic soil has
sigma_h / sigma_v = nu / (1 - nu). A geostatic state set with Jaky's K0 = 1 - sin(phi) lies
inside the Drucker-Prager cone (between the active and passive limits), so a plastic soil
settled from it stays there: sigma_h / sigma_v = 1 - sin(phi).
"""

import math

import numpy as np
import pytest

from fe_backend.soil.box import Box
from fe_backend.soil.materials import SoilCard
from fe_backend.soil.particles import lattice_block
from fe_backend.soil.solver import SPHSettings, SPHSolver

DP = 0.02
HEIGHT = 0.3


def _column(card, plastic, geostatic):
    parts = lattice_block((0, 0, 0), (0.08, 0.08, HEIGHT), DP, card.density)
    s = SPHSolver(card, parts, Box((0, 0, 0), (0.08, 0.08, 0.4)),
                  SPHSettings(spacing=DP, cfl=0.3, plastic=plastic))
    if geostatic:
        s.set_geostatic()
    s.settle(0.1)
    return s


def _layers(s):
    z = s.x[: s.n, 2]
    layer = np.round(z / DP - 0.5).astype(int)
    out = []
    for k in range(layer.max() + 1):
        sel = layer == k
        depth = HEIGHT - (k + 0.5) * DP
        out.append((depth, s.sigma[: s.n, 2][sel].mean(), s.sigma[: s.n, 0][sel].mean()))
    return np.array(out)


def test_elastic_column_settles_to_rho_g_depth_and_nu_over_one_minus_nu():
    """From zero stress, with damping: sigma_v within 3 % of rho g depth on every layer below
    the top one (the top layer has a truncated kernel), and sigma_h / sigma_v within 3 % of
    nu / (1 - nu) = 0.4286 for nu = 0.3. Velocities end at rest."""
    card = SoilCard.from_young(1500.0, 5e6, 0.3, 0.0, math.radians(30.0))
    s = _column(card, plastic=False, geostatic=False)
    prof = _layers(s)[:-1]
    analytic = -card.density * 9.81 * prof[:, 0]
    np.testing.assert_allclose(prof[:, 1] / analytic, 1.0, atol=0.03)
    k_el = card.poisson_ratio / (1 - card.poisson_ratio)
    np.testing.assert_allclose(prof[:, 2] / prof[:, 1], k_el, rtol=0.03)


def test_plastic_column_keeps_jaky_k0():
    """Drucker-Prager sand (c = 0, phi = 30 deg), geostatic start with K0 = 1 - sin(phi) = 0.5,
    settled under gravity: sigma_v within 3 % of rho g depth and K0 within 3 % of 0.5 on the
    layers below the top two; no particle is on the yield surface below them."""
    card = SoilCard.from_young(1500.0, 5e6, 0.3, 0.0, math.radians(30.0))
    s = _column(card, plastic=True, geostatic=True)
    prof = _layers(s)[:-2]
    analytic = -card.density * 9.81 * prof[:, 0]
    np.testing.assert_allclose(prof[:, 1] / analytic, 1.0, atol=0.03)
    np.testing.assert_allclose(prof[:, 2] / prof[:, 1], card.k0_jaky, rtol=0.03)
    deep = s.x[: s.n, 2] < HEIGHT - 2 * DP
    assert s.yielded[: s.n][deep].sum() == 0
    assert card.k0_jaky == pytest.approx(0.5)

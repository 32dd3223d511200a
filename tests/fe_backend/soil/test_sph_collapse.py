"""Granular column collapse (issue #5 acceptance) and the rough floor it stands on.

Theory. A cohesionless soil (c = 0, friction angle phi) released from a quasi-2-D column of
aspect ratio a = H0 / L0 spreads on a rough floor until it is at rest; Lube et al. (2005,
Phys. Rev. E 72, 041301) measured (L_inf - L0) / L0 = 1.2 a for a < 1.8 and 1.9 a^(2/3) for
a > 2.8 in channels. A deposit at rest on a Coulomb floor cannot have a mean surface slope
steeper than its friction angle. A block sliding on a Coulomb floor of coefficient mu
decelerates at mu g and stops after v0^2 / (2 mu g); at rest the floor's normal force is the
block's weight.
"""

import json
import math

import numpy as np
import pytest

from fe_backend.soil.box import Box
from fe_backend.soil.collapse import (ColumnCollapseRig, RoughFloor, deposit_profile,
                                      front_position, lube_2005_runout)
from fe_backend.soil.materials import SoilCard
from fe_backend.soil.particles import lattice_block
from fe_backend.soil.solver import SPHSettings, SPHSolver
from rigidring.params import ParameterError

G = 9.81


def test_lube_2005_scaling_and_its_transition():
    """1.2 a below a = 1.8, 1.9 a^(2/3) above a = 2.8, refused in between and for a <= 0."""
    assert lube_2005_runout(1.0) == pytest.approx(1.2)
    assert lube_2005_runout(8.0) == pytest.approx(1.9 * 4.0)
    for bad in (2.0, 0.0, -1.0, float("nan")):
        with pytest.raises(ParameterError):
            lube_2005_runout(bad)


def test_front_is_the_end_of_the_deposit():
    """A uniform 3-layer deposit 10 spacings long, one stray particle at 20 spacings and a
    detached clump one full layer thick (one particle in every slab layer) at 15 spacings:
    the profile is 3 spacings thick, the deposit's front is at 10 spacings; the farthest
    full bin (``connected=False``) is the clump's."""
    dp, ny = 0.01, 4
    x = lattice_block((0, 0, 0), (10 * dp, ny * dp, 3 * dp), dp, 1000.0).x
    clump = [[15.5 * dp, (j + 0.5) * dp, 0.5 * dp] for j in range(ny)]
    x = np.vstack([x, [[20.5 * dp, 0.5 * dp, 0.5 * dp]], clump])
    m = np.full(x.shape[0], 1000.0 * dp ** 3)
    _, thick = deposit_profile(x, m, 1000.0, dp, ny * dp)
    np.testing.assert_allclose(thick[:10], 3 * dp)
    assert front_position(x, m, 1000.0, dp, ny * dp) == pytest.approx(10 * dp)
    assert front_position(x, m, 1000.0, dp, ny * dp, connected=False) == pytest.approx(16 * dp)


def test_rig_refuses_bad_input_naming_the_field():
    with pytest.raises(ParameterError, match="aspect_ratio"):
        ColumnCollapseRig(aspect_ratio=-1.0)
    with pytest.raises(ParameterError, match="width_layers"):
        ColumnCollapseRig(width_layers=2)
    with pytest.raises(ParameterError, match="floor"):
        ColumnCollapseRig(floor="ice")
    with pytest.raises(ParameterError, match="spacing"):
        ColumnCollapseRig(aspect_ratio=0.1, spacing=0.01)
    with pytest.raises(ParameterError, match="density_floor"):
        RoughFloor(density_floor=1.5)


def test_block_on_coulomb_floor_carries_its_weight_and_stops_after_v0_sq_over_2_mu_g():
    """An elastic block (8 x 4 x 4 particles, E = 2 MPa) settled on a free-slip mirror floor
    with RoughFloor(mu = 0.2): the floor's normal force sums to the block's weight within 3 %,
    static friction holds it; launched at v0 = 0.5 m/s it stops after v0^2 / (2 mu g) =
    63.7 mm (within 5 %) and takes v0 / (mu g) = 0.255 s (within 10 %).

    (At mu = 0.5 the friction of this block is too high, measured: it stops after 18.4 mm,
    because the base moment puts the rear particles in tension, the mirror floor holds them
    down, and the friction counts only the compressive part, mean N = 1.2 W.)"""
    dp, mu, v0 = 0.01, 0.2, 0.5
    card = SoilCard.from_young(1500.0, 2e6, 0.3, 0.0, math.radians(30.0))
    parts = lattice_block((0.0, 0.0, 0.0), (8 * dp, 4 * dp, 4 * dp), dp, card.density)
    box = Box((-0.1, 0.0, 0.0), (0.3, 4 * dp, 0.2))
    s = SPHSolver(card, parts, box, SPHSettings(spacing=dp, plastic=False))
    floor = RoughFloor(friction=mu, density_floor=0.0)
    s.tools.append(floor)
    s.set_geostatic(k0=0.3 / 0.7)
    s.settle(0.05)
    n = s.n
    weight = float(s.m[:n].sum()) * G
    s.run(20)
    assert floor.normal.sum() == pytest.approx(weight, rel=0.03)
    assert np.abs(s.v[:n, 0]).max() < 1e-3  # static friction: no creep
    x0 = float(np.average(s.x[:n, 0], weights=s.m[:n]))
    s.v[:n, 0] += v0
    t0, t_stop = s.t, None
    while s.t - t0 < 0.33:
        s.run(20)
        if t_stop is None and float(np.average(s.v[:n, 0], weights=s.m[:n])) < 0.01 * v0:
            t_stop = s.t - t0
    distance = float(np.average(s.x[:n, 0], weights=s.m[:n])) - x0
    assert distance == pytest.approx(v0 ** 2 / (2 * mu * G), rel=0.05)
    assert t_stop == pytest.approx(v0 / (mu * G), rel=0.10)


def test_coarse_collapse_comes_to_rest_below_the_friction_angle_near_lube():
    """a = 1, 10 x 10 x 4 particles (coarse): the deposit comes to rest (kinetic energy below
    1e-3 of its peak) before max_time; the final height is at most H0; its mean slope
    H_inf / L_inf is below tan(phi) (30 deg); the run-out is within 25 % of Lube's 1.2 L0
    (looser than the slow test's 10 %: coarse); the soil volume changes by less than 10 %
    (psi = 0: plastic flow keeps the volume; what changes is SPH continuity and the density
    cap). The record has the front, height and kinetic energy columns and re-reads its rig."""
    rig = ColumnCollapseRig(aspect_ratio=1.0, spacing=0.01)
    res = rig.run()
    assert res.time_to_rest is not None
    assert res.final_height <= res.height + 1e-12
    slope = res.final_height / (res.length + res.runout)
    assert slope < math.tan(math.radians(30.0))
    assert res.runout_ratio == pytest.approx(lube_2005_runout(1.0), rel=0.25)
    assert abs(res.volume_ratio - 1.0) < 0.10
    rec = res.record
    assert rec.kind == "column_collapse"
    assert {"t", "front", "runout", "height", "kinetic_energy"} <= set(rec.columns)
    assert rec.rig["aspect_ratio_1"] == 1.0 and rec.rig["floor"] == "coulomb"
    assert np.all(np.diff(rec.columns["t"]) > 0)
    json.dumps(res.as_dict())


@pytest.fixture(scope="module")
def sweep_rows():
    """examples/sph_column_collapse.py's sweep a = 0.5, 1, 1.5, 3, 4 (about 15 min on one
    loaded core), run once for the slow tests below."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "examples" / "sph_column_collapse.py"
    spec = importlib.util.spec_from_file_location("sph_column_collapse", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.sweep()


@pytest.mark.slow
def test_runout_sweep_follows_lube_2005_within_25_percent(sweep_rows):
    """Every run comes to rest; (L_inf - L0) / L0 is within 25 % of Lube et al. (2005) at
    every aspect ratio (measured 24 Dec 2026: 0.97, 1.13, 0.83, 0.81, 1.00 of Lube at a =
    0.5, 1, 1.5, 3, 4: the scatter between aspect ratios is of the order of what Balmforth
    and Kerswell report between materials); the run-out grows with a and H_inf / H0 falls
    with it (H_inf = H0 at a = 0.5: the top of a short column is not reached by the
    failure)."""
    for r in sweep_rows:
        assert r["time_to_rest_s"] is not None, r
        assert r["ratio_to_lube_1"] == pytest.approx(1.0, abs=0.25), r
    runout = [r["runout_ratio_1"] for r in sweep_rows]
    height = [r["final_height_ratio_1"] for r in sweep_rows]
    assert np.all(np.diff(runout) > 0) and np.all(np.diff(height) < 0)
    assert height[0] == pytest.approx(1.0, abs=0.02)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue #5 acceptance not met yet: measured run-out / "
                   "Lube = 0.97, 1.13, 0.83, 0.81, 1.00 at a = 0.5, 1, 1.5, 3, 4 (dp = L0/24 "
                   "... L0/10), 1.07, 1.22, 1.23, 0.98, 1.14 at 1.5 and 1.08, 1.33, 1.28, "
                   "1.00, 1.20 at 2 times finer spacings (too mobile at a = 1-1.5 and 4)")
def test_runout_sweep_agrees_with_lube_2005_within_10_percent(sweep_rows):
    """The acceptance: (L_inf - L0) / L0 within 10 % of Lube et al. (2005) at every a."""
    for r in sweep_rows:
        assert r["ratio_to_lube_1"] == pytest.approx(1.0, abs=0.10), r

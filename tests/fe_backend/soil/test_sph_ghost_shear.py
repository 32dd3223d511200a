"""Mirror ghosts at a free-slip face reflect the stress (R sigma R: the shear components with
one index normal to the face change sign, so the face carries no shear traction); at a no-slip
face the velocity is extended antisymmetrically (v_g = -v), the shear strain rate across the
face is symmetric and so is the shear stress: the ghost keeps its parent's shear, which is
what lets a rough floor hold the soil back (the bug that made the granular column slide to
the end of the channel, fe_backend.soil.collapse remedy 1)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend._kernels import sph_boundary as kb


@pytest.mark.parametrize("noslip", [False, True])
def test_floor_ghost_shear_sign(noslip):
    lo = np.zeros(3)
    hi = np.ones(3)
    wall = np.array([0, 0, 1], dtype=np.int64)
    no_wall = np.zeros(3, dtype=np.int64)
    x = np.array([[0.5, 0.5, 0.01]])
    parent, code = kb.make_ghosts(x, 1, lo, hi, wall, no_wall, 0.05)
    assert parent.shape == (1,)
    n_all = 2
    xa = np.zeros((n_all, 3))
    xa[0] = x[0]
    v = np.zeros((n_all, 3))
    v[0] = [0.3, -0.2, 0.1]
    m = np.ones(n_all)
    rho = np.full(n_all, 1500.0)
    sigma = np.zeros((n_all, 6))
    sigma[0] = [-1e3, -2e3, -3e3, 40.0, 50.0, 60.0]  # xx yy zz xy xz yz
    flag = np.array([0, 0, 1 if noslip else 0], dtype=np.int64)
    kb.update_ghosts(1, parent, code, xa, v, m, rho, sigma, lo, hi, flag, no_wall,
                     np.zeros(3))
    g = sigma[1]
    assert xa[1, 2] == pytest.approx(-0.01)
    assert g[3] == 40.0  # xy: no index z, never flipped
    sign = 1.0 if noslip else -1.0
    assert g[4] == sign * 50.0 and g[5] == sign * 60.0
    if noslip:
        assert np.array_equal(v[1], -v[0])
    else:
        assert np.array_equal(v[1], [0.3, -0.2, -0.1])


def _full_ghosts(x, lo, hi, wall_lo, wall_hi, reach):
    """Every mirror image (faces, edges, corner; per axis through the low or the high face)
    of every particle closer than ``reach`` to the faces involved: the rule before the
    per-face reach, in NumPy."""
    import itertools
    out = {}
    for i, p in enumerate(x):
        options = []
        for a in range(3):
            opt = [0]
            if wall_lo[a] and p[a] - lo[a] < reach:
                opt.append(1)
            if wall_hi[a] and hi[a] - p[a] < reach:
                opt.append(2)
            options.append(opt)
        for digits in itertools.product(*options):
            if not any(digits):
                continue
            g = p.copy()
            code = 0
            for a, d in enumerate(digits):
                if d:
                    g[a] = 2.0 * (lo[a] if d == 1 else hi[a]) - p[a]
                    code += d * 3 ** a
            out[(i, code)] = g
    return out


def _jittered_lattice(seed, dp, counts):
    """Lattice of ``counts`` particles (spacing ``dp``, from the origin) jittered by 10 % of
    the spacing, and the search radius 2 h + skin (h = 1.2 dp, skin 0.3 dp)."""
    rng = np.random.default_rng(seed)
    axes = [(np.arange(n) + 0.5) * dp for n in counts]
    grid = np.meshgrid(*axes, indexing="ij")
    x = np.column_stack([a.ravel() for a in grid])
    x += rng.uniform(-0.1, 0.1, x.shape) * dp
    return x, 2 * 1.2 * dp + 0.3 * dp


def test_thin_box_mirrors_through_both_faces():
    """In a slab three spacings thin (h = 1.2 dp, reach 2.7 dp) the middle particles are
    near both side walls: every image of the full rule within the search radius of a soil
    particle is made, among them mirrors through the low and through the high face of the
    same particle (missing the far one made a 4-layer collapse slab's walls asymmetric)."""
    dp = 0.01
    x, reach = _jittered_lattice(5, dp, (8, 3, 4))
    lo, hi = np.zeros(3), np.array([8 * dp, 3 * dp, 1.0])
    wall_lo = np.array([1, 1, 1], dtype=np.int64)
    wall_hi = np.array([1, 1, 0], dtype=np.int64)
    parent, code = kb.make_ghosts(x, x.shape[0], lo, hi, wall_lo, wall_hi, reach)
    made = set(zip(parent.tolist(), code.tolist()))
    full = _full_ghosts(x, lo, hi, wall_lo, wall_hi, reach)
    assert made <= set(full)
    for key, gpos in full.items():
        if np.sqrt(((x - gpos) ** 2).sum(axis=1)).min() < reach - 0.3 * dp:
            assert key in made, key
    both = {i for i, c in made if (c // 3) % 3 == 1} & {i for i, c in made if (c // 3) % 3 == 2}
    assert len(both) >= 8


def test_dropped_ghosts_are_never_listed():
    """A ghost of a parent at d_p from a face is at least d_p + d_min from every soil
    particle (d_min: the soil particle closest to that face); the per-face reach drops the
    ghosts with d_p + d_min >= reach = 2 h + skin, which are beyond the search radius at the
    build and, particles moving at most skin / 2 before the next one, never within the
    support 2 h. Checked on a jittered lattice in a box with five walls: the made ghosts are
    a subset of the full rule's, every dropped one is farther than ``reach`` from all soil
    particles (so in no neighbour row), and on the lattice about a third is dropped."""
    dp = 0.04
    x, reach = _jittered_lattice(3, dp, (10, 8, 6))
    lo = np.zeros(3)
    hi = np.array([10 * dp, 8 * dp, 1.0])
    wall_lo = np.array([1, 1, 1], dtype=np.int64)
    wall_hi = np.array([1, 1, 0], dtype=np.int64)
    parent, code = kb.make_ghosts(x, x.shape[0], lo, hi, wall_lo, wall_hi, reach)
    full = _full_ghosts(x, lo, hi, wall_lo, wall_hi, reach)
    made = set(zip(parent.tolist(), code.tolist()))
    assert made <= set(full)
    dropped = [g for key, g in full.items() if key not in made]
    assert 0.25 * len(full) < len(dropped) < 0.5 * len(full)
    d = np.sqrt(((np.array(dropped)[:, None, :] - x[None, :, :]) ** 2).sum(-1)).min(axis=1)
    assert d.min() >= reach

"""The tension part of a symmetric stress (the artificial stress's principal-axes rule, in
closed form) against NumPy's eigendecomposition, including the double roots of at-rest (K0)
states and isotropic stresses."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend._kernels.sph_constitutive import tension_part_sym3


def _reference(s):
    a = np.array([[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]])
    lam, q = np.linalg.eigh(a)
    t = (q * np.maximum(lam, 0.0)) @ q.T
    return np.array([t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]]), int((lam > 0).sum())


def _rotated(principal, rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    a = (q * np.asarray(principal, float)) @ q.T
    return np.array([a[0, 0], a[1, 1], a[2, 2], a[0, 1], a[0, 2], a[1, 2]])


def _check(s):
    got = np.array(tension_part_sym3(*s))
    want, npos = _reference(s)
    scale = np.abs(s).max()
    np.testing.assert_allclose(got[:6], want, rtol=0, atol=1e-12 * scale)
    return int(got[6]), npos


def test_random_stresses_match_the_eigendecomposition():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        s = rng.normal(size=6) * 10.0 ** rng.uniform(-2, 6)
        got, npos = _check(s)
        assert got == npos


@pytest.mark.parametrize("principal", [
    (5e3, -2e3, -2e3),      # one tension, double compressive root (K0-like)
    (3e3, 3e3, -8e3),       # two equal tensions
    (2e3, 2e3, 2e3),        # isotropic tension: the whole tensor
    (-1e3, -1e3, -1e3),     # isotropic compression: nothing
    (4e3, 0.0, -4e3),       # an exact zero root
    (1e-9, -1e3, -1e3),     # a vanishing tension
    (7e3, 7e3 * (1 + 1e-13), -1e3),  # nearly double tension
])
def test_double_and_vanishing_roots(principal):
    rng = np.random.default_rng(3)
    for _ in range(50):
        _check(_rotated(principal, rng))
    # unrotated (diagonal) too: the cross products of exact rows
    _check(np.array([*principal, 0.0, 0.0, 0.0]))

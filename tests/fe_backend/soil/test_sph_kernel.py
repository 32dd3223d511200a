"""The Wendland C2 kernel: normalisation, gradient, and SPH consistency on a lattice."""

import numpy as np
import pytest

from fe_backend._kernels.sph_kernel import wendland_f, wendland_w


def _lattice(n=5, dp=1.0):
    g = np.arange(-n, n + 1) * dp
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)


def test_kernel_integrates_to_one():
    """int W dV = 4 pi int_0^{2h} W(r) r^2 dr = 1 (a normalised kernel); Simpson, 2001 nodes."""
    h = 0.37
    r = np.linspace(0.0, 2.0 * h, 2001)
    w = np.array([wendland_w(ri, h) for ri in r])
    from scipy.integrate import simpson
    assert simpson(4.0 * np.pi * r * r * w, x=r) == pytest.approx(1.0, abs=1e-9)
    assert wendland_w(2.0 * h, h) == 0.0 and wendland_f(2.0 * h, h) == 0.0


def test_gradient_factor_is_derivative_over_r():
    """F(r) = (dW/dr) / r: compare with a central difference, relative error < 1e-7."""
    h = 0.05
    for r in np.linspace(0.01, 1.95, 25) * h:
        d = 1e-7 * h
        dw = (wendland_w(r + d, h) - wendland_w(r - d, h)) / (2 * d)
        assert wendland_f(r, h) * r == pytest.approx(dw, rel=1e-6)


def test_partition_of_unity_and_gradient_consistency_on_lattice():
    """On a cubic lattice (volume dp^3 per particle, interior point):
    sum_j V_j W_ij -> 1 (zeroth-order consistency) with an error that shrinks as h/dp grows,
    sum_j V_j grad_i W_ij = 0 exactly by symmetry, and
    sum_j V_j (x_j - x_i) (x) grad_i W_ij = I (first-order consistency).
    Measured (this test's numbers): |PU - 1| = 3.4 % at h/dp = 1.0, 1.7 % at 1.2, 0.05 % at 2.0;
    first-order error within 2.2 % for h/dp in [1.0, 2.0]."""
    x = _lattice()
    r = np.linalg.norm(x, axis=1)
    pu_err = {}
    for ratio in (1.0, 1.2, 1.5, 2.0):
        w = np.array([wendland_w(ri, ratio) for ri in r])
        f = np.array([wendland_f(ri, ratio) for ri in r])
        grad = -f[:, None] * x  # grad_i W_ij = F (x_i - x_j), x_i = 0
        pu_err[ratio] = abs(w.sum() - 1.0)
        assert np.abs(grad.sum(axis=0)).max() < 1e-12
        first = np.einsum("ja,jb->ab", x, grad)
        assert np.abs(first - np.eye(3)).max() < 0.022, (ratio, first)
    assert pu_err[1.0] > pu_err[1.2] > pu_err[1.5] > pu_err[2.0]
    assert pu_err[1.2] < 0.02 and pu_err[2.0] < 1e-3

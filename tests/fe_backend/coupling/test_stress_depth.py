"""Soil stress at depth under a loaded patch: the closed forms the stress-at-depth rig reports
beside its probes (Boussinesq / Froehlich superposition of the measured contact forces, the
uniformly loaded rectangle) and the contact-patch size it reads from the contact forces."""

import math

import numpy as np
import pytest

from fe_backend.coupling.rigs import contact_footprint, froehlich_rectangle, froehlich_stress


def test_point_load_is_boussinesq_below_the_load():
    """Under a point load P at depth z: sigma_z = 3 P / (2 pi z^2) (Boussinesq, nu = 3) and
    nu P / (2 pi z^2) for Froehlich's factor nu; a point above the load feels nothing."""
    for nu in (3.0, 4.0, 5.0):
        s = froehlich_stress([[0.0, 0.0, -0.2], [0.0, 0.0, 0.1]], [[0.0, 0.0, 0.0]], [2000.0],
                             nu)
        assert s[0] == pytest.approx(nu * 2000.0 / (2 * math.pi * 0.04), rel=1e-12)
        assert s[1] == 0.0


def test_rectangle_centre_matches_holl():
    """Uniform load q on a rectangle B x L: under its centre at depth z, sigma_z is four times
    Holl's (1940) corner value for the quarter rectangle (m = B/2z, n = L/2z):
    q/(2 pi) [atan(m n / s) + m n / s (1/(1 + m^2) + 1/(1 + n^2))], s = sqrt(1 + m^2 + n^2).
    The midpoint rule on 64 x 64 cells is within 0.5 % for z >= 0.1 m under a 0.2 x 0.14 m
    patch."""
    load, L, B = 2000.0, 0.2, 0.14
    q = load / (L * B)
    for z in (0.1, 0.2, 0.3, 0.4):
        m, n = B / (2 * z), L / (2 * z)
        s = math.sqrt(1 + m * m + n * n)
        corner = q / (2 * math.pi) * (math.atan(m * n / s)
                                      + m * n / s * (1 / (1 + m * m) + 1 / (1 + n * n)))
        assert froehlich_rectangle(z, load, L, B, 3.0) == pytest.approx(4 * corner, rel=5e-3)


def test_disc_matches_froehlich_closed_form():
    """Uniform load q on a disc of radius a: under its centre sigma_z = q (1 - cos^nu alpha),
    cos alpha = z / sqrt(z^2 + a^2) (Froehlich 1934; nu = 3 Boussinesq). Superposing point
    loads on a fine polar grid reproduces it within 0.3 %."""
    a, load = 0.1, 2000.0
    q = load / (math.pi * a * a)
    nr, nt = 200, 90
    r = (np.arange(nr) + 0.5) / nr * a
    t = (np.arange(nt) + 0.5) / nt * 2 * math.pi
    rr, tt = np.meshgrid(r, t, indexing="ij")
    dA = (a / nr) * rr * (2 * math.pi / nt)
    pts = np.column_stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel(),
                           np.zeros(rr.size)])
    for nu in (3.0, 4.0, 5.0):
        for z in (0.1, 0.2, 0.4):
            s = froehlich_stress([[0.0, 0.0, -z]], pts, (q * dA).ravel(), nu)[0]
            exact = q * (1 - (z / math.hypot(z, a)) ** nu)
            assert s == pytest.approx(exact, rel=3e-3)


def test_footprint_of_a_uniform_grid():
    """A uniform load on an nx x ny lattice of particles spacing dp: load is the sum, the
    uniform-equivalent length sqrt(12 var) of n equal loads dp apart is dp sqrt(n^2 - 1), the
    area counts the nx ny loaded columns, the mean pressure is load / area; particles pulled
    (upward force) carry no load."""
    dp, nx, ny = 0.04, 5, 3
    gx, gy = np.meshgrid(dp * (np.arange(nx) + 0.5), dp * (np.arange(ny) + 0.5) - 0.06,
                         indexing="ij")
    x = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    f = np.zeros_like(x)
    f[:, 2] = -100.0
    x = np.vstack([x, [[1.0, 0.0, 0.0]]])
    f = np.vstack([f, [[0.0, 0.0, 50.0]]])
    fp = contact_footprint(x, f, dp)
    assert fp["load_N"] == pytest.approx(100.0 * nx * ny)
    assert fp["length_m"] == pytest.approx(dp * math.sqrt(nx * nx - 1), rel=1e-12)
    assert fp["width_m"] == pytest.approx(dp * math.sqrt(ny * ny - 1), rel=1e-12)
    assert fp["area_m2"] == pytest.approx(nx * ny * dp * dp, rel=1e-12)
    assert fp["mean_pressure_Pa"] == pytest.approx(100.0 / (dp * dp), rel=1e-12)
    assert fp["centroid_x_m"] == pytest.approx(dp * nx / 2, rel=1e-12)

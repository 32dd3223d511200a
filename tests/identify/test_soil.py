"""Soil estimators: Bekker moduli, Mohr-Coulomb strength, Janosi modulus."""

from __future__ import annotations

import math

import numpy as np
import pytest

from identify.signals import IdentificationError
from identify.soil import bekker_fit, janosi_fit, mohr_coulomb_fit

# LETE sand (Wong 2008, Table 2.2): k_c = 102 kN/m^(n+1), k_phi = 5301 kN/m^(n+2), n = 0.793
KC, KPHI, N = 102e3, 5301e3, 0.793


def _plate(b, seed, noise=0.01):
    """Sinkage 2..60 mm under a plate of size b (m); pressure from Bekker's Eq. 4-1 with
    relative noise."""
    z = np.linspace(0.002, 0.06, 30)
    p = (KC / b + KPHI) * z**N
    return b, z, p * (1 + noise * np.random.default_rng(seed).standard_normal(z.size))


def test_bekker_two_plates_round_trip():
    """Two plate sizes (0.05 m and 0.15 m radius, the study's plate) separate k_c from k_phi:
    all three within 3 standard errors of the truth and n within 1 %, 20 seeds; the 2-sigma
    band of n covers the truth in >= 90 % of them."""
    cover = []
    for seed in range(20):
        r = bekker_fit([_plate(0.05, seed), _plate(0.15, seed + 100)])
        assert abs(r.n / N - 1) < 0.01
        for val, sd, truth in ((r.k_c, r.k_c_std, KC), (r.k_phi, r.k_phi_std, KPHI), (r.n, r.n_std, N)):
            assert abs(val - truth) < 3 * sd
        cover.append(abs(r.n - N) < 2 * r.n_std)
    assert np.mean(cover) >= 0.9


def test_bekker_one_plate_says_what_is_identifiable():
    """With one plate size only k_eq = k_c/b + k_phi and n are identifiable: k_c and k_phi
    are None and the result says so; k_eq is recovered within 2 %."""
    b = 0.15
    r = bekker_fit([_plate(b, 0)])
    assert r.k_c is None and r.k_phi is None
    assert "only k_eq" in r.identifiable
    assert r.k_eq[0] == pytest.approx(KC / b + KPHI, rel=0.02)
    assert r.n == pytest.approx(N, rel=0.01)


def test_mohr_coulomb_round_trip():
    """Clayey loam-like strength, c = 4 kPa, phi = 30.5 deg; six shear-box runs at
    0..200 kPa with 1 kPa noise: the 95 % interval (Student t with n - 2 = 4 degrees of
    freedom, 2.78 standard errors) covers c and phi in >= 90 % of 50 seeds."""
    from scipy.stats import t as student
    c, phi = 4e3, math.radians(30.51)
    sig = np.linspace(0, 200e3, 6)
    cov_c, cov_p = [], []
    for seed in range(50):
        tau = c + sig * math.tan(phi) + 1e3 * np.random.default_rng(seed).standard_normal(sig.size)
        r = mohr_coulomb_fit(sig, tau)
        q = student.ppf(0.975, r.dof)
        cov_c.append(abs(r.c - c) < q * r.c_std)
        cov_p.append(abs(r.phi - phi) < q * r.phi_std)
    assert np.mean(cov_c) >= 0.9 and np.mean(cov_p) >= 0.9


def test_janosi_round_trip():
    """tau = tau_max (1 - exp(-j/K)), K = 25 mm, tau_max = 60 kPa, 1 % noise: K within 3 %,
    free or with tau_max fixed."""
    K, tm = 0.025, 60e3
    j = np.linspace(0, 0.15, 80)
    tau = tm * (1 - np.exp(-j / K)) + 0.01 * tm * np.random.default_rng(3).standard_normal(j.size)
    r = janosi_fit(j, tau)
    assert r.K == pytest.approx(K, rel=0.03)
    assert r.tau_max == pytest.approx(tm, rel=0.01)
    assert janosi_fit(j, tau, tau_max_Pa=tm).K == pytest.approx(K, rel=0.03)


def test_janosi_fit_of_a_curve_still_rising_is_refused_as_singular():
    """A shear curve that never bends over within the travel (tau_max and K grow together)
    gives no covariance: the free fit is refused naming the cause instead of failing on a
    negative variance; with tau_max fixed at the run's peak it gives K."""
    j = np.linspace(0, 0.036, 200)
    tau = 6e5 * j * (1 + 1e-4 * np.sin(400 * j))  # linear to the end: no bend at all
    with pytest.raises(IdentificationError, match="does not bend over within the travel"):
        janosi_fit(j, tau)
    r = janosi_fit(j, tau, tau_max_Pa=float(tau.max()))
    assert r.tau_max_fixed and r.K > 0.01


def test_soil_refuses_bad_input():
    with pytest.raises(IdentificationError, match="plate 0: size b"):
        bekker_fit([(0.0, [0.01, 0.02, 0.03], [1e3, 2e3, 3e3])])
    with pytest.raises(IdentificationError, match="need 3"):
        bekker_fit([(0.1, [0.0, 0.01], [0.0, 1e3])])
    with pytest.raises(IdentificationError, match="2 or more normal stresses"):
        mohr_coulomb_fit([1e3, 1e3, 1e3], [1e3, 2e3, 3e3])


def test_ultimate_shear_stress_reads_the_plateau_not_the_overshoot():
    """A shear record that overshoots early (peak 23 kPa at 2 mm) and then oscillates about a
    plateau of 18 kPa (amplitude 2 kPa, several periods over the last half): the ultimate
    stress is the plateau within the oscillation's averaging error (under 1 %), the normal
    stress its mean there, the standard deviation the oscillation's amplitude / sqrt(2); the
    peak would read 5 kPa high. Bad input is refused naming the argument."""
    from identify.soil import ultimate_shear_stress

    d = np.linspace(0.0, 0.016, 3201)
    plateau = 18e3 * (1.0 - np.exp(-d / 5e-4))
    overshoot = 5e3 * np.exp(-((d - 0.002) / 7e-4) ** 2)
    wiggle = 2e3 * np.sin(2 * np.pi * d / 2.5e-3) * (d > 0.004)
    tau = plateau + overshoot + wiggle
    sigma = 26e3 + 0.5e3 * np.sin(2 * np.pi * d / 3e-3)
    u = ultimate_shear_stress(d, tau, sigma)
    assert tau.max() > 22.5e3
    assert u.tau == pytest.approx(18e3, rel=0.01)
    assert u.sigma == pytest.approx(26e3, rel=0.01)
    assert u.tau_std == pytest.approx(2e3 / math.sqrt(2), rel=0.05)
    assert u.n_samples == 1601
    with pytest.raises(IdentificationError, match="equal lengths"):
        ultimate_shear_stress(d[:-1], tau, sigma)
    with pytest.raises(IdentificationError, match="from_fraction"):
        ultimate_shear_stress(d, tau, sigma, from_fraction=1.0)
    with pytest.raises(IdentificationError, match="displacement"):
        ultimate_shear_stress(np.zeros(4), tau[:4], sigma[:4])

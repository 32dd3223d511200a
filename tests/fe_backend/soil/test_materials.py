"""Soil cards: conversions between elastic constants, the study's card form, refusals."""

import math

import numpy as np
import pytest

from rigidring.errors import DataFileError
from rigidring.params import ParameterError

from fe_backend.soil.materials import SoilCard, StudyCard, load_study_cards


def test_young_poisson_round_trip():
    """K = E / (3 (1 - 2 nu)), G = E / (2 (1 + nu)) and back: E and nu recovered to 1e-12."""
    c = SoilCard.from_young(1440.0, 7.3e6, 0.27, 1.3e3, math.radians(31.1))
    assert c.young_modulus == pytest.approx(7.3e6, rel=1e-12)
    assert c.poisson_ratio == pytest.approx(0.27, rel=1e-12)


def test_drucker_prager_match_plane_strain():
    """Bui et al. 2008 Eq. 22: for phi = 30 deg, alpha_phi = tan(phi) / sqrt(9 + 12 tan^2 phi)
    = 0.16013 and k_c = 3 c / sqrt(9 + 12 tan^2 phi) = 3 c / sqrt(13); 0 < alpha_psi < alpha_phi
    for psi < phi."""
    c = SoilCard(1500.0, 5e6, 2e6, 10e3, math.radians(30.0), math.radians(10.0))
    a_phi, a_psi, k_c = c.drucker_prager()
    t = math.tan(math.radians(30.0))
    assert a_phi == pytest.approx(t / math.sqrt(9 + 12 * t * t), rel=1e-12)
    assert a_phi == pytest.approx(0.16013, abs=1e-5)
    assert k_c / 10e3 == pytest.approx(3 / math.sqrt(13), rel=1e-12)
    assert 0 < a_psi < a_phi


def test_study_cards_read_and_lete_sand_converted():
    """LETE sand card (Table 4-1): K = 17 MPa, G = 7 MPa, so nu = (51 - 14) / (2 x 58) =
    0.3190 and E = 9 K G / (3 K + G) = 18.466 MPa; sigma_y = 0.09 MPa gives k_c =
    sigma_y / sqrt(3) = 51.96 kPa."""
    cards = load_study_cards()
    assert set(cards) == {"clayey_loam", "lete_sand", "loose_sand_starting_point"}
    lete = cards["lete_sand"]
    assert lete.poisson_ratio == pytest.approx(37 / 116, rel=1e-12)
    soil = lete.to_soil_card(math.radians(31.1))
    assert soil.young_modulus == pytest.approx(9 * 17e6 * 7e6 / 58e6, rel=1e-12)
    assert soil.drucker_prager()[2] == pytest.approx(0.09e6 / math.sqrt(3), rel=1e-12)
    assert soil.density == 1440.0


def test_clayey_loam_card_refused_for_negative_poisson_unless_mapped():
    """Clayey loam: G = 7 MPa > 1.5 K = 3.75 MPa, nu = (7.5 - 14) / (2 x 14.5) = -0.224 < 0:
    refused by default with a message naming the moduli; 'keep_bulk' maps to G = 3 K (1 - 2
    nu_t) / (2 (1 + nu_t)) and 'keep_shear' to K = 2 G (1 + nu_t) / (3 (1 - 2 nu_t)), both
    with nu = nu_t."""
    clay = load_study_cards()["clayey_loam"]
    assert clay.poisson_ratio == pytest.approx(-6.5 / 29, rel=1e-12)
    with pytest.raises(ParameterError, match="Poisson's ratio -0.2241 < 0"):
        clay.to_soil_card(math.radians(30.51))
    a = clay.to_soil_card(math.radians(30.51), negative_poisson="keep_bulk", target_poisson=0.3)
    b = clay.to_soil_card(math.radians(30.51), negative_poisson="keep_shear",
                          target_poisson=0.3)
    assert a.bulk_modulus == 2.5e6 and a.poisson_ratio == pytest.approx(0.3, rel=1e-12)
    assert b.shear_modulus == 7e6 and b.poisson_ratio == pytest.approx(0.3, rel=1e-12)
    with pytest.raises(ParameterError, match="negative_poisson must be"):
        clay.to_soil_card(0.5, negative_poisson="ignore")


@pytest.mark.parametrize("kwargs, field", [
    (dict(density=-1.0), "density"),
    (dict(shear_modulus=0.0), "shear_modulus"),
    (dict(cohesion=-5.0), "cohesion"),
    (dict(friction_angle=2.0), "friction_angle"),
    (dict(dilatancy_angle=0.7), "dilatancy_angle"),
    (dict(bulk_modulus=1e6, shear_modulus=2e6), "Poisson"),
    (dict(bulk_modulus=float("nan")), "bulk_modulus"),
    (dict(cap_pressure=-1.0), "cap_pressure"),
    (dict(cap_pressure=1e3, cap_modulus=-1.0), "cap_modulus"),
    (dict(cap_pressure=1e3, cap_exponent=-1.0), "cap_exponent"),
    (dict(cap_pressure="soft"), "cap_pressure"),
])
def test_direct_card_refuses_bad_values_naming_the_field(kwargs, field):
    base = dict(density=1500.0, bulk_modulus=5e6, shear_modulus=2e6, cohesion=0.0,
                friction_angle=0.5, dilatancy_angle=0.0)
    base.update(kwargs)
    with pytest.raises(ParameterError, match=field):
        SoilCard(**base)


def test_malformed_card_file_names_row_and_column(tmp_path):
    p = tmp_path / "cards.csv"
    p.write_text("soil,tangent_modulus_Et_MPa,bulk_modulus_C1_MPa,shear_modulus_G_MPa,"
                 "yield_stress_MPa,density_kg_m3\nsand,0.3,17,seven,0.09,1440\n")
    with pytest.raises(DataFileError, match=r"row 2, column 'shear_modulus_G_MPa'"):
        load_study_cards(p)
    p.write_text("soil,bulk_modulus_C1_MPa\nsand,17\n")
    with pytest.raises(DataFileError, match="missing column"):
        load_study_cards(p)
    with pytest.raises(ParameterError, match="yield_stress"):
        StudyCard(0.3e6, 17e6, 7e6, 0.0, 1440.0)


def test_card_dict_round_trip_and_missing_key_named():
    """as_dict -> from_dict gives the same card (cap included); a missing key is named."""
    c = SoilCard(1440.0, 17e6, 7e6, 1.3e3, math.radians(31.1), 0.0, "lete",
                 cap_pressure=2e3, cap_modulus=3e6, cap_exponent=0.8)
    assert SoilCard.from_dict(c.as_dict()) == c
    d = c.as_dict()
    del d["cohesion_Pa"]
    with pytest.raises(ParameterError, match="cohesion_Pa"):
        SoilCard.from_dict(d, where="cards.json")


def test_cap_strain_inverts_the_hardening_law():
    """kappa = ((p - p_c0) / H)^(1/m) for p > p_c0, else 0: p_c(kappa(p)) = max(p, p_c0)."""
    c = SoilCard(1440.0, 17e6, 7e6, 1.3e3, 0.5, cap_pressure=2e3, cap_modulus=3e6,
                 cap_exponent=0.7)
    p = np.array([0.0, 1e3, 2e3, 5e3, 80e3, 200e3])
    np.testing.assert_allclose(c.cap_pressure_at(c.cap_strain_at(p)), np.maximum(p, 2e3),
                               rtol=1e-12)
    with pytest.raises(ParameterError, match="no cap"):
        SoilCard(1440.0, 17e6, 7e6, 1.3e3, 0.5).cap_strain_at(1e3)


# ---- compaction cap: single-point stress paths through the Numba kernel ------------------

K_BULK, G_SHEAR = 5e6, 2e6
P_C0, H_CAP, M_CAP = 10e3, 4e6, 0.6


def _strain_path(rate, n_steps, dt, sigma0, alpha_phi, alpha_psi, k_c, p_c0=P_C0):
    """Drive one material point with a constant velocity gradient ``rate`` (3x3, 1/s) through
    ``update_stress_cap``; returns the stress (n_steps, 6), kappa (n_steps,) and flags."""
    from fe_backend._kernels.sph_constitutive import update_stress_cap

    sig = np.array([sigma0], dtype=float)
    gv = np.array([np.asarray(rate, dtype=float).ravel()])
    kappa = np.zeros(1)
    flag = np.zeros(1, dtype=np.int8)
    out_s, out_k, out_f = [], [], []
    for _ in range(n_steps):
        update_stress_cap(1, sig, gv, dt, K_BULK, G_SHEAR, alpha_phi, alpha_psi, k_c, flag,
                          kappa, p_c0, H_CAP, 0, M_CAP)
        out_s.append(sig[0].copy())
        out_k.append(kappa[0])
        out_f.append(flag[0])
    return np.array(out_s), np.array(out_k), np.array(out_f)


def test_isotropic_compression_follows_the_hardening_law():
    """Isotropic compression at strain rate -r (each axis) from a stress-free state: elastic
    p = K eps_v up to p_c0, then the cap returns (associated, purely volumetric flow), so at
    every step p = p_c0 + H kappa^m and the volumetric strain splits as eps_v = p / K + kappa
    (elastic plus plastic). Both hold to 1e-9 relative; the cap is reached exactly at
    eps_v = p_c0 / K; shear stresses stay 0."""
    r, dt, n = 1.0, 1e-5, 400                       # eps_v = 3 r dt per step, 1.2 % in all
    a_phi, a_psi, k_c = SoilCard(1500.0, K_BULK, G_SHEAR, 5e3, 0.5).drucker_prager()
    s, kappa, flag = _strain_path(-r * np.eye(3), n, dt, np.zeros(6), a_phi, a_psi, k_c)
    p = -s[:, :3].mean(axis=1)
    eps_v = 3.0 * r * dt * np.arange(1, n + 1)
    plastic = flag >= 2
    assert plastic.sum() > 300 and not plastic[eps_v < 0.99 * P_C0 / K_BULK].any()
    np.testing.assert_allclose(p[~plastic], K_BULK * eps_v[~plastic], rtol=1e-9)
    np.testing.assert_allclose(p[plastic], P_C0 + H_CAP * kappa[plastic] ** M_CAP, rtol=1e-9)
    np.testing.assert_allclose(p / K_BULK + kappa, eps_v, rtol=1e-9)
    assert np.abs(s[:, 3:]).max() == 0.0 and np.ptp(s[:, :3], axis=1).max() < 1e-9 * p.max()


def test_cap_return_equals_numpy_root_of_the_consistency_equation():
    """On 200 random trial states (seeded), the kernel's compaction increment d is the root of
    p* - K d = p_c0 + H (kappa + d)^m found by scipy's brentq (to 1e-10 relative), the
    deviatoric stress is unchanged, and states inside the cap are left alone (d = 0)."""
    from scipy.optimize import brentq

    from fe_backend._kernels.sph_constitutive import cap_return

    rng = np.random.default_rng(7)
    inside = 0
    for _ in range(200):
        s = rng.normal(0.0, 20e3, 6)
        s[:3] -= rng.uniform(0.0, 150e3)
        kappa = rng.choice([0.0, rng.uniform(0.0, 0.05)])
        m = rng.uniform(0.3, 2.0)
        p = -s[:3].mean()
        pc = P_C0 + H_CAP * kappa ** m
        t = s.copy()
        d = cap_return(t, kappa, K_BULK, P_C0, H_CAP, 0, m)
        if p <= pc:
            inside += 1
            assert d == 0.0 and np.array_equal(t, s)
            continue
        want = brentq(lambda x: p - K_BULK * x - P_C0 - H_CAP * (kappa + x) ** m, 0.0,
                      (p - P_C0) / K_BULK, xtol=1e-16, rtol=1e-14)
        assert d == pytest.approx(want, rel=1e-10)
        np.testing.assert_allclose(t - s, K_BULK * d * np.r_[1, 1, 1, 0, 0, 0], rtol=1e-12,
                                   atol=1e-9)
    assert 20 < inside < 180


def test_constant_pressure_shear_reaches_the_drucker_prager_line():
    """Pure deviatoric (isochoric) triaxial strain path D = r diag(1/2, 1/2, -1) from an
    isotropic state p0 = 5 kPa below the cap: sqrt(J2) grows as 2 G |dev eps| until the cone
    sqrt(J2) = k_c - alpha_phi I1 = k_c + 3 alpha_phi p0, then stays there; p and kappa do not
    change (psi = 0: no plastic volume change, the cap is never touched)."""
    card = SoilCard(1500.0, K_BULK, G_SHEAR, 2e3, math.radians(30.0))
    a_phi, a_psi, k_c = card.drucker_prager()
    p0, r, dt = 5e3, 1.0, 1e-5
    s0 = np.r_[-p0, -p0, -p0, 0.0, 0.0, 0.0]
    s, kappa, flag = _strain_path(r * np.diag([0.5, 0.5, -1.0]), 300, dt, s0, a_phi, a_psi,
                                  k_c)
    dev = s[:, :3] - s[:, :3].mean(axis=1, keepdims=True)
    sj2 = np.sqrt(0.5 * (dev ** 2).sum(axis=1))
    limit = k_c + 3.0 * a_phi * p0
    elastic = flag == 0
    # elastic: sqrt(J2) = 2 G sqrt(e:e / 2) with e = r dt k diag(1/2, 1/2, -1)
    k = np.arange(1, 301)
    np.testing.assert_allclose(sj2[elastic], 2 * G_SHEAR * r * dt * k[elastic]
                               * math.sqrt(0.75), rtol=1e-9)
    assert (flag == 1).sum() > 100 and not (flag >= 2).any()
    np.testing.assert_allclose(sj2[flag == 1], limit, rtol=1e-10)
    np.testing.assert_allclose(-s[:, :3].mean(axis=1), p0, rtol=1e-12)
    assert kappa.max() == 0.0


def test_oedometric_compression_ends_on_the_cap_cone_corner():
    """One-dimensional compression (D = diag(0, 0, -r)) of a weak cohesive soil (c 1 kPa,
    phi 20 deg): the state reaches the cap and the cone; from there every step is a corner
    return (flag 3)
    with p = p_c(kappa) and f_cone = 0 to 1e-9, i.e. the corner return of two decoupled
    surfaces (volumetric cap flow, deviatoric cone flow for psi = 0)."""
    card = SoilCard(1500.0, K_BULK, G_SHEAR, 1e3, math.radians(20.0))
    a_phi, a_psi, k_c = card.drucker_prager()
    s, kappa, flag = _strain_path(np.diag([0.0, 0.0, -1.0]), 600, 2e-5, np.zeros(6), a_phi,
                                  a_psi, k_c)
    corner = flag == 3
    assert corner[-100:].all()
    i1 = s[:, :3].sum(axis=1)
    dev = s[:, :3] - i1[:, None] / 3
    f = np.sqrt(0.5 * (dev ** 2).sum(axis=1)) + a_phi * i1 - k_c
    np.testing.assert_allclose(f[corner], 0.0, atol=1e-9 * k_c)
    np.testing.assert_allclose(-i1[corner] / 3, P_C0 + H_CAP * kappa[corner] ** M_CAP,
                               rtol=1e-9)
    assert f.max() < 1e-9 * k_c


def test_cap_kernel_without_a_reachable_cap_is_bit_identical_to_drucker_prager():
    """With p_c0 = 1e30 Pa the cap never acts, and update_stress_cap gives bit for bit the
    stresses and flags of update_stress (the elastic-perfectly plastic path is unchanged)."""
    from fe_backend._kernels.sph_constitutive import update_stress, update_stress_cap

    rng = np.random.default_rng(3)
    n = 2000
    sig = rng.normal(0.0, 1e4, (n, 6)) - 2e4 * np.r_[1, 1, 1, 0, 0, 0]
    gv = rng.normal(0.0, 1.0, (n, 9))
    a, b = sig.copy(), sig.copy()
    fa, fb = np.zeros(n, np.int8), np.zeros(n, np.int8)
    kappa = np.zeros(n)
    update_stress(n, a, gv, 2e-3, 5e6, 2e6, 0.16, 0.05, 3e3, 1, fa)
    update_stress_cap(n, b, gv, 2e-3, 5e6, 2e6, 0.16, 0.05, 3e3, fb, kappa, 1e30, 1e6, 0, 1.0)
    assert fa.sum() > 100
    assert np.array_equal(a, b) and np.array_equal(fa, fb) and kappa.max() == 0.0


def _simple_shear_ratio(sn, shear, bulk, n=2000, dt=4e-5):
    """Single point in simple shear (dv_x/dz = 1/s) under a constant normal stress sigma_zz =
    -sn (Pa), d eps_zz found by secant iteration each step; returns tau_xz / sn at the end."""
    from fe_backend._kernels.sph_constitutive import update_stress

    card = SoilCard(1500.0, bulk, shear, 0.0, math.radians(30.0))
    a, b, k = card.drucker_prager()
    k0 = 1.0 - math.sin(math.radians(30.0))
    sig = np.array([[-k0 * sn, -k0 * sn, -sn, 0.0, 0.0, 0.0]])
    flag = np.zeros(1, np.int8)
    grad = np.zeros((1, 9))
    grad[0, 2] = 1.0

    def trial(ezz):
        s = sig.copy()
        grad[0, 8] = ezz
        update_stress(1, s, grad, dt, bulk, shear, a, b, k, 1, flag)
        return s

    for _ in range(n):
        e0, e1 = 0.0, -1e-3
        s0, s1 = trial(e0), trial(e1)
        for _it in range(6):
            f0, f1 = s0[0, 2] + sn, s1[0, 2] + sn
            if f1 == f0:
                break
            e2 = e1 - f1 * (e1 - e0) / (f1 - f0)
            e0, s0, e1, s1 = e1, s1, e2, trial(e2)
        sig = s1
    return sig[0, 4] / sn


def test_simple_shear_reaches_davis_ratio_and_the_jaumann_loss_scales_with_stress_over_g():
    """Why the shear box reads low at higher pressures. A material point of the cohesionless
    cone (phi = 30 deg, psi = 0, plane-strain match) in simple shear under a constant normal
    stress ends at tau / sigma_n = 3 alpha_phi = tan(25.66 deg) = 0.4804 (Davis 1968) when
    sigma / G is small: G = 23 MPa, 75 kPa within 0.3 %. With G = 2.3 MPa (the box test's
    soil) the ratio at 75 kPa is 2.4 % lower (measured 0.4690): the spin terms of the Jaumann
    rate, W sigma - sigma W, are of order sigma / G against the elastic term, so at finite
    shear strain they tilt the steady stress off the Davis state; the loss grows with
    sigma / G (at 25 kPa it is 0.25 %). This accounts for about half of the fall of the box's
    stress ratio between 25 and 75 kPa (0.481 -> 0.461, ShearBoxRig docstring)."""
    want = 3.0 * SoilCard(1500.0, 5e6, 2e6, 0.0, math.radians(30.0)).drucker_prager()[0]
    stiff = _simple_shear_ratio(75e3, 23e6, 50e6)
    soft = _simple_shear_ratio(75e3, 2.3e6, 5e6)
    assert abs(stiff / want - 1.0) < 0.003, stiff
    assert 0.015 < 1.0 - soft / want < 0.035, soft

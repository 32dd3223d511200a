"""Mohr-Coulomb yield surface of the SPH soil (``SoilCard(yield_surface="mohr_coulomb")``):
the return mapping in principal stresses (de Souza Neto et al. 2008, Sec. 8.2) against closed
forms, and why the plane-strain Drucker-Prager match is weak under a circular plate."""

import math

import numpy as np
import pytest

from fe_backend._kernels.sph_constitutive import (dp_return, mc_return, mohr_coulomb_constants,
                                                  update_stress_mc)
from fe_backend.soil.materials import SoilCard

K, G = 17e6, 7e6


def _mc_f(sig, c, phi):
    """Mohr-Coulomb function (Pa) of a Voigt stress (tension positive)."""
    m = np.array([[sig[0], sig[3], sig[4]], [sig[3], sig[1], sig[5]], [sig[4], sig[5], sig[2]]])
    s = np.sort(np.linalg.eigvalsh(m))[::-1]
    return (s[0] - s[2]) + (s[0] + s[2]) * math.sin(phi) - 2 * c * math.cos(phi)


def _rot(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q


def _voigt(m):
    return np.array([m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2]])


def _matrix(v):
    return np.array([[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]])


@pytest.mark.parametrize("psi_deg", [0.0, 10.0])
def test_return_lands_on_the_hexagon_along_the_elastic_flow(psi_deg):
    """200 random trial stresses in random axes (c 2 kPa, phi 35 deg): every returned state
    has f <= 1e-9 |sigma| (on the surface if the trial was outside, untouched if inside), keeps
    the trial's principal axes, and the stress change of a main-plane return is dgamma D N
    with the flow N = (1 + sin psi, 0, -(1 - sin psi)): its trace is -3 K dgamma 2 sin psi, so
    for psi = 0 the mean stress is unchanged (no plastic volume change)."""
    c, phi, psi = 2e3, math.radians(35.0), math.radians(psi_deg)
    consts = mohr_coulomb_constants(c, phi, psi)
    rng = np.random.default_rng(1)
    flags = set()
    for k in range(200):
        princ = -rng.uniform(0.0, 200e3, size=3) + rng.uniform(-5e3, 3e3)
        q = _rot(k)
        trial = _voigt(q @ np.diag(princ) @ q.T)
        s = trial.copy()
        flag = mc_return(s, K, G, *consts)
        flags.add(flag)
        scale = np.abs(trial).max()
        f_after = _mc_f(s, c, phi)
        assert f_after <= 1e-9 * scale
        if _mc_f(trial, c, phi) > 1e-9 * scale:
            assert flag > 0 and abs(f_after) <= 1e-9 * scale, (flag, f_after)
        else:
            assert flag == 0 and np.array_equal(s, trial)
        # same principal axes: the returned tensor is diagonal in the trial's eigenbasis
        d = q.T @ _matrix(s) @ q
        assert np.abs(d - np.diag(np.diag(d))).max() <= 1e-8 * scale
        if flag == 1 and psi_deg == 0.0:
            assert s[:3].sum() == pytest.approx(trial[:3].sum(), rel=1e-10, abs=1e-6)
    assert {1, 2} <= flags  # main plane and edge returns both exercised


def test_triaxial_strengths_are_phi_in_compression_and_extension():
    """Cohesionless (c = 0) Mohr-Coulomb, phi = 31.1 deg: a trial far outside on the
    compression meridian (axial stress the most compressive, the two lateral equal) returns
    to sigma_a / sigma_r = (1 + sin phi) / (1 - sin phi) = 3.16, and on the extension meridian
    to the same ratio (Mohr-Coulomb does not depend on the Lode angle); both to 1e-9. The
    plane-strain Drucker-Prager cone of the card whose direct shear box reads the same 31.1 deg
    (phi_card = 40.0 deg, tan(phi_ds) = 3 alpha_phi) holds only sigma_a / sigma_r = 2.59 in
    compression, a compression friction angle of 26.4 deg: the weakness under a plate."""
    phi = math.radians(31.1)
    ratio = (1 + math.sin(phi)) / (1 - math.sin(phi))
    consts = mohr_coulomb_constants(0.0, phi, 0.0)
    for trial in (np.array([-50e3, -50e3, -400e3, 0, 0, 0]),      # compression meridian
                  np.array([-400e3, -400e3, -50e3, 0, 0, 0])):    # extension meridian
        s = trial.copy()
        assert mc_return(s, K, G, *consts) == 2
        sa = min(s[:3])
        sr = max(s[:3])
        assert sa / sr == pytest.approx(ratio, rel=1e-9)
    # the Drucker-Prager card with the same box angle (Davis, psi = 0: tan 31.1 = 3 alpha)
    alpha = math.tan(phi) / 3
    tp = 3 * alpha / math.sqrt(1 - 12 * alpha * alpha)
    dp = SoilCard(1440.0, K, G, 0.0, math.atan(tp))
    assert math.degrees(dp.friction_angle) == pytest.approx(40.0, abs=0.1)
    a_phi, a_psi, k_c = dp.drucker_prager()
    s = np.array([-50e3, -50e3, -400e3, 0, 0, 0])
    dp_return(s, K, G, a_phi, a_psi, k_c)
    # the DP return is radial at psi = 0: compression at fixed mean stress; read the ratio
    r_dp = min(s[:3]) / max(s[:3])
    phi_tc = math.asin((r_dp - 1) / (r_dp + 1))
    assert math.degrees(phi_tc) == pytest.approx(26.4, abs=0.1)
    assert r_dp < 0.85 * ratio


def test_kernel_stress_update_is_elastic_inside_and_bounded_outside():
    """``update_stress_mc`` on one point: a small isotropic compression is purely elastic
    (p = K eps_v exactly, flag 0); a large simple shear under a confining pressure ends on the
    surface (f = 0 within 1e-9) with flag 1 or 2."""
    card = SoilCard(1440.0, K, G, 1e3, math.radians(30.0), yield_surface="mohr_coulomb")
    consts = mohr_coulomb_constants(card.cohesion, card.friction_angle, 0.0)
    sig = np.array([[-20e3, -20e3, -20e3, 0, 0, 0]], dtype=float)
    flag = np.zeros(1, dtype=np.int8)
    kappa = np.zeros(1)
    gv = np.array([(-np.eye(3)).ravel()])
    update_stress_mc(1, sig, gv, 1e-6, K, G, *consts, flag, kappa, 0, 0.0, 0.0, 0, 1.0)
    assert flag[0] == 0
    assert -sig[0, :3].mean() == pytest.approx(20e3 + K * 3e-6, rel=1e-12)
    shear = np.zeros((3, 3))
    shear[0, 2] = 50.0
    gv = np.array([shear.ravel()])
    for _ in range(200):
        update_stress_mc(1, sig, gv, 1e-5, K, G, *consts, flag, kappa, 0, 0.0, 0.0, 0, 1.0)
    assert flag[0] in (1, 2)
    assert abs(_mc_f(sig[0], card.cohesion, card.friction_angle)) <= 1e-9 * 20e3


def test_card_yield_surface_validated_and_round_tripped():
    """``yield_surface`` is refused unless one of the two names (the message names the
    field); a Mohr-Coulomb card survives ``as_dict``/``from_dict``; a Drucker-Prager card's
    dictionary has no ``yield_surface`` key (its cache keys are unchanged)."""
    from rigidring.params import ParameterError

    with pytest.raises(ParameterError, match="yield_surface"):
        SoilCard(1440.0, K, G, 1e3, 0.5, yield_surface="tresca")
    mc = SoilCard(1440.0, K, G, 1e3, 0.5, yield_surface="mohr_coulomb")
    assert SoilCard.from_dict(mc.as_dict()) == mc
    dp = SoilCard(1440.0, K, G, 1e3, 0.5)
    assert "yield_surface" not in dp.as_dict()
    assert SoilCard.from_dict(dp.as_dict()) == dp

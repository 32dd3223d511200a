"""Compaction-cap hardening laws: stress paths of one material point against closed forms.

The flat cap p <= p_c(kappa) (p = -I1 / 3, compression positive) has a purely volumetric,
associated flow, so on a path that loads the cap the split of the volumetric strain is
eps_v = (p - p_0) / K + (kappa - kappa_0) with p = p_c(kappa) at the end of every step: the
return (a backward-Euler step of a one-dimensional problem) is then exact for any step size,
and the computed path must equal the closed form kappa(p) of the law to round-off. Laws (the card's named ``cap_law``, passed to
:func:`fe_backend._kernels.sph_constitutive.cap_pressure` as an integer code):

* ``power``: p_c = p_c0 + H kappa^m;
* ``exponential``: kappa = lambda* ln(p_c / p_c0), lambda* = p_c0 / H, the normal
  compression line of critical-state soil mechanics (Schofield and Wroth 1968);
* ``dimaggio_sandler``: kappa = W (1 - exp(-(p_c - p_c0) / (H W))) (DiMaggio and Sandler
  1971), which locks at kappa = W.

Cards written before the named law encoded it in the sign of ``cap_exponent`` (0
exponential, -W DiMaggio-Sandler); they are read as the same law, and the kernels give the
old results bit for bit (checked against a frozen copy of the sign-encoded kernels).
"""

import dataclasses
import math

import numpy as np
import pytest

from fe_backend._kernels import sph_constitutive as kc
from fe_backend.soil.materials import SoilCard
from rigidring._jit import njit_serial
from rigidring.params import ParameterError

K, G = 2.5e6, 1.15e6
P_C0 = 1000.0

#: law -> (H Pa, the older sign encoding m of cap_exponent)
LAWS = {"power": (356e3, 1.0), "power_m08": (6.15e6, 0.8), "exponential": (40e3, 0.0),
        "dimaggio_sandler": (31.25e3, -0.096)}


def _card(h, m):
    """Card with the cap law of the older encoding m (> 0 power, 0 exponential, -W
    DiMaggio-Sandler), written with the named law."""
    if m < 0.0:
        law = dict(cap_law="dimaggio_sandler", cap_locking_strain=-m)
    elif m == 0.0:
        law = dict(cap_law="exponential")
    else:
        law = dict(cap_law="power", cap_exponent=m)
    return SoilCard(1440.0, K, G, 5e6, math.radians(30.0), name="t", cap_pressure=P_C0,
                    cap_modulus=h, **law)


def _drive(card, rate, steps, dt, p0):
    """Strain-rate driven point (grad_v (9,) 1/s, constant), starting normally consolidated
    at the isotropic pressure p0 (Pa); returns sigma (6,), kappa, kappa_0."""
    a_phi, a_psi, k_c = card.drucker_prager()
    sigma = np.zeros((1, 6))
    sigma[0, :3] = -p0
    kappa0 = float(card.cap_strain_at(p0))
    kappa = np.array([kappa0])
    grad = np.tile(np.asarray(rate, dtype=float), (1, 1))
    yielded = np.zeros(1, dtype=np.int8)
    for _ in range(steps):
        kc.update_stress_cap(1, sigma, grad, dt, K, G, a_phi, a_psi, k_c, yielded, kappa,
                             card.cap_pressure, card.cap_modulus, card.cap_law_code,
                             card.cap_param)
    return sigma[0], float(kappa[0]), kappa0


@pytest.mark.parametrize("law", sorted(LAWS))
def test_isotropic_compression_follows_the_law(law):
    """Isotropic compression D = -r I from p0 = 5 kPa (normally consolidated) to a
    volumetric strain of 2 % in 400 steps: the end state lies on the cap, p = p_c(kappa),
    and the strain splits exactly, eps_v = (p - p0) / K + kappa - kappa0 (relative 1e-9)."""
    h, m = LAWS[law]
    card = _card(h, m)
    rate, dt, steps = 1.0 / 30.0, 5e-4, 400
    sigma, kappa, kappa0 = _drive(card, [-rate, 0, 0, 0, -rate, 0, 0, 0, -rate], steps, dt,
                                  5e3)
    p = -sigma[:3].mean()
    eps_v = 3.0 * rate * dt * steps
    assert np.allclose(sigma[:3], -p, rtol=0, atol=1e-9 * p)
    assert p == pytest.approx(float(card.cap_pressure_at(kappa)), rel=1e-9)
    assert (p - 5e3) / K + kappa - kappa0 == pytest.approx(eps_v, rel=1e-9)
    # the law's closed form: kappa from p
    assert kappa == pytest.approx(float(card.cap_strain_at(p)), rel=1e-8)


def test_dimaggio_sandler_locks():
    """A DiMaggio-Sandler soil (W = 0.096) compressed isotropically by 30 % never compacts
    beyond W: the compaction stays below W and the remaining strain is elastic, so
    p = p0 + K (eps_v - (kappa - kappa0)) rises at the bulk modulus (past p_c0 + 27.6 H W,
    where 1 - kappa / W is below 1e-12, the kernel treats the soil as locked)."""
    h, m = LAWS["dimaggio_sandler"]
    card = _card(h, m)
    sigma, kappa, kappa0 = _drive(card, [-1.0, 0, 0, 0, -1.0, 0, 0, 0, -1.0], 500, 2e-4,
                                  2e3)
    p = -sigma[:3].mean()
    assert kappa0 < kappa < 0.096
    assert 0.096 - kappa < 1e-6
    assert p == pytest.approx(2e3 + K * (0.3 - (kappa - kappa0)), rel=1e-9)
    assert p > 2e3 + K * (0.3 - 0.096)


@pytest.mark.parametrize("law", sorted(LAWS))
def test_oedometric_compression(law):
    """Uniaxial strain eps_zz (oedometer) from an isotropic 5 kPa, normally consolidated,
    with a cone out of reach (c = 5 MPa): the cap flow is volumetric, so the deviator stays
    elastic, s_zz - s_xx = 2 G eps_zz (exact), and the mean pressure and compaction follow
    the law with eps_zz = (p - p0) / K + kappa - kappa0 (relative 1e-9)."""
    h, m = LAWS[law]
    card = _card(h, m)
    rate, dt, steps = 0.2, 2.5e-4, 400
    sigma, kappa, kappa0 = _drive(card, [0, 0, 0, 0, 0, 0, 0, 0, -rate], steps, dt, 5e3)
    eps = rate * dt * steps
    p = -sigma[:3].mean()
    assert sigma[0] - sigma[2] == pytest.approx(2.0 * G * eps, rel=1e-9)
    assert sigma[0] == pytest.approx(sigma[1], rel=1e-12)
    assert p == pytest.approx(float(card.cap_pressure_at(kappa)), rel=1e-9)
    assert (p - 5e3) / K + kappa - kappa0 == pytest.approx(eps, rel=1e-9)


def test_preconsolidated_soil_compacts_little_under_a_further_rise():
    """What separates the plate from the shear box: a soil consolidated to p0 and loaded to
    p0 + dp compacts dkappa = kappa(p0 + dp) - kappa(p0). Closed forms with the parameters
    that give the same plate sinkage (48-50 mm at 80 kPa on the coarse bed): from 13 to
    45 kPa (a 20 kPa box, its end-wall zone), the linear law compacts (45 - 13) / H = 9.0 %,
    the exponential lambda* ln(45 / 13) = 3.1 %, DiMaggio-Sandler W (e^(-12 / 3) - e^(-44 /
    3)) = 0.18 %; from the surface (1 kPa) to 53 kPa (below the plate) 14.6 %, 9.9 %, 9.6 %."""
    lin = _card(356e3, 1.0)
    ex = _card(40e3, 0.0)
    ds = _card(31.25e3, -0.096)

    def rise(c, a, b):
        return float(c.cap_strain_at(b) - c.cap_strain_at(a))

    assert rise(lin, 13e3, 45e3) == pytest.approx(32e3 / 356e3, rel=1e-12)
    assert rise(ex, 13e3, 45e3) == pytest.approx(0.025 * math.log(45 / 13), rel=1e-12)
    assert rise(ds, 13e3, 45e3) == pytest.approx(
        0.096 * (math.exp(-12 / 3) - math.exp(-44 / 3)), rel=1e-9)
    assert rise(ds, 13e3, 45e3) < 0.05 * rise(lin, 13e3, 45e3)
    assert rise(ds, 1e3, 53e3) > 0.6 * rise(lin, 1e3, 53e3)


def test_cap_law_fields():
    """Card: the named law and its kernel code; W and lambda* read back; inverse pairs
    exact; the dictionary round trip keeps the law."""
    assert _card(356e3, 1.0).cap_law == "power"
    assert _card(356e3, 1.0).cap_law_code == kc.CAP_POWER
    ex = _card(40e3, 0.0)
    assert ex.cap_law == "exponential" and ex.cap_law_code == kc.CAP_EXPONENTIAL
    assert ex.cap_compression_index == pytest.approx(0.025)
    ds = _card(31.25e3, -0.096)
    assert ds.cap_law == "dimaggio_sandler" and ds.cap_law_code == kc.CAP_DIMAGGIO_SANDLER
    assert ds.cap_locking_strain == 0.096 and ds.cap_param == 0.096
    for c in (ex, ds, _card(6.15e6, 0.8)):
        p = np.array([2e3, 1e4, 4e4])
        assert np.allclose(c.cap_pressure_at(c.cap_strain_at(p)), p, rtol=1e-10)
    assert np.isinf(ds.cap_pressure_at(0.096))
    for c in (ex, ds, _card(6.15e6, 0.8)):
        d = SoilCard.from_dict(c.as_dict())
        assert d == dataclasses.replace(c) and d.cap_law == c.cap_law


@pytest.mark.parametrize("law", sorted(LAWS))
def test_older_sign_encoding_reads_as_the_named_law(law):
    """A card written with the law in the sign of cap_exponent (and no cap_law), directly
    or as a JSON card (the shipped clayey-loam card is one), equals the named-law card."""
    h, m = LAWS[law]
    old = SoilCard(1440.0, K, G, 5e6, math.radians(30.0), name="t", cap_pressure=P_C0,
                   cap_modulus=h, cap_exponent=m)
    assert old == _card(h, m)
    d = _card(h, m).as_dict()
    for key in ("cap_law", "cap_locking_strain_1"):
        del d[key]
    d["cap_exponent_1"] = m
    assert SoilCard.from_dict(d) == _card(h, m)


def test_shipped_clayey_loam_card_keeps_its_law_and_numbers():
    """The shipped clayey-loam card file (older encoding cap_exponent_1 = -0.0933) reads as
    the DiMaggio-Sandler law with W = 0.0933 exactly, kernel code 2."""
    from fe_backend.soil.calibrate import load_calibrated_card

    card = load_calibrated_card("clayey_loam")
    assert card.cap_law == "dimaggio_sandler" and card.cap_locking_strain == 0.0933
    assert (card.cap_law_code, card.cap_param) == (kc.CAP_DIMAGGIO_SANDLER, 0.0933)
    assert (card.cap_pressure, card.cap_modulus) == (1000.0, 31250.0)


# ---- frozen copy of the sign-encoded kernels (before the named law), the bit-for-bit
# reference: m > 0 power, m = 0 exponential, m = -W DiMaggio-Sandler

@njit_serial
def _old_cap_pressure(kappa, p_c0, cap_modulus, cap_exponent):
    if kappa <= 0.0:
        return p_c0
    if cap_exponent < 0.0:
        w = -cap_exponent
        if kappa >= w:
            return 1e300
        return p_c0 - cap_modulus * w * math.log1p(-kappa / w)
    if cap_exponent == 0.0:
        return p_c0 * math.exp(min(cap_modulus * kappa / p_c0, 700.0))
    return p_c0 + cap_modulus * kappa ** cap_exponent


@njit_serial
def _old_cap_slope(kappa, p_c0, cap_modulus, cap_exponent):
    if cap_exponent < 0.0:
        w = -cap_exponent
        if kappa >= w:
            return 1e300
        return cap_modulus * w / (w - kappa)
    if cap_exponent == 0.0:
        return cap_modulus * math.exp(min(cap_modulus * kappa / p_c0, 700.0))
    return cap_modulus * cap_exponent * kappa ** (cap_exponent - 1.0)


@njit_serial
def _old_cap_return(s, kappa, bulk, p_c0, cap_modulus, cap_exponent):
    p = -(s[0] + s[1] + s[2]) / 3.0
    pc = _old_cap_pressure(kappa, p_c0, cap_modulus, cap_exponent)
    if p <= pc:
        return 0.0
    lo = 0.0
    hi = (p - p_c0) / bulk
    if cap_exponent < 0.0:
        d_lock = -cap_exponent * (1.0 - 1e-12) - kappa
        if d_lock <= 0.0:
            return 0.0
        if p - bulk * d_lock >= _old_cap_pressure(kappa + d_lock, p_c0, cap_modulus,
                                                  cap_exponent):
            s[0] += bulk * d_lock
            s[1] += bulk * d_lock
            s[2] += bulk * d_lock
            return d_lock
        if hi > d_lock:
            hi = d_lock
    d = (p - pc) / bulk
    if d > hi:
        d = hi
    tol = 1e-14 * hi + 1e-300
    for _it in range(100):
        kd = kappa + d
        g = p - bulk * d - _old_cap_pressure(kd, p_c0, cap_modulus, cap_exponent)
        if g > 0.0:
            lo = d
        else:
            hi = d
        dg = bulk
        if kd > 0.0:
            dg += _old_cap_slope(kd, p_c0, cap_modulus, cap_exponent)
        dn = d + g / dg
        if not (lo < dn < hi):
            dn = 0.5 * (lo + hi)
        if abs(dn - d) <= tol or hi - lo <= tol:
            d = dn
            break
        d = dn
    shift = bulk * d
    s[0] += shift
    s[1] += shift
    s[2] += shift
    return d


@pytest.mark.parametrize("law", sorted(LAWS))
def test_named_law_kernels_equal_the_sign_encoded_kernels_bit_for_bit(law):
    """2000 random trial states (mean pressure 0-400 kPa, deviator up to 50 kPa, kappa from
    0 to past the DiMaggio-Sandler lock): cap pressure, slope and the cap return (stress and
    compaction increment) of the named-law kernel (code, parameter from the card) equal the
    frozen sign-encoded kernel exactly (==, no tolerance)."""
    h, m = LAWS[law]
    card = _card(h, m)
    code, par = card.cap_law_code, card.cap_param
    rng = np.random.default_rng(5)
    for _ in range(2000):
        kappa = float(rng.uniform(0.0, 0.12)) if rng.random() < 0.9 else 0.0
        s = np.empty(6)
        s[:3] = -rng.uniform(0.0, 4e5) + rng.uniform(-5e4, 5e4, 3)
        s[3:] = rng.uniform(-2e4, 2e4, 3)
        a, b = s.copy(), s.copy()
        assert (kc.cap_pressure(kappa, P_C0, h, code, par)
                == _old_cap_pressure(kappa, P_C0, h, m))
        if kappa > 0.0:
            assert kc.cap_slope(kappa, P_C0, h, code, par) == _old_cap_slope(kappa, P_C0, h, m)
        d_new = kc.cap_return(a, kappa, K, P_C0, h, code, par)
        d_old = _old_cap_return(b, kappa, K, P_C0, h, m)
        assert d_new == d_old
        assert np.array_equal(a, b)


def test_cap_law_refusals():
    """Bad cap laws are refused naming the field: W >= 1 (older encoding m = -1), an unknown
    law, a power law with m <= 0, DiMaggio-Sandler without W, W or an exponent given to a law
    that does not use it, the exponential law with p_c0 0; properties of another law."""
    with pytest.raises(ParameterError, match="cap_locking_strain"):
        _card(1e4, -1.0)
    with pytest.raises(ParameterError, match="cap_exponent"):
        SoilCard(1440.0, K, G, 1e3, 0.5, cap_pressure=1e3, cap_modulus=1e4, cap_exponent=-1.0)
    base = dict(density=1440.0, bulk_modulus=K, shear_modulus=G, cohesion=1e3,
                friction_angle=0.5, cap_pressure=1e3, cap_modulus=1e4)
    for kwargs, field in ((dict(cap_law="cam_clay"), "cap_law"),
                          (dict(cap_law="power", cap_exponent=0.0), "cap_exponent"),
                          (dict(cap_law="dimaggio_sandler"), "cap_locking_strain"),
                          (dict(cap_law="dimaggio_sandler", cap_locking_strain=1.0),
                           "cap_locking_strain"),
                          (dict(cap_law="power", cap_locking_strain=0.1), "cap_locking_strain"),
                          (dict(cap_law="exponential", cap_exponent=0.8), "cap_exponent")):
        with pytest.raises(ParameterError, match=field):
            SoilCard(**base, **kwargs)
    with pytest.raises(ParameterError, match="cap_pressure > 0"):
        SoilCard(**{**base, "cap_pressure": 0.0}, cap_law="exponential")
    with pytest.raises(ParameterError, match="cap_compression_index"):
        _ = _card(356e3, 1.0).cap_compression_index


def test_preconsolidated_box_state_is_normally_consolidated_under_the_load():
    """ShearBoxRig(preconsolidated=True) starts from the sample consolidated under its normal
    pressure p_n: sigma_zz = -(rho g d + p_n), sigma_xx = sigma_yy = K0 sigma_zz with
    K0 = 1 - sin(phi) (Jaky), and kappa on the cap of that mean stress (normally
    consolidated: p = p_c(kappa) where p >= p_c0)."""
    from fe_backend.soil.box import Box
    from fe_backend.soil.particles import lattice_block
    from fe_backend.soil.rigs import _add_surcharge
    from fe_backend.soil.solver import SPHSettings, SPHSolver

    card = dataclasses.replace(_card(31.25e3, -0.096), cohesion=14e3,
                               friction_angle=math.radians(38.8))
    parts = lattice_block((0, 0, 0), (0.2, 0.1, 0.12), 0.02, card.density)
    solver = SPHSolver(card, parts, Box((0, 0, 0), (0.2, 0.1, 0.3)), SPHSettings(spacing=0.02))
    solver.set_geostatic(surface=0.12)
    _add_surcharge(solver, 20e3)
    n = solver.n
    depth = 0.12 - solver.x[:n, 2]
    szz = -(card.density * 9.81 * depth + 20e3)
    k0 = 1.0 - math.sin(card.friction_angle)
    np.testing.assert_allclose(solver.sigma[:n, 2], szz, rtol=1e-3)
    np.testing.assert_allclose(solver.sigma[:n, 0], k0 * solver.sigma[:n, 2], rtol=1e-12)
    p = -solver.sigma[:n, :3].sum(axis=1) / 3.0
    np.testing.assert_allclose(card.cap_pressure_at(solver.kappa[:n]), p, rtol=1e-9)

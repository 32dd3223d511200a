"""The study's relations (identify.relations) against closed forms and their own inverses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from identify import relations as rel


def test_split_series_parallel_solves_both_relations():
    """k_bz + k_vr = m_b omega^2 (belt mode) and 1/k_tot = 1/k_bz + 1/k_vr (static series):
    the returned pair satisfies both to round-off, larger root first (the study's choice)."""
    k_bz0, k_vr0, m_b = 2.3e6, 6.8e5, 37.2
    omega = math.sqrt((k_bz0 + k_vr0) / m_b)
    k_tot = 1 / (1 / k_bz0 + 1 / k_vr0)
    k_bz, k_vr = rel.split_series_parallel(k_tot, omega, m_b)
    assert k_bz == pytest.approx(k_bz0, rel=1e-12)
    assert k_vr == pytest.approx(k_vr0, rel=1e-12)
    assert k_bz > k_vr


def test_split_reproduces_table_6_2_from_its_printed_inputs():
    """Table 6-2, 3000 N / 103 kPa: k_tot = 525.9 kN/m, omega = 284.6 rad/s, m_b = 37.2 kg give
    k_bz = 2,334.2 and k_vr = 678.8 kN/m as printed (to 0.05 kN/m)."""
    k_bz, k_vr = rel.split_series_parallel(525.9e3, 284.6, 37.2)
    assert k_bz / 1e3 == pytest.approx(2334.2, abs=0.5)
    assert k_vr / 1e3 == pytest.approx(678.8, abs=0.05)


def test_split_is_infeasible_below_four_k_tot():
    """Real roots need m_b omega^2 >= 4 k_tot; at equality the springs are equal, 2 k_tot."""
    k_tot, m = 5e5, 37.2
    w_eq = math.sqrt(4 * k_tot / m)
    k1, k2 = rel.split_series_parallel(k_tot, w_eq, m)
    assert k1 == pytest.approx(2 * k_tot, rel=1e-6) and k2 == pytest.approx(2 * k_tot, rel=1e-6)
    with pytest.raises(rel.InfeasibleRelation, match="4 k_tot"):
        rel.split_series_parallel(k_tot, 0.99 * w_eq, m)


def test_series_and_remainder_are_inverse():
    """Two equal springs in series give half; the remainder of a series total recovers the
    other element, and is negative when the 'total' is stiffer than the known element."""
    assert rel.series(4.0, 4.0) == pytest.approx(2.0)
    assert rel.series(3.0, 6.0, 2.0) == pytest.approx(1.0)
    tot = rel.series(3e5, 7e5)
    assert rel.series_remainder(tot, 3e5) == pytest.approx(7e5)
    assert rel.series_remainder(4e5, 3e5) < 0


def test_vertical_damping_variants_share_the_modal_damping():
    """Both variants satisfy Eq. 6-7, c_bz + c_vr = 2 zeta sqrt((k_bz + k_vr) m_b), and Eq. 6-5
    for c_tot; the consistent split has equal c/k (one loss factor); the printed c_vr is
    2 zeta sqrt(k_vr (m_b + m_a)) (Table 6-3: 675.39 N s/m at k_vr = 678.8 kN/m)."""
    k_bz, k_vr, m_b, m_a, z = 2334.2e3, 678.8e3, 37.2, 30.0, 0.05
    modal = 2 * z * math.sqrt((k_bz + k_vr) * m_b)
    for variant in ("printed", "consistent"):
        c_bz, c_vr, c_tot = rel.vertical_damping(k_bz, k_vr, m_b, z, m_a=m_a, variant=variant)
        assert c_bz + c_vr == pytest.approx(modal, rel=1e-12)
        assert c_tot == pytest.approx(c_bz * c_vr / (c_bz + c_vr), rel=1e-12)
    c_bz, c_vr, _ = rel.vertical_damping(k_bz, k_vr, m_b, z, m_a=m_a, variant="printed")
    assert c_vr == pytest.approx(675.39, abs=0.01)
    assert c_bz == pytest.approx(383.31, abs=0.05)
    c_bz, c_vr, _ = rel.vertical_damping(k_bz, k_vr, m_b, z, variant="consistent")
    assert c_bz / k_bz == pytest.approx(c_vr / k_vr, rel=1e-12)


def test_printed_damping_split_can_be_infeasible():
    """With the rim mass in Eq. 6-6, a residual spring near k_bz leaves c_bz <= 0."""
    with pytest.raises(rel.InfeasibleRelation, match="c_bz"):
        rel.vertical_damping(1e6, 1e6, 37.2, 0.05, m_a=120.0, variant="printed")


def test_log_decrement_chain_recovers_an_exact_oscillator():
    """Two successive peaks of x = e^{-zeta wn t} cos(wd t), one damped period apart, give
    delta = zeta wn tau_d, and the chain returns zeta, omega_n and c = 2 m zeta omega_n exactly."""
    m, k, zeta = 67.2, 2.5e5, 0.12
    wn = math.sqrt(k / m)
    wd = wn * math.sqrt(1 - zeta ** 2)
    tau = 2 * math.pi / wd
    x1, x2 = 1.0, math.exp(-zeta * wn * tau)
    out = rel.log_decrement_chain(rel.log_decrement(x1, x2), tau, m)
    assert out["xi"] == pytest.approx(zeta, rel=1e-12)
    assert out["omega_n"] == pytest.approx(wn, rel=1e-12)
    assert out["omega_d"] == pytest.approx(wd, rel=1e-12)
    assert out["c"] == pytest.approx(2 * m * zeta * wn, rel=1e-12)
    assert rel.effective_mass(k, out["omega_n"]) == pytest.approx(m, rel=1e-12)
    assert rel.rotational_stiffness_from_frequency(m, wn) == pytest.approx(k, rel=1e-12)


def test_tread_relations_reproduce_table_6_6():
    """k_cx = k_k / (2a / 2): 15.3 kN per unit slip over 0.477 m gives 64.2 kN/m; k_k / v_tr:
    15.3 kN / 7.31 m/s gives 2.1 kN s/m (Table 6-6, 3000 N, 103 kPa)."""
    assert rel.tread_stiffness(15.3e3, 0.477) / 1e3 == pytest.approx(64.2, abs=0.05)
    assert rel.tread_damping(15.3e3, 7.31) / 1e3 == pytest.approx(2.1, abs=0.05)


def test_lateral_soil_stiffness_variants():
    """Eq. 6-44 inverts a series pair; with k_l_tot_soil > k_l (the study's data) it is
    negative, and its magnitude is what Table 6-13 prints (691.238 kN/m at 3 kN, 103 kPa);
    the parallel reading needs k_l_tot_soil > k_l."""
    k_l, k_soil = 2.2e5, 6e5
    tot = rel.series(k_l, k_soil)
    assert rel.lateral_soil_stiffness(tot, k_l) == pytest.approx(k_soil)
    printed = rel.lateral_soil_stiffness(311.850e3, 214.899e3)
    assert printed < 0 and -printed / 1e3 == pytest.approx(691.238, abs=0.05)
    assert rel.lateral_soil_stiffness(311.85e3, 214.9e3, variant="parallel") == pytest.approx(
        96.95e3)
    with pytest.raises(rel.InfeasibleRelation):
        rel.lateral_soil_stiffness(tot, k_l, variant="parallel")


def test_relaxation_length_and_rolling_resistance():
    """sigma = k_f / k_l_tot_soil: 17.690 kN/rad over 311.850 kN/m is 0.057 m (Table 6-16);
    RRC = |F_x| / F_z."""
    assert rel.relaxation_length(17.69e3, 311.85e3) == pytest.approx(0.0567, abs=5e-4)
    assert rel.rolling_resistance(-597.0, 3000.0) == pytest.approx(0.199)


@pytest.mark.parametrize("nu", [-0.9, -0.2, 0.0, 0.3, 0.49])
def test_elastic_constants_round_trip(nu):
    """K = E / (3 (1 - 2 nu)), G = E / (2 (1 + nu)) give back nu and E."""
    E = 10e6
    K, G = E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))
    assert rel.poisson_from_bulk_shear(K, G) == pytest.approx(nu, abs=1e-12)
    assert rel.young_from_bulk_shear(K, G) == pytest.approx(E, rel=1e-12)


def test_poisson_negative_exactly_when_shear_exceeds_one_and_a_half_bulk():
    """nu < 0 iff G > 1.5 K; the study's clayey loam card (K = 2.5, G = 7 MPa) gives -0.224."""
    K = 2.5e6
    for G in np.linspace(0.5e6, 8e6, 16):
        assert (rel.poisson_from_bulk_shear(K, G) < 0) == (G > 1.5 * K)
    assert rel.poisson_from_bulk_shear(2.5e6, 7e6) == pytest.approx(-0.2241, abs=1e-4)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="k_tot"):
        rel.split_series_parallel(float("nan"), 100.0, 37.2)
    with pytest.raises(ValueError, match="zeta"):
        rel.undamped_omega(0.02, 1.2)
    with pytest.raises(ValueError, match="variant"):
        rel.vertical_damping(1e6, 1e5, 37.2, 0.05, variant="other")

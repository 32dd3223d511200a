"""Units: lookup, conversion between compatible units, and column-name splitting."""

import math

import numpy as np
import pytest

from rigidring.units import (UNITS, UnitError, column_name, convert, from_si, split_column,
                             to_si, unit)


@pytest.mark.parametrize("printed,token,factor", [
    ("kN/m", "kN_per_m", 1e3), ("Ns/m", "N_s_per_m", 1.0), ("kN.m/rad", "kN_m_per_rad", 1e3),
    ("kN.m.s/rad", "kN_m_s_per_rad", 1e3), ("kN/unit slip", "kN_per_unit_slip", 1e3),
    ("mm", "mm", 1e-3), ("kPa", "kPa", 1e3), ("-", "1", 1.0), ("rpm", "rpm", 2 * math.pi / 60),
    ("deg", "deg", math.pi / 180), ("km/h", "km_per_h", 1 / 3.6),
])
def test_printed_spellings_map_to_tokens_and_factors(printed, token, factor):
    u = unit(printed)
    assert u.token == token and u.factor == pytest.approx(factor, rel=1e-15)
    assert unit(token) is u


def test_every_token_is_self_consistent():
    """Each token looks itself up; its SI token is a known unit with factor 1."""
    for u in UNITS:
        assert unit(u.token) is u
        assert unit(u.si).factor == 1.0 and unit(u.si).si == u.si


def test_conversion_round_trip_and_incompatible():
    x = np.array([1.0, 2.5, -3.0])
    np.testing.assert_allclose(from_si(to_si(x, "kN_per_m"), "kN_per_m"), x, rtol=1e-15)
    assert convert(11776.6, "kN/m", "N_per_m") == pytest.approx(11776600.0, rel=1e-15)
    assert convert(193.0, "kPa", "MPa") == pytest.approx(0.193, rel=1e-15)
    with pytest.raises(UnitError, match="different dimensions"):
        convert(1.0, "kN/m", "kN.s/m")
    with pytest.raises(UnitError, match="unknown unit 'furlong'"):
        unit("furlong")


@pytest.mark.parametrize("column,expected", [
    ("t_s", ("t", "s")), ("t_ms", ("t", "ms")), ("k_bz_N_per_m", ("k_bz", "N_per_m")),
    ("c_bz_kN_s_per_m", ("c_bz", "kN_s_per_m")),
    ("c_btheta_N_m_s_per_rad", ("c_btheta", "N_m_s_per_rad")),
    ("k_k_soil_N_per_unit_slip", ("k_k_soil", "N_per_unit_slip")),
    ("2a_soil_m", ("2a_soil", "m")), ("zeta_1", ("zeta", "1")),
    ("pressure_kPa", ("pressure", "kPa")), ("torque_kN_m", ("torque", "kN_m")),
])
def test_split_column_takes_longest_unit(column, expected):
    assert split_column(column) == expected
    assert column_name(*expected) == column


@pytest.mark.parametrize("column", ["y", "force", "k_bz_furlong", "_N"])
def test_split_column_refuses_names_without_unit(column):
    with pytest.raises(UnitError, match="does not end in a unit"):
        split_column(column)


def test_bekker_moduli_convert_to_si():
    """LETE sand k_c = 102 kN/m^(n+1), k_phi = 5301 kN/m^(n+2) (Wong): kN -> N is 1e3 for any
    n because the length unit stays the metre."""
    assert convert(102.0, "kN/m^(n+1)", "N_per_m_n1") == pytest.approx(102e3, rel=1e-15)
    assert to_si(5301.0, "kN_per_m_n2") == pytest.approx(5.301e6, rel=1e-15)
    assert unit("kN_per_m_n2").si == "N_per_m_n2"
    with pytest.raises(UnitError):
        convert(1.0, "kN_per_m_n1", "N_per_m_n2")

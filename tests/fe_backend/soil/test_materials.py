"""Soil cards: conversions between elastic constants, the study's card form, refusals."""

import math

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

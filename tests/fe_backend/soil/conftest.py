import math

import pytest

from fe_backend.soil.materials import SoilCard


@pytest.fixture
def sand_card():
    """A cohesionless sand-like card: rho 1500 kg/m^3, E 5 MPa, nu 0.3, phi 30 deg, psi 0."""
    return SoilCard.from_young(1500.0, 5e6, 0.3, 0.0, math.radians(30.0), 0.0, name="sand")

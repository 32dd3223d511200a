"""LETE sand target of issue #5: the published pressure-sinkage curve and the box strength.

Targets (Wong 2008): Bekker p = (k_c / b + k_phi) z^n, n = 0.79, k_c = 102 kN/m^(n+1),
k_phi = 5301 kN/m^(n+2), b = 0.15 m (plate radius), 0-200 kPa, sinkage within 5 %;
Mohr-Coulomb c = 1.3 kPa within 1 kPa and phi = 31.1 deg within 1 deg (shear box). The
preset ``fe_backend/soil/data/calibration_lete_sand.json`` carries both (``targets.bekker``
and ``targets.mohr_coulomb``) for the 25 mm bed, on which the Mohr-Coulomb plate limit has
converged to within 6.4 % of Terzaghi/Vesic (``test_sph_bearing.py``); the shipped card is
checked against them in ``test_soil_calibration.py``.

History of the search (25 mm bed, one thread): with the card holding exactly the box
strength (Mohr-Coulomb, psi = 0: 37.1 deg, c 1.63 kPa) no cap reached 200 kPa in Bekker's
shape: the best (DiMaggio-Sandler W 0.0035, H 4.571 MPa) read -21.5 .. +2.7 % at 20-160 kPa
and +19.8, +64.6 % at 180, 200 kPa, the plate failing near the Mohr-Coulomb limit (232 kPa on
this bed); and the box read c 5.8 kPa from the peak of an oscillating 25 kPa record. The
same cap at 40 and 45 deg keeps Bekker's shape to 200 kPa (errors flat, -16..-24 % and
-27..-33 %), a contractive psi = -13 deg fails at 40 kPa; so the preset fits phi and c with
the cap and G against the plate and the box's ultimate strength at once (``"fit": "joint"``).
"""

import math

import numpy as np
import pytest

from fe_backend.soil.calibrate import load_preset, parse_spec, plate_residuals

def _spec():
    return parse_spec(load_preset("lete_sand"))


class _BekkerRunner:
    """Stands in for the plate rig: returns the target curve itself, sampled every 0.05 mm."""

    def __init__(self, k, n):
        self.k, self.n = k, n

    def plate(self, card, radius, max_pressure, rig):
        z = np.arange(0.0, 0.03, 5e-5)
        return {"sinkage_m": z.tolist(), "pressure_Pa": (self.k * z ** self.n).tolist()}


def test_target_carries_the_published_curve_and_strength():
    """The preset holds the Bekker curve (ten rows 20-200 kPa) and c, phi with their
    tolerances; its rigs are the 25 mm plate bed and the preconsolidated box read at its
    ultimate strength; the cap law is DiMaggio-Sandler, and the joint fit frees W, H, G, c
    and phi."""
    spec = _spec()
    b = spec.bekker
    assert (b["n"], b["k_c"], b["k_phi"], b["radius"]) == (0.79, 102e3, 5301e3, 0.15)
    assert (b["max_pressure"], b["tol"]) == (200e3, 0.05)
    st = spec.strength
    assert st["c"] == 1.3e3 and math.degrees(st["phi"]) == pytest.approx(31.1)
    assert (st["tol_c"], math.degrees(st["tol_phi"])) == (1e3, pytest.approx(1.0))
    assert spec.plate_rig["spacing"] == 0.025 and spec.box_rig["preconsolidated"] is True
    assert spec.card.cap_law == "dimaggio_sandler" and spec.card.yield_surface == "mohr_coulomb"
    assert {p.name for p in spec.free} == {"cap_modulus", "cap_locking_strain", "shear_modulus",
                                           "friction_angle", "cohesion"}
    assert (spec.fit, spec.box_strength) == ("joint", "ultimate")


def test_residuals_of_the_published_curve_itself_are_zero():
    """A plate curve that is the Bekker law itself gives residuals below 0.5 % at every
    pressure (linear interpolation between 0.05 mm samples), and the wanted sinkage is the
    closed form z = (p / (k_c / b + k_phi))^(1/n): 0.7348 mm at 20 kPa, 5.635 mm at 100 kPa,
    13.55 mm at 200 kPa."""
    spec = _spec()
    b = spec.bekker
    k = b["k_c"] / b["radius"] + b["k_phi"]
    rows = plate_residuals(spec, _BekkerRunner(k, b["n"]), spec.card)
    assert [r["pressure_Pa"] for r in rows] == pytest.approx(np.linspace(20e3, 200e3, 10))
    assert max(abs(r["error_rel"]) for r in rows) < 5e-3
    want = [r["want_m"] for r in rows]
    assert want[0] == pytest.approx(0.7348e-3, rel=1e-3)
    assert want[4] == pytest.approx(5.635e-3, rel=1e-3)
    assert want[9] == pytest.approx(13.55e-3, rel=1e-3)

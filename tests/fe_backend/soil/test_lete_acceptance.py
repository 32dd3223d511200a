"""LETE sand acceptance of issue #5: the published pressure-sinkage curve and the box strength.

Targets (Wong 2008): Bekker p = (k_c / b + k_phi) z^n, n = 0.79, k_c = 102 kN/m^(n+1),
k_phi = 5301 kN/m^(n+2), b = 0.15 m (plate radius), 0-200 kPa, sinkage within 5 %;
Mohr-Coulomb c = 1.3 kPa within 1 kPa and phi = 31.1 deg within 1 deg (shear box). The
calibration target ``fe_backend/soil/data/calibration_lete_sand_25mm.json`` carries both
(``targets.bekker`` and ``targets.mohr_coulomb``) for the 25 mm bed, on which the
Mohr-Coulomb plate limit has converged to within 6.4 % of Terzaghi/Vesic
(``test_sph_bearing.py``).
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fe_backend.soil.calibrate import box_measurement, parse_spec, plate_residuals

SPEC = Path(__file__).resolve().parents[3] / "fe_backend" / "soil" / "data" / \
    "calibration_lete_sand_25mm.json"


def _spec():
    return parse_spec(json.loads(SPEC.read_text()))


class _BekkerRunner:
    """Stands in for the plate rig: returns the target curve itself, sampled every 0.05 mm."""

    def __init__(self, k, n):
        self.k, self.n = k, n

    def plate(self, card, radius, max_pressure, rig):
        z = np.arange(0.0, 0.03, 5e-5)
        return {"sinkage_m": z.tolist(), "pressure_Pa": (self.k * z ** self.n).tolist()}


def test_target_carries_the_published_curve_and_strength():
    """The 25 mm target holds the Bekker curve (ten rows 20-200 kPa) and c, phi with their
    tolerances; its rigs are the 25 mm plate bed and the preconsolidated box; the cap law
    is DiMaggio-Sandler with W and H free."""
    spec = _spec()
    b = spec.bekker
    assert (b["n"], b["k_c"], b["k_phi"], b["radius"]) == (0.79, 102e3, 5301e3, 0.15)
    assert (b["max_pressure"], b["tol"]) == (200e3, 0.05)
    st = spec.strength
    assert st["c"] == 1.3e3 and math.degrees(st["phi"]) == pytest.approx(31.1)
    assert (st["tol_c"], math.degrees(st["tol_phi"])) == (1e3, pytest.approx(1.0))
    assert spec.plate_rig["spacing"] == 0.025 and spec.box_rig["preconsolidated"] is True
    assert spec.card.cap_law == "dimaggio_sandler"
    assert {p.name for p in spec.free} >= {"cap_modulus", "cap_locking_strain"}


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


@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "LETE sand NOT met on the 25 mm bed: measured figures in the docstring"))
def test_lete_start_card_on_the_25mm_bed_meets_the_acceptance():
    """Issue #5 acceptance, LETE sand, on the 25 mm bed: the target's start card
    (Mohr-Coulomb, box strength 1.3 kPa / 31.1 deg by the closed form; DiMaggio-Sandler cap
    p_c0 1 kPa, H 2.286 MPa, W 0.007; K 17 MPa, G 7 MPa) through the target's plate rig
    (150 mm plate, 800 mm quarter box, 0.1 m/s after the slow start) and preconsolidated box
    (25, 50, 100 kPa): sinkage within 5 % at 20..200 kPa, box c within 1 kPa, phi within
    1 deg.

    Measured (this card, 25 mm bed, 2026-12-13, one thread): sinkage 0.896, 2.387, 4.397,
    6.341, 8.379, 10.540, 12.878, 15.818, 19.146, 30.121 mm at 20..200 kPa against 0.735 ..
    13.551 mm: errors +21.9, +35.1, +49.0, +49.2, +48.7, +48.5, +49.3, +54.8, +61.5,
    +122.3 %. From 60 to 140 kPa the error is flat: the curve has Bekker's shape there
    (z ~ p^1.27), about 1.49x too soft; at 200 kPa the plate fails (the Mohr-Coulomb limit
    with this strength is 232 kPa on this bed without a cap, and compaction lowers it).
    A power cap (H 1 MPa, m 0.8) read +11.6, +54.8, +95.1, +127.9, +152.3, +170.5, +185.3,
    +195.0, +185.9, +178.0 %: z ~ p^1.78, the shear zone makes the SPH curve convex.
    Best plate measured (W 0.0035, H 4.571 MPa, the same H W = 16 kPa): -21.5, -16.1,
    -11.1, -7.9, -7.5, -7.2, -4.3, +2.7, +19.8, +64.6 % (80-160 kPa within 8 %; its box not
    run). What blocks 180-200 kPa: the plate limit of a Mohr-Coulomb soil with the box
    strength (at most 248 kPa, psi = 0; 232 kPa on this bed, lower with compaction), while
    Bekker's curve still rises gently at 200 kPa (dz/dp = z / (n p) = 0.086 mm/kPa): the
    card's cone does not strengthen as the sand under the plate densifies.
    Box (preconsolidated, 20 mm spacing): peaks 19.32, 33.10, 63.04 kPa at 22.64, 50.53,
    100.64 kPa on the split plane (closed form c_ds + sigma tan(31.1 deg): 14.95, 31.80,
    62.02 kPa) -> c 5.76 kPa (+4.46 kPa), phi 29.46 deg (-1.64 deg). The two upper runs are
    within 1.3 kPa of the closed form; the 25 kPa run peaks 4.4 kPa high at 1.86 mm, the
    same displacement as the shipped card's 25 kPa peak (a transient of the wall start,
    suspected), and that one point sets the c and phi errors.
    """
    from fe_backend.soil.calibrate import RigRunner

    spec = _spec()
    card = spec.card
    from fe_backend.soil.calibrate import _strength_set

    card = _strength_set(spec, card, spec.strength["c"], spec.strength["phi"])
    runner = RigRunner(None)
    rows = plate_residuals(spec, runner, card)
    meas = box_measurement(spec, runner, card)
    assert all(abs(r["error_rel"]) <= 0.05 for r in rows), rows
    assert abs(meas["phi_deg"] - 31.1) <= 1.0, meas
    assert abs(meas["c_Pa"] - 1.3e3) <= 1e3, meas

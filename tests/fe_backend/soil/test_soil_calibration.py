"""Calibration of SPH soil cards: closed forms of the box strength, the search on a tiny rig
(recovers a known cap modulus), the resumable cache, and (slow) the shipped cards against the
acceptance tolerances of issue #5."""

import dataclasses
import json
import math

import pytest

from fe_backend.soil.calibrate import (CalibrationError, invert_box_strength,
                                       load_calibrated_card, load_preset, parse_spec,
                                       sinkage_at)
from fe_backend.soil.materials import SoilCard
from fe_backend.soil.rigs import box_strength


@pytest.mark.parametrize("phi_deg, psi_deg", [(20.0, 0.0), (30.0, 0.0), (38.0, 0.0),
                                              (30.0, 30.0), (30.0, 10.0)])
def test_box_strength_closed_form_and_its_inverse(phi_deg, psi_deg):
    """Davis's direct-shear strength of the plane-strain Drucker-Prager cone: associated flow
    (psi = phi) gives back (c, phi); psi = 0 gives tan(phi_ds) = 3 alpha_phi, c_ds = k_c; for
    psi = 0 the inverse returns the card's (c, phi) to 1e-12."""
    card = SoilCard(1500.0, 5e6, 2e6, 7e3, math.radians(phi_deg), math.radians(psi_deg))
    c_ds, phi_ds = box_strength(card)
    a_phi, _, k_c = card.drucker_prager()
    if psi_deg == phi_deg:
        assert c_ds == pytest.approx(7e3, rel=1e-12)
        assert phi_ds == pytest.approx(math.radians(phi_deg), rel=1e-12)
    elif psi_deg == 0.0:
        assert math.tan(phi_ds) == pytest.approx(3 * a_phi, rel=1e-12)
        assert c_ds == pytest.approx(k_c, rel=1e-12)
        c, phi = invert_box_strength(c_ds, phi_ds)
        assert c == pytest.approx(7e3, rel=1e-12) and phi == pytest.approx(card.friction_angle,
                                                                           rel=1e-12)
    else:  # dilatancy raises the box angle between the two limits
        lo = math.atan(3 * a_phi)
        assert lo < phi_ds < math.radians(phi_deg)
    # phi = 30 deg, psi = 0: 25.66 deg, not atan(sin 30 deg) = 26.57 deg
    if (phi_deg, psi_deg) == (30.0, 0.0):
        assert math.degrees(phi_ds) == pytest.approx(25.659, abs=1e-3)


def test_sinkage_at_interpolates_the_running_maximum():
    """Sinkage at a pressure: linear between samples of the running maximum of p (a dip in the
    record does not give a second crossing); beyond the last pressure, scaled by p / p_last."""
    curve = {"sinkage_m": [0.0, 0.01, 0.02, 0.03], "pressure_Pa": [0.0, 10e3, 8e3, 30e3]}
    assert sinkage_at(curve, 5e3) == pytest.approx(0.005)
    assert sinkage_at(curve, 20e3) == pytest.approx(0.02 + 0.01 * 10 / 20)
    assert sinkage_at(curve, 60e3) == pytest.approx(0.06)


def _example():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "examples" / "sph_calibration.py"
    spec = importlib.util.spec_from_file_location("sph_calibration", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_calibration_recovers_the_cap_modulus_on_a_tiny_plate_rig(tmp_path):
    """Round trip (examples/sph_calibration.py): the sinkage at 30 kPa of a tiny bed (100 mm
    plate, 50 mm spacing) with a cap modulus H = 0.1 MPa is the target; starting from
    H = 0.4 MPa, the search finds H within 3 % and the sinkage within its 1 % tolerance
    (z is about H^-0.6 here: 9.6 mm at 0.1 MPa, 6.2 mm at 0.2 MPa). Run again on the same
    cache, it makes no rig run and returns the same H (resumable)."""
    mod = _example()
    res = mod.result(cache_dir=tmp_path / "cache")
    assert abs(res["rel_error_1"]) < 0.03, res
    assert abs(res["sinkage_error_rel_1"]) <= 0.01, res
    assert res["rig_runs"] >= 3
    again = mod.result(cache_dir=tmp_path / "cache")
    assert again["rig_runs"] == 0
    assert again["found_cap_modulus_Pa"] == res["found_cap_modulus_Pa"]


def test_cache_key_changes_with_the_soil_code(tmp_path):
    """The rig-run cache key hashes the soil code: the same card and rig with another code
    hash give another key; :func:`code_hash` of a copy of the source tree equals the
    installed one, and changes when one byte of the stress kernel changes (so a runner made
    after a kernel change misses every run cached before it)."""
    import shutil
    from pathlib import Path

    from fe_backend.soil.calibrate import RigRunner, _CODE_FILES, _key, code_hash

    card = load_calibrated_card("lete_sand")
    rig = {"spacing": 0.05}
    assert _key("plate", card, rig, "a" * 64) != _key("plate", card, rig, "b" * 64)
    assert _key("plate", card, rig) == _key("plate", card, rig, code_hash())
    assert RigRunner(None).code == code_hash()
    root = Path(__file__).resolve().parents[3]
    for pattern in _CODE_FILES:
        for src in root.glob(pattern):
            dst = tmp_path / src.relative_to(root)
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
    assert code_hash(tmp_path) == code_hash()
    kernel = tmp_path / "fe_backend" / "_kernels" / "sph_constitutive.py"
    kernel.write_text(kernel.read_text() + "#")
    assert code_hash(tmp_path) != code_hash()


def test_spec_named_cap_law_and_the_older_encoding():
    """A spec's card takes the named cap law (``cap_law``, ``cap_locking_strain_1``) or the
    older sign encoding of ``cap_exponent_1``: both give the same card; a free parameter of
    another law, or a power-law exponent range reaching m <= 0, is refused naming the key."""
    base = {"study_card": "lete_sand", "friction_angle_deg": 31.1, "cap_pressure_Pa": 1e3,
            "cap_modulus_Pa": 3e4}
    targets = {"sinkage": [{"sinkage_m": 0.01, "pressure_Pa": 1e5}]}
    named = parse_spec({"card": {**base, "cap_law": "dimaggio_sandler",
                                 "cap_locking_strain_1": 0.09},
                        "free": {"cap_locking_strain_1": [0.02, 0.3]}, "targets": targets})
    older = parse_spec({"card": {**base, "cap_exponent_1": -0.09}, "targets": targets})
    assert named.card == older.card and named.card.cap_locking_strain == 0.09
    with pytest.raises(CalibrationError, match=r"free.cap_exponent_1.*dimaggio_sandler"):
        parse_spec({"card": {**base, "cap_exponent_1": -0.09},
                    "free": {"cap_exponent_1": [-0.3, -0.02]}, "targets": targets})
    with pytest.raises(CalibrationError, match=r"free.cap_exponent_1.*> 0"):
        parse_spec({"card": base, "free": {"cap_exponent_1": [-0.3, 1.0]},
                    "targets": targets})
    clay = parse_spec(load_preset("clayey_loam"))
    assert (clay.card.cap_law, clay.card.cap_locking_strain) == ("dimaggio_sandler", 0.0933)
    assert clay.free[0].name == "cap_locking_strain"


@pytest.mark.parametrize("edit, match", [
    (lambda s: s.pop("targets"), "targets"),
    (lambda s: s["free"].update(cap_modulus_Pa=[5.0]), r"free.cap_modulus_Pa"),
    (lambda s: s["free"].update(density_kg_per_m3=[1.0, 2.0]), "unknown key"),
    (lambda s: s["targets"]["sinkage"][0].pop("pressure_Pa"), r"sinkage\[0\].*pressure_Pa"),
    (lambda s: s["targets"].update(mohr_coulomb={"friction_angle_deg": 31.0}),
     "normal_pressures_Pa"),
    (lambda s: s["card"].update(study_card="peat"), "study_card"),
    (lambda s: s["shear_box"].update(preconsolidated="yes"), "preconsolidated"),
    (lambda s: s["shear_box"].update(strength="median"), r"shear_box.strength.*ultimate"),
    (lambda s: s.update(fit="global"), r"spec.fit.*joint"),
])
def test_bad_specs_are_refused_naming_the_key(edit, match):
    spec = {"card": {"study_card": "lete_sand", "friction_angle_deg": 31.1,
                     "cap_pressure_Pa": 1e3},
            "free": {"cap_modulus_Pa": [1e5, 1e8]},
            "targets": {"sinkage": [{"sinkage_m": 0.01, "pressure_Pa": 1e5}]},
            "shear_box": {"normal_pressures_Pa": [1e4]}}
    edit(spec)
    with pytest.raises(CalibrationError, match=match):
        parse_spec(spec)


def test_presets_parse():
    """Both shipped presets are valid specs with their issue targets."""
    clay = parse_spec(load_preset("clayey_loam"))
    assert clay.sinkage_points[0]["sinkage"] == 0.048
    assert math.degrees(clay.strength["phi"]) == pytest.approx(30.51)
    lete = parse_spec(load_preset("lete_sand"))
    assert lete.bekker["n"] == 0.79 and lete.bekker["k_phi"] == 5301e3
    with pytest.raises(CalibrationError, match="expected one of"):
        load_preset("peat")


def _shipped(name):
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "fe_backend" / "soil" / "data"
    return json.loads((path / f"card_{name}.json").read_text())


def _rerun_plate(name):
    from fe_backend.soil.calibrate import RigRunner, plate_residuals

    spec = parse_spec(load_preset(name))
    return plate_residuals(spec, RigRunner(None), load_calibrated_card(name))


def _rerun_box(name):
    from fe_backend.soil.calibrate import RigRunner, box_measurement

    spec = parse_spec(load_preset(name))
    return box_measurement(spec, RigRunner(None), load_calibrated_card(name))


@pytest.mark.slow
def test_shipped_clayey_loam_card_reproduces_the_measured_sinkage():
    """Issue #5 acceptance, clayey loam sinkage: the shipped card (DiMaggio-Sandler cap,
    W = 0.0933, p_c0 1 kPa, H 31.25 kPa; G 7 MPa, nu 0.3), rerun through the preset's plate
    rig (coarse 40 mm quarter bed, 150 mm plate, 800 mm box, slow start, no cache): sinkage
    at 80 kPa within 5 % of the measured 48 mm (calibrated: 48.68 mm, +1.4 %; the study:
    42 mm, -12.5 %); the rerun reproduces the shipped residual within 0.2 % (the rig is
    deterministic on one thread; the margin leaves room for kernel reorderings that change
    the round-off)."""
    (row,) = _rerun_plate("clayey_loam")
    assert abs(row["error_rel"]) <= 0.05, row
    assert abs(row["sinkage_m"] - 0.048) < abs(0.042 - 0.048)
    shipped = _shipped("clayey_loam")
    assert row["sinkage_m"] == pytest.approx(shipped["residuals"][0]["sinkage_m"], rel=2e-3)


@pytest.mark.slow
def test_shipped_clayey_loam_card_box_friction_angle():
    """Issue #5 acceptance, clayey loam friction angle: the preset's box (400 x 200 x 240 mm,
    20 mm spacing, samples consolidated under 20, 40, 80 kPa before shearing, slow start,
    18 mm) measures the friction angle within 1 deg of the measured 30.51 deg (and closer
    than the study's 28.42 deg). Calibrated: 30.43 deg (c 16.9 kPa; card phi 40.06 deg, one
    box correction from the closed-form 38.80 deg, which read 29.92 deg); peaks 34.8, 47.0,
    69.0 kPa at 30.4, 51.5, 88.7 kPa on the split plane, none at the end of travel. The first
    card (linear cap, soil consolidated in the rig) read 11.3 deg: its peaks were still
    rising along the soft cap."""
    meas = _rerun_box("clayey_loam")
    assert abs(meas["phi_deg"] - 30.51) <= 1.0, meas
    assert abs(meas["phi_deg"] - 30.51) < abs(28.42 - 30.51)
    assert not any(r["peak_at_end"] for r in meas["runs"]), meas
    shipped = _shipped("clayey_loam")["strength"]
    assert meas["phi_deg"] == pytest.approx(shipped["box_phi_deg"], abs=0.05)


@pytest.mark.slow
def test_shipped_lete_sand_card_meets_the_acceptance():
    """Issue #5 acceptance, LETE sand: Bekker curve (n 0.79, k_c 102 kN/m^(n+1), k_phi
    5301 kN/m^(n+2), 150 mm plate) within 5 % in sinkage from 20 to 200 kPa, and the box
    c within 1 kPa of 1.3 kPa and phi within 1 deg of 31.1 deg; both beat the study (its c
    25.65 kPa, +24.35 kPa; its curve 4.69 % off on a line of best fit, not per pressure).
    The shipped card (joint fit, Mohr-Coulomb, phi 38.56 deg, c 1.90 kPa, psi 0;
    DiMaggio-Sandler cap p_c0 1 kPa, H 3.05 MPa, W 0.00414; K 17 MPa, G 5.06 MPa), rerun
    through the preset's rigs without a cache (25 mm bed, 800 mm quarter box, 0.1 m/s after
    the slow start; box 20 mm spacing, preconsolidated at 25, 50, 100 kPa, ultimate
    strength), one thread: sinkage errors -4.27, -0.52, +1.22, +2.45, +2.86, +1.33, +0.03,
    +0.21, -1.19, -0.66 % at 20..200 kPa; box c 2.06 kPa (+0.76), phi 31.42 deg (+0.32).
    The rerun reproduces the stored residuals to 1e-9 (the rigs are deterministic on one
    thread)."""
    rows = _rerun_plate("lete_sand")
    meas = _rerun_box("lete_sand")
    assert all(abs(r["error_rel"]) <= 0.05 for r in rows), rows
    assert abs(meas["phi_deg"] - 31.1) <= 1.0, meas
    assert abs(meas["c_Pa"] - 1.3e3) <= 1e3, meas
    assert abs(meas["c_Pa"] - 1.3e3) < 25.65e3 - 1.3e3
    shipped = _shipped("lete_sand")
    for got, want in zip(rows, shipped["residuals"]):
        assert got["sinkage_m"] == pytest.approx(want["sinkage_m"], rel=1e-9)
    assert meas["c_Pa"] == pytest.approx(shipped["strength"]["box_c_Pa"], rel=1e-9)


def test_shipped_lete_sand_card_uses_only_the_box_tolerance():
    """The shipped LETE card (joint fit) is a Mohr-Coulomb card with the DiMaggio-Sandler cap
    whose closed-form box strength (Davis 1968, psi = 0: tan(phi_ds) = sin(phi), c_ds =
    c cos(phi)) lies within the box tolerances of the published c = 1.3 kPa, phi = 31.1 deg:
    the plate takes part of the tolerance, not another soil. Its stored residuals (rig runs
    at calibration, one thread) are all within tolerance, the box read at its ultimate
    strength."""
    card = load_calibrated_card("lete_sand")
    assert card.yield_surface == "mohr_coulomb" and card.cap_law == "dimaggio_sandler"
    c_ds, phi_ds = box_strength(card)
    assert abs(c_ds - 1.3e3) <= 1e3 and abs(math.degrees(phi_ds) - 31.1) <= 1.0
    data = _shipped("lete_sand")
    assert len(data["residuals"]) == 10 and data["within_tolerance"]
    assert all(abs(r["error_rel"]) <= r["tolerance_rel"] == 0.05 for r in data["residuals"])
    st = data["strength"]
    assert st["box_strength"] == "ultimate"
    assert abs(st["error_phi_deg"]) <= 1.0 and abs(st["error_c_Pa"]) <= 1e3


def test_shipped_clayey_loam_card_loads_with_its_residuals():
    """The shipped clayey-loam card has the DiMaggio-Sandler cap; its stored residuals (rig
    runs at calibration) are within the tolerances: sinkage at 80 kPa within 5 %, box
    friction angle within 1 deg of 30.51 deg. Its closed-form box angle (Davis 1968) is
    above the measured one by the box's empirical correction (31.1 deg against 30.43 read)."""
    card = load_calibrated_card("clayey_loam")
    assert card.has_cap and card.cap_law == "dimaggio_sandler"
    assert 0.0 < math.degrees(box_strength(card)[1]) - 30.51 < 2.0
    data = _shipped("clayey_loam")
    (row,) = data["residuals"]
    assert row["pressure_Pa"] == 80e3 and abs(row["error_rel"]) <= 0.05
    assert abs(data["strength"]["error_phi_deg"]) <= 1.0 and data["within_tolerance"]


class _ModelRunner:
    """Stands in for the rigs with closed forms: the box measures Davis's psi = 0 strength of
    the Mohr-Coulomb card (tan(phi_ds) = sin(phi), c_ds = c cos(phi)) as its ultimate
    stress, with a peak 3 kPa above it; the plate follows LETE's Bekker curve exactly only
    at the cap modulus H0 = 1 MPa and the card angle PHI_PLATE: its exponent is
    n (1 + 0.1 (phi - PHI_PLATE) / 1 deg) and its sinkage scales as (H0 / H)^0.6 at 100 kPa.
    PHI_PLATE is 1.4 deg above the card angle of the exact box strength (37.1 deg), which the
    box reads as +0.6 deg: inside its tolerance."""

    PHI_PLATE = 38.5

    def __init__(self):
        self.runs = 0
        self.hits = 0

    def plate(self, card, radius, max_pressure, rig):
        import numpy as np

        self.runs += 1
        k, n = 102e3 / 0.15 + 5301e3, 0.79
        n_eff = n * (1.0 + 0.1 * (math.degrees(card.friction_angle) - self.PHI_PLATE))
        z100 = (100e3 / k) ** (1.0 / n) * (1e6 / card.cap_modulus) ** 0.6
        p = np.linspace(0.0, 1.2 * max_pressure, 2401)
        return {"sinkage_m": (z100 * (p / 100e3) ** (1.0 / n_eff)).tolist(),
                "pressure_Pa": p.tolist()}

    def shear(self, card, pressure, rig):
        c_ds, phi_ds = box_strength(card)
        tau = c_ds + pressure * math.tan(phi_ds)
        return {"peak_shear_stress_Pa": tau + 3e3, "split_normal_stress_Pa": pressure,
                "ultimate_shear_stress_Pa": tau, "ultimate_normal_stress_Pa": pressure}


def _lete_model_spec(fit):
    spec = load_preset("lete_sand")
    spec = {**spec, "fit": fit, "max_evaluations": 40,
            "free": {"cap_modulus_Pa": [3e5, 3e6], "friction_angle_deg": [34.0, 44.0],
                     "cohesion_Pa": [0.0, 5000.0]}}
    if fit == "sequential":  # the card's strength is then the box target, inverted
        spec["card"] = {**spec["card"], "friction_angle_deg": 31.1, "cohesion_Pa": 1300.0}
    spec["card"] = {**spec["card"], "cap_modulus_Pa": 2e6}
    return parse_spec(spec)


def test_joint_fit_meets_a_plate_that_needs_part_of_the_box_tolerance(monkeypatch):
    """On closed-form rigs (:class:`_ModelRunner`) whose plate meets Bekker only 1.4 deg above
    the card angle of the exact box strength: the sequential fit (box aimed exactly, then the
    plate) leaves plate rows out of tolerance (the curve's exponent is wrong at 37.1 deg, and
    the cap modulus cannot fix a shape); the joint fit (cap, phi, c against the ten plate rows
    and the box's c and phi) meets every row and the box within tolerance. The box reads the
    ultimate stresses (the model's peaks 3 kPa higher would fail the cohesion)."""
    import fe_backend.soil.calibrate as cal

    monkeypatch.setattr(cal, "RigRunner", lambda cache_dir=None: _ModelRunner())
    seq = cal.calibrate(_lete_model_spec("sequential"))
    assert not seq.converged
    assert max(abs(r["error_rel"]) for r in seq.residuals) > 0.05
    assert math.degrees(seq.card.friction_angle) == pytest.approx(37.1, abs=0.05)
    joint = cal.calibrate(_lete_model_spec("joint"))
    assert joint.converged, joint.as_dict()
    assert max(abs(r["error_rel"]) for r in joint.residuals) <= 0.05
    st = joint.strength
    assert st["box_strength"] == "ultimate"
    assert abs(st["error_phi_deg"]) <= 1.0 and abs(st["error_c_Pa"]) <= 1e3
    assert math.degrees(joint.card.friction_angle) > 37.5
    assert {e["block"] for e in joint.evaluations} == {"joint"}
    peak = dataclasses.replace(_lete_model_spec("joint"), box_strength="peak")
    assert cal.box_measurement(peak, _ModelRunner(), joint.card)["c_Pa"] == pytest.approx(
        st["box_c_Pa"] + 3e3, rel=1e-9)

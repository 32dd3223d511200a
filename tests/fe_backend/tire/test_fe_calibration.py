"""Calibration of the FE tire to the measured stiffnesses (issue #4)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fe_backend.tire import calibrate as cal
from fe_backend.tire.materials import CARD_PARAMETERS, adjust_cards, hlfs_material_cards
from rigidring.params import ParameterError


def power_law_tire(exponents, k0):
    """A closed-form stand-in for the FE evaluation: ``k_i = k0_i * prod_j p_j^E_ij`` with the
    crown angle entering as ``angle / 45 deg``. In the calibration's coordinates (log scale,
    angle / 10 deg) the log residuals are smooth, so damped Gauss-Newton must converge."""
    E = np.asarray(exponents, dtype=float)

    def fn(adj):
        p = np.array([adj["carcass_crown_angle_deg"] / 45.0, adj["carcass_cord_modulus_scale"],
                      adj["tread_rubber_modulus_scale"]])
        k = np.asarray(k0) * np.exp(E @ np.log(p))
        return {"k_tot_N_per_m": k[0], "k_l_N_per_m": k[1], "k_cx_N_per_m": k[2]}

    return fn


#: the parameters of the closed-form model (the calibration's former default set)
ANGLE_SET = ("carcass_crown_angle_deg", "carcass_cord_modulus_scale",
             "tread_rubber_modulus_scale")
ANGLE_START = {"carcass_crown_angle_deg": 35.0, "carcass_cord_modulus_scale": 1.0,
               "tread_rubber_modulus_scale": 1.0}

EXPONENTS = [[-0.3, 0.25, 0.15],   # vertical: cords steeper -> stiffer, some rubber
             [-1.2, 0.45, 0.10],   # lateral: the crown angle (shear of the carcass) dominates
             [-0.9, 0.30, 0.45]]   # longitudinal: angle and tread rubber


def test_gauss_newton_recovers_the_parameters_of_a_closed_form_model(tmp_path):
    """Targets made by the power-law model at angle 33 deg, cord scale 1.6, rubber scale 0.7:
    starting from (35 deg, 1, 1) the calibration meets all three within
    0.5 % and recovers the parameters within 2 % (the Jacobian in log coordinates is the
    constant exponent matrix, which is well conditioned: Gauss-Newton is exact for it up to
    the angle's affine-vs-log coordinate). A second run on the same cache evaluates nothing
    new (an interrupted calibration resumes from its stored evaluations)."""
    fn = power_law_tire(EXPONENTS, [300e3, 110e3, 150e3])
    truth = {"carcass_crown_angle_deg": 33.0, "carcass_cord_modulus_scale": 1.6,
             "tread_rubber_modulus_scale": 0.7}
    k = fn(truth)
    targets = {s: cal.Target(s, k[f"{s}_N_per_m"], 193e3, None, None, s)
               for s in ("k_tot", "k_l", "k_cx")}
    calls = []

    def counted(adj):
        calls.append(adj)
        return fn(adj)

    res = cal.calibrate(ANGLE_SET, ANGLE_START, targets=targets, tolerance=0.005,
                        evaluate_fn=counted, cache_dir=tmp_path, max_evaluations=30)
    assert res.converged
    assert all(abs(v) < 0.005 for v in res.residuals.values())
    for name, value in truth.items():
        assert res.parameters[name] == pytest.approx(value, rel=0.02)
    n_first = len(calls)
    assert n_first <= 15
    res2 = cal.calibrate(ANGLE_SET, ANGLE_START, targets=targets, tolerance=0.005,
                         evaluate_fn=counted, cache_dir=tmp_path, max_evaluations=30)
    assert len(calls) == n_first
    assert res2.parameters == res.parameters


def test_calibration_budget_returns_the_best_point_seen():
    """With a budget of 2 evaluations the result is the better of the two points seen, and
    not converged."""
    fn = power_law_tire(EXPONENTS, [300e3, 110e3, 150e3])
    targets = {s: cal.Target(s, 1.5 * fn(ANGLE_START)[f"{s}_N_per_m"], 193e3, None,
                             None, s) for s in ("k_tot", "k_l", "k_cx")}
    res = cal.calibrate(ANGLE_SET, ANGLE_START, targets=targets, evaluate_fn=fn,
                        max_evaluations=2)
    assert not res.converged
    assert len(res.evaluations) == 2
    r0 = math.log(1 / 1.5)
    assert sum(math.log1p(v) ** 2 for v in res.residuals.values()) <= 3 * r0 * r0 + 1e-12


def test_calibrate_refuses_unknown_parameters_and_bad_tolerance():
    with pytest.raises(ValueError, match="unknown parameter"):
        cal.calibrate(parameters=("cord_colour",), evaluate_fn=lambda a: {})
    with pytest.raises(ValueError, match="tolerance"):
        cal.calibrate(tolerance=1.5, evaluate_fn=lambda a: {})


def test_adjust_cards_turns_the_carcass_cords_into_a_balanced_bias_pair():
    """Crown angle 35 deg (from the circumferential direction): the card-6 cord layers lie at
    +-55 deg from the meridian, so the laminate's in-plane shear stiffness A66 grows by
    ``2 E t c^2 s^2`` over the printed 0/90 pair's (whose cords add only G t), A16 = A26 = 0
    (balanced), and the cords' share of A11 (meridional) goes from ``E t`` to
    ``2 t (E c^4 + 4 G s^2 c^2)``. Scales
    multiply the named moduli only; the printed cards are not modified."""
    from fe_backend.tire.model import MembraneThickness, laminate_cards

    cards = hlfs_material_cards()
    new = adjust_cards(cards, {"carcass_crown_angle_deg": 35.0,
                               "tread_rubber_modulus_scale": 2.0})
    assert cards[6]["layer1_angle_deg"] == 0.0 and cards[6]["layer2_angle_deg"] == 90.0
    assert new[6]["layer1_angle_deg"] == pytest.approx(55.0)
    assert new[6]["layer2_angle_deg"] == pytest.approx(-55.0)
    for pid in (1, 2, 3):
        assert new[pid]["C10_Pa"] == pytest.approx(2 * cards[pid]["C10_Pa"])
    assert new[4]["C10_Pa"] == cards[4]["C10_Pa"]
    th = MembraneThickness()
    A0 = laminate_cards(cards, th)[6].membrane_stiffness()
    A1 = laminate_cards(new, th)[6].membrane_stiffness()
    E, G, t = cards[6]["layer1_E_Pa"], cards[6]["layer1_G_Pa"], th.carcass_layer_m
    c, s = math.cos(math.radians(55.0)), math.sin(math.radians(55.0))
    cords_66 = 2 * (E * c * c * s * s + G * (c * c - s * s) ** 2) * t
    assert A1[2, 2] - A0[2, 2] == pytest.approx(cords_66 - 2 * G * t, rel=1e-9)
    assert abs(A1[0, 2]) < 1e-6 * A1[0, 0] and abs(A1[1, 2]) < 1e-6 * A1[0, 0]
    parent_11 = A0[0, 0] - E * t  # printed: the 0-deg layer adds E t, the 90-deg one 0
    assert A1[0, 0] - parent_11 == pytest.approx(2 * t * (E * c**4 + 4 * G * s * s * c * c),
                                                 rel=1e-9)
    with pytest.raises(ParameterError, match="crown_angle"):
        adjust_cards(cards, {"carcass_crown_angle_deg": 95.0})
    with pytest.raises(ParameterError, match="unknown card adjustment"):
        adjust_cards(cards, {"belt_colour": 1.0})
    assert set(CARD_PARAMETERS) >= set(cal.DEFAULT_PARAMETERS)


def test_measured_targets_are_read_in_SI_from_the_package_copy(tmp_path):
    """The three measured stiffnesses (N/mm in the file) come out in N/m with their test
    conditions; a file with a non-number names its row and column."""
    t = cal.measured_targets()
    assert t["k_tot"].value_N_per_m == 250e3 and t["k_tot"].pressure_Pa == 103e3
    assert t["k_l"].value_N_per_m == 305e3 and t["k_l"].force_N == 400.0
    assert t["k_l"].load_N == 5895.0
    assert t["k_cx"].value_N_per_m == 302e3 and t["k_cx"].force_N == 1500.0
    bad = tmp_path / "m.csv"
    bad.write_text("test,inflation_kPa,vertical_load_N,applied_load_N,quantity,measured,unit\n"
                   "lateral,193,5895,400,k_l,lots,N/mm\n")
    from rigidring.errors import DataFileError

    with pytest.raises(DataFileError, match="measured"):
        cal.measured_targets(bad)


def test_calibrated_set_round_trips_and_the_calibrated_material_set_applies_it(tmp_path,
                                                                              monkeypatch):
    """A calibration result written by :func:`write_calibrated` reads back through
    :func:`calibrated_set` with residuals equal to achieved / measured - 1, its card-change
    table lists exactly what its parameters change, and ``hlfs_tire(material_set=
    "calibrated")`` builds the tire with those adjusted cards (same membrane stiffness as the
    explicit adjustments, different from the printed cards). Without the file the calibrated
    set is refused with a message that says how to make it."""
    from rigidring.errors import DataFileError

    from fe_backend.tire import model
    from fe_backend.tire.mesh import MeshResolution, TireGeometry

    fn = power_law_tire(EXPONENTS, [300e3, 110e3, 150e3])
    truth = {"carcass_crown_angle_deg": 33.0, "carcass_cord_modulus_scale": 1.6,
             "tread_rubber_modulus_scale": 0.7}
    k = fn(truth)
    targets = {s: cal.Target(s, k[f"{s}_N_per_m"], 193e3, None, None, s)
               for s in ("k_tot", "k_l", "k_cx")}
    res = cal.calibrate(ANGLE_SET, ANGLE_START, targets=targets, tolerance=0.01,
                        evaluate_fn=fn)
    path = cal.write_calibrated(res, tmp_path / "set.json")
    doc = model.calibrated_set(path)
    for s in ("k_tot", "k_l", "k_cx"):
        r = doc["achieved_N_per_m"][s] / doc["targets_N_per_m"][s] - 1.0
        assert doc["residuals_1"][s] == pytest.approx(r, abs=1e-12)
        assert abs(r) < 0.01
    assert doc["parameters"] == res.parameters
    assert doc["card_changes"] == json.loads(json.dumps(cal.card_change_table(res.parameters)))
    changed = {(row["card"].split()[0], row["quantity"]) for row in doc["card_changes"]}
    assert ("6", "layer1_angle_deg") in changed and ("1", "C10_Pa") in changed
    assert not any(c[0] in ("4", "5", "7") for c in changed)
    tiny = dict(resolution=MeshResolution(n_theta=16, n_section=6),
                geometry=TireGeometry.hlfs(lug_count=0))
    monkeypatch.setattr(model, "CALIBRATED_PATH", path)
    a = model.hlfs_tire(material_set="calibrated", **tiny)
    b = model.hlfs_tire(card_adjustments=doc["parameters"], **tiny)
    assert np.array_equal(a.membranes.A, b.membranes.A)
    assert not np.array_equal(a.membranes.A, model.hlfs_tire(**tiny).membranes.A)
    with pytest.raises(ValueError, match="material_set"):
        model.hlfs_tire(material_set="guessed", **tiny)
    monkeypatch.setattr(model, "CALIBRATED_PATH", tmp_path / "absent.json")
    with pytest.raises(DataFileError, match="fe calibrate"):
        model.hlfs_tire(material_set="calibrated", **tiny)


def test_an_evaluation_without_a_stiffness_stops_the_calibration_with_a_clear_error():
    """A rig that never reaches its force gives NaN; the calibration stops with
    CalibrationError naming the point instead of fitting a NaN."""
    def fn(adj):
        return {"k_tot_N_per_m": 2.4e5, "k_l_N_per_m": 1.4e5, "k_cx_N_per_m": float("nan")}

    with pytest.raises(cal.CalibrationError, match="did not reach"):
        cal.calibrate(evaluate_fn=fn)


def test_a_subset_of_the_stiffnesses_is_fitted_without_the_others(tmp_path):
    """While k_cx cannot be measured, the calibration fits k_tot and k_l alone: two
    parameters (cord modulus, tread rubber; the angle held by ``fixed``) are recovered within
    2 % from the closed-form model although its k_cx is NaN (never read), the cache key
    differs from a full fit's, and asking for more parameters than fitted stiffnesses or an
    unknown symbol is refused."""
    base = power_law_tire(EXPONENTS, [300e3, 110e3, 150e3])

    def fn(adj):
        out = base(adj)
        out["k_cx_N_per_m"] = float("nan")
        return out

    fixed = {"carcass_crown_angle_deg": 40.0}
    truth = dict(fixed, carcass_cord_modulus_scale=1.4, tread_rubber_modulus_scale=0.8)
    k = base(truth)
    targets = {s: cal.Target(s, k[f"{s}_N_per_m"], 193e3, None, None, s)
               for s in ("k_tot", "k_l", "k_cx")}
    names = ("carcass_cord_modulus_scale", "tread_rubber_modulus_scale")
    res = cal.calibrate(names, targets=targets, tolerance=0.003, evaluate_fn=fn, fixed=fixed,
                        symbols=("k_l", "k_tot"), cache_dir=tmp_path, max_evaluations=30)
    assert res.converged and set(res.residuals) == {"k_tot", "k_l"}
    assert res.symbols == ["k_tot", "k_l"]
    for name in names:
        assert res.parameters[name] == pytest.approx(truth[name], rel=0.02)
    assert res.parameters["carcass_crown_angle_deg"] == 40.0
    assert res.settings["symbols"] == ["k_tot", "k_l"]
    with pytest.raises(ValueError, match="one per"):
        cal.calibrate(ANGLE_SET, evaluate_fn=fn, symbols=("k_tot", "k_l"))
    with pytest.raises(ValueError, match="symbols"):
        cal.calibrate(names, evaluate_fn=fn, symbols=("k_tot", "k_z"))


def test_fe_calibrate_cli_refuses_bad_symbols_and_parameters():
    """``rigidring fe calibrate`` exits with code 2 on an unknown stiffness, an unknown or
    surplus parameter and a malformed --fixed, before running any rig."""
    from rigidring.cli import main

    assert main(["fe", "calibrate", "--symbols", "k_tot,k_q"]) == 2
    assert main(["fe", "calibrate", "--symbols", "k_tot,k_l",
                 "--parameters", "carcass_cord_modulus_scale,belt_colour"]) == 2
    assert main(["fe", "calibrate", "--symbols", "k_l",
                 "--parameters", "carcass_cord_modulus_scale,tread_rubber_modulus_scale"]) == 2
    assert main(["fe", "calibrate", "--fixed", "carcass_crown_angle_deg"]) == 2
    assert main(["fe", "calibrate", "--jacobian-mesh", "48,12"]) == 2
    assert main(["fe", "calibrate", "--jacobian-mesh", "4,12,2,2"]) == 2
    assert main(["fe", "calibrate", "--mesh", "84,26"]) == 2
    assert main(["fe", "calibrate", "--mesh", "medium"]) == 2
    assert main(["fe", "calibrate", "--max-step", "0"]) == 2
    assert main(["fe", "calibrate", "--start", "carcass_thickness_scale=9"]) == 2


def test_carcass_thickness_and_under_tread_adjustments_scale_what_they_name():
    """``carcass_thickness_scale`` f multiplies the card-6 stack thicknesses (parent and both
    cord layers): the sidewall-carcass membrane stiffness A = sum t_k Q_k and its mass per
    area scale exactly by f, while the crown laminate (card 6 + card 7 stacked) gains only the
    card-6 share. ``under_tread_modulus_scale`` multiplies C10 and C01 of card 2 only
    (shear modulus 2 (C10 + C01) of the under tread x f, tread and shoulder unchanged), and
    composes with the tread factor (cards 1-3) as a product."""
    from fe_backend.tire.model import MembraneThickness, laminate_cards

    cards = hlfs_material_cards()
    th = MembraneThickness()
    new = adjust_cards(cards, {"carcass_thickness_scale": 2.5, "under_tread_modulus_scale": 4.0,
                               "tread_rubber_modulus_scale": 1.5})
    l0, l1 = laminate_cards(cards, th), laminate_cards(new, th)
    assert np.allclose(l1[6].membrane_stiffness(), 2.5 * l0[6].membrane_stiffness(), rtol=1e-12)
    assert l1[6].areal_density_kg_m2 == pytest.approx(2.5 * l0[6].areal_density_kg_m2)
    A7_plies = l0[7].membrane_stiffness() - l0[6].membrane_stiffness()
    assert np.allclose(l1[7].membrane_stiffness(), 2.5 * l0[6].membrane_stiffness() + A7_plies,
                       rtol=1e-12)
    assert new[2]["C10_Pa"] == pytest.approx(6.0 * cards[2]["C10_Pa"])
    assert new[1]["C10_Pa"] == pytest.approx(1.5 * cards[1]["C10_Pa"])
    assert new[3]["C01_Pa"] == pytest.approx(1.5 * cards[3]["C01_Pa"])
    assert new[4]["C10_Pa"] == cards[4]["C10_Pa"]
    rows = {(r["card"].split()[0], r["quantity"]): r for r in cal.card_change_table(
        {"carcass_thickness_scale": 2.5})}
    assert rows[("6", "thickness_scale")]["change_1"] == pytest.approx(1.5)
    with pytest.raises(ParameterError, match="carcass_thickness_scale"):
        adjust_cards(cards, {"carcass_thickness_scale": -1.0})
    # the lugs alone (card 1): under tread and shoulder keep the tread factor only
    lugs = adjust_cards(cards, {"lug_rubber_modulus_scale": 0.4,
                                "tread_rubber_modulus_scale": 1.5})
    assert lugs[1]["C10_Pa"] == pytest.approx(0.6 * cards[1]["C10_Pa"])
    assert lugs[1]["C01_Pa"] == pytest.approx(0.6 * cards[1]["C01_Pa"])
    assert lugs[2]["C10_Pa"] == pytest.approx(1.5 * cards[2]["C10_Pa"])
    assert lugs[3]["C01_Pa"] == pytest.approx(1.5 * cards[3]["C01_Pa"])
    assert cal.PARAMETER_BOUNDS["lug_rubber_modulus_scale"] == (0.25, 2.0)
    # the flank alone: part 6's stack x f on top of the carcass factor, the crown's unchanged
    fl = adjust_cards(cards, {"carcass_thickness_scale": 1.5,
                              "flank_carcass_thickness_scale": 2.0})
    l2 = laminate_cards(fl, th)
    assert np.allclose(l2[6].membrane_stiffness(), 3.0 * l0[6].membrane_stiffness(), rtol=1e-12)
    assert np.allclose(l2[7].membrane_stiffness(), 1.5 * l0[6].membrane_stiffness() + A7_plies,
                       rtol=1e-12)
    rows = {(r["card"].split()[0], r["quantity"]): r for r in cal.card_change_table(
        {"flank_carcass_thickness_scale": 2.0})}
    assert rows[("6", "flank_thickness_scale")]["change_1"] == pytest.approx(1.0)


def test_calibration_stays_inside_the_parameter_bounds():
    """The closed-form model's k_l target needs a cord modulus far above its bound (x3): the
    calibration stops at the bound (every evaluated cord factor <= 3), does not report
    convergence, and a start outside the bounds is refused before any evaluation."""
    fn = power_law_tire(EXPONENTS, [300e3, 110e3, 150e3])
    truth = {"carcass_crown_angle_deg": 35.0, "carcass_cord_modulus_scale": 30.0,
             "tread_rubber_modulus_scale": 1.0}
    k = fn(truth)
    targets = {s: cal.Target(s, k[f"{s}_N_per_m"], 193e3, None, None, s)
               for s in ("k_tot", "k_l", "k_cx")}
    names = ("carcass_cord_modulus_scale", "tread_rubber_modulus_scale")
    res = cal.calibrate(names, targets=targets, evaluate_fn=fn, symbols=("k_tot", "k_l"),
                        fixed={"carcass_crown_angle_deg": 35.0}, max_evaluations=12)
    assert not res.converged
    seen = [e["adjustments"]["carcass_cord_modulus_scale"] for e in res.evaluations]
    assert max(seen) <= 3.0 + 1e-9
    assert max(seen) == pytest.approx(3.0)
    with pytest.raises(ValueError, match="outside its bounds"):
        cal.calibrate(names, {"carcass_cord_modulus_scale": 5.0}, targets=targets,
                      evaluate_fn=fn, symbols=("k_tot", "k_l"))


def test_two_fidelity_calibration_meets_the_fine_model_with_a_borrowed_jacobian(tmp_path):
    """Two-fidelity Gauss-Newton: the Jacobian comes from a cheap model whose exponents are
    30 % off and whose stiffnesses are 20 % high (a coarser mesh), every accepted step is
    decided by the fine model. Since the Jacobian only sets the step direction and Broyden's
    update corrects it with the fine model's own changes, the fine model's targets are met
    within 1 % and its parameters recovered within 3 %; the cheap model is used only for
    Jacobians (each such evaluation is marked), and no accepted step rests on it."""
    fine = power_law_tire(EXPONENTS, [300e3, 110e3, 150e3])
    cheap = power_law_tire(1.3 * np.asarray(EXPONENTS), [360e3, 132e3, 180e3])
    cheap_settings = cal.RigSettings(mesh={"n_theta": 48, "n_section": 12, "n_rubber": 2,
                                           "n_lug": 2})
    seen = []

    def fn(adj, settings):
        seen.append(settings)
        return cheap(adj) if settings == cheap_settings else fine(adj)

    truth = {"carcass_crown_angle_deg": 33.0, "carcass_cord_modulus_scale": 1.6,
             "tread_rubber_modulus_scale": 0.7}
    k = fine(truth)
    targets = {s: cal.Target(s, k[f"{s}_N_per_m"], 193e3, None, None, s)
               for s in ("k_tot", "k_l", "k_cx")}
    res = cal.calibrate(ANGLE_SET, ANGLE_START, targets=targets, tolerance=0.01,
                        evaluate_fn=fn, jacobian_settings=cheap_settings, cache_dir=tmp_path,
                        max_evaluations=40)
    assert res.converged and all(abs(v) < 0.01 for v in res.residuals.values())
    for name, value in truth.items():
        assert res.parameters[name] == pytest.approx(value, rel=0.03)
    marked = [e for e in res.evaluations if e["jacobian_settings"]]
    assert marked and len(marked) < len(res.evaluations)
    assert cheap_settings in seen and cal.RigSettings() in seen
    assert res.jacobian_settings["mesh"]["n_theta"] == 48
    best = fine(res.parameters)
    assert res.achieved["k_l"] == pytest.approx(best["k_l_N_per_m"], rel=1e-12)


def test_k_tot_is_the_eq_6_1_secant_at_the_applied_load_of_a_progressive_curve():
    """The study's Eq. 6-1, ``k_tot = applied load / vertical deflection``, on a progressive
    (stiffening) curve ``F = k0 x + k2 x^2`` sampled as a rig records it, running past the
    load: the deflection at the load solves ``k2 x^2 + k0 x - L = 0``, so the secant is
    ``L / x_L`` with ``x_L = (-k0 + sqrt(k0^2 + 4 k2 L)) / (2 k2)`` (within 1e-4: linear
    interpolation between samples 0.05 mm apart), independent of how far the force
    overshoots; the tangent there, ``k0 + 2 k2 x_L``, and any slope over 20-100 % of the load
    exceed it, the initial slope ``k0`` is below it. A curve that never reaches the load
    gives NaN; bad input is refused."""
    k0, k2, load = 180e3, 6.0e6, 6000.0          # N/m, N/m^2, N
    x = np.arange(0.0, 0.030, 5e-5)
    f = k0 * x + k2 * x * x
    x_l = (-k0 + math.sqrt(k0 * k0 + 4 * k2 * load)) / (2 * k2)
    k, xl = cal.secant_at_load(x, f, load)
    assert xl == pytest.approx(x_l, rel=1e-4)
    assert k == pytest.approx(load / x_l, rel=1e-4)
    assert k0 < k < k0 + 2 * k2 * x_l
    up = (f >= 0.2 * load) & (x <= x_l)
    assert np.polyfit(x[up], f[up], 1)[0] > 1.1 * k
    assert math.isnan(cal.secant_at_load(x, f, 1e6)[0])
    with pytest.raises(ValueError, match="load_N"):
        cal.secant_at_load(x, f, -1.0)
    with pytest.raises(ValueError, match="same length"):
        cal.secant_at_load(x, f[:-1], load)


def test_settings_have_one_name():
    """The measured-condition rig settings are :class:`RigSettings` only (the former alias is
    gone), and its vertical load is the applied load of Eq. 6-1 (6 kN, Table 6-1)."""
    assert not hasattr(cal, "CheapSettings")
    assert cal.RigSettings().vertical_load_N == 6000.0


def test_unprinted_dimensions_are_calibration_parameters_that_build_the_named_geometry():
    """The unprinted dimensions (:data:`fe_backend.tire.model.DIMENSION_PARAMETERS`) go
    through the same adjustments as the cards: ``hlfs_tire(card_adjustments=...)`` builds the
    mesh with that dimension (the crown's rubber is thinner by what the tread base lost),
    the card-change table lists it against its shipped value, and a closed-form calibration
    that varies one (in log coordinates, like a scale) recovers it; an unknown name is
    refused, naming the known ones."""
    from fe_backend.tire import model
    from fe_backend.tire.mesh import MeshResolution, TireGeometry

    cards, dims = model.split_adjustments({"tread_base_m": 0.008,
                                           "tread_rubber_modulus_scale": 0.7})
    assert cards == {"tread_rubber_modulus_scale": 0.7} and dims == {"tread_base_m": 0.008}
    tiny = dict(resolution=MeshResolution(n_theta=16, n_section=6),
                geometry=TireGeometry.hlfs(lug_count=0))
    a = model.hlfs_tire(**tiny)
    b = model.hlfs_tire(card_adjustments={"tread_base_m": 0.008}, **tiny)
    assert a.mesh.geometry.tread_base_m == 0.015 and b.mesh.geometry.tread_base_m == 0.008
    r_a, r_b = (np.linalg.norm(t.mesh.X[t.mesh.surface_nodes][:, [0, 2]], axis=1).max()
                for t in (a, b))
    assert r_a == pytest.approx(r_b, abs=1e-9)  # same outer diameter: the carcass moved out
    row, = [r for r in cal.card_change_table({"tread_base_m": 0.008})]
    assert row["quantity"] == "tread_base_m" and row["printed"] == 0.015
    assert row["change_1"] == pytest.approx(0.008 / 0.015 - 1)

    def fn(adj):  # k ~ base^-1 (vertical), base^-0.5 (lateral), tread modulus
        t, g = adj["tread_base_m"] / 0.015, adj["tread_rubber_modulus_scale"]
        return {"k_tot_N_per_m": 300e3 * t**0.8 * g**0.3, "k_l_N_per_m": 200e3 * t**-0.5 * g,
                "k_cx_N_per_m": float("nan")}

    truth = fn({"tread_base_m": 0.009, "tread_rubber_modulus_scale": 0.8})
    targets = {s: cal.Target(s, truth[f"{s}_N_per_m"], 193e3, None, None, s)
               for s in ("k_tot", "k_l")}
    res = cal.calibrate(("tread_base_m", "tread_rubber_modulus_scale"), targets=targets,
                        tolerance=0.002, evaluate_fn=fn, symbols=("k_tot", "k_l"), fixed={})
    assert res.converged
    assert res.parameters["tread_base_m"] == pytest.approx(0.009, rel=0.01)
    with pytest.raises(ValueError, match="tread_base_m"):
        cal.calibrate(("tread_rubber_modulus_scale",), fixed={"tread_bas_m": 0.01},
                      evaluate_fn=fn, symbols=("k_tot",))


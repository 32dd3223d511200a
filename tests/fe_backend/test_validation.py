"""The validation runner on its tiny configuration (24 x 8 tire without lugs at 20 us mass
scaling, 80 mm plate-bed and 40 mm shear-box particles): each case it can simulate gets a
finite value in the case's unit, computed by the rig at the measured condition; the case with
no rig stays null with the reason; a rerun takes every result from the content-hash store; the
written file round-trips through ``read_simulated`` and fills ``rigidring validate``.

Physics checked on the values: a loaded tire on rigid ground has a positive stiffness of the
order of its inflation stiffness (p times the contact length over the deflection: tens to
hundreds of N/mm, not 0 or 1e6); the plate sinks a positive distance below the bed depth at
80 kPa; the shear box gives an angle between 0 and 90 deg, and on the study's card (no cap)
one near Davis's closed form tan(phi_ds) = 3 alpha_phi for psi = 0.
"""

from __future__ import annotations

import argparse
import json
import math

import pytest

from fe_backend.validation import PRESETS, run_validation, write_simulated
from identify.diagnose.validate import CASE_UNITS, read_simulated, validation_cases

CASES = ["vertical_stiffness", "longitudinal_stiffness", "clayey_loam_sinkage_80kPa",
         "clayey_loam_friction_angle"]


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("validation_store")


@pytest.fixture(scope="module")
def doc(store):
    return run_validation("tiny", cases=CASES, store_dir=store)


def test_cases_filled_with_finite_values_in_their_units(doc):
    cases = doc["cases"]
    assert list(cases) == CASES
    for name, e in cases.items():
        assert e["unit"] == CASE_UNITS[name]
        assert "rigidring" in e["source"] and "preset tiny" in e["source"]
        assert e["details"]["settings"] is not None
    k = cases["vertical_stiffness"]["simulated"]
    assert math.isfinite(k) and 20e3 < k < 2e6          # N/m
    # k_tot is the study's Eq. 6-1: the applied load over the deflection at it (a secant),
    # with the curve's slopes kept as details
    vd = cases["vertical_stiffness"]["details"]["baseline"]
    assert "Eq. 6-1" in vd["fit"]
    assert k == pytest.approx(vd["load_N"] / vd["deflection_at_load_m"], rel=1e-9)
    assert vd["k_tot_slope_N_per_m"] > 0
    assert "Eq. 6-1" in cases["vertical_stiffness"]["details"]["evidence"]
    lon = cases["longitudinal_stiffness"]
    if lon["simulated"] is not None:
        assert 20e3 < lon["simulated"] < 5e6
    else:
        assert "never carried" in lon["reason"]
    # the shared rig settings' default rule: selectively integrated lugs, in the baseline and
    # in the calibrated set's run (the tiny tire has no lugs: the rule is recorded anyway)
    assert lon["details"]["baseline"]["integration"] == "selective lugs"
    ext = lon["details"].get("extended")
    if ext is not None:
        assert ext["integration"] == "selective lugs"
        if ext["value"] is not None:
            assert 20e3 < ext["value"] < 5e6 and lon["simulated_after"] == ext["value"]
    z = cases["clayey_loam_sinkage_80kPa"]
    assert 0.0 < z["simulated"] < 0.15                    # m, above the largest sinkage
    assert 0.0 < z["simulated_after"] < 0.15
    assert z["cause"] and "cap" in z["extended"]
    phi = cases["clayey_loam_friction_angle"]
    assert 0.0 < phi["simulated"] < 90.0 and 0.0 < phi["simulated_after"] < 90.0
    davis = phi["details"]["baseline"]["davis_phi_ds_deg"]
    assert phi["simulated"] == pytest.approx(davis, abs=6.0)


def test_case_that_cannot_be_measured_is_null_with_reason(store):
    """A load the tire cannot carry within the rig's travel (1 MN: the 24 x 8 tire at some
    200 N/mm carries about 15 kN over the 75 mm of max_press_s at 0.25 m/s) gives no
    stiffness: the case is null and says what the run reached."""
    from dataclasses import replace

    tiny = PRESETS["tiny"]
    st = replace(tiny, name="tiny-unreachable", rigs=dict(tiny.rigs, vertical_load_N=1e6))
    e = run_validation(st, cases=["vertical_stiffness"], store_dir=store)["cases"][
        "vertical_stiffness"]
    assert e["simulated"] is None
    assert "did not reach 1e+06 N" in e["reason"] and "largest ground force" in e["reason"]
    assert "simulated_after" not in e


@pytest.mark.slow
def test_lateral_on_soil_tiny(store):
    """The lateral test on the tiny bed and on rigid ground with the same 24 x 8 tire: both
    give a positive stiffness; the entry carries the ratio soil / rigid."""
    e = run_validation("tiny", cases=["lateral_stiffness_on_soil"], store_dir=store)["cases"][
        "lateral_stiffness_on_soil"]
    print(e)
    assert e["simulated"] > 0
    d = e["details"]["baseline"]
    assert d["k_l_rigid_same_tire_N_per_m"] > 0
    assert d["ratio_soil_over_rigid_1"] == pytest.approx(
        e["simulated"] / d["k_l_rigid_same_tire_N_per_m"])


def test_tire_extension_absent_is_stated(doc):
    """No calibrated FE material set is shipped: the tire cases carry the structural
    extension instead (:data:`fe_backend.validation.TIRE_EXTENSION`, applied to the printed
    tire), say so, and name what it changes; the tangential case's cause gives the series
    shares of its compliance in both models, and the after-value is the extended run's."""
    from fe_backend.tire.model import CALIBRATED_PATH
    from fe_backend.validation import TIRE_EXTENSION

    e = doc["cases"]["vertical_stiffness"]
    if CALIBRATED_PATH.is_file():
        assert e["simulated_after"] > 0
        return
    assert "no calibrated FE material set" in e["details"]["extension_status"]
    for name in ("vertical_stiffness", "longitudinal_stiffness"):
        c = doc["cases"][name]
        ext = c["details"]["extended"]
        assert ext["adjustments"] == TIRE_EXTENSION
        if c["simulated"] is None or ext["value"] is None:
            continue
        assert c["simulated_after"] == ext["value"] and 20e3 < ext["value"] < 5e6
        assert "structural extension" in c["extended"] and "tread_base_m 15 -> 8 mm" in \
            c["extended"]
        if name == "longitudinal_stiffness":
            assert "series shares" in c["cause"] and "sidewall" in c["cause"]
            shares = c["details"]["baseline"]["series_shares"]
            total = 1.0 / sum(1.0 / shares[k] for k in ("k_sidewall_N_per_m",
                                                        "k_tread_N_per_m",
                                                        "k_contact_N_per_m"))
            # the shares are the force over each part of the rim's travel: in series they
            # give force / rim travel, within the MSER mean's difference from the end state
            assert total == pytest.approx(c["simulated"], rel=0.03)


def test_rerun_comes_from_the_store(doc, store):
    """Same settings, same code: every variant is read back from the store (no rig run) and
    gives the same numbers."""
    from identify.diagnose.validate import check_provenance
    from rigidring.store import Store

    if any(check_provenance(e["provenance"]) for e in doc["cases"].values()):
        pytest.skip("a listed source file was edited since the fixture ran (shared tree): "
                    "the rerun recomputes by design")
    finished = sum(ev["event"] == "finish" for ev in Store(store).events())
    again = run_validation("tiny", cases=CASES, store_dir=store)
    assert sum(ev["event"] == "finish" for ev in Store(store).events()) == finished
    for name, e in again["cases"].items():
        assert e.get("simulated") == doc["cases"][name].get("simulated")
        for variant in ("baseline", "extended"):
            if variant in e["details"]:
                assert e["details"][variant]["store_key"] == \
                    doc["cases"][name]["details"][variant]["store_key"]


def test_file_round_trips_and_fills_validate(doc, tmp_path, capsys):
    from rigidring.cli import main

    from identify.diagnose.validate import check_provenance

    path = write_simulated(doc, tmp_path / "sim.json")
    back = read_simulated(path)
    assert set(back) == set(CASES)
    for name in CASES:
        # (another engineer editing a listed file in this tree makes the case stale)
        changed = check_provenance(doc["cases"][name]["provenance"])
        assert ("stale" in back[name]) == bool(changed)
    fresh = json.loads(json.dumps(doc))
    for e in fresh["cases"].values():
        e.pop("provenance")
    back = read_simulated(write_simulated(fresh, tmp_path / "fresh.json"))
    cases = {c["name"]: c for c in validation_cases(back)["cases"]}
    v = cases["vertical_stiffness"]
    assert v["simulated"] == doc["cases"]["vertical_stiffness"]["simulated"]
    assert v["error_pct"] == pytest.approx(100 * (v["simulated"] - 250e3) / 250e3)
    assert cases["clayey_loam_sinkage_80kPa"]["error_after_pct"] is not None
    assert main(["validate", "--json", "--simulated", str(path)]) == 0
    out = {c["name"]: c for c in json.loads(capsys.readouterr().out)["cases"]}
    assert out["clayey_loam_friction_angle"]["simulated"] == \
        doc["cases"]["clayey_loam_friction_angle"]["simulated"]


def test_edited_provenance_makes_the_file_stale(doc, tmp_path):
    """One edited hash in the vertical case's provenance: that case is stale (null, the file
    named), the sinkage case (its own provenance untouched) is not made stale by it."""
    from identify.diagnose.validate import check_provenance

    bad = json.loads(json.dumps(doc))
    files = bad["cases"]["vertical_stiffness"]["provenance"]["files"]
    rel = "fe_backend/tire/solver.py"
    assert rel in files
    files[rel] = "0" * 64
    path = write_simulated(bad, tmp_path / "stale.json")
    cases = {c["name"]: c for c in validation_cases(read_simulated(path))["cases"]}
    case = cases["vertical_stiffness"]
    assert case["simulated"] is None and rel in case["reason"]
    assert case["stale_simulated"] == doc["cases"]["vertical_stiffness"]["simulated"]
    soil = cases["clayey_loam_sinkage_80kPa"]
    assert (soil["simulated"] is None) == bool(check_provenance(
        doc["cases"]["clayey_loam_sinkage_80kPa"]["provenance"]))


def test_provenance_lists_what_each_run_loaded(doc):
    """Each variant ran in a fresh process: the tire case lists the FE solver and not the SPH
    solver; the soil case lists the SPH solver and not the FE solver; both list the data."""
    tire = doc["cases"]["vertical_stiffness"]["provenance"]["files"]
    soil = doc["cases"]["clayey_loam_sinkage_80kPa"]["provenance"]["files"]
    assert "fe_backend/tire/solver.py" in tire and "fe_backend/soil/solver.py" not in tire
    assert "fe_backend/soil/solver.py" in soil and "fe_backend/tire/solver.py" not in soil
    for files in (tire, soil):
        assert "rigidring/data/hlfs/soil_sph_material_cards.csv" in files
    # the data each reads: the tire's calibrated set (recorded absent until shipped), the
    # soil's calibrated card; not the other's
    assert "fe_backend/tire/data/hlfs_calibrated.json" in tire
    assert "fe_backend/soil/data/card_clayey_loam.json" in soil
    assert not any(k.startswith("fe_backend/soil/") for k in tire)
    assert not any(k.startswith("fe_backend/tire/data/") for k in soil)


def test_cli_handler_writes_the_file(store, tmp_path, capsys):
    """`rigidring fe validation-run` through its module's register()/handler (the lead wires
    it into fe_backend/_cli.py); all results come from the store filled above."""
    from fe_backend import _cli_validation
    from fe_backend.tire import _cli as tire_cli

    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers()
    tire_cli.register(sub)
    _cli_validation.register(sub)
    out = tmp_path / "cli.json"
    args = ap.parse_args(["fe", "validation-run", "--out", str(out), "--mesh", "tiny",
                          "--cases", "vertical_stiffness", "--store", str(store), "--json",
                          "--quiet"])
    assert args.handler(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["cases"]["vertical_stiffness"]["unit"] == "N/m"
    assert "validation-run --out" in read_simulated(out)["vertical_stiffness"]["source"]


def test_stored_only_computes_nothing(doc, store):
    """Composing from the store: stored variants come back unchanged, a case never run (the
    lateral rig on the tiny tire) is null and says it was not computed."""
    from identify.diagnose.validate import check_provenance
    from rigidring.store import Store

    finished = sum(ev["event"] == "finish" for ev in Store(store).events())
    out = run_validation("tiny", cases=["vertical_stiffness", "lateral_stiffness"],
                         store_dir=store, stored_only=True)["cases"]
    assert sum(ev["event"] == "finish" for ev in Store(store).events()) == finished
    v = out["vertical_stiffness"]
    if v["simulated"] is not None:
        assert v["simulated"] == doc["cases"]["vertical_stiffness"]["simulated"]
    else:  # a listed file was edited since (shared tree): stale, not used
        assert "stale" in v["reason"] and check_provenance(
            doc["cases"]["vertical_stiffness"]["provenance"])
    assert out["lateral_stiffness"]["simulated"] is None
    assert out["lateral_stiffness"]["reason"].startswith("not computed: no stored result")


def test_unknown_case_and_preset_are_refused(store):
    with pytest.raises(ValueError, match="unknown"):
        run_validation("tiny", cases=["vertical_stifness"], store_dir=store)
    with pytest.raises(ValueError, match="unknown preset"):
        run_validation("huge", store_dir=store)


def test_presets_name_their_settings():
    assert PRESETS["coarse"].resolved().plate["spacing"] == 0.04
    assert PRESETS["tiny"].resolved().stress_depths_m == (0.2,)


def test_validation_and_calibration_share_one_rig_definition():
    """The coarse validation preset runs the tire rigs with exactly the calibration's default
    settings (one RigSettings) on the calibration mesh, the mesh the shipped calibrated set
    records it was fitted on, and both build the same rig for each measured stiffness: the
    lateral rig at 400 N (the Sec. 3.3 validation load, not the 1.5 kN of Sec. 6.3),
    displacement control, 5895 N, 193 kPa; the longitudinal rig at 1500 N, 5898 N. A
    settings dict round-trips (the fresh-process runner passes settings as JSON)."""
    from fe_backend.tire import calibrate as cal
    from fe_backend.tire.model import CALIBRATED_PATH, calibrated_set
    from fe_backend.validation import CALIBRATION_MESH, ValidationSettings

    st = PRESETS["coarse"]
    rs = st.rig_settings()
    assert rs == cal.RigSettings(mesh=CALIBRATION_MESH) and rs.integration == "lugs"
    if CALIBRATED_PATH.is_file():
        assert calibrated_set()["settings"]["mesh"] == CALIBRATION_MESH
    tg = cal.measured_targets()
    lat = cal.tangential_rig("k_l", tg["k_l"], rs)
    assert (lat.lateral_force_N, lat.load_N, lat.pressure_Pa, lat.control) == \
        (400.0, 5895.0, 193e3, "displacement")
    lon = cal.tangential_rig("k_cx", tg["k_cx"], rs)
    assert (lon.longitudinal_force_N, lon.load_N, lon.speed_m_per_s) == (1500.0, 5898.0, 0.1)
    assert ValidationSettings(**json.loads(json.dumps(st.as_dict()))) == st
    assert ValidationSettings(rigs=rs).rig_settings() == rs
    assert PRESETS["tiny"].rig_settings().vertical_load_N == 2000.0
    with pytest.raises(ValueError, match="integration"):
        cal.RigSettings(integration="two_point")
    with pytest.raises(ValueError, match="RigSettings"):
        run_validation(ValidationSettings(rigs={"mesh_size": 3}), cases=["vertical_stiffness"],
                       store_dir="/nonexistent/never-created")


def test_multipass_case_runs_passes_on_one_bed_and_attaches_to_the_report(tmp_path):
    """The FE-SPH multi-pass case on the tiny configuration (one measured load, 2 kN, two
    passes on a short bed): the baseline (study card) and the extended (calibrated card) give
    a positive pass-2 coefficient below 1, every measured point at that load is paired with
    its simulated pass, the second pass runs in the first pass's rut (deeper rut after it), the
    cause lists both variants' passes against the measured ones, and ``rigidring validate``
    keeps the case computed from the tables and shows the FE-SPH run beside it with its own
    error against the same measured mean."""
    doc = run_validation("tiny", cases=["multipass_rrc"], store_dir=tmp_path / "store")
    e = doc["cases"]["multipass_rrc"]
    assert e["unit"] == "1"
    for value in (e["simulated"], e["simulated_after"]):
        assert 0 < value < 1
    d = e["details"]["baseline"]
    pts = d["per_point"]
    assert {(p["load_N"], p["pass"]) for p in pts if p["rrc_simulated"] is not None} == {
        (2000.0, 1), (2000.0, 2)}
    assert all(p["rrc_simulated"] is None for p in pts if p["load_N"] != 2000.0)
    ruts = d["per_load"][0]["rut_depth_per_pass_m"]
    assert 0 < ruts[0] < ruts[1]
    assert "study card" in e["cause"] and "calibrated card" in e["cause"]
    assert "2 kN pass 2" in e["cause"]
    path = write_simulated(doc, tmp_path / "sim.json")
    case = {c["name"]: c for c in validation_cases(read_simulated(path))["cases"]}["multipass_rrc"]
    assert case["simulation"]["simulated"] == e["simulated"]
    assert case["simulated"] != e["simulated"]  # the tables' case is kept


def test_cli_lists_every_case_of_the_runner():
    """The CLI's case choices (kept beside the parser so that --help imports no back end) are
    the runner's cases, in report order."""
    from fe_backend import validation
    from fe_backend._cli_validation import _CASES

    assert _CASES == validation.CASES


def test_stress_case_rolls_its_own_tire_and_its_key_says_which():
    """``stress_mesh`` sets the tire of the stress-at-depth case only: its store key changes
    with it, the other coupled cases' keys do not (they roll ``coupled_mesh``)."""
    from dataclasses import replace

    from fe_backend.validation import _inputs
    from rigidring.store import input_hash

    st = PRESETS["tiny"].resolved()
    lugged = replace(st, stress_mesh={"n_theta": 48, "n_section": 12, "n_rubber": 1,
                                      "n_lug": 1})
    key = {case: [input_hash(_inputs(case, "baseline", s)) for s in (st, lugged)]
           for case in ("soil_stress_200mm", "lateral_stiffness_on_soil", "multipass_rrc")}
    assert key["soil_stress_200mm"][0] != key["soil_stress_200mm"][1]
    assert key["lateral_stiffness_on_soil"][0] == key["lateral_stiffness_on_soil"][1]
    assert key["multipass_rrc"][0] == key["multipass_rrc"][1]
    assert _inputs("soil_stress_200mm", "baseline", lugged)["settings"]["coupled_mesh"] == \
        lugged.stress_mesh
    assert PRESETS["coarse"].stress_mesh["n_lug"] == 1  # the lugged quick tire


def test_structural_cause_names_the_weakest_series_share_and_what_the_other_must_be():
    """The tangential cause composed from two runs' series shares: the weakest share of the
    printed tire is named, the other share the measured total would need with it is
    1 / (1 / k_measured - 1 / k_weak) (here 1 / (1/305 - 1/400) = 1284 N/mm), and each
    share's gain under the extension is its ratio."""
    from fe_backend.validation import TIRE_EXTENSION, _structural_cause

    def sh(sw, tr):
        return {"k_sidewall_N_per_m": sw, "k_tread_N_per_m": tr, "k_contact_N_per_m": 2e7}

    bd = {"series_shares": sh(400e3, 500e3)}
    ed = {"series_shares": sh(500e3, 1000e3), "adjustments": TIRE_EXTENSION}
    cause, ext = _structural_cause("lateral_stiffness", 220e3, bd, 330e3, ed, 305e3)
    assert "weakest the sidewall (400 N/mm)" in cause
    assert "other share at 1284 N/mm" in cause
    assert "sidewall x1.25, tread x2.00" in cause and "+8.2 %" in cause
    assert "under tread C10" in ext and "tread_base_m 15 -> 8 mm" in ext
    bd = {"series_shares": sh(250e3, 900e3)}  # weak share below the measured total
    cause, _ = _structural_cause("lateral_stiffness", 200e3, bd, 330e3, ed, 305e3)
    assert "even a rigid other share" in cause

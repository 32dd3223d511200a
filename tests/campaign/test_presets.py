"""Presets on the FE/SPH rigs (quick, standard, fine) and the runner's handling of tests that
depend on part of the operating condition only, or are not available yet."""

from __future__ import annotations

import importlib
import json

import pytest

from rigidring.campaign.presets import load_preset
from rigidring.campaign.runner import Campaign, run_campaign
from rigidring.errors import DataFileError
from rigidring.store import Store, code_fingerprint

CODE = "test-" + code_fingerprint(("rigidring",))
FE_KINDS = ["vertical_stiffness", "drum_cleat", "rotational_step_release",
            "translational_step_release", "camber_step_release", "lateral_step_release",
            "pressure_sinkage", "shear_box"]
#: coupled tire-soil tests of each FE preset
ROLLING = ["soil_vertical_stiffness", "rolling_resistance", "rolling_resistance_multipass"]
TANGENTIAL = ["slip_sweep", "lateral_step_release_soil", "cornering_sweep"]
COUPLED = {name: ROLLING + TANGENTIAL for name in ("quick", "standard", "fine")}


@pytest.mark.parametrize("name", ["quick", "standard", "fine"])
def test_fe_presets_cover_the_rigid_surface_and_soil_tests_and_name_the_missing_ones(name):
    """Each FE preset runs the rigid-surface set that fills the in-plane and out-of-plane
    sidewall groups (k_tot with f and zeta for k_bz and k_vr; k_btheta, k_by, k_bgamma with
    their damping), the SPH plate sinkage and shear box (Bekker n, k_eq; Mohr-Coulomb c, phi
    and Janosi K, reported), on the 3 x 3 grid, and the coupled press of the FE tire into the
    SPH bed (k_soil); k_tot is the study's Eq. 6-1 at the condition's load in every preset
    (the validation's definition), so meshes compare on one definition; the belt tests depend on the pressure only
    and the soil tests on neither; the shear box has at least 3 runs at 2 or more normal
    pressures within the study's 0-200 kPa; the tangential soil tests (slip, lateral on
    soil, cornering) run in every FE preset (quick: with cheaper settings, see
    test_quick_tangential_tests_fit_their_bed); a test listed as pending has a reason and is
    not also a test."""
    p = load_preset(name)
    assert [t.kind for t in p.tests] == FE_KINDS + COUPLED[name]
    assert all(t.simulate.startswith("fe_backend.") for t in p.tests)
    assert len(p.loads_N) == 3 and len(p.pressures_Pa) == 3
    spec = {t.kind: t for t in p.tests}
    assert spec["vertical_stiffness"].identify_options == {"at_load_N": "condition"}
    assert spec["drum_cleat"].outputs == {"f": "f", "zeta": "zeta_vertical"}
    for kind in FE_KINDS[2:5]:
        assert spec[kind].varies_with == ("pressure",)
        assert spec[kind].rig["hold_alpha_per_s"] > 0
    assert spec["pressure_sinkage"].varies_with == () and spec["shear_box"].varies_with == ()
    box = spec["shear_box"]
    sig = box.rig["normal_pressures_Pa"]
    assert len(sig) >= 3 and len(set(sig)) >= 2 and all(0 < s <= 200e3 for s in sig)
    assert box.rig["max_displacement_m"] < box.rig["spacing_m"]  # the rig's valid travel
    assert set(box.outputs) == {"c", "phi", "K"}
    pending = {t["kind"]: t for t in p.pending}
    assert set(TANGENTIAL) <= set(pending) | set(spec)
    assert not set(pending) & set(spec)
    assert all(t["reason"] for t in p.pending)
    assert spec["soil_vertical_stiffness"].outputs == {"k_soil": "k_soil"}
    for kind in COUPLED[name]:
        assert spec[kind].simulate.startswith("fe_backend.coupling.")
    if "rolling_resistance" in spec:  # single pass: RRC_soil (Eq. 6-55); three passes: reported
        # quick runs the towed tire at the middle condition only (its cost), so reports it
        mid = ((6000.0, 193e3),) if name == "quick" else ()
        assert spec["rolling_resistance"].outputs == {
            "rrc": "report:RRC_soil" if mid else "RRC_soil"}
        multi = spec["rolling_resistance_multipass"]
        assert spec["rolling_resistance"].only_at == mid and multi.only_at == mid
        assert multi.rig["passes_1"] == 3
        assert multi.outputs == {f"rrc_pass{i}": f"report:rrc_pass{i}" for i in (1, 2, 3)}
        # the coupled tests run on the mesh of the preset's rigid-surface tests
        mesh = {k: v for k, v in spec["vertical_stiffness"].rig.items() if k in (
            "mesh", "n_theta_1", "n_section_1")}
        assert all(spec[k].rig.items() >= mesh.items() for k in COUPLED[name])


def test_quick_tangential_tests_fit_their_bed():
    """The quick preset's cheaper tangential tests still fit the coarse bed and identify what
    they report: the slip sweep's wheel-centre travel (sweep from 50 % slip to 0 over 0.6 m of
    tread, then 0.05 m: 0.6 (1 - 0.25) + 0.05 = 0.5 m) plus its start and the rig's 0.1 m margin
    within the 1.4 m bed, down to zero slip (k_k is the slope at zero); the cornering sweep has
    at least 4 distinct angles (the slope at zero fits 4 points), its 0.55 m travel goes past
    the 0.3 m steady start, and at its largest angle the wheel's drift (half the travel times
    sin alpha, it starts off the centre line by as much) plus its half width stays one
    particle spacing inside the bed's half width; the lateral test runs its release. Built at
    every condition where each runs, without simulating."""
    import math

    from fe_backend.coupling import campaign
    from fe_backend.tire.mesh import TireGeometry

    p = load_preset("quick")
    spec = {t.kind: t for t in p.tests}
    half_w = 0.5 * TireGeometry.hlfs().section_width_m
    for kind in TANGENTIAL:
        t = spec[kind]
        conds = [(ld, pr) for ld in p.loads_N for pr in p.pressures_Pa if t.runs_at(ld, pr)]
        assert conds
        for ld, pr in conds:
            r, _ = campaign.prepare(t.simulate.split(":")[1], {
                "tire": "hlfs", "soil": "clayey_loam", "rig": t.rig,
                "condition": {"load_N": ld, "pressure_Pa": pr}}, build_tire=False)
            assert (r.load_N, r.pressure_Pa) == (ld, pr)
            L, W, dp = r.bed.length_m, r.bed.width_m, r.bed.spacing_m
            if kind == "slip_sweep":
                assert r.slip_end_1 == 0.0
                assert r.centre_travel_m() == pytest.approx(0.5)
                assert r.x_start_m + r.centre_travel_m() + 0.1 <= L
            elif kind == "cornering_sweep":
                assert len(set(r.slip_angles_deg)) >= 4 and min(r.slip_angles_deg) == 0.0
                assert r.steady_after_m < r.distance_m and r.x_start_m + r.distance_m <= L
                a = math.radians(max(r.slip_angles_deg))
                assert 0.5 * r.distance_m * math.sin(a) + half_w <= 0.5 * W - dp
            else:
                assert r.release_s > 0 and r.hold_s > 0


@pytest.mark.parametrize("name", ["smoke", "quick", "standard", "fine"])
def test_every_preset_test_names_valid_rig_settings(name):
    """Every test of the FE/SPH presets (including those CI never runs: standard and fine)
    names a task function that exists and rig settings its rig accepts: each rig is built
    and validated at every condition of the preset's grid without running it (the FE mesh
    keys are checked, the mesh is not built)."""
    import inspect

    from rigidring.campaign.tasks import resolve

    p = load_preset(name)
    for spec in p.tests:
        mod_name, attr = spec.simulate.split(":")
        resolve(spec.simulate)  # the task function exists
        mod = importlib.import_module(mod_name)
        kw = ({"build_tire": False} if "build_tire" in inspect.signature(mod.prepare).parameters
              else {})
        for load in p.loads_N:
            for pres in p.pressures_Pa:
                task = {"tire": "hlfs", "soil": "clayey_loam" if spec.ground == "soil" else
                        "rigid", "kind": spec.kind, "rig": spec.rig,
                        "condition": {"load_N": load, "pressure_Pa": pres}}
                built = mod.prepare(attr, task, **kw)
                assert built is not None, (name, spec.kind)
    bad = dict(p.tests[0].rig, press_speed_mm_per_s=1.0)
    from fe_backend.rigs.campaign import prepare

    with pytest.raises(ValueError, match="press_speed_mm_per_s"):
        prepare("vertical_stiffness", {"tire": "hlfs", "rig": bad, "condition": {
            "load_N": 6e3, "pressure_Pa": 193e3}}, build_tire=False)


def test_fe_presets_refine_the_mesh_in_order():
    """quick < standard < fine in tire mesh divisions around the tire."""
    from fe_backend.tire.mesh import PRESETS

    def n_theta(name):
        rig = load_preset(name).tests[0].rig
        return PRESETS[rig["mesh"]].n_theta if "mesh" in rig else rig["n_theta_1"]

    assert n_theta("quick") < n_theta("standard") < n_theta("fine")


def _preset_varying(tmp_path, varies, masses_rig=None):
    doc = load_preset("rigid-ring-smoke").as_dict()
    if masses_rig is not None:
        doc["masses"], doc["masses_rig"] = "fe_backend.rigs.campaign:masses", masses_rig
    doc["name"] = "rigid-ring-smoke-varies"
    doc["tests"] = [t for t in doc["tests"] if t["kind"] in ("vertical_stiffness",
                                                             "rotational_step_release")]
    doc["tests"][0]["outputs"] = {"k_tot": "report:k_tot"}  # no vertical mode to derive with
    doc["tests"][1]["varies_with"] = varies
    doc["tests"][1]["simulate"] = "tests.campaign._sims:rotational_in_the_air"
    doc["pending"] = [{"kind": "shear_box", "ground": "soil",
                       "simulate": "nowhere.yet:shear_box", "reason": "not written yet"}]
    path = tmp_path / "varies.json"
    path.write_text(json.dumps(doc))
    return path


def test_a_test_that_does_not_depend_on_the_load_runs_once_per_pressure(tmp_path):
    """Over 2 loads x 2 pressures, a rotational step release declared to vary with the
    pressure only runs twice (once per pressure, at load 0 = not applicable), the ramp four
    times; its identified k_btheta serves both loads (equal in the in-plane table at each
    pressure), its records are written once per pressure, and the pending test is listed in
    campaign.json and in the report, never run."""
    c = Campaign("hlfs", "clayey_loam", _preset_varying(tmp_path, ["pressure"]), tmp_path / "c",
                 loads_N=[3000.0, 6000.0], pressures_Pa=[103e3, 193e3], code_version=CODE)
    s = run_campaign(c, jobs=1, quiet=True)
    assert not s.failed and s.total == 6 and len(s.ran) == 6
    import csv

    with open(tmp_path / "c" / "tables" / "in_plane.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4
    for p in ("103000.0", "193000.0"):
        ks = {r["k_btheta_N_m_per_rad"] for r in rows if r["pressure_Pa"] == p}
        assert len(ks) == 1
    recs = sorted(x.name for x in (tmp_path / "c" / "records").glob("rotational*.csv"))
    assert recs == ["rotational_step_release_0N_103000Pa.csv",
                    "rotational_step_release_0N_193000Pa.csv"]
    doc = json.loads((tmp_path / "c" / "campaign.json").read_text())
    assert [t["kind"] for t in doc["pending"]] == ["shear_box"]
    assert len(doc["tasks"]) == 6
    if "report" in s.outputs:
        md = open(s.outputs["report"]["markdown"]).read()
        assert "## Tests not yet available" in md and "`shear_box`" in md
        assert "## Validation against the study's measurements" in md


def test_report_validation_table_takes_the_campaigns_vertical_stiffness(tmp_path):
    """The validation table of the report is identify.diagnose's, with the campaign's k_tot
    at the measured case's pressure (103 kPa, the study's figure) as the simulated value and
    its error against the measured 250 N/mm; the other FE/SPH cases keep their reason. (The
    preset also takes its masses from an FE mesh through ``masses_rig``.)"""
    from rigidring.campaign.report import campaign_validation

    tiny = {"n_theta_1": 24, "n_section_1": 8, "lug_count_1": 0}
    c = Campaign("hlfs", "clayey_loam", _preset_varying(tmp_path, ["pressure"], tiny),
                 tmp_path / "c", loads_N=[6000.0], pressures_Pa=[103e3], code_version=CODE)
    run_campaign(c, jobs=1, quiet=True, report=False)
    camp = json.loads((tmp_path / "c" / "campaign.json").read_text())
    ident = json.loads((tmp_path / "c" / "identification.json").read_text())
    val = {v["name"]: v for v in campaign_validation(camp, ident)["cases"]}
    k = next(e["result"]["values"]["k_tot"]["value"] for e in ident
             if e["kind"] == "vertical_stiffness")
    v = val["vertical_stiffness"]
    assert v["simulated"] == k and v["measured"] == 250e3
    assert v["error_pct"] == pytest.approx(100 * (k - 250e3) / 250e3)
    assert "campaign preset rigid-ring-smoke-varies" in v["source"]
    assert val["lateral_stiffness"]["simulated"] is None and val["lateral_stiffness"]["reason"]
    # the preset's masses_rig reached the masses function: the step release was identified
    # with the FE mesh's belt inertia
    from fe_backend.rigs.campaign import masses

    rot = next(e for e in ident if e["kind"] == "rotational_step_release")
    assert rot["result"]["settings"]["inertia_kg_m2"] == masses("hlfs", 0, 0, rig=tiny)["I_by"]


@pytest.mark.parametrize("change,match", [
    (lambda d: d["tests"][0].__setitem__("varies_with", ["speed"]), r"tests\[0\]\.varies_with"),
    (lambda d: d["pending"][0].pop("reason"), r"pending\[0\]\.reason"),
    (lambda d: d["pending"][0].__setitem__("kind", "vertical_stiffness"), "is also a test"),
    (lambda d: d["tests"][0].__setitem__("identify_options", [1]),
     r"tests\[0\]\.identify_options: expected an object")])
def test_bad_varies_with_and_pending_entries_are_named(tmp_path, change, match):
    doc = json.loads(_preset_varying(tmp_path, ["pressure"]).read_text())
    change(doc)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(DataFileError, match=match):
        load_preset(bad)


def test_tir_completion_puts_the_reference_tread_spring_in_series_with_the_identified_sidewall():
    """A preset that identifies the sidewall (k_by, k_bgamma) but not k_l: the .tir's k_l is
    the reference's residual tread spring, 1/k_t = 1/k_l - 1/k_by - R^2/k_bgamma (reference
    values), in series with the identified sidewall. With the reference sidewall it gives back
    the reference k_l (1e-12); with a sidewall 0.3 times as stiff (an FE tire softer than the
    study's) k_l falls below that sidewall alone, and the parameter set is valid where the
    reference k_l made it invalid."""
    import warnings

    from rigidring.params import ParameterError
    from rigidring.reference import hlfs
    from rigidring.campaign.runner import _complete_lateral

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hlfs()
        truth = ref.params(6000.0, 193e3, ground="rigid")
    op = truth.out_of_plane
    same = _complete_lateral(truth, {"k_by": op.k_by, "k_bgamma": op.k_bgamma})
    assert same["k_l"] == pytest.approx(op.k_l, rel=1e-12)
    soft = {"k_by": 0.3 * op.k_by, "k_bgamma": 0.3 * op.k_bgamma}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ParameterError, match="k_l"):
            ref.params(6000.0, 193e3, ground="rigid", **soft)
        k_l = _complete_lateral(truth, soft)["k_l"]
        assert k_l < 1.0 / (1.0 / soft["k_by"] + op.R**2 / soft["k_bgamma"])
        p = ref.params(6000.0, 193e3, ground="rigid", **soft, k_l=k_l)
    assert p.out_of_plane.k_l == k_l
    assert _complete_lateral(truth, {**soft, "k_l": 1e5}) == {}
    assert _complete_lateral(truth, {"k_btheta": 1e5}) == {}


def test_fe_presets_derive_with_the_masses_of_their_own_mesh():
    """The FE presets take the derivation's masses from their mesh: the tire mass m_b is the
    sum of the lumped nodal masses (22.6 kg on the quick mesh: the FE tire with the printed
    cards weighs less than the study's 37.2 kg), m_wheel = m_b + rim, the belt (translational
    body) is part of the tire, and the belt's spin inertia lies between m_belt r_rim^2 and
    m_belt r_outer^2 (its mass sits between the rim and the tread surface)."""
    from fe_backend.rigs.campaign import masses
    from rigidring.reference import tire_description

    p = load_preset("quick")
    assert p.masses == "fe_backend.rigs.campaign:masses"
    m = masses("hlfs", 6000.0, 193e3, rig=p.masses_rig)
    d = tire_description()
    r_rim, r_out = d["rim_diameter_m"] / 2, d["outer_diameter_m"] / 2
    assert 15.0 < m["m_b"] < 40.0
    assert m["m_wheel"] == pytest.approx(m["m_b"] + m["m_a"], rel=1e-12)
    assert 0 < m["m_translational"] < m["m_b"]
    assert m["m_translational"] * r_rim**2 < m["I_by"] < m["m_translational"] * r_out**2
    assert all(load_preset(n).masses_rig for n in ("quick", "standard", "fine"))


def test_a_test_restricted_with_only_at_runs_at_those_conditions_only(tmp_path):
    """A preset test with ``only_at`` (one condition of a 2 x 2 grid, the way an expensive
    coupled test sits at the middle condition of a cheap preset) runs once, at that
    condition; its reported value fills that row of tables/identified.csv and is blank in the
    other three, while the ramp runs at all four. A malformed ``only_at`` is refused naming
    the test and the expected form."""
    import csv

    path = _preset_varying(tmp_path, ["load", "pressure"])
    doc = json.loads(path.read_text())
    doc["tests"][1]["only_at"] = [{"load_N": 6000.0, "pressure_Pa": 193e3}]
    doc["tests"][1]["outputs"] = {"k_btheta": "report:k_btheta"}
    path.write_text(json.dumps(doc))
    c = Campaign("hlfs", "clayey_loam", path, tmp_path / "c", loads_N=[3000.0, 6000.0],
                 pressures_Pa=[103e3, 193e3], code_version=CODE)
    assert [t.kind for t in c.unique_tasks()].count("rotational_step_release") == 1
    s = run_campaign(c, jobs=1, quiet=True, report=False)
    assert not s.failed and s.total == 5 and len(s.ran) == 5
    with open(tmp_path / "c" / "tables" / "identified.csv", newline="") as fh:
        rows = {(float(r["load_N"]), float(r["pressure_Pa"])): r for r in csv.DictReader(fh)}
    assert len(rows) == 4 and all(r["k_tot_N_per_m"] for r in rows.values())
    assert float(rows[6000.0, 193e3]["k_btheta_N_m_per_rad"]) > 0
    assert [k for k, r in rows.items() if r["k_btheta_N_m_per_rad"]] == [(6000.0, 193e3)]
    assert load_preset(path).as_dict()["tests"][1]["only_at"] == doc["tests"][1]["only_at"]
    doc["tests"][1]["only_at"] = [{"load_N": 6000.0}]
    path.write_text(json.dumps(doc))
    with pytest.raises(DataFileError, match=r"tests\[1\]\.only_at: expected a list of"):
        load_preset(path)


def test_skipped_test_kinds_are_not_run_and_unknown_ones_are_named(tmp_path):
    """``skip`` (``--skip KIND``) leaves those test kinds of the preset out of the task list
    (the quick preset without its towed-tire tests keeps its other eight tests
    at 6 kN, 193 kPa) and lists them in campaign.json; an unknown kind, or skipping every
    test, is refused naming the preset's tests."""
    from rigidring.campaign.runner import CampaignError

    towed = ["rolling_resistance", "rolling_resistance_multipass"]
    full = Campaign("hlfs", "clayey_loam", "quick", tmp_path / "a", loads_N=[6000.0],
                    pressures_Pa=[193e3], code_version=CODE)
    part = Campaign("hlfs", "clayey_loam", "quick", tmp_path / "b", loads_N=[6000.0],
                    pressures_Pa=[193e3], code_version=CODE, skip=towed)
    kinds = [t.kind for t in part.unique_tasks()]
    assert sorted(kinds + towed) == sorted(t.kind for t in full.unique_tasks())
    assert part.definition()["skipped"] == towed and "skipped" not in full.definition()
    with pytest.raises(CampaignError, match=r"\['rolling'\] are not tests of preset 'quick'"):
        Campaign("hlfs", "clayey_loam", "quick", tmp_path / "c", skip=["rolling"])
    with pytest.raises(CampaignError, match="every test"):
        Campaign("hlfs", "clayey_loam", "quick", tmp_path / "c",
                 skip=[t.kind for t in load_preset("quick").tests])


def test_expensive_tests_are_submitted_first_and_cost_does_not_enter_the_keys(tmp_path):
    """A test given a larger ``cost_s`` has its tasks submitted before the others (the runner's
    submit events; longest-processing-time first), the store keys and the outputs are those of
    the same preset without costs, and a malformed ``cost_s`` is refused naming the test."""
    from rigidring.campaign.runner import submission_order

    path = _preset_varying(tmp_path, ["load", "pressure"])
    doc = json.loads(path.read_text())
    plain = Campaign("hlfs", "clayey_loam", path, tmp_path / "plain", loads_N=[3000.0, 6000.0],
                     pressures_Pa=[103e3], code_version=CODE)
    doc["tests"][1]["cost_s"] = 120.0
    costly = tmp_path / "costly.json"
    costly.write_text(json.dumps(doc))
    c = Campaign("hlfs", "clayey_loam", costly, tmp_path / "c", loads_N=[3000.0, 6000.0],
                 pressures_Pa=[103e3], code_version=CODE)
    assert [t.key for t in c.unique_tasks()] == [t.key for t in plain.unique_tasks()]
    kind1 = doc["tests"][1]["kind"]
    order = [t.kind for t in submission_order(c.unique_tasks())]
    assert order == [kind1, kind1] + [k for k in order if k != kind1]
    s = run_campaign(c, jobs=1, quiet=True, report=False)
    assert not s.failed
    submits = [e["kind"] for e in Store(tmp_path / "c" / "store").events()
               if e["event"] == "submit"]
    assert submits == order
    assert load_preset(costly).as_dict()["tests"][1]["cost_s"] == 120.0
    assert "cost_s" not in load_preset(path).as_dict()["tests"][1]
    for bad in (-1.0, "slow", True):
        doc["tests"][1]["cost_s"] = bad
        costly.write_text(json.dumps(doc))
        with pytest.raises(DataFileError, match=r"tests\[1\]\.cost_s: expected"):
            load_preset(costly)


def test_relaxation_length_is_reported_where_cornering_and_lateral_soil_stiffness_are():
    """sigma_soil = k_f_soil / k_l_tot_soil (Eq. 6-54) joins tables/identified.* at the
    conditions that report both (the quick preset corners at 193 kPa only), nowhere else."""
    from rigidring.campaign.runner import _add_relaxation_length

    rep = {(6000.0, 193e3): {"k_f_soil_N_per_rad": 11620.0, "k_l_tot_soil_N_per_m": 152300.0},
           (6000.0, 103e3): {"k_l_tot_soil_N_per_m": 59680.0}}
    _add_relaxation_length(rep)
    assert rep[(6000.0, 193e3)]["sigma_soil_m"] == pytest.approx(11620.0 / 152300.0, rel=1e-12)
    assert "sigma_soil_m" not in rep[(6000.0, 103e3)]

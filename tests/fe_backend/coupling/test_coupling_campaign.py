"""Campaign task functions of the coupled rigs: the smoke-size soil vertical stiffness task
returns a record with the task's condition; unknown settings are refused by name."""

import pytest

from fe_backend.coupling import campaign

TINY = {"n_theta_1": 24, "n_section_1": 8, "lug_count_1": 0, "bed": "tiny",
        "inflation_s": 0.006, "settle_s": 0.003, "target_dt_s": 2e-5,
        "press_speed_m_per_s": 0.4}


def _task(rig):
    return {"tire": "hlfs", "soil": "clayey_loam", "rig": rig,
            "condition": {"load_N": 900.0, "pressure_Pa": 193e3}}


def test_soil_vertical_stiffness_task(tmp_path, monkeypatch):
    """Loads default to 1/3, 2/3 and 3/3 of the task's load; the record carries the task's
    condition and the k_soil secant identify reads is load / sinkage at the largest load."""
    monkeypatch.setenv("RIGIDRING_BED_CACHE", str(tmp_path))
    rec = campaign.soil_vertical_stiffness(_task(TINY))
    assert rec.kind == "soil_vertical_stiffness"
    assert rec.condition["load_N"] == 900.0 and rec.condition["pressure_Pa"] == 193e3
    assert rec.rig["loads_N"] == [300.0, 600.0, 900.0]
    assert rec.columns["force"][-1] >= 0.9 * 900.0


@pytest.mark.parametrize("func", [campaign.soil_vertical_stiffness, campaign.rolling_resistance,
                                  campaign.soil_stress_at_depth])
def test_unknown_settings_refused(func):
    with pytest.raises(ValueError, match="'plate_radius_m' is not a setting"):
        func(_task({**TINY, "plate_radius_m": 0.1}))
    with pytest.raises(ValueError, match="unknown bed 'huge'"):
        func(_task({**TINY, "bed": "huge"}))


def test_every_fe_mesh_key_is_accepted():
    """The coupled tasks take the same mesh keys as the rigid-surface tasks (so a preset can
    run the coupled tests on the mesh of its other FE tests): the tire is built with them."""
    from fe_backend.coupling.rigs import SoilSinkageRig
    from fe_backend.rigs.campaign import _MESH_KEYS, fe_tire

    rig = {**TINY, "n_rubber_1": 1, "n_lug_1": 1}
    assert set(rig) - set(TINY) <= set(_MESH_KEYS)
    _, tire, _ = campaign._build(SoilSinkageRig, _task(rig), "tiny")
    assert tire.mesh.X.shape == fe_tire("hlfs", rig).mesh.X.shape



def test_rolling_resistance_task_builds_the_rig_of_the_condition():
    """The towed-tire task takes the task's load and pressure unless the rig sets a load,
    ``passes_1`` as the rig's number of passes (three passes: a multipass record) and the bed
    keys over the named bed; built without running (no bed settled, no mesh built)."""
    from fe_backend.coupling.rigs import RollingResistanceRig

    r, tire = campaign.prepare("rolling_resistance", _task({**TINY, "passes_1": 3,
                                                            "bed_length_m": 0.9}),
                               build_tire=False)
    assert isinstance(r, RollingResistanceRig) and tire is None
    assert (r.load_N, r.pressure_Pa, r.passes) == (900.0, 193e3, 3)
    assert r.bed.length_m == 0.9 and r.bed.spacing_m == 0.04
    r2, _ = campaign.prepare("rolling_resistance", _task({**TINY, "load_N": 2000.0}),
                             build_tire=False)
    assert r2.load_N == 2000.0 and r2.passes == 1
    with pytest.raises(ValueError, match="not a task function"):
        campaign.prepare("slip_sweeps", _task(TINY))


def test_tangential_tasks_build_their_rigs_at_the_condition():
    """The lateral-on-soil, slip-sweep and cornering tasks take the task's load and pressure;
    the cornering task keeps its rig's wide bed unless the preset names one, and a JSON list
    of slip angles arrives as the rig's tuple. Built without running."""
    from fe_backend.coupling import (CORNERING_BED, CorneringRig, LateralOnSoilRig,
                                     SlipSweepRig)

    for name, cls in (("lateral_step_release_soil", LateralOnSoilRig),
                      ("slip_sweep", SlipSweepRig), ("cornering_sweep", CorneringRig)):
        r, tire = campaign.prepare(name, _task({k: v for k, v in TINY.items() if k != "bed"}),
                                   build_tire=False)
        assert isinstance(r, cls) and tire is None
        assert (r.load_N, r.pressure_Pa) == (900.0, 193e3)
    corner, _ = campaign.prepare("cornering_sweep", _task({"slip_angles_deg": [0, 3, 6]}),
                                 build_tire=False)
    assert corner.bed == CORNERING_BED and corner.slip_angles_deg == (0.0, 3.0, 6.0)
    lat, _ = campaign.prepare("lateral_step_release_soil", _task({"bed": "tiny"}),
                              build_tire=False)
    from fe_backend.coupling.bed import BED_PRESETS
    assert lat.bed == BED_PRESETS["tiny"]


@pytest.mark.slow
def test_lateral_on_soil_task_carries_the_rigid_ground_stiffness(tmp_path, monkeypatch):
    """The task runs the same procedure on rigid ground first and the soil record carries
    that k_l (Eq. 6-44 needs it): identify then reports the total lateral stiffness on soil
    and the soil spring only when 1/k_tot - 1/k_l > 0."""
    from identify.procedures import from_record

    monkeypatch.setenv("RIGIDRING_BED_CACHE", str(tmp_path))
    rec = campaign.lateral_step_release_soil(_task({**TINY, "lateral_force_N": 300.0}))
    assert rec.kind == "lateral_step_release_soil" and rec.condition["load_N"] == 900.0
    assert rec.rig["k_l_N_per_m"] > 0
    res = from_record(rec)
    assert res.value["k_l_tot_soil"] > 0


def test_lateral_load_stays_where_the_patch_sticks():
    """Coulomb friction holds at most tan(phi) F_z sideways: at 3 kN on clayey loam
    (30.51 deg) that is 1768 N, and the study's 1.5 kN would be 85 % of it (the rigid-ground
    patch slides, the hold is never reached). The campaign's lateral load is the study's
    1.5 kN where it is at most half the limit (6 and 9 kN) and half the limit below."""
    import math

    for load in (3000.0, 6000.0, 9000.0):
        f = campaign.stick_lateral_force(1500.0, load, 30.51)
        limit = math.tan(math.radians(30.51)) * load
        assert f <= campaign.STICK_FRACTION * limit + 1e-9
        assert f == pytest.approx(min(1500.0, 0.5 * limit), rel=1e-12)
    assert campaign.stick_lateral_force(1500.0, 3000.0, 30.51) == pytest.approx(883.92, abs=0.01)
    assert campaign.stick_lateral_force(1500.0, 6000.0, 30.51) == 1500.0

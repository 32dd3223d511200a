"""The report's grid section (every table value and coupled output against load and pressure
beside the study's printed value), the record figures of the coupled tangential tests, and the
campaign benchmark's estimate from measured task times (a replay of the runner's schedule)."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rigidring.campaign.report import grid_outputs

ROOT = Path(__file__).resolve().parents[2]


def _write_tables(out: Path, rows_ip, rows_id):
    tab = out / "tables"
    tab.mkdir(parents=True)
    (tab / "in_plane.csv").write_text(
        "load_N,pressure_Pa,k_tot_N_per_m,m_eff_btheta_kg_m2\n"
        + "".join(f"{a!r},{b!r},{c!r},1.5\n" for a, b, c in rows_ip))
    (tab / "identified.csv").write_text(
        "load_N,pressure_Pa,k_l_tot_soil_N_per_m,k_k_soil_N_per_unit_slip,rrc_pass1_1\n"
        + "".join(f"{a!r},{b!r},{c!r},{d!r},{'' if e is None else repr(e)}\n"
                  for a, b, c, d, e in rows_id))


def test_grid_outputs_stand_beside_the_study_values_on_its_grid(tmp_path):
    """Each column the study prints (k_tot, Table 6-2) or the preset reports
    (tables/identified.*: the coupled k_l_tot_soil, k_k_soil, the per-pass rrc) is one series
    over the campaign's conditions; beside it the study's printed value at the same load and
    pressure: k_tot 422.1 kN/m at 193 kPa (Table 6-2), k_l_tot_soil 420.168 kN/m and k_k_soil
    24.3 kN/unit slip at 6 kN, 193 kPa (Tables 6-13, 6-6, clayey loam). Off the study's grid
    (5 kN) there is no reference (the report does not interpolate the study); a symbol the
    study does not print (rrc per pass) has none; a column neither printed nor reported
    (m_eff) is not drawn; an empty cell is no point. On another soil the study's clayey-loam
    values are not a reference."""
    _write_tables(tmp_path, [(6000.0, 193e3, 250e3), (5000.0, 193e3, 240e3)],
                  [(6000.0, 193e3, 1.2e5, 1.5e4, 0.25), (5000.0, 193e3, 1.1e5, 1.4e4, None)])
    g = {s["symbol"]: s for s in grid_outputs(tmp_path, {"tire": "hlfs",
                                                         "soil": "clayey_loam"})}
    assert set(g) == {"k_tot", "k_l_tot_soil", "k_k_soil", "rrc_pass1"}
    assert g["k_tot"]["unit"] == "N_per_m" and g["k_k_soil"]["unit"] == "N_per_unit_slip"
    assert g["k_tot"]["identified"] == {(6000.0, 193e3): 250e3, (5000.0, 193e3): 240e3}
    assert g["k_tot"]["reference"][(6000.0, 193e3)] == pytest.approx(422.1e3, rel=1e-12)
    assert g["k_tot"]["reference"][(5000.0, 193e3)] is None
    assert g["k_l_tot_soil"]["reference"][(6000.0, 193e3)] == pytest.approx(420168.0)
    assert g["k_k_soil"]["reference"][(6000.0, 193e3)] == pytest.approx(24300.0)
    assert g["rrc_pass1"]["identified"] == {(6000.0, 193e3): 0.25}
    assert g["rrc_pass1"]["reference"] == {(6000.0, 193e3): None}
    sand = {s["symbol"]: s for s in grid_outputs(tmp_path, {"tire": "hlfs",
                                                            "soil": "lete_sand"})}
    assert sand["k_l_tot_soil"]["reference"][(6000.0, 193e3)] is None
    assert sand["k_tot"]["reference"][(6000.0, 193e3)] == pytest.approx(422.1e3)
    skipped = grid_outputs(tmp_path, {"tire": "hlfs", "soil": "clayey_loam"}, skip={"k_tot"})
    assert "k_tot" not in {s["symbol"] for s in skipped}


def _records():
    """Synthetic records of the three coupled tangential tests with known slopes: a lateral
    load-hold-release with k = 120 kN/m, a slip sweep F_x = 20 kN * s (then saturating), a
    cornering sweep F_y = -15 kN/rad * alpha."""
    from rigidring.records import Record

    t = np.linspace(0.0, 0.2, 201)
    y = np.where(t < 0.1, 0.0125 * t / 0.1, 0.0125 * np.exp(-(t - 0.1) / 0.02))
    f = np.where(t < 0.1, 120e3 * y, 0.0)
    lat = Record.from_columns("lateral_step_release_soil", {"t_s": t, "force_N": f, "y_m": y},
                              rig={"k_l_N_per_m": 150e3, "mass_kg": 60.0})
    s = np.linspace(0.5, 0.0, 200)
    slip = Record.from_columns("slip_sweep", {"t_s": t[:200], "slip_1": s,
                                              "fx_N": 20e3 * s / (1 + 2 * s)})
    a = np.radians([0.0, 2.0, 4.0, 8.0])
    corner = Record.from_columns("cornering_sweep", {"t_s": np.arange(4.0), "alpha_rad": a,
                                                     "fy_N": -15e3 * a, "mz_N_m": 800 * a},
                                 run={"relaxation_length_m": [None, 0.12, 0.15, 0.2]})
    return lat, slip, corner


def test_coupled_record_figures_draw_the_picked_values(tmp_path):
    """Each coupled record is drawn with what identification picked (hold line, slope at zero
    slip, slope at zero slip angle) and the caption gives the values in kN units: 120 kN/m
    on the soil beside 150 kN/m on rigid ground, the soil spring not identified when the
    series relation is infeasible; 20 kN/unit slip; 15 kN/rad, 800 N m/rad and the
    relaxation lengths in mm."""
    pytest.importorskip("matplotlib")
    from rigidring.campaign.report import _plt, _record_figure

    lat, slip, corner = _records()

    def entry(kind, values, settings=None, details=None):
        return {"kind": kind, "load_N": 6000.0, "pressure_Pa": 193e3, "result": {
            "values": {k: {"value": v, "unit": ""} for k, v in values.items()},
            "settings": settings or {}, "details": details or {}}}

    plt = _plt()
    caps = [_record_figure(plt, lat, entry("lateral_step_release_soil",
                                           {"k_l_tot_soil": 120e3}), tmp_path / "a.png"),
            _record_figure(plt, slip, entry("slip_sweep", {"k_k": 20e3},
                                            details={"k_k_study_line": 17e3}),
                           tmp_path / "b.png"),
            _record_figure(plt, corner, entry("cornering_sweep", {"k_f": 15e3, "k_M": 800.0},
                                              settings={"fy_sign": -1}), tmp_path / "c.png")]
    assert "k_l_tot_soil = 120 kN/m" in caps[0] and "k_l = 150 kN/m" in caps[0]
    assert "k_l_soil = not identified" in caps[0]
    assert "k_k = 20 kN/unit slip" in caps[1] and "line 17" in caps[1]
    assert "k_f = 15 kN/rad" in caps[2] and "k_M = 800 N m/rad" in caps[2]
    assert "120, 150, 200 mm" in caps[2]
    assert all((tmp_path / n).stat().st_size > 1000 for n in ("a.png", "b.png", "c.png"))


def _bench():
    spec = importlib.util.spec_from_file_location("bench_campaign",
                                                  ROOT / "benchmarks" / "campaign.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_schedule_makespan_replays_a_pool_fed_in_order():
    """Tasks taken in order by the first free worker: 3, 3, 2, 2, 2 s on 2 workers end at
    7 s (3+2+2 on one worker, 3+2 on the other); on one worker the sum; a long task submitted
    last sets the end (1, 1, 1, 1, 10 s on 2 workers: 12 s, against 10 s had it gone first)."""
    b = _bench()
    assert b.schedule_makespan([3, 3, 2, 2, 2], 2) == 7
    assert b.schedule_makespan([3, 3, 2, 2, 2], 1) == 12
    assert b.schedule_makespan([1, 1, 1, 1, 10], 2) == 12
    assert b.schedule_makespan([10, 1, 1, 1, 1], 2) == 10


def test_estimate_takes_measured_times_by_condition_then_kind(tmp_path):
    """The estimate gives each task of the campaign the time measured for its kind at its
    condition, else the mean over the kind's measurements, else the time given on the
    command line; kinds with no time are listed, not guessed; the wall time is the replayed
    schedule plus the post-processing time; CPU time is used where the event has it."""
    from rigidring.campaign.runner import Campaign

    b = _bench()
    store = tmp_path / "old" / "store"
    store.mkdir(parents=True)
    ev = []
    for i, (kind, load, pres, sec, cpu) in enumerate([
            ("vertical_stiffness", 3000.0, 103e3, 30.0, 10.0),
            ("vertical_stiffness", 6000.0, 193e3, 50.0, 20.0),
            ("drum_cleat", 3000.0, 103e3, 40.0, None)]):
        ev.append({"event": "submit", "key": f"k{i}", "kind": kind, "load_N": load,
                   "pressure_Pa": pres})
        done = {"event": "done", "key": f"k{i}", "seconds": sec}
        if cpu is not None:
            done["cpu_seconds"] = cpu
        ev.append(done)
    (store / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in ev))
    c = Campaign("hlfs", "clayey_loam", "quick", tmp_path / "c", loads_N=[6000.0, 9000.0],
                 pressures_Pa=[193e3])
    meas = b._measured([tmp_path / "old"])
    est = b.estimate(c, meas, {"camber_step_release": 5.0}, jobs=1, post_s=7.0)
    assert est["basis"]["vertical_stiffness"] == ["mean of 2 measured", "same condition"]
    assert est["per_kind_sum_s"]["vertical_stiffness"] == pytest.approx(50.0 + 40.0)
    assert est["per_kind_sum_s"]["drum_cleat"] == pytest.approx(80.0)
    assert est["per_kind_sum_s"]["camber_step_release"] == 5.0
    assert "shear_box" in est["unmeasured_kinds"]
    assert est["wall_s"] == pytest.approx(est["tasks_sum_s"] + 7.0)  # one worker
    cpu = b.estimate(c, b._measured([store], clock="cpu"), {}, jobs=2, post_s=0.0)
    assert cpu["per_kind_sum_s"]["vertical_stiffness"] == pytest.approx(20.0 + 15.0)
    assert cpu["per_kind_sum_s"]["drum_cleat"] == pytest.approx(80.0)  # wall: no cpu logged
    assert math.isfinite(cpu["wall_min"])


def test_task_events_carry_wall_and_cpu_time(tmp_path):
    """The runner logs each task's wall and CPU time (the CPU time is what a task costs alone
    on a shared machine): both positive, CPU at most wall times the cores (plus timer slack)."""
    import os

    from rigidring.campaign.runner import Campaign, run_campaign
    from rigidring.store import Store

    out = tmp_path / "c"
    run_campaign(Campaign("hlfs", "clayey_loam", "rigid-ring-smoke", out, loads_N=[6000.0],
                          pressures_Pa=[193e3]), jobs=1, quiet=True, report=False)
    done = [e for e in Store(out / "store").events() if e["event"] == "done"]
    assert done
    for e in done:
        assert e["seconds"] > 0 and e["cpu_seconds"] > 0
        assert e["cpu_seconds"] <= e["seconds"] * (os.cpu_count() or 1) + 0.05


def test_task_scale_multiplies_measured_times_not_overrides(tmp_path):
    """Two conditions of the quick preset; the press into the soil measured 100 s and 120 s,
    the drum 40 s at one condition: a scale 0.5 on the press halves both measured times
    (sum 110 s instead of 220 s), a scale on a kind given by ``--task-seconds`` does not apply
    (the override is already the new time), and the basis says how each time was made."""
    from rigidring.campaign.runner import Campaign

    b = _bench()
    store = tmp_path / "old" / "store"
    store.mkdir(parents=True)
    ev = []
    for i, (kind, load, sec) in enumerate([("soil_vertical_stiffness", 6000.0, 100.0),
                                           ("soil_vertical_stiffness", 9000.0, 120.0),
                                           ("drum_cleat", 6000.0, 40.0)]):
        ev.append({"event": "submit", "key": f"k{i}", "kind": kind, "load_N": load,
                   "pressure_Pa": 193e3})
        ev.append({"event": "done", "key": f"k{i}", "seconds": sec})
    (store / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in ev))
    c = Campaign("hlfs", "clayey_loam", "quick", tmp_path / "c", loads_N=[6000.0, 9000.0],
                 pressures_Pa=[193e3])
    meas = b._measured([tmp_path / "old"])
    base = b.estimate(c, meas, {}, jobs=1, post_s=0.0)
    est = b.estimate(c, meas, {"drum_cleat": 10.0}, jobs=1, post_s=0.0,
                     scales={"soil_vertical_stiffness": 0.5, "drum_cleat": 3.0})
    assert base["per_kind_sum_s"]["soil_vertical_stiffness"] == pytest.approx(220.0)
    assert est["per_kind_sum_s"]["soil_vertical_stiffness"] == pytest.approx(110.0)
    assert est["per_kind_sum_s"]["drum_cleat"] == pytest.approx(20.0)  # 2 x the override
    assert est["basis"]["soil_vertical_stiffness"] == ["same condition x 0.5 (--task-scale)"]
    assert est["tasks_sum_s"] == pytest.approx(base["tasks_sum_s"] - 110.0 - 80.0 + 20.0)

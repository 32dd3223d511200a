"""The ``smoke`` preset: FE tire and SPH soil rigs on tiny meshes, end to end, over a 2 x 2 grid,
with a kill and a resume and a dask LocalCluster.

One campaign (HLFS on LETE sand, 3 and 6 kN at 103 and 193 kPa) runs the FE vertical-stiffness
ramp (per condition) and the FE rotational belt step release (per pressure: tire in the air) on
rigid ground (24 x 8 mesh, no lugs), and the SPH plate-sinkage test and the SPH shear box once
(coarse beds), identifies them with ``identify.procedures`` and writes the tables; a second run
of the same campaign reuses every stored result. The same campaign killed (SIGKILL) after two
tests are stored and run again (through the command line, with the grid given as --loads and
--pressures) reruns only the others and ends with byte-identical tables and records; sent to a
dask.distributed LocalCluster it writes the same tables.
"""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rigidring.campaign.presets import load_preset
from rigidring.campaign.runner import Campaign, run_campaign
from rigidring.records import read_record
from rigidring.store import Store, code_fingerprint

LOADS, PRESSURES = (3000.0, 6000.0), (103e3, 193e3)
KINDS = ["vertical_stiffness", "rotational_step_release", "pressure_sinkage", "shear_box"]
#: 4 ramps (one per condition), 2 step releases (one per pressure), 1 plate, 1 shear box
N_TASKS = 4 + 2 + 1 + 1
CODE = "test-" + code_fingerprint(("rigidring", "fe_backend"))
OUTPUTS = ("tables", "tir", "records")


def _campaign(out):
    return Campaign("hlfs", "lete_sand", "smoke", out, loads_N=LOADS, pressures_Pa=PRESSURES,
                    code_version=CODE)


def _timing(key: str) -> bool:
    # a simulation's speed figures: wall time and rates per second of wall time
    return key.startswith("wall_s") or key.endswith("updates_per_s") or key.endswith("steps_per_s")


def _no_wall_time(obj):
    if isinstance(obj, dict):
        return {k: _no_wall_time(v) for k, v in obj.items() if not _timing(k)}
    if isinstance(obj, list):
        return [_no_wall_time(v) for v in obj]
    return obj


def _files(out: Path) -> dict:
    """Output files by path: bytes, except a record sidecar (JSON), whose run statistics hold
    the wall time and speed of the simulation: parsed, those removed."""
    files = {}
    for sub in OUTPUTS:
        for p in sorted((out / sub).rglob("*")):
            if p.is_file():
                files[str(p.relative_to(out))] = (
                    _no_wall_time(json.loads(p.read_text())) if sub == "records"
                    and p.suffix == ".json" else p.read_bytes())
    return files


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    first = run_campaign(_campaign(out), jobs=2, quiet=True, report=False)
    tables = {p.name: p.read_bytes() for p in sorted((out / "tables").iterdir())}
    second = run_campaign(_campaign(out), jobs=1, quiet=True, report=False)
    return out, first, second, tables


def _rows(path: Path) -> list:
    with open(path, newline="") as fh:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]


def _record(out: Path, kind: str, load: float, pressure: float):
    return read_record(out / "records" / f"{kind}_{load:g}N_{pressure:g}Pa.csv")


def test_smoke_preset_is_shipped_and_names_the_fe_and_sph_rigs():
    """The preset loads by name, its default grid is 2 x 2 and every test is simulated by an
    fe_backend rig; the soil tests run once per soil, the belt test once per pressure."""
    p = load_preset("smoke")
    assert [t.kind for t in p.tests] == KINDS
    assert all(t.simulate.startswith("fe_backend.") for t in p.tests)
    assert p.loads_N == LOADS and p.pressures_Pa == PRESSURES
    varies = {t.kind: t.varies_with for t in p.tests}
    assert varies == {"vertical_stiffness": ("load", "pressure"),
                      "rotational_step_release": ("pressure",), "pressure_sinkage": (),
                      "shear_box": ()}
    assert len(_campaign("unused").unique_tasks()) == N_TASKS


def test_smoke_campaign_runs_every_test_then_resume_reruns_nothing(smoke):
    """First run: eight tests (four ramps, one step release per pressure, one plate sinkage
    and one shear box for the soil), none fails; the in-plane table, the reported values and
    one .tir file per condition (four) are written. Second run: every result is reused
    (nothing reruns) and the tables are byte-identical."""
    out, first, second, tables = smoke
    assert not first.failed and len(first.ran) == N_TASKS and first.cached == 0
    assert {"in_plane.csv", "in_plane.json", "identified.csv", "identified.json"} <= set(tables)
    assert len(first.outputs["tir"]) == 4
    assert second.ran == [] and second.cached == N_TASKS and not second.failed
    assert {p.name: p.read_bytes() for p in sorted((out / "tables").iterdir())} == tables


def test_fe_vertical_stiffness_is_eq_6_1_at_the_condition_load(smoke):
    """Eq. 6-1 on the tiny FE tire as the study's Table 6-1 applies it, at each of the four
    conditions: ``k_tot`` is the condition's load over the rim deflection where the ground
    force first reaches it, so it equals that ratio recomputed from the record (1e-9), and
    lies in the band a 220/70B16 tire can have (100-600 kN/m; the study measured about
    250 kN/m). (Not asserted: a stiffer tire at the higher pressure; the tiny 24 x 8 mesh is
    far from converged.)"""
    out = smoke[0]
    rows = {(r["load_N"], r["pressure_Pa"]): r for r in _rows(out / "tables" / "identified.csv")}
    assert set(rows) == {(load, p) for load in LOADS for p in PRESSURES}
    for (load, p), row in rows.items():
        k = row["k_tot_N_per_m"]
        rec = _record(out, "vertical_stiffness", load, p)
        d, f = rec.columns["deflection"], rec.columns["force"]
        i = int(np.flatnonzero(f >= load)[0])
        x_load = d[i - 1] + (load - f[i - 1]) / (f[i] - f[i - 1]) * (d[i] - d[i - 1])
        assert k == pytest.approx(load / x_load, rel=1e-9)
        assert 100e3 < k < 600e3


def test_fe_rotational_step_release_static_and_dynamic_stiffness_agree(smoke):
    """In-plane rotational step release of the lifted belt (Eq. 6-8), run once per pressure
    (the load does not enter) and serving every load (both loads of a pressure carry the same
    values): the identified ``k_btheta`` is within 3 % of the held moment over the held
    rotation read from the record (last quarter of the hold, which the rig reaches with extra
    damping, removed at the release), and within 10 % of ``I_by omega_n^2`` with the belt
    inertia of the mesh (a rigid belt on a torsional spring: static and dynamic stiffness are
    one number); the belt rings lightly damped (0 < zeta < 0.1) and the in-plane table is the
    consistent derivation of it: ``c_btheta = 2 zeta k_btheta / omega_n`` (1e-9)."""
    out = smoke[0]
    rows = {(r["load_N"], r["pressure_Pa"]): r for r in _rows(out / "tables" / "in_plane.csv")}
    for p in PRESSURES:
        rec = _record(out, "rotational_step_release", 0.0, p)
        t, m, th = rec.columns["t"], rec.columns["moment"], rec.columns["theta"]
        t_rel = t[np.flatnonzero(m > 0.5 * m.max())[-1]]
        hold = (t > t_rel - 0.25 * rec.rig["hold_s"]) & (t < t_rel)
        k_static = m[hold].mean() / th[hold].mean()
        row = rows[LOADS[0], p]
        k, zeta, w = (row["k_btheta_N_m_per_rad"], row["zeta_btheta_1"],
                      row["omega_n_btheta_rad_per_s"])
        assert k == pytest.approx(k_static, rel=0.03)
        assert k == pytest.approx(rec.rig["inertia_kg_m2"] * w**2, rel=0.10)
        assert 0.0 < zeta < 0.1
        assert row["c_btheta_N_m_s_per_rad"] == pytest.approx(2 * zeta * k / w, rel=1e-9)
        other = rows[LOADS[1], p]
        assert all(other[c] == row[c] for c in row if c != "load_N")


def test_sph_plate_sinkage_on_lete_sand_stays_elastic_bekker_n_one_sneddon_slope(smoke):
    """Plate sinkage on the study's LETE card (K 17 MPa, G 7 MPa, cohesion 63 kPa from the
    yield stress), run once for the soil and reported at all four conditions: the plate
    pressure rises with sinkage at every sample above 5 kPa; 120 kPa is far below the bearing
    capacity (> 5.7 c = 360 kPa), so the bed answers elastically and the fitted Bekker
    exponent is 1 within 0.1 and ``k_eq = p / z`` is within 25 % of Sneddon's rigid punch on
    a half space, ``2 a E / ((1 - nu^2) pi a^2)``. (The measured LETE sand n is below 1; the
    study's card is too cohesive to yield at these pressures.)"""
    out = smoke[0]
    rec = _record(out, "pressure_sinkage", 0.0, 0.0)
    z, p = rec.columns["z"], rec.columns["p"]
    assert p.max() >= 120e3
    assert np.all(np.diff(p[p > 5e3]) > 0) and np.all(np.diff(z) > 0)
    rows = _rows(out / "tables" / "identified.csv")
    assert len(rows) == 4 and len({r["n_bekker_1"] for r in rows}) == 1
    row = rows[0]
    assert abs(row["n_bekker_1"] - 1.0) < 0.1
    card = json.loads((out / "records" / "pressure_sinkage_0N_0Pa.json").read_text())["soil_card"]
    assert 5.69 * card["cohesion_Pa"] > 2.5 * p.max()  # Prandtl's c N_c (phi = 0) at least
    kb, g = card["bulk_modulus_Pa"], card["shear_modulus_Pa"]
    e, nu = 9 * kb * g / (3 * kb + g), (3 * kb - 2 * g) / (2 * (3 * kb + g))
    a = rec.rig["plate_size_m"]
    sneddon = 2 * a * e / ((1 - nu ** 2) * math.pi * a * a)
    assert 0.75 < row["k_eq_bekker_N_per_m_n2"] / sneddon < 1.25


def test_sph_shear_box_gives_the_closed_form_strength_of_the_card(smoke):
    """Direct shear box on the study's LETE card (phi 31.1 deg, psi 0, c 63 kPa), three runs
    at 25, 50 and 100 kPa, once for the soil and reported at every condition. In direct shear
    a non-associated Drucker-Prager soil fails on the horizontal (zero-extension) plane at
    Davis's strength, which for psi = 0 is tan(phi_ds) = 3 alpha_phi and c_ds = k_c
    (:func:`fe_backend.soil.rigs.box_strength`: 26.33 deg, 51.96 kPa here): the Mohr-Coulomb
    line fitted to the peak shear stress against the normal stress on the split plane at the
    peak has phi within 3 deg and c within 15 % of it (measured on the 40 mm lattice, six
    particles over the box height: 27.35 deg, 54.9 kPa; with helper C's box changes of this
    session in the tree 28.8 deg, 51.5 kPa). Each run peaks before the end of its 15 mm of shear (this stiff card
    fails within about 10 mm), the peak shear stress grows with the normal stress, and the
    Janosi displacement modulus K is positive and shorter than the shear travel."""
    from fe_backend.soil.materials import SoilCard
    from fe_backend.soil.rigs import box_strength

    out = smoke[0]
    rows = _rows(out / "tables" / "identified.csv")
    assert len({(r["c_mohr_coulomb_Pa"], r["phi_mohr_coulomb_rad"]) for r in rows}) == 1
    row = rows[0]
    side = json.loads((out / "records" / "shear_box_0N_0Pa.json").read_text())
    card = SoilCard.from_dict(side["soil_card"])
    c_ds, phi_ds = box_strength(card)
    assert math.degrees(phi_ds) == pytest.approx(26.335, abs=0.01)
    assert abs(math.degrees(row["phi_mohr_coulomb_rad"] - phi_ds)) < 3.0
    assert row["c_mohr_coulomb_Pa"] == pytest.approx(c_ds, rel=0.15)
    runs = side["runs"]
    assert [r["normal_pressure_Pa"] for r in runs] == [25e3, 50e3, 100e3]
    assert not any(r["peak_at_end"] for r in runs)
    assert np.all(np.diff([r["peak_shear_stress_Pa"] for r in runs]) > 0)
    rec = _record(out, "shear_box", 0.0, 0.0)
    assert 0.0 < row["K_janosi_m"] < rec.columns["j"].max()


_DRIVER = [sys.executable, "-m", "rigidring.cli", "campaign", "run", "--tire", "hlfs",
           "--soil", "lete_sand", "--preset", "smoke", "--loads", "3", "6", "--pressures",
           "103", "193", "--jobs", "1", "--quiet", "--no-report", "--out"]


def test_killed_smoke_campaign_resumes_and_reruns_only_unfinished(smoke, tmp_path):
    """SIGKILL the 2 x 2 FE/SPH campaign, started from the command line with the grid as
    ``--loads 3 6 --pressures 103 193`` (its whole process group), once two tests are
    stored, run it again: the resume runs exactly the tests that were not stored (each once),
    and the tables, .tir files, record data and TYDEX files equal those of the uninterrupted
    run on a process pool byte for byte (the FE and SPH kernels are deterministic on one
    thread), the record sidecars too apart from the simulations' wall times and speeds."""
    ref_out = smoke[0]
    out = tmp_path / "killed"
    proc = subprocess.Popen(_DRIVER + [str(out)],
                            env={**os.environ, "NUMBA_NUM_THREADS": "1",
                                 "RIGIDRING_CODE_VERSION": CODE},
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    events = out / "store" / "events.jsonl"
    deadline = time.monotonic() + 600
    try:
        while time.monotonic() < deadline:
            if events.is_file() and events.read_text().count('"event": "done"') >= 2:
                break
            if proc.poll() is not None:
                pytest.fail(f"campaign ended before it could be killed: {proc.stderr.read()}")
            time.sleep(0.05)
        else:
            pytest.fail("campaign stored fewer than two tests in 600 s")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        proc.stderr.close()
    store = Store(out / "store")
    keys = [t.key for t in _campaign(out).unique_tasks()]
    assert len(keys) == N_TASKS
    done_at_kill = {s.key for s in store.status(keys) if s.state == "done"}
    assert 2 <= len(done_at_kill) < N_TASKS
    # the test in flight left the claim of a dead process: stale, reported as missing
    assert all(s.state in ("done", "missing") for s in store.status(keys))
    summary = run_campaign(_campaign(out), jobs=1, quiet=True, report=False)
    assert sorted(summary.ran) == sorted(set(keys) - done_at_kill)
    assert summary.cached == len(done_at_kill)
    resumed = [e["key"] for e in store.events() if e["event"] == "submit"
               and e["pid"] == os.getpid()]
    assert sorted(resumed) == sorted(set(keys) - done_at_kill)
    assert _files(out) == _files(ref_out)


def test_smoke_campaign_through_a_dask_local_cluster_gives_identical_tables(smoke, tmp_path):
    """The same 2 x 2 FE/SPH campaign sent to a dask.distributed LocalCluster on TCP loopback
    (one worker process with one thread, by its ``tcp://127.0.0.1:PORT`` address as
    ``--scheduler`` takes it) runs every test there and writes the same tables, .tir files,
    records and TYDEX files as the local process pool (sidecars without wall times)."""
    distributed = pytest.importorskip(
        "dask.distributed", reason="dask.distributed not installed (extra 'distributed')")
    ref_out = smoke[0]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  protocol="tcp", host="127.0.0.1", scheduler_port=0,
                                  dashboard_address=None,
                                  env={"NUMBA_NUM_THREADS": "1"}) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        summary = run_campaign(_campaign(tmp_path / "dask"), scheduler=address, quiet=True,
                               report=False)
    assert len(summary.ran) == N_TASKS and not summary.failed
    assert _files(tmp_path / "dask") == _files(ref_out)
    assert f"dask scheduler {address}, 1 workers" in Path(summary.log).read_text()
    hosts = {e["worker"] for e in Store(tmp_path / "dask" / "store").events()
             if e["event"] == "done"}
    assert all(not w.endswith(f":{os.getpid()}") for w in hosts)


@pytest.mark.parametrize("simulate,rig,soil,match", [
    ("fe_backend.rigs.campaign:vertical_stiffness", {"press_speed_mm_per_s": 400.0}, "rigid",
     "press_speed_mm_per_s"),
    ("fe_backend.rigs.campaign:rotational_step_release", {"load_N": 1.0}, "rigid", "load_N"),
    ("fe_backend.soil.campaign:pressure_sinkage", {"spacing_mm": 50.0}, "lete_sand",
     "spacing_mm"),
    ("fe_backend.soil.campaign:pressure_sinkage", {}, "peat", "peat"),
    ("fe_backend.soil.campaign:shear_box", {"normal_pressure_Pa": 5e4}, "lete_sand",
     "normal_pressure_Pa"),
    ("fe_backend.soil.campaign:shear_box", {"normal_pressures_Pa": [5e4, 5e4, 5e4]},
     "lete_sand", "2 or more distinct"),
    ("fe_backend.soil.campaign:shear_box", {"normal_pressures_Pa": [1e4, 2e4]}, "lete_sand",
     "at least 3"),
    ("fe_backend.rigs.campaign:drum_cleat", {"mesh": "medium"}, "rigid", "medium"),
    ("fe_backend.rigs.campaign:vertical_stiffness", {"integration": "full"}, "rigid",
     "integration 'full' is not a choice"),
    ("fe_backend.rigs.campaign:camber_step_release", {"mesh": "coarse", "n_theta_1": 24},
     "rigid", "not both"),
    ("fe_backend.rigs.campaign:translational_step_release", {"mode": "camber"}, "rigid",
     "'mode' is set by the test kind"),
    ("fe_backend.rigs.campaign:lateral_step_release", {"load_N": 1.0}, "rigid", "load_N")])
def test_smoke_task_functions_name_a_bad_rig_key_or_soil(simulate, rig, soil, match):
    """A rig setting that is not a field of the rig (or has the wrong unit suffix), or a soil
    without an SPH card, is refused before anything is simulated, naming the key."""
    from rigidring.campaign.tasks import resolve

    task = {"tire": "hlfs", "soil": soil, "kind": "x", "rig": rig,
            "condition": {"load_N": LOADS[1], "pressure_Pa": PRESSURES[1]}}
    with pytest.raises(ValueError, match=match):
        resolve(simulate)(task)

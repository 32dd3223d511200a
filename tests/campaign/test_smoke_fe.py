"""The ``smoke`` preset: FE tire and SPH soil rigs on tiny meshes, one condition, end to end.

One campaign (HLFS on LETE sand, 6 kN, 193 kPa) runs the FE vertical-stiffness ramp and the FE
rotational belt step release on rigid ground (24 x 8 mesh, no lugs) and the SPH plate-sinkage
test (coarse quarter bed), identifies them with ``identify.procedures`` and writes the tables;
a second run of the same campaign must reuse every stored result.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rigidring.campaign.presets import load_preset
from rigidring.campaign.runner import Campaign, run_campaign
from rigidring.records import read_record
from rigidring.store import code_fingerprint

LOAD, PRESSURE = 6000.0, 193e3
CODE = "test-" + code_fingerprint(("rigidring", "fe_backend"))


def _campaign(out):
    return Campaign("hlfs", "lete_sand", "smoke", out, loads_N=[LOAD], pressures_Pa=[PRESSURE],
                    code_version=CODE)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    first = run_campaign(_campaign(out), jobs=1, quiet=True, report=False)
    tables = {p.name: p.read_bytes() for p in sorted((out / "tables").iterdir())}
    second = run_campaign(_campaign(out), jobs=1, quiet=True, report=False)
    return out, first, second, tables


def _row(path: Path) -> dict:
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    return {k: float(v) for k, v in rows[0].items()}


def _record(out: Path, kind: str):
    return read_record(out / "records" / f"{kind}_{LOAD:g}N_{PRESSURE:g}Pa.csv")


def test_smoke_preset_is_shipped_and_names_the_fe_and_sph_rigs():
    """The preset loads by name and every test is simulated by an fe_backend rig."""
    p = load_preset("smoke")
    assert [t.kind for t in p.tests] == ["vertical_stiffness", "rotational_step_release",
                                        "pressure_sinkage"]
    assert all(t.simulate.startswith("fe_backend.") for t in p.tests)


def test_smoke_campaign_runs_every_test_then_resume_reruns_nothing(smoke):
    """First run: the three tests run, none fails, the in-plane table, the reported values and
    one .tir file are written. Second run of the same campaign: every result is reused from
    the store (nothing reruns) and the tables are byte-identical."""
    out, first, second, tables = smoke
    assert not first.failed and len(first.ran) == 3 and first.cached == 0
    assert {"in_plane.csv", "in_plane.json", "identified.csv", "identified.json"} <= set(tables)
    assert len(first.outputs["tir"]) == 1
    assert second.ran == [] and second.cached == 3 and not second.failed
    assert {p.name: p.read_bytes() for p in sorted((out / "tables").iterdir())} == tables


def test_fe_vertical_stiffness_is_positive_and_near_the_rigs_tangent_fit(smoke):
    """Eq. 6-1 on the tiny FE tire: ``k_tot`` from identify's linear-range slope is positive,
    inside the band a 220/70B16 tire can have (100-600 kN/m; the study measured about
    250 kN/m), and between 0.4 and 1.1 times the rig's own fit (least squares of ground force
    on deflection from 20 % of the load to the load). The band is wide because the lugless
    24-node tire stiffens as its contact patch grows (nodes enter contact one by one), so the
    slope depends on the range: the rig's fit is the stiff upper part (about 400 kN/m),
    identify's automatic range the more linear middle (about 215 kN/m)."""
    out = smoke[0]
    k = _row(out / "tables" / "identified.csv")["k_tot_N_per_m"]
    rec = _record(out, "vertical_stiffness")
    d, f = rec.columns["deflection"], rec.columns["force"]
    assert f.max() >= LOAD
    press = (f > 0.2 * LOAD) & (np.arange(f.size) <= int(np.argmax(f >= LOAD)))
    k_fit = np.polyfit(d[press], f[press], 1)[0]
    assert 100e3 < k < 600e3
    assert 0.4 < k / k_fit < 1.1, (k, k_fit)


def test_fe_rotational_step_release_gives_the_held_stiffness_and_consistent_damping(smoke):
    """In-plane rotational step release of the lifted belt (Eq. 6-8): the identified
    ``k_btheta`` is within 15 % of the held moment over the held rotation read from the
    record (last quarter of the hold), the belt rings lightly damped (0 < zeta < 0.1), and the
    in-plane table is the consistent derivation of it: ``c_btheta = 2 zeta k_btheta /
    omega_n`` (1e-9)."""
    out = smoke[0]
    rec = _record(out, "rotational_step_release")
    t, m, th = rec.columns["t"], rec.columns["moment"], rec.columns["theta"]
    t_rel = t[np.flatnonzero(m > 0.5 * m.max())[-1]]
    hold = (t > t_rel - 0.25 * rec.rig["hold_s"]) & (t < t_rel)
    k_static = m[hold].mean() / th[hold].mean()
    row = _row(out / "tables" / "in_plane.csv")
    k, zeta, w = (row["k_btheta_N_m_per_rad"], row["zeta_btheta_1"],
                  row["omega_n_btheta_rad_per_s"])
    assert k == pytest.approx(k_static, rel=0.15)
    assert 0.0 < zeta < 0.1
    assert row["c_btheta_N_m_s_per_rad"] == pytest.approx(2 * zeta * k / w, rel=1e-9)


def test_sph_plate_sinkage_on_lete_sand_stays_elastic_bekker_n_one_sneddon_slope(smoke):
    """Plate sinkage on the study's LETE card (K 17 MPa, G 7 MPa, cohesion 63 kPa from the
    yield stress): the plate pressure rises with sinkage at every sample above 5 kPa; 120 kPa
    is far below the bearing capacity (> 5.7 c = 360 kPa), so the bed answers elastically and
    the fitted Bekker exponent is 1 within 0.1 and ``k_eq = p / z`` is within 25 % of
    Sneddon's rigid punch on a half space, ``2 a E / ((1 - nu^2) pi a^2)``. (The measured
    LETE sand n is below 1; the study's card is too cohesive to yield at these pressures.)"""
    out = smoke[0]
    rec = _record(out, "pressure_sinkage")
    z, p = rec.columns["z"], rec.columns["p"]
    assert p.max() >= 120e3
    assert np.all(np.diff(p[p > 5e3]) > 0) and np.all(np.diff(z) > 0)
    row = _row(out / "tables" / "identified.csv")
    assert abs(row["n_bekker_1"] - 1.0) < 0.1
    card = json.loads((out / "records" / f"pressure_sinkage_{LOAD:g}N_{PRESSURE:g}Pa.json")
                      .read_text())["soil_card"]
    assert 5.69 * card["cohesion_Pa"] > 2.5 * p.max()  # Prandtl's c N_c (phi = 0) at least
    kb, g = card["bulk_modulus_Pa"], card["shear_modulus_Pa"]
    e, nu = 9 * kb * g / (3 * kb + g), (3 * kb - 2 * g) / (2 * (3 * kb + g))
    a = rec.rig["plate_size_m"]
    sneddon = 2 * a * e / ((1 - nu ** 2) * math.pi * a * a)
    assert 0.75 < row["k_eq_bekker_N_per_m_n2"] / sneddon < 1.25


@pytest.mark.parametrize("simulate,rig,soil,match", [
    ("fe_backend.rigs.campaign:vertical_stiffness", {"press_speed_mm_per_s": 400.0}, "rigid",
     "press_speed_mm_per_s"),
    ("fe_backend.rigs.campaign:rotational_step_release", {"load_N": 1.0}, "rigid", "load_N"),
    ("fe_backend.soil.campaign:pressure_sinkage", {"spacing_mm": 50.0}, "lete_sand",
     "spacing_mm"),
    ("fe_backend.soil.campaign:pressure_sinkage", {}, "peat", "peat")])
def test_smoke_task_functions_name_a_bad_rig_key_or_soil(simulate, rig, soil, match):
    """A rig setting that is not a field of the rig (or has the wrong unit suffix), or a soil
    without an SPH card, is refused before anything is simulated, naming the key."""
    from rigidring.campaign.tasks import resolve

    task = {"tire": "hlfs", "soil": soil, "kind": "x", "rig": rig,
            "condition": {"load_N": LOAD, "pressure_Pa": PRESSURE}}
    with pytest.raises(ValueError, match=match):
        resolve(simulate)(task)

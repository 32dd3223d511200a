"""Validation report: every case of issue 8 is listed; the cases computable without FE/SPH
carry a named cause and an extension that lowers the error.

Theory. A soil spring in series with the tire's lateral spring gives
1/k_tot = 1/k_l + 1/k_s < 1/k_l for every k_s > 0, so k_tot < k_l: it cannot explain a total
on soil above the rigid-ground value; a parallel path (k_l + k_p) or a stiffened tread path
(lambda k_l, lambda > 1) can.
"""

from __future__ import annotations

import json

from identify.diagnose.validate import validation_cases, write_report
from rigidring.cli import main

NAMES = ["vertical_stiffness", "lateral_stiffness", "longitudinal_stiffness",
         "clayey_loam_sinkage_80kPa", "clayey_loam_friction_angle", "soil_stress_200mm",
         "multipass_rrc", "lateral_stiffness_on_soil"]


def test_every_case_listed_and_nulls_have_reasons(tmp_path, capsys):
    assert main(["validate", "--json", "--report", str(tmp_path)]) == 0
    report = json.loads(capsys.readouterr().out)
    cases = {c["name"]: c for c in report["cases"]}
    assert list(cases) == NAMES
    for c in report["cases"]:
        assert {"name", "measured", "simulated", "unit", "error_pct", "cause", "extended",
                "error_after_pct"} <= set(c)
        assert c["measured"] is not None and c["measured"] > 0
        if c["simulated"] is None:
            assert c["reason"] and c["error_pct"] is None
    assert (tmp_path / "validation.md").read_text().count("| ") > 8


def test_lateral_on_soil_series_bound_and_parallel_path():
    """Every study condition violates the series bound (k_tot > k_l); the extension's
    leave-one-out error is below a third of the series model's error."""
    case = {c["name"]: c for c in validation_cases()["cases"]}["lateral_stiffness_on_soil"]
    for d in case["details"]["conditions"]:
        assert d["k_tot_soil_N_per_m"] > d["k_l_N_per_m"]
    assert case["error_after_pct"] < case["error_pct"] / 3


def test_multipass_memory_lowers_held_out_error():
    case = {c["name"]: c for c in validation_cases()["cases"]}["multipass_rrc"]
    assert case["error_after_pct"] < case["error_pct"]
    assert len(case["details"]["pass3_predictions"]) == 3


def test_report_writer(tmp_path):
    path = write_report({"cases": []}, tmp_path / "r")
    assert path.exists() and (tmp_path / "r" / "validation.json").exists()

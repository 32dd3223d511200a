"""Mesh convergence of the FE tire's vertical stiffness (issue #4 acceptance) and of its
longitudinal tread stiffness k_cx (slow)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "fe_convergence.py"


def _load():
    spec = importlib.util.spec_from_file_location("fe_convergence_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_coarse_and_standard_vertical_stiffness_differ_by_less_than_10_percent():
    """Inflate the HLFS tire to 193 kPa and press it on rigid ground to 6 kN on the
    ``coarse`` and ``standard`` meshes (examples/fe_convergence.py).

    A converging discretisation changes the stiffness less and less as it is refined; issue
    #4 asks that the two presets agree within 10 % in vertical stiffness. Asserted on the
    two measures taken over the same load window on both meshes: the slope of ground force
    against deflection from 20 % to 100 % of the load (the rig's fit) and the secant
    load / deflection at 6 kN. (identify's k_tot picks its own linear window on each curve of
    a progressive force-deflection curve, so it moves with the window as well as the mesh;
    it is held to a looser 15 %.) Both runs close their energy balance within 2 % and reach
    the load. (With the lugs picked cell by cell on a uniform grid the coarse tire was 18 %
    stiffer than standard; meshed on their outline, 84 x 26 against 168 x 32: 336.9 against
    327.7 N/mm slope, 287.4 against 278.9 secant, 24 Dec 2026.)
    (Several minutes on 2 cores: the standard mesh has about 11 700 hexahedra at a 2.5 us
    step.)"""
    res = _load().main(193.0, 6000.0, ("coarse", "standard"))
    print(json.dumps(res))  # the figures, for the record (pytest -s)
    c, s = res["by_mesh"]["coarse"], res["by_mesh"]["standard"]
    for r in (c, s):
        assert r["reached_load"]
        assert r["energy_balance_error_1"] < 0.02
    assert c["hexahedra"] < s["hexahedra"]
    for key in ("k_tot_rig_fit_N_per_m", "k_tot_secant_N_per_m"):
        assert c[key] == pytest.approx(s[key], rel=0.10), key
    assert c["k_tot_N_per_m"] == pytest.approx(s["k_tot_N_per_m"], rel=0.15)


@pytest.mark.slow
def test_kcx_coarse_and_standard_differ_by_less_than_10_percent():
    """Longitudinal tread stiffness at the study's validation condition (193 kPa, 5898 N,
    1500 N at the rim, rim locked; the calibration's rig: 4 us mass scaling, dynamic
    relaxation, selectively integrated lugs, printed cards) on the ``coarse`` and
    ``standard`` meshes (examples/fe_convergence.py --kcx).

    A converged discretisation gives the same static stiffness on both meshes within the
    10 % the issue accepts for the vertical stiffness; both runs close their energy balance
    within 2 % and reach the force. The series split (rim to carcass under the contact, to
    the tread surface, to the ground) is printed for the record (pytest -s). (With the lugs
    picked cell by cell on a uniform grid: coarse 199.7 against standard 124.1 N/mm; on their
    outline, 24 Dec 2026: 168.6 against 176.2, sidewall share 1809 against 1813, tread share
    194 against 199 N/mm; about 7 min on one thread.)"""
    res = _load().main_kcx(("coarse", "standard"), threads=1)
    print(json.dumps(res, default=float))
    c, s = res["by_mesh"]["coarse"], res["by_mesh"]["standard"]
    for r in (c, s):
        assert r["energy_balance_error_1"] < 0.02
        assert r["force_N"] == pytest.approx(1500.0, rel=0.05)
    assert c["k_N_per_m"] == pytest.approx(s["k_N_per_m"], rel=0.10)

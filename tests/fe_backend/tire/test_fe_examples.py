"""examples/fe_vertical_stiffness.py: the example's identified k_tot is the record's slope."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "fe_vertical_stiffness.py"


def _load():
    spec = importlib.util.spec_from_file_location("fe_vertical_stiffness_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_example_vertical_stiffness_closes_energy_and_agrees_with_the_rig_fit():
    """At 3 kN and 193 kPa on the coarse HLFS mesh: the energy balance closes within 2 %,
    identify's linear-range slope and the rig's fit above 20 % of the load agree within 15 %,
    and the secant stiffness (load / deflection, the study's literal definition) is below the
    tangent slope (a progressive, stiffening force-deflection curve, as for any tire)."""
    res = _load().main(193.0, 3000.0)
    assert res["energy_balance_error_1"] < 0.02
    assert res["k_tot_N_per_m"] == pytest.approx(res["k_tot_rig_fit_N_per_m"], rel=0.15)
    assert res["k_tot_secant_N_per_m"] < res["k_tot_N_per_m"]

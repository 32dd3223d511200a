"""Examples are tests: what each vehicle example shows, checked (the drawbar one is slow)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_multipass_example_memory():
    """Three passes: with memory the rut deepens every pass and the front rolling resistance
    falls from pass 1 to 2; without memory every pass repeats the first exactly."""
    r = _load("vehicle_multipass").result()
    on, off = r["memory_on"], r["memory_off"]
    assert np.all(np.diff(on["rut_depth_m"]) > 0)
    assert on["rrc_front"][1] < on["rrc_front"][0]
    assert len(set(off["rrc_front"])) == 1 and len(set(off["rut_depth_m"])) == 1


@pytest.mark.slow
def test_drawbar_example_4wd_pulls_more():
    """At every slip 4WD pulls more than 2WD (front wheels add traction instead of only rolling
    resistance); both close the power balance within 2 % and pull rises with slip."""
    r = _load("vehicle_drawbar").result()
    two, four = r["2WD"], r["4WD"]
    assert np.all(np.array(four["drawbar_pull_N"]) > np.array(two["drawbar_pull_N"]))
    for x in (two, four):
        assert x["power_balance_error"] < 0.02
        assert np.all(np.diff(x["drawbar_pull_N"]) > 0)

"""examples/sph_column.py: the settled column matches rho g depth and Jaky's K0 within 3 %."""

import importlib.util
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "sph_column.py"


def test_sph_column_example():
    spec = importlib.util.spec_from_file_location("sph_column", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    res = mod.result()
    assert res["sigma_v_rel_error_1"] < 0.03, res
    assert res["k0_rel_error_1"] < 0.03, res

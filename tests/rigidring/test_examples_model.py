"""examples/free_decay_modes.py: the identified modes are the model's modes and closed forms."""

import importlib.util
import math
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "free_decay_modes.py"


def _load():
    spec = importlib.util.spec_from_file_location("free_decay_modes", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_free_decay_example_recovers_linear_and_closed_form_modes():
    """Each identified free decay matches the linearised model (f 0.5 %, zeta 1 %), and the
    single-DOF closed forms of the HLFS reference at 6 kN, 193 kPa: vertical on the ground
    sqrt((k_bz + k_vr)/m_b), lifted wind-up sqrt(k_btheta/I_by), lateral sqrt(k_by/m_b),
    camber sqrt(k_bgamma/I_bx), with zeta = c / (2 sqrt(k m))."""
    mod = _load()
    p = mod.hlfs_params()
    res = {r["state"]: r for r in mod.identify_modes(p)}
    assert set(res) == {"z_b_m", "x_b_m", "theta_b_rad", "y_b_m", "gamma_b_rad"}
    for r in res.values():
        assert r["frequency_Hz"] == pytest.approx(r["linear_frequency_Hz"], rel=5e-3)
        assert r["damping_ratio"] == pytest.approx(r["linear_damping_ratio"], rel=1e-2)
    ip, op = p.in_plane, p.out_of_plane
    closed = {
        "z_b_m": (ip.k_bz + ip.k_vr, ip.c_bz + ip.c_vr, ip.m_b),
        "theta_b_rad": (ip.k_btheta, ip.c_btheta, ip.I_by),
        "y_b_m": (op.k_by, op.c_by, op.m_b),
        "gamma_b_rad": (op.k_bgamma, op.c_bgamma, op.I_bx),
    }
    for state, (k, c, m) in closed.items():
        assert res[state]["frequency_Hz"] == pytest.approx(math.sqrt(k / m) / (2 * math.pi),
                                                           rel=5e-3)
        assert res[state]["damping_ratio"] == pytest.approx(c / (2 * math.sqrt(k * m)),
                                                            rel=1e-2)

"""The ``quick`` preset end to end at one condition (slow: tens of minutes on 2 cores): FE
rigid-surface tests, SPH plate sinkage and shear box, and the coupled tests on the SPH bed (the
press, the towed tire, the slip sweep, the lateral step release and the cornering sweep, see
the preset), identified and derived into complete sidewall groups, with one .tir file."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from rigidring.campaign.runner import Campaign, run_campaign
from rigidring.records import read_record

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    # RIGIDRING_QUICK_OUT: a campaign folder to run in (a rerun resumes from its store)
    out = (Path(os.environ["RIGIDRING_QUICK_OUT"]) if os.environ.get("RIGIDRING_QUICK_OUT")
           else tmp_path_factory.mktemp("quick"))
    c = Campaign("hlfs", "clayey_loam", "quick", out, loads_N=[6000.0], pressures_Pa=[193e3])
    s = run_campaign(c, jobs=2, quiet=True)
    return out, s


def _row(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    return {k: float(v) for k, v in rows[0].items() if v not in ("", "[]")
            and k != "notes"}


def test_quick_campaign_fills_the_vertical_and_sidewall_groups(quick):
    """Every test runs; the in-plane table holds k_tot (Eq. 6-1 at the condition load, in
    the band of a 220/70B16 tire, 100-600 kN/m; measured 250), the first vertical mode (the
    study's drum-cleat range is 45-94 Hz; a 40-150 Hz band here) and its series split
    1/k_tot = 1/k_bz + 1/k_vr with k_bz + k_vr = m_b omega^2 (1e-9, m_b the FE tire mass),
    the soil spring in series (k_tot_soil < k_soil and < k_tot, Eq. 6-17) and the rotational
    group; the out-of-plane table the translational and camber groups, all lightly damped
    (0 < zeta < 0.15); one .tir file is written (k_l completed in series with the identified
    sidewall)."""
    out, s = quick
    from rigidring.campaign.presets import load_preset

    assert not s.failed and len(s.ran) == len(load_preset("quick").tests)
    ip = _row(out / "tables" / "in_plane.csv")
    op = _row(out / "tables" / "out_of_plane.csv")
    k_tot, k_bz, k_vr = ip["k_tot_N_per_m"], ip["k_bz_N_per_m"], ip["k_vr_N_per_m"]
    assert 100e3 < k_tot < 600e3
    assert 40.0 < ip["f_Hz"] < 150.0
    assert 1 / k_tot == pytest.approx(1 / k_bz + 1 / k_vr, rel=1e-9)
    from fe_backend.rigs.campaign import masses
    from rigidring.campaign.presets import load_preset

    m_b = masses("hlfs", 6000.0, 193e3, rig=load_preset("quick").masses_rig)["m_b"]
    assert k_bz + k_vr == pytest.approx(m_b * (2 * math.pi * ip["f_Hz"]) ** 2, rel=1e-9)
    assert ip["k_tot_soil_N_per_m"] < min(ip["k_soil_N_per_m"], k_tot)
    for z in (ip["zeta_btheta_1"], op["zeta_by_1"], op["zeta_bgamma_1"]):
        assert 0.0 < z < 0.15
    assert len(s.outputs["tir"]) == 1


def _sidewall_share(rig):
    """``1 + (sidewall share) / (belt share)`` of the mass and of the inertias about the spin
    (y) and longitudinal (x) axes, from the FE tire's lumped nodal masses (sidewall nodes not
    in the belt nor the beads)."""
    import numpy as np

    from fe_backend.rigs.belt import BELT_PARTS
    from fe_backend.rigs.campaign import fe_tire
    from fe_backend.tire.model import SIDEWALL_PARTS
    from fe_backend.tire.solver import ExplicitSolver

    t = fe_tire("hlfs", dict(rig))
    m = ExplicitSolver(t.explicit_model(pressure_Pa=0.0), threads=1).physical_mass
    belt = np.setdiff1d(t.part_nodes(BELT_PARTS), t.mesh.bead_nodes)
    side = np.setdiff1d(t.part_nodes(SIDEWALL_PARTS), np.concatenate([belt, t.mesh.bead_nodes]))
    X = t.mesh.X

    def inertia(n, a, b):
        return float(np.sum(m[n] * (X[n, a] ** 2 + X[n, b] ** 2)))

    return {"rotational_step_release": 1 + inertia(side, 0, 2) / inertia(belt, 0, 2),
            "translational_step_release": 1 + m[side].sum() / m[belt].sum(),
            "camber_step_release": 1 + inertia(side, 1, 2) / inertia(belt, 1, 2)}


def test_quick_belt_tests_static_and_dynamic_stiffness(quick):
    """The belt step releases: the stiffness from the held state (hold load over the
    deflection from the released equilibrium) exceeds the one from the ringing frequency with
    the FE belt mass or inertia (k_dyn = m_belt omega_n^2), by no more than the sidewall's
    share: the sidewall is the spring, and a spring's own mass adds to the mass it carries
    (Rayleigh: m_eff = m_belt + sum m_i phi_i^2 over the sidewall nodes, |phi_i| <= 1 moving
    no more than the belt), so 1 < k / k_dyn = m_eff / m_belt < 1 + m_sidewall / m_belt (and
    likewise for the inertias about the spin and longitudinal axes); the light damping
    (zeta < 0.15) changes omega by under 1.2 %. Measured on the quick tire: 1.14, 1.25, 1.12
    against the bounds 1.20, 1.34, 1.24 (rotation, translation, camber)."""
    out, _ = quick
    from rigidring.campaign.presets import load_preset

    bound = _sidewall_share(load_preset("quick").masses_rig)
    ident = json.loads((out / "identification.json").read_text())
    sym = {"rotational_step_release": "k_btheta", "translational_step_release": "k_by",
           "camber_step_release": "k_bgamma"}
    seen = set()
    for e in ident:
        if e["kind"] in sym:
            k = e["result"]["values"][sym[e["kind"]]]["value"]
            k_dyn = e["result"]["details"]["k_from_frequency"]
            assert 1.0 < k / k_dyn < bound[e["kind"]], (e["kind"], k, k_dyn, bound)
            seen.add(e["kind"])
    assert seen == set(sym)


def test_quick_shear_box_on_the_calibrated_clayey_loam(quick):
    """The SPH shear box on the shipped clayey-loam card (40 mm particles: a 10 x 5 x 6 sample,
    10, 20 and 40 kPa, not preconsolidated), identified into tables/identified.csv: the peak
    shear stress grows with the normal stress (phi > 0) and lies within 8 deg of Davis's
    closed form for the card's cone (:func:`fe_backend.soil.rigs.box_strength`, 30.5 deg: the
    card was calibrated to it with the preconsolidated box on finer particles, 30.43 deg);
    measured on this coarse sample 36.2 deg with an intercept of 5.8 kPa against the cone's
    10.2 (within a factor 2 asserted), Janosi K positive (the 20 kPa run still rises at the
    end of its travel, so its K is fitted with tau_max fixed at its peak)."""
    from fe_backend.soil.calibrate import load_calibrated_card
    from fe_backend.soil.rigs import box_strength

    out, _ = quick
    row = _row(out / "tables" / "identified.csv")
    c_ds, phi_ds = box_strength(load_calibrated_card("clayey_loam"))
    assert 0.0 < row["phi_mohr_coulomb_rad"]
    assert abs(row["phi_mohr_coulomb_rad"] - phi_ds) < math.radians(8.0)
    assert 0.5 * c_ds < row["c_mohr_coulomb_Pa"] < 2.0 * c_ds
    assert row["K_janosi_m"] > 0


def test_quick_towed_tire_rolling_resistance_at_the_middle_condition(quick):
    """At 6 kN, 193 kPa (the only condition where quick tows the tire) the single pass and the
    three passes over the same soil are identified and reported: each rrc (|F_x| / F_z over
    the steady part, Eq. 6-55) is positive and below 0.5 (a towed tire in soft soil; the
    study's multipass measurements are 0.17-0.18 at 2 kN, one measured pass of this preset's
    tire, lugged with selectively integrated lugs, 0.255 with a 74 mm rut), and the single pass equals the first of the three (1e-9:
    the same simulation from the same virgin bed, deterministic on one thread)."""
    out, _ = quick
    row = _row(out / "tables" / "identified.csv")
    rrc = [row[f"rrc_pass{i}_1"] for i in (1, 2, 3)]
    assert all(0.0 < r < 0.5 for r in rrc + [row["RRC_soil_1"]]), (rrc, row["RRC_soil_1"])
    assert row["RRC_soil_1"] == pytest.approx(rrc[0], rel=1e-9)


def _entry(out, kind):
    ident = json.loads((out / "identification.json").read_text())
    e = next(e for e in ident if e["kind"] == kind)
    return e, read_record(out / e["record"])


def test_quick_lateral_on_soil_holds_the_load_and_gives_a_positive_stiffness(quick):
    """The lateral step release on the soil (after the same procedure on rigid ground): the
    rim is driven sideways until the soil's lateral reaction reaches the rig's 1.5 kN and
    held, with the vertical load control keeping the soil's vertical force at the 6 kN
    load (within 5 %); the held displacement is positive and the total lateral stiffness on
    soil k_l_tot_soil (reported) is positive, in the band of a 220/70B16 tire (20-600 kN/m;
    the study prints 420 kN/m; the quick tire measured 152 kN/m), and the rigid-ground k_l
    the record carries for Eq. 6-44 is positive. While the rim is held the soil under the
    sunk tread yields and the reaction relaxes below the 1.5 kN that was reached (measured
    1329 N at the end of the 30 ms hold, -11 %): asserted between 80 % and 105 %."""
    out, _ = quick
    row = _row(out / "tables" / "identified.csv")
    _, rec = _entry(out, "lateral_step_release_soil")
    run = rec.meta["run"]
    assert run["reached_force"] and run["y_hold_m"] > 0
    assert 0.80 * 1500.0 < run["force_hold_N"] < 1.05 * 1500.0
    assert run["soil_fz_hold_N"] == pytest.approx(6000.0, rel=0.05)
    assert 20e3 < row["k_l_tot_soil_N_per_m"] < 600e3
    assert rec.rig["k_l_N_per_m"] > 0


def test_quick_slip_sweep_traction_grows_with_slip(quick):
    """The slip sweep on the soil (slip falling from 50 % to 0): the soil's longitudinal force
    on the tire grows with slip (the mean over the highest slip bin exceeds that over the
    lowest: a driven wheel in soil pulls more the more it spins, Wong 2008, Sec. 2.7), the
    slip stiffness at zero k_k (reported) is positive, and the peak traction stays below the
    vertical load (a traction coefficient below 1 on soil)."""
    out, _ = quick
    row = _row(out / "tables" / "identified.csv")
    _, rec = _entry(out, "slip_sweep")
    curve = rec.meta["run"]["curve"]
    lo = min(curve, key=lambda c: c["slip_1"])
    hi = max(curve, key=lambda c: c["slip_1"])
    assert hi["slip_1"] > 0.4 and lo["slip_1"] < 0.05
    assert hi["fx_N"] > lo["fx_N"]
    assert row["k_k_soil_N_per_unit_slip"] > 0
    assert 0 < rec.meta["run"]["peak_traction_coefficient_1"] < 1.0


def test_quick_cornering_force_grows_with_slip_angle(quick):
    """The cornering sweep on the soil (0, 2, 4, 8 deg at 10 km/h, a fresh bed per angle):
    a tire drifting to +y is pushed back (F_y < 0 for every alpha > 0) and the lateral force
    grows in magnitude with the slip angle (strictly, from 0 to 8 deg), the vertical load is
    held at each angle (soil F_z within 10 % of 6 kN), the cornering and aligning stiffnesses
    at zero (reported) are positive, and each relaxation length (travel to 63 % of the steady
    F_y) is positive and shorter than the travel."""
    out, _ = quick
    row = _row(out / "tables" / "identified.csv")
    _, rec = _entry(out, "cornering_sweep")
    order = np.argsort(rec.columns["alpha"])
    a, fy = rec.columns["alpha"][order], rec.columns["fy"][order]
    assert np.all(fy[a > 0] < 0)
    assert np.all(np.diff(-fy) > 0)
    assert np.allclose(rec.columns["fz"], 6000.0, rtol=0.10)
    assert row["k_f_soil_N_per_rad"] > 0 and row["k_M_soil_N_m_per_rad"] > 0
    run = rec.meta["run"]
    sig = [x for x in run["relaxation_length_m"] if x is not None]
    assert len(sig) == int((a > 0).sum())
    assert all(0 < x < run["distance_m"] for x in sig)


def test_quick_lateral_release_on_rigid_ground_fills_k_l_and_c_l(quick):
    """The lateral step release on rigid ground (1.5 kN at the spindle, Sec. 6.3): the
    out-of-plane table holds k_l (positive, below the 600 kN/m of a stiff 220/70B16 tire; the
    study's Table 6-12 has 288 kN/m here) and its free decay, lightly damped (0 < zeta_l <
    0.3), with c_l = zeta_l c_c and c_c = 2 k_l / omega_n (the consistent variant)."""
    out, _ = quick
    op = _row(out / "tables" / "out_of_plane.csv")
    k_l, zeta, omega = op["k_l_N_per_m"], op["zeta_l_1"], op["omega_n_l_rad_per_s"]
    assert 10e3 < k_l < 600e3
    assert 0.0 < zeta < 0.3
    assert op["c_l_N_s_per_m"] == pytest.approx(zeta * 2 * k_l / omega, rel=1e-9)

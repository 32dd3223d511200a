"""Virtual tests on rigid surfaces with the coarse HLFS tire (long runs: marked slow)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend.rigs import VerticalStiffnessRig
from fe_backend.tire.model import hlfs_tire


@pytest.mark.slow
def test_vertical_stiffness_rig_closes_energy_and_gives_a_record_identify_reads():
    """Inflate the coarse HLFS tire to 193 kPa and press it on rigid ground to 6 kN.

    Physics checked: (i) the energy balance (pressure work + rim reaction work = kinetic +
    stored + sidewall damping + contact) closes within 2 % in both phases; (ii) quasi-static
    equilibrium: over the hold, the mean vertical force the tire exerts on the rim equals the
    ground force within 3 %; (iii) the ground force grows with deflection while pressing,
    with no drop between samples above 8 % of the load (the coarse lugs' nodes entering
    contact one by one give drops of up to about 5 %); (iv) the record goes through ``identify`` (kind
    ``vertical_stiffness``, ``at_load_N="condition"``): its k_tot is the Eq. 6-1 secant at
    6 kN, inside the band a 220/70B16 tire can have (150-600 N/mm; measured 250 N/mm), and
    below the rig's 20-100 % slope (a progressive curve)."""
    from dataclasses import replace

    from fe_backend.tire import calibrate as cal

    # the calibration's settings (4 us mass scaling, 40 ms hold): with the rig's own short
    # hold the converged coarse tire still rang (rim 6309 N against ground 6036 N, 24 Dec 2026)
    st = cal.RigSettings()
    target = replace(cal.measured_targets()["k_tot"], pressure_Pa=193e3)
    out = cal.vertical_rig(target, st).run(st.tire())
    run, rec, h = out["run"], out["record"], out["history"]
    assert run["reached_load"]
    assert run["energy_balance_error_inflation_1"] < 0.02
    assert run["energy_balance_error_loading_1"] < 0.02
    hold = h["t_s"] >= h["t_s"][-1] - 0.015
    assert h["rim_force_N"][hold].mean() == pytest.approx(h["ground_force_N"][hold].mean(),
                                                          rel=0.03)
    # pressing phase: from 200 N to the first sample at the load (the rim stops there)
    first_at_load = int(np.argmax(rec.columns["force"] >= 6000.0))
    press = (rec.columns["force"] > 200.0) & (np.arange(len(h["t_s"])) <= first_at_load)
    drops = np.diff(rec.columns["force"][press])
    assert np.all(drops > -0.08 * 6000.0)
    from identify.procedures import from_record
    from identify.slopes import secant_at_load

    # identify's k_tot at the record's condition load is the study's Eq. 6-1 (load over the
    # deflection at it), the same secant the calibration and validation use
    k = from_record(rec, at_load_N="condition").value["k_tot"]
    k_sec, _ = secant_at_load(rec.columns["deflection"], rec.columns["force"], 6000.0)
    assert k == pytest.approx(k_sec, rel=1e-9)
    assert 150e3 < k < 600e3
    # the curve is progressive (the selective lugs come into contact one by one): the secant
    # through the origin lies below the rig's 20-100 % slope (measured 14 Dec 2026: identify's
    # automatic window 278.5 N/mm, the rig's slope 357.8 N/mm; this test compared the two
    # within 10 % until the lugs were integrated selectively and the curve became progressive)
    assert k < out["k_tot_N_per_m"]


def tiny_tire():
    """A 24 x 8 tire without lugs (a few hundred elements): the rig machinery in seconds."""
    from fe_backend.tire.mesh import MeshResolution, TireGeometry

    return hlfs_tire(MeshResolution(n_theta=24, n_section=8),
                     geometry=TireGeometry.hlfs(lug_count=0))


def test_vertical_rig_on_a_tiny_tire_closes_energy_and_reaches_the_load():
    """Rig machinery on a tiny mesh: inflation then pressing close the energy balance within
    2 %, the ground force reaches the requested load, the deflection at that load is
    positive and below the section height, and identify reads the record."""
    rig = VerticalStiffnessRig(pressure_Pa=193e3, load_N=1500.0, inflation_s=0.008,
                               settle_s=0.004, hold_s=0.005, press_speed_m_per_s=0.4, threads=1)
    out = rig.run(tiny_tire())
    run = out["run"]
    assert run["reached_load"]
    assert max(run["energy_balance_error_inflation_1"],
               run["energy_balance_error_loading_1"]) < 0.02
    assert 0.0 < run["max_deflection_m"] < 0.2
    from identify.procedures import from_record

    assert from_record(out["record"]).value["k_tot"] > 0


@pytest.mark.parametrize("mode,symbol", [
    ("rotational", "k_btheta"),
    pytest.param("camber", "k_bgamma", marks=pytest.mark.slow)])
def test_belt_step_release_on_a_tiny_tire_closes_energy_and_identifies(mode, symbol):
    """Rim held, belt loaded by a pure moment (about y, or about x by opposite lateral forces
    at top and bottom), held and released: the energy balance closes within 2 %, the belt
    turns the way the moment turns it (positive steady response for a positive moment), and
    identify finds a positive stiffness within 30 % of the rig's static moment/angle ratio
    (identify uses the released oscillation, the rig the held state)."""
    from identify.procedures import from_record

    from fe_backend.rigs import BeltStepReleaseRig

    rig = BeltStepReleaseRig(mode=mode, inflation_s=0.006, settle_s=0.003, ramp_s=0.006,
                             hold_s=0.02, release_s=0.04 if mode == "rotational" else 0.08,
                             threads=1)
    out = rig.run(tiny_tire())
    assert out["run"]["energy_balance_error_1"] < 0.02
    assert out["run"]["steady_response"] > 0 and out["stiffness"] > 0
    k = from_record(out["record"]).value[symbol]
    assert k == pytest.approx(out["stiffness"], rel=0.3)


@pytest.mark.slow
def test_drum_cleat_rig_on_a_tiny_tire_runs_with_closed_energy_and_uniform_record():
    """Drum-cleat machinery (press on the drum, free spin with matching initial spin, drum at
    speed, cleat strike): the energy balance (spin energy given at the start counted as
    initial kinetic energy) closes within 2 %, the load is reached, and the record is sampled
    uniformly (identify's FFT requirement) and has the drum speed in its rig settings."""
    from fe_backend.rigs.drum import DrumCleatRig

    out = DrumCleatRig(load_N=3000.0, inflation_s=0.008, settle_s=0.004, roll_s=0.04,
                       cleat_lead_s=0.01, threads=1).run(tiny_tire())
    assert out["run"]["reached_load"]
    assert out["run"]["energy_balance_error_1"] < 0.02
    t = out["record"].columns["t"]
    assert np.allclose(np.diff(t), np.diff(t).mean(), rtol=1e-9)
    assert out["record"].rig["drum_speed_rad_per_s"] == pytest.approx(5.55)


@pytest.mark.slow
def test_lateral_rig_on_a_tiny_tire_runs_with_closed_energy():
    """Lateral step-release machinery (press, load control, lateral load, release): the energy
    balance closes within 2 %, the load is reached, the wheel moves the way it is pushed
    (k_l > 0) and the record carries the oscillating mass for identify."""
    from fe_backend.rigs import LateralStiffnessRig

    out = LateralStiffnessRig(load_N=2000.0, lateral_force_N=500.0, ramp_s=0.02, hold_s=0.05,
                              release_s=0.03, threads=1).run(tiny_tire())
    assert out["run"]["reached_load"]
    assert out["run"]["energy_balance_error_1"] < 0.02
    assert out["k_l_N_per_m"] > 0
    assert out["record"].rig["mass_kg"] > 30.0  # rim 30 kg + bead nodes


@pytest.mark.parametrize("axis", ["x", "y"])
def test_tangential_rigs_on_a_tiny_tire_hold_release_and_close_energy(axis):
    """Longitudinal rig (and the lateral rig under displacement control) on a tiny tire: the
    rim is driven along the axis until the ground's reaction reaches the force, held, then
    freed with no load. Physics checked: (i) the energy balance closes within 2 % over all
    stages; (ii) the held force is the requested one within 35 % (the stop test averages the
    contact chatter over 2 ms; the 24 x 8 tire touches the ground with one or two nodes and
    its belt rings, so the held force relaxes by up to a third: the stiffness uses the held
    value); (iii) the reported
    stiffness is the steady hold force over the held displacement and is positive; (iv) the
    tire is elastic: freed, the wheel springs back, passing below half the held displacement
    within a quarter period of the wheel-on-tire mode ``sqrt(k / m)`` (plus 50 %); (v) the
    record carries the oscillating mass and the rim-to-ground displacement column."""
    from fe_backend.rigs import LateralStiffnessRig, LongitudinalStiffnessRig

    kw = dict(load_N=1500.0, inflation_s=0.008, settle_s=0.004, hold_s=0.01, release_s=0.06,
              threads=1)
    if axis == "x":
        rig = LongitudinalStiffnessRig(longitudinal_force_N=400.0, **kw)
        sym, col = "k_cx", "x"
    else:
        rig = LateralStiffnessRig(lateral_force_N=400.0, control="displacement", **kw)
        sym, col = "k_l", "y"
    out = rig.run(tiny_tire())
    run, h = out["run"], out["history"]
    assert run["reached_load"] and run["reached_force"]
    assert run["energy_balance_error_1"] < 0.02
    assert run["force_hold_N"] == pytest.approx(400.0, rel=0.35)
    k = out[f"{sym}_N_per_m"]
    assert k == pytest.approx(run["force_hold_N"] / run["displacement_hold_m"], rel=1e-12)
    assert k > 0
    rec = out["record"]
    assert col in rec.columns and rec.rig["mass_kg"] > 30.0
    t_rel = run["t_stop_s"] + rig.hold_s
    quarter = 0.25 * 2 * np.pi * np.sqrt(rec.rig["mass_kg"] / k)
    after = (h["t_s"] > t_rel) & (h["t_s"] <= t_rel + 1.5 * quarter)
    assert h["displacement_m"][after].min() < 0.5 * run["displacement_hold_m"]
    assert np.all(h["force_N"][h["t_s"] > t_rel + 2 * rig.output_interval_s] == 0.0)

"""Lateral stiffness of the coarse HLFS tire on rigid ground: where the compliance sits and how
it depends on the inflation pressure (issue #4, the lateral deficit)."""

from __future__ import annotations

import pytest

from fe_backend.rigs.lateral import lateral_compliance_split


@pytest.mark.slow
def test_sidewall_share_of_the_lateral_stiffness_rises_with_pressure_the_tread_share_does_not():
    """Displacement-controlled lateral test (5895 N, 400 N, rim rotations held; the
    calibration's rig settings, printed cards with the crown at 35 deg) on the coarse tire at
    103 and 275 kPa, the rim's lateral displacement split into
    sidewall (rim relative to the carcass under the contact), tread (carcass relative to the
    contact surface) and contact (slip) shares.

    Physics: the sidewall carcass is a membrane; its lateral stiffness is the pressure's
    geometric stiffness (``p pi a^2 / L`` for the tube of ``test_fe_lateral_membrane``), so
    its share must rise markedly with pressure (more than 1.3 times from 103 to 275 kPa;
    measured 167 -> 290 N/mm, 1.74), while the tread share is rubber in shear and bending and
    must not depend much on pressure (within 30 %; measured 300 and 281 N/mm). The total k_l
    rises with pressure (measured 105 -> 143 N/mm). At 400 N on 5.9 kN the contact does not
    slide as a whole (friction 0.8: fewer than 15 % of the contact nodes, those at the patch
    edge with little normal force, at the Coulomb limit) and the energy balance closes within
    2 %. (The figures quoted were measured in session 3 on the old grid.)"""
    from dataclasses import replace

    from fe_backend.tire import calibrate as cal

    # the calibration's rig (4 us, relaxed 40 ms hold, selective lugs): at 10 us with a 15 ms
    # hold the outline-lug tire rang and 19 % of its contact nodes sat at the Coulomb limit
    st = cal.RigSettings()
    out = {}
    for p in (103e3, 275e3):
        target = replace(cal.measured_targets()["k_l"], pressure_Pa=p)
        rig = cal.tangential_rig("k_l", target, st)
        out[p] = split = lateral_compliance_split(rig, st.tire(cal.DEFAULT_FIXED))
        assert split["energy_balance_error_1"] < 0.02
        # contact-edge nodes with little normal force reach the Coulomb limit (see below)
        assert split["sliding_fraction_1"] < 0.15
        assert split["rim_m"] > split["carcass_m"] > split["surface_m"] > -1e-4
    lo, hi = out[103e3], out[275e3]
    assert hi["k_sidewall_N_per_m"] > 1.3 * lo["k_sidewall_N_per_m"]
    assert hi["k_tread_N_per_m"] == pytest.approx(lo["k_tread_N_per_m"], rel=0.3)
    assert hi["k_l_N_per_m"] > 1.15 * lo["k_l_N_per_m"]


@pytest.mark.slow
def test_calibrated_coarse_tire_meets_the_three_measured_stiffnesses_within_10_percent():
    """Issue #4 acceptance: the HLFS tire with the shipped calibrated material set
    (``fe_backend/tire/data/hlfs_calibrated.json``, written by ``rigidring fe calibrate
    --write``) on the mesh it was fitted on (the calibration mesh, 84 x 26 with three layers
    through rubber and lugs, recorded in the set), run by the measured-condition rigs of the
    calibration and the validation runner (one :class:`~fe_backend.tire.calibrate.
    RigSettings`: selectively integrated lugs, 4 us mass scaling, relaxed tangential holds),
    gives k_tot (103 kPa ramp, Eq. 6-1: 6 kN over the deflection at it), k_l
    (193 kPa, 5895 N, 400 N, displacement control) and k_cx (193 kPa, 5898 N, 1500 N) each
    within 10 % of the measured 250, 305 and 302 N/mm (hlfs_tire_validation_measured.csv),
    all at once; every rig reaches its load and the energy balance closes within 2 %. The shipped set's own record of what it achieved must agree with this run (within
    2 %: the same settings, so the same numbers up to solver round-off)."""
    from fe_backend.tire import calibrate as cal
    from fe_backend.tire.model import CALIBRATED_PATH, calibrated_set

    if CALIBRATED_PATH.is_file():
        doc = calibrated_set()
        fitted = cal.RigSettings(mesh=doc["settings"]["mesh"])
        res = cal.evaluate({}, fitted, material_set="calibrated")
        for s in ("k_tot", "k_l", "k_cx"):
            assert res[f"{s}_N_per_m"] == pytest.approx(doc["achieved_N_per_m"][s],
                                                        rel=0.02), s
    else:  # no set shipped: the calibration's start (printed cards, crown 35 deg)
        res = cal.evaluate(cal.DEFAULT_FIXED, cal.RigSettings())
    assert res["reached"] and res["energy_balance_error_1"] < 0.02
    targets = cal.measured_targets()
    for s in ("k_tot", "k_l", "k_cx"):
        assert res[f"{s}_N_per_m"] == pytest.approx(targets[s].value_N_per_m, rel=0.10), s


@pytest.mark.slow
def test_a_stiff_under_tread_raises_both_lateral_shares():
    """Displacement-controlled lateral test at the measured condition (193 kPa, 5895 N,
    400 N; the calibration's :class:`~fe_backend.tire.calibrate.RigSettings`: coarse, selective
    lugs, 4 us mass scaling, relaxed hold, crown 35 deg) on the shipped tire and on the same tire with the
    under-tread card (printed shear modulus 0.47 MPa) as stiff as the tread card (x13.2).

    Physics: the lugs stand on the 15 mm under tread; on the soft card they rock on it, so
    a base as stiff as the lugs must raise the tread share (carcass under the contact
    relative to the contact surface) markedly (asserted > 1.3x; measured on the old uniform
    grid 357 -> 666 N/mm, on the outline-lug coarse mesh 284 -> 423 N/mm, x1.49, 24 Dec 2026).
    The sidewall share (rim relative to the carcass under the contact) is the flank's: the
    stiff base leaves it within 15 % (measured with the relaxed hold at 4 us: 301 -> 286
    N/mm; the "x1.6" of session 5, 303 -> 495, was the ringing hold of 10 us mass scaling).
    The contact stays more than 10 times stiffer than the tire; the energy balance closes
    within 2 %."""
    from fe_backend.tire import calibrate as cal

    st = cal.RigSettings()
    rig = cal.tangential_rig("k_l", cal.measured_targets()["k_l"], st)
    soft = lateral_compliance_split(rig, st.tire(cal.DEFAULT_FIXED))
    stiff = lateral_compliance_split(rig, st.tire(dict(cal.DEFAULT_FIXED,
                                                       under_tread_modulus_scale=13.2)))
    for split in (soft, stiff):
        assert split["energy_balance_error_1"] < 0.02
        # a few contact-edge nodes with little normal force reach the Coulomb limit (9.5 %
        # of the nodes with the relaxed hold); the contact itself stays far stiffer than the
        # tire, so it is not part of the comparison
        assert split["sliding_fraction_1"] < 0.15
        assert split["k_contact_N_per_m"] > 10 * split["k_l_N_per_m"]
    assert stiff["k_tread_N_per_m"] > 1.3 * soft["k_tread_N_per_m"]
    assert stiff["k_sidewall_N_per_m"] == pytest.approx(soft["k_sidewall_N_per_m"], rel=0.15)

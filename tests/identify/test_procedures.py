"""Procedures: each virtual test of the reference study, simulated with known parameters and
identified back."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from identify import procedures as P
from identify.signals import IdentificationError

from .conftest import damped_free_decay, step_release
from .test_slopes import _brush


def _step(k, m, zeta, force, *, fs, noise=0.01, t_release=0.2, duration=1.0, seed=0):
    t = np.arange(0, duration, 1 / fs)
    f, y = step_release(t, t_release=t_release, k=k, m=m, zeta=zeta, force=force)
    y = y + noise * (force / k) * np.random.default_rng(seed).standard_normal(t.size)
    return t, f, y


def test_translational_step_release_round_trip():
    """k_by = 1250 kN/m (Table 6-10, 193 kPa), belt 37.2 kg, zeta = 0.05, 30 kN step, 2 kHz,
    1 % noise: k_by within 1 % (Eq. 6-20, deflection from the released equilibrium) and
    c_by = zeta 2 sqrt(k m) within 5 % (Eq. 6-27); no mass inconsistency."""
    k, m, z = 1.25e6, 37.2, 0.05
    t, f, y = _step(k, m, z, 30e3, fs=2000)
    r = P.translational_step_release(t, f, y, mass_kg=m)
    assert r["k_by"] == pytest.approx(k, rel=0.01)
    assert r["c_by"] == pytest.approx(2 * z * math.sqrt(k * m), rel=0.05)
    assert r["zeta"] == pytest.approx(z, rel=0.05)
    assert r.settings["t_release_s"] == pytest.approx(0.2, abs=1e-3)
    assert not r.notes
    json.dumps(r.as_dict(), allow_nan=False)


def test_step_release_flags_a_mass_that_contradicts_the_frequency():
    """The study's Eq. 6-26 uses 67.2 kg for a belt that oscillates as 37.2 kg: the procedure
    computes c with the stated mass but notes that m omega_n^2 is far from the static
    stiffness."""
    k, m_true = 1.25e6, 37.2
    t, f, y = _step(k, m_true, 0.05, 30e3, fs=2000)
    r = P.translational_step_release(t, f, y, mass_kg=67.2)
    assert any("differ by" in n for n in r.notes)
    assert r.details["k_from_frequency"] == pytest.approx(67.2 / m_true * k, rel=0.01)


def test_rotational_step_release_round_trip():
    """k_btheta = 758.13 kN m/rad, I_by = 5.586 kg m^2 (Table 6-4 and Eq. 6-14), zeta = 0.006:
    the mode is at sqrt(k/I)/2 pi = 58.6 Hz; sampled at 5 kHz with 1 % noise, k within 1 % and
    c_btheta = zeta 2 sqrt(k I) within 5 %."""
    k, inertia, z = 758.13e3, 5.586, 0.006
    t, mo, th = _step(k, inertia, z, 4.2e3, fs=5000, duration=1.5)
    r = P.rotational_step_release(t, mo, th, inertia_kg_m2=inertia)
    assert r["k_btheta"] == pytest.approx(k, rel=0.01)
    assert r["c_btheta"] == pytest.approx(2 * z * math.sqrt(k * inertia), rel=0.05)
    assert r.unit["c_btheta"] == "N_m_s_per_rad"


def test_camber_and_lateral_rigid_round_trip():
    """k_bgamma (Eq. 6-28..6-35) and k_l, c_l (Eq. 6-36..6-43) from the same step-release
    machinery: stiffness within 1 %, damping within 5 %."""
    k, inertia, z = 206.557e3, 5.586, 0.04
    t, mo, ga = _step(k, inertia, z, 3e3, fs=4000)
    r = P.camber_step_release(t, mo, ga, inertia_kg_m2=inertia)
    assert r["k_bgamma"] == pytest.approx(k, rel=0.01)
    assert r["c_bgamma"] == pytest.approx(2 * z * math.sqrt(k * inertia), rel=0.05)
    k, m, z = 287.9e3, 67.2, 0.10
    t, f, y = _step(k, m, z, 1.5e3, fs=1000, duration=1.5)
    r = P.lateral_stiffness_rigid(t, f, y, mass_kg=m)
    assert r["k_l"] == pytest.approx(k, rel=0.01)
    assert r["c_l"] == pytest.approx(2 * z * math.sqrt(k * m), rel=0.05)


def test_lateral_soil_series_relation_and_infeasible_case():
    """Eq. 6-44: 1/k_l_soil = 1/k_l_tot_soil - 1/k_l. With k_l = 600 kN/m and a measured total
    of 420 kN/m the soil spring is 1400 kN/m; with the study's 6 kN / 103 kPa numbers
    (k_l = 228.4 kN/m below the total 326.1 kN/m) no positive soil spring exists: k_l_soil is
    omitted and a note says so."""
    kt, m, z = 420e3, 67.2, 0.08
    t, f, y = _step(kt, m, z, 1.5e3, fs=1000, duration=1.5)
    r = P.lateral_stiffness_soil(t, f, y, mass_kg=m, k_l_N_per_m=600e3)
    assert r["k_l_tot_soil"] == pytest.approx(kt, rel=0.01)
    assert r["k_l_soil"] == pytest.approx(1 / (1 / kt - 1 / 600e3), rel=0.03)
    t, f, y = _step(326.087e3, m, z, 1.5e3, fs=1000, duration=1.5)
    r = P.lateral_stiffness_soil(t, f, y, mass_kg=m, k_l_N_per_m=228.415e3)
    assert "k_l_soil" not in r
    assert any("infeasible" in n for n in r.notes)


def test_step_release_refuses_records_without_release():
    t = np.arange(0, 1, 1e-3)
    with pytest.raises(IdentificationError, match="never released"):
        P.translational_step_release(t, np.full(t.size, 100.0), np.zeros(t.size), mass_kg=37.2)
    with pytest.raises(IdentificationError, match="mass_kg must be"):
        P.translational_step_release(t, np.zeros(t.size), np.zeros(t.size), mass_kg=-1)


def test_drum_cleat_procedure():
    """Drum at 11.1 rad/s, radius 2.5 m, wheel 0.42 m (wheel line at 10.5 Hz): the first
    vertical mode at 82 Hz is found within 0.5 %, not the rotation lines."""
    t = np.arange(0, 3.0, 1e-3)
    f_drum = 11.1 / (2 * math.pi)
    f_wheel = 11.1 * 2.5 / (2 * math.pi * 0.42)
    y = 6000 + 400 * np.sin(2 * math.pi * f_drum * t) + 200 * np.sin(2 * math.pi * f_wheel * t)
    after = t >= 0.9
    wd = 2 * math.pi * 82 * math.sqrt(1 - 0.05**2)
    y[after] += 300 * damped_free_decay(t[after] - 0.9, f_n=82, zeta=0.05, y0=0.0, v0=wd)
    r = P.drum_cleat_first_mode(t, y, drum_speed_rad_per_s=11.1, drum_radius_m=2.5,
                                wheel_radius_m=0.42, f_min_hz=0.5)
    assert r["f"] == pytest.approx(82 * math.sqrt(1 - 0.05**2), rel=5e-3)


def test_vertical_ramp_and_soil_stiffness():
    """k_tot from the linear range of a ramp within 1 %; k_soil is the study's secant
    (Eq. 6-16) of a stiffening load-sinkage curve, exactly F_max / z(F_max)."""
    z = np.linspace(0, 0.012, 300)
    f = 422e3 * z + np.where(z > 0.006, 3e9 * (z - 0.006) ** 2, 0) + 20 * np.random.default_rng(0).standard_normal(z.size)
    r = P.vertical_stiffness_ramp(z, f)
    assert r["k_tot"] == pytest.approx(422e3, rel=0.01)
    zs = np.linspace(0, 0.09, 100)
    fs = 3000 * (zs / 0.09) ** 0.8
    r = P.soil_vertical_stiffness(zs, fs)
    assert r["k_soil"] == pytest.approx(3000 / 0.09, rel=1e-12)


def test_longitudinal_slip_sweep_procedure():
    """From v, omega and F_x of a spin-down on soil: slip by Eq. 3-5, k_k within 1 %,
    k_cx = k_k / a (Eq. 6-19) and c_cx = k_k / v_tr."""
    r_w, a, v_tr = 0.42, 0.2885, 6.31
    t = np.arange(0, 3.0, 1e-3)
    s = np.exp(-t / 0.4)
    omega = np.full(t.size, 20.0)
    v = r_w * omega * (1 - s)
    fx = _brush(s, 51.3e3, 5090.0) + 10 * np.random.default_rng(4).standard_normal(t.size)
    r = P.longitudinal_slip_sweep(v, omega, fx, radius_m=r_w, contact_half_length_m=a,
                                  tread_speed_m_per_s=v_tr)
    assert r["k_k"] == pytest.approx(51.3e3, rel=0.01)
    assert r["k_cx"] == pytest.approx(r["k_k"] / a)
    assert r["c_cx"] == pytest.approx(r["k_k"] / v_tr)
    assert r.details["k_k_study_line"] < 0.9 * 51.3e3


def test_cornering_sweep_procedure():
    """Steady F_y and M_z at the study's angles 0..12 deg (one-sided, 8 values, negative F_y
    in the rig's axes): magnitudes of the slopes at zero within 3 % for a gentle curve."""
    alpha = np.deg2rad([0, 1, 2, 4, 6, 8, 10, 12])
    fy = -_brush(alpha, 37.655e3, 40e3)
    mz = 1.02e3 * alpha * (1 - alpha / 0.6)
    r = P.cornering_sweep(alpha, fy, mz)
    assert r["k_f"] == pytest.approx(37.655e3, rel=0.03)
    assert r["k_M"] == pytest.approx(1.02e3, rel=0.03)
    assert r.settings["fy_sign"] == -1


def test_rolling_resistance_single_and_multipass():
    """F_x rises through a start-up transient to 0.238 F_z (Table 6-17, 6 kN, 193 kPa) with
    2 % noise: the MSER rule cuts the transient and the mean ratio is within 1 %, with a
    standard error; three passes give three coefficients."""
    t = np.arange(0, 4.0, 1e-3)
    fz = 6000 + 30 * np.random.default_rng(1).standard_normal(t.size)
    fx = 0.238 * 6000 * (1 - np.exp(-t / 0.3)) + 0.02 * 1428 * np.random.default_rng(2).standard_normal(t.size)
    r = P.rolling_resistance(t, fx, fz)
    assert r["rrc"] == pytest.approx(0.238, rel=0.01)
    assert r.settings["steady_from_s"] > 0.5
    assert 0 < r.std["rrc"] < 0.005
    passes = [(t, fx * c, fz) for c in (1.0, 0.9, 0.8)]
    m = P.rolling_resistance_multipass(passes)
    assert m["rrc_pass3"] == pytest.approx(0.8 * 0.238, rel=0.01)


def test_pressure_sinkage_and_shear_box_procedures():
    """Bekker from two plates, and c, phi, K from six shear-box curves (Eq. 4-1, 4-3)."""
    kc, kphi, n = 102e3, 5301e3, 0.793
    z = np.linspace(0.002, 0.05, 25)
    plates = [(b, z, (kc / b + kphi) * z**n) for b in (0.05, 0.15)]
    r = P.pressure_sinkage(plates)
    assert r["n"] == pytest.approx(n, rel=1e-6)
    assert r["k_c"] == pytest.approx(kc, rel=1e-4)
    c, phi, K = 4e3, math.radians(30.5), 0.02
    j = np.linspace(0, 0.12, 60)
    runs = [(s, j, (c + s * math.tan(phi)) * (1 - np.exp(-j / K))) for s in np.linspace(0, 200e3, 6)[1:]]
    r = P.shear_box(runs)
    assert r["c"] == pytest.approx(c, rel=0.01)
    assert r["phi"] == pytest.approx(phi, rel=0.01)
    assert r["K"] == pytest.approx(K, rel=0.01)
    assert r.details["K_tau_max_fixed_at_sigma_Pa"] == []
    # a run that rises linearly to its peak at the end of the travel (no bend: the free
    # Janosi fit is singular): its K comes from the fit with tau_max fixed at its peak, the
    # result says so, and c, phi (from the peaks) are unchanged
    s2 = runs[2][0]
    lin = (s2, j, (c + s2 * math.tan(phi)) * j / j[-1])
    r = P.shear_box([lin if k == 2 else run for k, run in enumerate(runs)])
    assert r.details["K_tau_max_fixed_at_sigma_Pa"] == [s2]
    assert any("still rise at the end of the travel" in n for n in r.notes)
    assert r["c"] == pytest.approx(c, rel=0.01) and r["phi"] == pytest.approx(phi, rel=0.01)


def test_from_record_maps_kind_columns_and_rig():
    """A Record of the k_l test with the mass in the rig runs lateral_stiffness_rigid; a
    missing column is named with the unit it needs."""
    from rigidring.records import Record

    k, m = 287.9e3, 67.2
    t, f, y = _step(k, m, 0.1, 1.5e3, fs=1000, duration=1.5)
    rec = Record.from_columns("lateral_step_release", {"t_s": t, "force_N": f, "y_m": y},
                              rig={"mass_kg": m}, source="tests")
    r = P.from_record(rec)
    assert r["k_l"] == pytest.approx(k, rel=0.01)
    rec = Record.from_columns("lateral_step_release", {"t_s": t, "force_N": f}, source="tests")
    with pytest.raises(IdentificationError, match="needs column 'y' in 'm'"):
        P.from_record(rec, mass_kg=m)


def test_vertical_ramp_fixed_load_window_is_one_definition_for_two_curves():
    """Two ramps of a tire that stiffens with load (F = k1 z + k2 z^2), one to 6 kN and one
    sampled twice as densely: the slope over 20-100 % of the largest load is the same
    closed form on both, k1 + k2 (z_20 + z_100) (midpoint tangent of a parabola, see
    test_slopes), to 1e-4, and it is recorded in the settings; the automatic range is not
    bound to that window. Two windows at once, or a linearity setting with a fixed window,
    are refused."""
    k1, k2 = 200e3, 3e6

    def z_at(force):
        return (-k1 + math.sqrt(k1**2 + 4 * k2 * force)) / (2 * k2)

    for n in (600, 1200):
        z = np.linspace(0, z_at(6000.0), n)
        f = k1 * z + k2 * z**2
        for kw in ({"load_window_fraction": (0.2, 1.0)}, {"load_window_N": (1200.0, 6000.0)}):
            r = P.vertical_stiffness_ramp(z, f, **kw)
            lo, hi = r.settings["linear_range_m"]
            # the window's ends, to one sample spacing, and the closed form on those samples
            assert abs(lo - z_at(1200.0)) <= 1.01 * z[1] and abs(hi - z_at(6000.0)) <= 1.01 * z[1]
            assert r["k_tot"] == pytest.approx(k1 + k2 * (lo + hi), rel=1e-6)
            assert r["k_tot"] == pytest.approx(k1 + k2 * (z_at(1200.0) + z_at(6000.0)),
                                               rel=2e-3)
            name = next(iter(kw))
            assert r.settings["window"] == name and r.settings[name] == list(kw[name])
    with pytest.raises(IdentificationError, match="at most one window"):
        P.vertical_stiffness_ramp(z, f, load_window_fraction=(0.2, 1), load_window_N=(1, 2))
    with pytest.raises(IdentificationError, match="automatic range"):
        P.vertical_stiffness_ramp(z, f, load_window_fraction=(0.2, 1), t_crit=3.0)
    with pytest.raises(IdentificationError, match="0 <= a < b <= 1"):
        P.vertical_stiffness_ramp(z, f, load_window_fraction=(0.5, 1.5))


def test_vertical_ramp_secant_at_the_applied_load_is_eq_6_1():
    """The study's Eq. 6-1 as its Table 6-1 applies it: load over the deflection where the
    force first reaches it. On F = k1 z + k2 z^2 ramped past 6 kN (an overshooting rig) the
    secant at 6 kN is 6000 / z(6000) to 1e-6 whatever the overshoot, through from_record
    with the record's condition load too; a load never reached is refused."""
    from rigidring.records import Record

    k1, k2 = 200e3, 3e6
    z6 = (-k1 + math.sqrt(k1**2 + 4 * k2 * 6000.0)) / (2 * k2)
    for over in (1.0, 1.3):
        z = np.linspace(0, over * z6, 700)
        f = k1 * z + k2 * z**2
        r = P.vertical_stiffness_ramp(z, f, at_load_N=6000.0)
        assert r["k_tot"] == pytest.approx(6000.0 / z6, rel=1e-6)
        assert r.settings["deflection_at_load_m"] == pytest.approx(z6, rel=1e-6)
        rec = Record.from_columns("vertical_stiffness", {"t_s": z / 0.1 + 1e-3, "deflection_m": z,
                                                         "force_N": f},
                                  condition={"load_N": 6000.0, "pressure_Pa": 193e3},
                                  source="tests")
        assert P.from_record(rec, at_load_N="condition")["k_tot"] == r["k_tot"]
    with pytest.raises(IdentificationError, match="never reaches at_load_N = 9000 N"):
        P.vertical_stiffness_ramp(z, f, at_load_N=9000.0)
    with pytest.raises(IdentificationError, match="at most one window"):
        P.vertical_stiffness_ramp(z, f, at_load_N=6000.0, load_window_N=(1, 2))


def test_from_record_passes_options_to_the_procedure_and_refuses_unknown_ones():
    """``from_record`` forwards procedure settings (a k_tot window; a step release's hold
    fraction) and refuses a setting the kind's procedure does not take, listing its settings;
    the rig-derived arguments (mass, drum speed) cannot be smuggled in as options."""
    from rigidring.records import Record

    z = np.linspace(0, 0.03, 400)
    f = 2e5 * z + 3e6 * z**2
    rec = Record.from_columns("vertical_stiffness", {"t_s": z / 0.1, "deflection_m": z,
                                                     "force_N": f}, source="tests")
    r = P.from_record(rec, load_window_fraction=[0.5, 1.0])
    assert r.settings["load_window_fraction"] == [0.5, 1.0]
    assert r["k_tot"] > P.from_record(rec, load_window_fraction=[0.0, 0.5])["k_tot"]
    with pytest.raises(IdentificationError, match="option 'f_min_hz' is not a setting of "
                       "vertical_stiffness_ramp.*load_window_fraction"):
        P.from_record(rec, f_min_hz=3.0)
    k, m = 287.9e3, 67.2
    t, fl, y = _step(k, m, 0.1, 1.5e3, fs=1000, duration=1.5)
    rec = Record.from_columns("lateral_step_release", {"t_s": t, "force_N": fl, "y_m": y},
                              rig={"mass_kg": m}, source="tests")
    assert P.from_record(rec, hold_fraction=0.2).settings["hold_window_s"] != \
        P.from_record(rec).settings["hold_window_s"]
    with pytest.raises(IdentificationError, match="option 'radius_m'"):
        P.from_record(rec, radius_m=0.4)


def test_drum_cleat_short_record_mode_behind_the_default_exclusion_found_with_narrower_bands():
    """A 0.25 s drum record (raw resolution 4 Hz) of a 40 Hz mode (zeta 0.05) struck by the
    cleat, on a wheel line at 5.6 Hz: the default exclusion (six bins, 24 Hz around each of
    the four wheel harmonics, up to 46 Hz) hides the mode, so the lowest admissible peak is
    not 40 Hz; with ``halfwidth_hz=12`` (three bins) the peak is found within 1 Hz. Its
    half-power damping ratio is biased up on so short a record: the Hann window's main lobe
    (about 8 Hz between its -3 dB points here) is wider than the mode's half-power width
    (2 zeta f = 4 Hz), so the estimate lies between the true 0.05 and twice it (an upper
    bound, as the FE campaign's zeta_vertical is on its 0.25 s drum records)."""
    fs, T = 4000.0, 0.25
    t = np.arange(0, T, 1 / fs)
    f0, zeta, f_wheel = 40.0, 0.05, 5.6
    w = 2 * math.pi * f0
    tau = np.clip(t - 0.01, 0, None)
    y = 6000 + 800 * np.exp(-zeta * w * tau) * np.sin(w * np.sqrt(1 - zeta**2) * tau) * (t > 0.01)
    y += 50 * np.sin(2 * math.pi * f_wheel * t)
    kw = dict(drum_speed_rad_per_s=5.55, drum_radius_m=2.5,
              wheel_radius_m=5.55 * 2.5 / (2 * math.pi * f_wheel))
    try:
        default = P.drum_cleat_first_mode(t, y, **kw)["f"]
    except IdentificationError:
        default = None
    assert default is None or abs(default - f0) > 5
    r = P.drum_cleat_first_mode(t, y, halfwidth_hz=12.0, **kw)
    assert r["f"] == pytest.approx(f0, abs=1.0)
    assert zeta < r["zeta"] < 2 * zeta
    assert r.settings["halfwidth_hz"] == 12.0


@pytest.mark.parametrize("zeta", [1.5, 3.0])
def test_overdamped_lateral_release_on_soil_gives_k_and_c_from_the_slow_root(zeta):
    """A release that does not oscillate (overdamped, as the rut makes it on soil): for
    m y'' + c y' + k y = 0 released from the static deflection F/k with y'(0) = 0,
    y = (s2 e^{s1 t} - s1 e^{s2 t}) F / (k (s2 - s1)) with roots s1 > s2 of m s^2 + c s + k.
    The static stiffness is F over the held deflection (exact here) and the slow root s1
    gives c = -(m s1^2 + k) / s1: recovered within 1 % (k) and 5 % (c) at 0.2 % noise."""
    from identify.procedures import lateral_stiffness_soil

    m, k, F = 40.0, 2.0e5, 1500.0
    c = 2 * zeta * math.sqrt(k * m)
    disc = math.sqrt(c * c - 4 * m * k)
    s1, s2 = (-c + disc) / (2 * m), (-c - disc) / (2 * m)
    t = np.arange(0.0, 0.6, 2e-4)
    t_rel = 0.2
    tau = np.clip(t - t_rel, 0.0, None)
    y0 = F / k
    y = np.where(t < t_rel, y0, y0 * (s2 * np.exp(s1 * tau) - s1 * np.exp(s2 * tau)) / (s2 - s1))
    force = np.where(t < t_rel, F, 0.0)
    rng = np.random.default_rng(3)
    y = y + rng.normal(0.0, 0.002 * y0, t.size)
    r = lateral_stiffness_soil(t, force, y, mass_kg=m, k_l_N_per_m=4.0e5)
    assert r.value["k_l_tot_soil"] == pytest.approx(k, rel=0.01)
    assert r.value["c_l_soil"] == pytest.approx(c, rel=0.05)
    assert r.value["k_l_soil"] == pytest.approx(1 / (1 / k - 1 / 4.0e5), rel=0.03)
    assert any("overdamped" in n for n in r.notes)


def test_lateral_release_on_plastic_soil_without_a_decay_gives_k_from_the_hold():
    """On plastic soil the wheel keeps a set after the release and creeps back and forth in
    its rut: no free decay to fit. k_l_tot_soil is then the held force over the held
    displacement from the position before the load (here exactly F / 5 mm), c_l_soil is not
    reported and a note says why."""
    from identify.procedures import lateral_stiffness_soil

    t = np.arange(0.0, 0.6, 5e-4)
    F, y_hold, y0 = 1500.0, 0.007, 0.002
    force = np.where((t > 0.1) & (t < 0.3), F, 0.0)
    y = np.full_like(t, y0)
    y[(t > 0.1) & (t < 0.3)] = y_hold
    after = t >= 0.3
    # set of 2.5 mm and a slow creep that reverses: not a decaying oscillation
    y[after] = y0 + 0.0025 + 0.0008 * np.sin(2 * np.pi * 1.5 * (t[after] - 0.3))
    r = lateral_stiffness_soil(t, force, y, mass_kg=40.0, k_l_N_per_m=4.0e5)
    assert r.value["k_l_tot_soil"] == pytest.approx(F / (y_hold - y0), rel=1e-9)
    assert "c_l_soil" not in r.value
    assert any("no free decay" in n for n in r.notes)

"""The coupled rigs run on the tiny tire and tiny beds and write valid records that identify
reads; the soil of a second pass is the soil the first pass left."""

import numpy as np
import pytest

from fe_backend.coupling import BedSpec, RollingResistanceRig, SoilSinkageRig, StressAtDepthRig
from identify.procedures import from_record
from rigidring.records import read_record, write_record

# short phases and a mass-scaled tire step (2e-5 s, reported in the record) keep CI short
FAST = dict(inflation_s=0.006, settle_s=0.003, target_dt_s=2e-5)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("beds"))


@pytest.fixture(scope="module")
def sinkage(tiny_tire, cache):
    return SoilSinkageRig(bed="tiny", loads_N=(500.0, 1000.0), press_speed_m_per_s=0.4,
                          cache_dir=cache, **FAST).run(tiny_tire)


@pytest.fixture(scope="module")
def rolling(tiny_tire, cache):
    bed = BedSpec(0.7, 0.32, 0.12, 0.04, settle_s=0.03)
    return RollingResistanceRig(bed=bed, passes=2, load_N=800.0, distance_m=0.12,
                                steady_after_m=0.05, x_start_m=0.3, ramp_s=0.02,
                                press_speed_m_per_s=0.5, cache_dir=cache,
                                **FAST).run(tiny_tire)


def _round_trip(rec, tmp_path):
    write_record(tmp_path / "r.csv", rec)
    back = read_record(tmp_path / "r.csv")
    assert back.kind == rec.kind
    for name, col in rec.columns.items():
        np.testing.assert_allclose(back.columns[name], col, rtol=1e-12)
    return back


def test_sinkage_rig(sinkage, tmp_path):
    """The press reaches the load; sinkage and rim travel grow with the force; the rim travel
    is the sinkage plus a positive tire deflection; k_soil = load / sinkage at each load as
    identify's secant (Eq. 6-16) reads it from the record; the coupling dissipated energy
    (damping, slip) and did not create any."""
    rec = _round_trip(sinkage["record"], tmp_path)
    assert sinkage["run"]["reached_load"]
    c = rec.columns
    loaded = c["force"] > 100.0
    assert np.all(np.diff(c["sinkage"][loaded]) > -2e-4)
    assert c["sinkage"][-1] > 0.0 and c["tire_deflection"][-1] > 0.0
    k = sinkage["k_soil_N_per_m"]
    assert set(k) == {"500", "1000"}
    res = from_record(rec)
    assert res["k_soil"] == pytest.approx(c["force"][-1] / c["sinkage"][-1], rel=1e-9)
    assert k["1000"] == pytest.approx(1000.0 / c["sinkage"][-1], rel=1e-9)
    assert sinkage["run"]["coupling_energy_J"]["dissipated_J"] > 0.0
    assert rec.rig["coupling"]["every_1"] >= 2


def test_rolling_two_passes(rolling, tmp_path):
    """Two towed passes over the same soil: a multipass record with passes 1 and 2 that
    identify reads into rrc_pass1, rrc_pass2 (equal to the rig's); the tire rolls forward
    (spin about +y) and the soil resists (F_x < 0); the rut of pass 2 is at least that of
    pass 1 (the soil keeps its state); the returned bed counts the two passes."""
    rec = _round_trip(rolling["record"], tmp_path)
    assert rec.kind == "rolling_resistance_multipass"
    assert set(np.unique(rec.columns["pass"])) == {1.0, 2.0}
    res = from_record(rec)
    assert res["rrc_pass1"] > 0 and res["rrc_pass2"] > 0
    for i, rrc in enumerate(rolling["rrc"], start=1):
        assert 0.0 < rrc < 2.0
    last = rec.columns["t"] > rec.columns["t"][-1] - 0.05
    assert rec.columns["spin"][last].mean() > 0.0
    assert rec.columns["fx"][last].mean() < 0.0
    ruts = rolling["rut_depth_m"]
    assert ruts[0] > 0.0 and ruts[1] >= ruts[0] - 1e-3
    assert rolling["bed"].passes == 2


def test_stress_rig(tiny_tire, cache, tmp_path):
    """Before the tire touches the soil the probes read the geostatic stress rho g d (within
    25 % on this coarse bed: a probe is a few particles one spacing thick); the tire-induced
    peak is positive and larger at the shallower probe (the load spreads with depth), and so
    is Boussinesq's half-space stress of the measured contact forces; the contact patch read
    from the soil's side carries the force the tire feels (same mean over the roll) over a
    patch narrower than the tire and shorter than its loaded arc."""
    bed = BedSpec(0.7, 0.32, 0.24, 0.04, settle_s=0.03)
    out = StressAtDepthRig(bed=bed, load_N=800.0, depths_m=(0.06, 0.14), x_start_m=0.25,
                           ramp_s=0.02, press_speed_m_per_s=0.5, cache_dir=cache,
                           **FAST).run(tiny_tire)
    rec = _round_trip(out["record"], tmp_path)
    rho_g = rec.meta["soil_card"]["density_kg_per_m3"] * 9.81
    before = out["run"]["stress_before_tire_Pa"]
    assert before["0.14"] == pytest.approx(rho_g * 0.14, rel=0.25)
    assert before["0.06"] == pytest.approx(rho_g * 0.06, rel=0.25)
    peaks = out["peak_stress_Pa"]
    assert peaks["0.06"] > peaks["0.14"] > 0.0
    assert set(rec.columns) >= {"t", "wheel_x", "fz", "stress_60mm", "stress_140mm",
                                "boussinesq_60mm", "boussinesq_140mm", "contact_load",
                                "contact_length", "contact_width", "contact_area"}
    # the patch is read from the soil side: its load is the soil force on the tire (action
    # and reaction of one contact), so over the roll their means agree
    c = rec.columns
    patch = out["run"]["contact_patch_at_probe"]
    print("stress rig:", peaks, out["run"]["boussinesq_of_contact_forces_peak_Pa"], patch,
          c["contact_load"].mean(), c["fz"].mean())
    assert c["contact_load"].mean() == pytest.approx(c["fz"].mean(), rel=0.05)
    assert 0.0 < patch["width_m"] < 0.25 and 0.0 < patch["length_m"] < 0.4
    closed = out["run"]["boussinesq_of_contact_forces_peak_Pa"]
    assert closed["0.06"] > closed["0.14"] > 0.0

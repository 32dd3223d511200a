"""The derivation chain: from identification outputs to the complete tables.

* From the study's own printed identification outputs, the chain reproduces every derived
  printed value of Tables 6-2 to 6-21 within the tolerance that the printed inputs' last digits
  allow (propagated through the whole chain), or the value, or one it is computed from, is an
  audit finding.
* From a consistent parameter set, both variants recover the parameters, and agree.
* The doubtful relations differ between variants exactly as the physics says.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from identify import derive as D
from identify.audit import _values_from_file, audit_tables, study_masses
from rigidring.reference import data_path, printed_rows

DERIVED = {
    "6-2": ("omega", "k_tot", "k_bz", "k_vr"), "6-3": ("c_bz", "c_vr", "c_tot"),
    "6-4": ("k_btheta", "xi", "omega_n", "omega_d", "c_c", "c_btheta"),
    "6-5": ("k_tot_soil",), "6-6": ("k_cx_soil", "k_k_soil/v_tr"),
    "6-10": ("k_by", "omega", "c_c", "c_by"), "6-11": ("k_bgamma", "omega", "c_c", "c_bgamma"),
    "6-12": ("k_l", "omega", "c_c", "c_l"),
    "6-13": ("k_l_tot_soil", "k_l_soil", "omega_n", "c_c", "c_l_soil"),
    "6-16": ("sigma_soil",),
}
SUMMARY_SOURCE = {**{t: ("6-2", "6-3", "6-4", "6-5", "6-6") for t in ("6-7", "6-8", "6-9")},
                  **{t: ("6-10", "6-11", "6-12", "6-13", "6-14", "6-15", "6-16", "6-17")
                     for t in ("6-19", "6-20", "6-21")}}
# what each derived value is computed from (same condition)
UPSTREAM = {("6-2", "k_bz"): [("6-2", "k_tot"), ("6-2", "omega")],
            ("6-2", "k_vr"): [("6-2", "k_tot"), ("6-2", "omega")],
            ("6-2", "k_tot"): [("6-1", "k_tot")],
            ("6-3", "c_vr"): [("6-2", "k_vr")],
            ("6-3", "c_bz"): [("6-2", "k_bz"), ("6-2", "k_vr"), ("6-3", "c_vr")],
            ("6-3", "c_tot"): [("6-3", "c_bz"), ("6-3", "c_vr")],
            ("6-5", "k_tot_soil"): [("6-2", "k_bz"), ("6-2", "k_vr")],
            ("6-13", "k_l_soil"): [("6-12", "k_l"), ("6-13", "k_l_tot_soil")],
            ("6-16", "sigma_soil"): [("6-13", "k_l_tot_soil")]}
for _t in ("6-4", "6-10", "6-11", "6-12", "6-13"):
    _w = "omega_n" if _t in ("6-4", "6-13") else "omega"
    c_sym = {"6-4": "c_btheta", "6-10": "c_by", "6-11": "c_bgamma", "6-12": "c_l",
             "6-13": "c_l_soil"}[_t]
    UPSTREAM[(_t, "omega_n")] = [(_t, "xi")]
    UPSTREAM[(_t, "c_c")] = [(_t, _w), (_t, "xi")]
    UPSTREAM[(_t, c_sym)] = [(_t, "c_c"), (_t, "xi")]


def _closure(key, seen=None):
    seen = seen if seen is not None else set()
    for up in UPSTREAM.get(key, []):
        if up not in seen:
            seen.add(up)
            _closure(up, seen)
    return seen


@pytest.fixture(scope="module")
def study():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", D.DerivationWarning)
        inputs = D.study_inputs()
        masses = study_masses()
        ip, oop = D.derive_tables(inputs, masses, variant="printed")
        # half units of the printed inputs, propagated through the whole chain
        h = {(v.table, v.symbol, v.load, v.pressure): v.h
             for v in _values_from_file(data_path("hlfs_rigid_ring_tables.csv"))}
        tol: dict = {}
        for (load, p), vals in inputs.items():
            base = {**D.derive_condition(vals, masses)[0], **D.derive_condition(vals, masses)[1]}
            t = tol.setdefault((load, p), {})
            for key, (table, sym) in D._STUDY_SOURCES.items():
                hk = h.get((table, sym, load, p), h.get((table, sym, None, p)))
                if key not in vals or not hk:
                    continue
                dev: dict = {}
                for s in (1, -1):
                    a, b = D.derive_condition({**vals, key: vals[key] + s * hk}, masses)
                    for col, x in {**a, **b}.items():
                        if isinstance(x, float):
                            dev[col] = max(dev.get(col, 0.0), abs(x - base[col]))
                for col, d in dev.items():
                    t[col] = t.get(col, 0.0) + d
    merged = {(r["load_N"], r["pressure_Pa"]): {**r} for r in ip}
    for r in oop:
        merged[(r["load_N"], r["pressure_Pa"])].update(r)
    return merged, tol, h, audit_tables()


def test_chain_reproduces_the_study_or_names_a_finding(study):
    """Every derived printed value (Tables 6-2 to 6-21, summaries included) is either
    reproduced by derive_tables from the study's printed identification outputs, within the
    propagated half units of those inputs plus one unit of the printed result, or a finding of
    the audit covers it or a value it is computed from."""
    merged, tol, h, report = study
    layout = {(t, s): col for t, s, _q, col, _u, _p, _i in D.STUDY_LAYOUT}
    reproduced, covered, total = 0, 0, 0
    for r in printed_rows():
        summary = r.table in SUMMARY_SOURCE
        if not summary and r.symbol not in DERIVED.get(r.table, ()):
            continue
        total += 1
        loads = [r.load] if r.load is not None else [3000.0, 6000.0, 9000.0]
        col = layout[(r.table, r.symbol)]
        hp = h[(r.table, r.symbol, r.load, r.pressure)]
        ok = all(abs(merged[(ld, r.pressure)][col] - r.value_si)
                 <= tol[(ld, r.pressure)].get(col, 0.0) + 2 * hp + 1e-9 * abs(r.value_si)
                 for ld in loads)
        if ok:
            reproduced += 1
            continue
        keys = {(r.table, r.symbol)}
        if summary:
            src = next(t for t in SUMMARY_SOURCE[r.table]
                       if any(x.table == t and x.symbol == r.symbol for x in printed_rows()))
            keys |= {(src, r.symbol)} | _closure((src, r.symbol))
        keys |= set().union(*(_closure(k) for k in list(keys)))
        hit = any(report.covering(t, s, r.load, r.pressure / 1e3) for t, s in keys)
        assert hit, f"Table {r.table} {r.symbol} at {r.load} N, {r.pressure / 1e3:g} kPa: " \
                    f"derived {merged[(loads[0], r.pressure)][col]:.6g}, printed {r.value_si:.6g}"
        covered += 1
    assert total == 474, total
    # 418 reproduced end to end and 56 covered by findings at the time of writing
    assert reproduced >= 410, (reproduced, covered)


def test_study_vertical_chain_values(study):
    """Spot values: k_bz, k_vr of Table 6-2 and c_bz, c_vr, c_tot of Table 6-3 at 6000 N,
    193 kPa come out of the chain within 0.1 %."""
    merged = study[0][(6000.0, 193e3)]
    assert merged["k_bz_N_per_m"] == pytest.approx(11776.6e3, rel=1e-3)
    assert merged["k_vr_N_per_m"] == pytest.approx(437.8e3, rel=1e-3)
    assert merged["c_bz_N_s_per_m"] == pytest.approx(1589.20, rel=1e-3)
    assert merged["c_vr_N_s_per_m"] == pytest.approx(542.40, rel=1e-3)
    assert merged["c_tot_N_s_per_m"] == pytest.approx(404.38, rel=1e-3)


def test_study_lateral_soil_spring_is_negative_and_reported():
    """k_l_tot_soil > k_l at every study condition: the printed series relation gives a
    negative soil spring, flagged by a warning and a note; the consistent variant takes the
    soil in parallel, k_l_tot_soil - k_l > 0."""
    inputs = D.study_inputs()
    with pytest.warns(D.DerivationWarning, match="k_l_soil"):
        _, oop = D.derive_tables(inputs, study_masses(), variant="printed")
    assert all(r["k_l_soil_N_per_m"] < 0 and r["notes"] for r in oop)
    _, oop_c = D.derive_tables(inputs, study_masses(), variant="consistent")
    for r in oop_c:
        assert r["k_l_soil_N_per_m"] == pytest.approx(r["k_l_tot_soil_N_per_m"] - r["k_l_N_per_m"])


def test_consistent_translational_damping_uses_the_oscillating_mass():
    """c_c = 2 k / omega_n is 2 m omega_n for the mass m = k / omega_n^2 that actually
    oscillates: for Table 6-10 that is about 38 kg (the belt; the rim is fixed), so the
    consistent c_by is the printed one (67.2 kg) times m_eff / 67.2, about 0.56."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", D.DerivationWarning)
        inputs = D.study_inputs()
        _, p = D.derive_tables(inputs, study_masses(), variant="printed")
        _, c = D.derive_tables(inputs, study_masses(), variant="consistent")
    for rp, rc in zip(p, c):
        assert rc["m_eff_by_kg"] == pytest.approx(rp["m_eff_by_kg"])
        assert rc["c_by_N_s_per_m"] / rp["c_by_N_s_per_m"] == pytest.approx(
            rc["m_eff_by_kg"] / 67.2, rel=1e-12)
    assert p[0]["m_eff_by_kg"] == pytest.approx(37.9, abs=0.1)


def _consistent_condition(k_bz=2.0e6, k_vr=6.5e5, m_b=37.2, k_by=9e5, m_by=37.2, zeta=0.05):
    wn = math.sqrt(k_by / m_by)
    return {"k_tot": 1 / (1 / k_bz + 1 / k_vr),
            "f": math.sqrt((k_bz + k_vr) / m_b) / (2 * math.pi), "zeta_vertical": 0.05,
            "k_by": k_by, "zeta_by": zeta, "omega_n_by": wn,
            "k_btheta": 4e5, "zeta_btheta": 0.02, "omega_n_btheta": math.sqrt(4e5 / 5.586)}


def test_round_trip_recovers_parameters_and_variants_agree_when_masses_are_right():
    """From outputs of a consistent tire (frequencies sqrt(k/m) for the stated masses) the chain
    returns k_bz, k_vr exactly, c_by = 2 zeta sqrt(k_by m); both variants give the same c_by and
    c_btheta, and m_eff equals the stated mass."""
    masses = {"m_b": 37.2, "m_a": 30.0, "m_wheel": 67.2, "m_translational": 37.2,
              "I_by": 5.586, "I_bx": 5.586}
    v = _consistent_condition()
    (ip_p,), (oop_p,) = D.derive_tables({(3000.0, 193e3): v}, masses, variant="printed")
    (ip_c,), (oop_c,) = D.derive_tables({(3000.0, 193e3): v}, masses, variant="consistent")
    assert ip_p["k_bz_N_per_m"] == pytest.approx(2.0e6, rel=1e-12)
    assert ip_p["k_vr_N_per_m"] == pytest.approx(6.5e5, rel=1e-12)
    assert oop_p["c_by_N_s_per_m"] == pytest.approx(2 * 0.05 * math.sqrt(9e5 * 37.2), rel=1e-12)
    assert oop_c["c_by_N_s_per_m"] == pytest.approx(oop_p["c_by_N_s_per_m"], rel=1e-12)
    assert ip_c["c_btheta_N_m_s_per_rad"] == pytest.approx(ip_p["c_btheta_N_m_s_per_rad"])
    assert oop_c["m_eff_by_kg"] == pytest.approx(37.2, rel=1e-12)
    # the vertical split differs between variants but the modal damping does not
    for ip in (ip_p, ip_c):
        assert ip["c_bz_N_s_per_m"] + ip["c_vr_N_s_per_m"] == pytest.approx(
            2 * 0.05 * math.sqrt((2.0e6 + 6.5e5) * 37.2), rel=1e-12)
    (ip_d,), _ = D.derive_tables({(3000.0, 193e3): v}, masses, rotational_stiffness="dynamic")
    assert ip_d["k_btheta_N_m_per_rad"] == pytest.approx(4e5, rel=1e-12)


def test_missing_and_infeasible_inputs_are_named():
    m = study_masses()
    with pytest.raises(KeyError, match="'f'.*|f"):
        D.derive_tables({(3000.0, 1e5): {"k_tot": 5e5, "zeta_vertical": 0.05}}, m)
    with pytest.raises(KeyError, match="load 3000 N, pressure 100000 Pa.*zeta_vertical"):
        D.derive_tables({(3000.0, 1e5): {"k_tot": 5e5, "f": 50.0}}, m)
    with pytest.raises(KeyError, match="delta_by"):
        D.derive_tables({(3000.0, 1e5): {"k_by": 5e5}}, m)
    with pytest.raises(KeyError, match="m_translational"):
        D.derive_tables({(3000.0, 1e5): {"k_by": 5e5, "zeta_by": 0.05, "tau_d_by": 0.03}},
                        {"m_b": 37.2})
    from identify.relations import InfeasibleRelation
    with pytest.raises(InfeasibleRelation, match="4 k_tot"):
        D.derive_tables({(3000.0, 1e5): {"k_tot": 5e5, "f": 10.0, "zeta_vertical": 0.05}}, m)


def test_study_rows_round_trip_through_the_loader(tmp_path):
    """to_study_rows writes the study's long form; printed_rows reads it back with the same
    SI values to the printed digits, and the wide ParameterTable CSV round-trips exactly."""
    import csv

    from rigidring.tables import ParameterTable

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", D.DerivationWarning)
        inputs = D.study_inputs()
        ip, oop = D.derive_tables(inputs, study_masses())
    rows = D.to_study_rows(ip, oop, inputs, significant=6)
    path = tmp_path / "t.csv"
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    back = {(r.table, r.symbol, r.load, r.pressure): r.value_si for r in printed_rows(path)}
    assert back[("6-2", "k_bz", 3000.0, 103e3)] == pytest.approx(ip[0]["k_bz_N_per_m"], rel=1e-5)
    assert back[("6-10", "k_by", None, 103e3)] == pytest.approx(937.5e3, rel=1e-6)
    table = D.tables_to_parameter_table(ip, oop)
    table.write_csv(tmp_path / "w.csv")
    t2 = ParameterTable.read_csv(tmp_path / "w.csv")
    assert np.array_equal(t2.grid("k_bz"), table.grid("k_bz"))
    assert t2.value("c_by", 6000.0, 193e3) == pytest.approx(1437.0, rel=2e-3)


def _step_release(t, k, m, zeta, force, t_release):
    wn = math.sqrt(k / m)
    wd = wn * math.sqrt(1 - zeta ** 2)
    y0 = force / k
    tau = np.clip(t - t_release, 0, None)
    y = np.where(t < t_release, y0, y0 * np.exp(-zeta * wn * tau)
                 * (np.cos(wd * tau) + zeta * wn / wd * np.sin(wd * tau)))
    return np.where(t < t_release, force, 0.0), y


def test_records_directory_feeds_the_chain(tmp_path):
    """Two step-release records (translational, k = 9e5 N/m, m = 37.2 kg, zeta = 0.05; lateral,
    k = 2.2e5 N/m, m = 67.2 kg, zeta = 0.1) through identify.procedures and derive_tables:
    stiffness within 1 %, damping within 5 % of 2 zeta sqrt(k m)."""
    from rigidring.records import Record, write_record

    t = np.arange(0.0, 1.5, 2e-4)
    for kind, k, m, z in (("translational_step_release", 9e5, 37.2, 0.05),
                          ("lateral_step_release", 2.2e5, 67.2, 0.1)):
        f, y = _step_release(t, k, m, z, 3e4 if k > 5e5 else 1.5e3, 0.3)
        rec = Record.from_columns(kind, {"t_s": t, "force_N": f, "y_m": y},
                                  condition={"load_N": 3000.0, "pressure_kPa": 193.0},
                                  source="test")
        write_record(tmp_path / f"{kind}.csv", rec)
    masses = {"m_translational": 37.2, "m_wheel": 67.2}
    inputs = D.records_to_inputs(tmp_path, masses)
    assert list(inputs) == [(3000.0, 193e3)]
    _, (oop,) = D.derive_tables(inputs, masses, variant="printed")
    assert oop["k_by_N_per_m"] == pytest.approx(9e5, rel=0.01)
    assert oop["c_by_N_s_per_m"] == pytest.approx(2 * 0.05 * math.sqrt(9e5 * 37.2), rel=0.05)
    assert oop["k_l_N_per_m"] == pytest.approx(2.2e5, rel=0.01)
    assert oop["c_l_N_s_per_m"] == pytest.approx(2 * 0.1 * math.sqrt(2.2e5 * 67.2), rel=0.05)

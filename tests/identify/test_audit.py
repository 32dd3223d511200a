"""The table audit: a clean table printed from a consistent parameter set yields no finding;
each seeded defect is found with the right kind; the shipped study tables give the known list.

The clean table is generated from physics, not from the audit: a two-spring belt mode
(``k_bz + k_vr = m_b omega^2`` with ``k_tot`` their series sum), oscillators whose frequencies
are ``sqrt(k / m)`` for the stated masses, static deflections ``F / k`` under the rig loads, and
a soil spring in series with the tire. It passes through :func:`identify.derive.derive_tables`
and is printed with 4 significant digits, as a study would print it.
"""

from __future__ import annotations

import csv
import math

import pytest

from identify.audit import KINDS, audit_tables, study_rig
from identify.derive import derive_tables, to_study_rows
from rigidring.reference import printed_rows

LOADS = (3000.0, 6000.0, 9000.0)
PRESSURES = (103e3, 193e3, 275e3)
MASSES = {"m_b": 37.2, "m_a": 30.0, "m_wheel": 67.2, "m_translational": 37.2,
          "I_by": 5.586, "I_bx": 3.12}
FIELDS = ["table", "quantity", "symbol", "load_N", "pressure_kPa", "value", "unit_as_printed",
          "note"]


def _decay(x, k, m, zeta):
    """Log decrement and damped period of an oscillator k, m, zeta (exact)."""
    wn = math.sqrt(k / m)
    return {f"delta_{x}": 2 * math.pi * zeta / math.sqrt(1 - zeta ** 2),
            f"tau_d_{x}": 2 * math.pi / (wn * math.sqrt(1 - zeta ** 2))}


def consistent_inputs():
    """Identification outputs of a physically consistent tire on the 3 x 3 grid (SI)."""
    rig = study_rig()
    out = {}
    for load in LOADS:
        n = load / 3000.0
        for p in PRESSURES:
            s = p / 193e3
            k_bz = 2.0e6 * (0.6 + 0.4 * s)
            k_vr = 0.7e6 * (0.7 + 0.3 * s) * (1 + 0.02 * (n - 1))
            k_tot = 1 / (1 / k_bz + 1 / k_vr)
            f = math.sqrt((k_bz + k_vr) / MASSES["m_b"]) / (2 * math.pi)
            k_bt = 4.0e5 * (0.8 + 0.2 * s)
            k_by = 9.0e5 * (0.7 + 0.3 * s)
            k_bg = 1.8e5 * (0.8 + 0.2 * s)
            k_l = 2.2e5 * (0.8 + 0.2 * s) * (1 + 0.05 * (n - 1))
            k_l_tot = 1 / (1 / k_l + 1 / (6.0e5 * n ** 0.5))
            v = {"k_tot": k_tot, "f": f, "zeta_vertical": 0.05,
                 "theta_ss": rig["F_btheta"] * rig["r_btheta"] / k_bt,
                 "M_btheta": rig["F_btheta"] * rig["r_btheta"],
                 "k_soil": 40e3 * n ** 0.8 * (1 + 0.02 * (s - 1)),
                 "k_k_soil": 15e3 * n ** 0.9 * (0.9 + 0.1 * s),
                 "2a_soil": 0.45 + 0.02 * n, "v_tr": 7.0 - 0.1 * n, "R_e_soil": 0.40 - 0.01 * n,
                 "y_ss": rig["F_by"] / k_by, "F_by": rig["F_by"],
                 "gamma_ss": rig["M_bgamma"] / k_bg, "M_bgamma": rig["M_bgamma"],
                 "y_l_ss": rig["F_l"] / k_l, "y_l_ss_soil": rig["F_l"] / k_l_tot,
                 "F_l": rig["F_l"],
                 "k_f_soil": 17e3 * n ** 0.7, "k_M_soil": 550.0 * n ** 0.5,
                 "RRC_soil": 0.2 * n ** 0.2 * (1.05 - 0.05 * s)}
            v.update(_decay("btheta", k_bt, MASSES["I_by"], 0.02))
            v.update(_decay("by", k_by, MASSES["m_translational"], 0.05))
            v.update(_decay("bgamma", k_bg, MASSES["I_bx"], 0.03))
            v.update(_decay("l", k_l, MASSES["m_wheel"], 0.12))
            v.update(_decay("l_soil", k_l_tot, MASSES["m_wheel"], 0.08))
            out[(load, p)] = v
    return out


@pytest.fixture(scope="module")
def clean_rows():
    inputs = consistent_inputs()
    ip, oop = derive_tables(inputs, MASSES, variant="printed")
    return to_study_rows(ip, oop, inputs, significant=4)


def _write(path, rows):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    return path


def _audit(tmp_path, rows, name="t.csv", **kw):
    kw.setdefault("masses", MASSES)
    return audit_tables(_write(tmp_path / name, rows), **kw)


def _edit(rows, table, symbol, func, *, load=None, pressure_kPa=None):
    out, hit = [], 0
    for r in rows:
        r = dict(r)
        if (r["table"] == table and r["symbol"] == symbol
                and (load is None or r["load_N"] in ("", str(int(load))))
                and (pressure_kPa is None or float(r["pressure_kPa"]) == pressure_kPa)):
            r = func(r)
            hit += 1
        out.append(r)
    assert hit, (table, symbol)
    return out


def _has(report, kind, table, symbol):
    return [f for f in report.findings
            if f.kind == kind and table in f.tables and symbol in f.symbols]


def test_clean_synthetic_table_has_no_findings(clean_rows, tmp_path):
    """A table printed (4 significant digits) from a consistent parameter set satisfies every
    relation to the printed precision: the audit must be silent, while checking > 500 values."""
    report = _audit(tmp_path, clean_rows)
    assert report.findings == [], [f.message for f in report.findings]
    assert report.checked > 500
    assert all(c.ok for c in report.checks)


def test_seeded_unit_slip_is_found(clean_rows, tmp_path):
    """Table 6-12's lateral stiffness written in N/m under a kN/m label: k_l = F / y_l is off by
    exactly 1000, which the audit names a unit slip (not an arithmetic error)."""
    rows = _edit(clean_rows, "6-12", "k_l",
                 lambda r: {**r, "value": repr(float(r["value"]) * 1000)}, load=6000)
    report = _audit(tmp_path, rows)
    found = _has(report, "unit_inconsistency", "6-12", "k_l")
    assert found and len(found[0].conditions) == 3
    assert not _has(report, "arithmetic_mismatch", "6-12", "k_l")


def test_seeded_swapped_rows_are_found(clean_rows, tmp_path):
    """Swap Table 6-2's k_bz and k_vr rows (a transposed table): the split of k_tot and the
    first mode gives the larger root to k_bz, so both rows disagree, and the summary Table 6-7
    disagrees with them."""
    swap = {"k_bz": "k_vr", "k_vr": "k_bz"}
    rows = [{**r, "symbol": swap[r["symbol"]]} if r["table"] == "6-2" and r["symbol"] in swap
            else r for r in clean_rows]
    report = _audit(tmp_path, rows)
    assert _has(report, "arithmetic_mismatch", "6-2", "k_bz")
    assert _has(report, "arithmetic_mismatch", "6-2", "k_vr")
    assert _has(report, "cross_table_mismatch", "6-7", "k_bz")


def test_seeded_infeasible_series_relation_is_found(clean_rows, tmp_path):
    """A total soil stiffness above the soil spring it is in series with (k_tot_soil > k_soil)
    is physically infeasible: a series combination is softer than each element."""
    rows = _edit(clean_rows, "6-5", "k_tot_soil",
                 lambda r: {**r, "value": f"{float(r['value']) * 1.3:.4g}"}, load=9000)
    report = _audit(tmp_path, rows)
    found = _has(report, "physically_infeasible", "6-5", "k_tot_soil")
    assert found and {c["load_N"] for c in found[0].conditions} == {9000.0}


def test_seeded_lateral_total_above_tire_is_infeasible(clean_rows, tmp_path):
    """Lateral stiffness on soil above that on rigid ground: Eq. 6-44's series soil spring
    comes out negative (the study's case)."""
    rows = _edit(clean_rows, "6-12", "k_l",
                 lambda r: {**r, "value": f"{float(r['value']) * 0.5:.4g}"}, load=3000)
    report = _audit(tmp_path, rows)
    assert _has(report, "physically_infeasible", "6-13", "k_l_soil")


def test_seeded_inertia_contradicting_the_frequency_is_found(clean_rows, tmp_path):
    """The rotational test printed with c_c = 2 I omega_n for an inertia twice the one that
    k / omega_n^2 gives, and that inertia stated: every row is arithmetically consistent, only
    the mass check can see it."""
    rows = _edit(clean_rows, "6-4", "c_c", lambda r: {**r, "value": f"{float(r['value']) * 2:.4g}"})
    rows = _edit(rows, "6-4", "c_btheta",
                 lambda r: {**r, "value": f"{float(r['value']) * 2:.4g}"})
    rows = _edit(rows, "6-7", "c_btheta", lambda r: {**r, "value": f"{float(r['value']) * 2:.4g}"})
    rows = _edit(rows, "6-8", "c_btheta", lambda r: {**r, "value": f"{float(r['value']) * 2:.4g}"})
    rows = _edit(rows, "6-9", "c_btheta", lambda r: {**r, "value": f"{float(r['value']) * 2:.4g}"})
    report = _audit(tmp_path, rows, masses={**MASSES, "I_by": 2 * MASSES["I_by"]})
    kinds = {f.kind for f in report.findings}
    assert kinds == {"mass_inertia_inconsistency"}, [f.message for f in report.findings]
    f = _has(report, "mass_inertia_inconsistency", "6-4", "k_btheta")[0]
    assert len(f.conditions) == 3
    assert f.found[0] == pytest.approx(MASSES["I_by"], rel=2e-3)


def test_seeded_copy_error_and_quantised_periods(clean_rows, tmp_path):
    """A summary row that repeats another row (Table 6-7's contact length printed as R_e), and
    periods rounded to a 100 Hz output (multiples of 0.01 s): a copy error and a sampling
    finding."""
    re_rows = {(r["pressure_kPa"]): r["value"] for r in clean_rows
               if r["table"] == "6-7" and r["symbol"] == "R_e_soil"}
    rows = _edit(clean_rows, "6-7", "2a_soil",
                 lambda r: {**r, "value": re_rows[r["pressure_kPa"]]})
    rows = _edit(rows, "6-12", "tau_d",
                 lambda r: {**r, "value": f"{round(float(r['value']), 2):.2f}"})
    report = _audit(tmp_path, rows)
    ce = _has(report, "copy_error", "6-7", "2a_soil")
    assert ce and len(ce[0].conditions) == 3
    assert _has(report, "sampling_resolution", "6-12", "tau_d")


def test_falling_stiffness_with_pressure_is_an_implausible_trend(clean_rows, tmp_path):
    """k_tot printed falling from 103 to 193 kPa (as in the study's Table 6-1)."""
    rows = _edit(clean_rows, "6-1", "k_tot",
                 lambda r: {**r, "value": f"{float(r['value']) * 1.4:.4g}"}, pressure_kPa=103.0)
    report = _audit(tmp_path, rows)
    assert _has(report, "implausible_trend", "6-1", "k_tot")


def test_rolling_radius_rising_with_load_is_an_implausible_trend(clean_rows, tmp_path):
    """R_e on soil printed larger at 9 kN than at 6 kN: a heavier load must deflect and sink
    the tire more."""
    rows = _edit(clean_rows, "6-6", "R_e_soil",
                 lambda r: {**r, "value": f"{float(r['value']) * 1.2:.4g}"}, load=9000)
    report = _audit(tmp_path, rows)
    found = _has(report, "implausible_trend", "6-6", "R_e_soil")
    assert found and {c["load_N"] for c in found[0].conditions} == {9000.0}


# ---------------------------------------------------------------------------- the study
@pytest.fixture(scope="module")
def study():
    return audit_tables()


def _covered(report, table, symbol, load, p_kpa):
    return bool(report.covering(table, symbol, load, p_kpa))


def test_study_known_findings(study):
    """The shipped tables: the errors found by hand are all found (each a physical fact)."""
    want = [("physically_infeasible", "6-13", "k_l_soil"),       # k_l_tot_soil > k_l
            ("physically_infeasible", "6-4", "k_btheta"),        # 4200 N m from 6 kN at 0.42 m
            ("mass_inertia_inconsistency", "6-10", "k_by"),      # k/omega^2 ~ 38 kg, 67.2 used
            ("mass_inertia_inconsistency", "6-11", "k_bgamma"),  # ~2 kg m^2, 5.586 used
            ("mass_inertia_inconsistency", "6-4", "k_btheta"),   # 11.8 kg m^2, 5.586 used
            ("unit_inconsistency", "6-7", "c_bz"),               # Ns/m vs kN.s/m
            ("unit_inconsistency", "6-11", "c_bgamma"),          # rotational damper in kN.s/m
            ("copy_error", "6-7", "2a_soil"),                    # contact patch = R_e
            ("sampling_resolution", "6-11", "tau_d"),            # 0.02 s at 100 Hz
            ("sampling_resolution", "6-12", "tau_d"),
            ("material_admissibility", "4-1", "nu"),             # nu < 0 for G > 1.5 K
            ("implausible_trend", "6-1", "k_tot"),               # k_tot(103) > k_tot(193)
            ("cross_table_mismatch", "6-1", "k_tot"),            # 525 vs 525.9
            ("arithmetic_mismatch", "6-13", "omega_n"),          # 80.92 vs 2 pi/(0.08 ...)
            ("arithmetic_mismatch", "6-6", "k_cx_soil")]         # 36.1 / 0.265 != 139.2
    for kind, table, symbol in want:
        assert _has(study, kind, table, symbol), (kind, table, symbol)
    assert set(study.kinds()) == set(KINDS)
    nu = _has(study, "material_admissibility", "4-1", "nu")[0]
    assert nu.found[0]["nu"] == pytest.approx((3 * 2.5 - 2 * 7) / (2 * (3 * 2.5 + 7)), abs=1e-4)
    kls = _has(study, "physically_infeasible", "6-13", "k_l_soil")[0]
    assert len(kls.conditions) == 9
    assert all(e < 0 < f and f == pytest.approx(-e, rel=1e-4)
               for e, f in zip(kls.expected, kls.found))


# Derived printed values: table -> symbols that the study computes from other printed values.
DERIVED = {
    "6-2": ("omega", "k_tot", "k_bz", "k_vr"), "6-3": ("c_bz", "c_vr", "c_tot"),
    "6-4": ("k_btheta", "xi", "omega_n", "omega_d", "c_c", "c_btheta"),
    "6-5": ("k_tot_soil",), "6-6": ("k_cx_soil", "k_k_soil/v_tr"),
    "6-10": ("k_by", "xi", "omega", "c_c", "c_by"),
    "6-11": ("k_bgamma", "xi", "omega", "c_c", "c_bgamma"),
    "6-12": ("k_l", "xi", "omega", "c_c", "c_l"),
    "6-13": ("k_l_tot_soil", "k_l_soil", "xi", "omega_n", "c_c", "c_l_soil"),
    "6-16": ("sigma_soil",),
}
SUMMARIES = ("6-7", "6-8", "6-9", "6-19", "6-20", "6-21")


def test_every_derived_study_value_is_reproduced_or_a_finding(study):
    """Every derived printed value of Tables 6-2 to 6-21 (and every summary row) is recomputed
    from its printed inputs; each one that fails names a finding that covers it."""
    rows = [r for r in printed_rows() if r.symbol in DERIVED.get(r.table, ())
            or r.table in SUMMARIES]
    checks = {}
    for c in study.checks:
        checks.setdefault((c.table, c.symbol, c.load_N, c.pressure_kPa), []).append(c)
    reproduced = 0
    for r in rows:
        key = (r.table, r.symbol, r.load, round(r.pressure / 1e3, 6))
        assert key in checks, f"not checked: {key}"
        if all(c.ok for c in checks[key]):
            reproduced += 1
        else:
            assert _covered(study, r.table, r.symbol, r.load, key[3]), f"uncovered: {key}"
    assert len(rows) == 498
    # the bulk of the study is arithmetically sound (430 of 498 at the time of writing); the
    # rest are findings
    assert reproduced >= 420, reproduced

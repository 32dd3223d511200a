"""Audit of printed rigid-ring parameter tables: recompute every derived value, check physics.

:func:`audit_tables` reads a long-form table file (default: the reference study's Tables 6-1 to
6-21 shipped in :mod:`rigidring.data`), recomputes each derived value from the printed values it
is derived from through the study's own relations (:mod:`identify.relations`), and checks:

* arithmetic (``arithmetic_mismatch``), or a factor of 1000 that is a unit slip
  (``unit_inconsistency``); units against the symbol's dimension and across tables;
* series and parallel feasibility (``physically_infeasible``): a series total must be softer
  than each element; a split must have real roots; a moment must fit inside the tire;
* ``k / omega_n^2`` against the mass or inertia the table used (``mass_inertia_inconsistency``);
* summary rows that repeat another row (``copy_error``) and detail/summary disagreement
  (``cross_table_mismatch``);
* the output interval that the printed periods reveal (``sampling_resolution``);
* the material cards: Poisson's ratio from bulk and shear modulus, Mooney-Rivlin moduli,
  densities, fibre-layer moduli (``material_admissibility``);
* stiffnesses that fall as inflation pressure rises (``implausible_trend``).

Tolerance
---------
A printed value ``x`` with ``d`` decimals stands for any number within ``h = 0.5 * 10**-d`` of it
(the file's text is used; a trailing zero the file dropped counts as absent, which only widens
``h``). A derived value ``y = f(x_1..x_n)`` is reproduced when::

    |y_printed - f(x)| <= sum_i max_(s=+-1) |f(.. x_i + s h_i ..) - f(x)| + h_y

i.e. the worst-case first-order propagation of each input's half unit, plus one unit of the last
digit of the printed result (``2 h_y``: the result may be rounded or truncated, as the study
often truncates). Stated masses and inertias carry the half unit of their stated digits; the rig
loads and the study's assumed damping ratio 0.05 are exact. Where every period of a table is a
multiple of 0.01 s (a 100 Hz output), each period is taken as exact in the arithmetic
(it is a difference of two sample times) and the mass check allows it to be off by one output
interval. A table prints a row in one format, so a value's precision is the most decimals that
any value of its row of the same order of magnitude shows in the file. Rounding in the last printed digit is therefore never a finding.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc thesis,
Ontario Tech University, chapter 6 (Eq. 6-1 to 6-55, Tables 6-1 to 6-21), Tables 3-1 to 3-4, 4-1.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

from rigidring.errors import DataFileError
from rigidring.params import SYMBOLS
from rigidring.reference import PrintedRow, data_path, printed_rows, tire_description
from rigidring.units import unit

from . import relations as rel

__all__ = ["KINDS", "Finding", "Check", "AuditReport", "audit_tables", "study_masses",
           "study_rig", "read_material_cards", "read_soil_cards"]

KINDS = ("arithmetic_mismatch", "unit_inconsistency", "physically_infeasible",
         "mass_inertia_inconsistency", "copy_error", "sampling_resolution",
         "material_admissibility", "cross_table_mismatch", "implausible_trend")

# Tables whose rows copy the detail tables: (summary table, load) and symbol -> source table.
_IN_PLANE_SUMMARY = {"6-7": 3000.0, "6-8": 6000.0, "6-9": 9000.0}
_OUT_OF_PLANE_SUMMARY = {"6-19": 3000.0, "6-20": 6000.0, "6-21": 9000.0}
_IN_PLANE_SOURCE = {"k_tot": "6-2", "k_bz": "6-2", "k_vr": "6-2", "c_bz": "6-3", "c_vr": "6-3",
                    "c_tot": "6-3", "k_btheta": "6-4", "c_btheta": "6-4", "k_soil": "6-5",
                    "k_tot_soil": "6-5", "k_cx_soil": "6-6", "k_k_soil": "6-6",
                    "k_k_soil/v_tr": "6-6", "2a_soil": "6-6", "R_e_soil": "6-6"}
_OUT_OF_PLANE_SOURCE = {"k_by": "6-10", "c_by": "6-10", "k_bgamma": "6-11", "c_bgamma": "6-11",
                        "k_l": "6-12", "c_l": "6-12", "k_l_tot_soil": "6-13",
                        "k_l_soil": "6-13", "c_l_soil": "6-13", "k_f_soil": "6-14",
                        "k_M_soil": "6-15", "sigma_soil": "6-16", "RRC_soil": "6-17"}
# Free-decay tables: table -> (stiffness symbol, damping symbol, mass key, rotational?)
_DECAY_TABLES = {"6-4": ("k_btheta", "c_btheta", "I_by", True),
                 "6-10": ("k_by", "c_by", "m_translational", False),
                 "6-11": ("k_bgamma", "c_bgamma", "I_bx", True),
                 "6-12": ("k_l", "c_l", "m_wheel", False),
                 "6-13": ("k_l_tot_soil", "c_l_soil", "m_wheel", False)}
# Stiffnesses that rise with inflation pressure (pneumatic stiffening of the carcass).
_PNEUMATIC = "inflation pressure stiffens the carcass, so it should rise"
# (symbol, axis, +1 rising / -1 falling, reason)
_TRENDS = tuple((s, "pressure", 1, _PNEUMATIC)
                for s in ("k_tot", "f", "k_btheta", "k_by", "k_bgamma", "k_l")) + (
    ("R_e_soil", "load", -1, "a heavier load deflects and sinks the tire more, so it should fall"),
    ("2a_soil", "load", 1, "a heavier load deflects and sinks the tire more, so the contact "
     "lengthens"))
_GENERIC_UNITS = {"c_c": None, "omega": "rad_per_s", "omega_n": "rad_per_s",
                  "omega_d": "rad_per_s", "delta": "1", "xi": "1", "tau_d": "s",
                  "y_l_ss": "m", "y_l_ss_soil": "m", "k_k_soil/v_tr": "N_s_per_m"}
_FREQUENCIES = {"omega", "omega_n", "omega_d"}  # may coincide at light damping
_OUTPUT_INTERVAL_S = 0.01
_OSMIUM_DENSITY = 22590.0  # kg/m^3, the densest element
_LIGHTEST_RUBBER_DENSITY = 850.0  # kg/m^3, below any elastomer compound (EPDM gum ~860)


def study_masses() -> dict[str, float]:
    """Masses and inertias as the reference study states and uses them (kg, kg m^2).

    ``m_b`` belt/tire mass (Eq. 6-2, 6-6, 6-7), ``m_a`` rim mass (Eq. 6-6), ``m_wheel`` tire plus
    rim (Eq. 6-42, 6-50), ``m_translational`` the mass of Eq. 6-26 (printed "m_b, the mass of the
    tire, 67.2 kg": the wheel mass, although the rim is fixed in that test), ``I_by`` and
    ``I_bx`` the belt inertias (Eq. 6-14, 6-34; the study uses 5.586 kg m^2 for both).
    """
    d = tire_description()
    return {"m_b": float(d["tire_mass_kg"]), "m_a": float(d["rim_mass_kg"]),
            "m_wheel": float(d["wheel_mass_kg"]), "m_translational": float(d["wheel_mass_kg"]),
            "I_by": float(d["belt_inertia_about_spin_axis_kg_m2"]),
            "I_bx": float(d["belt_inertia_about_longitudinal_axis_kg_m2_as_used"])}


def study_rig() -> dict[str, float]:
    """Rig loads of the study's tests (SI), exact: ``F_btheta`` 6000 N tangential force at the
    tread (Fig. 6-3) on the lever ``r_btheta`` = outer radius 0.42 m; ``F_by`` 2 x 15 kN
    (Eq. 6-20); ``M_bgamma`` the couple of two opposite 15 kN forces at top and bottom of the
    tread, 15 kN x 0.84 m (Eq. 6-28); ``F_l`` 1.5 kN at the spindle (Eq. 6-36, 6-44);
    ``zeta_vertical`` the assumed damping ratio 0.05 of Eq. 6-6/6-7; ``R`` outer radius."""
    radius = 0.5 * float(tire_description()["outer_diameter_m"])
    return {"F_btheta": 6000.0, "r_btheta": radius, "F_by": 30000.0,
            "M_bgamma": 15000.0 * 2.0 * radius, "F_l": 1500.0, "zeta_vertical": 0.05,
            "R": radius}


# ---------------------------------------------------------------------------- values
@dataclass(frozen=True)
class _Value:
    table: str
    symbol: str
    quantity: str
    load: float | None  # N
    pressure: float  # Pa
    value: float  # as printed
    unit_printed: str
    si: float
    unit_si: str
    h: float  # half unit of the last printed digit, SI
    row: int | None


def _decimals(text: str) -> int:
    """Decimals of a printed number, counting an exponent (``"1.5e-3"`` -> 4)."""
    t = text.strip().replace(",", "").lower()
    exp = 0
    if "e" in t:
        t, e = t.split("e", 1)
        exp = int(e)
    return (len(t.split(".", 1)[1]) if "." in t else 0) - exp


def _half_unit(text: str) -> float:
    """Half a unit of the last digit of a printed number (``"0.025"`` -> 0.0005)."""
    return 0.5 * 10.0 ** (-_decimals(text))


def _values_from_file(path: Path) -> list[_Value]:
    rows = printed_rows(path)
    with open(path, newline="", encoding="utf-8") as fh:
        texts = {i: rec["value"] for i, rec in enumerate(csv.DictReader(fh), start=2)}
    return _values(rows, [texts[r.row] for r in rows])


def _values(rows: Sequence[PrintedRow], texts: Sequence[str] | None = None) -> list[_Value]:
    """Printed values with their half unit. A table prints one row (table, symbol) in one
    format, and the file drops trailing zeros (``0.320`` is stored as ``0.32``), so a value's
    precision is the most decimals shown by any value of its row with the same order of
    magnitude (a row printed to significant digits keeps its own precision per decade)."""
    texts = list(texts) if texts is not None else [repr(float(r.value)) for r in rows]
    decimals: dict[tuple, int] = {}

    def key(r):
        mag = math.floor(math.log10(abs(r.value))) if r.value != 0 else None
        return (r.table, r.symbol, mag)

    for r, t in zip(rows, texts):
        decimals[key(r)] = max(decimals.get(key(r), -99), _decimals(t))
    out = []
    for r in rows:
        factor = r.value_si / r.value if r.value != 0 else unit(r.unit_printed).factor
        h = 0.5 * 10.0 ** (-decimals[key(r)]) * abs(factor)
        out.append(_Value(r.table, r.symbol, r.quantity, r.load, r.pressure, r.value,
                          r.unit_printed, r.value_si, r.unit_si, h, r.row))
    return out


def _stated(v: float) -> tuple[float, float]:
    """A stated constant and the half unit of its stated digits."""
    return float(v), _half_unit(repr(float(v)))


# ---------------------------------------------------------------------------- findings
def _cond(load: float | None, pressure: float) -> dict:
    return {"load_N": load, "pressure_kPa": round(pressure / 1e3, 6)}


@dataclass
class Finding:
    """One issue in one table (or a group of tables), listing the conditions it affects.

    ``conditions`` are ``{"load_N", "pressure_kPa", "symbol"}`` (load None: all loads);
    ``expected`` and ``found`` are lists aligned with them (SI, ``unit``)."""

    kind: str
    tables: list[str]
    symbols: list[str]
    message: str
    conditions: list[dict] = field(default_factory=list)
    expected: list = field(default_factory=list)
    found: list = field(default_factory=list)
    unit: str = ""
    relation: str = ""

    def to_dict(self) -> dict:
        return {"kind": self.kind, "tables": self.tables, "symbols": self.symbols,
                "conditions": self.conditions, "expected": self.expected, "found": self.found,
                "unit": self.unit, "relation": self.relation, "message": self.message}


@dataclass(frozen=True)
class Check:
    """One recomputed printed value: ``ok`` if ``|found - expected| <= tolerance``."""

    table: str
    symbol: str
    load_N: float | None
    pressure_kPa: float
    row: int | None
    relation: str
    expected: float
    tolerance: float
    found: float
    ok: bool
    kind: str  # "" when ok, else the finding kind


@dataclass
class AuditReport:
    """Result of :func:`audit_tables`: ``checked`` relations evaluated, every ``check``, and the
    grouped ``findings``. ``to_dict()`` gives the JSON form."""

    checked: int
    tolerance: dict
    findings: list[Finding]
    checks: list[Check]
    values_read: int

    def to_dict(self) -> dict:
        return {"checked": self.checked, "values_read": self.values_read,
                "tolerance": self.tolerance,
                "findings": [f.to_dict() for f in self.findings]}

    def kinds(self) -> list[str]:
        return [f.kind for f in self.findings]

    def covering(self, table: str, symbol: str, load, pressure_kPa) -> list[Finding]:
        """The findings that name this printed value (table, symbol and condition). A finding
        whose conditions are listed under its first symbol only (a relation between symbols,
        e.g. a mass check) covers all its symbols at those conditions."""
        out = []
        for f in self.findings:
            if table not in f.tables or symbol not in f.symbols:
                continue
            own = any(c.get("symbol") == symbol for c in f.conditions)
            for c in f.conditions:
                if c.get("symbol") != (symbol if own else f.symbols[0]):
                    continue
                if (load is None or c["load_N"] in (load, None)) and \
                        abs(c["pressure_kPa"] - pressure_kPa) < 1e-6:
                    out.append(f)
                    break
        return out


def _round(x: float) -> float:
    return float(f"{x:.6g}") if math.isfinite(x) else x


# ---------------------------------------------------------------------------- the auditor
class _Auditor:
    def __init__(self, values: Sequence[_Value], masses: Mapping[str, float],
                 rig: Mapping[str, float]):
        self.values = list(values)
        self.masses = {k: _stated(v) for k, v in masses.items()}
        self.rig = {k: (float(v), 0.0) for k, v in rig.items()}
        self.index: dict[tuple[str, str], dict[tuple, _Value]] = {}
        for v in self.values:
            self.index.setdefault((v.table, v.symbol), {})[(v.load, v.pressure)] = v
        self.checks: list[Check] = []
        self.groups: dict[tuple, Finding] = {}
        self.copy_errors: dict[tuple[str, str], tuple] = {}
        self.quantised: dict[str, float] = {}

    # -- lookup
    def get(self, table: str, symbol: str, load, pressure) -> _Value | None:
        rows = self.index.get((table, symbol))
        if not rows:
            return None
        return rows.get((load, pressure)) or rows.get((None, pressure))

    def conditions(self, table: str, symbol: str) -> list[tuple]:
        rows = self.index.get((table, symbol), {})
        return sorted(rows, key=lambda c: (c[0] if c[0] is not None else -1.0, c[1]))

    def tables(self) -> list[str]:
        return sorted({v.table for v in self.values}, key=_table_key)

    # -- findings
    def add(self, kind: str, tables, symbols, message: str, cond: tuple | None = None,
            expected=None, found=None, unit_si: str = "", relation: str = "",
            key_extra=(), key: tuple | None = None) -> Finding:
        """Add a condition to the finding of this issue (created on first use). ``key``
        groups differently (several symbols or tables under one issue)."""
        key = key or (kind, tuple(tables), tuple(symbols), relation, *key_extra)
        f = self.groups.get(key)
        if f is None:
            f = Finding(kind, list(tables), list(symbols), message, unit=unit_si,
                        relation=relation)
            self.groups[key] = f
        else:
            f.tables = sorted(set(f.tables) | set(tables), key=_table_key)
            f.symbols += [s for s in symbols if s not in f.symbols]
        if cond is not None:
            f.conditions.append({**_cond(*cond), "symbol": symbols[0]})
            f.expected.append(expected if not isinstance(expected, float) else _round(expected))
            f.found.append(found if not isinstance(found, float) else _round(found))
        return f

    def record(self, v: _Value, relation: str, expected: float, tol: float, ok: bool,
               kind: str = "") -> None:
        self.checks.append(Check(v.table, v.symbol, v.load, round(v.pressure / 1e3, 6), v.row,
                                 relation, expected, tol, v.si, ok, kind))

    # -- the core: recompute one printed value from printed inputs
    def derive(self, target: _Value | None, relation: str, func: Callable,
               args: Sequence, *, message: str | None = None,
               infeasible: Callable[[float], str | None] | None = None) -> bool | None:
        """Recompute ``target`` as ``func(*args)``; ``args`` are _Value or (value, h) pairs.
        Returns True if reproduced, False if a finding was added, None if not checkable."""
        if target is None or any(a is None for a in args):
            return None
        pairs = [(a.si, a.h) if isinstance(a, _Value) else a for a in args]
        try:
            y0, tol = _propagate(func, pairs)
        except rel.InfeasibleRelation as exc:
            self.record(target, relation, math.nan, math.inf, False, "physically_infeasible")
            self.add("physically_infeasible", self._tables(target, args), [target.symbol],
                     f"{relation}: {exc}", (target.load, target.pressure), None, target.si,
                     target.unit_si, relation)
            return False
        bound = tol + 2.0 * target.h + 1e-9 * abs(y0)
        if abs(target.si - y0) <= bound:
            self.record(target, relation, y0, bound, True)
            return True
        why = infeasible(y0) if infeasible else None
        if why:
            kind, text = "physically_infeasible", why
        elif _is_unit_slip(target.si, y0, bound):
            kind = "unit_inconsistency"
            text = (f"{target.symbol} in Table {target.table} is a factor "
                    f"{target.si / y0:.0f} from {relation}: the number is printed in the wrong "
                    f"unit ({target.unit_printed})")
        else:
            kind = "arithmetic_mismatch"
            text = message or (f"{target.symbol} in Table {target.table} does not follow from "
                               f"its printed inputs by {relation}")
        self.record(target, relation, y0, bound, False, kind)
        f = self.add(kind, self._tables(target, args), [target.symbol], text,
                     (target.load, target.pressure), y0, target.si, target.unit_si, relation)
        f._worst = max(getattr(f, "_worst", 0.0), abs(target.si - y0) / max(abs(y0), 1e-300))
        f._tol = max(getattr(f, "_tol", 0.0), bound / max(abs(y0), 1e-300))
        return False

    @staticmethod
    def _tables(target: _Value, args) -> list[str]:
        ts = [target.table] + [a.table for a in args if isinstance(a, _Value)]
        return sorted(set(ts), key=_table_key)

    # -- cross-table copies
    def copy(self, table: str, symbol: str, source: str, load) -> None:
        for cond in self.conditions(table, symbol):
            dst = self.get(table, symbol, *cond)
            src = self.get(source, symbol, load if cond[0] is None else cond[0], cond[1])
            if src is None or dst is None:
                continue
            relation = f"copy of Table {source}"
            bound = src.h + 2.0 * dst.h + 1e-9 * abs(src.si)
            if src.unit_si != dst.unit_si:
                # a dimension error: the same number under two dimensions
                self.record(dst, relation, src.si, bound, False, "unit_inconsistency")
                self.add("unit_inconsistency", sorted({source, table}, key=_table_key),
                         [symbol], f"{symbol} is printed in {src.unit_printed} in Table "
                         f"{source} and in {dst.unit_printed} in the summary tables: "
                         "different dimensions for one quantity", (dst.load if dst.load
                                                                   is not None else load,
                                                                   dst.pressure),
                         src.unit_si, dst.unit_si, dst.unit_si, relation,
                         key=("unit_inconsistency", "dimension copy", source, symbol))
                continue
            if abs(dst.si - src.si) <= bound:
                self.record(dst, relation, src.si, bound, True)
                continue
            ce = self.copy_errors.get((table, symbol))
            if ce is not None:
                self.record(dst, relation, src.si, bound, False, "copy_error")
                self.add(*ce, cond=(dst.load if dst.load is not None else load, dst.pressure),
                         expected=src.si, found=dst.si, unit_si=dst.unit_si,
                         relation="repeats another row")
                continue
            group = None
            if _is_unit_slip(dst.si, src.si, bound):
                kind = "unit_inconsistency"
                text = (f"Table {table} prints the numbers of Table {source} in "
                        f"{dst.unit_printed} where Table {source} has {src.unit_printed}: a "
                        f"factor {dst.si / src.si:.0f} apart")
                group = (kind, "unit slip copy", table, source, dst.unit_printed)
            else:
                kind = "cross_table_mismatch"
                text = (f"{symbol} in Table {table} differs from Table {source} beyond the "
                        "printed digits")
            self.record(dst, relation, src.si, bound, False, kind)
            self.add(kind, sorted({source, table}, key=_table_key), [symbol], text,
                     (dst.load if dst.load is not None else load, dst.pressure),
                     src.si, dst.si, dst.unit_si, relation, key=group)


def _table_key(t: str):
    parts = []
    for p in str(t).split("-"):
        parts.append((0, int(p), "") if p.isdigit() else (1, 0, p))
    return parts


def _propagate(func: Callable, pairs: Sequence[tuple[float, float]]) -> tuple[float, float]:
    x0 = [x for x, _ in pairs]
    y0 = float(func(*x0))
    tol = 0.0
    for i, (x, h) in enumerate(pairs):
        if h == 0.0:
            continue
        dev = 0.0
        for s in (1.0, -1.0):
            xs = list(x0)
            xs[i] = x + s * h
            try:
                dev = max(dev, abs(float(func(*xs)) - y0))
            except (ValueError, ZeroDivisionError):
                dev = math.inf
        tol += dev
    return y0, tol


def _is_unit_slip(found: float, expected: float, bound: float) -> bool:
    if expected == 0.0 or found == 0.0 or (found > 0) != (expected > 0):
        return False
    for k in (1, 2):
        for factor in (1e3 ** k, 1e-3 ** k):
            if abs(found / factor - expected) <= bound / factor + 1e-3 * abs(expected):
                return True
    return False


# ---------------------------------------------------------------------------- checks
def _check_units(a: _Auditor) -> None:
    rotational = {t for t, spec in _DECAY_TABLES.items() if spec[3]}
    by_symbol: dict[tuple[str, str], list[_Value]] = {}
    for v in a.values:
        if v.symbol in _GENERIC_UNITS:
            expected = _GENERIC_UNITS[v.symbol]
            if expected is None:  # c_c: rotational or translational by the test
                expected = "N_m_s_per_rad" if v.table in rotational else "N_s_per_m"
        elif v.symbol in SYMBOLS:
            expected = SYMBOLS[v.symbol].unit
        else:
            continue
        if v.unit_si != expected:
            by_symbol.setdefault((v.table, v.symbol), []).append(v)
            a.add("unit_inconsistency", [v.table], [v.symbol],
                  f"Table {v.table} prints a quantity of dimension {expected} in "
                  f"{v.unit_printed} ({v.unit_si})",
                  (v.load, v.pressure), expected, v.unit_si, v.unit_si, "dimension",
                  key=("unit_inconsistency", "dimension", v.table, v.unit_si, expected))


def _check_copy_errors(a: _Auditor) -> None:
    """Two rows of one table with identical values at >= 3 conditions: one repeats the other."""
    for table in a.tables():
        syms = sorted({s for (t, s) in a.index if t == table})
        vectors = {s: tuple((c, a.index[(table, s)][c].value) for c in a.conditions(table, s))
                   for s in syms}
        for i, s1 in enumerate(syms):
            for s2 in syms[i + 1:]:
                v1, v2 = vectors[s1], vectors[s2]
                if len(v1) < 3 or v1 != v2 or {s1, s2} <= _FREQUENCIES:
                    continue
                source = _IN_PLANE_SOURCE if table in _IN_PLANE_SUMMARY else _OUT_OF_PLANE_SOURCE
                wrong, right = s1, s2
                for s, other in ((s1, s2), (s2, s1)):
                    src = source.get(s)
                    load = _IN_PLANE_SUMMARY.get(table) or _OUT_OF_PLANE_SUMMARY.get(table)
                    if src and load is not None:
                        c = v1[0][0]
                        sv = a.get(src, s, c[0] if c[0] is not None else load, c[1])
                        if sv is not None and sv.value != a.index[(table, s)][c].value:
                            wrong, right = s, other
                text = (f"Table {table}: the row {wrong} repeats the row {right} at every "
                        f"condition")
                a.copy_errors[(table, wrong)] = ("copy_error", [table], [wrong, right], text)
                if not (source.get(wrong) and (table in _IN_PLANE_SUMMARY
                                               or table in _OUT_OF_PLANE_SUMMARY)):
                    for c, val in v1:
                        a.add("copy_error", [table], [wrong, right], text, c, val, val,
                              a.index[(table, wrong)][c].unit_si, "repeats another row")


def _check_vertical(a: _Auditor) -> None:
    mb = a.masses["m_b"]
    ma = a.masses["m_a"]
    zeta = a.rig["zeta_vertical"]
    for load, p in a.conditions("6-2", "f"):
        g = lambda s, t="6-2": a.get(t, s, load, p)  # noqa: E731
        a.derive(g("omega"), "omega = 2 pi f (Eq. 6-3)", rel.omega_from_frequency, [g("f")])
        kt, om = g("k_tot"), g("omega")
        a.derive(g("k_bz"), "k_bz + k_vr = m_b omega^2, 1/k_tot = 1/k_bz + 1/k_vr "
                 "(Eq. 6-2 to 6-4, larger root)",
                 lambda k, w, m: rel.split_series_parallel(k, w, m)[0], [kt, om, mb])
        a.derive(g("k_vr"), "k_bz + k_vr = m_b omega^2, 1/k_tot = 1/k_bz + 1/k_vr "
                 "(Eq. 6-2 to 6-4, smaller root)",
                 lambda k, w, m: rel.split_series_parallel(k, w, m)[1], [kt, om, mb])
        # damping, Table 6-3, from Table 6-2's stiffnesses
        kbz, kvr = g("k_bz"), g("k_vr")
        cvr, cbz, ctot = g("c_vr", "6-3"), g("c_bz", "6-3"), g("c_tot", "6-3")
        a.derive(cvr, "c_vr = 2 zeta sqrt(k_vr (m_b + m_a)) (Eq. 6-6)",
                 lambda k, m1, m2, z: 2 * z * math.sqrt(k * (m1 + m2)), [kvr, mb, ma, zeta])
        a.derive(cbz, "c_bz = 2 zeta sqrt((k_bz + k_vr) m_b) - c_vr (Eq. 6-7)",
                 lambda k1, k2, m, z, c: 2 * z * math.sqrt((k1 + k2) * m) - c,
                 [kbz, kvr, mb, zeta, cvr])
        a.derive(ctot, "1/c_tot = 1/c_bz + 1/c_vr (Eq. 6-5)", rel.series, [cbz, cvr],
                 infeasible=None)
        for tot, parts, t in ((kt, (kbz, kvr), "6-2"), (ctot, (cbz, cvr), "6-3")):
            _series_bound(a, tot, parts, t)
    # Table 6-2's k_tot against Table 6-1
    for load, p in a.conditions("6-2", "k_tot"):
        v, src = a.get("6-2", "k_tot", load, p), a.get("6-1", "k_tot", load, p)
        if v is not None and src is not None:
            bound = src.h + 2.0 * v.h
            ok = abs(v.si - src.si) <= bound
            a.record(v, "copy of Table 6-1", src.si, bound, ok, "" if ok else
                     "cross_table_mismatch")
            if not ok:
                a.add("cross_table_mismatch", ["6-1", "6-2"], ["k_tot"],
                      "k_tot of Table 6-2 (and 6-7 to 6-9) is not Table 6-1's value to the "
                      "printed digits", (load, p), src.si, v.si, v.unit_si, "copy of Table 6-1")


def _series_bound(a: _Auditor, total: _Value | None, parts, table: str) -> None:
    """A series total must be below each of its elements."""
    if total is None or any(x is None for x in parts):
        return
    low = min(x.si for x in parts)
    if total.si > low + total.h:
        a.add("physically_infeasible", [table], [total.symbol] + [x.symbol for x in parts],
              f"{total.symbol} exceeds an element it is in series with: a series "
              "combination is softer than each element", (total.load, total.pressure),
              low, total.si, total.unit_si, "series bound")


def _check_soil_and_tread(a: _Auditor) -> None:
    for load, p in a.conditions("6-5", "k_tot_soil"):
        ks, kts = a.get("6-5", "k_soil", load, p), a.get("6-5", "k_tot_soil", load, p)
        kbz, kvr = a.get("6-2", "k_bz", load, p), a.get("6-2", "k_vr", load, p)
        a.derive(kts, "1/k_tot_soil = 1/k_soil + 1/k_bz + 1/k_vr (Eq. 6-17, reciprocal)",
                 rel.total_soil_stiffness, [ks, kbz, kvr])
        _series_bound(a, kts, [x for x in (ks, a.get("6-2", "k_tot", load, p))
                               if x is not None], "6-5")
    for load, p in a.conditions("6-6", "k_cx_soil"):
        g = lambda s: a.get("6-6", s, load, p)  # noqa: E731
        a.derive(g("k_cx_soil"), "k_cx = k_k / a, a = 2a / 2 (Eq. 6-19)", rel.tread_stiffness,
                 [g("k_k_soil"), g("2a_soil")])
        a.derive(g("k_k_soil/v_tr"), "c_cx = k_k / v_tr (Sec. 6.2.6)", rel.tread_damping,
                 [g("k_k_soil"), g("v_tr")])


def _check_decay_tables(a: _Auditor) -> None:
    rig = a.rig
    static = {"6-4": ("theta_ss", lambda th, F, r: F * r / th, [rig["F_btheta"], rig["r_btheta"]],
                      "k_btheta = F r / theta_ss (Eq. 6-8)"),
              "6-10": ("y_ss", lambda y, F: F / y, [rig["F_by"]], "k_by = F / y_ss (Eq. 6-20)"),
              "6-11": ("gamma_ss", lambda g, M: M / g, [rig["M_bgamma"]],
                       "k_bgamma = M / gamma_ss (Eq. 6-28)"),
              "6-12": ("y_l_ss", lambda y, F: F / y, [rig["F_l"]], "k_l = F / y_l_ss (Eq. 6-36)"),
              "6-13": ("y_l_ss_soil", lambda y, F: F / y, [rig["F_l"]],
                       "k_l_tot_soil = F / y_l_ss (Eq. 6-44)")}
    for table, (k_sym, c_sym, mass_key, rotational) in _DECAY_TABLES.items():
        disp_sym, func, extra, relation = static[table]
        mass = a.masses.get(mass_key)
        for load, p in a.conditions(table, "delta"):
            g = lambda s: a.get(table, s, load, p)  # noqa: E731
            k = g(k_sym)
            infeasible = None
            if table == "6-4":
                F, R = rig["F_btheta"][0], rig["R"][0]

                def infeasible(y0, k=k, th=g("theta_ss"), F=F, R=R):
                    if k is None or th is None or k.si * th.si <= F * R * (1 + 1e-6):
                        return None
                    return (f"k_btheta theta_ss = {k.si * th.si:.0f} N m exceeds the largest "
                            f"moment the stated {F:.0f} N tangential force can apply at the "
                            f"outer radius {R:.2f} m ({F * R:.0f} N m): it needs a lever of "
                            f"{k.si * th.si / F:.2f} m or a force of {k.si * th.si / R:.0f} N")
            a.derive(k, relation, func, [g(disp_sym), *extra], infeasible=infeasible)
            a.derive(g("xi"), "xi = delta / sqrt(4 pi^2 + delta^2)",
                     rel.damping_ratio_from_log_decrement, [g("delta")])
            omega_n = g("omega_n")
            if g("omega_d") is not None:
                a.derive(g("omega_d"), "omega_d = 2 pi / tau_d", rel.damped_omega, [g("tau_d")])
            if g("omega") is not None:  # printed label "un-damped omega_d": it is 2 pi / tau_d
                a.derive(g("omega"), "omega_d = 2 pi / tau_d", rel.damped_omega, [g("tau_d")])
                _check_label(a, g("omega"), g("xi"), g("tau_d"))
            if omega_n is not None:
                a.derive(omega_n, "omega_n = 2 pi / (tau_d sqrt(1 - xi^2))", rel.undamped_omega,
                         [g("tau_d"), g("xi")],
                         message=(f"omega_n in Table {table} does not follow from its printed "
                                  "tau_d and xi by 2 pi / (tau_d sqrt(1 - xi^2))"))
                wn_args, wn_func = [omega_n], (lambda w: w)
            else:
                wn_args = [g("omega") or g("omega_d"), g("xi")]
                wn_func = (lambda w, z: w / math.sqrt(1 - z * z))
            if mass is not None and g("c_c") is not None and None not in wn_args:
                a.derive(g("c_c"), f"c_c = 2 {mass_key} omega_n ({mass_key} = {mass[0]:g})",
                         lambda m, *w: rel.critical_damping(m, wn_func(*w)), [mass, *wn_args])
            a.derive(g(c_sym), "c = xi c_c", rel.damping_constant, [g("xi"), g("c_c")])
            if mass is not None and k is not None and None not in wn_args:
                _mass_check(a, table, k, wn_args, wn_func, mass, mass_key, g("tau_d"),
                            rotational)
    # the lateral soil stiffness, Eq. 6-44
    for load, p in a.conditions("6-13", "k_l_soil"):
        kls, klt = a.get("6-13", "k_l_soil", load, p), a.get("6-13", "k_l_tot_soil", load, p)
        kl = a.get("6-12", "k_l", load, p)

        def infeasible(y0, kls=kls):
            if y0 < 0 and kls is not None and kls.si > 0:
                return ("k_l_tot_soil > k_l: the series relation 1/k_l_soil = 1/k_l_tot_soil - "
                        "1/k_l (Eq. 6-44) gives a negative soil stiffness, and the table prints "
                        "its magnitude; a series combination cannot be stiffer than the tire "
                        "alone")
            return None
        a.derive(kls, "1/k_l_soil = 1/k_l_tot_soil - 1/k_l (Eq. 6-44)", rel.series_remainder,
                 [klt, kl], infeasible=infeasible)
    for load, p in a.conditions("6-16", "sigma_soil"):
        a.derive(a.get("6-16", "sigma_soil", load, p), "sigma = k_f_soil / k_l_tot_soil "
                 "(Eq. 6-54)", rel.relaxation_length,
                 [a.get("6-14", "k_f_soil", load, p), a.get("6-13", "k_l_tot_soil", load, p)])


def _check_label(a: _Auditor, omega: _Value, xi: _Value | None, tau: _Value | None) -> None:
    if xi is None or tau is None or "un-damped" not in omega.quantity:
        return
    wn, tol = _propagate(rel.undamped_omega, [(tau.si, 0.0), (xi.si, xi.h)])
    if abs(omega.si - wn) > tol + omega.h:
        a.add("arithmetic_mismatch", [omega.table], [omega.symbol],
              f"Table {omega.table} labels omega 'un-damped natural frequency' but prints the "
              "damped 2 pi / tau_d; the undamped 2 pi / (tau_d sqrt(1 - xi^2)) differs beyond "
              "the printed digits", (omega.load, omega.pressure), wn, omega.si, omega.unit_si,
              "label: un-damped")


def _mass_check(a: _Auditor, table: str, k: _Value, wn_args, wn_func, mass, mass_key: str,
                tau: _Value | None, rotational: bool) -> None:
    """k / omega_n^2 against the stated mass or inertia used for c_c."""
    pairs = [(k.si, k.h)] + [(w.si, w.h) for w in wn_args]
    m_imp, tol = _propagate(lambda kk, *w: rel.effective_mass(kk, wn_func(*w)), pairs)
    dt = a.quantised.get(table)
    lo, hi = m_imp - tol, m_imp + tol
    if dt and tau is not None and tau.si > dt:
        # each period may be off by one output interval: omega_n scales as 1 / tau_d
        lo = min(lo, m_imp * ((tau.si - dt) / tau.si) ** 2 - tol)
        hi = max(hi, m_imp * ((tau.si + dt) / tau.si) ** 2 + tol)
    m, hm = mass
    what = "an inertia" if rotational else "a mass"
    unit_si = "kg_m2" if rotational else "kg"
    ok = lo - hm <= m <= hi + hm
    a.checks.append(Check(table, f"{mass_key} (k/omega_n^2)", k.load, round(k.pressure / 1e3, 6),
                          None, "m = k / omega_n^2", m_imp, max(hi - m_imp, m_imp - lo) + hm, m,
                          ok, "" if ok else "mass_inertia_inconsistency"))
    if ok:
        return
    f = a.add("mass_inertia_inconsistency", [table], [k.symbol, mass_key],
              f"Table {table}: {k.symbol} / omega_n^2 is not the {mass_key} = {m:g} "
              f"{unit_si.replace('_m2', ' m^2')} that c_c uses",
              (k.load, k.pressure), m, _round(m_imp), unit_si, "m = k / omega_n^2")
    f._ranges = getattr(f, "_ranges", []) + [(lo, hi)]
    f._mass = (what, unit_si.replace("_m2", " m^2"), mass_key, rotational)


def _finish_mass_message(a: _Auditor, f: Finding) -> None:
    what, u, mass_key, rotational = f._mass
    lo = min(r[0] for r in f._ranges)
    hi = max(r[1] for r in f._ranges)
    vals = ", ".join(f"{v:.3g}" for v in f.found)
    m = f.expected[0]
    bound = f"at most {hi:.3g}" if m > hi else f"at least {lo:.3g}"
    f.message += (f": it implies {what} of {vals} {u} ({bound} {u} within the printed "
                  "digits" + (" and one output interval on each period" if f.tables[0] in
                              a.quantised else "") + ")")
    others = {k: v[0] for k, v in a.masses.items() if k.startswith("I") == rotational
              and k != mass_key}
    fits = [k for k, v in others.items() if all(r[0] <= v <= r[1] for r in f._ranges)]
    if fits:
        f.message += f", consistent with {fits[0]} = {others[fits[0]]:g} {u}"


def _span(lo: float, hi: float) -> str:
    mid = 0.5 * (lo + hi)
    if hi - lo < 0.01 * abs(mid):
        return f"{mid:.3g}"
    return f"{lo:.3g} to {hi:.3g}"


def _check_sampling(a: _Auditor) -> None:
    for table in a.tables():
        taus = [a.get(table, "tau_d", *c) for c in a.conditions(table, "tau_d")]
        taus = [t for t in taus if t is not None]
        if len(taus) < 3:
            continue
        dt = _OUTPUT_INTERVAL_S
        if not all(abs(t.si / dt - round(t.si / dt)) < 1e-6 for t in taus):
            continue
        a.quantised[table] = dt
        # a period read between two output samples is an exact multiple of dt
        for c in a.conditions(table, "tau_d"):
            a.index[(table, "tau_d")][c] = replace(a.index[(table, "tau_d")][c], h=0.0)
        worst = max(dt / t.si for t in taus)
        nyquist = [t for t in taus if t.si <= 2 * dt + 1e-12]
        text = (f"Table {table}: every damped period is a multiple of {dt:g} s, so the peaks "
                f"were read off a {1 / dt:.0f} Hz output; a period from two sampled peaks is "
                f"uncertain by one interval, up to {worst:.0%} in omega and {2 * worst:.0%} in "
                "k / omega^2")
        if nyquist:
            text += (f"; a period of {nyquist[0].si:g} s is two samples, the Nyquist limit, so "
                     "the frequency is not resolved (it may be aliased)")
        for t in taus:
            a.add("sampling_resolution", [table], ["tau_d"], text, (t.load, t.pressure),
                  None, t.si, "s", "tau_d / dt integer")


def _check_cross_tables(a: _Auditor) -> None:
    for summaries, sources in ((_IN_PLANE_SUMMARY, _IN_PLANE_SOURCE),
                               (_OUT_OF_PLANE_SUMMARY, _OUT_OF_PLANE_SOURCE)):
        for table, load in summaries.items():
            for symbol, source in sources.items():
                if (table, symbol) in a.index:
                    a.copy(table, symbol, source, load)
    # repeated detail values, e.g. Table 6-19's summary of 6-14 against 6-14 itself, are above;
    # Tables that reprint another's detail (6-13's k_l_tot_soil in 6-16's relation) need none.


def _check_trends(a: _Auditor) -> None:
    """Monotonic trends that physics requires, in the detail tables (summaries repeat them)."""
    for symbol, axis, sign, why in _TRENDS:
        for table in a.tables():
            if table in _IN_PLANE_SUMMARY or table in _OUT_OF_PLANE_SUMMARY:
                continue
            conds = a.conditions(table, symbol)
            if axis == "pressure":
                groups = sorted({c[0] for c in conds}, key=lambda x: -1 if x is None else x)
                seqs = [[c for c in conds if c[0] == g] for g in groups]
            else:
                seqs = [sorted((c for c in conds if c[1] == p and c[0] is not None),
                               key=lambda c: c[0]) for p in sorted({c[1] for c in conds})]
            for seq in seqs:
                vals = [a.index[(table, symbol)][c] for c in seq]
                for v0, v1 in zip(vals, vals[1:]):
                    if sign * (v1.si - v0.si) < -(v0.h + v1.h):
                        word = "falls" if sign > 0 else "rises"
                        what = "inflation pressure" if axis == "pressure" else "vertical load"
                        a.add("implausible_trend", [table], [symbol],
                              f"{symbol} {word} as {what} rises (Table {table}); {why}",
                              (v1.load, v1.pressure),
                              f"{'>=' if sign > 0 else '<='} {_round(v0.si)}", v1.si, v1.unit_si,
                              f"{'rises' if sign > 0 else 'falls'} with {axis}")


# ---------------------------------------------------------------------------- materials
_TIRE_COLUMNS = {"component": None, "material_id": None, "element_kind": None,
                 "material_model": None, "density_kg_m3": 1.0, "C10_MPa": 1e6, "C01_MPa": 1e6,
                 "poisson": 1.0, "parent_E_MPa": 1e6, "parent_poisson": 1.0,
                 "layer1_E_MPa": 1e6, "layer1_G_MPa": 1e6, "layer2_E_MPa": 1e6,
                 "layer2_G_MPa": 1e6, "E_GPa": 1e9}
_SOIL_COLUMNS = {"soil": None, "tangent_modulus_Et_MPa": 1e6, "bulk_modulus_C1_MPa": 1e6,
                 "shear_modulus_G_MPa": 1e6, "yield_stress_MPa": 1e6, "density_kg_m3": 1.0}


def _read_cards(path, columns: Mapping[str, float | None], required: Iterable[str]) -> list[dict]:
    """Read a material-card CSV; numeric columns are converted to SI (Pa, kg/m^3), an empty
    cell is None. Raises DataFileError naming file, row and column."""
    path = Path(path)
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        header = reader.fieldnames or []
        missing = [c for c in required if c not in header]
        if missing:
            raise DataFileError(path, f"missing column(s) {missing}; expected at least "
                                f"{list(required)}", row=1)
        cards = []
        for i, rec in enumerate(reader, start=2):
            card = {"_row": i}
            for col, factor in columns.items():
                text = (rec.get(col) or "").strip()
                if factor is None:
                    card[col] = text
                    continue
                if text == "":
                    card[col] = None
                    continue
                try:
                    x = float(text)
                except ValueError:
                    raise DataFileError(path, f"expected a number, got {text!r}", row=i,
                                        column=col) from None
                if not math.isfinite(x):
                    raise DataFileError(path, f"value must be finite, got {text!r}", row=i,
                                        column=col)
                card[col] = x * factor
            cards.append(card)
    if not cards:
        raise DataFileError(path, "no data rows")
    return cards


def read_material_cards(path=None) -> list[dict]:
    """Tire material cards (Tables 3-1 to 3-4; default the shipped ``hlfs_tire_materials.csv``),
    SI values keyed by the file's column names (``C10_MPa`` holds Pa)."""
    path = path if path is not None else data_path("hlfs_tire_materials.csv")
    return _read_cards(path, _TIRE_COLUMNS, ("component", "material_model", "density_kg_m3"))


def read_soil_cards(path=None) -> list[dict]:
    """SPH soil cards (Table 4-1; default the shipped ``soil_sph_material_cards.csv``), SI."""
    path = path if path is not None else data_path("soil_sph_material_cards.csv")
    return _read_cards(path, _SOIL_COLUMNS, tuple(_SOIL_COLUMNS))


def _material_table(card: dict) -> str:
    kind = card["element_kind"].lower()
    if "membrane" in kind:
        return "3-2"
    if "beam" in kind:
        return "3-3"
    if "shell" in kind:
        return "3-4"
    return "3-1"


def _check_tire_materials(a: _Auditor, cards: list[dict]) -> None:
    def add(card, symbols, text, expected, found, unit_si):
        a.add("material_admissibility", [_material_table(card)], symbols, text,
              None, unit_si=unit_si, relation=card["component"],
              key_extra=(card["_row"],))
        f = a.groups[("material_admissibility", (_material_table(card),), tuple(symbols),
                      card["component"], card["_row"])]
        f.expected.append(expected)
        f.found.append(found)
        a.checks.append(Check(_material_table(card), symbols[0], None, 0.0, card["_row"],
                              text, math.nan, 0.0, found if isinstance(found, float) else
                              math.nan, False, "material_admissibility"))

    for card in cards:
        name = f"{card['component']} (material {card['material_id']}, row {card['_row']})"
        for col in ("poisson", "parent_poisson"):
            nu = card.get(col)
            if nu is not None and not (-1.0 < nu < 0.5):
                add(card, [col], f"{name}: Poisson's ratio {nu:g} outside (-1, 0.5)",
                    "-1 < nu < 0.5", nu, "1")
        c10, c01 = card.get("C10_MPa"), card.get("C01_MPa")
        if c10 is not None and c01 is not None and c10 + c01 <= 0:
            add(card, ["C10_MPa", "C01_MPa"], f"{name}: Mooney-Rivlin initial shear modulus "
                f"2 (C10 + C01) = {2 * (c10 + c01):g} Pa is not positive", "> 0",
                2 * (c10 + c01), "Pa")
        rho = card.get("density_kg_m3")
        if rho is not None and rho > _OSMIUM_DENSITY:
            add(card, ["density_kg_m3"], f"{name}: density {rho:g} kg/m^3 exceeds that of "
                f"osmium ({_OSMIUM_DENSITY:g} kg/m^3), the densest element: no material has it",
                f"<= {_OSMIUM_DENSITY:g}", rho, "kg_per_m3")
        if (rho is not None and "mooney" in card["material_model"].lower()
                and rho < _LIGHTEST_RUBBER_DENSITY):
            add(card, ["density_kg_m3"], f"{name}: density {rho:g} kg/m^3 is below any "
                f"solid rubber compound (>= {_LIGHTEST_RUBBER_DENSITY:g} kg/m^3)",
                f">= {_LIGHTEST_RUBBER_DENSITY:g}", rho, "kg_per_m3")
        bad_sign, swapped = [], []
        for layer in ("layer1", "layer2"):
            e, g = card.get(f"{layer}_E_MPa"), card.get(f"{layer}_G_MPa")
            if e is None or g is None:
                continue
            if e <= 0 or g <= 0:
                bad_sign.append((layer, e, g))
            elif g > e:
                swapped.append((layer, e, g))
        if bad_sign:
            cols = [f"{ly}_{m}_MPa" for ly, _, _ in bad_sign for m in ("E", "G")]
            add(card, cols, f"{name}: fibre-layer moduli must be positive", "> 0",
                min(min(e, g) for _, e, g in bad_sign), "Pa")
        if swapped:
            layer, e, g = swapped[0]
            layers = " and ".join(ly for ly, _, _ in swapped)
            cols = [f"{ly}_{m}_MPa" for ly, _, _ in swapped for m in ("E", "G")]
            add(card, cols,
                f"{name}: {layers} shear modulus {g / 1e6:g} MPa exceeds the fibre-direction "
                f"Young's modulus {e / 1e6:g} MPa (G/E = {g / e:.0f}); a cord layer has G << E, "
                "and read as isotropic it needs nu = E/(2G) - 1 = "
                f"{e / (2 * g) - 1:.4f}, at the limit -1: E and G look exchanged",
                "G < E", g / e, "1")


def _check_soil_cards(a: _Auditor, cards: list[dict]) -> None:
    for card in cards:
        K, G = card["bulk_modulus_C1_MPa"], card["shear_modulus_G_MPa"]
        Et = card["tangent_modulus_Et_MPa"]
        if K is None or G is None:
            continue
        nu, E = rel.poisson_from_bulk_shear(K, G), rel.young_from_bulk_shear(K, G)
        name = f"{card['soil']} (row {card['_row']})"
        key = ("material_admissibility", ("4-1",), ("nu",), "nu = (3K - 2G) / (2 (3K + G))")
        if K <= 0 or G <= 0 or not (-1.0 < nu < 0.5):
            text = f"Table 4-1: bulk and shear moduli give an inadmissible solid (nu = {nu:.3f})"
        elif nu < 0.0:
            text = ("Table 4-1: G > 1.5 K gives a negative Poisson's ratio nu = (3K - 2G) / "
                    "(2 (3K + G)) (an auxetic solid); soils have 0.1 < nu < 0.5")
        else:
            text = None
        if text:
            f = a.add(*key[:3], text, None, unit_si="1", relation=key[3])
            f.message = text
            f.symbols = ["nu", "bulk_modulus_C1_MPa", "shear_modulus_G_MPa"]
            f.expected.append("0.1 < nu < 0.5")
            f.found.append({"soil": name, "nu": round(nu, 4), "K_Pa": K, "G_Pa": G})
            a.checks.append(Check("4-1", "nu", None, 0.0, card["_row"], key[3], math.nan, 0.0,
                                  nu, False, "material_admissibility"))
        else:
            a.checks.append(Check("4-1", "nu", None, 0.0, card["_row"], key[3], nu, 0.0, nu,
                                  True, ""))
        if Et is not None and Et >= E:
            a.add("material_admissibility", ["4-1"], ["tangent_modulus_Et_MPa"],
                  f"{name}: tangent (hardening) modulus {Et:g} Pa is not below the elastic "
                  f"modulus E = 9KG/(3K+G) = {E:g} Pa", None, unit_si="Pa",
                  relation="E_t < E").found.append(Et)


# ---------------------------------------------------------------------------- entry point
def audit_tables(rows: str | Path | Sequence[PrintedRow] | None = None, *,
                 materials: str | Path | None | bool = None,
                 soil_cards: str | Path | None | bool = None,
                 masses: Mapping[str, float] | None = None,
                 rig: Mapping[str, float] | None = None) -> AuditReport:
    """Audit a set of printed rigid-ring tables and material cards.

    Parameters
    ----------
    rows : path, list of PrintedRow, or None
        A long-form table file (columns ``table, quantity, symbol, load_N, pressure_kPa, value,
        unit_as_printed, note``; see :func:`rigidring.reference.printed_rows`), rows already
        read, or None for the study's shipped Tables 6-1 to 6-21. Given rows without their file
        text, the number of printed digits is taken from ``repr(value)``.
    materials, soil_cards : path, None or False
        Tire material cards (Tables 3-1 to 3-4) and SPH soil cards (Table 4-1). None: the
        shipped files when ``rows`` is None, else skipped; False: skip.
    masses : dict, optional
        Stated masses and inertias (kg, kg m^2), keys of :func:`study_masses` (default those).
    rig : dict, optional
        Rig loads (SI), keys of :func:`study_rig` (default those).

    Returns
    -------
    AuditReport

    Raises
    ------
    DataFileError
        A malformed file (missing column, unknown unit, NaN), naming file, row and column.
    """
    if rows is None or isinstance(rows, (str, Path)):
        path = Path(rows) if rows is not None else data_path("hlfs_rigid_ring_tables.csv")
        values = _values_from_file(path)
    else:
        values = _values(list(rows))
    default_cards = rows is None
    m = study_masses()
    m.update(masses or {})
    r = study_rig()
    r.update(rig or {})
    a = _Auditor(values, m, r)
    _check_units(a)
    _check_sampling(a)
    _check_copy_errors(a)
    _check_vertical(a)
    _check_soil_and_tread(a)
    _check_decay_tables(a)
    _check_cross_tables(a)
    _check_trends(a)
    if materials is not False and (materials is not None or default_cards):
        _check_tire_materials(a, read_material_cards(materials or None))
    if soil_cards is not False and (soil_cards is not None or default_cards):
        _check_soil_cards(a, read_soil_cards(soil_cards or None))
    findings = list(a.groups.values())
    for f in findings:
        if hasattr(f, "_mass"):
            _finish_mass_message(a, f)
        worst = getattr(f, "_worst", None)
        if worst is not None:
            f.message += f" (off by up to {worst:.2%}; tolerance {f._tol:.2%})"
    findings.sort(key=lambda f: (_table_key(f.tables[0]), KINDS.index(f.kind)))
    tolerance = {
        "printed_value": "half a unit of the last digit in the file's text (a dropped trailing "
                         "zero widens it)",
        "derived_value": "sum over inputs of max |f(x_i +- h_i) - f(x)| (worst-case first "
                         "order) plus one unit of the last digit of the printed result "
                         "(rounded or truncated)",
        "copied_value": "half unit of the source plus one unit of the copy's last digit",
        "stated_constants": {k: {"value": v, "half_unit": _stated(v)[1]} for k, v in m.items()},
        "exact": {k: v for k, v in r.items()},
        "mass_check_period_allowance_s": (_OUTPUT_INTERVAL_S if a.quantised else 0.0),
        "mass_check_tables_with_period_allowance": sorted(a.quantised, key=_table_key),
        "unit_slip": "a mismatch that vanishes after a factor 1e3 or 1e6 is a unit slip",
    }
    return AuditReport(len(a.checks), tolerance, findings, a.checks, len(values))

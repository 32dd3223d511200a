"""The reference study's data, shipped as package data and converted to SI on loading.

The files in ``rigidring/data/hlfs/`` are copies of the study's tables with values and units
exactly as printed (Sharifi 2020, Tables 3-1 to 6-21); conversion to SI happens here, never in
the files. The study is material to check, not truth: see ``identify.audit``.

Entry points
------------
* :func:`hlfs` -- the HLFS 220/70B16 reference tire: description, masses, inertias and the
  in-plane and out-of-plane :class:`~rigidring.tables.ParameterTable` of the 3 x 3 grid
  (3, 6, 9 kN; 103, 193, 275 kPa), and ``.params(load_N, pressure_Pa)``.
* :func:`printed_rows` -- every printed value of Tables 6-1 to 6-21 (long form);
  :func:`printed_table` -- one printed table as a ParameterTable, units as printed.
* :func:`tire_materials`, :func:`validation_measured`, :func:`soil_cards`,
  :func:`soil_targets`, :func:`stress_at_depth`, :func:`multipass_rrc`,
  :func:`sidewall_nodal_damping` -- the other shipped files, SI, units in the key names.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University.
"""

from __future__ import annotations

import csv
import functools
import types
import json
import math
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import DataFileError
from .params import SYMBOLS, InPlaneParams, OperatingCondition, OutOfPlaneParams, \
    ParameterError, TireParams
from .tables import ParameterTable
from .units import UnitError, unit

__all__ = ["PrintedRow", "data_path", "printed_rows", "tire_description", "printed_table",
           "ReferenceTire", "ReferenceDataWarning", "hlfs", "tire_materials",
           "validation_measured", "soil_cards", "soil_targets", "stress_at_depth",
           "multipass_rrc", "sidewall_nodal_damping", "HLFS_LOADS_N", "HLFS_PRESSURES_PA",
           "table_symbol_to_fields", "UnitReinterpretation"]

_PACKAGE_DATA = "rigidring.data"


def data_path(name: str, dataset: str = "hlfs") -> Path:
    """Path of a shipped data file, e.g. ``data_path("hlfs_tire.json")``."""
    path = Path(str(resources.files(_PACKAGE_DATA).joinpath(dataset, name)))
    if not path.is_file():
        raise FileNotFoundError(f"no data file {name!r} in dataset {dataset!r} ({path})")
    return path


@dataclass(frozen=True)
class PrintedRow:
    """One printed value of the reference study's Tables 6-1 to 6-21.

    ``value`` and ``unit_printed`` are exactly as printed; ``value_si`` is the value in SI
    (``unit_si`` names the SI unit token). ``load`` is ``None`` where the study gives one value
    for all loads. ``row`` is the line of the CSV file (header = 1).
    """

    table: str
    quantity: str
    symbol: str
    load: float | None  # N
    pressure: float  # Pa
    value: float
    unit_printed: str
    value_si: float
    unit_si: str
    note: str
    row: int


_TABLE_COLUMNS = ("table", "quantity", "symbol", "load_N", "pressure_kPa", "value",
                  "unit_as_printed", "note")


def _number(path, row: int, column: str, text: str, *, optional: bool = False) -> float | None:
    if optional and text.strip() == "":
        return None
    try:
        value = float(text.replace(",", ""))
    except ValueError:
        raise DataFileError(path, f"expected a number, got {text!r}", row=row, column=column)
    if not math.isfinite(value):
        raise DataFileError(path, f"value must be finite, got {text!r}", row=row, column=column)
    return value


def printed_rows(path: str | Path | None = None) -> list[PrintedRow]:
    """Read the long-form table file of the study (default: the shipped HLFS tables).

    Columns: ``table, quantity, symbol, load_N, pressure_kPa, value, unit_as_printed, note``.

    Raises
    ------
    DataFileError
        On a missing column, a non-numeric or NaN value, or an unknown unit, naming the file,
        row and column.
    """
    path = Path(path) if path is not None else data_path("hlfs_rigid_ring_tables.csv")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        header = reader.fieldnames or []
        missing = [c for c in _TABLE_COLUMNS if c not in header]
        if missing:
            raise DataFileError(path, f"missing column(s) {missing}; expected {_TABLE_COLUMNS}",
                                row=1)
        rows = []
        for i, rec in enumerate(reader, start=2):
            load_N = _number(path, i, "load_N", rec["load_N"], optional=True)
            pressure_kPa = _number(path, i, "pressure_kPa", rec["pressure_kPa"])
            value = _number(path, i, "value", rec["value"])
            try:
                u = unit(rec["unit_as_printed"])
            except UnitError as exc:
                raise DataFileError(path, str(exc), row=i, column="unit_as_printed") from None
            rows.append(PrintedRow(
                table=rec["table"], quantity=rec["quantity"], symbol=rec["symbol"],
                load=load_N, pressure=pressure_kPa * 1e3, value=value,
                unit_printed=rec["unit_as_printed"], value_si=value * u.factor, unit_si=u.si,
                note=rec["note"], row=i,
            ))
    if not rows:
        raise DataFileError(path, "no data rows")
    return rows


def tire_description(path: str | Path | None = None) -> dict:
    """The tire's dimensions, lug pattern, masses and inertias (``hlfs_tire.json``), as a dict
    whose keys name their SI unit (``section_width_m``, ``tire_mass_kg``, ...)."""
    path = Path(path) if path is not None else data_path("hlfs_tire.json")
    with open(path, encoding="utf-8") as fh:
        try:
            return json.load(fh)
        except json.JSONDecodeError as exc:
            raise DataFileError(path, f"not valid JSON: {exc}") from None


# ============================================================================ printed tables
HLFS_LOADS_N = (3000.0, 6000.0, 9000.0)
HLFS_PRESSURES_PA = (103e3, 193e3, 275e3)


def printed_table(table: str, path: str | Path | None = None) -> ParameterTable:
    """One printed table of the study (e.g. ``"6-12"``) as a :class:`ParameterTable`.

    Every symbol of the table is kept, with the SI form of the unit *as printed* (so a printed
    unit of the wrong dimension stays visible in ``table.units``). A value printed once for
    all loads is broadcast over the table's loads (the study's 3, 6, 9 kN when the table has no
    load column). ``meta["rows"][symbol]`` lists the CSV rows used.

    Raises
    ------
    KeyError
        If no row belongs to ``table``.
    DataFileError
        If a node is printed twice or missing, naming the file and row.
    """
    rows = [r for r in printed_rows(path) if r.table == table]
    if not rows:
        raise KeyError(f"no printed table {table!r}")
    path = Path(path) if path is not None else data_path("hlfs_rigid_ring_tables.csv")
    loads = sorted({r.load for r in rows if r.load is not None}) or list(HLFS_LOADS_N)
    pressures = sorted({r.pressure for r in rows})
    symbols = list(dict.fromkeys(r.symbol for r in rows))
    values, units, used = {}, {}, {}
    for s in symbols:
        srows = [r for r in rows if r.symbol == s]
        values[s] = _grid(path, srows, loads, pressures)
        units[s] = srows[0].unit_si
        used[s] = [r.row for r in srows]
    return ParameterTable(loads, pressures, values, name=f"Table {table}",
                          meta={"rows": used, "units_printed": {
                              s: [r for r in rows if r.symbol == s][0].unit_printed
                              for s in symbols}},
                          units=units)


def _grid(path, rows: list["PrintedRow"], loads, pressures) -> np.ndarray:
    """Fill the (load, pressure) grid of one symbol; load-independent rows are broadcast."""
    grid = np.full((len(loads), len(pressures)), np.nan)
    seen: dict[tuple[int, int], int] = {}
    for r in rows:
        if r.pressure not in pressures:
            raise DataFileError(path, f"{r.symbol}: pressure {r.pressure:g} Pa is not on the "
                                f"grid {list(pressures)}", row=r.row, column="pressure_kPa")
        j = pressures.index(r.pressure)
        if r.load is None:
            targets = range(len(loads))
        elif r.load in loads:
            targets = [loads.index(r.load)]
        else:
            raise DataFileError(path, f"{r.symbol}: load {r.load:g} N is not on the grid "
                                f"{list(loads)}", row=r.row, column="load_N")
        for i in targets:
            if (i, j) in seen:
                raise DataFileError(path, f"{r.symbol} printed twice at load {loads[i]:g} N, "
                                    f"pressure {pressures[j]:g} Pa (also row {seen[(i, j)]})",
                                    row=r.row)
            seen[(i, j)] = r.row
            grid[i, j] = r.value_si
    if np.isnan(grid).any():
        i, j = np.argwhere(np.isnan(grid))[0]
        raise DataFileError(path, f"{rows[0].symbol} (Table {rows[0].table}) has no value at "
                            f"load {loads[i]:g} N, pressure {pressures[j]:g} Pa",
                            row=rows[-1].row)
    return grid


# ============================================================================ the HLFS tire
class ReferenceDataWarning(UserWarning):
    """The reference data needed an explicit, documented reinterpretation to be used."""


# symbol in the ParameterTable -> (printed table, symbol as printed)
_IN_PLANE_SOURCES = {
    "f": ("6-2", "f"),
    "k_tot": ("6-2", "k_tot"),
    "k_bz": ("6-2", "k_bz"),
    "k_vr": ("6-2", "k_vr"),
    "c_bz": ("6-3", "c_bz"),
    "c_vr": ("6-3", "c_vr"),
    "c_tot": ("6-3", "c_tot"),
    "k_btheta": ("6-4", "k_btheta"),
    "c_btheta": ("6-4", "c_btheta"),
    "k_soil": ("6-5", "k_soil"),
    "k_tot_soil": ("6-5", "k_tot_soil"),
    "k_k_soil": ("6-6", "k_k_soil"),
    "k_cx_soil": ("6-6", "k_cx_soil"),
    "c_cx_soil": ("6-6", "k_k_soil/v_tr"),
    "2a_soil": ("6-6", "2a_soil"),
    "R_e_soil": ("6-6", "R_e_soil"),
    "v_tr": ("6-6", "v_tr"),
}
_OUT_OF_PLANE_SOURCES = {
    "k_by": ("6-10", "k_by"),
    "c_by": ("6-10", "c_by"),
    "k_bgamma": ("6-11", "k_bgamma"),
    "c_bgamma": ("6-11", "c_bgamma"),
    "k_l": ("6-12", "k_l"),
    "c_l": ("6-12", "c_l"),
    "k_l_tot_soil": ("6-13", "k_l_tot_soil"),
    "k_l_soil": ("6-13", "k_l_soil"),
    "c_l_soil": ("6-13", "c_l_soil"),
    "k_f_soil": ("6-14", "k_f_soil"),
    "k_M_soil": ("6-15", "k_M_soil"),
    "sigma_soil": ("6-16", "sigma_soil"),
    "RRC_soil": ("6-17", "RRC_soil"),
}
_SUMMARIES = {"in": ("6-7", "6-8", "6-9"), "out": ("6-19", "6-20", "6-21")}

# dataclass field -> (table symbol, factor); fields not listed come from the constants
_IN_PLANE_MAP = {
    "k_bx": ("k_bz", 1.0), "c_bx": ("c_bz", 1.0), "k_bz": ("k_bz", 1.0),
    "c_bz": ("c_bz", 1.0), "k_btheta": ("k_btheta", 1.0), "c_btheta": ("c_btheta", 1.0),
    "k_vr": ("k_vr", 1.0), "c_vr": ("c_vr", 1.0), "k_cx": ("k_cx_soil", 1.0),
    "k_k": ("k_k_soil", 1.0), "R_e": ("R_e_soil", 1.0), "a": ("2a_soil", 0.5),
    "k_soil": ("k_soil", 1.0),
}
_OUT_OF_PLANE_MAP = {
    "k_by": ("k_by", 1.0), "c_by": ("c_by", 1.0), "k_bgamma": ("k_bgamma", 1.0),
    "c_bgamma": ("c_bgamma", 1.0), "k_l": ("k_l", 1.0), "c_l": ("c_l", 1.0),
    "k_f": ("k_f_soil", 1.0), "k_M": ("k_M_soil", 1.0), "sigma": ("sigma_soil", 1.0),
    "k_l_soil": ("k_l_soil", 1.0), "c_l_soil": ("c_l_soil", 1.0),
}
_RRC = ("rrc", "RRC_soil")


def table_symbol_to_fields(symbol: str) -> list[tuple[str, float]]:
    """The dataclass fields a table symbol sets, with the factor: ``"k_bz"`` ->
    ``[("k_bx", 1.0), ("k_bz", 1.0)]``, ``"2a_soil"`` -> ``[("a", 0.5)]``, a field name ->
    itself, anything else -> ``[]``."""
    out = [(name, f) for mapping in (_IN_PLANE_MAP, _OUT_OF_PLANE_MAP)
           for name, (sym, f) in mapping.items() if sym == symbol]
    if symbol == _RRC[1]:
        out.append((_RRC[0], 1.0))
    if not out and symbol in _FIELDS_ALL:
        out.append((symbol, 1.0))
    return out


@dataclass(frozen=True)
class UnitReinterpretation:
    """A printed unit of the wrong dimension, replaced by the unit another table prints for
    the same number (see :func:`hlfs`)."""

    table: str
    symbol: str
    row: int
    unit_printed: str
    unit_used: str
    confirmed_by: str
    reason: str


@dataclass(frozen=True, eq=False)
class ReferenceTire:
    """The HLFS 220/70B16 reference tire of Sharifi (2020), SI units.

    Attributes
    ----------
    designation : str
    outer_diameter_m, section_width_m, rim_diameter_m : float (m)
        Section 3.2 of the study (text and ``hlfs_tire.json``).
    R_m : float (m)
        Unloaded radius, ``outer_diameter_m / 2`` (0.42 m).
    lug_count : int
        42 (Section 3.2; the study also mentions 40 = 2 x 20 in one place).
    lug_length_m, lug_width_m, lug_depth_m : float (m)
    lug_angle_rad : float (rad)
        Lug angle to the lateral axis, 34 deg.
    m_b_kg : float (kg)
        Belt mass 37.2 kg: the study's *whole tire* mass (Section 3.2), used as the belt mass
        in Eq. 6-1 to 6-6. The study's FE model itself weighs 38 kg.
    m_a_kg : float (kg)
        Rim mass 30 kg (Eq. 6-6, text).
    m_wheel_kg : float (kg)
        Tire plus rim, 67.2 kg: the mass the study uses in the lateral tests (Eq. 6-42, 6-50)
        and, calling it "the mass of the tire", in the out-of-plane translational test
        (Eq. 6-26, Table 6-10) where the belt mass 37.2 kg would be expected.
    I_by_kg_m2 : float (kg m^2)
        Belt inertia about the spin axis, 5.586 kg m^2 (Eq. 6-14, Table 6-4).
    I_bx_kg_m2 : float (kg m^2)
        Belt inertia about the longitudinal axis *as used* by the study, 5.586 kg m^2
        (Eq. 6-34, Table 6-11): the same number as ``I_by``, although a ring has
        ``I_bx ~ I_by / 2``.
    I_ay_kg_m2, I_ax_kg_m2 : float (kg m^2)
        Rim inertias. **Not given by the study**; estimated as a thin cylindrical shell of the
        rim mass, radius ``rim_diameter_m / 2`` and width ``section_width_m``:
        ``I_ay = m_a r^2``, ``I_ax = m_a (r^2/2 + w^2/12)``. Override in :meth:`params`.
    in_plane, out_of_plane : ParameterTable
        The 3 x 3 tables (see :func:`hlfs` for the source table of each symbol).
    sources : dict
        Symbol or attribute -> where its value comes from.
    unit_reinterpretations : tuple of UnitReinterpretation
    notes : tuple of str
        The study's own ambiguities that matter to a user of these numbers.
    """

    designation: str
    outer_diameter_m: float
    section_width_m: float
    rim_diameter_m: float
    R_m: float
    lug_count: int
    lug_length_m: float
    lug_width_m: float
    lug_depth_m: float
    lug_angle_rad: float
    m_b_kg: float
    m_a_kg: float
    m_wheel_kg: float
    I_by_kg_m2: float
    I_bx_kg_m2: float
    I_ay_kg_m2: float
    I_ax_kg_m2: float
    in_plane: ParameterTable
    out_of_plane: ParameterTable
    sources: dict = field(default_factory=dict)
    unit_reinterpretations: tuple = ()
    notes: tuple = ()

    @property
    def loads_N(self) -> np.ndarray:
        """Grid loads (N)."""
        return self.in_plane.loads_N

    @property
    def pressures_Pa(self) -> np.ndarray:
        """Grid pressures (Pa)."""
        return self.in_plane.pressures_Pa

    def constants(self) -> dict[str, float]:
        """Masses, inertias and the unloaded radius keyed by dataclass field name (SI)."""
        return {"m_a": self.m_a_kg, "m_b": self.m_b_kg, "I_ay": self.I_ay_kg_m2,
                "I_by": self.I_by_kg_m2, "I_ax": self.I_ax_kg_m2, "I_bx": self.I_bx_kg_m2,
                "R": self.R_m}

    def values(self, load_N: float, pressure_Pa: float, outside: str = "error",
               ground: str = "soil") -> dict[str, float]:
        """Dataclass field -> SI value at (load, pressure), before validation.

        The study's symbols map to the fields as follows: ``k_bx = k_bz``, ``c_bx = c_bz``
        (axisymmetric sidewall, Section 6.2), ``k_cx <- k_cx_soil``, ``k_k <- k_k_soil``,
        ``a = 2a_soil / 2``, ``R_e <- R_e_soil``, ``k_f <- k_f_soil``, ``k_M <- k_M_soil``,
        ``sigma <- sigma_soil``, ``rrc <- RRC_soil``, ``R = outer diameter / 2``; the soil
        springs ``k_soil``, ``k_l_soil``, ``c_l_soil`` are dropped with ``ground="rigid"``.
        ``c_soil`` (not printed) is left at its default 0, ``mu_x``, ``mu_y`` at 0.8.
        """
        if ground not in ("soil", "rigid"):
            raise ValueError(f"ground: expected 'soil' or 'rigid', got {ground!r}")
        ip = self.in_plane.at(load_N, pressure_Pa, outside=outside)
        op = self.out_of_plane.at(load_N, pressure_Pa, outside=outside)
        out = dict(self.constants())
        for name, (sym, factor) in _IN_PLANE_MAP.items():
            out[name] = ip[sym] * factor
        for name, (sym, factor) in _OUT_OF_PLANE_MAP.items():
            out[name] = op[sym] * factor
        out[_RRC[0]] = op[_RRC[1]]
        if ground == "rigid":
            out["k_soil"] = None
            out["k_l_soil"] = None
            out["c_l_soil"] = 0.0
        return out

    def field_source(self, name: str) -> str:
        """Where the value of dataclass field ``name`` comes from (for messages)."""
        for mapping in (_IN_PLANE_MAP, _OUT_OF_PLANE_MAP):
            if name in mapping:
                sym = mapping[name][0]
                return f"{sym!r} of {self.sources.get(sym, '?')}"
        if name == _RRC[0]:
            return f"{_RRC[1]!r} of {self.sources.get(_RRC[1], '?')}"
        return self.sources.get(name, "constants")

    def params(self, load_N: float, pressure_Pa: float, outside: str = "error", *,
               ground: str = "soil", **overrides) -> TireParams:
        """In-plane and out-of-plane parameters at (load, pressure), SI.

        Parameters
        ----------
        load_N : float (N)
        pressure_Pa : float (Pa)
        outside : {"error", "clamp", "extrapolate"}
            Policy outside the 3 x 3 grid (see :mod:`rigidring.tables`).
        ground : {"soil", "rigid"}
            ``"soil"`` keeps the clayey-loam springs ``k_soil``, ``k_l_soil``; ``"rigid"``
            sets them to ``None``. The tread, slip and relaxation values are the study's soil
            values in both cases (the study has no rigid-ground slip tests).
        **overrides : float
            Explicit SI values for any dataclass field (e.g. ``I_ay=1.5``, ``c_soil=500.0``).

        Raises
        ------
        ParameterError
            If a printed value (or an override) makes a dataclass invalid; the message names
            the field, the source table and symbol, and the condition.
        OutOfGridError
            Outside the grid with ``outside="error"``.
        """
        values = self.values(load_N, pressure_Pa, outside=outside, ground=ground)
        unknown = sorted(set(overrides) - set(_FIELDS_ALL))
        if unknown:
            raise ParameterError(f"{unknown}: not parameter fields; known: {sorted(_FIELDS_ALL)}")
        values.update(overrides)
        cond = OperatingCondition(float(load_N), float(pressure_Pa))
        try:
            ip = InPlaneParams(**{k: values[k] for k in _FIELDS_IN if k in values})
            op = OutOfPlaneParams(**{k: values[k] for k in _FIELDS_OUT if k in values})
            return TireParams(ip, op, cond)
        except ParameterError as exc:
            name = str(exc).split(":", 1)[0]
            src = "override" if name in overrides else self.field_source(name)
            raise ParameterError(
                f"{exc} [HLFS reference at load {load_N:g} N, pressure {pressure_Pa:g} Pa; "
                f"{name} from {src}]") from None


_FIELDS_IN = tuple(InPlaneParams.__dataclass_fields__)
_FIELDS_OUT = tuple(OutOfPlaneParams.__dataclass_fields__)
_FIELDS_ALL = frozenset(_FIELDS_IN) | frozenset(_FIELDS_OUT)


def hlfs(*, strict_units: bool = False) -> ReferenceTire:
    """The HLFS 220/70B16 reference tire on clayey loam (Sharifi 2020), SI units.

    The tables are built from the study's *detail* tables, values as printed, converted to SI;
    a value printed once for all loads is broadcast over 3, 6, 9 kN:

    ==================  ===========  =========================================================
    symbol              table        meaning
    ==================  ===========  =========================================================
    f, k_tot, k_bz,     6-2          first vertical mode (drum-cleat), total, sidewall and
    k_vr                             residual vertical stiffness
    c_bz, c_vr, c_tot   6-3          sidewall, residual and total vertical damping
    k_btheta, c_btheta  6-4          in-plane rotation (one value for all loads)
    k_soil, k_tot_soil  6-5          soil vertical stiffness and total on soil
    k_k_soil,           6-6          slip stiffness, tread stiffness, contact length,
    k_cx_soil, 2a_soil,              effective rolling radius, tread speed, tread damping
    R_e_soil, v_tr,                  (``c_cx_soil`` is printed as ``k_k_soil/v_tr``)
    c_cx_soil
    k_by, c_by          6-10         out-of-plane translation (one value for all loads)
    k_bgamma, c_bgamma  6-11         out-of-plane rotation (one value for all loads)
    k_l, c_l            6-12         lateral stiffness and damping, rigid ground
    k_l_tot_soil,       6-13         lateral on clayey loam
    k_l_soil, c_l_soil
    k_f_soil            6-14         cornering stiffness
    k_M_soil            6-15         aligning-moment stiffness
    sigma_soil          6-16         relaxation length
    RRC_soil            6-17         rolling resistance coefficient, single pass
    ==================  ===========  =========================================================

    The summary tables 6-7 to 6-9 and 6-19 to 6-21 repeat these values and sometimes disagree
    with them; those disagreements are reported by ``identify.audit``, not corrected here.

    Units printed with the wrong dimension: Table 6-11 prints ``c_bgamma`` (a rotational
    damper) in ``kN.s/m``. With ``strict_units=False`` (default) the number is kept and read
    in the unit the summary tables 6-19 to 6-21 print *for the same number*
    (``kN.m.s/rad``); each such case is listed in ``unit_reinterpretations`` and announced by
    a :class:`ReferenceDataWarning` (once per process). With ``strict_units=True`` it raises.

    Raises
    ------
    DataFileError
        If a printed unit has the wrong dimension and no summary table confirms another
        (or ``strict_units=True``), naming file, row and column.
    """
    return _hlfs_cached(bool(strict_units))


@functools.lru_cache(maxsize=2)
def _hlfs_cached(strict_units: bool) -> ReferenceTire:
    path = data_path("hlfs_rigid_ring_tables.csv")
    rows = printed_rows(path)
    desc = tire_description()
    reinterpreted: list[UnitReinterpretation] = []
    in_plane = _reference_table(path, rows, _IN_PLANE_SOURCES, _SUMMARIES["in"],
                                "HLFS in-plane (clayey loam)", strict_units, reinterpreted)
    out_of_plane = _reference_table(path, rows, _OUT_OF_PLANE_SOURCES, _SUMMARIES["out"],
                                    "HLFS out-of-plane (clayey loam)", strict_units,
                                    reinterpreted)
    for key in dict.fromkeys((r.table, r.symbol) for r in reinterpreted):
        group = [r for r in reinterpreted if (r.table, r.symbol) == key]
        r = group[0]
        warnings.warn(
            f"HLFS reference: Table {r.table} prints {r.symbol} in {r.unit_printed!r} (rows "
            f"{[g.row for g in group]}), a unit of the wrong dimension; using "
            f"{r.unit_used!r}, the unit the summary tables print for the same numbers "
            "(hlfs(strict_units=True) refuses)", ReferenceDataWarning, stacklevel=3)
    lugs = desc["lugs"]
    m_a = float(desc["rim_mass_kg"])
    r_rim = float(desc["rim_diameter_m"]) / 2.0
    width = float(desc["section_width_m"])
    sources = {s: f"Table {t}" for s, (t, _) in
               {**_IN_PLANE_SOURCES, **_OUT_OF_PLANE_SOURCES}.items()}
    sources.update({
        "m_b": "tire mass 37.2 kg, Section 3.2; used as belt mass in Eq. 6-1 to 6-6",
        "m_a": "rim mass 30 kg, text of Eq. 6-6",
        "m_wheel": "wheel mass 67.2 kg, Eq. 6-26, 6-42, 6-50",
        "I_by": "5.586 kg m^2, Eq. 6-14 (Table 6-4)",
        "I_bx": "5.586 kg m^2 as used, Eq. 6-34 (Table 6-11)",
        "I_ay": "estimate (not in the study): thin shell, I = m_a r_rim^2",
        "I_ax": "estimate (not in the study): thin shell, I = m_a (r_rim^2/2 + w^2/12)",
        "R": "outer diameter 0.840 m / 2, Section 3.2",
    })
    notes = (
        "m_b = 37.2 kg is the whole tire's mass (Section 3.2) used as the belt mass; the FE "
        "model weighs 38 kg.",
        "Eq. 6-26 (Table 6-10, out-of-plane translation) uses 67.2 kg, the tire plus rim, and "
        "calls it the tire mass; the lateral tests (Eq. 6-42, 6-50) use the same 67.2 kg as "
        "the wheel mass.",
        "I_bx is given the value of I_by (5.586 kg m^2); a thin ring has I_bx = I_by / 2.",
        "Rim inertias I_ay, I_ax are not in the study; they are estimates (see sources).",
        "Table 6-1 prints k_tot from a 6000 N ramp per its caption, the text says 3000 N.",
        "The tread (k_cx, k_k), contact length, rolling radius, cornering, aligning and "
        "relaxation values come from soil tests only.",
        *tuple(desc.get("notes", ())),
    )
    return ReferenceTire(
        designation=str(desc["designation"]),
        outer_diameter_m=float(desc["outer_diameter_m"]),
        section_width_m=width,
        rim_diameter_m=float(desc["rim_diameter_m"]),
        R_m=float(desc["outer_diameter_m"]) / 2.0,
        lug_count=int(lugs["count"]),
        lug_length_m=float(lugs["length_m"]),
        lug_width_m=float(lugs["width_m"]),
        lug_depth_m=float(lugs["depth_m"]),
        lug_angle_rad=math.radians(float(lugs["angle_to_lateral_axis_deg"])),
        m_b_kg=float(desc["tire_mass_kg"]),
        m_a_kg=m_a,
        m_wheel_kg=float(desc["wheel_mass_kg"]),
        I_by_kg_m2=float(desc["belt_inertia_about_spin_axis_kg_m2"]),
        I_bx_kg_m2=float(desc["belt_inertia_about_longitudinal_axis_kg_m2_as_used"]),
        I_ay_kg_m2=m_a * r_rim**2,
        I_ax_kg_m2=m_a * (r_rim**2 / 2.0 + width**2 / 12.0),
        in_plane=in_plane,
        out_of_plane=out_of_plane,
        sources=types.MappingProxyType(sources),
        unit_reinterpretations=tuple(reinterpreted),
        notes=notes,
    )


def _reference_table(path, rows, sources, summaries, name, strict, reinterpreted):
    loads, pressures = list(HLFS_LOADS_N), list(HLFS_PRESSURES_PA)
    values, used = {}, {}
    for symbol, (table, printed) in sources.items():
        srows = [r for r in rows if r.table == table and r.symbol == printed]
        if not srows:
            raise DataFileError(path, f"no rows for {printed!r} in Table {table}",
                                column="symbol")
        need = SYMBOLS[symbol].unit
        fixed = []
        for r in srows:
            if r.unit_si == need:
                fixed.append(r)
                continue
            confirm = [q for q in rows if q.table in summaries and q.symbol == printed
                       and q.pressure == r.pressure and q.value == r.value
                       and q.unit_si == need]
            msg = (f"{printed} (Table {table}) printed in {r.unit_printed!r} ({r.unit_si}); "
                   f"the symbol needs a unit of {need}")
            if strict or not confirm:
                raise DataFileError(path, msg + ("" if confirm else
                                                 "; no summary table confirms another unit"),
                                    row=r.row, column="unit_as_printed")
            q = confirm[0]
            reinterpreted.append(UnitReinterpretation(
                table=table, symbol=printed, row=r.row, unit_printed=r.unit_printed,
                unit_used=q.unit_printed, confirmed_by=f"Table {q.table} (row {q.row})",
                reason=msg))
            fixed.append(PrintedRow(
                table=r.table, quantity=r.quantity, symbol=r.symbol, load=r.load,
                pressure=r.pressure, value=r.value, unit_printed=q.unit_printed,
                value_si=r.value * unit(q.unit_printed).factor, unit_si=q.unit_si,
                note=r.note, row=r.row))
        values[symbol] = _grid(path, fixed, loads, pressures)
        used[symbol] = [r.row for r in srows]
    return ParameterTable(loads, pressures, values, name=name,
                          meta={"sources": {s: f"Table {t}" for s, (t, _) in sources.items()},
                                "rows": used, "file": path.name})


# ============================================================================ other files
def _read_csv(path: Path, spec: dict) -> list[dict]:
    """Read a shipped CSV by ``spec``: column -> (key, unit or 'str' or 'int', optional)."""
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        header = reader.fieldnames or []
        missing = [c for c in spec if c not in header]
        if missing:
            raise DataFileError(path, f"missing column(s) {missing}; expected {list(spec)}",
                                row=1, column=missing[0])
        out = []
        for i, rec in enumerate(reader, start=2):
            item = {}
            for col, (key, kind, optional) in spec.items():
                text = (rec[col] or "").strip()
                if kind == "str":
                    item[key] = text
                elif optional and text == "":
                    item[key] = None
                elif kind == "int":
                    try:
                        item[key] = int(text)
                    except ValueError:
                        raise DataFileError(path, f"expected an integer, got {text!r}", row=i,
                                            column=col) from None
                else:
                    item[key] = _number(path, i, col, text) * unit(kind).factor
            out.append(item)
    if not out:
        raise DataFileError(path, "no data rows", row=2)
    return out


def tire_materials(path: str | Path | None = None) -> list[dict]:
    """FE tire material cards (Tables 3-1 to 3-4), SI: ``density_kg_per_m3``, ``C10_Pa``,
    ``C01_Pa``, ``poisson_1``, ``parent_E_Pa``, ``layer1_G_Pa``, ``E_Pa``, ``yield_Pa``, ...;
    ``None`` where the card has no such constant."""
    path = Path(path) if path is not None else data_path("hlfs_tire_materials.csv")
    spec = {
        "component": ("component", "str", False),
        "material_id": ("material_id", "int", False),
        "element_kind": ("element_kind", "str", False),
        "material_model": ("material_model", "str", False),
        "density_kg_m3": ("density_kg_per_m3", "kg_per_m3", False),
        "C10_MPa": ("C10_Pa", "MPa", True), "C01_MPa": ("C01_Pa", "MPa", True),
        "poisson": ("poisson_1", "1", True),
        "parent_E_MPa": ("parent_E_Pa", "MPa", True),
        "parent_poisson": ("parent_poisson_1", "1", True),
        "layer1_E_MPa": ("layer1_E_Pa", "MPa", True),
        "layer1_G_MPa": ("layer1_G_Pa", "MPa", True),
        "layer1_fibre_angle_deg": ("layer1_fibre_angle_rad", "deg", True),
        "layer2_E_MPa": ("layer2_E_Pa", "MPa", True),
        "layer2_G_MPa": ("layer2_G_Pa", "MPa", True),
        "layer2_fibre_angle_deg": ("layer2_fibre_angle_rad", "deg", True),
        "E_GPa": ("E_Pa", "GPa", True), "yield_MPa": ("yield_Pa", "MPa", True),
    }
    return _read_csv(path, spec)


def validation_measured(path: str | Path | None = None) -> list[dict]:
    """Measured tire stiffnesses and first mode beside the study's simulated values, SI:
    ``test, pressure_Pa, load_N, applied_load_N`` (``None`` for a ramp; ``applied_load``
    keeps the text), ``quantity, measured_si, simulated_si, unit_si, note``."""
    path = Path(path) if path is not None else data_path("hlfs_tire_validation_measured.csv")
    spec = {c: (c, "str", False) for c in ("test", "inflation_kPa", "vertical_load_N",
                                            "applied_load_N", "quantity", "measured",
                                            "reference_study_simulated", "unit", "note")}
    out = []
    for i, raw in enumerate(_read_csv(path, spec), start=2):
        try:
            u = unit(raw["unit"])
        except UnitError as exc:
            raise DataFileError(path, str(exc), row=i, column="unit") from None

        def num(col, factor=1.0, text=None):
            t = raw[col] if text is None else text
            return None if t == "" else _number(path, i, col, t) * factor

        applied = raw["applied_load_N"]
        out.append({
            "test": raw["test"], "pressure_Pa": num("inflation_kPa", 1e3),
            "load_N": num("vertical_load_N"),
            "applied_load_N": None if not _is_number(applied) else num("applied_load_N"),
            "applied_load": applied, "quantity": raw["quantity"],
            "measured_si": num("measured", u.factor),
            "simulated_si": num("reference_study_simulated", u.factor),
            "unit_si": u.si, "note": raw["note"],
        })
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def soil_cards(path: str | Path | None = None) -> dict[str, dict]:
    """SPH soil material cards (Table 4-1) by soil name, SI: ``tangent_modulus_Pa``,
    ``bulk_modulus_Pa``, ``shear_modulus_Pa``, ``yield_stress_Pa``, ``density_kg_per_m3``."""
    path = Path(path) if path is not None else data_path("soil_sph_material_cards.csv")
    spec = {"soil": ("soil", "str", False),
            "tangent_modulus_Et_MPa": ("tangent_modulus_Pa", "MPa", False),
            "bulk_modulus_C1_MPa": ("bulk_modulus_Pa", "MPa", False),
            "shear_modulus_G_MPa": ("shear_modulus_Pa", "MPa", False),
            "yield_stress_MPa": ("yield_stress_Pa", "MPa", False),
            "density_kg_m3": ("density_kg_per_m3", "kg_per_m3", False)}
    return {r["soil"]: r for r in _read_csv(path, spec)}


def soil_targets(path: str | Path | None = None) -> list[dict]:
    """Soil calibration targets, SI: ``soil, quantity, value_si, unit_si, source``
    (``source`` says MEASURED, theory or the study's simulation)."""
    path = Path(path) if path is not None else data_path("soil_calibration_targets.csv")
    spec = {c: (c, "str", False) for c in ("soil", "quantity", "value", "unit", "source")}
    out = []
    for i, raw in enumerate(_read_csv(path, spec), start=2):
        try:
            u = unit(raw["unit"])
        except UnitError as exc:
            raise DataFileError(path, str(exc), row=i, column="unit") from None
        out.append({"soil": raw["soil"], "quantity": raw["quantity"],
                    "value_si": _number(path, i, "value", raw["value"]) * u.factor,
                    "unit_si": u.si, "source": raw["source"]})
    return out


def stress_at_depth(path: str | Path | None = None) -> list[dict]:
    """Maximum soil stress under the tire at depth (Tables 5-1, 5-2), SI: ``soil, depth_m,
    speed_m_per_s, load_N, pressure_Pa, max_stress_Pa, source``."""
    path = Path(path) if path is not None else data_path("soil_stress_at_depth.csv")
    spec = {"soil": ("soil", "str", False), "depth_mm": ("depth_m", "mm", False),
            "tire_speed_m_s": ("speed_m_per_s", "m_per_s", False),
            "vertical_load_N": ("load_N", "N", False),
            "inflation_kPa": ("pressure_Pa", "kPa", False),
            "max_stress_kPa": ("max_stress_Pa", "kPa", False),
            "source": ("source", "str", False)}
    return _read_csv(path, spec)


def multipass_rrc(path: str | Path | None = None) -> list[dict]:
    """Multi-pass rolling resistance (passes 1 and 2), SI: ``load_N, pressure_Pa, pass,
    rrc_simulated_1`` (the study's simulation), ``rrc_measured_1``."""
    path = Path(path) if path is not None else data_path("multipass_rrc_measured.csv")
    spec = {"load_N": ("load_N", "N", False), "pressure_kPa": ("pressure_Pa", "kPa", False),
            "pass": ("pass", "int", False),
            "rrc_simulated_reference_study": ("rrc_simulated_1", "1", False),
            "rrc_measured": ("rrc_measured_1", "1", False)}
    return _read_csv(path, spec)


def sidewall_nodal_damping(path: str | Path | None = None) -> list[dict]:
    """Mass-proportional nodal damping of the FE tire (Table 3-5), SI: ``pressure_Pa``,
    ``alpha_drum_5p55_per_s``, ``alpha_drum_11p1_per_s`` (alpha = 2 zeta omega, 1/s, at drum
    speeds 5.55 and 11.1 rad/s), ``note``."""
    path = Path(path) if path is not None else data_path("hlfs_sidewall_nodal_damping.csv")
    spec = {"inflation_kPa": ("pressure_Pa", "kPa", False),
            "alpha_at_drum_5p55_rad_s": ("alpha_drum_5p55_per_s", "per_s", False),
            "alpha_at_drum_11p1_rad_s": ("alpha_drum_11p1_per_s", "per_s", False),
            "note": ("note", "str", False)}
    return _read_csv(path, spec)

"""Parameter tables: values of named symbols over a grid of (vertical load, inflation pressure).

A :class:`ParameterTable` holds, for each symbol of :data:`rigidring.params.SYMBOLS` (or a
symbol given an explicit SI unit), a 2-D array of SI values on the tensor grid
``loads_N x pressures_Pa``.

Interpolation
-------------
* ``method="linear"`` (default): **bilinear** in (load, pressure). At a grid node the stored
  value is returned exactly; inside a cell the value is
  ``(1-t)(1-s) V00 + t(1-s) V10 + (1-t)s V01 + ts V11`` with ``t``, ``s`` the fractional
  positions along load and pressure. Bilinear interpolation reproduces any function
  ``alpha + beta load + gamma pressure + delta load pressure`` exactly.
* ``method="pchip"``: tensor-product monotone piecewise-cubic Hermite interpolation
  (Fritsch & Carlson 1980, via :class:`scipy.interpolate.PchipInterpolator`), first along
  pressure for each load, then along load. Exact at nodes, C1, no overshoot between nodes.

Outside the grid
----------------
``outside="error"`` (default) raises :class:`OutOfGridError` naming the query and the grid
ranges. ``outside="clamp"`` moves the query to the nearest grid edge; ``outside="extrapolate"``
extends the edge cell's interpolant (linear extrapolation for ``"linear"``). Both warn
(:class:`OutOfGridWarning`). A query within ``1e-9`` of the axis span of an edge counts as on
the edge (so that ``193 kPa`` converted to Pa matches the node ``193000 Pa``).

File formats
------------
CSV (wide form): one row per grid node, first the axis columns ``load_N`` and ``pressure_Pa``
(any unit token of the right dimension is accepted: ``load_kN``, ``pressure_kPa``), then one
column ``<symbol>_<unittoken>`` per symbol (``k_bz_N_per_m``; ``k_bz_kN_per_m`` is accepted and
converted). Every (load, pressure) node of the tensor grid must appear exactly once.
Written files use SI tokens and ``repr`` floats, so a round trip is exact.

JSON::

    {"format": "rigidring-table/1", "name": "...", "meta": {...},
     "loads_N": [...], "pressures_Pa": [...],
     "values": {"k_bz_N_per_m": [[v(load0, p0), v(load0, p1), ...], ...], ...}}

with units in the keys (``loads_kN``, ``pressures_kPa``, ``k_bz_kN_per_m`` are accepted).

References
----------
Fritsch, F.N., Carlson, R.E. (1980). Monotone piecewise cubic interpolation. SIAM J. Numer.
Anal. 17(2), 238-246.
"""

from __future__ import annotations

import csv
import json
import math
import warnings
from collections.abc import Mapping
from dataclasses import MISSING, fields as dc_fields
from pathlib import Path

import numpy as np

from ._io import atomic_write, read_json_object
from .errors import DataFileError
from .params import (SYMBOLS, InPlaneParams, OperatingCondition, OutOfPlaneParams,
                     ParameterError, TireParams)
from .units import UnitError, split_column, unit

__all__ = [
    "ParameterTable",
    "OutOfGridError",
    "OutOfGridWarning",
    "TableError",
    "in_plane_from_values",
    "out_of_plane_from_values",
    "params_from_values",
    "TABLE_FORMAT",
]

TABLE_FORMAT = "rigidring-table/1"
_OUTSIDE = ("error", "clamp", "extrapolate")
_METHODS = ("linear", "pchip")
# A query this close to an edge (relative to the axis span) is on the edge.
_EDGE_RTOL = 1e-9


class TableError(ValueError):
    """A parameter table is malformed (axes, shapes, values, symbols or units)."""


class OutOfGridError(ValueError):
    """A query lies outside the table's grid and the policy is ``outside="error"``."""


class OutOfGridWarning(UserWarning):
    """A query outside the grid was clamped or extrapolated."""


def _axis(name: str, values) -> np.ndarray:
    arr = np.array(values, dtype=float).reshape(-1) if np.ndim(values) <= 1 else None
    if arr is None:
        raise TableError(f"{name}: expected a 1-D array, got shape {np.shape(values)}")
    if arr.size == 0:
        raise TableError(f"{name}: the axis is empty")
    if not np.all(np.isfinite(arr)):
        raise TableError(f"{name}: axis values must be finite, got {arr.tolist()}")
    if np.any(np.diff(arr) <= 0):
        raise TableError(f"{name}: axis must be strictly increasing, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def _si_unit_of(symbol: str, units: Mapping[str, str] | None) -> str:
    if units and symbol in units:
        token = units[symbol]
        try:
            u = unit(token)
        except UnitError as exc:
            raise TableError(f"{symbol}: {exc}") from None
        if u.token != u.si:
            raise TableError(
                f"{symbol}: units= must give the SI token (values are SI inside), got "
                f"{token!r}; use {u.si!r} and convert the values"
            )
        return u.token
    if symbol in SYMBOLS:
        return SYMBOLS[symbol].unit
    raise TableError(
        f"unknown symbol {symbol!r}: not in rigidring.params.SYMBOLS; give its SI unit "
        f"through units={{{symbol!r}: '<token>'}}"
    )


class ParameterTable:
    """Values of named symbols over a (vertical load, inflation pressure) grid, SI inside.

    Parameters
    ----------
    loads_N : array_like (N)
        Strictly increasing vertical loads of the grid.
    pressures_Pa : array_like (Pa)
        Strictly increasing inflation pressures of the grid.
    values : dict of str to array_like, shape (n_load, n_pressure)
        SI values of each symbol at each node; ``values[s][i, j]`` is at
        ``(loads_N[i], pressures_Pa[j])``. Must be finite.
    name : str
        A label used in messages and files.
    meta : dict, optional
        Free-form provenance (JSON-serialisable), e.g. the source table of each symbol.
    units : dict of str to str, optional
        SI unit token of symbols not in :data:`~rigidring.params.SYMBOLS` (or an explicit
        override for one that is). Default: the SYMBOLS unit.
    method : {"linear", "pchip"}
        Default interpolation between nodes (see the module docstring). ``"linear"`` is
        vectorised; ``"pchip"`` builds one interpolant per query point along the load axis
        (fine for thousands of points, slow for millions).

    Notes
    -----
    Two tables are equal (``==``) when their axes, units and values are equal; ``name``,
    ``meta`` and ``method`` are not compared. Node arrays are read-only.

    Raises
    ------
    TableError
        On a non-increasing or non-finite axis, a wrong shape, a non-finite value, an unknown
        symbol without a unit, or a non-SI unit token.

    Examples
    --------
    >>> t = ParameterTable([3000.0, 9000.0], [1e5, 3e5],
    ...                    {"k_bz": [[1e6, 2e6], [3e6, 4e6]]})
    >>> t.value("k_bz", 6000.0, 2e5)
    2500000.0
    """

    def __init__(self, loads_N, pressures_Pa, values: Mapping[str, object], name: str = "",
                 meta: dict | None = None, *, units: Mapping[str, str] | None = None,
                 method: str = "linear"):
        self._loads = _axis("loads_N", loads_N)
        self._pressures = _axis("pressures_Pa", pressures_Pa)
        if method not in _METHODS:
            raise TableError(f"method: expected one of {_METHODS}, got {method!r}")
        if not isinstance(values, Mapping) or not values:
            raise TableError("values: expected a non-empty dict of symbol to 2-D array")
        shape = (self._loads.size, self._pressures.size)
        self._values: dict[str, np.ndarray] = {}
        self._units: dict[str, str] = {}
        for symbol, v in values.items():
            if not isinstance(symbol, str) or not symbol:
                raise TableError(f"values: symbol names must be non-empty strings, got {symbol!r}")
            self._units[symbol] = _si_unit_of(symbol, units)
            try:
                arr = np.array(v, dtype=float)
            except (TypeError, ValueError):
                raise TableError(f"{symbol}: values must be numbers, got {v!r}") from None
            if arr.shape != shape:
                raise TableError(
                    f"{symbol}: expected shape (n_load, n_pressure) = {shape}, got {arr.shape}"
                )
            bad = np.argwhere(~np.isfinite(arr))
            if bad.size:
                i, j = bad[0]
                raise TableError(
                    f"{symbol}: value at load {self._loads[i]!r} N, pressure "
                    f"{self._pressures[j]!r} Pa is not finite ({arr[i, j]!r})"
                )
            arr.setflags(write=False)
            self._values[symbol] = arr
        if units:
            extra = sorted(set(units) - set(self._values))
            if extra:
                raise TableError(f"units= names symbols with no values: {extra}")
        self.name = str(name)
        self.meta = dict(meta or {})
        self.method = method

    # ------------------------------------------------------------------ properties
    @property
    def loads_N(self) -> np.ndarray:
        """Grid loads (N), read-only."""
        return self._loads

    @property
    def pressures_Pa(self) -> np.ndarray:
        """Grid pressures (Pa), read-only."""
        return self._pressures

    @property
    def symbols(self) -> tuple[str, ...]:
        """Symbols held, in insertion order."""
        return tuple(self._values)

    @property
    def units(self) -> dict[str, str]:
        """SI unit token of each symbol."""
        return dict(self._units)

    def grid(self, symbol: str) -> np.ndarray:
        """The node values of ``symbol`` (SI), shape (n_load, n_pressure), read-only."""
        return self._values[self._known(symbol)]

    def __contains__(self, symbol: object) -> bool:
        return symbol in self._values

    def __repr__(self) -> str:
        return (f"ParameterTable(name={self.name!r}, loads_N={self._loads.tolist()}, "
                f"pressures_Pa={self._pressures.tolist()}, symbols={list(self._values)})")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ParameterTable):
            return NotImplemented
        return (np.array_equal(self._loads, other._loads)
                and np.array_equal(self._pressures, other._pressures)
                and self._units == other._units
                and all(np.array_equal(v, other._values[k]) for k, v in self._values.items()))

    __hash__ = None  # type: ignore[assignment]

    def _known(self, symbol: str) -> str:
        if symbol not in self._values:
            raise KeyError(f"table {self.name!r} has no symbol {symbol!r}; it holds "
                           f"{list(self._values)}")
        return symbol

    # ------------------------------------------------------------------ queries
    def _prepare(self, load_N, pressure_Pa, outside: str):
        if outside not in _OUTSIDE:
            raise ValueError(f"outside: expected one of {_OUTSIDE}, got {outside!r}")
        q_load = np.asarray(load_N, dtype=float)
        q_pres = np.asarray(pressure_Pa, dtype=float)
        if not (np.all(np.isfinite(q_load)) and np.all(np.isfinite(q_pres))):
            raise ValueError(f"query must be finite: load {load_N!r} N, pressure "
                             f"{pressure_Pa!r} Pa")
        q_load, q_pres = np.broadcast_arrays(q_load, q_pres)
        q_load = _snap(q_load, self._loads)
        q_pres = _snap(q_pres, self._pressures)
        out_l = (q_load < self._loads[0]) | (q_load > self._loads[-1])
        out_p = (q_pres < self._pressures[0]) | (q_pres > self._pressures[-1])
        out = out_l | out_p
        if np.any(out):
            k = int(np.flatnonzero(out.reshape(-1))[0])
            ql, qp = q_load.reshape(-1)[k], q_pres.reshape(-1)[k]
            n = int(out.sum())
            msg = (
                f"table {self.name!r}: query load {ql:g} N, pressure {qp:g} Pa "
                f"({n} of {out.size} point(s) outside) is outside the grid: load "
                f"{self._loads[0]:g}..{self._loads[-1]:g} N, pressure "
                f"{self._pressures[0]:g}..{self._pressures[-1]:g} Pa"
            )
            if outside == "error":
                raise OutOfGridError(msg + "; pass outside='clamp' or 'extrapolate' to allow it")
            done = {"clamp": "clamped to the grid edge",
                    "extrapolate": "extrapolated from the edge cell"}[outside]
            warnings.warn(f"{msg}; {done}", OutOfGridWarning, stacklevel=3)
            if outside == "clamp":
                q_load = np.clip(q_load, self._loads[0], self._loads[-1])
                q_pres = np.clip(q_pres, self._pressures[0], self._pressures[-1])
        return q_load, q_pres

    def _interp(self, symbol: str, q_load, q_pres, method: str) -> np.ndarray:
        grid = self._values[symbol]
        if method == "linear":
            return _bilinear(self._loads, self._pressures, grid, q_load, q_pres)
        return _pchip2(self._loads, self._pressures, grid, q_load, q_pres)

    def value(self, symbol: str, load_N, pressure_Pa, outside: str = "error",
              method: str | None = None):
        """Value of one symbol (SI) at (load, pressure); arrays broadcast.

        Parameters
        ----------
        symbol : str
            A symbol of the table.
        load_N : float or array_like (N)
        pressure_Pa : float or array_like (Pa)
        outside : {"error", "clamp", "extrapolate"}
            Policy for queries outside the grid (see the module docstring).
        method : {"linear", "pchip"}, optional
            Interpolation; default the table's ``method``.

        Returns
        -------
        float or numpy.ndarray
            A float for scalar queries, else an array of the broadcast shape.

        Raises
        ------
        OutOfGridError
            If a query is outside the grid and ``outside="error"``.
        KeyError
            If the table has no such symbol.
        """
        method = self._method(method)
        self._known(symbol)
        q_load, q_pres = self._prepare(load_N, pressure_Pa, outside)
        out = self._interp(symbol, q_load, q_pres, method)
        return float(out) if out.ndim == 0 else out

    def at(self, load_N, pressure_Pa, outside: str = "error",
           method: str | None = None) -> dict:
        """Values of every symbol (SI) at (load, pressure): ``{symbol: float or array}``.

        See :meth:`value` for the arguments.
        """
        method = self._method(method)
        q_load, q_pres = self._prepare(load_N, pressure_Pa, outside)
        result = {}
        for symbol in self._values:
            out = self._interp(symbol, q_load, q_pres, method)
            result[symbol] = float(out) if out.ndim == 0 else out
        return result

    def _method(self, method: str | None) -> str:
        method = self.method if method is None else method
        if method not in _METHODS:
            raise ValueError(f"method: expected one of {_METHODS}, got {method!r}")
        return method

    # ------------------------------------------------------------------ building params
    def _merged(self, load_N, pressure_Pa, constants, outside) -> dict:
        vals = self.at(float(load_N), float(pressure_Pa), outside=outside)
        constants = dict(constants or {})
        both = sorted(set(vals) & set(constants))
        if both:
            raise ParameterError(
                f"{both}: given both by table {self.name!r} and by constants; give each once"
            )
        return {**vals, **constants}

    def in_plane(self, load_N: float, pressure_Pa: float, constants: Mapping | None = None,
                 outside: str = "error") -> InPlaneParams:
        """:class:`~rigidring.params.InPlaneParams` from the table at (load, pressure) plus
        ``constants`` (SI, keyed by field name, e.g. ``{"m_a": 30.0, ...}``). Table symbols
        that are dataclass fields are used under their own name."""
        return in_plane_from_values(self._merged(load_N, pressure_Pa, constants, outside),
                                    source=self.name)

    def out_of_plane(self, load_N: float, pressure_Pa: float,
                     constants: Mapping | None = None,
                     outside: str = "error") -> OutOfPlaneParams:
        """:class:`~rigidring.params.OutOfPlaneParams`, as :meth:`in_plane`."""
        return out_of_plane_from_values(self._merged(load_N, pressure_Pa, constants, outside),
                                        source=self.name)

    def params(self, load_N: float, pressure_Pa: float, constants: Mapping | None = None,
               outside: str = "error") -> TireParams:
        """Both parameter sets at (load, pressure) as :class:`~rigidring.params.TireParams`.

        Parameters
        ----------
        load_N : float (N)
        pressure_Pa : float (Pa)
        constants : dict, optional
            SI values of the fields the table does not hold (masses, inertias, radii),
            keyed by dataclass field name.
        outside : {"error", "clamp", "extrapolate"}

        Raises
        ------
        ParameterError
            If a field is missing, given twice, or invalid (the message names it).
        """
        values = self._merged(load_N, pressure_Pa, constants, outside)
        return params_from_values(values, condition=OperatingCondition(float(load_N),
                                                                       float(pressure_Pa)),
                                  source=self.name)

    # ------------------------------------------------------------------ CSV
    def write_csv(self, path) -> None:
        """Write the wide-form CSV (SI tokens, ``repr`` floats) atomically."""
        header = ["load_N", "pressure_Pa"] + [f"{s}_{self._units[s]}" for s in self._values]
        rows = []
        for i, load in enumerate(self._loads):
            for j, pres in enumerate(self._pressures):
                rows.append([repr(float(load)), repr(float(pres))]
                            + [repr(float(self._values[s][i, j])) for s in self._values])

        def emit(fh):
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(header)
            w.writerows(rows)

        atomic_write(path, emit, newline="")

    @classmethod
    def read_csv(cls, path, *, name: str | None = None, method: str = "linear"
                 ) -> "ParameterTable":
        """Read a wide-form CSV table (see the module docstring).

        Raises
        ------
        DataFileError
            Naming file, row and column, on: an empty file, a missing axis column, a column
            without a known unit, a unit of the wrong dimension, a ragged row, a non-number,
            NaN or inf, a duplicate or missing grid node.
        """
        path = Path(path)
        with open(path, newline="", encoding="utf-8-sig") as fh:
            lines = list(csv.reader(fh))
        while lines and not any(c.strip() for c in lines[-1]):
            lines.pop()
        if not lines:
            raise DataFileError(path, "empty file; expected a header row 'load_N,pressure_Pa,"
                                "<symbol>_<unit>,...'", row=1)
        header = [h.strip() for h in lines[0]]
        if len(set(header)) != len(header):
            dup = next(h for h in header if header.count(h) > 1)
            raise DataFileError(path, "duplicate column", row=1, column=dup)
        axis_cols: dict[str, tuple[int, float]] = {}
        sym_cols: list[tuple[int, str, float, str]] = []
        for k, col in enumerate(header):
            try:
                base, token = split_column(col)
            except UnitError as exc:
                raise DataFileError(path, str(exc), row=1, column=col) from None
            u = unit(token)
            if base in ("load", "pressure"):
                need = "N" if base == "load" else "Pa"
                if u.si != need:
                    raise DataFileError(path, f"unit {token!r} is not a {base} unit; expected "
                                        f"a unit of {need} (e.g. {base}_{need})", row=1,
                                        column=col)
                if base in axis_cols:
                    raise DataFileError(path, f"second {base} column", row=1, column=col)
                axis_cols[base] = (k, u.factor)
            else:
                if base in SYMBOLS and SYMBOLS[base].unit != u.si:
                    raise DataFileError(
                        path, f"unit {token!r} ({u.si}) has the wrong dimension for {base!r}; "
                        f"expected a unit of {SYMBOLS[base].unit}", row=1, column=col)
                if any(s == base for _, s, _, _ in sym_cols):
                    raise DataFileError(path, f"symbol {base!r} appears twice", row=1,
                                        column=col)
                sym_cols.append((k, base, u.factor, u.si))
        for base, need in (("load", "load_N"), ("pressure", "pressure_Pa")):
            if base not in axis_cols:
                raise DataFileError(path, f"missing column {need!r} (or {base}_<unit>)", row=1,
                                    column=need)
        if not sym_cols:
            raise DataFileError(path, "no symbol columns after the axis columns", row=1)
        nodes: dict[tuple[float, float], tuple[int, list[float]]] = {}
        for r, line in enumerate(lines[1:], start=2):
            if not any(c.strip() for c in line):
                raise DataFileError(path, "blank line inside the table", row=r)
            if len(line) != len(header):
                raise DataFileError(path, f"ragged row: {len(line)} fields, header has "
                                    f"{len(header)}", row=r)
            kl, fl = axis_cols["load"]
            kp, fp = axis_cols["pressure"]
            load = _csv_number(path, r, header[kl], line[kl]) * fl
            pres = _csv_number(path, r, header[kp], line[kp]) * fp
            vals = [_csv_number(path, r, header[k], line[k]) * f for k, _, f, _ in sym_cols]
            if (load, pres) in nodes:
                raise DataFileError(path, f"duplicate grid node load {load:g} N, pressure "
                                    f"{pres:g} Pa (first at row {nodes[(load, pres)][0]})",
                                    row=r)
            nodes[(load, pres)] = (r, vals)
        if not nodes:
            raise DataFileError(path, "no data rows", row=2)
        loads = sorted({n[0] for n in nodes})
        pressures = sorted({n[1] for n in nodes})
        arrays = {s: np.empty((len(loads), len(pressures))) for _, s, _, _ in sym_cols}
        for i, load in enumerate(loads):
            for j, pres in enumerate(pressures):
                if (load, pres) not in nodes:
                    raise DataFileError(path, f"missing grid node load {load:g} N, pressure "
                                        f"{pres:g} Pa: every load must appear with every "
                                        "pressure", row=len(lines) + 1, column=header[kl])
                vals = nodes[(load, pres)][1]
                for m, (_, s, _, _) in enumerate(sym_cols):
                    arrays[s][i, j] = vals[m]
        units = {s: si for _, s, _, si in sym_cols}
        return cls(loads, pressures, arrays, name=path.stem if name is None else name,
                   units=units, method=method)

    # ------------------------------------------------------------------ JSON
    def to_json_dict(self) -> dict:
        """The JSON form (see the module docstring)."""
        return {
            "format": TABLE_FORMAT,
            "name": self.name,
            "meta": self.meta,
            "method": self.method,
            "loads_N": [float(x) for x in self._loads],
            "pressures_Pa": [float(x) for x in self._pressures],
            "values": {f"{s}_{self._units[s]}": self._values[s].tolist() for s in self._values},
        }

    def write_json(self, path) -> None:
        """Write the JSON form atomically (floats as ``repr``, so a round trip is exact)."""
        text = json.dumps(self.to_json_dict(), indent=1, allow_nan=False)
        atomic_write(path, lambda fh: fh.write(text + "\n"), newline="")

    @classmethod
    def read_json(cls, path) -> "ParameterTable":
        """Read the JSON form.

        Raises
        ------
        DataFileError
            Naming file and key (as ``column``) on a wrong format, a missing key, a unit of
            the wrong dimension, an unknown unit, a non-number, NaN or a wrong shape. JSON
            has no rows: ``row`` is the index along the load axis where known.
        """
        path = Path(path)
        doc = read_json_object(path)
        if doc.get("format") != TABLE_FORMAT:
            raise DataFileError(path, f"expected format {TABLE_FORMAT!r}, got "
                                f"{doc.get('format')!r}", column="format")
        axes = {}
        for base, need in (("loads", "N"), ("pressures", "Pa")):
            keys = [k for k in doc if k.startswith(base + "_")]
            if len(keys) != 1:
                raise DataFileError(path, f"expected exactly one key '{base}_<unit>' (e.g. "
                                    f"'{base}_{need}'), found {keys}", column=f"{base}_{need}")
            key = keys[0]
            u = _json_unit(path, key, key[len(base) + 1:], need)
            axes[base] = [_json_number(path, key, x, row=i) * u.factor
                          for i, x in enumerate(_json_list(path, key, doc[key]))]
        values = doc.get("values")
        if not isinstance(values, dict) or not values:
            raise DataFileError(path, "missing or empty 'values' object", column="values")
        arrays, units = {}, {}
        n_l, n_p = len(axes["loads"]), len(axes["pressures"])
        for key, rows in values.items():
            try:
                base, token = split_column(key)
            except UnitError as exc:
                raise DataFileError(path, str(exc), column=key) from None
            need = SYMBOLS[base].unit if base in SYMBOLS else None
            u = _json_unit(path, key, token, need)
            rows = _json_list(path, key, rows)
            if len(rows) != n_l:
                raise DataFileError(path, f"expected {n_l} rows (one per load), got {len(rows)}",
                                    column=key)
            arr = np.empty((n_l, n_p))
            for i, row in enumerate(rows):
                row = _json_list(path, key, row, row=i)
                if len(row) != n_p:
                    raise DataFileError(path, f"expected {n_p} values (one per pressure), got "
                                        f"{len(row)}", row=i, column=key)
                for j, x in enumerate(row):
                    arr[i, j] = _json_number(path, key, x, row=i) * u.factor
            arrays[base] = arr
            units[base] = u.si
        meta = doc.get("meta") or {}
        try:
            return cls(axes["loads"], axes["pressures"], arrays, name=doc.get("name", path.stem),
                       meta=meta, units=units, method=doc.get("method", "linear"))
        except TableError as exc:
            raise DataFileError(path, str(exc)) from None

    # ------------------------------------------------------------------ display
    def describe(self) -> list[dict]:
        """One dict per symbol: ``symbol``, ``unit`` (SI), ``meaning``, ``values`` (nested
        list, rows = loads), for printing or JSON."""
        out = []
        for s, arr in self._values.items():
            out.append({"symbol": s, "unit": self._units[s],
                        "meaning": SYMBOLS[s].meaning if s in SYMBOLS else "",
                        "source": self.meta.get("sources", {}).get(s, ""),
                        "values": arr.tolist()})
        return out


# ---------------------------------------------------------------------- interpolation kernels
def _snap(q: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Move queries within ``_EDGE_RTOL`` of the axis span onto the nearest edge."""
    span = axis[-1] - axis[0]
    tol = _EDGE_RTOL * (span if span > 0 else max(abs(axis[0]), 1.0))
    q = np.where(np.abs(q - axis[0]) <= tol, axis[0], q)
    return np.where(np.abs(q - axis[-1]) <= tol, axis[-1], q)


def _cell(axis: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell index ``i`` and fractional position ``t`` of each query (edge cells extended)."""
    n = axis.size
    if n == 1:
        return np.zeros(q.shape, dtype=int), np.zeros(q.shape)
    i = np.clip(np.searchsorted(axis, q, side="right") - 1, 0, n - 2)
    t = (q - axis[i]) / (axis[i + 1] - axis[i])
    return i, t


def _bilinear(loads, pressures, grid, q_load, q_pres) -> np.ndarray:
    """Bilinear interpolation (linear extrapolation outside) of ``grid`` at the queries."""
    i, t = _cell(loads, q_load)
    j, s = _cell(pressures, q_pres)
    i1 = np.minimum(i + 1, loads.size - 1)
    j1 = np.minimum(j + 1, pressures.size - 1)
    v00, v10 = grid[i, j], grid[i1, j]
    v01, v11 = grid[i, j1], grid[i1, j1]
    # Written so that t = 0 or 1 (and s = 0 or 1) returns a node value exactly.
    a = np.where(t == 0, v00, np.where(t == 1, v10, (1 - t) * v00 + t * v10))
    b = np.where(t == 0, v01, np.where(t == 1, v11, (1 - t) * v01 + t * v11))
    return np.where(s == 0, a, np.where(s == 1, b, (1 - s) * a + s * b))


def _pchip2(loads, pressures, grid, q_load, q_pres) -> np.ndarray:
    """Tensor-product PCHIP: along pressure for each load row, then along load."""
    from scipy.interpolate import PchipInterpolator

    flat_l, flat_p = q_load.reshape(-1), q_pres.reshape(-1)
    if pressures.size > 1:
        rows = PchipInterpolator(pressures, grid, axis=1, extrapolate=True)(flat_p)
    else:
        rows = np.repeat(grid[:, :1], flat_p.size, axis=1)
    # rows[i, k] = value at (loads[i], q_pres[k])
    if loads.size > 1:
        out = np.empty(flat_l.size)
        for k in range(flat_l.size):
            out[k] = PchipInterpolator(loads, rows[:, k], extrapolate=True)(flat_l[k])
    else:
        out = rows[0].copy()
    return out.reshape(q_load.shape)


# ---------------------------------------------------------------------- dataclass builders
def _build(cls, values: Mapping, source: str):
    names = [f.name for f in dc_fields(cls)]
    required = [f.name for f in dc_fields(cls) if f.default is MISSING]
    missing = [n for n in required if n not in values]
    if missing:
        where = f" (table {source!r})" if source else ""
        raise ParameterError(
            f"{missing}: missing for {cls.__name__}{where}; give them in the table or as "
            "constants (SI, keyed by field name)"
        )
    kwargs = {}
    for n in names:
        if n in values:
            v = values[n]
            kwargs[n] = float(v) if isinstance(v, (np.floating, np.integer)) else v
    return cls(**kwargs)


def in_plane_from_values(values: Mapping, *, source: str = "") -> InPlaneParams:
    """:class:`InPlaneParams` from a mapping of field name to SI value (extra keys ignored).

    Raises
    ------
    ParameterError
        Naming the missing or invalid field.
    """
    return _build(InPlaneParams, values, source)


def out_of_plane_from_values(values: Mapping, *, source: str = "") -> OutOfPlaneParams:
    """:class:`OutOfPlaneParams` from a mapping of field name to SI value (extra keys
    ignored)."""
    return _build(OutOfPlaneParams, values, source)


def params_from_values(values: Mapping, *, condition: OperatingCondition | None = None,
                       source: str = "") -> TireParams:
    """:class:`TireParams` (both sets) from one mapping of field name to SI value."""
    return TireParams(in_plane_from_values(values, source=source),
                      out_of_plane_from_values(values, source=source), condition)


# ---------------------------------------------------------------------- file helpers
def _csv_number(path, row: int, column: str, text: str) -> float:
    s = text.strip()
    try:
        value = float(s)
    except ValueError:
        raise DataFileError(path, f"expected a number, got {text!r}", row=row,
                            column=column) from None
    if not math.isfinite(value):
        raise DataFileError(path, f"value must be finite, got {text!r}", row=row, column=column)
    return value


def _json_list(path, key, obj, row=None) -> list:
    if not isinstance(obj, list):
        raise DataFileError(path, f"expected a list, got {type(obj).__name__}", row=row,
                            column=key)
    return obj


def _json_number(path, key, x, row=None) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise DataFileError(path, f"expected a number, got {x!r}", row=row, column=key)
    if not math.isfinite(x):
        raise DataFileError(path, f"value must be finite, got {x!r}", row=row, column=key)
    return float(x)


def _json_unit(path, key, token, need):
    try:
        u = unit(token)
    except UnitError as exc:
        raise DataFileError(path, str(exc), column=key) from None
    if need is not None and u.si != need:
        raise DataFileError(path, f"unit {token!r} ({u.si}) has the wrong dimension; expected "
                            f"a unit of {need}", column=key)
    return u

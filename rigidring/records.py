"""The test-record format: a CSV time series with a JSON sidecar.

A *record* is what one test (virtual or measured) produces: the signals over time, and what is
needed to interpret and re-run it.

CSV file (``<stem>.csv``)
    One header row of ``name_unittoken`` columns (see :mod:`rigidring.units`), time first:
    ``t_s`` (or ``t_ms``, any time unit). Then one row per sample, numbers only; time strictly
    increasing; no NaN, inf or empty cells; every row as long as the header. Any known unit is
    accepted (``deflection_mm``, ``force_kN``) and converted to SI on reading; a dimensionless
    column ends in ``_1`` (``slip_1``). Written records use SI tokens and ``repr`` floats.

JSON sidecar (``<stem>.json``, beside the CSV)::

    {
      "format": "rigidring-record/1",
      "kind": "free_decay",
      "condition": {"load_N": 6000.0, "pressure_Pa": 193000.0, "speed_m_per_s": 0.0},
      "rig": {"rim": "fixed", "step_force_N": 6000.0},
      "source": "fe_backend.rigs.RotationalStepRelease 0.1.0",
      "columns": {"t_s": "time", "theta_rad": "belt rotation relative to the rim"}
    }

``format``, ``kind``, ``condition``, ``rig``, ``source`` and ``columns`` are required.
``kind`` names the test: ``free_decay``, ``vertical_stiffness``, ``drum_cleat``,
``rotational_step_release``, ``lateral_step_release``, ``slip_sweep``, ``cornering_sweep``,
``pressure_sinkage``, ``shear_box``, ... (free text, ``[a-z0-9_]+``). Numeric entries of
``condition`` and ``rig`` carry a unit in their key (``drum_radius_m``, ``pressure_kPa``) and
are converted to SI on reading (the key then names the SI unit); non-numeric rig settings
(strings, booleans, lists) are kept as they are. ``columns`` describes every CSV column, with
the CSV's own column names. Any other top-level key is kept in :attr:`Record.meta`.

Reading (:func:`read_record`) refuses, with a :class:`~rigidring.errors.DataFileError` naming
the file, row and column: an empty file, a missing sidecar (unless ``require_sidecar=False``),
a header that is not ``name_unit``, an unknown unit, time not first or not strictly
increasing, a ragged row, a non-number, NaN or inf, a duplicate column, a sidecar with a
missing key, another format version, or ``columns`` that do not match the CSV header.
Writing (:func:`write_record`) validates first, writes both files through temporary files and
renames them, and leaves nothing behind on failure.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._io import read_json_object
from .errors import DataFileError
from .units import UnitError, split_column, unit

__all__ = ["Record", "read_record", "write_record", "sidecar_path", "RECORD_FORMAT",
           "RecordError"]

RECORD_FORMAT = "rigidring-record/1"
_REQUIRED_KEYS = ("format", "kind", "condition", "rig", "source", "columns")
_KIND = re.compile(r"^[a-z0-9_]+$")


class RecordError(ValueError):
    """A :class:`Record` built in code is inconsistent (column lengths, units, time)."""


def sidecar_path(path) -> Path:
    """The JSON sidecar of a record CSV: same folder and stem, suffix ``.json``."""
    return Path(path).with_suffix(".json")


@dataclass(frozen=True)
class Record:
    """One test record, SI inside.

    Parameters
    ----------
    kind : str
        Test kind (``free_decay``, ``slip_sweep``, ...).
    columns : dict of str to numpy.ndarray
        Signals keyed by base name (``"t"``, ``"force"``), in SI; ``"t"`` (s) first and
        strictly increasing; all the same length.
    units : dict of str to str
        SI unit token of each column (``{"t": "s", "force": "N"}``); ``""`` marks a column
        read without a unit (only with ``read_record(..., allow_unitless=True)``).
    condition : dict
        Operating condition, SI keys with units (``load_N``, ``pressure_Pa``,
        ``speed_m_per_s``).
    rig : dict
        Rig settings, numeric keys with SI units.
    meta : dict
        ``source``, ``columns`` (description of each column, keyed by base name) and any
        other sidecar keys.
    """

    kind: str
    columns: dict
    units: dict
    condition: dict = field(default_factory=dict)
    rig: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or not _KIND.match(self.kind):
            raise RecordError(f"kind: expected a name like 'free_decay' ([a-z0-9_]+), got "
                              f"{self.kind!r}")
        if not self.columns or next(iter(self.columns)) != "t":
            raise RecordError(f"columns: time 't' (s) must be the first column, got "
                              f"{list(self.columns)[:3]}")
        cols = {}
        n = None
        for name, values in self.columns.items():
            arr = np.array(values, dtype=float)
            if arr.ndim != 1:
                raise RecordError(f"column {name!r}: expected a 1-D array, got shape {arr.shape}")
            if n is None:
                n = arr.size
            elif arr.size != n:
                raise RecordError(f"column {name!r}: length {arr.size}, time has {n}")
            if not np.all(np.isfinite(arr)):
                k = int(np.flatnonzero(~np.isfinite(arr))[0])
                raise RecordError(f"column {name!r}: sample {k} is not finite ({arr[k]!r})")
            if name not in self.units:
                raise RecordError(f"column {name!r}: no unit in units")
            token = self.units[name]
            if token != "":
                try:
                    u = unit(token)
                except UnitError as exc:
                    raise RecordError(f"column {name!r}: {exc}") from None
                if u.token != u.si:
                    raise RecordError(f"column {name!r}: unit {token!r} is not SI (values are SI "
                                      f"inside; use {u.si!r})")
            arr.setflags(write=False)
            cols[name] = arr
        if self.units.get("t") != "s":
            raise RecordError(f"column 't': unit must be 's', got {self.units.get('t')!r}")
        if n == 0:
            raise RecordError("columns: no samples")
        bad = np.flatnonzero(np.diff(cols["t"]) <= 0)
        if bad.size:
            k = int(bad[0]) + 1
            raise RecordError(f"column 't': time must be strictly increasing; sample {k} "
                              f"({cols['t'][k]!r} s) follows {cols['t'][k - 1]!r} s")
        extra = sorted(set(self.units) - set(cols))
        if extra:
            raise RecordError(f"units: no column for {extra}")
        object.__setattr__(self, "columns", cols)
        object.__setattr__(self, "units", {k: self.units[k] for k in cols})

    @classmethod
    def from_columns(cls, kind: str, columns: dict, *, condition: dict | None = None,
                     rig: dict | None = None, source: str = "",
                     descriptions: dict | None = None, **meta) -> "Record":
        """Build a record from ``name_unit`` keyed arrays (any known unit, converted to SI).

        Examples
        --------
        >>> r = Record.from_columns("free_decay", {"t_ms": [0, 1, 2], "y_mm": [1, -1, 0.5]},
        ...                         condition={"load_N": 0.0}, source="doc")
        >>> r.columns["t"].tolist(), r.units["y"]
        ([0.0, 0.001, 0.002], 'm')
        """
        cols, units = {}, {}
        for key, values in columns.items():
            try:
                base, token = split_column(key)
            except UnitError as exc:
                raise RecordError(str(exc)) from None
            if base in cols:
                raise RecordError(f"column {base!r} given twice")
            u = unit(token)
            cols[base] = np.asarray(values, dtype=float) * u.factor
            units[base] = u.si
        desc = {}
        for key, text in (descriptions or {}).items():
            desc[split_column(key)[0] if key not in cols else key] = str(text)
        return cls(kind, cols, units, _si_keys(condition or {}, "condition"),
                   _si_keys(rig or {}, "rig"), {"source": source, "columns": desc, **meta})

    @property
    def t(self) -> np.ndarray:
        """Time (s)."""
        return self.columns["t"]

    def require(self, **columns: str) -> None:
        """Check that the record has each column with a unit of the given SI dimension.

        Examples
        --------
        ``record.require(force="N", deflection="m")`` accepts ``force_kN`` and
        ``deflection_mm`` columns (converted on reading) and refuses a record without them.

        Raises
        ------
        DataFileError
            Naming the record file (``meta["path"]``), row 1 (the header) and the column.
        """
        path = self.meta.get("path", "<record>")
        for name, si in columns.items():
            if name not in self.columns:
                raise DataFileError(path, f"{self.kind} record needs a column {name}_<unit> "
                                    f"in {si} (or a compatible unit); it has "
                                    f"{self.column_names()}", row=1, column=f"{name}_{si}")
            if self.units[name] not in (si, ""):
                raise DataFileError(path, f"column {name!r} is in {self.units[name]}, expected "
                                    f"a unit of {si}", row=1, column=f"{name}_{self.units[name]}")

    def column_names(self) -> list[str]:
        """CSV column names in SI (``t_s``, ``force_N``)."""
        return [f"{k}_{u}" if u else k for k, u in self.units.items()]


# ------------------------------------------------------------------------- reading
def read_record(path, *, require_sidecar: bool = True, allow_unitless: bool = False) -> Record:
    """Read a record CSV and its JSON sidecar, converting every column to SI.

    Parameters
    ----------
    path : str or Path
        The CSV file; the sidecar is ``sidecar_path(path)``.
    require_sidecar : bool
        If False, a CSV without sidecar is read with ``kind="unknown"`` and empty
        condition and rig (a sidecar that exists is still read and checked).
    allow_unitless : bool
        If True, a column (other than time) whose name has no known unit (``y``) is read as
        it is, with unit ``""``; for estimators that only need relative values.

    Raises
    ------
    DataFileError
        See the module docstring.
    """
    path = Path(path)
    if not path.is_file():
        raise DataFileError(path, "no such record file")
    side = sidecar_path(path)
    doc = None
    if side.is_file():
        doc = _read_sidecar(side)
    elif require_sidecar:
        raise DataFileError(side, f"missing sidecar of record {path.name}: expected a JSON "
                            f"file with keys {list(_REQUIRED_KEYS)} (format {RECORD_FORMAT!r}); "
                            "pass require_sidecar=False to read a bare CSV")
    header, cols, units = _read_csv(path, allow_unitless)
    if doc is None:
        return Record("unknown", cols, units, {}, {},
                      {"source": "", "columns": {}, "sidecar": None, "path": str(path)})
    described = doc["columns"]
    missing = [h for h in header if h not in described]
    extra = [k for k in described if k not in header]
    if missing or extra:
        raise DataFileError(side, f"'columns' must describe exactly the CSV columns {header}; "
                            f"missing {missing}, not in the CSV {extra}", column="columns")
    meta = {k: v for k, v in doc.items() if k not in ("format", "kind", "condition", "rig")}
    meta["columns"] = {_base(h, allow_unitless): str(described[h]) for h in header}
    meta["path"] = str(path)
    try:
        return Record(doc["kind"], cols, units, _si_keys(doc["condition"], "condition", side),
                      _si_keys(doc["rig"], "rig", side), meta)
    except RecordError as exc:
        raise DataFileError(side, str(exc), column="kind") from None


def _base(header: str, allow_unitless: bool) -> str:
    try:
        return split_column(header)[0]
    except UnitError:
        if allow_unitless:
            return header
        raise


def _read_csv(path: Path, allow_unitless: bool):
    with open(path, newline="", encoding="utf-8-sig") as fh:
        lines = list(csv.reader(fh))
    while lines and not any(c.strip() for c in lines[-1]):
        lines.pop()
    if not lines:
        raise DataFileError(path, "empty file: expected a header row of name_unit columns, "
                            "time first (t_s,...)", row=1)
    header = [h.strip() for h in lines[0]]
    bases, factors, units = [], [], []
    for k, col in enumerate(header):
        if col == "":
            raise DataFileError(path, "empty column name", row=1, column=f"#{k + 1}")
        try:
            base, token = split_column(col)
            u = unit(token)
            factor, si = u.factor, u.si
        except UnitError as exc:
            if not allow_unitless or k == 0:
                raise DataFileError(path, str(exc), row=1, column=col) from None
            base, factor, si = col, 1.0, ""
        if k == 0 and (base != "t" or si != "s"):
            raise DataFileError(path, f"the first column must be time 't' in a time unit "
                                f"(e.g. 't_s'), got {col!r}", row=1, column=col)
        if base in bases:
            raise DataFileError(path, f"column {base!r} appears twice", row=1, column=col)
        bases.append(base)
        factors.append(factor)
        units.append(si)
    if len(lines) < 2:
        raise DataFileError(path, "no data rows after the header", row=2)
    data = np.empty((len(lines) - 1, len(header)))
    for r, line in enumerate(lines[1:], start=2):
        if len(line) != len(header):
            raise DataFileError(path, f"ragged row: {len(line)} fields, header has "
                                f"{len(header)}", row=r)
        for k, text in enumerate(line):
            s = text.strip()
            try:
                v = float(s)
            except ValueError:
                raise DataFileError(path, f"expected a number, got {text!r}", row=r,
                                    column=header[k]) from None
            if not math.isfinite(v):
                raise DataFileError(path, f"value must be finite, got {text!r}", row=r,
                                    column=header[k])
            data[r - 2, k] = v * factors[k]
    t = data[:, 0]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        r = int(bad[0]) + 3
        raise DataFileError(path, f"time must be strictly increasing: {lines[r - 1][0]!r} "
                            f"follows {lines[r - 2][0]!r}", row=r, column=header[0])
    cols = {b: data[:, k].copy() for k, b in enumerate(bases)}
    return header, cols, dict(zip(bases, units))


def _read_sidecar(side: Path) -> dict:
    doc = read_json_object(side)
    missing = [k for k in _REQUIRED_KEYS if k not in doc]
    if missing:
        raise DataFileError(side, f"missing key(s) {missing}; a sidecar needs "
                            f"{list(_REQUIRED_KEYS)}", column=missing[0])
    if doc["format"] != RECORD_FORMAT:
        raise DataFileError(side, f"format {doc['format']!r} is not supported; expected "
                            f"{RECORD_FORMAT!r}", column="format")
    for key in ("condition", "rig", "columns"):
        if not isinstance(doc[key], dict):
            raise DataFileError(side, f"expected an object, got {type(doc[key]).__name__}",
                                column=key)
    if not isinstance(doc["kind"], str) or not _KIND.match(doc["kind"]):
        raise DataFileError(side, f"expected a test kind like 'free_decay' ([a-z0-9_]+), got "
                            f"{doc['kind']!r}", column="kind")
    if not isinstance(doc["source"], str):
        raise DataFileError(side, "expected a string", column="source")
    return doc


def _si_keys(obj: dict, where: str, path=None) -> dict:
    """Convert numeric ``name_unit`` entries to SI keys; keep non-numeric values as they are."""
    out = {}
    for key, value in obj.items():
        if isinstance(value, bool) or value is None or isinstance(value, (str, list, dict)):
            out[key] = value
            continue
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            _bad(path, where, key, f"expected a finite number, got {value!r}")
        try:
            base, token = split_column(key)
        except UnitError:
            _bad(path, where, key, "a numeric entry needs a unit in its key (e.g. "
                 "'load_N', 'drum_radius_m', 'passes_1')")
        u = unit(token)
        si_key = f"{base}_{u.si}"
        if si_key in out:
            _bad(path, where, key, f"gives {si_key!r} twice")
        out[si_key] = float(value) * u.factor
    return out


def _bad(path, where, key, message):
    if path is None:
        raise RecordError(f"{where}[{key!r}]: {message}")
    raise DataFileError(path, f"{where}: {message}", column=f"{where}.{key}")


# ------------------------------------------------------------------------- writing
def write_record(path, record: Record) -> tuple[Path, Path]:
    """Write ``record`` as ``path`` (CSV, SI columns, ``repr`` floats) plus its sidecar.

    Both files are written to temporary files in the same folder and renamed into place; on
    any failure nothing new is left behind (an existing record of the same name is kept).

    Returns
    -------
    (Path, Path)
        The CSV and sidecar paths.
    """
    path = Path(path)
    if path.suffix.lower() != ".csv":
        raise ValueError(f"{path}: a record file must end in .csv")
    if not isinstance(record, Record):
        raise TypeError(f"expected a Record, got {type(record).__name__}")
    if any(u == "" for u in record.units.values()):
        raise RecordError("columns without a unit cannot be written; give each an SI unit")
    names = record.column_names()
    # Build both texts fully before touching the disk.
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    arrays = list(record.columns.values())
    for k in range(arrays[0].size):
        w.writerow([repr(float(a[k])) for a in arrays])
    desc = record.meta.get("columns", {}) or {}
    doc = {
        "format": RECORD_FORMAT,
        "kind": record.kind,
        "condition": record.condition,
        "rig": record.rig,
        "source": str(record.meta.get("source", "")),
        "columns": {n: str(desc.get(b, "time" if b == "t" else ""))
                    for n, b in zip(names, record.columns)},
    }
    for key, value in record.meta.items():
        if key not in ("source", "columns", "path", "sidecar") and key not in doc:
            doc[key] = value
    side_text = json.dumps(doc, indent=2, allow_nan=False) + "\n"
    side = sidecar_path(path)
    tmp_csv = _temp_write(path, buf.getvalue())
    try:
        tmp_side = _temp_write(side, side_text)
    except BaseException:
        os.unlink(tmp_csv)
        raise
    try:
        os.replace(tmp_csv, path)
        os.replace(tmp_side, side)
    except BaseException:
        for tmp in (tmp_csv, tmp_side):
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise
    return path, side


def _temp_write(target: Path, text: str) -> str:
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            fh.write(text)
    except BaseException:
        os.unlink(tmp)
        raise
    return tmp

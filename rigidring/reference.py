"""The reference study's data, shipped as package data and converted to SI on loading.

The files in ``rigidring/data/hlfs/`` are copies of the study's tables with values and units
exactly as printed (Sharifi 2020, Tables 3-1 to 6-21); conversion to SI happens here, never in
the files. The study is material to check, not truth: see ``identify.audit``.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import DataFileError
from .units import UnitError, unit

__all__ = ["PrintedRow", "data_path", "printed_rows", "tire_description"]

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

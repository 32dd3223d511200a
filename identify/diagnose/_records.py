"""Reading and checking the measured records that the diagnoses take (CSV with a header row)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from rigidring.errors import DataFileError

__all__ = ["read_columns", "RecordError"]


class RecordError(DataFileError):
    """A record is readable but unusable (constant, too short, too few cycles)."""


def read_columns(path, expected: tuple[str, ...], *, by_position: bool = False,
                 extra: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Read numeric columns from a CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        CSV file.
    expected : tuple of str
        Column names that must be present (in this order when ``by_position``).
    by_position : bool
        If true the first columns must carry exactly the ``expected`` names, in order.
    extra : tuple of str
        Optional numeric columns read when present.

    Raises
    ------
    DataFileError
        Naming the file, row and column: missing header, wrong columns, a non-numeric or
        non-finite value.
    """
    path = Path(path)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise DataFileError(path, "file is empty; expected a header row "
                            f"with columns {', '.join(expected)}")
    header = [h.strip() for h in rows[0]]
    if by_position:
        if tuple(header[: len(expected)]) != tuple(expected):
            raise DataFileError(path, f"expected the first columns to be {list(expected)}, "
                                f"got {header[: len(expected)]}", row=1)
    missing = [c for c in expected if c not in header]
    if missing:
        raise DataFileError(path, f"missing column(s) {missing}; expected columns "
                            f"{list(expected)}, got {header}", row=1)
    wanted = list(expected) + [c for c in extra if c in header]
    index = {c: header.index(c) for c in wanted}
    data = {c: [] for c in wanted}
    for r, cells in enumerate(rows[1:], start=2):
        for c in wanted:
            j = index[c]
            text = cells[j].strip() if j < len(cells) else ""
            try:
                value = float(text)
            except ValueError:
                raise DataFileError(path, f"expected a number, got {text!r}", row=r, column=c)
            if not math.isfinite(value):
                raise DataFileError(path, f"value must be finite, got {text!r}", row=r, column=c)
            data[c].append(value)
    return {c: np.asarray(v, dtype=float) for c, v in data.items()}

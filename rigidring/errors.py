"""Errors raised at the edge, where files and user input enter the library."""

from __future__ import annotations

__all__ = ["DataFileError"]


class DataFileError(ValueError):
    """A data file is malformed. The message names the file, and the row and column if known.

    Rows are counted as a spreadsheet shows them: the header is row 1, the first data row 2.
    """

    def __init__(self, path, message: str, *, row: int | None = None, column: str | None = None):
        self.path = str(path)
        self.row = row
        self.column = column
        where = self.path
        if row is not None:
            where += f", row {row}"
        if column is not None:
            where += f", column {column!r}"
        super().__init__(f"{where}: {message}")

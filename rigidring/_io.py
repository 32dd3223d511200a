"""File helpers shared by the readers and writers of ``rigidring`` (tables, records, .tir,
TYDEX): atomic text writes and the strict reading of a JSON object."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from .errors import DataFileError

__all__ = ["atomic_write", "read_json_object"]


def atomic_write(path, emit, *, encoding: str = "utf-8", errors: str = "strict",
                 newline: str | None = None) -> Path:
    """Write a text file through a temporary file in the same folder, then rename it into
    place: a reader never sees a half-written file, and nothing is left on failure.

    ``emit(fh)`` writes the content to the open text file ``fh``.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding=encoding, errors=errors, newline=newline) as fh:
            emit(fh)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def read_json_object(path) -> dict:
    """The JSON object in ``path``; :class:`DataFileError` (with the line) if the file is not
    valid JSON or holds something other than an object."""
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except json.JSONDecodeError as exc:
        raise DataFileError(path, f"not valid JSON: {exc.msg}", row=exc.lineno) from None
    except ValueError as exc:
        raise DataFileError(path, str(exc)) from None
    if not isinstance(doc, dict):
        raise DataFileError(path, "expected a JSON object")
    return doc

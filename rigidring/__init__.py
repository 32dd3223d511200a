"""rigidring: the rigid-ring tire model, its parameter tables, units and file formats.

The base package of the project: ``fe_backend``, ``identify`` and ``vehicle`` build on it.
"""

from .errors import DataFileError
from .params import (InPlaneParams, OperatingCondition, OutOfPlaneParams, ParameterError,
                     SYMBOLS, TireParams)
from .records import Record, read_record, write_record
from .reference import hlfs
from .tables import OutOfGridError, ParameterTable
from .tir import read_tir, write_tir
from .units import UnitError

__version__ = "0.1.0"

__all__ = [
    "InPlaneParams", "OutOfPlaneParams", "TireParams", "OperatingCondition", "SYMBOLS",
    "ParameterError", "UnitError", "DataFileError", "ParameterTable", "OutOfGridError", "hlfs",
    "Record", "read_record", "write_record", "read_tir", "write_tir", "__version__",
]

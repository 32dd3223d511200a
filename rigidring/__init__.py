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

# The model pulls in Numba: import it on first use, so that ``rigidring --help`` stays instant.
_LAZY = {
    "RigidRingModel": "rigidring.model", "rhs": "rigidring.model", "STATES": "rigidring.model",
    "INPUTS": "rigidring.model", "OUTPUTS": "rigidring.model",
    "linearize": "rigidring.linear", "modes": "rigidring.linear",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rigidring' has no attribute {name!r}")

__all__ = [
    "InPlaneParams", "OutOfPlaneParams", "TireParams", "OperatingCondition", "SYMBOLS",
    "ParameterError", "UnitError", "DataFileError", "ParameterTable", "OutOfGridError", "hlfs",
    "Record", "read_record", "write_record", "read_tir", "write_tir", "__version__",
    *_LAZY,
]

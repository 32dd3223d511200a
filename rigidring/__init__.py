"""rigidring: the rigid-ring tire model, its parameter tables, units and file formats.

The base package of the project: ``fe_backend``, ``identify`` and ``vehicle`` build on it.
"""

from .params import (InPlaneParams, OperatingCondition, OutOfPlaneParams, ParameterError,
                     SYMBOLS, TireParams)
from .units import UnitError
from .errors import DataFileError

__version__ = "0.1.0"

__all__ = [
    "InPlaneParams", "OutOfPlaneParams", "TireParams", "OperatingCondition", "SYMBOLS",
    "ParameterError", "UnitError", "DataFileError", "__version__",
]

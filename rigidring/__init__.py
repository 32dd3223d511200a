"""rigidring: the rigid-ring tire model, its parameter tables, units and file formats.

The base package of the project: ``fe_backend``, ``identify`` and ``vehicle`` build on it.

Public names are re-exported lazily (on first attribute access), so that importing the package,
as the ``rigidring`` command line does for ``--help``, loads neither NumPy nor Numba.
"""

from __future__ import annotations

from rigidring._lazy import lazy_exports

__version__ = "0.1.0"

_EXPORTS = {
    "rigidring.errors": ("DataFileError",),
    "rigidring.units": ("UnitError",),
    "rigidring.params": ("InPlaneParams", "OutOfPlaneParams", "TireParams",
                         "OperatingCondition", "SYMBOLS", "ParameterError"),
    "rigidring.tables": ("ParameterTable", "OutOfGridError"),
    "rigidring.reference": ("hlfs",),
    "rigidring.records": ("Record", "read_record", "write_record"),
    "rigidring.tir": ("read_tir", "write_tir"),
    "rigidring.model": ("RigidRingModel", "rhs", "STATES", "INPUTS", "OUTPUTS"),
    "rigidring.linear": ("linearize", "modes"),
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
__all__ = [*__all__, "__version__"]

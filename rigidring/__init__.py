"""rigidring: the rigid-ring tire model, its parameter tables, units and file formats.

The base package of the project: ``fe_backend``, ``identify`` and ``vehicle`` build on it.

Public names are re-exported lazily (on first attribute access), so that importing the package,
as the ``rigidring`` command line does for ``--help``, loads neither NumPy nor Numba.
"""

from __future__ import annotations

import importlib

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
_WHERE = {name: mod for mod, names in _EXPORTS.items() for name in names}
__all__ = sorted(_WHERE) + ["__version__"]


def __getattr__(name: str):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module 'rigidring' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))

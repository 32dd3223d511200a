"""The explicit finite-element tire: materials, element sets, parametric mesh, the HLFS model
and the central-difference solver (kernels in ``fe_backend._kernels.fe_*``).

Names are loaded on first use (PEP 562), so that ``rigidring --help``, which imports
``fe_backend.tire._cli``, does not import Numba.
"""

from __future__ import annotations

import importlib

_WHERE = {
    "HexSet": "elements", "MembraneSet": "elements", "PressureSet": "elements",
    "MeshError": "elements",
    "MooneyRivlin": "materials", "IsotropicSheet": "materials", "FibreLayer": "materials",
    "Laminate": "materials", "hlfs_material_cards": "materials",
    "TireGeometry": "mesh", "MeshResolution": "mesh", "PRESETS": "mesh", "TireMesh": "mesh",
    "build_tire_mesh": "mesh",
    "MembraneThickness": "model", "TireFEModel": "model", "hlfs_tire": "model",
    "hlfs_sidewall_damping": "model",
    "ExplicitModel": "solver", "ExplicitSolver": "solver", "RigidBody": "solver",
    "RunResult": "solver", "InstabilityError": "solver", "smooth_ramp": "solver",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return __all__

"""fe_backend: the virtual test bench. A Numba explicit finite-element tire
(:mod:`fe_backend.tire`), penalty contact with rigid surfaces and the soil-coupling interface
(:mod:`fe_backend.contact`), virtual tests on rigid surfaces (:mod:`fe_backend.rigs`), and a
Numba SPH elastic-plastic soil with its rigs (:mod:`fe_backend.soil`). Kernels live in
``fe_backend/_kernels``.

Public names are re-exported lazily, so that importing the package does not load Numba.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "fe_backend.tire": ("hlfs_tire", "TireGeometry", "MeshResolution", "build_tire_mesh",
                        "ExplicitSolver", "ExplicitModel", "RigidBody", "InstabilityError"),
    "fe_backend.contact": ("RigidPlane", "RotatingDrum", "SurfaceInteraction",
                           "NodalForceCoupling"),
    "fe_backend.rigs": ("VerticalStiffnessRig", "LateralStiffnessRig", "BeltStepReleaseRig",
                        "DrumCleatRig"),
    "fe_backend.soil": ("SoilCard", "StudyCard", "load_study_cards", "SPHSettings",
                        "SPHSolver", "Box", "lattice_block", "PressureSinkageRig",
                        "ShearBoxRig"),
}
_WHERE = {name: mod for mod, names in _EXPORTS.items() for name in names}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module 'fe_backend' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))

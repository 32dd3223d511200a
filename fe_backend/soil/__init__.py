"""SPH soil: elastic-perfectly plastic Drucker-Prager soil in weakly compressible SPH.

Public names: :class:`SoilCard`, :class:`StudyCard`, :func:`load_study_cards` (material cards),
:class:`SoilParticles`, :func:`lattice_block` (particle state), :class:`Box` (rigid box),
:class:`SPHSettings`, :class:`SPHSolver` (the solver), :class:`CircularPlate` (a rigid tool),
:class:`PressureSinkageRig` (virtual bevameter writing ``pressure_sinkage`` records). The
kernels are in ``fe_backend/_kernels/sph_*.py``.
"""

from __future__ import annotations

import importlib

# Re-exported lazily, so that ``rigidring --help`` (which imports ``fe_backend.soil._cli``)
# does not load Numba.
_EXPORTS = {
    ".box": ("FACES", "Box"),
    ".materials": ("SoilCard", "StudyCard", "drucker_prager_constants", "load_study_cards"),
    ".particles": ("SoilParticles", "lattice_block"),
    ".rigs": ("PRESETS", "PressureSinkageRig", "ShearBoxRig"),
    ".solver": ("SPHSettings", "SPHSolver"),
    ".tools": ("CircularPlate", "LoadedPlate", "PlaneWall"),
}
_WHERE = {name: mod for mod, names in _EXPORTS.items() for name in names}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module 'fe_backend.soil' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))

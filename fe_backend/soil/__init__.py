"""SPH soil: elastic-perfectly plastic Drucker-Prager soil in weakly compressible SPH.

Public names: :class:`SoilCard`, :class:`StudyCard`, :func:`load_study_cards` (material cards),
:class:`SoilParticles`, :func:`lattice_block` (particle state), :class:`Box` (rigid box),
:class:`SPHSettings`, :class:`SPHSolver` (the solver), :class:`CircularPlate` (a rigid tool),
:class:`PressureSinkageRig` (virtual bevameter writing ``pressure_sinkage`` records). The
kernels are in ``fe_backend/_kernels/sph_*.py``.
"""

from .box import FACES, Box
from .materials import SoilCard, StudyCard, drucker_prager_constants, load_study_cards
from .particles import SoilParticles, lattice_block
from .rigs import PRESETS, PressureSinkageRig, ShearBoxRig
from .solver import SPHSettings, SPHSolver
from .tools import CircularPlate, LoadedPlate, PlaneWall

__all__ = ["FACES", "Box", "SoilCard", "StudyCard", "drucker_prager_constants",
           "load_study_cards", "SoilParticles", "lattice_block", "SPHSettings", "SPHSolver",
           "CircularPlate", "PlaneWall", "LoadedPlate", "PressureSinkageRig", "ShearBoxRig",
           "PRESETS"]

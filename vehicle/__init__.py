"""vehicle: a MuJoCo tractor on rigid-ring tires, on rigid ground and soft soil.

Public names (imported lazily, so that ``rigidring --help`` stays instant):

* :class:`TractorParams`, :func:`tractor_xml`, :func:`write_model_folder` (``vehicle.build``)
* :class:`TractorSim` (``vehicle.sim``): model + compiled tire forces + terrain
* :class:`FlatGround`, :class:`RoadProfile`, :class:`SoftSoil`, :class:`BekkerSoil`,
  :data:`SOILS` (``vehicle.terrain``)
* :func:`scale_tire`, :func:`hlfs_tire_set`, :class:`TireSet` (``vehicle.tires``)
* :func:`pitch_plane_ss`, :func:`bounce_pitch_modes` (``vehicle.linear``)
* studies: ``vehicle.studies.cleat``, ``.drawbar``, ``.cornering``, ``.multipass``
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "TractorParams": "build", "tractor_xml": "build", "write_model_folder": "build",
    "TractorSim": "sim",
    "FlatGround": "terrain", "RoadProfile": "terrain", "SoftSoil": "terrain",
    "BekkerSoil": "terrain", "SOILS": "terrain",
    "scale_tire": "tires", "hlfs_tire_set": "tires", "TireSet": "tires",
    "pitch_plane_ss": "linear", "bounce_pitch_modes": "linear",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'vehicle' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)

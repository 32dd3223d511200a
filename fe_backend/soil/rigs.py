"""Virtual soil tests as rigs writing records (:mod:`rigidring.records`).

:class:`PressureSinkageRig` is a virtual bevameter: a rigid circular plate (default radius
150 mm, as in Sharifi 2020, Sec. 4.2.1) pushed at a constant slow speed into a settled soil
bed (default an 800 mm box, 800 mm deep), recording the mean plate pressure against sinkage
up to a maximum pressure (default 200 kPa). By symmetry only a quarter of the bed is
simulated: the planes x = 0 and y = 0 through the plate axis are free-slip mirror walls,
which is exact for a symmetric response. The record (kind ``pressure_sinkage``) feeds
:func:`identify.soil.bekker_fit` (columns ``sinkage_m``, ``pressure_Pa``).

References
----------
Bekker, M.G. (1969). Introduction to terrain-vehicle systems. University of Michigan Press.
Sharifi, M. (2020). MASc thesis, Ontario Tech University, Sec. 4.2.1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict, field

import numpy as np

from rigidring.params import ParameterError
from rigidring.records import Record

from .box import Box
from .materials import SoilCard
from .particles import lattice_block
from .solver import SPHSettings, SPHSolver
from .tools import CircularPlate

__all__ = ["PressureSinkageRig", "PRESETS"]

#: particle spacing (m) of the named presets
PRESETS = {"coarse": 0.04, "quick": 0.025, "fine": 0.0125}


@dataclass(frozen=True)
class PressureSinkageRig:
    """Plate sinkage test.

    Parameters
    ----------
    card : SoilCard
    plate_radius : float (m), default 0.15
    box_width : float (m), full width of the square box, default 0.8
    box_depth : float (m), soil depth, default 0.8
    max_pressure : float (Pa), stop when the mean plate pressure reaches it, default 200e3
    max_sinkage : float (m), stop at this sinkage in any case, default 0.2
    plate_speed : float (m/s), default 0.1 (quasi-static: far below the wave speed)
    spacing : float (m), particle spacing, default PRESETS["coarse"] = 0.04
    settle_time : float (s), damped settling of the bed under gravity before loading,
        default 0.15
    sample_interval : float (s), time between recorded samples, default 1e-3
    settings : dict, further :class:`SPHSettings` fields (``h_ratio``, ``plastic``, ...)
    seed : int, seed of the lattice jitter (default 0: no jitter is used, kept for the record)
    """

    card: SoilCard
    plate_radius: float = 0.15
    box_width: float = 0.8
    box_depth: float = 0.8
    max_pressure: float = 200e3
    max_sinkage: float = 0.2
    plate_speed: float = 0.1
    spacing: float = PRESETS["coarse"]
    settle_time: float = 0.15
    sample_interval: float = 1e-3
    settings: dict = field(default_factory=dict)
    seed: int = 0

    def __post_init__(self):
        for name in ("plate_radius", "box_width", "box_depth", "max_pressure", "max_sinkage",
                     "plate_speed", "spacing", "sample_interval"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"PressureSinkageRig.{name} must be > 0, got {value!r}")
        if self.plate_radius >= 0.5 * self.box_width:
            raise ParameterError("PressureSinkageRig.plate_radius must be less than half the "
                                 f"box_width ({self.plate_radius} m, {self.box_width} m)")

    def build(self) -> tuple[SPHSolver, CircularPlate, float]:
        """Settled quarter bed, the plate resting on it, and the surface height (m)."""
        half = 0.5 * self.box_width
        parts = lattice_block((0, 0, 0), (half, half, self.box_depth), self.spacing,
                              self.card.density)
        box = Box((0, 0, 0), (half, half, self.box_depth + 0.5 * self.box_width))
        settings = SPHSettings(spacing=self.spacing, **self.settings)
        solver = SPHSolver(self.card, parts, box, settings)
        solver.set_geostatic()
        solver.settle(self.settle_time)
        n = solver.n
        under = np.hypot(solver.x[:n, 0], solver.x[:n, 1]) < self.plate_radius
        surface = float(solver.x[:n, 2][under].max()) + 0.5 * self.spacing
        plate = CircularPlate(self.plate_radius, surface, velocity=-self.plate_speed,
                              height=0.25 * self.box_depth)
        solver.tools.append(plate)
        return solver, plate, surface

    def run(self) -> Record:
        """Run the test; returns a ``pressure_sinkage`` record with columns ``t`` (s),
        ``sinkage`` (m), ``pressure`` (Pa, mean over the full plate) and ``force`` (N, on
        the full plate)."""
        solver, plate, surface = self.build()
        area = math.pi * self.plate_radius ** 2
        duration = self.max_sinkage / self.plate_speed
        n_steps = int(math.ceil(duration / solver.dt))
        every = max(1, int(round(self.sample_interval / solver.dt)))
        t0 = solver.t
        ts, zs, ps = [], [], []
        for _ in range(int(math.ceil(n_steps / every))):
            solver.run(every)
            ts.append(solver.t - t0)
            zs.append(surface - plate.z_bottom)
            ps.append(4.0 * plate.force / area)
            if ps[-1] >= self.max_pressure:
                break
        p = np.array(ps)
        rig = {"plate_radius_m": self.plate_radius, "box_width_m": self.box_width,
               "box_depth_m": self.box_depth, "plate_speed_m_per_s": self.plate_speed,
               "spacing_m": self.spacing, "settle_time_s": self.settle_time,
               "max_pressure_Pa": self.max_pressure, "symmetry": "quarter",
               "sample_interval_s": self.sample_interval,
               "seed_1": self.seed}
        return Record.from_columns(
            "pressure_sinkage",
            {"t_s": np.array(ts), "sinkage_m": np.array(zs), "pressure_Pa": p,
             "force_N": p * area},
            condition={}, rig=rig, source="fe_backend.soil.rigs.PressureSinkageRig",
            descriptions={"t_s": "time from the start of loading",
                          "sinkage_m": "plate bottom below the settled surface",
                          "pressure_Pa": "soil force on the plate / plate area",
                          "force_N": "vertical soil force on the plate"},
            sph_settings=asdict(solver.settings), soil_card=self.card.as_dict())

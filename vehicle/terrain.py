"""Terrains for the tractor: rigid flat ground, a rigid road profile with cleats and bumps, and
soft soil (Bekker-Wong-Janosi) with rut memory on a height grid.

Each terrain packs itself into the arrays the compiled kernel reads (:meth:`arrays`): a
parameter vector, a 1-D profile and a 2-D rut-depth grid. The soil grid is owned by the
terrain object and written by the kernel while wheels pass (when ``memory`` is on), so the rear
wheels run in the front wheels' ruts and a later pass sees compacted soil.

References
----------
Bekker, M.G. (1956). Theory of Land Locomotion. University of Michigan Press.
Wong, J.Y. (2008). Theory of Ground Vehicles, 4th ed., Wiley, Table 2.3 and ch. 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _kernels as K

__all__ = ["BekkerSoil", "SOILS", "FlatGround", "RoadProfile", "SoftSoil"]


@dataclass(frozen=True)
class BekkerSoil:
    """Bekker pressure-sinkage, Mohr-Coulomb/Janosi shear and elastic reloading parameters.

    Parameters
    ----------
    name : str
    n : float (-)
        Sinkage exponent.
    k_c : float (N/m^(n+1))
        Cohesive modulus.
    k_phi : float (N/m^(n+2))
        Frictional modulus.
    c : float (Pa)
        Cohesion.
    phi_deg : float (deg)
        Angle of internal shearing resistance.
    K : float (m)
        Janosi-Hanamoto shear deformation modulus.
    k_u : float (Pa/m)
        Unloading-reloading modulus (Wong 2008 sec. 2.5), taken constant.
    source : str
    """

    name: str
    n: float
    k_c: float
    k_phi: float
    c: float
    phi_deg: float
    K: float
    k_u: float
    source: str = ""

    def __post_init__(self) -> None:
        for f in ("n", "k_c", "k_phi", "c", "phi_deg", "K", "k_u"):
            v = getattr(self, f)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"soil {self.name!r}: {f} must be a finite number >= 0 "
                                 f"(SI), got {v!r}")
        if self.n <= 0 or self.K <= 0 or self.k_u <= 0:
            raise ValueError(f"soil {self.name!r}: n, K and k_u must be > 0")

    @property
    def tan_phi(self) -> float:
        return math.tan(math.radians(self.phi_deg))

    def k_eq(self, width_m: float) -> float:
        """``k_c / b + k_phi`` (N/m^(n+2)) for a contact of width ``b``."""
        return self.k_c / width_m + self.k_phi

    def plate_sinkage(self, pressure_Pa: float, b_m: float) -> float:
        """Bekker sinkage (m) of a plate of smaller dimension ``b`` under ``pressure``."""
        return (pressure_Pa / self.k_eq(b_m)) ** (1.0 / self.n)


SOILS: dict[str, BekkerSoil] = {
    "lete_sand": BekkerSoil(
        "lete_sand", n=0.79, k_c=102e3, k_phi=5301e3, c=1.3e3, phi_deg=31.1, K=0.0115,
        k_u=2.0e8,
        source="n, k_c, k_phi, c, phi: Wong 2008 Table 2.3 (LETE sand), as in the reference "
               "README; K and k_u assumed"),
    "clayey_loam": BekkerSoil(
        "clayey_loam", n=0.5, k_c=13.19e3, k_phi=277.2e3, c=4.14e3, phi_deg=30.51, K=0.025,
        k_u=2.0e7,
        source="phi: measured 30.51 deg (reference study, shear test); n, k_c, c: Wong 2008 "
               "Table 2.3 'clayey soil' (assumed); k_phi fitted so that a 150 mm plate sinks "
               "48 mm at 80 kPa (measured, reference study); K, k_u assumed"),
}


def _soil(soil) -> BekkerSoil:
    if isinstance(soil, BekkerSoil):
        return soil
    try:
        return SOILS[str(soil)]
    except KeyError:
        raise ValueError(f"soil: expected one of {sorted(SOILS)}, got {soil!r}") from None


class FlatGround:
    """Rigid level ground at height ``height_m`` (m), friction scaled by the tractor's
    ``mu_rigid``."""

    kind = K.FLAT

    def __init__(self, height_m: float = 0.0):
        self.height_m = float(height_m)

    def height(self, x, y=0.0):
        return np.full_like(np.asarray(x, float), self.height_m)

    def arrays(self):
        tp = np.zeros(K.N_TP)
        tp[K.P_KIND] = K.FLAT
        tp[K.P_H0] = self.height_m
        tp[K.P_GDX] = 1.0
        tp[K.P_PDX] = 1.0
        return tp, np.zeros(2), np.zeros((2, 2))

    def reset(self) -> None:
        """Rigid ground has no state."""

    def new_pass(self) -> None:
        """Rigid ground has no state."""


class RoadProfile(FlatGround):
    """Rigid road whose height varies along world x (uniform across), sampled every ``dx_m``.

    Parameters
    ----------
    x0_m : float (m)
        x of the first sample.
    dx_m : float (m)
        Sample spacing.
    heights_m : array_like (m)
        Heights; beyond the ends the end values hold.
    """

    kind = K.PROFILE

    def __init__(self, x0_m: float, dx_m: float, heights_m):
        h = np.asarray(heights_m, float)
        if h.ndim != 1 or h.size < 2 or not np.all(np.isfinite(h)):
            raise ValueError("heights_m: expected a 1-D array of >= 2 finite heights (m)")
        if not dx_m > 0:
            raise ValueError(f"dx_m: sample spacing must be > 0 m, got {dx_m!r}")
        self.x0_m, self.dx_m, self.heights_m = float(x0_m), float(dx_m), h

    @classmethod
    def with_obstacles(cls, obstacles, x_start_m: float = -5.0, x_end_m: float = 30.0,
                       dx_m: float = 0.005) -> "RoadProfile":
        """Flat road with obstacles, each ``(kind, x_m, height_m, length_m)``: ``"cleat"`` a
        rectangular cleat starting at ``x_m``; ``"bump"`` a (1 - cos) bump starting at ``x_m``.
        """
        x = np.arange(x_start_m, x_end_m + dx_m / 2, dx_m)
        h = np.zeros_like(x)
        for kind, x1, height, length in obstacles:
            inside = (x >= x1) & (x <= x1 + length)
            if kind == "cleat":
                h[inside] = np.maximum(h[inside], height)
            elif kind == "bump":
                h[inside] = np.maximum(h[inside], 0.5 * height
                                       * (1 - np.cos(2 * np.pi * (x[inside] - x1) / length)))
            else:
                raise ValueError(f"obstacle kind: expected 'cleat' or 'bump', got {kind!r}")
        return cls(x_start_m, dx_m, h)

    def height(self, x, y=0.0):
        return np.interp(np.asarray(x, float), self.x0_m + self.dx_m * np.arange(
            self.heights_m.size), self.heights_m)

    def arrays(self):
        tp = np.zeros(K.N_TP)
        tp[K.P_KIND] = K.PROFILE
        tp[K.P_PX0] = self.x0_m
        tp[K.P_PDX] = self.dx_m
        tp[K.P_GDX] = 1.0
        return tp, self.heights_m, np.zeros((2, 2))


@dataclass
class SoftSoil:
    """Level soft soil (original surface at z = 0) with a rut-depth grid.

    Parameters
    ----------
    soil : BekkerSoil or str
        Soil parameters or a key of :data:`SOILS` (default ``"clayey_loam"``).
    x_range_m, y_range_m : (float, float) (m)
        Extent of the rut grid; outside it the soil is always virgin.
    cell_m : float (m)
        Grid cell size (default 0.02 m).
    memory : bool
        True: the ruts stay from one pass to the next (:meth:`new_pass` keeps the grid), so a
        later pass sees compacted soil. False: the soil forgets between passes
        (:meth:`new_pass` resets it to virgin). Within a pass the wheels always write the grid:
        a tire unloads the soil behind its contact centre, and the rear wheels run in the
        front wheels' ruts.
    """

    soil: object = "clayey_loam"
    x_range_m: tuple = (-3.0, 30.0)
    y_range_m: tuple = (-1.5, 1.5)
    cell_m: float = 0.02
    memory: bool = True
    grid: np.ndarray = field(init=False, repr=False)

    kind = K.SOIL

    def __post_init__(self) -> None:
        self.soil = _soil(self.soil)
        if not self.cell_m > 0:
            raise ValueError(f"cell_m: must be > 0 m, got {self.cell_m!r}")
        nx = int(round((self.x_range_m[1] - self.x_range_m[0]) / self.cell_m)) + 1
        ny = int(round((self.y_range_m[1] - self.y_range_m[0]) / self.cell_m)) + 1
        if nx < 2 or ny < 2:
            raise ValueError("x_range_m, y_range_m: the grid needs at least 2 x 2 cells")
        self.grid = np.zeros((nx, ny))

    def reset(self) -> None:
        """Back to virgin soil (rut depth 0 everywhere)."""
        self.grid[:] = 0.0

    def new_pass(self) -> None:
        """Start a new pass: keep the ruts with ``memory`` on, forget them with it off."""
        if not self.memory:
            self.reset()

    def rut_depth(self, x, y):
        """Rut depth (m, positive down) at points (x, y) (bilinear on the grid)."""
        x = np.atleast_1d(np.asarray(x, float))
        y = np.broadcast_to(np.asarray(y, float), x.shape)
        return np.array([K.grid_depth(self.grid, self.x_range_m[0], self.y_range_m[0],
                                      self.cell_m, a, b) for a, b in zip(x, y)])

    def arrays(self):
        s = self.soil
        tp = np.zeros(K.N_TP)
        tp[K.P_KIND] = K.SOIL
        tp[K.P_N] = s.n
        tp[K.P_KC] = s.k_c
        tp[K.P_KPHI] = s.k_phi
        tp[K.P_C] = s.c
        tp[K.P_TANPHI] = s.tan_phi
        tp[K.P_K] = s.K
        tp[K.P_KU] = s.k_u
        tp[K.P_WRITE] = 1.0
        tp[K.P_GX0] = self.x_range_m[0]
        tp[K.P_GY0] = self.y_range_m[0]
        tp[K.P_GDX] = self.cell_m
        tp[K.P_PDX] = 1.0
        return tp, np.zeros(2), self.grid

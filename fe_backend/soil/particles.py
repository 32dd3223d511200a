"""Soil particle state (structure of arrays, SI) and lattice generators."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigidring.params import ParameterError

__all__ = ["SoilParticles", "lattice_block"]


@dataclass
class SoilParticles:
    """State of the soil particles, one row per particle.

    Attributes
    ----------
    x : (n, 3) float (m) positions
    v : (n, 3) float (m/s) velocities
    m : (n,) float (kg) masses
    rho : (n,) float (kg/m^3) densities
    sigma : (n, 6) float (Pa) Cauchy stress, Voigt order xx, yy, zz, xy, xz, yz, tension
        positive
    ids : (n,) int64, the particle's number at creation (the solver reorders rows by cell)
    """

    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    rho: np.ndarray
    sigma: np.ndarray
    ids: np.ndarray

    def __post_init__(self):
        self.x = np.ascontiguousarray(self.x, dtype=np.float64)
        n = self.x.shape[0]
        shapes = {"x": (n, 3), "v": (n, 3), "m": (n,), "rho": (n,), "sigma": (n, 6),
                  "ids": (n,)}
        for name, shape in shapes.items():
            dtype = np.int64 if name == "ids" else np.float64
            arr = np.ascontiguousarray(getattr(self, name), dtype=dtype)
            if arr.shape != shape:
                raise ParameterError(f"SoilParticles.{name} must have shape {shape}, got "
                                     f"{arr.shape}")
            if dtype is np.float64 and not np.all(np.isfinite(arr)):
                raise ParameterError(f"SoilParticles.{name} has non-finite values")
            setattr(self, name, arr)
        if n and (self.m.min() <= 0 or self.rho.min() <= 0):
            raise ParameterError("SoilParticles.m (kg) and rho (kg/m^3) must be > 0")

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def copy(self) -> "SoilParticles":
        return SoilParticles(self.x.copy(), self.v.copy(), self.m.copy(), self.rho.copy(),
                             self.sigma.copy(), self.ids.copy())


def lattice_block(lo, hi, spacing: float, density: float, *, jitter: float = 0.0,
                  seed: int = 0) -> SoilParticles:
    """Particles on a cubic lattice filling the box [lo, hi] (m): centres of cells of edge
    ``spacing`` (m), mass ``density * spacing^3`` (kg), at rest and unstressed.

    ``jitter`` (fraction of ``spacing``) moves each particle by a uniform random offset in
    [-jitter, jitter] spacing per axis, from ``numpy.random.default_rng(seed)``.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    if spacing <= 0 or density <= 0:
        raise ParameterError("lattice_block needs spacing > 0 m and density > 0 kg/m^3")
    counts = np.floor((hi - lo) / spacing + 1e-9).astype(int)
    if np.any(counts < 1):
        raise ParameterError(f"lattice_block: box {lo}..{hi} m is smaller than one spacing "
                             f"{spacing} m")
    axes = [lo[a] + spacing * (np.arange(counts[a]) + 0.5) for a in range(3)]
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    x = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
    if jitter:
        rng = np.random.default_rng(seed)
        x += rng.uniform(-jitter, jitter, size=x.shape) * spacing
    n = x.shape[0]
    return SoilParticles(x, np.zeros((n, 3)), np.full(n, density * spacing ** 3),
                         np.full(n, float(density)), np.zeros((n, 6)), np.arange(n))

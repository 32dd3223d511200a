"""Rigid axis-aligned box holding the soil: which faces are walls, and which are no-slip."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigidring.params import ParameterError

__all__ = ["Box", "FACES"]

#: face names: axis and side, "x-" is the low-x face
FACES = ("x-", "x+", "y-", "y+", "z-", "z+")


@dataclass(frozen=True)
class Box:
    """Rigid box [lo, hi] (m) whose faces are mirror walls (:mod:`fe_backend._kernels.sph_boundary`).

    Parameters
    ----------
    lo, hi : tuple of 3 floats (m)
        Corners; ``hi > lo`` on every axis.
    open_faces : tuple of str
        Faces without a wall, from ``FACES`` (default ``("z+",)``: an open top).
    noslip_faces : tuple of str
        Walls with no slip (default none: all walls are frictionless, free-slip).
    """

    lo: tuple = (0.0, 0.0, 0.0)
    hi: tuple = (1.0, 1.0, 1.0)
    open_faces: tuple = ("z+",)
    noslip_faces: tuple = ()

    def __post_init__(self):
        lo = tuple(float(v) for v in self.lo)
        hi = tuple(float(v) for v in self.hi)
        if len(lo) != 3 or len(hi) != 3:
            raise ParameterError("Box lo and hi need 3 coordinates (m) each")
        if not all(np.isfinite(lo + hi)) or any(b <= a for a, b in zip(lo, hi)):
            raise ParameterError(f"Box needs finite hi > lo on every axis (m), got lo={lo}, hi={hi}")
        for group in ("open_faces", "noslip_faces"):
            for face in getattr(self, group):
                if face not in FACES:
                    raise ParameterError(f"Box {group}: unknown face {face!r}, expected one of "
                                         f"{FACES}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "open_faces", tuple(self.open_faces))
        object.__setattr__(self, "noslip_faces", tuple(self.noslip_faces))

    def _flags(self, faces, side: str) -> np.ndarray:
        return np.array([1 if f"{a}{side}" in faces else 0 for a in "xyz"], dtype=np.int64)

    def wall_flags(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) int arrays (3,): 1 where the face is a wall."""
        return 1 - self._flags(self.open_faces, "-"), 1 - self._flags(self.open_faces, "+")

    def noslip_flags(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) int arrays (3,): 1 where the wall is no-slip."""
        return self._flags(self.noslip_faces, "-"), self._flags(self.noslip_faces, "+")

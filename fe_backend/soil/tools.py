"""Rigid tools pressed into the soil (penalty contact, :mod:`fe_backend._kernels.sph_rigid`)."""

from __future__ import annotations

import math

import numpy as np

from rigidring.params import ParameterError

from fe_backend._kernels import sph_rigid as kt

__all__ = ["CircularPlate"]


class CircularPlate:
    """A rigid, frictionless, flat circular plate moving vertically at a set velocity.

    Parameters
    ----------
    radius : float (m)
    z_bottom : float (m), initial height of the bottom face
    center : (float, float) (m), axis position, default (0, 0)
    velocity : float (m/s), vertical velocity (negative: downwards), default 0
    height : float (m), plate thickness (particles above it are not touched), default 0.1
    stiffness, damping : float (N/m, N s/m) or None: penalty constants; default, set by the
        solver on first use: k = (K + 4 G / 3) dp (the stiffness of one particle column of
        cross-section dp^2 and length dp) and c = sqrt(k m) (about half critical per particle)

    Attributes
    ----------
    force : float (N), vertical force of the soil on the plate (upward positive), last step
    """

    def __init__(self, radius: float, z_bottom: float, center=(0.0, 0.0), velocity: float = 0.0,
                 height: float = 0.1, stiffness: float | None = None,
                 damping: float | None = None):
        if not (math.isfinite(radius) and radius > 0):
            raise ParameterError(f"CircularPlate radius must be > 0 m, got {radius!r}")
        if not (math.isfinite(height) and height > 0):
            raise ParameterError(f"CircularPlate height must be > 0 m, got {height!r}")
        self.radius = float(radius)
        self.z_bottom = float(z_bottom)
        self.center = (float(center[0]), float(center[1]))
        self.velocity = float(velocity)
        self.height = float(height)
        self.stiffness = stiffness
        self.damping = damping
        self.force = 0.0
        self._fz = np.zeros(0)

    def apply(self, solver) -> None:
        n = solver.n
        if self._fz.shape[0] != n:
            self._fz = np.zeros(n)
        dp = solver.settings.spacing
        if self.stiffness is None:
            c = solver.card
            self.stiffness = (c.bulk_modulus + 4.0 * c.shear_modulus / 3.0) * dp
        if self.damping is None:
            self.damping = math.sqrt(self.stiffness * float(solver.m[:n].mean()))
        kt.plate_contact(n, solver.x, solver.v, solver.m, self.center[0], self.center[1],
                         self.radius, self.z_bottom, self.height, self.velocity, 0.5 * dp,
                         self.stiffness, self.damping, solver.dvdt, self._fz)
        self.force = -float(self._fz.sum())

    def advance(self, dt: float) -> None:
        self.z_bottom += self.velocity * dt

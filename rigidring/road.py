"""Road profiles and the effective road input of the rigid-ring tire.

A :class:`RoadProfile` is a height ``h(x)`` (m) sampled on a uniform grid. The rigid ring sees an
*effective* road: height ``w(x)``, its derivative ``dw/dx`` and a slope ``beta(x)`` that tilts the
contact force. For a flat or long-wavelength road ``w = h``; over short obstacles (cleats,
steps) the tire envelops the obstacle and the effective input is much smoother than ``h``.

Enveloping model (Schmeitz 2004; Pacejka 2012, sec. 10.3; after Zegelaar 1998): an elliptical cam
with semi-axes ``a_e`` (along x), ``b_e`` (vertical) and exponent ``c_e`` is pushed down onto the
profile; the cam's height above its lowest point

    z_cam(x) = max_{|s| <= a_e} [ h(x + s) + b_e (1 - |s/a_e|^c_e)^(1/c_e) ] - b_e

is the *basic function*. Two such cams, a tandem of base ``l_s`` (the two-point follower), give

    w(x) = (z_cam(x + l_s/2) + z_cam(x - l_s/2)) / 2,
    beta(x) = atan( (z_cam(x + l_s/2) - z_cam(x - l_s/2)) / l_s ).

Defaults: a circular cam of the unloaded radius (``a_e = b_e = R``, ``c_e = 2``) and
``l_s = 0.8 * 2a``. These are starting values, not fitted ones: Schmeitz fits ``a_e, b_e, c_e,
l_s`` to cleat tests of the tire at hand. The effective rolling radius variation of
Schmeitz's model is not included.

References
----------
Zegelaar, P.W.A. (1998). The dynamic response of tyres to brake torque variations and road
unevennesses. PhD thesis, TU Delft.
Schmeitz, A.J.C. (2004). A semi-empirical three-dimensional model of the pneumatic tyre rolling
over arbitrarily uneven road surfaces. PhD thesis, TU Delft, ch. 4.
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., sec. 10.3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RoadError", "RoadProfile", "flat", "cleat", "bump", "from_points", "EffectiveRoad", "effective_road"]


class RoadError(ValueError):
    """A road profile argument is not usable (non-uniform grid, non-finite height, ...)."""


@dataclass(frozen=True)
class RoadProfile:
    """Road height ``h_m`` (m) at ``x0_m + i dx_m`` (m)."""

    x0_m: float
    dx_m: float
    h_m: np.ndarray

    def __post_init__(self):
        h = np.asarray(self.h_m, dtype=float)
        if h.ndim != 1 or h.size < 2:
            raise RoadError("h_m: expected a 1-D array of at least 2 heights (m)")
        if not np.all(np.isfinite(h)):
            raise RoadError("h_m: heights must be finite (m)")
        if not (np.isfinite(self.dx_m) and self.dx_m > 0):
            raise RoadError(f"dx_m: grid step must be > 0 (m), got {self.dx_m!r}")
        object.__setattr__(self, "h_m", h)

    @property
    def x_m(self) -> np.ndarray:
        """Grid abscissae (m)."""
        return self.x0_m + self.dx_m * np.arange(self.h_m.size)


def flat(x_start_m: float = -5.0, x_end_m: float = 50.0) -> RoadProfile:
    """A flat road at height 0 (m)."""
    return RoadProfile(x_start_m, x_end_m - x_start_m, np.zeros(2))


def cleat(position_m: float, length_m: float, height_m: float, *, x_start_m: float = -2.0,
          x_end_m: float = 10.0, dx_m: float = 1e-3) -> RoadProfile:
    """A rectangular cleat: height ``height_m`` over ``[position, position + length]`` (m)."""
    if length_m <= 0 or height_m <= 0:
        raise RoadError("cleat: length_m and height_m must be > 0 (m)")
    x = np.arange(x_start_m, x_end_m + 0.5 * dx_m, dx_m)
    h = np.where((x >= position_m) & (x <= position_m + length_m), height_m, 0.0)
    return RoadProfile(x_start_m, dx_m, h)


def bump(position_m: float, length_m: float, height_m: float, *, x_start_m: float = -2.0,
         x_end_m: float = 10.0, dx_m: float = 1e-3) -> RoadProfile:
    """A (1 - cos) bump of base ``length_m`` and height ``height_m`` starting at ``position_m``."""
    if length_m <= 0:
        raise RoadError("bump: length_m must be > 0 (m)")
    x = np.arange(x_start_m, x_end_m + 0.5 * dx_m, dx_m)
    s = (x - position_m) / length_m
    h = np.where((s >= 0) & (s <= 1), 0.5 * height_m * (1 - np.cos(2 * np.pi * s)), 0.0)
    return RoadProfile(x_start_m, dx_m, h)


def from_points(x_m, h_m, *, dx_m: float = 1e-3) -> RoadProfile:
    """A profile through measured points ``(x_m, h_m)`` (m), resampled linearly to ``dx_m``."""
    x_m = np.asarray(x_m, float)
    h_m = np.asarray(h_m, float)
    if x_m.shape != h_m.shape or x_m.ndim != 1 or x_m.size < 2:
        raise RoadError("from_points: x_m and h_m must be 1-D arrays of the same length >= 2")
    if np.any(np.diff(x_m) <= 0):
        raise RoadError("from_points: x_m must increase strictly (m)")
    grid = np.arange(x_m[0], x_m[-1] + 0.5 * dx_m, dx_m)
    return RoadProfile(float(x_m[0]), dx_m, np.interp(grid, x_m, h_m))


@dataclass(frozen=True)
class EffectiveRoad:
    """Effective road input on a uniform grid: height (m), dw/dx (-), slope beta (rad)."""

    x0_m: float
    dx_m: float
    w_m: np.ndarray
    dw_dx_1: np.ndarray
    beta_rad: np.ndarray

    @property
    def x_m(self) -> np.ndarray:
        return self.x0_m + self.dx_m * np.arange(self.w_m.size)

    def at(self, x_m):
        """(w, dw/dx, beta) at ``x_m``, linear interpolation."""
        x = self.x_m
        return (np.interp(x_m, x, self.w_m), np.interp(x_m, x, self.dw_dx_1),
                np.interp(x_m, x, self.beta_rad))


def basic_function(profile: RoadProfile, a_e_m: float, b_e_m: float, c_e: float) -> np.ndarray:
    """Height of the elliptical cam of semi-axes ``a_e, b_e`` (m), exponent ``c_e`` (-)."""
    h = profile.h_m
    dx = profile.dx_m
    half = int(np.floor(a_e_m / dx))
    s = dx * np.arange(-half, half + 1)
    lift = b_e_m * np.clip(1.0 - np.abs(s / a_e_m) ** c_e, 0.0, None) ** (1.0 / c_e)
    pad = np.concatenate([np.full(half, h[0]), h, np.full(half, h[-1])])
    z = np.full(h.size, -np.inf)
    for j in range(s.size):
        np.maximum(z, pad[j:j + h.size] + lift[j], out=z)
    return z - b_e_m


def effective_road(profile: RoadProfile, *, R_m: float, a_m: float, a_e_m: float | None = None,
                   b_e_m: float | None = None, c_e: float = 2.0,
                   l_s_m: float | None = None, envelop: bool = True) -> EffectiveRoad:
    """Effective road input of ``profile`` for a tire of radius ``R_m`` (m), contact half length
    ``a_m`` (m): elliptical cams + two-point follower (see the module docstring).

    With ``envelop=False`` the raw profile is followed (point follower): ``w = h``, ``beta = 0``.
    """
    if profile.h_m.size == 2 and profile.h_m[0] == profile.h_m[1] == 0.0:
        zero = np.zeros(2)
        return EffectiveRoad(profile.x0_m, profile.dx_m, zero, zero, zero)
    if not envelop:
        w = profile.h_m
        return EffectiveRoad(profile.x0_m, profile.dx_m, w.copy(),
                             np.gradient(w, profile.dx_m), np.zeros_like(w))
    a_e = R_m if a_e_m is None else a_e_m
    b_e = R_m if b_e_m is None else b_e_m
    l_s = 0.8 * 2.0 * a_m if l_s_m is None else l_s_m
    if not (a_e > 0 and b_e > 0 and c_e > 0 and l_s > 0):
        raise RoadError("effective_road: a_e_m, b_e_m, c_e and l_s_m must be > 0")
    z = basic_function(profile, a_e, b_e, c_e)
    x = profile.x_m
    zf = np.interp(x + 0.5 * l_s, x, z)
    zr = np.interp(x - 0.5 * l_s, x, z)
    w = 0.5 * (zf + zr)
    return EffectiveRoad(profile.x0_m, profile.dx_m, w, np.gradient(w, profile.dx_m),
                         np.arctan((zf - zr) / l_s))

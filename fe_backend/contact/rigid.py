"""Analytic rigid surfaces in penalty contact with tire nodes: planes (flat ground, any rigid
plane, moving or not) and a rotating drum with a semicircular cleat.

Each class implements the :class:`fe_backend.contact.SurfaceInteraction` protocol
(``add_forces(x, v, t, dt, f_con) -> stored_energy``) and keeps its friction state and the
last gaps and forces, so that a rig can read the total contact force (what a force plate or the
drum's hub would measure).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .._kernels import fe_contact

__all__ = ["PenaltyParameters", "RigidPlane", "RotatingDrum", "stable_penalty"]


class PenaltyParameters:
    """Per-node penalty parameters.

    Parameters
    ----------
    k_n_N_per_m : float or (n,) array (N/m)
        Normal penalty stiffness per node.
    zeta : float (1), default 0.2
        Contact damping as a fraction of critical for the node mass: ``c_n = 2 zeta
        sqrt(k_n m)``.
    k_t_ratio : float (1), default 1.0
        Tangential (stick) stiffness over normal stiffness.
    """

    def __init__(self, k_n_N_per_m, node_mass_kg, zeta: float = 0.2, k_t_ratio: float = 1.0):
        m = np.asarray(node_mass_kg, dtype=np.float64)
        k = np.broadcast_to(np.asarray(k_n_N_per_m, dtype=np.float64), m.shape).copy()
        if np.any(k <= 0) or np.any(m <= 0):
            raise ValueError("penalty stiffness and node masses must be > 0")
        self.k_n = k
        self.c_n = 2.0 * zeta * np.sqrt(k * m)
        self.k_t = k_t_ratio * k


def stable_penalty(node_mass_kg, dt_s: float, factor: float = 0.1) -> np.ndarray:
    """Penalty stiffness (N/m) per node that keeps the contact oscillator well inside the
    central-difference limit: ``k = factor * m / dt^2`` (``omega dt = sqrt(factor)``, so the
    contact does not shorten the stable step for ``factor < 1``)."""
    return factor * np.asarray(node_mass_kg, dtype=np.float64) / dt_s**2


class _RigidSurface:
    def __init__(self, nodes, penalty: PenaltyParameters, friction: float):
        self.nodes = np.ascontiguousarray(nodes, dtype=np.int64)
        if self.nodes.ndim != 1 or len(np.unique(self.nodes)) != len(self.nodes):
            raise ValueError("contact nodes must be a 1-D array of distinct node indices")
        if penalty.k_n.shape != self.nodes.shape:
            raise ValueError(f"penalty parameters have {penalty.k_n.shape[0]} entries for "
                             f"{len(self.nodes)} contact nodes")
        if friction < 0:
            raise ValueError(f"friction coefficient must be >= 0, got {friction}")
        self.penalty = penalty
        self.mu = float(friction)
        self.ft = np.zeros((len(self.nodes), 3))
        self.gap = np.zeros(len(self.nodes))
        self._f = None
        self.last_force = np.zeros(3)

    def _finish(self, f_con: np.ndarray, before: np.ndarray) -> None:
        self.last_force = (f_con[self.nodes] - before).sum(axis=0)

    def force_on_tire(self) -> np.ndarray:
        """Total contact force (N) on the tire at the last call."""
        return self.last_force

    def n_in_contact(self) -> int:
        return int(np.sum(self.gap < 0))


class RigidPlane(_RigidSurface):
    """Rigid plane through ``point_m`` with unit ``normal`` (the side the tire stays on).

    Parameters
    ----------
    nodes : (n,) int
        Tire nodes that may touch the plane (the tread surface).
    penalty : PenaltyParameters
    friction : float (1)
        Coulomb coefficient.
    point_m : (3,) float (m)
    normal : (3,) float
    velocity_m_per_s : callable ``t_s -> (3,)`` (m/s), optional
        Velocity of the plane (a moving belt or plate); its position follows by integration.
    """

    def __init__(self, nodes, penalty, friction=0.8, point_m=(0.0, 0.0, 0.0),
                 normal=(0.0, 0.0, 1.0),
                 velocity_m_per_s: Callable[[float], np.ndarray] | None = None):
        super().__init__(nodes, penalty, friction)
        nrm = np.asarray(normal, dtype=np.float64)
        if np.linalg.norm(nrm) == 0:
            raise ValueError("plane normal must be non-zero")
        self.normal = nrm / np.linalg.norm(nrm)
        self.point = np.asarray(point_m, dtype=np.float64).copy()
        self.velocity = velocity_m_per_s

    def add_forces(self, x, v, t, dt, f_con) -> float:
        before = f_con[self.nodes].copy()
        vel = (np.zeros(3) if self.velocity is None
               else np.asarray(self.velocity(t), dtype=np.float64))
        p = self.penalty
        e = fe_contact.plane_contact(x, v, self.nodes, self.point, self.normal, vel, p.k_n,
                                     p.c_n, p.k_t, self.mu, dt, self.ft, f_con, self.gap)
        if self.velocity is not None:
            self.point = self.point + dt * vel
        self._finish(f_con, before)
        return e


class RotatingDrum(_RigidSurface):
    """Rigid drum (axis parallel to y) with an optional semicircular cleat.

    Parameters
    ----------
    nodes, penalty, friction : as :class:`RigidPlane`
    centre_m : (3,) float (m)
        A point of the drum axis.
    radius_m : float (m), default 2.5
    omega_rad_per_s : callable ``t_s -> rad/s`` or float, default 0
        Spin about +y; the surface velocity is ``omega e_y x r``, so for ``omega > 0`` the
        top of the drum moves towards +x and the cleat angle grows.
    cleat_radius_m : float (m), default 0.015 (0 for a smooth drum)
    cleat_angle0_rad : float (rad)
        Cleat position at t = 0, from the top of the drum (+z) towards +x.
    """

    def __init__(self, nodes, penalty, friction=0.8, centre_m=(0.0, 0.0, -2.92),
                 radius_m=2.5, omega_rad_per_s=0.0, cleat_radius_m=0.015,
                 cleat_angle0_rad=-0.2):
        super().__init__(nodes, penalty, friction)
        if radius_m <= 0 or cleat_radius_m < 0:
            raise ValueError("drum radius must be > 0 and cleat radius >= 0 (m)")
        self.centre = np.asarray(centre_m, dtype=np.float64)
        self.radius = float(radius_m)
        self.omega = (omega_rad_per_s if callable(omega_rad_per_s)
                      else (lambda t, w=float(omega_rad_per_s): w))
        self.cleat_radius = float(cleat_radius_m)
        self.cleat_angle = float(cleat_angle0_rad)

    def add_forces(self, x, v, t, dt, f_con) -> float:
        before = f_con[self.nodes].copy()
        w = float(self.omega(t))
        p = self.penalty
        e = fe_contact.drum_contact(x, v, self.nodes, self.centre, self.radius, w,
                                    self.cleat_angle, self.cleat_radius, p.k_n, p.c_n, p.k_t,
                                    self.mu, dt, self.ft, f_con, self.gap)
        # omega e_y x (sin a, 0, cos a) = omega (cos a, 0, -sin a) = d/dt (sin a, 0, cos a)
        self.cleat_angle += w * dt
        self._finish(f_con, before)
        return e

    def cleat_angle_rad(self) -> float:
        return self.cleat_angle


"""Tire-soil coupling: penalty contact between the FE tire's outer surface and SPH particles,
with multi-rate time stepping.

Scheme
------
The tire (explicit central differences, step ``dt_t``) and the soil (symplectic Euler SPH,
CFL step ``dt_cfl``) run at different rates: the soil takes one step of
``dt_s = k dt_t`` with ``k = max(1, floor(dt_cfl / dt_t))`` (reported as ``every``) while the
tire takes ``k`` steps. During those ``k`` tire steps the particles stay where the soil's
last step put them; at every tire step the contact kernel
(:mod:`fe_backend._kernels.coupling_contact`) computes the penalty forces between the moving
tire facets and the frozen particles, adds them to the tire nodes and accumulates their
opposite impulse per particle. The soil's next step then applies each particle's accumulated
impulse as the constant force ``impulse / dt_s`` (an SPH tool, called after the pair forces).
Over every soil step the soil receives exactly minus the impulse the tire received, so the
total linear momentum of tire plus soil is conserved to round-off (with gravity and walls
off); this is the penalty FE-SPH node-to-surface coupling of Attaway et al. (1994) and
Johnson (1994), with the sub-cycling of the soil done by impulse averaging (the tire sees the
contact at its own rate, so the penalty stiffness is limited by the soil's step only through
the particle mass).

Penalty constants (defaults)
    ``k_n = min((K + 4 G / 3) dp, 0.1 m_p / dt_s^2, 0.1 m_node / dt_t^2)`` (N/m): the
    stiffness of a particle column of section dp^2 and length dp, capped so that the contact
    oscillator of a particle (integrated at ``dt_s``) and of the lightest tire node (at
    ``dt_t``) stays at omega dt <= 0.32; ``c_n = 2 zeta sqrt(k_n m_p)`` with zeta = 0.5;
    ``k_t = 0.5 k_n``; contact thickness r_p = dp / 2 (the study's "contact thickness").

Energy of the coupling: the solver counts the work of the contact forces on the tire
(``contact_J``); :attr:`SoilTireCoupling.energy` holds the work on the tire, the work on the
soil (force times mid-step particle velocity), the energy stored in the penalty springs and
their difference, the energy the coupling dissipated (normal damping and Coulomb slip).

References
----------
Attaway, S.W., Heinstein, M.W., Swegle, J.W. (1994). Coupling of smooth particle hydrodynamics
with the finite element method. Nucl. Eng. Des. 150, 199-205.
Johnson, G.R. (1994). Linking of Lagrangian particle methods to standard finite element
methods for high velocity impact computations. Nucl. Eng. Des. 150, 265-274.
Belytschko, T., Liu, W.K., Moran, B. (2000). Nonlinear Finite Elements for Continua and
Structures, Wiley, Sec. 6.5 (subcycling).
Sharifi, M. (2020). MASc thesis, Ontario Tech University, Sec. 2.3.2 (contact thickness) and
Ch. 5-6 (FE-SPH tire-soil tests).
"""

from __future__ import annotations

import math

import numpy as np

from rigidring.params import ParameterError

from .._kernels import coupling_contact as kc

__all__ = ["SoilTireCoupling", "outer_facets", "substeps"]


def outer_facets(mesh, parts=(1, 2, 3)) -> np.ndarray:
    """Outward-oriented triangles (n_f, 3) of the tire's outer rubber surface on the
    hexahedra of ``parts`` (default tread 1, under tread 2, shoulder 3: the tread and
    shoulder surface).

    A hexahedron face is on the outer surface when no other hexahedron shares it and all its
    nodes are outer surface nodes (``mesh.surface_nodes``: the carcass layer and the beads are
    excluded). Each quadrilateral face is split into two triangles, oriented with their normal
    pointing away from their hexahedron's centre.
    """
    local = np.array([[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                      [3, 0, 4, 7]])
    conn = mesh.hex_conn
    faces = conn[:, local].reshape(-1, 4)
    owner = np.repeat(np.arange(conn.shape[0]), 6)
    key = np.sort(faces, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    once = counts[inv.ravel()] == 1
    on_surface = np.isin(faces, mesh.surface_nodes).all(axis=1)
    in_parts = np.isin(mesh.hex_part[owner], np.asarray(parts))
    sel = once & on_surface & in_parts
    quads, owner = faces[sel], owner[sel]
    if quads.shape[0] == 0:
        raise ParameterError(f"outer_facets: no outer surface faces on parts {tuple(parts)}")
    X = mesh.X
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    own = np.concatenate([owner, owner])
    nrm = np.cross(X[tris[:, 1]] - X[tris[:, 0]], X[tris[:, 2]] - X[tris[:, 0]])
    out = X[tris].mean(axis=1) - X[conn[own]].mean(axis=1)
    flip = np.einsum("ij,ij->i", nrm, out) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return np.ascontiguousarray(tris, dtype=np.int64)


def substeps(dt_soil_s: float, dt_tire_s: float) -> int:
    """Tire steps per soil step, ``k = max(1, floor(dt_soil / dt_tire))`` (1): the soil step
    ``k dt_tire`` is then within the soil's stable step."""
    if not (dt_soil_s > 0 and dt_tire_s > 0):
        raise ParameterError(f"substeps: steps must be > 0 s, got soil {dt_soil_s!r}, tire "
                             f"{dt_tire_s!r}")
    return max(1, int(math.floor(dt_soil_s / dt_tire_s * (1 + 1e-12))))


class SoilTireCoupling:
    """Penalty contact between tire facets and an SPH soil, advancing the soil in sub-cycles.

    The object is both a :class:`fe_backend.contact.SurfaceInteraction` (put it in
    ``ExplicitModel.contacts``) and an SPH tool (it puts itself in ``soil.tools``). From its
    construction on, the soil is advanced by this object only (once every ``every`` tire
    steps); its time step is set to ``every * dt_tire_s``.

    Parameters
    ----------
    soil : fe_backend.soil.SPHSolver
    facets : (n_f, 3) int
        Outward-oriented tire surface triangles (node indices), e.g. :func:`outer_facets`.
    dt_tire_s : float (s)
        The tire solver's (constant) time step.
    node_mass_kg : (n_nodes,) float (kg)
        Lumped masses of the tire nodes (for the default penalty cap).
    friction_angle_deg : float (deg), default 25
        Soil-rubber interface friction angle delta, mu = tan(delta). The study does not print
        it; 25 deg (mu = 0.47) is an assumption, about 0.8 of the soils' friction angles.
    stiffness_N_per_m, damping_N_s_per_m, tangential_ratio : float, optional
        Penalty constants; defaults in the module docstring.
    every : int, optional
        Tire steps per soil step; default :func:`substeps` of the soil's CFL step.

    Attributes
    ----------
    every : int, tire steps per soil step
    tire_impulse : (3,) float (N s), impulse the soil gave the tire since the start
    force_on_tire : (3,) float (N), soil force on the tire at the last tire step
    block_force : (3,) float (N), mean soil force on the tire over the last soil step
    energy : dict (J), ``work_on_tire_J``, ``work_on_soil_J``, ``stored_J``, ``dissipated_J``
    moment_point : callable () -> (3,) (m) or None
        When set, the moment of the soil forces on the tire about that point is summed at
        every tire step (off by default: it costs a gather over the facet nodes).
    moment_on_tire : (3,) float (N m), that moment at the last tire step
    tire_moment_impulse : (3,) float (N m s), its time integral since ``moment_point`` was set
    """

    def __init__(self, soil, facets, dt_tire_s: float, node_mass_kg, *,
                 friction_angle_deg: float = 25.0, stiffness_N_per_m: float | None = None,
                 damping_N_s_per_m: float | None = None, tangential_ratio: float = 0.5,
                 every: int | None = None):
        if not (math.isfinite(friction_angle_deg) and 0.0 <= friction_angle_deg < 90.0):
            raise ParameterError("SoilTireCoupling friction_angle_deg must be in [0, 90) deg, "
                                 f"got {friction_angle_deg!r}")
        if not (math.isfinite(tangential_ratio) and tangential_ratio >= 0):
            raise ParameterError(f"SoilTireCoupling tangential_ratio must be >= 0, got "
                                 f"{tangential_ratio!r}")
        self.soil = soil
        self.facets = np.ascontiguousarray(facets, dtype=np.int64)
        if self.facets.ndim != 2 or self.facets.shape[1] != 3:
            raise ParameterError(f"facets must have shape (n, 3), got {self.facets.shape}")
        self.nodes = np.unique(self.facets)
        self.dt_tire = float(dt_tire_s)
        self.dt_cfl = float(soil.dt)
        self.every = int(every) if every is not None else substeps(self.dt_cfl, self.dt_tire)
        if self.every < 1:
            raise ParameterError(f"every must be >= 1, got {every!r}")
        soil.dt = self.every * self.dt_tire
        self.dt_soil = soil.dt
        dp = soil.settings.spacing
        n = soil.n
        m_p = float(soil.m[:n].mean())
        m_node = float(np.min(np.asarray(node_mass_kg)[self.nodes]))
        card = soil.card
        if stiffness_N_per_m is None:
            stiffness_N_per_m = min((card.bulk_modulus + 4.0 * card.shear_modulus / 3.0) * dp,
                                    0.1 * m_p / self.dt_soil ** 2,
                                    0.1 * m_node / self.dt_tire ** 2)
        if damping_N_s_per_m is None:
            damping_N_s_per_m = 2.0 * 0.5 * math.sqrt(stiffness_N_per_m * m_p)
        if not (stiffness_N_per_m > 0 and damping_N_s_per_m >= 0):
            raise ParameterError("SoilTireCoupling needs stiffness > 0 N/m and damping >= 0 "
                                 "N s/m")
        self.k_n = float(stiffness_N_per_m)
        self.c_n = float(damping_N_s_per_m)
        self.k_t = float(tangential_ratio) * self.k_n
        self.mu = math.tan(math.radians(friction_angle_deg))
        self.friction_angle_deg = float(friction_angle_deg)
        self.r_p = 0.5 * dp
        self.d_max = dp
        n_ids = int(soil.ids.max()) + 1
        self.impulse = np.zeros((n_ids, 3))
        self._ut = np.zeros((n_ids, 3))
        self._last = np.full(n_ids, -10, dtype=np.int64)
        self._best_gap = np.full(n, np.inf)
        self._best_facet = np.zeros(n, dtype=np.int64)
        self._best_w = np.zeros((n, 3))
        self._best_nrm = np.zeros((n, 3))
        self._cand = np.zeros(n, dtype=np.int64)
        self._out = np.zeros(8)
        self._count = 0
        self._stamp = 0
        self._v_old = np.zeros((n, 3))
        self.tire_impulse = np.zeros(3)
        self._impulse_mark = np.zeros(3)
        self.force_on_tire = np.zeros(3)
        self.block_force = np.zeros(3)
        self.contacts = 0
        self.soil_steps = 0
        self.moment_point = None
        self.moment_on_tire = np.zeros(3)
        self.tire_moment_impulse = np.zeros(3)
        self.energy = {"work_on_tire_J": 0.0, "work_on_soil_J": 0.0, "stored_J": 0.0,
                       "dissipated_J": 0.0}
        self._bin()
        soil.tools.append(self)

    # ---- soil side (SPH tool) ------------------------------------------------------------
    def _bin(self) -> None:
        s = self.soil
        n = s.n
        x = s.x[:n]
        cell = s.settings.spacing
        lo = x.min(axis=0) - cell
        ncell = np.maximum(1, np.ceil((x.max(axis=0) + cell - lo) / cell).astype(np.int64))
        self._lo, self._cell, self._ncell = lo, cell, ncell
        self._cell_start = np.zeros(int(np.prod(ncell)) + 1, dtype=np.int64)
        self._cell_items = np.zeros(n, dtype=np.int64)
        kc.build_cells(s.x, n, lo, cell, ncell, self._cell_start, self._cell_items)

    def apply(self, solver) -> None:
        """SPH tool: add the accumulated impulse / dt_s of every particle to its ``dvdt``."""
        n = solver.n
        imp = self.impulse[solver.ids[:n]]
        solver.dvdt[:n] += imp / (solver.dt * solver.m[:n, None])
        self._v_old[:] = solver.v[:n]
        self._rows_imp = imp

    def advance(self, dt: float) -> None:
        """SPH tool: count the work on the soil (mid-step velocities), clear the impulses."""
        n = self.soil.n
        v_mid = 0.5 * (self._v_old + self.soil.v[:n])
        e = self.energy
        e["work_on_soil_J"] += float(np.sum(self._rows_imp * v_mid))
        e["dissipated_J"] = -e["work_on_tire_J"] - e["work_on_soil_J"] - e["stored_J"]
        self.impulse[:] = 0.0

    def soil_contact_forces(self):
        """The particles the tire pushed in the soil's last step and the mean contact force
        on each over that step: ``(x (k, 3) m, force (k, 3) N)``, force on the soil (the
        tire's load is minus their sum). Empty before the first soil step."""
        imp = getattr(self, "_rows_imp", None)
        s = self.soil
        if imp is None or imp.shape[0] != s.n:
            return np.zeros((0, 3)), np.zeros((0, 3))
        sel = np.any(imp != 0.0, axis=1)
        return s.x[: s.n][sel].copy(), imp[sel] / s.dt

    def pending_impulse(self) -> np.ndarray:
        """Impulse (N s) accumulated for the soil's next step, not yet applied (3,)."""
        return self.impulse.sum(axis=0)

    def flush(self) -> None:
        """Apply a pending (partial) block of impulses now: advance the soil one step and
        start a new block (call at the end of a run, before reading the soil's state)."""
        if np.any(self.impulse):
            self.advance_soil()
        self._count = 0

    def advance_soil(self) -> None:
        """Advance the soil one step with the accumulated impulses, then re-bin it."""
        self.soil.run(1)
        self.soil_steps += 1
        self._bin()
        self.block_force = (self.tire_impulse - self._impulse_mark) / self.dt_soil
        self._impulse_mark = self.tire_impulse.copy()

    # ---- tire side (SurfaceInteraction) --------------------------------------------------
    def add_forces(self, x, v, t, dt, f_con) -> float:
        if abs(dt - self.dt_tire) > 1e-12 * self.dt_tire:
            raise ParameterError(f"SoilTireCoupling was set up for a tire step of "
                                 f"{self.dt_tire:.6e} s, the solver uses {dt:.6e} s")
        if self._count > 0 and self._count % self.every == 0:
            self.advance_soil()
        self._count += 1
        self._stamp += 1
        s = self.soil
        out = self._out
        if self.moment_point is not None:
            before = f_con[self.nodes]
        # forces are added to f_con directly (the kernel adds, it never overwrites)
        kc.facet_contact(x, v, self.facets, s.x, s.v, s.ids, s.n, self._lo, self._cell,
                         self._ncell, self._cell_start, self._cell_items, self.r_p,
                         self.d_max, self.k_n, self.c_n, self.k_t, self.mu, dt, self._stamp,
                         self._ut, self._last, self._best_gap, self._best_facet, self._best_w,
                         self._best_nrm, self._cand, f_con, self.impulse, out)
        total = out[4:7].copy()
        self.force_on_tire = total
        self.tire_impulse += dt * total
        self.energy["work_on_tire_J"] += dt * float(out[7])
        stored = float(out[0] + out[1])
        self.energy["stored_J"] = stored
        self.energy["dissipated_J"] = (-self.energy["work_on_tire_J"]
                                       - self.energy["work_on_soil_J"] - stored)
        self.contacts = int(self._out[2])
        if self.moment_point is not None:
            # moment of this coupling's nodal forces only (f_con may hold other contacts)
            arm = x[self.nodes] - np.asarray(self.moment_point(), dtype=np.float64)
            m = np.cross(arm, f_con[self.nodes] - before).sum(axis=0)
            self.moment_on_tire = m
            self.tire_moment_impulse += dt * m
        return stored

    def settings(self) -> dict:
        """The coupling's constants, for records (SI, unit-suffixed keys)."""
        return {"every_1": self.every, "dt_tire_s": self.dt_tire, "dt_soil_s": self.dt_soil,
                "dt_soil_cfl_s": self.dt_cfl, "stiffness_N_per_m": self.k_n,
                "damping_N_s_per_m": self.c_n, "tangential_stiffness_N_per_m": self.k_t,
                "friction_angle_deg": self.friction_angle_deg,
                "contact_thickness_m": self.r_p, "facets_1": int(self.facets.shape[0])}

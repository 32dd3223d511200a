"""Weakly compressible SPH solver for an elastic-perfectly plastic Drucker-Prager soil.

The formulation is that of Bui et al. (2008): continuity equation for density, momentum
equation with the Cauchy stress, Monaghan artificial viscosity, Monaghan (2000) / Gray et al.
(2001) artificial stress against the tensile instability, Jaumann stress rate with Hooke's
law and a Drucker-Prager yield surface matched to Mohr-Coulomb (c, phi) with non-associated
flow (dilatancy psi) by return mapping (or, with ``SoilCard(yield_surface="mohr_coulomb")``,
the Mohr-Coulomb surface itself, :func:`fe_backend._kernels.sph_constitutive.mc_return`). Kernel: Wendland C2 with h = ``h_ratio`` x spacing.
Walls: mirror ghosts of a rigid box. Time step: dt = ``cfl`` h / c, c = sqrt((K + 4G/3) / rho).

Layers: the equations are Numba kernels in ``fe_backend/_kernels/sph_*.py``; this class owns
the arrays, keeps them sorted by cell, caches the neighbour list with a skin and calls the
kernels.

Speed (``benchmarks/sph_speed.py``, :meth:`SPHSolver.profile`): a step is eight parallel
loops, each writing only its own particle's row (no atomics; results do not depend on the
thread count): ghosts with sigma/rho^2 and m/rho, artificial stress, pair forces, kick (with
the serial wall-impulse sum), ghost velocities, velocity gradient, stress update, drift (with
the wall reflection and its serial impulse sum). The pair loops are two because the stress is
advanced with the gradient of the new velocity (see :mod:`fe_backend._kernels.sph_rates`); the
force loop stores the in-support pairs and F(r) so that the second loop evaluates no kernel.
The neighbour list (skin ``skin_ratio`` dp) is rebuilt only when a particle has moved half
the skin; its rows list the in-support pairs first, so the support test is a predictable
branch; its indices are unsigned and the pair loops run over zero-based row views, which
spares Numba's negative-index test on every access (15-20 % less CPU in the two pair loops,
bit-identical results). CPU time per phase of one step on one thread (``benchmarks/
sph_speed.py`` bed, 50 653 particles, 38.5 neighbours, 73 listed candidates per row; machine
loaded, load 10 on 2 cores): pair forces 63 ms (68 %), velocity gradient 20.5 ms (22 %), the
other eight loops 9 ms together (93 ms; 103 ms before the unsigned indices). The pair loops
are compute- and load-bound on the in-support pairs: a list without skin (41 instead of 73
candidates per row) saves 4 % of the force loop, packing x, v, rho, m in one row per
particle 4 % (measured with the signed indices), a vectorised (AVX2) form of the pair terms
nothing (:func:`fe_backend._kernels.sph_rates._force_row`). Python's share of a step is about ten kernel calls of ~10 microseconds each
(measured on a loaded machine): under 1 % of a step of the 50 000-particle bed, but most of
a step of a bed of a hundred particles; tools (``apply``/``advance``) are called every step.

References
----------
Bui, H.H., Fukagawa, R., Sako, K., Ohno, S. (2008). Lagrangian meshfree particles method (SPH)
for large deformation and failure flows of geomaterial using elastic-plastic soil constitutive
model. Int. J. Numer. Anal. Meth. Geomech. 32, 1537-1570.
Monaghan, J.J. (2000). SPH without a tensile instability. J. Comput. Phys. 159, 290-311.
Gray, J.P., Monaghan, J.J., Swift, R.P. (2001). SPH elastic dynamics. Comput. Methods Appl.
Mech. Eng. 190, 6641-6662.
Jaky, J. (1944). The coefficient of earth pressure at rest. J. Soc. Hung. Archit. Eng. 78.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np

from rigidring._jit import get_threads, set_threads
from rigidring.params import ParameterError

from fe_backend._kernels import sph_boundary as kb
from fe_backend._kernels import sph_constitutive as kc
from fe_backend._kernels import sph_integrate as ki
from fe_backend._kernels import sph_kernel as kw
from fe_backend._kernels import sph_rates as kr

from .box import Box
from .materials import SoilCard
from .neighbours import CellGrid, NeighbourList
from .particles import SoilParticles

__all__ = ["SPHSettings", "SPHSolver"]


def _no_lap(name: str) -> None:
    """The default phase clock of :meth:`SPHSolver.step`: does nothing."""


def _progress(progress, total: int, default: str):
    """A progress bar (``progress`` True or a description) or a silent stand-in (False)."""
    from rigidring.campaign.progress import progress_bar

    desc = progress if isinstance(progress, str) else default
    return progress_bar(total, desc=desc, unit="step", quiet=not progress)


@dataclass(frozen=True)
class SPHSettings:
    """Numerical settings of the SPH soil (defaults after Bui et al. 2008).

    Parameters
    ----------
    spacing : float (m), initial particle spacing dp
    h_ratio : float (1), smoothing length over spacing, default 1.2 (the study's 1.2)
    skin_ratio : float (1), neighbour-list skin over spacing, default 0.3
    cfl : float (1), dt = cfl h / c, default 0.2
    alpha_viscosity, beta_viscosity : float (1), Monaghan viscosity, default 0.1 and 0
    artificial_stress : float (1), epsilon of the artificial stress, default 0.5 (0: off)
    artificial_stress_exponent : float (1), n of f^n, default 2.55
    gravity : 3 floats (m/s^2), default (0, 0, -9.81)
    damping : float (1/s), mass-proportional damping for settling, default 0
    plastic : bool, Drucker-Prager return mapping on (default) or a purely elastic soil
    dt : float (s) or None, a fixed time step instead of the CFL one
    serial_below : int, beds with fewer particles run their kernels on one thread (the
        ~10 parallel launches per step cost more than they save on small beds), default 20000;
        0 always uses all threads. Results do not depend on it (every kernel is
        thread-count independent).
    """

    spacing: float
    h_ratio: float = 1.2
    skin_ratio: float = 0.3
    cfl: float = 0.2
    alpha_viscosity: float = 0.1
    beta_viscosity: float = 0.0
    artificial_stress: float = 0.5
    artificial_stress_exponent: float = 2.55
    gravity: tuple = (0.0, 0.0, -9.81)
    damping: float = 0.0
    plastic: bool = True
    dt: float | None = None
    serial_below: int = 20000

    def __post_init__(self):
        positive = {"spacing": "m", "h_ratio": "1", "cfl": "1"}
        for name, unit in positive.items():
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(f"SPHSettings.{name} must be > 0 ({unit}), got {value!r}")
        for name in ("skin_ratio", "alpha_viscosity", "beta_viscosity", "artificial_stress",
                     "artificial_stress_exponent", "damping"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ParameterError(f"SPHSettings.{name} must be >= 0, got {value!r}")
        if self.dt is not None and not (math.isfinite(self.dt) and self.dt > 0):
            raise ParameterError(f"SPHSettings.dt must be > 0 s or None, got {self.dt!r}")
        if len(self.gravity) != 3:
            raise ParameterError("SPHSettings.gravity needs 3 components (m/s^2)")
        object.__setattr__(self, "gravity", tuple(float(g) for g in self.gravity))

    @property
    def h(self) -> float:
        """Smoothing length (m)."""
        return self.h_ratio * self.spacing

    def as_dict(self) -> dict:
        return asdict(self)


class SPHSolver:
    """Time integration of a soil particle set in a rigid box.

    Parameters
    ----------
    card : SoilCard
    particles : SoilParticles (copied; the solver reorders rows by cell)
    box : Box
    settings : SPHSettings

    Attributes
    ----------
    t : float (s), time
    dt : float (s), time step
    wall_impulse : (3,) float (N s), impulse the walls gave the soil since the start
    steps : int
    """

    def __init__(self, card: SoilCard, particles: SoilParticles, box: Box,
                 settings: SPHSettings):
        if not isinstance(card, SoilCard):
            raise ParameterError("SPHSolver card must be a SoilCard")
        self.card = card
        self.box = box
        self.settings = settings
        s = settings
        self.h = s.h
        self.c0 = card.p_wave_speed
        self.dt = s.dt if s.dt is not None else s.cfl * self.h / self.c0
        self.gravity = np.array(s.gravity, dtype=float)
        self.alpha_phi, self.alpha_psi, self.k_c = card.drucker_prager()
        self._mc = kc.mohr_coulomb_constants(card.cohesion, card.friction_angle,
                                             card.dilatancy_angle)
        self._stress_weight = kw.stress_weight_table(s.spacing / self.h,
                                                     s.artificial_stress_exponent)
        skin = s.skin_ratio * s.spacing
        self.r_search = 2.0 * self.h + skin
        self.grid = CellGrid(box.lo, box.hi, self.r_search)
        self.neighbours = NeighbourList(self.grid, skin)
        self._lo = np.array(box.lo)
        self._hi = np.array(box.hi)
        self._wall_lo, self._wall_hi = box.wall_flags()
        self._noslip_lo, self._noslip_hi = box.noslip_flags()
        p = particles.copy()
        self.n = p.n
        self.ids = p.ids
        self._alloc(p.x, p.v, p.m, p.rho, p.sigma, 0)
        self.t = 0.0
        self.steps = 0
        self.wall_impulse = np.zeros(3)
        self.yielded = np.zeros(self.n, dtype=np.int8)
        #: compactive plastic volumetric strain of the cap (1), per soil particle
        self.kappa = np.zeros(self.n)
        self.drho = np.zeros(self.n)
        self.dvdt = np.zeros((self.n, 3))
        self.grad_v = np.zeros((self.n, 9))
        self.a_wall = np.zeros((self.n, 3))
        self._impulse = np.zeros((self.n, 3))
        #: rigid tools (objects with ``apply(solver)`` and ``advance(dt)``, e.g.
        #: :class:`fe_backend.soil.tools.CircularPlate`), applied after the pair forces
        self.tools = []
        #: phase clock called after each phase of a step (see :meth:`profile`)
        self._lap = _no_lap
        self._rebuild()

    # ---- state -------------------------------------------------------------------------
    def _alloc(self, x, v, m, rho, sigma, n_ghost):
        n_all = self.n + n_ghost
        self.x = np.zeros((n_all, 3))
        self.v = np.zeros((n_all, 3))
        self.m = np.zeros(n_all)
        self.rho = np.ones(n_all)
        self.sigma = np.zeros((n_all, 6))
        self.rstress = np.zeros((n_all, 6))
        self._has_r = np.zeros(n_all, dtype=np.int8)
        self._sig_r = np.zeros((n_all, 6))
        self._vol = np.zeros(n_all)
        self.x[: self.n] = x[: self.n]
        self.v[: self.n] = v[: self.n]
        self.m[: self.n] = m[: self.n]
        self.rho[: self.n] = rho[: self.n]
        self.sigma[: self.n] = sigma[: self.n]

    def _rebuild(self):
        n = self.n
        order = self.grid.sort_order(self.x[:n])
        x, v, m = self.x[:n][order], self.v[:n][order], self.m[:n][order]
        rho, sigma = self.rho[:n][order], self.sigma[:n][order]
        self.ids = self.ids[order]
        self.yielded = self.yielded[order]
        self.kappa = self.kappa[order]
        self.ghost_parent, self.ghost_code = kb.make_ghosts(
            x, n, self._lo, self._hi, self._wall_lo, self._wall_hi, self.r_search)
        self._alloc(x, v, m, rho, sigma, self.ghost_parent.shape[0])
        self._update_ghosts()
        self.neighbours.build(self.x, n)
        n_cand = self.neighbours.nbr.shape[0]
        self._pair_j = np.zeros(n_cand, dtype=np.uint32)
        self._pair_f = np.zeros(n_cand)
        self._pair_n = np.zeros(n, dtype=np.int64)

    def _update_ghosts(self):
        kb.update_ghosts(self.n, self.ghost_parent, self.ghost_code, self.x, self.v, self.m,
                         self.rho, self.sigma, self._lo, self._hi, self._noslip_lo,
                         self._noslip_hi, self.gravity)

    def _update_sources(self):
        """Ghosts from their parents, and sigma/rho^2 and m/rho of every particle."""
        kb.update_sources(self.n, self.ghost_parent, self.ghost_code, self.x, self.v, self.m,
                          self.rho, self.sigma, self._lo, self._hi, self._noslip_lo,
                          self._noslip_hi, self.gravity, self._sig_r, self._vol)

    def particles(self) -> SoilParticles:
        """A copy of the soil particles' state (rows in the solver's current order)."""
        n = self.n
        return SoilParticles(self.x[:n].copy(), self.v[:n].copy(), self.m[:n].copy(),
                             self.rho[:n].copy(), self.sigma[:n].copy(), self.ids.copy())

    @property
    def n_ghost(self) -> int:
        return self.x.shape[0] - self.n

    # ---- physics -----------------------------------------------------------------------
    def compute_forces(self) -> None:
        """Ghosts, artificial stress and accelerations ``dvdt``, ``a_wall`` at the current
        state (also stores the in-support pairs for :meth:`compute_velocity_gradient`)."""
        s = self.settings
        self._update_sources()
        self._lap("ghosts_and_factors")
        n_all = self.x.shape[0]
        if s.artificial_stress > 0:
            kc.artificial_stress(n_all, self.sigma, self.rho, s.artificial_stress,
                                 self.rstress, self._has_r)
        else:
            self._has_r[:] = 0
        self._lap("artificial_stress")
        nl = self.neighbours
        kr.pair_forces(self.n, self.x, self.v, self.m, self.rho, self._sig_r,
                       self.rstress, self._has_r, nl.start, nl.nbr, self.h, self.c0,
                       s.alpha_viscosity, s.beta_viscosity, self._stress_weight, self.dvdt,
                       self.a_wall, self._pair_j, self._pair_f, self._pair_n)
        self._lap("pair_forces")

    def compute_velocity_gradient(self) -> None:
        """Ghost velocities and ``drho``, ``grad_v`` over the pairs found by the last
        :meth:`compute_forces` (positions unchanged since)."""
        kb.update_ghost_velocities(self.n, self.ghost_parent, self.ghost_code, self.v,
                                   self._noslip_lo, self._noslip_hi)
        self._lap("ghost_velocities")
        kr.pair_velocity_gradient(self.n, self.x, self.v, self.m, self._vol,
                                  self.neighbours.start, self._pair_j, self._pair_f,
                                  self._pair_n, self.drho, self.grad_v)
        self._lap("velocity_gradient")

    def step(self, damping: float | None = None) -> None:
        """Advance one time step ``dt`` (symplectic Euler, see
        :mod:`fe_backend._kernels.sph_integrate`); ``damping`` (1/s) overrides the settings'."""
        if self.neighbours.needs_rebuild(self.x, self.n):
            self._lap("rebuild_check")
            self._rebuild()
            self._lap("rebuild")
        else:
            self._lap("rebuild_check")
        n = self.n
        c_d = self.settings.damping if damping is None else float(damping)
        self.compute_forces()
        for tool in self.tools:
            tool.apply(self)
        self._lap("tools_apply")
        # the wall impulse is summed in serial order (the same on any number of threads)
        self.wall_impulse += ki.kick_with_wall_impulse(n, self.v, self.dvdt, self.a_wall,
                                                       self.m, self.gravity, c_d, self.dt)
        self._lap("kick")
        self.compute_velocity_gradient()
        card = self.card
        if card.yield_surface == "mohr_coulomb" and self.settings.plastic:
            kc.update_stress_mc(n, self.sigma, self.grad_v, self.dt, card.bulk_modulus,
                                card.shear_modulus, *self._mc, self.yielded, self.kappa,
                                1 if card.has_cap else 0,
                                card.cap_pressure if card.has_cap else 0.0,
                                card.cap_modulus, card.cap_law_code, card.cap_param)
        elif card.has_cap and self.settings.plastic:
            kc.update_stress_cap(n, self.sigma, self.grad_v, self.dt, card.bulk_modulus,
                                 card.shear_modulus, self.alpha_phi, self.alpha_psi, self.k_c,
                                 self.yielded, self.kappa, card.cap_pressure,
                                 card.cap_modulus, card.cap_law_code, card.cap_param)
        else:
            kc.update_stress(n, self.sigma, self.grad_v, self.dt, card.bulk_modulus,
                             card.shear_modulus, self.alpha_phi, self.alpha_psi, self.k_c,
                             1 if self.settings.plastic else 0, self.yielded)
        self._lap("stress_update")
        self.wall_impulse += ki.drift_and_reflect(n, self.x, self.v, self.m, self.rho,
                                                  self.drho, self.dt, self._lo, self._hi,
                                                  self._wall_lo, self._wall_hi, self._impulse)
        self._lap("drift")
        for tool in self.tools:
            tool.advance(self.dt)
        self._lap("tools_advance")
        self.t += self.dt
        self.steps += 1

    def run(self, n_steps: int, damping: float | None = None, progress=False) -> None:
        """Advance ``n_steps`` steps (on one thread if the bed is smaller than
        ``settings.serial_below`` particles).

        ``progress``: False (default) or True / a description (str) for a progress bar with
        rate and ETA on stderr (:func:`rigidring.campaign.progress_bar`: shown only on a
        terminal with tqdm installed and ``RIGIDRING_PROGRESS`` not 0; silent otherwise).
        """
        n_steps = int(n_steps)
        serial = self.n < self.settings.serial_below
        threads = get_threads()
        bar = _progress(progress, n_steps, "SPH soil")
        every = max(1, n_steps // 500)
        if serial:
            set_threads(1)
        try:
            for k in range(n_steps):
                self.step(damping)
                if (k + 1) % every == 0 or k + 1 == n_steps:
                    bar.update(every if (k + 1) % every == 0 else (k + 1) % every)
        finally:
            bar.close()
            if serial:
                set_threads(threads)

    def profile(self, n_steps: int, damping: float | None = None,
                clock: str = "wall") -> dict:
        """Run ``n_steps`` steps (as :meth:`run`) timing each phase of a step: returns
        {phase: seconds summed over the steps} with the phases ``rebuild_check``, ``rebuild``
        (neighbour list, sorting and ghosts; only on the steps that rebuilt),
        ``ghosts_and_factors``, ``artificial_stress``, ``pair_forces``, ``tools_apply``,
        ``kick``, ``ghost_velocities``, ``velocity_gradient``, ``stress_update``, ``drift``,
        ``tools_advance``, and ``rebuilds`` (int).

        ``clock``: ``"wall"`` (default, :func:`time.perf_counter`) or ``"cpu"``
        (:func:`time.process_time`, the process's CPU seconds: on one thread the figure
        that stays meaningful when other jobs share the machine)."""
        import time

        clocks = {"wall": time.perf_counter, "cpu": time.process_time}
        if clock not in clocks:
            raise ValueError(f"SPHSolver.profile clock must be 'wall' or 'cpu', got {clock!r}")
        now_s = clocks[clock]
        times = {}
        last = [now_s()]
        builds = self.neighbours.builds

        def lap(name):
            now = now_s()
            times[name] = times.get(name, 0.0) + now - last[0]
            last[0] = now

        self._lap = lap
        try:
            for _ in range(int(n_steps)):
                last[0] = now_s()
                self.run(1, damping)
        finally:
            self._lap = _no_lap
        times["rebuilds"] = self.neighbours.builds - builds
        return times

    def settle(self, duration: float, damping: float | None = None, progress=False) -> None:
        """Run ``duration`` (s) with mass-proportional damping (1/s; default: critical for the
        bed's first vertical mode, 2 pi c / (4 H)), then zero the velocities. ``progress``
        as in :meth:`run` (default description "SPH settle")."""
        if damping is None:
            height = float(np.ptp(self.x[: self.n, 2])) + self.settings.spacing
            damping = 2.0 * math.pi * self.c0 / (4.0 * height)
        if progress is True:
            progress = "SPH settle"
        self.run(int(math.ceil(duration / self.dt)), damping, progress=progress)
        self.v[: self.n] = 0.0

    def set_geostatic(self, k0: float | None = None, surface: float | None = None) -> None:
        """Set the at-rest stress: sigma_zz = rho g (z - surface) (compression negative),
        sigma_xx = sigma_yy = K0 sigma_zz, shear 0. With a compaction cap the soil is set
        normally consolidated: kappa puts the cap at the geostatic mean pressure
        (:meth:`SoilCard.cap_strain_at`).

        Parameters
        ----------
        k0 : float (1), default Jaky's 1 - sin(phi)
        surface : float (m), height of the free surface, default the top particles' height
            plus half a spacing
        """
        n = self.n
        if k0 is None:
            k0 = self.card.k0_jaky
        if surface is None:
            surface = float(self.x[:n, 2].max()) + 0.5 * self.settings.spacing
        g = -self.gravity[2]
        depth = np.maximum(surface - self.x[:n, 2], 0.0)
        szz = -self.rho[:n] * g * depth
        self.sigma[:n] = 0.0
        self.sigma[:n, 2] = szz
        self.sigma[:n, 0] = k0 * szz
        self.sigma[:n, 1] = k0 * szz
        if self.card.has_cap:
            self.kappa[:] = self.card.cap_strain_at(-(1.0 + 2.0 * k0) * szz / 3.0)

    # ---- diagnostics -------------------------------------------------------------------
    def momentum(self) -> np.ndarray:
        """Total linear momentum of the soil (kg m/s)."""
        n = self.n
        return (self.m[:n, None] * self.v[:n]).sum(axis=0)

    def neighbour_counts(self) -> np.ndarray:
        """Neighbours inside the kernel support (r < 2h) of every soil particle."""
        return self.neighbours.counts_within(self.x, 2.0 * self.h)

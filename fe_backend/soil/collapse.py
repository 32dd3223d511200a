"""Granular column collapse in the SPH soil: run-out against the column's aspect ratio.

Geometry (quasi-2-D, as Lube et al. 2005's channel experiments): a rectangular column of
length L0 (along x) and height H0 = a L0 stands against a back wall x = 0 on a floor z = 0, in
a slab of ``width_layers`` particle layers between two frictionless (free-slip mirror) side
walls y = 0 and y = W, which makes the flow plane (no variation along y). At t = 0 the gate
x = L0 is removed instantaneously (the column starts from the geostatic state of the confined
column, sigma_zz = -rho g depth, sigma_xx = sigma_yy = K0 sigma_zz, Jaky's K0 = 1 - sin phi).
The back wall is free-slip; the floor is rough: by default a free-slip mirror floor with
Coulomb friction tan(phi_b) on each particle's floor normal force (phi_b = phi: the soil
shears against itself), see :class:`RoughFloor`.

Compared scaling (Lube, Huppert, Sparks & Freundt 2005, Phys. Rev. E 72, 041301: quasi-2-D
collapses in a channel, sand, sugar, rice and couscous with phi of about 30-35 deg):
(L_inf - L0) / L0 = 1.2 a for a < 1.8 and 1.9 a^(2/3) for a > 2.8 (no fit is published for the
transition 1.8 < a < 2.8; :func:`lube_2005_runout` refuses it). The axisymmetric scaling of
Lube et al. (2004, JFM 508: (r_inf - r0)/r0 = 1.24 a for a < 1.7, 1.6 a^(1/2) beyond) is for
a cylinder and is not the one to compare a plane slab with; Bui et al. (2008) likewise
simulated plane (2-D) collapses. The constants are quoted as cited in the SPH and DEM
literature on these experiments; the original text could not be checked here. Balmforth and
Kerswell (2005), in the same geometry, fit (L_inf - L0) / L0 ~ a^(0.9 +- 0.1) in wide
channels and report that the constants of such scalings depend clearly on the material
(its basal and internal friction angles), so a 10 % agreement with one fit is a test of the
order of that scatter.

Measured quantities (all from the particles, SI):

* deposit thickness profile h(x) = sum of nominal particle volumes m / rho0 in bins of one
  spacing along x, divided by bin width x slab width (so a full particle layer is one
  spacing thick, independent of the particles' current density);
* run-out front L(t): the far edge of the deposit, the run of bins at least
  ``front_threshold`` spacings thick (default 1: one full particle layer) that starts at the
  back wall; isolated particles and clumps thrown ahead of the deposit are not the front
  (the farthest such bin, detached or not, is recorded too: ``front_farthest``);
* final height H_inf: the highest particle top (z + dp/2) at rest;
* time to rest: the first sample after the kinetic-energy peak where the kinetic energy of
  the deposit (the particles behind the front + 2 spacings) is below ``rest_fraction``
  (default 1e-3) of its peak. Single particles that left the deposit are not counted: alone
  on the floor a c = 0 particle has no stress and hence no traction from a no-slip floor.

Three remedies are part of the rig, each measured before it was added (a = 1, L0 = 0.1 m,
dp = L0 / 20, phi = 30 deg; the findings behind ``tests/fe_backend/soil/test_sph_collapse.py``):

1. the solver's no-slip mirror floor carries no shear traction. Its ghosts reverse the
   velocity but also reflect the stress, flipping tau_xz and tau_yz, so in the momentum
   equation the ghosts cancel the particle's own shear stress; the shear stress that the
   reversed ghost velocity builds in the bottom layer then pushes that layer forward against
   the layer above. Measured: the bottom layer slid at twice the speed of the layers above,
   the column spread as a frictionless sheet to the end of the channel (run-out > 4 L0,
   the draft's 3.98 L0 was the channel end). For a no-slip face the ghost's shear stress must
   be even (continuous traction), not odd; the solver's ghosts keep it even now
   (:func:`fe_backend._kernels.sph_boundary.update_ghosts`, ``floor="noslip"``). With it the a = 1 column stops at a run-out of 1.60 L0, but
   single particles that leave the deposit carry no stress (c = 0, apex) and hence feel no
   traction: they slide on as a thin sheet and make the front ill-defined (1.4-2.5 L0
   depending on the thickness threshold).
2. the default floor is therefore Coulomb friction on a free-slip mirror floor: the floor's
   normal force on each particle is the z-force of its floor ghosts, and friction opposes
   sliding up to tan(phi_b) times it (:func:`_floor_coulomb`), which also stops single
   particles (a grain on a rough floor). Measured at a = 1: run-out 1.25 L0 by every front
   definition (thickness threshold 1 or 1/2 layer, smoothed or not: 1.25-1.5; 99th
   percentile of x: 1.28); a block launched on it stops after v0^2 / (2 mu g).
3. a density floor (``density_floor``, default 0.5 rho0): the continuity equation lets a
   particle at the thinning toe lose density without bound while its neighbours separate (a
   c = 0 soil carries no tension: it sits on the apex, sigma = 0). Measured: rho fell below
   0.05 rho0 and went negative at t = 0.1 s (solver's no-slip floor) or t = 0.5 s (remedy 1), after
   which sigma / rho^2 blew up (NaN). A granular soil cannot be looser than its loosest
   packing: the particle's volume is capped at m / (density_floor rho0).

Measured (``python examples/sph_column_collapse.py``, phi = phi_b = 30 deg, one thread, 24 Dec
2026, run-out (L_inf - L0) / L0 over Lube's at a = 0.5, 1, 1.5, 3, 4): 0.97, 1.13, 0.83, 0.81,
1.00 at the sweep's spacings (L0/24 ... L0/10; H_inf / H0 1.00, 0.85, 0.70, 0.47, 0.39), and
1.07, 1.22, 1.23, 0.98, 1.14 with every spacing divided by 1.5 (``--refine 1.5``): the
acceptance's 10 % is not met, and the run-out still grows with resolution. The farthest
full bin gives 1.11, 1.79, 1.42, 1.24, 1.50 (1.39, 1.58, 1.53, 1.54, 1.34 refined): the toe
is a sheet about one layer thick that breaks into clumps, which is why the front is the end
of the connected deposit. Mohr-Coulomb instead of the plane-strain Drucker-Prager cone (phi
30 deg in every stress state): 0.96, 1.11, 0.73 at a = 1, 1.5, 3; the cone at phi = 33 deg:
0.88, 0.94, 0.61 (the cone's plane-strain match with psi = 0 is the Mohr-Coulomb angle
asin(3 alpha_phi) = 28.7 deg for phi = 30 deg).

Resolution study (25 Dec 2026 UTC, one thread, ``ColumnCollapseRig`` with the sweep's spacings
divided by 1, 1.5, 2): run-out / Lube 0.97 / 1.07 / 1.08 (a = 0.5), 1.13 / 1.22 / 1.33 (a = 1),
0.83 / 1.23 / 1.28 (a = 1.5), 0.81 / 0.98 / 1.00 (a = 3), 1.00 / 1.14 / 1.20 (a = 4). The
front converges from below (a = 0.5 and 3 within 2 % between the two finer spacings; a = 1
still +9 %), towards run-outs 20-35 % longer than Lube's at a = 1, 1.5 and 4: this card
(phi 30 deg by the plane-strain cone, 28.7 deg in Mohr-Coulomb terms, floor phi_b 30 deg,
rate-independent) is more mobile than Lube's sands, and the coarse sweep's agreement at
a = 4 was under-resolution. Part of the resolution dependence is Monaghan's viscosity
(stress ~ alpha rho c h |grad v|, Reynolds number U H / (alpha c h / 10) about 70 here):
alpha 0.02 instead of 0.1 moves a = 1 at the base spacing as far as halving the spacing
does (volume quantiles: the 98 % of the deposit volume behind x reads 1.21 L0 with alpha
0.02, 1.07 / 1.15 / 1.20 L0 with alpha 0.1 at the three spacings). A volume quantile
converges sooner than the thickness front (a = 3: 4.09 L0 at both finer spacings) but is
not a front: at a = 0.5 most of the column does not move, and its 98 % quantile lies at
0.44 L0 where the front is at 0.65 L0.

Figures measured before 24 Dec 2026 (0.90, 1.04, 1.15, 1.06, 1.15 of Lube's, farthest full
bin) came from an asymmetric slab: before the per-face mirror reach of c0319d7 a particle
2.5 spacings from one side wall of the 4-layer slab (reach 2.7 spacings) was mirrored
through that wall only, not through the other one 1.5 spacings away, so the two walls were
not mirror images of each other. A 6-layer slab (no particle near both walls) gives the
present figures with both the old and the new ghosts (a = 1.5: 1.424 farthest, to the last
digit), and the ghosts now mirror a particle through both faces of an axis when it is near
both (:mod:`fe_backend._kernels.sph_boundary`).

References
----------
Lube, G., Huppert, H.E., Sparks, R.S.J., Freundt, A. (2005). Collapses of two-dimensional
granular columns. Phys. Rev. E 72, 041301.
Lube, G., Huppert, H.E., Sparks, R.S.J., Hallworth, M.A. (2004). Axisymmetric collapses of
granular columns. J. Fluid Mech. 508, 175-199.
Balmforth, N.J., Kerswell, R.R. (2005). Granular collapse in two dimensions. J. Fluid Mech.
538, 399-428.
Bui, H.H., Fukagawa, R., Sako, K., Ohno, S. (2008). Int. J. Numer. Anal. Meth. Geomech. 32,
1537-1570 (Sec. 5: 2-D collapse of aluminium bars, E = 0.84 MPa, nu = 0.3, phi = 19.8 deg).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from rigidring._jit import njit_parallel, prange
from rigidring.params import ParameterError
from rigidring.records import Record

from fe_backend._kernels.sph_kernel import wendland_f

from .box import Box
from .materials import SoilCard
from .particles import lattice_block
from .solver import SPHSettings, SPHSolver

__all__ = ["ColumnCollapseRig", "CollapseResult", "RoughFloor", "lube_2005_runout",
           "deposit_profile", "front_position", "default_collapse_card"]

G = 9.81


def lube_2005_runout(aspect_ratio: float) -> float:
    """(L_inf - L0) / L0 (1) of Lube et al. (2005)'s quasi-2-D collapses: 1.2 a for a <= 1.8,
    1.9 a^(2/3) for a >= 2.8; raises ``ParameterError`` in the unfitted transition."""
    a = float(aspect_ratio)
    if not (math.isfinite(a) and a > 0):
        raise ParameterError(f"aspect_ratio must be > 0, got {aspect_ratio!r}")
    if a <= 1.8:
        return 1.2 * a
    if a >= 2.8:
        return 1.9 * a ** (2.0 / 3.0)
    raise ParameterError(f"aspect_ratio {a} is in Lube et al. (2005)'s transition 1.8 < a < 2.8 "
                         "where no run-out fit is published")


def default_collapse_card() -> SoilCard:
    """Cohesionless sand of the collapse rig: rho 1500 kg/m^3, E = 0.84 MPa and nu = 0.3 (Bui
    et al. 2008's collapse card; E >> rho g H0, so the elastic strain stays below 0.5 % for
    H0 <= 0.4 m), c = 0, phi = 30 deg (Lube's sands: 30-35 deg), psi = 0."""
    return SoilCard.from_young(1500.0, 0.84e6, 0.3, 0.0, math.radians(30.0), 0.0,
                               name="collapse_sand")


# ---- kernel (flat arrays; see RoughFloor) ------------------------------------------------
@njit_parallel
def _floor_coulomb(n, x, v, m, rho, sigma, start, nbr, h, c0, alpha, code, mu, dt, dvdt,
                   a_wall, normal):
    """Coulomb friction (coefficient ``mu``) of the box floor on the first ``n`` particles.

    The floor's normal force on particle i is the z-component of the pair forces of its
    floor ghosts (the ghosts whose code mirrors through the low z face; stress and Monaghan
    viscosity terms of :mod:`fe_backend._kernels.sph_rates`), N_i = m_i max(a_z, 0) (N, into
    ``normal``). The friction acceleration opposes the tangential velocity the particle
    would have after the kick, v_t' = v_t + dt a_t, and is at most mu N_i / m_i and at most
    what stops it in the step: a_f = -min(mu N_i / m_i, |v_t'| / dt) v_t' / |v_t'|
    (static friction included)."""
    support2 = 4.0 * h * h
    h2 = h * h
    for i in prange(n):
        az = 0.0
        ri2 = 1.0 / (rho[i] * rho[i])
        row = nbr[start[i]:start[i + 1]]
        for k in range(row.shape[0]):
            j = row[k]
            if j < n or (code[j - n] // 9) != 1:
                continue
            dx0 = x[i, 0] - x[j, 0]
            dx1 = x[i, 1] - x[j, 1]
            dx2 = x[i, 2] - x[j, 2]
            r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
            if r2 >= support2:
                continue
            rj2 = 1.0 / (rho[j] * rho[j])
            vx = ((v[i, 0] - v[j, 0]) * dx0 + (v[i, 1] - v[j, 1]) * dx1
                  + (v[i, 2] - v[j, 2]) * dx2)
            mu_ij = h * min(vx, 0.0) / (r2 + 0.01 * h2)
            pi_ij = -alpha * c0 * mu_ij / (0.5 * (rho[i] + rho[j]))
            t2 = sigma[i, 2] * ri2 + sigma[j, 2] * rj2 - pi_ij
            t4 = sigma[i, 4] * ri2 + sigma[j, 4] * rj2
            t5 = sigma[i, 5] * ri2 + sigma[j, 5] * rj2
            f = wendland_f(math.sqrt(r2), h) * m[j]
            az += f * (t4 * dx0 + t5 * dx1 + t2 * dx2)
        normal[i] = m[i] * max(az, 0.0)
        if az <= 0.0:
            continue
        u0 = v[i, 0] + dt * dvdt[i, 0]
        u1 = v[i, 1] + dt * dvdt[i, 1]
        speed = math.sqrt(u0 * u0 + u1 * u1)
        if speed == 0.0:
            continue
        af = min(mu * az, speed / dt) / speed
        dvdt[i, 0] -= af * u0
        dvdt[i, 1] -= af * u1
        a_wall[i, 0] -= af * u0
        a_wall[i, 1] -= af * u1


class RoughFloor:
    """Rigid tool (``apply(solver)``, ``advance(dt)``) for a rough box floor, and the density cap.

    Parameters
    ----------
    friction : float (1) or None
        Coulomb friction coefficient mu_b = tan(phi_b) of the floor (used with a free-slip
        floor face: :func:`_floor_coulomb` adds mu_b N_i opposing each floor particle's
        sliding); None: no Coulomb friction (a no-slip floor face carries its own shear
        traction through the ghosts, module docstring remedy 1).
    density_floor : float (1), smallest density as a fraction of the card's, default 0.5
        (0: no cap); see the module docstring.

    Attributes
    ----------
    normal : (n,) float (N), floor normal force on each particle at the last step
        (Coulomb mode)
    """

    def __init__(self, friction: float | None = None, density_floor: float = 0.5):
        if friction is not None and not (math.isfinite(friction) and friction >= 0.0):
            raise ParameterError(f"RoughFloor.friction must be >= 0 (1) or None, got "
                                 f"{friction!r}")
        if not (math.isfinite(density_floor) and 0.0 <= density_floor < 1.0):
            raise ParameterError(f"RoughFloor.density_floor must be in [0, 1), got "
                                 f"{density_floor!r}")
        self.friction = None if friction is None else float(friction)
        self.density_floor = float(density_floor)
        self.normal = np.zeros(0)
        self._solver = None

    def apply(self, solver) -> None:
        self._solver = solver
        if self.friction is None:
            return
        nl = solver.neighbours
        if self.normal.shape[0] != solver.n:
            self.normal = np.zeros(solver.n)
        _floor_coulomb(solver.n, solver.x, solver.v, solver.m, solver.rho, solver.sigma,
                       nl.start, nl.nbr, solver.h, solver.c0, solver.settings.alpha_viscosity,
                       solver.ghost_code, self.friction, solver.dt, solver.dvdt, solver.a_wall,
                       self.normal)

    def advance(self, dt: float) -> None:
        s = self._solver
        if s is None or self.density_floor == 0.0:
            return
        n = s.n
        np.maximum(s.rho[:n], self.density_floor * s.card.density, out=s.rho[:n])


# ---- measurements ------------------------------------------------------------------------
def deposit_profile(x: np.ndarray, m: np.ndarray, density: float, spacing: float,
                    width: float) -> tuple[np.ndarray, np.ndarray]:
    """Bin edges (m, from x = 0) and deposit thickness (m) per bin of one ``spacing`` along x:
    sum of nominal volumes m / ``density`` (kg, kg/m^3) in the bin / (spacing ``width``)."""
    xb = np.floor(np.maximum(x[:, 0], 0.0) / spacing).astype(np.int64)
    vol = np.bincount(xb, weights=m / density)
    edges = spacing * np.arange(vol.shape[0] + 1)
    return edges, vol / (spacing * width)


def _fronts(edges, thick, spacing, threshold):
    """(connected, farthest) deposit fronts (m) of a profile (see :func:`front_position`)."""
    full = thick >= threshold * spacing * (1.0 - 1e-9)
    thin = np.nonzero(~full)[0]
    connected = float(edges[int(thin[0]) if thin.size else full.shape[0]])
    idx = np.nonzero(full)[0]
    return connected, (float(edges[idx[-1] + 1]) if idx.size else 0.0)


def front_position(x, m, density, spacing, width, threshold: float = 1.0,
                   connected: bool = True) -> float:
    """Far edge (m) of the deposit (see :func:`deposit_profile`): ``connected`` (default)
    the last bin of the run of bins at least ``threshold`` spacings thick that starts at the
    back wall (a clump that left the deposit, however thick, is not its front); else the
    far edge of the farthest such bin. 0 if the first bin is thinner."""
    edges, thick = deposit_profile(x, m, density, spacing, width)
    return _fronts(edges, thick, spacing, threshold)[0 if connected else 1]


@dataclass(frozen=True)
class CollapseResult:
    """Outcome of :meth:`ColumnCollapseRig.run` (SI).

    Attributes
    ----------
    aspect_ratio : float (1), H0 / L0
    length, height : float (m), L0 and H0
    runout : float (m), L_inf - L0 (front at rest minus the initial length)
    runout_ratio : float (1), (L_inf - L0) / L0
    final_height : float (m), H_inf
    time_to_rest : float (s) or None when the deposit was not at rest by ``max_time``
    volume_ratio : float (1), sum m / rho at the end over the same at the start
    record : Record (kind ``column_collapse``), front, height and kinetic energy over time
    """

    aspect_ratio: float
    length: float
    height: float
    runout: float
    runout_ratio: float
    final_height: float
    time_to_rest: float | None
    volume_ratio: float
    record: Record
    x: np.ndarray = field(repr=False)

    def as_dict(self) -> dict:
        return {"aspect_ratio_1": self.aspect_ratio, "length_m": self.length,
                "height_m": self.height, "runout_m": self.runout,
                "runout_ratio_1": self.runout_ratio, "final_height_m": self.final_height,
                "final_height_ratio_1": self.final_height / self.height,
                "time_to_rest_s": self.time_to_rest, "volume_ratio_1": self.volume_ratio,
                "runout_farthest_ratio_1": (float(self.record.columns["front_farthest"][-1])
                                            - self.length) / self.length}


@dataclass(frozen=True)
class ColumnCollapseRig:
    """Quasi-2-D granular column collapse (module docstring: geometry, measures, remedies).

    Parameters
    ----------
    aspect_ratio : float (1), a = H0 / L0, default 1
    length : float (m), initial column length L0 (gate at x = L0), default 0.1
    card : SoilCard or None, default :func:`default_collapse_card` (c = 0, phi = 30 deg)
    spacing : float (m) or None, particle spacing, default L0 / 20
    width_layers : int, particle layers across the slab (free-slip side walls), default 4
        (the fewest for which every kernel support near a side wall is completed by the
        mirror ghosts of one wall only)
    box_length : float (m) or None, x extent of the channel, default L0 (3 + 2.5 a)
    max_time : float (s) or None, default 12 sqrt(H0 / g) + 4 sqrt(L0 / g)
    rest_fraction : float (1), kinetic energy over its peak that counts as rest, default 1e-3
    front_threshold : float (spacings), deposit thickness that defines the front, default 1
    density_floor : float (1), :class:`RoughFloor`'s density cap, default 0.5
    floor : str, ``"coulomb"`` (default: free-slip mirror floor plus Coulomb friction
        tan(phi_b) on the floor's normal force, :class:`RoughFloor`) or ``"noslip"`` (no-slip
        mirror floor; its ghosts carry the shear traction)
    basal_friction_angle : float (rad) or None, phi_b of the Coulomb floor, default the
        card's friction angle (a rough floor: the soil shears against itself)
    sample_interval : float (s), time between samples, default 0.01
    settings : dict, further :class:`SPHSettings` fields (``cfl``, ``alpha_viscosity``, ...)
    """

    aspect_ratio: float = 1.0
    length: float = 0.1
    card: SoilCard | None = None
    spacing: float | None = None
    width_layers: int = 4
    box_length: float | None = None
    max_time: float | None = None
    rest_fraction: float = 1e-3
    front_threshold: float = 1.0
    density_floor: float = 0.5
    floor: str = "coulomb"
    basal_friction_angle: float | None = None
    sample_interval: float = 0.01
    settings: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("aspect_ratio", "length", "rest_fraction", "front_threshold",
                     "sample_interval"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(f"ColumnCollapseRig.{name} must be > 0, got {value!r}")
        for name in ("spacing", "box_length", "max_time"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ParameterError(f"ColumnCollapseRig.{name} must be > 0 (m or s) or None, "
                                     f"got {value!r}")
        if not (isinstance(self.width_layers, int) and self.width_layers >= 4):
            raise ParameterError("ColumnCollapseRig.width_layers must be an int >= 4 (a "
                                 f"thinner slab leaves kernels incomplete), got "
                                 f"{self.width_layers!r}")
        if self.floor not in ("coulomb", "noslip"):
            raise ParameterError(f"ColumnCollapseRig.floor must be 'coulomb' or 'noslip', got "
                                 f"{self.floor!r}")
        phi_b = self.basal_friction_angle
        if phi_b is not None and not (math.isfinite(phi_b) and 0.0 <= phi_b < 0.5 * math.pi):
            raise ParameterError("ColumnCollapseRig.basal_friction_angle must be in [0, pi/2) "
                                 f"rad or None, got {phi_b!r}")
        if self.card is not None and not isinstance(self.card, SoilCard):
            raise ParameterError("ColumnCollapseRig.card must be a SoilCard or None")
        dp = self.dp
        if self.height < 2 * dp or self.length < 2 * dp:
            raise ParameterError(f"ColumnCollapseRig: the column {self.length} x {self.height} m "
                                 f"needs at least 2 particles of spacing {dp} m each way")

    @property
    def dp(self) -> float:
        """Particle spacing (m)."""
        return self.spacing if self.spacing is not None else self.length / 20.0

    def floor_friction(self, card: SoilCard) -> float | None:
        """Coulomb coefficient tan(phi_b) (1) of the floor, None for the no-slip floor."""
        if self.floor != "coulomb":
            return None
        phi_b = card.friction_angle if self.basal_friction_angle is None else \
            self.basal_friction_angle
        return math.tan(phi_b)

    @property
    def height(self) -> float:
        """H0 = a L0 (m)."""
        return self.aspect_ratio * self.length

    def build(self) -> SPHSolver:
        """The solver with the geostatic column, the gate already removed, and the floor tool."""
        card = self.card or default_collapse_card()
        dp, L0, H0 = self.dp, self.length, self.height
        width = self.width_layers * dp
        nx, nz = int(round(L0 / dp)), int(round(H0 / dp))
        parts = lattice_block((0, 0, 0), (nx * dp, width, nz * dp), dp, card.density)
        x_len = self.box_length or L0 * (3.0 + 2.5 * self.aspect_ratio)
        friction = self.floor_friction(card)
        coulomb = friction is not None
        box = Box((0.0, 0.0, 0.0), (x_len, width, 1.5 * H0 + 4 * dp), open_faces=("z+",),
                  noslip_faces=() if coulomb else ("z-",))
        solver = SPHSolver(card, parts, box, SPHSettings(spacing=dp, **self.settings))
        solver.set_geostatic(surface=nz * dp)
        solver.tools.append(RoughFloor(friction, self.density_floor))
        return solver

    def run(self) -> CollapseResult:
        """Release the column and run until rest (or ``max_time``)."""
        solver = self.build()
        dp, L0, H0 = self.dp, self.length, self.height
        L0 = int(round(L0 / dp)) * dp
        H0 = int(round(H0 / dp)) * dp
        width = self.width_layers * dp
        rho0 = solver.card.density
        n = solver.n
        vol0 = float((solver.m[:n] / solver.rho[:n]).sum())
        t_max = self.max_time or 12.0 * math.sqrt(H0 / G) + 4.0 * math.sqrt(L0 / G)
        every = max(1, int(round(self.sample_interval / solver.dt)))
        ts, fronts, farthest, heights, kes, ke_all = [0.0], [L0], [L0], [H0], [0.0], [0.0]
        ke_peak, t_rest = 0.0, None
        while solver.t < t_max:
            solver.run(every)
            x, v, m = solver.x[:n], solver.v[:n], solver.m[:n]
            if not np.all(np.isfinite(x)):
                raise FloatingPointError(f"column collapse (a = {self.aspect_ratio}) diverged "
                                         f"at t = {solver.t:.4f} s")
            ke_i = 0.5 * m * (v * v).sum(axis=1)
            front, far = _fronts(*deposit_profile(x, m, rho0, dp, width), dp,
                                 self.front_threshold)
            farthest.append(far)
            ke = float(ke_i[x[:, 0] <= front + 2.0 * dp].sum())
            ts.append(solver.t)
            fronts.append(front)
            heights.append(float(x[:, 2].max()) + 0.5 * dp)
            kes.append(ke)
            ke_all.append(float(ke_i.sum()))
            if ke > ke_peak:
                ke_peak = ke
            elif ke < self.rest_fraction * ke_peak:
                t_rest = solver.t
                break
        vol = float((solver.m[:n] / solver.rho[:n]).sum())
        runout = fronts[-1] - L0
        rig = {"aspect_ratio_1": self.aspect_ratio, "length_m": L0, "height_m": H0,
               "spacing_m": dp, "width_m": width, "width_layers_1": self.width_layers,
               "rest_fraction_1": self.rest_fraction,
               "front_threshold_1": self.front_threshold,
               "density_floor_1": self.density_floor,
               "sample_interval_s": self.sample_interval, "max_time_s": t_max,
               "floor": self.floor, "basal_friction_1": self.floor_friction(solver.card),
               "back_wall": "free-slip",
               "side_walls": "free-slip"}
        record = Record.from_columns(
            "column_collapse",
            {"t_s": np.array(ts), "front_m": np.array(fronts), "runout_m": np.array(fronts) - L0,
             "front_farthest_m": np.array(farthest),
             "height_m": np.array(heights), "kinetic_energy_J": np.array(kes),
             "kinetic_energy_all_J": np.array(ke_all)},
            condition={}, rig=rig, source="fe_backend.soil.collapse.ColumnCollapseRig",
            descriptions={"t_s": "time since the gate was removed",
                          "front_m": "far edge of the deposit: the run of bins at least "
                                     "front_threshold spacings thick from the back wall",
                          "front_farthest_m": "far edge of the farthest bin at least "
                                              "front_threshold spacings thick",
                          "runout_m": "front minus the initial column length L0",
                          "height_m": "highest particle top",
                          "kinetic_energy_J": "kinetic energy of the particles behind the "
                                              "front + 2 spacings (the deposit)",
                          "kinetic_energy_all_J": "kinetic energy of all particles"},
            sph_settings=asdict(solver.settings), soil_card=solver.card.as_dict(),
            time_to_rest_s=t_rest)
        return CollapseResult(self.aspect_ratio, L0, H0, runout, runout / L0, heights[-1],
                              t_rest, vol / vol0, record, solver.x[:n].copy())

"""Soil material cards: the direct card of the SPH solver and the reference study's card form.

A :class:`SoilCard` is what the solver uses: density, bulk and shear moduli, Mohr-Coulomb
cohesion and friction angle, dilatancy angle (SI: kg/m^3, Pa, Pa, Pa, rad, rad). The
Drucker-Prager constants follow from (c, phi, psi) by the plane-strain match of Bui et al.
(2008, Eq. 22).

A card may carry a compaction cap (``cap_pressure`` p_c0, ``cap_modulus`` H and the named
hardening law ``cap_law``): the mean pressure p = -I1 / 3 (compression positive) is bounded by
p_c(kappa), kappa the compactive plastic volumetric strain: the power law
p_c = p_c0 + H kappa^m (``cap_law="power"``, m = ``cap_exponent``; the flat-cap limit of
DiMaggio and Sandler 1971), the exponential law p_c = p_c0 exp(H kappa / p_c0)
(``"exponential"``) or DiMaggio and Sandler's own saturating law
kappa = W (1 - exp(-(p_c - p_c0) / (H W))) (``"dimaggio_sandler"``, W =
``cap_locking_strain``); return mapping in :mod:`fe_backend._kernels.sph_constitutive`, which
receives the law as an integer code (:attr:`SoilCard.cap_law_code`). Cards written before the
named law (``cap_exponent`` 0 for the exponential law, -W for DiMaggio-Sandler, no
``cap_law``) are read as the same law with the same numbers, so they give the same results
bit for bit.
Under a plate the soil then compacts (punching) instead of only deforming elastically, which is
what Bekker's pressure-sinkage curve describes; the shear strength on the cone stays (c, phi),
so a shear box still measures the card's strength. Without ``cap_pressure`` the soil is the
elastic-perfectly plastic Drucker-Prager soil.

A :class:`StudyCard` is the reference study's PAM-Crash card (Sharifi 2020, Table 4-1):
tangent modulus E_t, bulk modulus C_1, shear modulus G, yield stress sigma_y, density. Its
conversion to a direct card (:meth:`StudyCard.to_soil_card`) is:

* K = C_1 and G = G (the elastic constants are the same quantities);
  E = 9 K G / (3 K + G), nu = (3 K - 2 G) / (2 (3 K + G));
* the study's yield stress is a pressure-independent (von Mises) strength, so it is matched to
  the Drucker-Prager cone at zero mean stress: sqrt(J2) = sigma_y / sqrt(3) = k_c, i.e.
  c = k_c sqrt(9 + 12 tan^2 phi) / 3 (for phi = 0, c = sigma_y / sqrt(3), the von Mises shear
  strength). The friction angle is not part of the study's card and must be given;
* the tangent (hardening) modulus E_t has no counterpart in an elastic-perfectly plastic model
  and is dropped (kept in :attr:`StudyCard.tangent_modulus` for the record).
* the study's card is an elastic-plastic hydrodynamic card: a von Mises yield stress with
  linear hardening (plastic modulus E_p = E E_t / (E - E_t) on the equivalent plastic strain)
  and an elastic pressure p = -C_1 eps_v. It has no compaction: its pressure-sinkage response
  comes from elastic volume change and deviatoric plasticity only. There is therefore nothing
  in it to map to the cap: ``to_soil_card`` returns a card without a cap, and a cap (found by
  :mod:`fe_backend.soil.calibrate`) is added with ``dataclasses.replace(card,
  cap_pressure=..., cap_modulus=..., cap_exponent=...)``. The nearest reading of the study's
  hardening as a cap would be a linear one (m = 1) with H of the order of E_t and p_c0 of the
  order of sigma_y / 3 (the mean stress of uniaxial compression at yield); the study's values
  (E_t = 0.25 and 0.35 MPa) are far below its own bulk moduli, i.e. a very soft hardening.

A card whose Poisson's ratio is negative is refused (:class:`~rigidring.params.ParameterError`).
The study's own clayey-loam and LETE-sand cards have G = 7 MPa > 1.5 C_1 for clayey loam
(nu = -0.11), so ``to_soil_card`` refuses it unless ``negative_poisson`` names a mapping:
``"keep_bulk"`` keeps K and lowers G to 3 K (1 - 2 nu_t) / (2 (1 + nu_t)), ``"keep_shear"``
keeps G and raises K to 2 G (1 + nu_t) / (3 (1 - 2 nu_t)), with ``nu_t`` the target
Poisson's ratio (default 0.3).

References
----------
Bui, H.H., Fukagawa, R., Sako, K., Ohno, S. (2008). Int. J. Numer. Anal. Meth. Geomech. 32,
1537-1570.
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, Sec. 4.3, Table 4-1.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, asdict
from pathlib import Path

from rigidring.errors import DataFileError
from rigidring.params import ParameterError

__all__ = ["SoilCard", "StudyCard", "load_study_cards", "drucker_prager_constants",
           "YIELD_SURFACES", "CAP_LAWS"]

#: shear yield surfaces of a card
YIELD_SURFACES = ("drucker_prager", "mohr_coulomb")
#: compaction-cap hardening laws of a card (kernel codes 0, 1, 2 in this order; see
#: :data:`fe_backend._kernels.sph_constitutive.CAP_LAW_CODES`)
CAP_LAWS = ("power", "exponential", "dimaggio_sandler")


def _check_finite(name: str, value: float, unit: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number in {unit}, got {value!r}")
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite ({unit}), got {value!r}")
    return value


def drucker_prager_constants(cohesion: float, friction_angle: float,
                             dilatancy_angle: float) -> tuple[float, float, float]:
    """(alpha_phi, alpha_psi, k_c) of the Drucker-Prager cone matched to Mohr-Coulomb in plane
    strain (Bui et al. 2008, Eq. 22); ``cohesion`` Pa, angles rad; returns (1, 1, Pa)."""
    tp = math.tan(friction_angle)
    ts = math.tan(dilatancy_angle)
    root = math.sqrt(9.0 + 12.0 * tp * tp)
    return tp / root, ts / math.sqrt(9.0 + 12.0 * ts * ts), 3.0 * cohesion / root


@dataclass(frozen=True)
class SoilCard:
    """Direct soil card of the SPH solver (SI).

    Parameters
    ----------
    density : float (kg/m^3)
    bulk_modulus : float (Pa)
    shear_modulus : float (Pa)
    cohesion : float (Pa), Mohr-Coulomb c >= 0
    friction_angle : float (rad), 0 <= phi < pi/2
    dilatancy_angle : float (rad), 0 <= psi <= phi (default 0: no plastic volume change)
    name : str, label only
    cap_pressure : float (Pa) or None, initial cap pressure p_c0 >= 0 (compression positive);
        None (default): no cap
    cap_modulus : float (Pa), hardening modulus H >= 0 of p_c = p_c0 + H kappa^m, default 0
    cap_exponent : float (1), exponent m in (0, 4] of the power law p_c = p_c0 + H kappa^m
        (default 1, linear); not used by the other laws (leave it at 1)
    yield_surface : {"drucker_prager", "mohr_coulomb"}, the shear yield surface: the
        Drucker-Prager cone matched to (c, phi) in plane strain (default; Bui et al. 2008), or
        the Mohr-Coulomb hexagonal pyramid itself (return mapping in principal stresses,
        :func:`fe_backend._kernels.sph_constitutive.mc_return`). One cone has one strength
        in every Lode angle, so the plane-strain match is weaker in triaxial compression: for
        phi = 40 deg its compression angle is 26.4 deg (2 sin(phi_tc) / (sqrt(3) (3 -
        sin(phi_tc))) = alpha_phi); a circular plate loads the soil below it close to triaxial
        compression, so its bearing capacity is that of a much weaker soil. Mohr-Coulomb has
        the angle phi in every stress state.
    cap_law : {"power", "exponential", "dimaggio_sandler"} or None, the cap hardening law:
        the power law above; the exponential law p_c = p_c0 exp(H kappa / p_c0)
        (critical-state normal compression line kappa = lambda* ln(p_c / p_c0), lambda* =
        p_c0 / H; needs p_c0 > 0); DiMaggio and Sandler's (1971)
        kappa = W (1 - exp(-(p_c - p_c0) / (H W))) with W = ``cap_locking_strain``. None
        (default) reads the older encoding in ``cap_exponent``: m > 0 power, m = 0
        exponential, m = -W < 0 DiMaggio-Sandler (the card is stored with the named law,
        ``cap_exponent`` 1 and ``cap_locking_strain`` W)
    cap_locking_strain : float (1) or None, W in (0, 1) of the DiMaggio-Sandler law (the
        compaction at which the soil locks); None for the other laws

    Raises
    ------
    ParameterError
        A value not finite, a non-positive density or modulus, a negative Poisson's ratio,
        a negative cohesion, angles out of range, or cap values out of range (the message
        names the field).
    """

    density: float
    bulk_modulus: float
    shear_modulus: float
    cohesion: float
    friction_angle: float
    dilatancy_angle: float = 0.0
    name: str = "soil"
    cap_pressure: float | None = None
    cap_modulus: float = 0.0
    cap_exponent: float = 1.0
    yield_surface: str = "drucker_prager"
    cap_law: str | None = None
    cap_locking_strain: float | None = None

    def __post_init__(self):
        if self.yield_surface not in YIELD_SURFACES:
            raise ParameterError(f"card {self.name!r}: yield_surface must be one of "
                                 f"{YIELD_SURFACES}, got {self.yield_surface!r}")
        self._check_cap()
        units = {"density": "kg/m^3", "bulk_modulus": "Pa", "shear_modulus": "Pa",
                 "cohesion": "Pa", "friction_angle": "rad", "dilatancy_angle": "rad"}
        for field, unit in units.items():
            object.__setattr__(self, field, _check_finite(field, getattr(self, field), unit))
        for field in ("density", "bulk_modulus", "shear_modulus"):
            if getattr(self, field) <= 0.0:
                raise ParameterError(f"{field} must be > 0 ({units[field]}), got "
                                     f"{getattr(self, field)!r}")
        if self.cohesion < 0.0:
            raise ParameterError(f"cohesion must be >= 0 Pa, got {self.cohesion!r}")
        if not 0.0 <= self.friction_angle < 0.5 * math.pi:
            raise ParameterError("friction_angle must be in [0, pi/2) rad, got "
                                 f"{self.friction_angle!r} rad")
        if not 0.0 <= self.dilatancy_angle <= self.friction_angle:
            raise ParameterError("dilatancy_angle must be in [0, friction_angle] rad, got "
                                 f"{self.dilatancy_angle!r} rad (friction_angle "
                                 f"{self.friction_angle!r} rad)")
        nu = self.poisson_ratio
        if nu < 0.0:
            raise ParameterError(
                f"card {self.name!r}: Poisson's ratio nu = (3K - 2G)/(2(3K + G)) = {nu:.4f} < 0 "
                f"(bulk_modulus {self.bulk_modulus:g} Pa, shear_modulus {self.shear_modulus:g} "
                "Pa); a soil needs shear_modulus <= 1.5 bulk_modulus")

    def _check_cap(self) -> None:
        if self.cap_pressure is not None:
            value = _check_finite("cap_pressure", self.cap_pressure, "Pa")
            if value < 0.0:
                raise ParameterError(f"card {self.name!r}: cap_pressure must be >= 0 Pa "
                                     f"(compression positive) or None, got {value!r}")
            object.__setattr__(self, "cap_pressure", value)
        h = _check_finite("cap_modulus", self.cap_modulus, "Pa")
        if h < 0.0:
            raise ParameterError(f"card {self.name!r}: cap_modulus must be >= 0 Pa, got {h!r}")
        m = _check_finite("cap_exponent", self.cap_exponent, "1")
        law, w = self.cap_law, self.cap_locking_strain
        if law is None:
            # the older encoding of the law in the sign of cap_exponent
            if not -1.0 < m <= 4.0:
                raise ParameterError(f"card {self.name!r}: cap_exponent must be in (0, 4] "
                                     "(power law), 0 (exponential law) or in (-1, 0) "
                                     "(DiMaggio-Sandler law, locking compaction W = -m) when "
                                     f"cap_law is not given, got {m!r}")
            if m < 0.0:
                law, w, m = "dimaggio_sandler", -m, 1.0
            elif m == 0.0:
                law, m = "exponential", 1.0
            else:
                law = "power"
        if law not in CAP_LAWS:
            raise ParameterError(f"card {self.name!r}: cap_law must be one of {CAP_LAWS}, got "
                                 f"{law!r}")
        if law == "power":
            if not 0.0 < m <= 4.0:
                raise ParameterError(f"card {self.name!r}: cap_exponent (power cap law "
                                     f"p_c = p_c0 + H kappa^m) must be in (0, 4], got {m!r}")
        elif m != 1.0:
            raise ParameterError(f"card {self.name!r}: cap_exponent is the exponent of the "
                                 f"power cap law and is not used by cap_law {law!r}; leave it "
                                 f"at 1, got {m!r}")
        if law == "dimaggio_sandler":
            if w is None:
                raise ParameterError(f"card {self.name!r}: cap_law 'dimaggio_sandler' needs "
                                     "cap_locking_strain W in (0, 1)")
            w = _check_finite("cap_locking_strain", w, "1")
            if not 0.0 < w < 1.0:
                raise ParameterError(f"card {self.name!r}: cap_locking_strain W must be in "
                                     f"(0, 1), got {w!r}")
        elif w is not None:
            raise ParameterError(f"card {self.name!r}: cap_locking_strain is the locking "
                                 "compaction of the DiMaggio-Sandler law and is not used by "
                                 f"cap_law {law!r}; leave it None, got {w!r}")
        if law == "exponential" and self.cap_pressure is not None and self.cap_pressure <= 0.0:
            raise ParameterError(f"card {self.name!r}: the exponential cap law (p_c = p_c0 "
                                 "exp(H kappa / p_c0)) needs cap_pressure > 0 Pa, got "
                                 f"{self.cap_pressure!r}")
        object.__setattr__(self, "cap_modulus", h)
        object.__setattr__(self, "cap_exponent", m)
        object.__setattr__(self, "cap_law", law)
        object.__setattr__(self, "cap_locking_strain", w)

    @property
    def has_cap(self) -> bool:
        """True if the card has a compaction cap."""
        return self.cap_pressure is not None

    @property
    def cap_law_code(self) -> int:
        """Integer code of :attr:`cap_law` passed to the stress kernels (0 power,
        1 exponential, 2 DiMaggio-Sandler)."""
        return CAP_LAWS.index(self.cap_law)

    @property
    def cap_param(self) -> float:
        """Shape parameter of the cap law passed to the kernels (1): m for the power law,
        W for DiMaggio-Sandler, unused (1) for the exponential law."""
        return self.cap_locking_strain if self.cap_law == "dimaggio_sandler" else \
            self.cap_exponent

    @property
    def cap_compression_index(self) -> float:
        """lambda* = p_c0 / H (1) of the exponential cap law: the plastic volumetric strain
        per unit of ln(p_c) (Cam-clay's (lambda - kappa) / (1 + e_0)); inf for H = 0."""
        if not self.has_cap or self.cap_law != "exponential":
            raise ParameterError(f"card {self.name!r}: cap_compression_index needs the "
                                 "exponential cap law (cap_law 'exponential')")
        return self.cap_pressure / self.cap_modulus if self.cap_modulus > 0 else math.inf

    def cap_pressure_at(self, kappa):
        """Cap pressure p_c(kappa) (Pa) at compactive plastic volumetric strain ``kappa``
        (1, array or float): p_c0 + H kappa^m, or p_c0 exp(H kappa / p_c0) for the
        exponential law (:attr:`cap_law`)."""
        import numpy as np

        if not self.has_cap:
            raise ParameterError(f"card {self.name!r} has no cap (cap_pressure is None)")
        k = np.maximum(np.asarray(kappa, dtype=float), 0.0)
        if self.cap_law == "exponential":
            return self.cap_pressure * np.exp(np.minimum(self.cap_modulus * k
                                                         / self.cap_pressure, 700.0))
        if self.cap_law == "dimaggio_sandler":
            w = self.cap_locking_strain
            with np.errstate(divide="ignore", invalid="ignore"):
                out = self.cap_pressure - self.cap_modulus * w * np.log1p(-k / w)
            return np.where(k < w, out, np.inf)
        return self.cap_pressure + self.cap_modulus * k ** self.cap_exponent

    def cap_strain_at(self, pressure):
        """Compactive plastic volumetric strain kappa (1) that puts the cap at ``pressure``
        (Pa, compression positive): the normally consolidated state, 0 where the pressure is
        below p_c0 (or where H = 0); ((p - p_c0) / H)^(1/m) for the power law,
        (p_c0 / H) ln(p / p_c0) for the exponential law, W (1 - exp(-(p - p_c0) / (H W)))
        for the DiMaggio-Sandler law."""
        import numpy as np

        if not self.has_cap:
            raise ParameterError(f"card {self.name!r} has no cap (cap_pressure is None)")
        p = np.asarray(pressure, dtype=float)
        excess = np.maximum(p - self.cap_pressure, 0.0)
        if self.cap_modulus == 0.0:
            return np.zeros_like(excess)
        if self.cap_law == "exponential":
            ratio = np.maximum(p, self.cap_pressure) / self.cap_pressure
            return self.cap_pressure / self.cap_modulus * np.log(ratio)
        if self.cap_law == "dimaggio_sandler":
            w = self.cap_locking_strain
            return w * -np.expm1(-excess / (self.cap_modulus * w))
        return (excess / self.cap_modulus) ** (1.0 / self.cap_exponent)

    @classmethod
    def from_dict(cls, d: dict, where: str = "card") -> "SoilCard":
        """Card from the unit-suffixed keys of :meth:`as_dict` (``density_kg_per_m3``,
        ``bulk_modulus_Pa``, ``shear_modulus_Pa``, ``cohesion_Pa``, ``friction_angle_rad``,
        optional ``dilatancy_angle_rad``, ``name``, ``cap_pressure_Pa``, ``cap_modulus_Pa``,
        ``cap_exponent_1``, ``cap_law``, ``cap_locking_strain_1``, ``yield_surface``
        (default ``drucker_prager``); derived keys such as ``young_modulus_Pa`` are ignored;
        a card without ``cap_law`` is read in the older encoding of :class:`SoilCard`).

        Raises
        ------
        ParameterError
            A missing key or a refused value, naming ``where`` and the key.
        """
        if not isinstance(d, dict):
            raise ParameterError(f"{where}: expected a JSON object with the card's keys")
        need = ("density_kg_per_m3", "bulk_modulus_Pa", "shear_modulus_Pa", "cohesion_Pa",
                "friction_angle_rad")
        missing = [k for k in need if k not in d]
        if missing:
            raise ParameterError(f"{where}: missing key(s) {missing} (expected {list(need)} "
                                 "and optional dilatancy_angle_rad, cap_pressure_Pa, "
                                 "cap_modulus_Pa, cap_exponent_1, cap_law, "
                                 "cap_locking_strain_1, yield_surface)")
        try:
            return cls(d["density_kg_per_m3"], d["bulk_modulus_Pa"], d["shear_modulus_Pa"],
                       d["cohesion_Pa"], d["friction_angle_rad"],
                       d.get("dilatancy_angle_rad", 0.0), str(d.get("name", "soil")),
                       d.get("cap_pressure_Pa"), d.get("cap_modulus_Pa", 0.0),
                       d.get("cap_exponent_1", 1.0),
                       d.get("yield_surface", "drucker_prager"), d.get("cap_law"),
                       d.get("cap_locking_strain_1"))
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from None

    @classmethod
    def from_young(cls, density: float, young_modulus: float, poisson_ratio: float,
                   cohesion: float, friction_angle: float, dilatancy_angle: float = 0.0,
                   name: str = "soil") -> "SoilCard":
        """Card from E (Pa) and nu (1): K = E / (3 (1 - 2 nu)), G = E / (2 (1 + nu))."""
        young_modulus = _check_finite("young_modulus", young_modulus, "Pa")
        nu = _check_finite("poisson_ratio", poisson_ratio, "1")
        if young_modulus <= 0.0:
            raise ParameterError(f"young_modulus must be > 0 Pa, got {young_modulus!r}")
        if not 0.0 <= nu < 0.5:
            raise ParameterError(f"poisson_ratio must be in [0, 0.5), got {nu!r}")
        return cls(density, young_modulus / (3.0 * (1.0 - 2.0 * nu)),
                   young_modulus / (2.0 * (1.0 + nu)), cohesion, friction_angle,
                   dilatancy_angle, name)

    @property
    def young_modulus(self) -> float:
        """E = 9 K G / (3 K + G) (Pa)."""
        k, g = self.bulk_modulus, self.shear_modulus
        return 9.0 * k * g / (3.0 * k + g)

    @property
    def poisson_ratio(self) -> float:
        """nu = (3 K - 2 G) / (2 (3 K + G)) (1)."""
        k, g = self.bulk_modulus, self.shear_modulus
        return (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g))

    @property
    def p_wave_speed(self) -> float:
        """c = sqrt((K + 4 G / 3) / rho) (m/s), the solver's sound speed."""
        return math.sqrt((self.bulk_modulus + 4.0 * self.shear_modulus / 3.0) / self.density)

    @property
    def k0_jaky(self) -> float:
        """Jaky's at-rest earth-pressure coefficient K0 = 1 - sin(phi) (1)."""
        return 1.0 - math.sin(self.friction_angle)

    def drucker_prager(self) -> tuple[float, float, float]:
        """(alpha_phi, alpha_psi, k_c) in (1, 1, Pa); see :func:`drucker_prager_constants`."""
        return drucker_prager_constants(self.cohesion, self.friction_angle,
                                        self.dilatancy_angle)

    def as_dict(self) -> dict:
        """Fields in SI with unit-suffixed names, for records and ``--json``
        (``yield_surface`` only when it is not the default Drucker-Prager cone, ``cap_law``
        and ``cap_locking_strain_1`` only for a card with a cap)."""
        d = asdict(self)
        return {"name": d["name"], "density_kg_per_m3": self.density,
                "bulk_modulus_Pa": self.bulk_modulus, "shear_modulus_Pa": self.shear_modulus,
                "young_modulus_Pa": self.young_modulus, "poisson_ratio_1": self.poisson_ratio,
                "cohesion_Pa": self.cohesion, "friction_angle_rad": self.friction_angle,
                "dilatancy_angle_rad": self.dilatancy_angle,
                "cap_pressure_Pa": self.cap_pressure, "cap_modulus_Pa": self.cap_modulus,
                "cap_exponent_1": self.cap_exponent,
                **({"yield_surface": self.yield_surface}
                   if self.yield_surface != "drucker_prager" else {}),
                **({"cap_law": self.cap_law, "cap_locking_strain_1": self.cap_locking_strain}
                   if self.has_cap else {})}


@dataclass(frozen=True)
class StudyCard:
    """The reference study's card (SI): tangent modulus, bulk modulus C_1, shear modulus,
    yield stress (all Pa) and density (kg/m^3). See the module docstring for the conversion."""

    tangent_modulus: float
    bulk_modulus: float
    shear_modulus: float
    yield_stress: float
    density: float
    name: str = "soil"

    def __post_init__(self):
        for field, unit in (("tangent_modulus", "Pa"), ("bulk_modulus", "Pa"),
                            ("shear_modulus", "Pa"), ("yield_stress", "Pa"),
                            ("density", "kg/m^3")):
            value = _check_finite(field, getattr(self, field), unit)
            if value < 0.0 or (value == 0.0 and field != "tangent_modulus"):
                raise ParameterError(f"card {self.name!r}: {field} must be > 0 {unit}, got "
                                     f"{value!r}")
            object.__setattr__(self, field, value)

    @property
    def poisson_ratio(self) -> float:
        """nu = (3 C_1 - 2 G) / (2 (3 C_1 + G)) (1); negative for the study's clayey loam."""
        k, g = self.bulk_modulus, self.shear_modulus
        return (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g))

    def to_soil_card(self, friction_angle: float, dilatancy_angle: float = 0.0, *,
                     negative_poisson: str = "refuse",
                     target_poisson: float = 0.3) -> SoilCard:
        """Direct card with the given friction and dilatancy angles (rad).

        Parameters
        ----------
        friction_angle, dilatancy_angle : float (rad)
        negative_poisson : {"refuse", "keep_bulk", "keep_shear"}
            What to do with a card whose nu < 0: refuse (default) or map it to an admissible
            card with Poisson's ratio ``target_poisson`` keeping K or keeping G.
        target_poisson : float (1), in [0, 0.5)

        Raises
        ------
        ParameterError
            nu < 0 with ``negative_poisson="refuse"``, an unknown mapping, or a bad value.
        """
        k, g = self.bulk_modulus, self.shear_modulus
        if self.poisson_ratio < 0.0:
            nu_t = _check_finite("target_poisson", target_poisson, "1")
            if not 0.0 <= nu_t < 0.5:
                raise ParameterError(f"target_poisson must be in [0, 0.5), got {nu_t!r}")
            if negative_poisson == "keep_bulk":
                g = 3.0 * k * (1.0 - 2.0 * nu_t) / (2.0 * (1.0 + nu_t))
            elif negative_poisson == "keep_shear":
                k = 2.0 * g * (1.0 + nu_t) / (3.0 * (1.0 - 2.0 * nu_t))
            elif negative_poisson == "refuse":
                raise ParameterError(
                    f"study card {self.name!r}: shear_modulus {g:g} Pa > 1.5 x bulk_modulus "
                    f"{k:g} Pa gives Poisson's ratio {self.poisson_ratio:.4f} < 0, which is "
                    "inadmissible for a soil; pass negative_poisson='keep_bulk' or "
                    "'keep_shear' to map it to an admissible card")
            else:
                raise ParameterError("negative_poisson must be 'refuse', 'keep_bulk' or "
                                     f"'keep_shear', got {negative_poisson!r}")
        friction_angle = _check_finite("friction_angle", friction_angle, "rad")
        k_c = self.yield_stress / math.sqrt(3.0)
        cohesion = k_c * math.sqrt(9.0 + 12.0 * math.tan(friction_angle) ** 2) / 3.0
        return SoilCard(self.density, k, g, cohesion, friction_angle, dilatancy_angle,
                        self.name)


_CARD_COLUMNS = {"tangent_modulus_Et_MPa": 1e6, "bulk_modulus_C1_MPa": 1e6,
                 "shear_modulus_G_MPa": 1e6, "yield_stress_MPa": 1e6, "density_kg_m3": 1.0}


def load_study_cards(path: str | Path | None = None) -> dict[str, StudyCard]:
    """Read the study's cards (default: the shipped ``soil_sph_material_cards.csv``).

    Columns: ``soil, tangent_modulus_Et_MPa, bulk_modulus_C1_MPa, shear_modulus_G_MPa,
    yield_stress_MPa, density_kg_m3``; values converted to SI.

    Raises
    ------
    DataFileError
        Missing column, non-numeric value, or a value refused by :class:`StudyCard`, naming
        the file, row and column.
    """
    if path is None:
        from rigidring.reference import data_path
        path = data_path("soil_sph_material_cards.csv")
    path = Path(path)
    cards: dict[str, StudyCard] = {}
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        header = reader.fieldnames or []
        for col in ("soil", *_CARD_COLUMNS):
            if col not in header:
                raise DataFileError(path, f"missing column {col!r} (expected: soil, "
                                    + ", ".join(_CARD_COLUMNS) + ")", row=1, column=col)
        for row_no, row in enumerate(reader, start=2):
            values = {}
            for col, scale in _CARD_COLUMNS.items():
                text = (row.get(col) or "").strip()
                try:
                    value = float(text)
                except ValueError:
                    raise DataFileError(path, f"expected a number, got {text!r}", row=row_no,
                                        column=col)
                if not math.isfinite(value):
                    raise DataFileError(path, f"value must be finite, got {text!r}",
                                        row=row_no, column=col)
                values[col] = value * scale
            name = row["soil"].strip()
            try:
                cards[name] = StudyCard(values["tangent_modulus_Et_MPa"],
                                        values["bulk_modulus_C1_MPa"],
                                        values["shear_modulus_G_MPa"],
                                        values["yield_stress_MPa"], values["density_kg_m3"],
                                        name)
            except ParameterError as exc:
                raise DataFileError(path, str(exc), row=row_no)
    return cards

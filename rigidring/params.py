"""Rigid-ring parameter sets: frozen dataclasses in SI units, validated on construction.

The in-plane model (Zegelaar & Pacejka 1997; Chae 2006; Sharifi 2020, Fig. 6-1) joins a rigid
rim (x, z, theta) to a rigid belt (x, z, theta) through sidewall springs and dampers
(``k_bx``, ``k_bz``, ``k_btheta``); a residual vertical spring ``k_vr`` sits between belt and
contact patch, with the soil spring ``k_soil`` in series on soft ground; the tread is a
longitudinal spring ``k_cx`` with damping ``c_cx = k_k / v``.

The out-of-plane model (Maurice 2000; Chae 2006; Sharifi 2020, Fig. 6-8) adds belt lateral
translation (``k_by``) and rotation about the longitudinal axis (``k_bgamma``), a total lateral
stiffness ``k_l`` measured at the spindle on rigid ground, the soil's lateral spring
``k_l_soil``, cornering stiffness ``k_f``, aligning-moment stiffness ``k_M`` and relaxation
length ``sigma``.

Every field is SI; :data:`SYMBOLS` lists the unit and meaning of each symbol used anywhere in the
project (parameter tables, the reference study, identification results).

References
----------
Zegelaar, P.W.A., Pacejka, H.B. (1997). Dynamic tyre responses to brake torque variations.
Vehicle System Dynamics 27(S1).
Maurice, J.P. (2000). Short wavelength and dynamic tyre behaviour under lateral and combined
slip conditions. PhD thesis, TU Delft.
Chae, S. (2006). Nonlinear finite element modeling and analysis of a truck tire. PhD thesis,
Penn State.
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields, asdict

__all__ = [
    "Symbol",
    "SYMBOLS",
    "ParameterError",
    "InPlaneParams",
    "OutOfPlaneParams",
    "TireParams",
    "OperatingCondition",
]


class ParameterError(ValueError):
    """A parameter value is missing, not finite, or outside its physical range."""


@dataclass(frozen=True)
class Symbol:
    """A named quantity: SI unit token (see :mod:`rigidring.units`) and meaning."""

    unit: str
    meaning: str


SYMBOLS: dict[str, Symbol] = {
    # operating condition
    "load": Symbol("N", "vertical load on the wheel"),
    "pressure": Symbol("Pa", "inflation pressure"),
    "speed": Symbol("m_per_s", "forward speed"),
    # masses and inertias
    "m_a": Symbol("kg", "rim (wheel hub) mass"),
    "m_b": Symbol("kg", "belt (tread band) mass"),
    "m_wheel": Symbol("kg", "tire plus rim mass"),
    "I_ay": Symbol("kg_m2", "rim inertia about the spin axis"),
    "I_by": Symbol("kg_m2", "belt inertia about the spin axis"),
    "I_ax": Symbol("kg_m2", "rim inertia about the longitudinal axis"),
    "I_bx": Symbol("kg_m2", "belt inertia about the longitudinal axis"),
    # geometry
    "R": Symbol("m", "unloaded outer radius"),
    "R_e": Symbol("m", "effective rolling radius"),
    "a": Symbol("m", "contact half length"),
    # in-plane
    "k_tot": Symbol("N_per_m", "total vertical stiffness on rigid ground"),
    "c_tot": Symbol("N_s_per_m", "total vertical damping constant"),
    "k_bx": Symbol("N_per_m", "sidewall longitudinal stiffness"),
    "c_bx": Symbol("N_s_per_m", "sidewall longitudinal damping"),
    "k_bz": Symbol("N_per_m", "sidewall vertical stiffness"),
    "c_bz": Symbol("N_s_per_m", "sidewall vertical damping"),
    "k_btheta": Symbol("N_m_per_rad", "sidewall in-plane rotational stiffness"),
    "c_btheta": Symbol("N_m_s_per_rad", "sidewall in-plane rotational damping"),
    "k_vr": Symbol("N_per_m", "residual vertical stiffness (belt to contact)"),
    "c_vr": Symbol("N_s_per_m", "residual vertical damping"),
    "k_soil": Symbol("N_per_m", "soil vertical stiffness under the tire"),
    "c_soil": Symbol("N_s_per_m", "soil vertical damping under the tire"),
    "k_tot_soil": Symbol("N_per_m", "total vertical stiffness on soil"),
    "k_cx": Symbol("N_per_m", "longitudinal tread stiffness"),
    "c_cx": Symbol("N_s_per_m", "longitudinal tread damping (k_k / v)"),
    "k_k": Symbol("N_per_unit_slip", "longitudinal slip stiffness at zero slip"),
    "mu_x": Symbol("1", "peak longitudinal force coefficient (saturation of F_x / F_z)"),
    "rrc": Symbol("1", "rolling resistance coefficient (F_x / F_z)"),
    # out-of-plane
    "k_by": Symbol("N_per_m", "sidewall lateral (translational) stiffness"),
    "c_by": Symbol("N_s_per_m", "sidewall lateral damping"),
    "k_bgamma": Symbol("N_m_per_rad", "sidewall out-of-plane rotational stiffness"),
    "c_bgamma": Symbol("N_m_s_per_rad", "sidewall out-of-plane rotational damping"),
    "k_l": Symbol("N_per_m", "total lateral stiffness at the spindle on rigid ground"),
    "c_l": Symbol("N_s_per_m", "total lateral damping on rigid ground"),
    "k_l_soil": Symbol("N_per_m", "soil lateral stiffness under the tire"),
    "c_l_soil": Symbol("N_s_per_m", "lateral damping on soil"),
    "k_l_tot_soil": Symbol("N_per_m", "total lateral stiffness on soil"),
    "k_f": Symbol("N_per_rad", "cornering stiffness at zero slip angle"),
    "k_M": Symbol("N_m_per_rad", "aligning-moment stiffness at zero slip angle"),
    "sigma": Symbol("m", "lateral relaxation length"),
    "mu_y": Symbol("1", "peak lateral force coefficient (saturation of F_y / F_z)"),
    # identification intermediates (reference study symbols)
    "f": Symbol("Hz", "first vertical mode frequency"),
    "omega": Symbol("rad_per_s", "natural frequency"),
    "omega_n": Symbol("rad_per_s", "undamped natural frequency"),
    "omega_d": Symbol("rad_per_s", "damped natural frequency"),
    "delta": Symbol("1", "logarithmic decrement"),
    "xi": Symbol("1", "damping ratio"),
    "zeta": Symbol("1", "damping ratio"),
    "tau_d": Symbol("s", "damped period"),
    "c_c": Symbol("N_s_per_m", "critical damping (or N m s/rad for a rotation)"),
    "theta_ss": Symbol("rad", "steady-state rotation"),
    "gamma_ss": Symbol("rad", "steady-state out-of-plane rotation"),
    "y_ss": Symbol("m", "steady-state lateral displacement"),
    "v_tr": Symbol("m_per_s", "tread speed"),
    # the reference study's soil-test symbols (Sharifi 2020, Tables 6-5 to 6-17), as printed
    "k_k_soil": Symbol("N_per_unit_slip", "longitudinal slip stiffness on soil (Table 6-6)"),
    "k_cx_soil": Symbol("N_per_m", "longitudinal tread stiffness on soil (Table 6-6)"),
    "c_cx_soil": Symbol("N_s_per_m", "longitudinal tread damping on soil, printed k_k_soil/v_tr "
                        "(Table 6-6)"),
    "2a_soil": Symbol("m", "projected contact length on soil (Table 6-6)"),
    "R_e_soil": Symbol("m", "effective rolling radius on soil (Table 6-6)"),
    "k_f_soil": Symbol("N_per_rad", "cornering stiffness on soil (Table 6-14)"),
    "k_M_soil": Symbol("N_m_per_rad", "aligning-moment stiffness on soil (Table 6-15)"),
    "sigma_soil": Symbol("m", "lateral relaxation length on soil (Table 6-16)"),
    "RRC_soil": Symbol("1", "rolling resistance coefficient on soil, single pass (Table 6-17)"),
}


def _check(name: str, value: float, *, positive: bool = True, allow_zero: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name}: expected a real number in SI units, got {value!r}")
    if not math.isfinite(value):
        raise ParameterError(f"{name}: must be finite, got {value!r}")
    if positive and (value < 0 or (value == 0 and not allow_zero)):
        unit = SYMBOLS[name].unit if name in SYMBOLS else "SI"
        need = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name}: must be {need} ({unit}), got {value!r}")


class _Validated:
    """Validation shared by the parameter dataclasses.

    Subclasses list in ``_ZERO_OK`` the fields that may be zero (dampers, coefficients) and in
    ``_OPTIONAL`` the fields that may be ``None`` (absent: rigid ground, no soil).
    """

    _ZERO_OK: frozenset[str] = frozenset()
    _OPTIONAL: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if value is None and f.name in self._OPTIONAL:
                continue
            # numpy scalars (float32, int64) are real numbers too: store them as float
            if isinstance(value, numbers.Real) and not isinstance(value, (bool, float)):
                value = float(value)
                object.__setattr__(self, f.name, value)
            _check(f.name, value, allow_zero=f.name in self._ZERO_OK)
        self._check_relations()

    def _check_relations(self) -> None:
        pass

    def as_dict(self) -> dict[str, float | None]:
        """Field name to SI value."""
        return asdict(self)  # type: ignore[call-overload]

    def replace(self, **changes):
        """A copy with some fields changed (validated again)."""
        return type(self)(**{**self.as_dict(), **changes})


@dataclass(frozen=True)
class InPlaneParams(_Validated):
    """In-plane rigid-ring parameters, SI units.

    Parameters
    ----------
    m_a : float (kg)
        Rim mass.
    m_b : float (kg)
        Belt mass.
    I_ay, I_by : float (kg m^2)
        Rim and belt inertias about the spin axis.
    k_bx, k_bz : float (N/m)
        Sidewall longitudinal and vertical stiffness (equal for an axisymmetric tire).
    c_bx, c_bz : float (N s/m)
        Sidewall longitudinal and vertical damping.
    k_btheta : float (N m/rad)
        Sidewall rotational stiffness between rim and belt.
    c_btheta : float (N m s/rad)
        Sidewall rotational damping.
    k_vr : float (N/m)
        Residual vertical stiffness between belt and contact.
    c_vr : float (N s/m)
        Residual vertical damping.
    k_cx : float (N/m)
        Longitudinal tread stiffness (``k_k / a`` after Zegelaar & Pacejka).
    k_k : float (N per unit slip)
        Longitudinal slip stiffness at zero slip.
    R : float (m)
        Unloaded radius.
    R_e : float (m)
        Effective rolling radius.
    a : float (m)
        Contact half length.
    k_soil : float or None (N/m)
        Soil vertical stiffness in series with ``k_vr``; ``None`` on rigid ground.
    c_soil : float (N s/m)
        Soil vertical damping, parallel to ``k_soil`` (default 0).
    mu_x : float (-)
        Peak longitudinal force coefficient; the slip force saturates at ``mu_x F_z``
        (on soil: the Mohr-Coulomb traction limit divided by the load). Default 0.8.
    rrc : float (-)
        Rolling resistance coefficient; the moment ``rrc F_z R_e`` opposes rolling. Default 0.
    """

    m_a: float
    m_b: float
    I_ay: float
    I_by: float
    k_bx: float
    c_bx: float
    k_bz: float
    c_bz: float
    k_btheta: float
    c_btheta: float
    k_vr: float
    c_vr: float
    k_cx: float
    k_k: float
    R: float
    R_e: float
    a: float
    k_soil: float | None = None
    c_soil: float = 0.0
    mu_x: float = 0.8
    rrc: float = 0.0

    _ZERO_OK = frozenset({"c_bx", "c_bz", "c_btheta", "c_vr", "c_soil", "rrc"})
    _OPTIONAL = frozenset({"k_soil"})

    def _check_relations(self) -> None:
        if self.R_e > self.R:
            raise ParameterError(
                f"R_e: effective rolling radius {self.R_e} m exceeds unloaded radius R {self.R} m"
            )
        if self.a >= self.R:
            raise ParameterError(f"a: contact half length {self.a} m must be < R {self.R} m")

    @property
    def k_contact(self) -> float:
        """Vertical stiffness below the belt (N/m): ``k_vr`` alone, or in series with soil."""
        if self.k_soil is None:
            return self.k_vr
        return 1.0 / (1.0 / self.k_vr + 1.0 / self.k_soil)

    @property
    def k_tot(self) -> float:
        """Total vertical stiffness (N/m): sidewall in series with the contact springs."""
        return 1.0 / (1.0 / self.k_bz + 1.0 / self.k_contact)


@dataclass(frozen=True)
class OutOfPlaneParams(_Validated):
    """Out-of-plane rigid-ring parameters, SI units.

    Parameters
    ----------
    m_a, m_b : float (kg)
        Rim and belt masses.
    I_ax, I_bx : float (kg m^2)
        Rim and belt inertias about the longitudinal axis.
    k_by : float (N/m)
        Sidewall lateral stiffness between rim and belt.
    c_by : float (N s/m)
        Sidewall lateral damping.
    k_bgamma : float (N m/rad)
        Sidewall rotational stiffness about the longitudinal axis (belt camber).
    c_bgamma : float (N m s/rad)
        Sidewall rotational damping about the longitudinal axis.
    k_l : float (N/m)
        Total lateral stiffness at the spindle on rigid ground. The residual (tread) lateral
        stiffness follows from the series relation
        ``1/k_l = 1/k_by + R^2/k_bgamma + 1/k_cy`` (see :attr:`k_cy`).
    c_l : float (N s/m)
        Total lateral damping on rigid ground.
    k_f : float (N/rad)
        Cornering stiffness at zero slip angle.
    k_M : float (N m/rad)
        Aligning-moment stiffness at zero slip angle.
    sigma : float (m)
        Lateral relaxation length.
    R : float (m)
        Unloaded radius (lever arm of the contact about the belt centre).
    k_l_soil : float or None (N/m)
        Soil lateral stiffness in series with the tire on soft ground; ``None`` on rigid ground.
    c_l_soil : float (N s/m)
        Lateral damping on soil (default 0).
    mu_y : float (-)
        Peak lateral force coefficient (default 0.8).
    """

    m_a: float
    m_b: float
    I_ax: float
    I_bx: float
    k_by: float
    c_by: float
    k_bgamma: float
    c_bgamma: float
    k_l: float
    c_l: float
    k_f: float
    k_M: float
    sigma: float
    R: float
    k_l_soil: float | None = None
    c_l_soil: float = 0.0
    mu_y: float = 0.8

    _ZERO_OK = frozenset({"c_by", "c_bgamma", "c_l", "c_l_soil", "k_M"})
    _OPTIONAL = frozenset({"k_l_soil"})

    def _check_relations(self) -> None:
        structural = 1.0 / self.k_by + self.R**2 / self.k_bgamma
        if 1.0 / self.k_l <= structural:
            raise ParameterError(
                "k_l: total lateral stiffness "
                f"{self.k_l:.6g} N/m is not below the sidewall alone "
                f"(1/(1/k_by + R^2/k_bgamma) = {1.0 / structural:.6g} N/m); "
                "a residual tread spring in series cannot make it stiffer"
            )

    @property
    def k_cy(self) -> float:
        """Residual (tread) lateral stiffness (N/m) from the series relation with ``k_l``."""
        return 1.0 / (1.0 / self.k_l - 1.0 / self.k_by - self.R**2 / self.k_bgamma)

    @property
    def k_l_tot_soil(self) -> float:
        """Total lateral stiffness on soil (N/m): ``k_l`` in series with ``k_l_soil``."""
        if self.k_l_soil is None:
            return self.k_l
        return 1.0 / (1.0 / self.k_l + 1.0 / self.k_l_soil)


@dataclass(frozen=True)
class OperatingCondition:
    """Vertical load (N), inflation pressure (Pa) and forward speed (m/s)."""

    load: float
    pressure: float
    speed: float = 0.0

    def __post_init__(self) -> None:
        _check("load", self.load)
        _check("pressure", self.pressure)
        _check("speed", self.speed, positive=False)


@dataclass(frozen=True)
class TireParams:
    """Both parameter sets of one tire at one operating condition."""

    in_plane: InPlaneParams
    out_of_plane: OutOfPlaneParams
    condition: OperatingCondition | None = None

    def __post_init__(self) -> None:
        ip, op = self.in_plane, self.out_of_plane
        for name in ("m_a", "m_b", "R"):
            if not math.isclose(getattr(ip, name), getattr(op, name), rel_tol=1e-12):
                raise ParameterError(
                    f"{name}: in-plane value {getattr(ip, name)} differs from out-of-plane "
                    f"value {getattr(op, name)}"
                )

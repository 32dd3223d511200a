"""The reference study's relations between rigid-ring parameters, as small pure functions.

Every function takes and returns SI values (N, m, s, kg, rad). Each one implements one printed
equation of Sharifi (2020), chapter 6, and says so. Where the printed relation is ambiguous or
physically doubtful, a ``variant`` argument selects ``"printed"`` (what the study wrote and used
for its tables) or a physically consistent alternative; the docstring says which is which.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc thesis,
Ontario Tech University, Eq. 6-1 to 6-55.
Zegelaar, P.W.A. (1998). The dynamic response of tyres to brake torque variations and road
unevennesses. PhD thesis, TU Delft (rigid-ring model, series residual stiffness).
Chae, S. (2006). Nonlinear finite element modeling and analysis of a truck tire. PhD thesis, Penn
State (first-mode frequency relation, Eq. 6-2 to 6-4 of the study).
Inman, D.J. (2014). Engineering Vibration, 4th ed., Sec. 1.6 (logarithmic decrement).
"""

from __future__ import annotations

import math

__all__ = [
    "InfeasibleRelation",
    "stiffness_from_load",
    "omega_from_frequency",
    "split_series_parallel",
    "series",
    "series_remainder",
    "vertical_damping",
    "log_decrement",
    "damping_ratio_from_log_decrement",
    "damped_omega",
    "undamped_omega",
    "critical_damping",
    "damping_constant",
    "log_decrement_chain",
    "rotational_stiffness_from_frequency",
    "total_soil_stiffness",
    "tread_stiffness",
    "tread_damping",
    "lateral_soil_stiffness",
    "relaxation_length",
    "rolling_resistance",
    "effective_mass",
    "poisson_from_bulk_shear",
    "young_from_bulk_shear",
]

TWO_PI = 2.0 * math.pi


class InfeasibleRelation(ValueError):
    """The inputs admit no physical solution of a relation (e.g. a series spring that would need
    a negative stiffness, or a frequency too low for the stated static stiffness)."""


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: expected a positive finite SI value, got {value!r}")
    return float(value)


def stiffness_from_load(force: float, displacement: float) -> float:
    """Static stiffness ``k = F / x`` (N/m, or N m/rad from a moment and an angle).

    Eq. 6-1 (k_tot), 6-8 (k_btheta), 6-16 (k_soil), 6-20 (k_by), 6-28 (k_bgamma), 6-36 (k_l).

    Parameters
    ----------
    force : float (N, or N m for a moment)
    displacement : float (m, or rad)
    """
    return _positive("force", force) / _positive("displacement", displacement)


def omega_from_frequency(f: float) -> float:
    """Angular frequency ``omega = 2 pi f`` (rad/s) from a frequency in Hz (Eq. 6-3)."""
    return TWO_PI * _positive("f", f)


def split_series_parallel(k_tot: float, omega: float, m_b: float) -> tuple[float, float]:
    """Sidewall and residual vertical stiffness from k_tot and the first vertical mode.

    Solves Eq. 6-2/6-3 and 6-4 of the study together::

        k_bz + k_vr = m_b omega^2             (the belt mode: both springs act on m_b)
        1/k_tot = 1/k_bz + 1/k_vr             (static: springs in series)

    so ``k_bz`` and ``k_vr`` are the roots of ``x^2 - S x + k_tot S = 0`` with
    ``S = m_b omega^2``. Real roots need ``S >= 4 k_tot``. The study took the larger root as the
    sidewall stiffness ``k_bz`` and the smaller as the residual stiffness ``k_vr`` (Table 6-2:
    k_bz = 2,334 kN/m > k_vr = 679 kN/m at 103 kPa); this function returns them in that order.

    Parameters
    ----------
    k_tot : float (N/m)
        Total vertical stiffness on a rigid surface.
    omega : float (rad/s)
        First vertical mode (angular frequency) from the drum-cleat test.
    m_b : float (kg)
        Belt mass taking part in the mode (the study: the tire mass, 37.2 kg).

    Returns
    -------
    k_bz, k_vr : float (N/m)

    Raises
    ------
    InfeasibleRelation
        If ``m_b omega^2 < 4 k_tot``: no pair of positive springs in series gives k_tot.
    """
    k_tot = _positive("k_tot", k_tot)
    s = _positive("m_b", m_b) * _positive("omega", omega) ** 2
    disc = s * (s - 4.0 * k_tot)
    if disc < 0.0:
        raise InfeasibleRelation(
            f"m_b omega^2 = {s:.6g} N/m < 4 k_tot = {4 * k_tot:.6g} N/m: no two positive "
            "springs in series give k_tot with that first-mode frequency")
    root = math.sqrt(disc)
    return 0.5 * (s + root), 0.5 * (s - root)


def series(*values: float) -> float:
    """Elements in series: ``1/x = sum(1/x_i)`` (springs or dampers; Eq. 6-4, 6-5, 6-17)."""
    if not values:
        raise ValueError("series() needs at least one value")
    return 1.0 / sum(1.0 / _positive("series element", v) for v in values)


def series_remainder(total: float, known: float) -> float:
    """The unknown element ``x`` of a two-element series with total ``total``:
    ``1/x = 1/total - 1/known``.

    Returns the signed result: it is negative (no physical spring) when ``total > known``, since
    a series combination is softer than each of its elements. Callers decide whether that is an
    error (:func:`lateral_soil_stiffness`) or a finding (``identify.audit``).
    """
    inv = 1.0 / _positive("total", total) - 1.0 / _positive("known", known)
    return math.inf if inv == 0.0 else 1.0 / inv


def vertical_damping(k_bz: float, k_vr: float, m_b: float, zeta: float, *, m_a: float = 0.0,
                     variant: str = "printed") -> tuple[float, float, float]:
    """Sidewall, residual and total vertical damping (Eq. 6-5 to 6-7).

    Both variants satisfy the modal relation Eq. 6-7 of the belt mode,
    ``c_bz + c_vr = 2 zeta sqrt((k_bz + k_vr) m_b)``, and the series total Eq. 6-5,
    ``1/c_tot = 1/c_bz + 1/c_vr``. They differ in how the sum is split:

    * ``"printed"`` (Eq. 6-6, used for Table 6-3): ``c_vr = 2 zeta sqrt(k_vr (m_b + m_a))``
      with the rim mass added, although the rim does not move in the belt mode of Eq. 6-2 (the
      same test uses ``m_b`` alone for the frequency), and ``c_bz`` is the remainder. It can come
      out negative when ``k_vr (m_b + m_a) > (k_bz + k_vr) m_b``.
    * ``"consistent"``: stiffness-proportional split of the same modal damping,
      ``c_i = 2 zeta k_i / omega`` with ``omega^2 = (k_bz + k_vr) / m_b``, i.e. each element has
      the same loss factor at the mode; it uses one mass and is always positive.

    Parameters
    ----------
    k_bz, k_vr : float (N/m)
    m_b : float (kg)
        Belt mass of the mode (study: 37.2 kg).
    zeta : float (1)
        Modal damping ratio (study: 0.05, "as seen in most tire response").
    m_a : float (kg)
        Rim mass, used only by the printed variant (study: 30 kg).
    variant : {"printed", "consistent"}

    Returns
    -------
    c_bz, c_vr, c_tot : float (N s/m)

    Raises
    ------
    InfeasibleRelation
        If the printed split leaves a non-positive ``c_bz``.
    """
    k_bz, k_vr, m_b = _positive("k_bz", k_bz), _positive("k_vr", k_vr), _positive("m_b", m_b)
    zeta = _positive("zeta", zeta)
    c_sum = 2.0 * zeta * math.sqrt((k_bz + k_vr) * m_b)
    if variant == "printed":
        c_vr = 2.0 * zeta * math.sqrt(k_vr * (m_b + m_a))
        c_bz = c_sum - c_vr
        if c_bz <= 0.0:
            raise InfeasibleRelation(
                f"Eq. 6-6/6-7 leave c_bz = {c_bz:.6g} N s/m <= 0: the residual damper with "
                f"m_b + m_a = {m_b + m_a:g} kg takes more than the whole modal damping")
    elif variant == "consistent":
        omega = math.sqrt((k_bz + k_vr) / m_b)
        c_bz, c_vr = 2.0 * zeta * k_bz / omega, 2.0 * zeta * k_vr / omega
    else:
        raise ValueError(f"variant must be 'printed' or 'consistent', got {variant!r}")
    return c_bz, c_vr, series(c_bz, c_vr)


def log_decrement(x1: float, x2: float) -> float:
    """Logarithmic decrement ``delta = ln(x1 / x2)`` of two successive peaks measured from the
    equilibrium (Eq. 6-9, 6-21, 6-29, 6-37, 6-45)."""
    return math.log(_positive("x1", x1) / _positive("x2", x2))


def damping_ratio_from_log_decrement(delta: float) -> float:
    """``zeta = delta / sqrt(4 pi^2 + delta^2)`` (Eq. 6-10, 6-22, 6-30, 6-38, 6-46)."""
    return delta / math.sqrt(TWO_PI ** 2 + delta ** 2)


def damped_omega(tau_d: float) -> float:
    """Damped angular frequency ``omega_d = 2 pi / tau_d`` (rad/s) (Eq. 6-13, 6-25, ...).

    The study's Tables 6-10 to 6-12 print this value under the label "un-damped natural
    frequency, omega_d": it is the damped one, ``2 pi / tau_d``.
    """
    return TWO_PI / _positive("tau_d", tau_d)


def undamped_omega(tau_d: float, zeta: float) -> float:
    """Undamped angular frequency ``omega_n = 2 pi / (tau_d sqrt(1 - zeta^2))`` (rad/s)
    (Eq. 6-12, 6-24, 6-32, 6-40, 6-48)."""
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"zeta: expected 0 <= zeta < 1 for an oscillation, got {zeta!r}")
    return damped_omega(tau_d) / math.sqrt(1.0 - zeta ** 2)


def critical_damping(mass: float, omega_n: float) -> float:
    """Critical damping ``c_c = 2 m omega_n`` (N s/m), or ``2 I omega_n`` (N m s/rad) for a
    rotation (Eq. 6-14, 6-26, 6-34, 6-42, 6-50). The mass or inertia is an explicit input."""
    return 2.0 * _positive("mass or inertia", mass) * _positive("omega_n", omega_n)


def damping_constant(zeta: float, c_c: float) -> float:
    """Damping constant ``c = zeta c_c`` (Eq. 6-15, 6-27, 6-35, 6-43, 6-51)."""
    return zeta * c_c


def log_decrement_chain(delta: float, tau_d: float, mass: float) -> dict[str, float]:
    """The study's whole free-decay chain (Eq. 6-9 to 6-15 and the out-of-plane twins).

    Parameters
    ----------
    delta : float (1)
        Logarithmic decrement of the first two peaks.
    tau_d : float (s)
        Damped period between them.
    mass : float (kg, or kg m^2 for a rotation)
        The mass or inertia that oscillates (an explicit input: the study used 5.586 kg m^2 for
        both rotations, 67.2 kg for the translational and lateral tests).

    Returns
    -------
    dict
        ``xi`` (1), ``omega_d`` and ``omega_n`` (rad/s), ``c_c`` and ``c`` (N s/m or N m s/rad).
    """
    xi = damping_ratio_from_log_decrement(delta)
    omega_n = undamped_omega(tau_d, xi)
    c_c = critical_damping(mass, omega_n)
    return {"xi": xi, "omega_d": damped_omega(tau_d), "omega_n": omega_n, "c_c": c_c,
            "c": damping_constant(xi, c_c)}


def rotational_stiffness_from_frequency(inertia: float, omega_n: float) -> float:
    """``k = I omega_n^2`` (N m/rad): the stiffness that the stated inertia and the measured
    undamped frequency imply. The physically consistent alternative to the study's Eq. 6-8 and
    6-28 (moment over angle), which agree only if the inertia is the one that oscillates."""
    return _positive("inertia", inertia) * _positive("omega_n", omega_n) ** 2


def total_soil_stiffness(k_soil: float, k_bz: float, k_vr: float) -> float:
    """Total vertical stiffness on soil, the soil spring in series with the tire (Eq. 6-17).

    The study prints Eq. 6-17 as ``k_tot,soil = 1/k_soil + 1/k_bz + 1/k_vr``, a compliance
    (m/N) on the left-hand side of a stiffness; its Table 6-5 was computed with the reciprocal,
    ``1/k_tot,soil = 1/k_soil + 1/k_bz + 1/k_vr``, which is what this function returns (N/m).
    """
    return series(k_soil, k_bz, k_vr)


def tread_stiffness(k_k: float, contact_length: float) -> float:
    """Longitudinal tread stiffness ``k_cx = k_k / a`` (N/m) with ``a`` half the contact length
    (Eq. 6-19, after Zegelaar and Pacejka).

    Parameters
    ----------
    k_k : float (N per unit slip)
        Longitudinal slip stiffness at zero slip.
    contact_length : float (m)
        The full contact length ``2a`` (the study's tables print 2a).
    """
    return _positive("k_k", k_k) / (0.5 * _positive("contact_length", contact_length))


def tread_damping(k_k: float, v_tr: float) -> float:
    """Longitudinal tread damping ``k_k / v_tr`` (N s/m) (Sec. 6.2.6, Table 6-6)."""
    return _positive("k_k", k_k) / _positive("v_tr", v_tr)


def lateral_soil_stiffness(k_l_tot_soil: float, k_l: float, *, variant: str = "printed") -> float:
    """Lateral stiffness of the soil under the tire (Eq. 6-44).

    * ``"printed"``: the series relation of Eq. 6-44, ``1/k_l,soil = 1/k_l,tot,soil - 1/k_l``.
      It has a positive solution only if ``k_l,tot,soil < k_l`` (a series combination is softer
      than the tire alone). The study's Table 6-13 has ``k_l,tot,soil > k_l`` at all nine
      conditions; the relation then gives a negative number, and the table prints its magnitude.
      This variant returns the signed value; use it to reproduce or audit the table.
    * ``"parallel"``: ``k_l,soil = k_l,tot,soil - k_l``, the rut walls acting alongside the
      carcass; the only reading in which the tire is stiffer laterally on soil than on rigid
      ground. Raises if ``k_l,tot,soil <= k_l``.

    Parameters
    ----------
    k_l_tot_soil : float (N/m)
        Total lateral stiffness measured at the spindle on soil.
    k_l : float (N/m)
        Lateral stiffness on rigid ground.

    Raises
    ------
    InfeasibleRelation
        ``"parallel"`` with ``k_l,tot,soil <= k_l``.
    """
    if variant == "printed":
        return series_remainder(k_l_tot_soil, k_l)
    if variant == "parallel":
        k = _positive("k_l_tot_soil", k_l_tot_soil) - _positive("k_l", k_l)
        if k <= 0.0:
            raise InfeasibleRelation(
                f"k_l_tot_soil = {k_l_tot_soil:.6g} N/m <= k_l = {k_l:.6g} N/m: no parallel "
                "soil spring; use the series relation")
        return k
    raise ValueError(f"variant must be 'printed' or 'parallel', got {variant!r}")


def relaxation_length(k_f: float, k_l_tot: float) -> float:
    """Lateral relaxation length ``sigma = k_f / k_l,tot`` (m) (Eq. 6-54).

    Parameters
    ----------
    k_f : float (N/rad)
        Cornering stiffness at zero slip angle.
    k_l_tot : float (N/m)
        Lateral stiffness of the tire and ground together (on soil: k_l,tot,soil).
    """
    return _positive("k_f", k_f) / _positive("k_l_tot", k_l_tot)


def rolling_resistance(f_x: float, f_z: float) -> float:
    """Rolling resistance coefficient ``RRC = F_x / F_z`` from steady-state mean forces
    (Eq. 6-55). ``f_x`` is the resisting force magnitude (N), ``f_z`` the vertical load (N)."""
    return abs(f_x) / _positive("f_z", f_z)


def effective_mass(k: float, omega_n: float) -> float:
    """Mass (kg) or inertia (kg m^2) that a stiffness and an undamped frequency imply,
    ``m = k / omega_n^2``: the check of a stated mass against a test."""
    return _positive("k", k) / _positive("omega_n", omega_n) ** 2


def poisson_from_bulk_shear(bulk: float, shear: float) -> float:
    """Poisson's ratio of an isotropic solid, ``nu = (3K - 2G) / (2 (3K + G))``.

    Admissible (positive-definite strain energy) iff ``K > 0`` and ``G > 0``, i.e.
    ``-1 < nu < 1/2``; ``nu < 0`` (an auxetic solid) follows when ``G > 1.5 K``.
    """
    return (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear))


def young_from_bulk_shear(bulk: float, shear: float) -> float:
    """Young's modulus of an isotropic solid, ``E = 9 K G / (3K + G)`` (Pa)."""
    return 9.0 * bulk * shear / (3.0 * bulk + shear)

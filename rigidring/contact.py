"""Contact-patch laws of the rigid-ring tire: scalar compiled functions in SI units.

Every function here is a scalar ``@njit_serial`` kernel, callable from Python and from other
compiled code (the rigid-ring integrator in :mod:`rigidring._integrate`, the MuJoCo tire forces in
``vehicle``). Names and argument orders are part of the public interface.

Sign conventions (ISO 8855-like, wheel frame): x forward, y to the left, z up; a wheel rolling
forward spins with positive ``omega`` about +y. A *slip velocity* is the ground-relative velocity
of the belt's contact point, e.g. ``v_sx = v_x - omega R_e``; the tread deflection ``u`` is the
deflection of the contact-patch spring, and the force it exerts on the belt is ``F = k u``.

The transient slip model is the one of Zegelaar & Pacejka (1997) and Pacejka (2012, ch. 7 and
9): a tread spring ``k_t = k_slip / sigma`` in series with the slip "damper" ``k_slip / |V|``
(``k_slip`` the slip stiffness, ``sigma`` the contact relaxation length, ``|V|`` the rolling
speed). Force balance through the massless contact point gives the first-order lag

    du/dt = -v_s - |V| u / sigma,

whose steady state is ``F = k_t u = -k_slip v_s / |V|`` (the slip-stiffness law) and whose step
response has the time constant ``sigma / |V|`` (distance constant ``sigma``). At standstill the
element is a pure spring of stiffness ``k_t``, so the equation stays regular as ``V -> 0``.

References
----------
Divisions use ``np.divide`` (IEEE semantics: a zero divisor gives inf/nan, no exception), so
that these functions cannot raise inside compiled loops; that keeps Numba's reference-count
pruning effective in the callers (about 2x faster integrator loops). Parameter validity is
checked once, by the dataclasses of :mod:`rigidring.params`.

Zegelaar, P.W.A., Pacejka, H.B. (1997). Dynamic tyre responses to brake torque variations.
Vehicle System Dynamics 27(S1), 65-79.
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., Butterworth-Heinemann: ch. 3 (brush
model), ch. 7 (transient slip, relaxation length), ch. 9 (rigid ring, short wavelength).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit_serial

__all__ = [
    "vertical_contact_force",
    "series_stiffness",
    "slip_ratio",
    "tread_deflection_rate",
    "saturated_tread_force",
    "rolling_resistance_moment",
    "aligning_moment",
    "saturated_tread_rate",
]


@njit_serial
def vertical_contact_force(deflection_m, deflection_rate_m_per_s, k_N_per_m, c_N_s_per_m):
    """Unilateral Kelvin-Voigt normal force of the contact.

    ``F_z = max(0, k d + c dd/dt)`` when ``d > 0``, else 0: the spring acts only in compression
    and the damper can push but never pull the tire toward the ground (Hunt & Crossley's
    objection to a bare Kelvin-Voigt contact).

    Parameters
    ----------
    deflection_m : float (m)
        Compression ``d`` of the contact spring (positive into the ground).
    deflection_rate_m_per_s : float (m/s)
        ``dd/dt``.
    k_N_per_m : float (N/m)
        Contact stiffness (``k_vr``, or ``k_vr`` in series with ``k_soil``).
    c_N_s_per_m : float (N s/m)
        Contact damping.

    Returns
    -------
    float (N)
        Normal force on the tire, >= 0.
    """
    if deflection_m <= 0.0:
        return 0.0
    f = k_N_per_m * deflection_m + c_N_s_per_m * deflection_rate_m_per_s
    if f < 0.0:
        return 0.0
    return f


@njit_serial
def series_stiffness(k1, k2):
    """Stiffness of two springs in series, ``k1 k2 / (k1 + k2)`` (any unit, both the same).

    An infinite stiffness (rigid ground) returns the other one; a zero stiffness returns 0.
    """
    if math.isinf(k1):
        return k2
    if math.isinf(k2):
        return k1
    if k1 <= 0.0 or k2 <= 0.0:
        return 0.0
    return np.divide(k1 * k2, k1 + k2)


@njit_serial
def slip_ratio(v_x_m_per_s, omega_rad_per_s, R_e_m, v_eps_m_per_s):
    """Longitudinal slip ratio ``kappa = (omega R_e - v_x) / max(|v_x|, v_eps)`` (-).

    Positive when driving, -1 for a locked wheel moving forward. ``v_eps`` (m/s) regularises
    standstill.
    """
    den = abs(v_x_m_per_s)
    if den < v_eps_m_per_s:
        den = v_eps_m_per_s
    return np.divide(omega_rad_per_s * R_e_m - v_x_m_per_s, den)


@njit_serial
def tread_deflection_rate(u_m, v_slip_m_per_s, v_roll_abs_m_per_s, sigma_m):
    """Rate of the contact tread deflection, ``du/dt = -v_s - |V| u / sigma`` (m/s).

    The tread spring ``k_slip / sigma`` in series with the slip damper ``k_slip / |V|``
    (Pacejka 2012, eq. 7.7 with the contact-patch relaxation length; for the longitudinal
    direction ``sigma_x = k_k / k_cx = a`` and damping ``k_k / v`` as in Zegelaar & Pacejka
    1997). Steady state ``u = -sigma v_s / |V|``; time constant ``sigma / |V|``.

    Parameters
    ----------
    u_m : float (m)
        Tread deflection (force on the belt is ``k_t u``).
    v_slip_m_per_s : float (m/s)
        Ground-relative velocity of the belt contact point (``v_x - omega R_e``, or lateral).
    v_roll_abs_m_per_s : float (m/s)
        Rolling speed ``|V|``; its absolute value is used.
    sigma_m : float (m)
        Contact relaxation length, > 0.
    """
    return -v_slip_m_per_s - np.divide(abs(v_roll_abs_m_per_s) * u_m, sigma_m)


@njit_serial
def saturated_tread_force(u_m, k_tread_N_per_m, F_limit_N):
    """Tread force ``k u`` saturated at ``+-F_limit`` (friction ``mu F_z`` or soil shear).

    Returns
    -------
    F_N : float (N)
        ``clip(k u, -F_limit, F_limit)``.
    u_clamped_m : float (m)
        The deflection consistent with the force, ``F / k``: while sliding, the tread deflection
        stays at the limit instead of winding up.
    """
    f = k_tread_N_per_m * u_m
    lim = F_limit_N if F_limit_N > 0.0 else 0.0
    if f > lim:
        f = lim
    elif f < -lim:
        f = -lim
    return f, np.divide(f, k_tread_N_per_m)


@njit_serial
def saturated_tread_rate(u_m, du_dt_m_per_s, k_tread_N_per_m, F_limit_N):
    """Tread deflection rate with the saturation applied (m/s).

    While ``|k u| >= F_limit`` (sliding) the part of ``du/dt`` that would deflect the tread
    further out is removed, so the state follows :func:`saturated_tread_force`'s clamped
    deflection without winding up; inward rates pass unchanged. Continuous-time counterpart of
    clamping the state, usable by any ODE solver.
    """
    lim = F_limit_N if F_limit_N > 0.0 else 0.0
    if abs(k_tread_N_per_m * u_m) >= lim and u_m * du_dt_m_per_s > 0.0:
        return 0.0
    return du_dt_m_per_s


@njit_serial
def rolling_resistance_moment(rrc, F_z_N, R_e_m, omega_rad_per_s, omega_eps_rad_per_s):
    """Rolling-resistance moment on the wheel about its spin axis (N m).

    ``M_y = -rrc F_z R_e omega / sqrt(omega^2 + omega_eps^2)``: magnitude ``rrc F_z R_e`` when
    rolling, opposite to the rotation, and smooth (linear) through ``omega = 0`` within
    ``omega_eps`` (rad/s, > 0), so a tire at rest is not driven by it.
    """
    if F_z_N <= 0.0:
        return 0.0
    s = np.divide(omega_rad_per_s, math.sqrt(omega_rad_per_s * omega_rad_per_s
                                             + omega_eps_rad_per_s * omega_eps_rad_per_s))
    return -rrc * F_z_N * R_e_m * s


@njit_serial
def aligning_moment(k_M_N_m_per_rad, transient_slip_angle_rad, F_z_N, F_limit_N, k_f_N_per_rad):
    """Self-aligning moment about the vertical axis (N m), brush-model trail collapse.

    Design: the transient slip angle is the one the lagged lateral force implies,
    ``alpha_t = F_y,linear / k_f`` (so the moment relaxes with the force). The brush model
    (Pacejka 2012, eqs. 3.19-3.25) gives, with ``theta = k_f / (3 F_limit)`` and
    ``s = theta tan(alpha_t)``,

        M_z = -k_M tan(alpha_t) (1 - |s|)^3   for |s| < 1,   0 beyond (full sliding),

    i.e. ``-k_M alpha_t`` at small slip (``k_M`` the aligning stiffness), the pneumatic trail
    shrinking as the sliding zone grows. The minus sign: the lateral force acts behind the
    contact centre, so the moment turns the wheel plane back toward its velocity.

    Parameters
    ----------
    k_M_N_m_per_rad : float (N m/rad)
        Aligning stiffness at zero slip.
    transient_slip_angle_rad : float (rad)
        ``alpha_t``; positive when the lateral force is positive (to the left).
    F_z_N : float (N)
        Normal load; no load, no moment.
    F_limit_N : float (N)
        Lateral force limit ``mu_y F_z`` (friction) or the soil shear limit.
    k_f_N_per_rad : float (N/rad)
        Cornering stiffness, sets the slip angle of full sliding ``atan(3 F_limit / k_f)``.
    """
    if F_z_N <= 0.0 or F_limit_N <= 0.0:
        return 0.0
    ta = math.tan(transient_slip_angle_rad)
    s = abs(np.divide(k_f_N_per_rad * ta, 3.0 * F_limit_N))
    if s >= 1.0:
        return 0.0
    g = 1.0 - s
    return -k_M_N_m_per_rad * ta * g * g * g

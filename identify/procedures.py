"""Procedures: one function per virtual test of the reference study, from time series to
rigid-ring parameters.

Every procedure takes plain SI arrays (and, where the physics needs one, an explicit mass or
inertia: never a buried constant) and returns a :class:`ProcedureResult`: a read-only mapping
``symbol -> value`` (SI, symbols of :data:`rigidring.params.SYMBOLS` where one exists), with
``std`` (standard errors), ``settings`` (everything the procedure chose or was given: ranges,
windows, masses) and ``notes`` (what a reader should know: infeasible relations, the study's
variant of a formula).

Procedures and the study's equations (Sharifi 2020):

=============================  ===================================  ======================
function                       parameters                           equations
=============================  ===================================  ======================
vertical_stiffness_ramp        k_tot                                6-1, Sec. 3.3.1
drum_cleat_first_mode          f, omega (first vertical mode)       Sec. 3.3.1, Fig. 3-8
rotational_step_release        k_btheta, c_btheta                   6-8 to 6-15
translational_step_release     k_by, c_by                           6-20 to 6-27
camber_step_release            k_bgamma, c_bgamma                   6-28 to 6-35
lateral_stiffness_rigid        k_l, c_l                             6-36 to 6-43
lateral_stiffness_soil         k_l_tot_soil, k_l_soil, c_l_soil     6-44 to 6-51
soil_vertical_stiffness        k_soil                               6-16
longitudinal_slip_sweep        k_k, c_cx (k_k / v_tr), k_cx         3-5, 3-6, 6-18, 6-19
cornering_sweep                k_f, k_M                             6-52, 6-53
rolling_resistance             rrc (single pass / per pass)         6-55
pressure_sinkage               k_c, k_phi, n (or k_eq, n)           4-1, 4-2
shear_box                      c, phi, K                            4-3, 4-4
=============================  ===================================  ======================
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from identify.signals import IdentificationError, check_series, free_decay
from identify.slopes import (linear_range_slope, secant_at_load, secant_stiffness, slip_ratio,
                            slope_at_zero, window_slope)
from identify.soil import SingularFitError, bekker_fit, janosi_fit, mohr_coulomb_fit
from identify.spectra import first_mode

__all__ = [
    "ProcedureResult",
    "StepRelease",
    "split_step_release",
    "steady_mean",
    "vertical_stiffness_ramp",
    "drum_cleat_first_mode",
    "rotational_step_release",
    "translational_step_release",
    "camber_step_release",
    "lateral_stiffness_rigid",
    "lateral_stiffness_soil",
    "soil_vertical_stiffness",
    "longitudinal_slip_sweep",
    "cornering_sweep",
    "rolling_resistance",
    "rolling_resistance_multipass",
    "pressure_sinkage",
    "shear_box",
    "RECORD_KINDS",
    "from_record",
]


@dataclass(frozen=True)
class ProcedureResult(Mapping):
    """Parameters identified by one procedure: ``result["k_by"]`` (SI), ``result.std["k_by"]``.

    ``value`` and ``std`` map symbols to floats (``std`` has ``None`` where the method gives
    no uncertainty); ``unit`` maps symbols to SI unit tokens; ``settings`` and ``notes``
    describe how the values were obtained; ``details`` holds the full estimator outputs.
    """

    procedure: str
    value: dict
    std: dict
    unit: dict
    settings: dict = field(default_factory=dict)
    notes: tuple = ()
    details: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.value[key]

    def __iter__(self):
        return iter(self.value)

    def __len__(self):
        return len(self.value)

    def as_dict(self) -> dict:
        """JSON-ready form: ``{"procedure", "values": {symbol: {"value", "std", "unit"}},
        "settings", "notes", "details"}``."""
        return {
            "procedure": self.procedure,
            "values": {k: {"value": _f(v), "std": _f(self.std.get(k)), "unit": self.unit.get(k)}
                       for k, v in self.value.items()},
            "settings": _jsonable(self.settings),
            "notes": list(self.notes),
            "details": _jsonable(self.details),
        }


def _f(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        return _f(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _positive(value, name):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise IdentificationError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise IdentificationError(f"{name} must be finite and > 0, got {value!r}")
    return v


# --------------------------------------------------------------------------- helpers


def steady_mean(t, y, *, name: str = "y"):
    """Mean of the steady part of a record, the initial transient cut by the MSER rule.

    The truncation point ``d`` minimises ``var(y[d:]) / (n - d)^2`` over the first half of the
    record (White 1997, MSER); the standard error uses batch means (20 batches) so that
    correlated samples are not counted as independent.

    Returns
    -------
    (mean, std_error, t_start) : (unit of y, unit of y, s)

    References
    ----------
    White, K.P. (1997). An effective truncation heuristic for bias reduction in simulation
    output. Simulation 69(6), 323-334.
    """
    t, y = check_series(t, y, name=name, min_samples=20)
    n = y.size
    best, d_best = math.inf, 0
    step = max(n // 200, 1)
    for d in range(0, n // 2, step):
        tail = y[d:]
        stat = tail.var() / (n - d) ** 2
        if stat < best:
            best, d_best = stat, d
    tail = y[d_best:]
    nb = 20 if tail.size >= 40 else max(tail.size // 2, 2)
    m = tail.size // nb
    bm = tail[: m * nb].reshape(nb, m).mean(axis=1)
    se = float(bm.std(ddof=1) / math.sqrt(nb))
    return float(tail.mean()), se, float(t[d_best])


@dataclass(frozen=True)
class StepRelease:
    """A step-release record split at the release: hold window statistics and the decay."""

    load_hold: float
    load_hold_std: float
    response_hold: float
    response_hold_std: float
    t_release: float
    hold_window: tuple
    t_decay: np.ndarray
    y_decay: np.ndarray


def split_step_release(t, load, response, *, hold_fraction: float = 0.3,
                       release_fraction: float = 0.5) -> StepRelease:
    """Split a step-release record: the hold before release, the free decay after.

    The release is the first sample after the largest load where ``|load|`` falls below
    ``release_fraction`` of the held load. The hold statistics are averaged over the last
    ``hold_fraction`` of the time between the largest load and the release (the steady part).

    Parameters
    ----------
    t : array_like (s)
    load : array_like (N or N m)
        Applied force or moment.
    response : array_like (m or rad)
        Displacement or rotation.

    Raises
    ------
    IdentificationError
        No release found, or too short a hold or decay.
    """
    t, load = check_series(t, load, name="load")
    _, response = check_series(t, response, name="response")
    i_max = int(np.argmax(np.abs(load)))
    f_max = abs(load[i_max])
    if f_max == 0:
        raise IdentificationError("the load is zero throughout: no step to release")
    low = np.flatnonzero(np.abs(load[i_max:]) < release_fraction * f_max)
    if low.size == 0:
        raise IdentificationError("the load is never released (it stays above half its peak)")
    i_rel = i_max + int(low[0])
    # hold window: the loaded samples before release, their last hold_fraction
    loaded = np.flatnonzero(np.abs(load[:i_rel]) >= release_fraction * f_max)
    i0 = int(loaded[0])
    i_h = i0 + int((1 - hold_fraction) * (i_rel - i0))
    if i_rel - i_h < 5:
        raise IdentificationError(
            f"hold too short before the release at t = {t[i_rel]:.4g} s: {i_rel - i_h} samples "
            "in the steady window (need 5)"
        )
    lh, yh = load[i_h:i_rel], response[i_h:i_rel]
    if t.size - i_rel < 32:
        raise IdentificationError(f"decay after release too short: {t.size - i_rel} samples (need 32)")
    return StepRelease(
        float(lh.mean()), float(lh.std(ddof=1) / math.sqrt(lh.size)),
        float(yh.mean()), float(yh.std(ddof=1) / math.sqrt(yh.size)),
        float(t[i_rel]), (float(t[i_h]), float(t[i_rel - 1])), t[i_rel:], response[i_rel:],
    )


def _settled_position(y: np.ndarray) -> float:
    """Position the decay settles to: the mean of its last tenth (at least 5 samples)."""
    return float(np.mean(y[-max(5, y.size // 10):]))


def _undershoot(sr: StepRelease) -> float:
    """Largest overshoot past the equilibrium after release (mean of the last tenth of the
    decay), smoothed over 1 % of the decay, as a fraction of the held deflection: an
    oscillating release overshoots (2 % at zeta = 0.78), an overdamped one does not."""
    y = sr.y_decay
    y_eq = _settled_position(y)
    d0 = sr.response_hold - y_eq
    if d0 == 0:
        return 0.0
    w = max(1, y.size // 100)
    r = np.convolve((y - y_eq) / d0, np.ones(w) / w, mode="valid")
    return float(max(0.0, -r.min()))


def _overdamped_release(name, sr: StepRelease, m, k_sym, c_sym, k_unit, c_unit, mass_name,
                        eqs) -> ProcedureResult:
    """Stiffness and damping from a release that does not oscillate (overdamped).

    Once the fast root has died (below 60 % of the held deflection), the decay is
    ``y_eq + B exp(s t)`` with the slow root ``s`` of ``m s^2 + c s + k = 0``; ``y_eq``, ``B``
    and ``s`` are fitted together (linear in ``y_eq``, ``B`` for each ``s``), so a record that
    has not quite settled does not bias the equilibrium. The static stiffness is the held
    load over the deflection from ``y_eq``, and ``c = -(m s^2 + k) / s``; the result is a
    single overdamped mode only if ``zeta = c / (2 sqrt(k m)) >= 1`` (a note says otherwise).
    """
    from scipy.optimize import minimize_scalar

    t = sr.t_decay - sr.t_decay[0]
    y = sr.y_decay
    y_guess = _settled_position(y)
    d_guess = sr.response_hold - y_guess
    if d_guess == 0:
        raise IdentificationError("no deflection under the held load")
    below = np.flatnonzero((y - y_guess) / d_guess < 0.6)
    if below.size == 0 or y.size - below[0] < 10:
        raise IdentificationError(
            f"no oscillation, and no return to equilibrium to fit after the release at "
            f"t = {sr.t_release:.4g} s (fewer than 10 samples below 60 % of the deflection)")
    tt, yy = t[below[0]:] - t[below[0]], y[below[0]:]

    def fit(log_rate):
        e = np.exp(-np.exp(log_rate) * tt)
        a = np.column_stack([np.ones_like(tt), e])
        coef, *_ = np.linalg.lstsq(a, yy, rcond=None)
        return coef, float(np.sum((a @ coef - yy) ** 2))

    span = max(float(tt[-1]), 1e-12)
    best = minimize_scalar(lambda q: fit(q)[1], bounds=(math.log(0.1 / span),
                                                        math.log(1e3 / span)),
                           method="bounded", options={"xatol": 1e-6})
    (y_eq, _), _ = fit(best.x)
    s1 = -math.exp(best.x)
    d0 = sr.response_hold - float(y_eq)
    if d0 == 0:
        raise IdentificationError("no deflection under the held load")
    k = sr.load_hold / d0
    c = -(m * s1 * s1 + k) / s1
    zeta = c / (2.0 * math.sqrt(k * m)) if k > 0 else float("nan")
    notes = [f"no oscillation after the release: overdamped decay, slow root {s1:.4g} 1/s "
             "fitted with the equilibrium below 60 % of the deflection; c = -(m s^2 + k)/s"]
    if not zeta >= 1.0:
        notes.append(f"zeta = {zeta:.3g} < 1 from the slow root: the decay is not that of a "
                     f"single overdamped mode with the stated {mass_name} (e.g. creep)")
    k_std = abs(k) * math.hypot(sr.load_hold_std / sr.load_hold if sr.load_hold else 0.0,
                                sr.response_hold_std / abs(d0))
    values = {k_sym: k, c_sym: c, "zeta": zeta, "decay_rate": -s1}
    std = {k_sym: k_std, c_sym: None, "zeta": None, "decay_rate": None}
    units = {k_sym: k_unit, c_sym: c_unit, "zeta": "1", "decay_rate": "per_s"}
    settings = {mass_name: m, "t_release_s": sr.t_release, "hold_window_s": sr.hold_window,
                "load_hold": sr.load_hold, "response_hold": sr.response_hold,
                "equilibrium_after_release": float(y_eq), "estimator": "overdamped_slow_root",
                "equations": eqs}
    return ProcedureResult(name, values, std, units, settings, tuple(notes), {})


def _step_release_procedure(name, t, load, response, mass, k_sym, c_sym, k_unit, c_unit,
                            mass_name, eqs, overdamped_ok: bool = False,
                            sr: StepRelease | None = None, **kw) -> ProcedureResult:
    m = _positive(mass, mass_name)
    if sr is None:
        sr = split_step_release(t, load, response, **kw)
    if overdamped_ok and _undershoot(sr) < 0.02:
        return _overdamped_release(name, sr, m, k_sym, c_sym, k_unit, c_unit, mass_name, eqs)
    summ = free_decay(sr.t_decay, sr.y_decay)
    fit = summ.fit
    # stiffness: held load over deflection from the released equilibrium (the fitted offset)
    defl = sr.response_hold - fit.offset
    if defl == 0:
        raise IdentificationError("no deflection under the held load")
    k = sr.load_hold / defl
    off_std = math.sqrt(max(fit.extra.get("residual_std", 0.0) ** 2 / max(fit.n_used, 1), 0.0))
    k_std = abs(k) * math.hypot(sr.load_hold_std / sr.load_hold if sr.load_hold else 0.0,
                                math.hypot(sr.response_hold_std, off_std) / abs(defl))
    c, c_std = fit.damping(m)
    cc, cc_std = fit.critical_damping(m)
    k_dyn, k_dyn_std = fit.stiffness_from_frequency(m)
    values = {k_sym: k, c_sym: c, "zeta": fit.zeta, "omega_n": fit.omega_n,
              "omega_d": fit.omega_d, "delta": fit.delta, "tau_d": fit.tau_d, "c_c": cc}
    std = {k_sym: k_std, c_sym: c_std, "zeta": fit.zeta_std, "omega_n": fit.omega_n_std,
           "omega_d": fit.omega_d_std, "delta": fit.delta_std, "tau_d": fit.tau_d_std,
           "c_c": cc_std}
    units = {k_sym: k_unit, c_sym: c_unit, "zeta": "1", "omega_n": "rad_per_s",
             "omega_d": "rad_per_s", "delta": "1", "tau_d": "s", "c_c": c_unit}
    notes = []
    rel = abs(k_dyn / k - 1)
    if rel > 0.1:
        notes.append(
            f"the static stiffness {k:.6g} and the stiffness implied by the frequency and the "
            f"stated {mass_name} ({k_dyn:.6g} = {mass_name} * omega_n^2) differ by "
            f"{100 * rel:.0f} %: the {mass_name} does not match the oscillating body, or the "
            "oscillation is not single-degree-of-freedom"
        )
    details = {"free_decay": summ.as_dict(m), "k_from_frequency": k_dyn,
               "k_from_frequency_std": k_dyn_std}
    settings = {mass_name: m, "t_release_s": sr.t_release, "hold_window_s": sr.hold_window,
                "load_hold": sr.load_hold, "response_hold": sr.response_hold,
                "equilibrium_after_release": fit.offset, "estimator": "damped_sine_fit",
                "equations": eqs}
    if summ.two_peak is not None:
        details["two_peak_" + c_sym] = summ.two_peak.damping(m)
    return ProcedureResult(name, values, std, units, settings, tuple(notes), details)


# --------------------------------------------------------------------------- procedures


def vertical_stiffness_ramp(deflection_m, force_N, *, load_window_fraction=None,
                            load_window_N=None, deflection_window_m=None, at_load_N=None,
                            **kw) -> ProcedureResult:
    """Total vertical stiffness on rigid ground from a ramp load (Eq. 6-1).

    By default the slope of force against deflection over the automatically chosen linear
    range (:func:`identify.slopes.linear_range_slope`). A fixed window gives one definition
    for every record (mesh convergence, comparisons): ``load_window_fraction=(a, b)`` is the
    slope over loads ``a F_max .. b F_max`` of the loading branch (``F_max`` the largest
    force; e.g. ``(0.2, 1.0)``), ``load_window_N`` the same in newtons, ``deflection_window_m``
    over a deflection range (:func:`identify.slopes.window_slope`). ``at_load_N`` is the
    study's Eq. 6-1 as its Table 6-1 applies it: the applied load over the deflection where
    the force first reaches it (:func:`identify.slopes.secant_at_load`; in
    :func:`from_record`, ``at_load_N="condition"`` takes the record's condition load). The
    literal ``load / deflection`` at the largest load is given in ``details["k_tot_secant"]``.

    Parameters
    ----------
    deflection_m : array_like (m)
    force_N : array_like (N)
    load_window_fraction : (float, float), optional
        Window as fractions (1) of the largest force.
    load_window_N : (float, float), optional (N)
    deflection_window_m : (float, float), optional (m)
    at_load_N : float, optional (N)
    """
    given = [n for n, v in (("load_window_fraction", load_window_fraction),
                            ("load_window_N", load_window_N),
                            ("deflection_window_m", deflection_window_m),
                            ("at_load_N", at_load_N)) if v is not None]
    if len(given) > 1:
        raise IdentificationError(f"vertical_stiffness_ramp: give at most one window, got "
                                  f"{', '.join(given)}")
    if given:
        if kw:
            raise IdentificationError(f"vertical_stiffness_ramp: {sorted(kw)} apply to the "
                                      "automatic range, not to a fixed window")
        f = np.asarray(force_N, dtype=float)
        if at_load_N is not None:
            k, x_load = secant_at_load(deflection_m, f, float(at_load_N))
            if not math.isfinite(k):
                raise IdentificationError(f"vertical_stiffness_ramp: the force never reaches "
                                          f"at_load_N = {float(at_load_N):g} N at a positive "
                                          f"deflection (largest {np.max(f):g} N)")
            return ProcedureResult(
                "vertical_stiffness_ramp", {"k_tot": k}, {"k_tot": None}, {"k_tot": "N_per_m"},
                {"window": "at_load_N", "at_load_N": float(at_load_N),
                 "deflection_at_load_m": x_load, "equations": "6-1"}, (),
                {"k_tot_secant": secant_stiffness(deflection_m, force_N)})
        if load_window_fraction is not None:
            try:
                a, b = (float(load_window_fraction[0]), float(load_window_fraction[1]))
            except (TypeError, ValueError, IndexError):
                raise IdentificationError("load_window_fraction must be a pair (a, b) of "
                                          f"fractions of the largest force, got "
                                          f"{load_window_fraction!r}") from None
            if not 0.0 <= a < b <= 1.0:
                raise IdentificationError("load_window_fraction must satisfy 0 <= a < b <= 1, "
                                          f"got ({a}, {b})")
            f_max = float(np.max(np.abs(f))) if f.size else 0.0
            win = {"y_window": (a * f_max, b * f_max)}
        elif load_window_N is not None:
            win = {"y_window": tuple(load_window_N)}
        else:
            win = {"x_window": tuple(deflection_window_m)}
        r = window_slope(deflection_m, force_N, xname="deflection_m", yname="force_N", **win)
        method = {"window": given[0], given[0]: [float(v) for v in
                                                  (load_window_fraction or load_window_N or
                                                   deflection_window_m)]}
        notes = ()
    else:
        r = linear_range_slope(deflection_m, force_N, xname="deflection_m", yname="force_N",
                               **kw)
        method = {"window": "automatic linear range"}
        notes = (() if r.linear else
                 ("no range passed the linearity test; the least-curved range was used",))
    return ProcedureResult(
        "vertical_stiffness_ramp", {"k_tot": r.slope}, {"k_tot": r.slope_std}, {"k_tot": "N_per_m"},
        {"linear_range_m": r.x_range, "n_points": r.n_points, "equations": "6-1", **method},
        notes,
        {"k_tot_secant": secant_stiffness(deflection_m, force_N), "intercept_N": r.intercept,
         "curvature_t": r.curvature_t},
    )


def drum_cleat_first_mode(t_s, force_N, *, drum_speed_rad_per_s: float,
                          drum_radius_m: float | None = None, wheel_radius_m: float | None = None,
                          f_min_hz: float = 5.0, f_max_hz: float | None = None,
                          window: str = "hann", halfwidth_hz: float | None = None,
                          n_harmonics: int = 4) -> ProcedureResult:
    """First vertical mode from a drum-cleat record (Sec. 3.3.1, Fig. 3-8).

    The drum rotation frequency ``Omega / 2 pi`` and, if both radii are given, the wheel's
    ``Omega R_drum / (2 pi R_wheel)``, with all their harmonics, are excluded; the lowest
    remaining peak is the first structural mode (:func:`identify.spectra.first_mode`).

    Parameters
    ----------
    t_s : array_like (s)
    force_N : array_like (N)
        Vertical spindle force.
    drum_speed_rad_per_s : float (rad/s)
        Drum angular speed (the study: 5.55 and 11.1 rad/s).
    drum_radius_m, wheel_radius_m : float (m), optional
        Radii for the wheel rotation frequency (the study's drum: 2.5 m).
    f_min_hz : float (Hz)
        Lowest frequency searched (default 5 Hz).
    halfwidth_hz : float (Hz), optional
        Half width of the band excluded around each rotation line and harmonic (default
        six raw resolution bins, ``6 / T``: on a record of 0.25 s that is 24 Hz, which hides a
        mode below about 46 Hz behind the fourth wheel harmonic; a short FE record with weak
        rotation lines can use three bins, where a Hann window's side lobes are down 31 dB).
    n_harmonics : int
        Harmonics of each rotation frequency excluded (default 4).
    """
    om = _positive(drum_speed_rad_per_s, "drum_speed_rad_per_s")
    rot = [om / (2 * math.pi)]
    if drum_radius_m is not None and wheel_radius_m is not None:
        rot.append(om * _positive(drum_radius_m, "drum_radius_m")
                   / (2 * math.pi * _positive(wheel_radius_m, "wheel_radius_m")))
    if halfwidth_hz is not None:
        halfwidth_hz = _positive(halfwidth_hz, "halfwidth_hz")
    pk = first_mode(t_s, force_N, rotation_hz=rot, f_min=f_min_hz, f_max=f_max_hz, window=window,
                    halfwidth_hz=halfwidth_hz, n_harmonics=int(n_harmonics))
    values = {"f": pk.f_peak, "omega": 2 * math.pi * pk.f_peak}
    std = {"f": None, "omega": None}
    units = {"f": "Hz", "omega": "rad_per_s"}
    if pk.zeta_half_power is not None:
        values["zeta"] = pk.zeta_half_power
        std["zeta"] = None
        units["zeta"] = "1"
    return ProcedureResult(
        "drum_cleat_first_mode", values, std, units,
        {"rotation_hz": rot, "search_band_hz": (f_min_hz, f_max_hz), "window": window,
         "resolution_hz": pk.df_raw, "halfwidth_hz": halfwidth_hz, "n_harmonics": n_harmonics},
        ("spectral estimates carry no standard error; resolution_hz is the raw FFT resolution "
         "(the peak is interpolated well below it)",),
        {"peak": pk.as_dict()},
    )


def rotational_step_release(t_s, moment_N_m, theta_rad, *, inertia_kg_m2: float,
                            **kw) -> ProcedureResult:
    """In-plane rotational stiffness and damping: ``k_btheta = M / theta_ss`` (Eq. 6-8) and
    ``c_btheta = zeta 2 I_by omega_n`` (Eq. 6-9 to 6-15) from a step release.

    Parameters
    ----------
    t_s : array_like (s)
    moment_N_m : array_like (N m)
        Applied moment about the spin axis (force times lever arm).
    theta_rad : array_like (rad)
        Belt rotation relative to the rim.
    inertia_kg_m2 : float (kg m^2)
        Belt inertia about the spin axis ``I_by`` (the study states 5.586 kg m^2).
    """
    return _step_release_procedure("rotational_step_release", t_s, moment_N_m, theta_rad,
                                   inertia_kg_m2, "k_btheta", "c_btheta", "N_m_per_rad",
                                   "N_m_s_per_rad", "inertia_kg_m2", "6-8 to 6-15", **kw)


def translational_step_release(t_s, force_N, y_m, *, mass_kg: float, **kw) -> ProcedureResult:
    """Out-of-plane translational sidewall stiffness and damping ``k_by``, ``c_by``
    (Eq. 6-20 to 6-27) from a lateral step release of the belt.

    Parameters
    ----------
    t_s : array_like (s)
    force_N : array_like (N)
        Total applied lateral force (the study: two 15 kN loads, 30 kN).
    y_m : array_like (m)
        Belt lateral displacement.
    mass_kg : float (kg)
        Oscillating mass (the study's Eq. 6-26 uses 67.2 kg, the tire plus rim; the belt is
        37.2 kg: state which).
    """
    return _step_release_procedure("translational_step_release", t_s, force_N, y_m, mass_kg,
                                   "k_by", "c_by", "N_per_m", "N_s_per_m", "mass_kg",
                                   "6-20 to 6-27", **kw)


def camber_step_release(t_s, moment_N_m, gamma_rad, *, inertia_kg_m2: float,
                        **kw) -> ProcedureResult:
    """Out-of-plane rotational sidewall stiffness and damping ``k_bgamma``, ``c_bgamma``
    (Eq. 6-28 to 6-35) from a step release of a moment about the longitudinal axis.

    Parameters
    ----------
    t_s : array_like (s)
    moment_N_m : array_like (N m)
        Applied moment (the two opposite lateral loads times their distance).
    gamma_rad : array_like (rad)
        Belt rotation about the longitudinal axis.
    inertia_kg_m2 : float (kg m^2)
        Belt inertia about the longitudinal axis ``I_bx``.
    """
    return _step_release_procedure("camber_step_release", t_s, moment_N_m, gamma_rad,
                                   inertia_kg_m2, "k_bgamma", "c_bgamma", "N_m_per_rad",
                                   "N_m_s_per_rad", "inertia_kg_m2", "6-28 to 6-35", **kw)


def lateral_stiffness_rigid(t_s, force_N, y_m, *, mass_kg: float, **kw) -> ProcedureResult:
    """Lateral stiffness and damping at the spindle on rigid ground, ``k_l``, ``c_l``
    (Eq. 6-36 to 6-43) from a lateral step release.

    Parameters
    ----------
    t_s : array_like (s)
    force_N : array_like (N)
        Lateral spindle force (the study: 1.5 kN).
    y_m : array_like (m)
        Spindle lateral displacement.
    mass_kg : float (kg)
        Oscillating mass (the study: wheel, 67.2 kg).
    """
    return _step_release_procedure("lateral_stiffness_rigid", t_s, force_N, y_m, mass_kg,
                                   "k_l", "c_l", "N_per_m", "N_s_per_m", "mass_kg",
                                   "6-36 to 6-43", **kw)


def lateral_stiffness_soil(t_s, force_N, y_m, *, mass_kg: float, k_l_N_per_m: float,
                           **kw) -> ProcedureResult:
    """Lateral stiffness on soil: total ``k_l_tot_soil`` and damping ``c_l_soil`` from a
    lateral step release on soil, and the soil's own lateral spring from the series relation
    ``1/k_l_soil = 1/k_l_tot_soil - 1/k_l`` (Eq. 6-44).

    On soil the release may not oscillate (the rut damps it): then the damping comes from the
    slow root of the overdamped decay (:func:`_overdamped_release`) and a note says so.

    A soil spring in series can only lower the total stiffness: if ``k_l_tot_soil >= k_l``
    the relation has no positive solution, ``k_l_soil`` is omitted and a note says so (the
    study prints the absolute value of the negative result in that case).

    Parameters
    ----------
    t_s, force_N, y_m, mass_kg
        As :func:`lateral_stiffness_rigid`.
    k_l_N_per_m : float (N/m)
        Lateral stiffness on rigid ground at the same load and pressure.
    """
    kl = _positive(k_l_N_per_m, "k_l_N_per_m")
    t, f = check_series(t_s, force_N, name="force_N")
    _, y = check_series(t, y_m, name="y_m")
    sr = split_step_release(t, f, y, **kw)
    try:
        base = _step_release_procedure("lateral_stiffness_soil", t, f, y, mass_kg,
                                       "k_l_tot_soil", "c_l_soil", "N_per_m", "N_s_per_m",
                                       "mass_kg", "6-44 to 6-51", overdamped_ok=True, sr=sr)
    except IdentificationError as exc:
        base = _hold_only_lateral(sr, f, y, mass_kg, str(exc))
    values, std, units = dict(base.value), dict(base.std), dict(base.unit)
    notes = list(base.notes)
    kt, kt_s = values["k_l_tot_soil"], std["k_l_tot_soil"]
    inv = 1.0 / kt - 1.0 / kl
    if inv > 0:
        ks = 1.0 / inv
        values["k_l_soil"] = ks
        std["k_l_soil"] = ks**2 * kt_s / kt**2
        units["k_l_soil"] = "N_per_m"
    else:
        notes.append(
            f"series relation infeasible: k_l_tot_soil = {kt:.6g} N/m is not below k_l = {kl:.6g} "
            f"N/m, so 1/k_l_soil = {inv:.4g} m/N < 0; no positive soil spring in series explains "
            "it (the study prints |1/inv| in this case)"
        )
    settings = dict(base.settings, k_l_N_per_m=kl)
    return ProcedureResult(base.procedure, values, std, units, settings, tuple(notes), base.details)


def _hold_only_lateral(sr: StepRelease, f: np.ndarray, y: np.ndarray, mass_kg, why: str
                       ) -> ProcedureResult:
    """``k_l_tot_soil`` from the hold alone when the release gives no free decay to fit
    (plastic soil keeps a set and the wheel creeps in its rut): the held force over the held
    displacement from the position before the load (the samples before the force first
    exceeds 5 % of the hold); ``c_l_soil`` is then not identified and a note says why.
    ``sr`` is the record ``f`` (N), ``y`` (m) already split by :func:`split_step_release`."""
    pre = np.flatnonzero(np.abs(f) > 0.05 * abs(sr.load_hold))
    if pre.size == 0 or pre[0] < 3:
        raise IdentificationError("lateral release on soil: no free decay to fit and no "
                                  "unloaded samples before the load to measure from")
    y0 = float(np.mean(y[: pre[0]]))
    d = sr.response_hold - y0
    if d == 0:
        raise IdentificationError("no deflection under the held load")
    k = sr.load_hold / d
    k_std = abs(k) * math.hypot(sr.load_hold_std / sr.load_hold if sr.load_hold else 0.0,
                                sr.response_hold_std / abs(d))
    note = (f"the release gives no free decay to fit ({why}); k_l_tot_soil is the held force "
            "over the held displacement from the position before the load, c_l_soil is not "
            "identified")
    settings = {"mass_kg": _positive(mass_kg, "mass_kg"), "t_release_s": sr.t_release,
                "hold_window_s": sr.hold_window, "load_hold": sr.load_hold,
                "response_hold": sr.response_hold, "position_before_load": y0,
                "estimator": "hold_only", "equations": "6-44"}
    return ProcedureResult("lateral_stiffness_soil", {"k_l_tot_soil": k},
                           {"k_l_tot_soil": k_std}, {"k_l_tot_soil": "N_per_m"}, settings,
                           (note,), {})


def soil_vertical_stiffness(sinkage_m, force_N, **kw) -> ProcedureResult:
    """Soil vertical stiffness under the tire, ``k_soil`` (Eq. 6-16).

    The study defines it as applied load over sinkage (a secant): that is ``k_soil``. The
    tangent over the linear range of the load-sinkage curve is in ``details`` (soil stiffens
    with load, so the two differ).

    Parameters
    ----------
    sinkage_m : array_like (m)
        Sinkage of the tire into the soil (spindle travel minus tire deflection, as the rig
        reports it).
    force_N : array_like (N)
        Vertical load.
    """
    ks = secant_stiffness(sinkage_m, force_N)
    r = linear_range_slope(sinkage_m, force_N, xname="sinkage_m", yname="force_N", **kw)
    return ProcedureResult(
        "soil_vertical_stiffness", {"k_soil": ks}, {"k_soil": None}, {"k_soil": "N_per_m"},
        {"definition": "secant: load / sinkage at the largest load (Eq. 6-16)",
         "equations": "6-16"}, (),
        {"k_soil_tangent": r.slope, "k_soil_tangent_std": r.slope_std,
         "tangent_range_m": r.x_range},
    )


def longitudinal_slip_sweep(v_m_per_s, omega_rad_per_s, fx_N, *, radius_m: float,
                            contact_half_length_m: float | None = None,
                            tread_speed_m_per_s: float | None = None,
                            mode: str = "traction", study_range: float = 0.1) -> ProcedureResult:
    """Longitudinal slip stiffness at zero slip ``k_k`` (Eq. 3-5, 3-6, 6-18), with the tread
    stiffness ``k_cx = k_k / a`` (Eq. 6-19) and damping ``c_cx = k_k / v_tr`` when ``a`` and
    ``v_tr`` are given.

    Slip is in unit slip (Eq. 3-5 without the factor 100), so ``k_k`` is in N per unit slip;
    the slope per percent would be 100 times smaller. The slope at zero comes from
    :func:`identify.slopes.slope_at_zero`; the study's straight line over 0-10 % slip is in
    ``details["k_k_study_line"]`` (it underestimates ``k_k`` whenever the curve bends
    before 10 %).

    Parameters
    ----------
    v_m_per_s : array_like (m/s)
        Wheel-centre forward speed.
    omega_rad_per_s : array_like (rad/s)
        Spin rate.
    fx_N : array_like (N)
        Longitudinal force.
    radius_m : float (m)
        Rolling radius in the slip definition.
    contact_half_length_m : float (m), optional
        Half contact length ``a``.
    tread_speed_m_per_s : float (m/s), optional
        Steady tread speed ``v_tr``.
    """
    s = slip_ratio(v_m_per_s, omega_rad_per_s, _positive(radius_m, "radius_m"), mode=mode)
    fx = np.asarray(fx_N, dtype=float)
    r = slope_at_zero(s, fx, xname="slip", yname="fx_N")
    values, std, units = {"k_k": r.slope}, {"k_k": r.slope_std}, {"k_k": "N_per_unit_slip"}
    if contact_half_length_m is not None:
        a = _positive(contact_half_length_m, "contact_half_length_m")
        values["k_cx"], std["k_cx"], units["k_cx"] = r.slope / a, r.slope_std / a, "N_per_m"
    if tread_speed_m_per_s is not None:
        v = _positive(tread_speed_m_per_s, "tread_speed_m_per_s")
        values["c_cx"], std["c_cx"], units["c_cx"] = r.slope / v, r.slope_std / v, "N_s_per_m"
    details = {}
    near = np.abs(s) <= study_range
    if near.sum() >= 3:
        line = slope_at_zero(s[near], fx[near], x_max=study_range, degree=1, min_points=3)
        details["k_k_study_line"] = line.slope
    return ProcedureResult(
        "longitudinal_slip_sweep", values, std, units,
        {"slip_definition": mode, "radius_m": radius_m, "slip_region": r.x_range,
         "n_points": r.n_points, "local_polynomial_degree": int(r.curvature_t),
         "equations": "3-5, 3-6, 6-18, 6-19"}, (), details,
    )


def cornering_sweep(alpha_rad, fy_N, mz_N_m=None) -> ProcedureResult:
    """Cornering stiffness ``k_f`` (Eq. 6-52) and aligning-moment stiffness ``k_M``
    (Eq. 6-53) at zero slip angle, from steady values at several slip angles.

    The slopes at zero come from :func:`identify.slopes.slope_at_zero`; magnitudes are
    reported (the sign of ``F_y`` against ``alpha`` depends on the axis convention; it is in
    ``settings``). Use :func:`steady_mean` to reduce each run's time series to one value.

    Parameters
    ----------
    alpha_rad : array_like (rad)
        Slip angles (the study: 0, 1, 2, 4, ... 12 degrees).
    fy_N : array_like (N)
        Steady lateral force at each angle.
    mz_N_m : array_like (N m), optional
        Steady aligning moment at each angle.
    """
    r = slope_at_zero(alpha_rad, fy_N, xname="alpha_rad", yname="fy_N", min_points=4)
    values = {"k_f": abs(r.slope)}
    std = {"k_f": r.slope_std}
    units = {"k_f": "N_per_rad"}
    settings = {"alpha_region_rad": r.x_range, "fy_sign": int(np.sign(r.slope)),
                "equations": "6-52, 6-53"}
    details = {"k_f_study_line": abs(slope_at_zero(alpha_rad, fy_N, degree=1, min_points=3,
                                                   x_max=float(np.max(np.abs(alpha_rad)))).slope)}
    if mz_N_m is not None:
        rm = slope_at_zero(alpha_rad, mz_N_m, xname="alpha_rad", yname="mz_N_m", min_points=4)
        values["k_M"], std["k_M"], units["k_M"] = abs(rm.slope), rm.slope_std, "N_m_per_rad"
        settings["mz_sign"] = int(np.sign(rm.slope))
        settings["alpha_region_mz_rad"] = rm.x_range
    return ProcedureResult("cornering_sweep", values, std, units, settings, (), details)


def rolling_resistance(t_s, fx_N, fz_N) -> ProcedureResult:
    """Rolling resistance coefficient ``rrc = F_x / F_z`` averaged over the steady part
    (Eq. 6-55).

    The steady part is found by the MSER rule on ``F_x / F_z`` (:func:`steady_mean`); the
    ratio of the magnitudes of the steady means of ``F_x`` and ``F_z`` is reported, its
    standard error from batch means. ``F_x`` resisting the motion may be negative in the rig's
    axes: the magnitude is reported.

    Parameters
    ----------
    t_s : array_like (s)
    fx_N : array_like (N)
        Longitudinal (resisting) force.
    fz_N : array_like (N)
        Vertical force.
    """
    t, fx = check_series(t_s, fx_N, name="fx_N", min_samples=20)
    _, fz = check_series(t, fz_N, name="fz_N", min_samples=20)
    if np.any(fz == 0):
        raise IdentificationError("fz_N is zero at some sample: F_x / F_z undefined")
    # signed ratio for the truncation (|F_x| of a noisy small force would be biased upward)
    ratio = fx / fz
    _, _, t0 = steady_mean(t, ratio, name="rrc")
    sel = t >= t0
    mx, sx, _ = _batch_stats(fx[sel])
    mz, sz, _ = _batch_stats(fz[sel])
    mx, mz = abs(mx), abs(mz)
    rrc = mx / mz
    se = rrc * math.hypot(sx / mx if mx else 0.0, sz / mz)
    return ProcedureResult(
        "rolling_resistance", {"rrc": rrc}, {"rrc": se}, {"rrc": "1"},
        {"steady_from_s": t0, "equations": "6-55"}, (),
        {"fx_mean_N": mx, "fz_mean_N": mz},
    )


def _batch_stats(y):
    nb = 20 if y.size >= 40 else max(y.size // 2, 2)
    m = y.size // nb
    bm = y[: m * nb].reshape(nb, m).mean(axis=1)
    return float(y.mean()), float(bm.std(ddof=1) / math.sqrt(nb)), nb


def rolling_resistance_multipass(passes) -> ProcedureResult:
    """Rolling resistance coefficient of each pass over the same soil (Table 6-18).

    Parameters
    ----------
    passes : sequence of (t_s, fx_N, fz_N)
        One record per pass, in order.

    Returns
    -------
    ProcedureResult
        ``rrc_pass1``, ``rrc_pass2``, ... (1).
    """
    values, std, units, settings = {}, {}, {}, {}
    for i, item in enumerate(passes, start=1):
        try:
            t, fx, fz = item
        except (TypeError, ValueError):
            raise IdentificationError(f"pass {i}: expected (t_s, fx_N, fz_N)") from None
        r = rolling_resistance(t, fx, fz)
        values[f"rrc_pass{i}"], std[f"rrc_pass{i}"], units[f"rrc_pass{i}"] = r["rrc"], r.std["rrc"], "1"
        settings[f"pass{i}_steady_from_s"] = r.settings["steady_from_s"]
    if not values:
        raise IdentificationError("no passes given")
    return ProcedureResult("rolling_resistance_multipass", values, std, units, settings)


def pressure_sinkage(plates) -> ProcedureResult:
    """Bekker parameters from pressure-sinkage tests (Eq. 4-1): see
    :func:`identify.soil.bekker_fit`.

    Parameters
    ----------
    plates : sequence of (b_m, z_m, p_Pa)
        Plate size (m; radius of a circular plate), sinkage (m) and pressure (Pa) arrays.
    """
    r = bekker_fit(plates)
    if r.k_c is None:
        values = {"k_eq": r.k_eq[0], "n": r.n}
        std = {"k_eq": r.k_eq_std[0], "n": r.n_std}
        units = {"k_eq": "N_per_m_n2", "n": "1"}
    else:
        values = {"k_c": r.k_c, "k_phi": r.k_phi, "n": r.n}
        std = {"k_c": r.k_c_std, "k_phi": r.k_phi_std, "n": r.n_std}
        units = {"k_c": "N_per_m_n1", "k_phi": "N_per_m_n2", "n": "1"}
    return ProcedureResult("pressure_sinkage", values, std, units,
                           {"plate_sizes_m": r.b_m, "equations": "4-1"}, (r.identifiable,),
                           {"bekker": r.as_dict()})


def shear_box(runs, *, area_m2: float | None = None) -> ProcedureResult:
    """Mohr-Coulomb ``c``, ``phi`` from the peak shear stress of each run, and the Janosi
    modulus ``K`` of each run's curve (Eq. 4-3, 4-4).

    Parameters
    ----------
    runs : sequence of (sigma_Pa, j_m, tau)
        Normal stress (Pa), shear displacement (m) and shear stress (Pa) of each run, or shear
        force (N) when ``area_m2`` is given (the study: 0.15024 m^2).
    area_m2 : float (m^2), optional
        Shear plane area; the third array is then a force.
    """
    sig, tmax, Ks, Ks_std, fixed = [], [], [], [], []
    A = None if area_m2 is None else _positive(area_m2, "area_m2")
    for i, item in enumerate(runs):
        try:
            s, j, tau = item
        except (TypeError, ValueError):
            raise IdentificationError(f"run {i}: expected (sigma_Pa, j_m, tau)") from None
        tau = np.asarray(tau, dtype=float) / (A if A else 1.0)
        try:
            jr = janosi_fit(j, tau)
        except SingularFitError:
            # the run peaks at the end of its travel: K with tau_max fixed at that peak (the
            # study's Eq. 4-4 form, tau_max = c + sigma tan(phi))
            jr = janosi_fit(j, tau, tau_max_Pa=float(np.max(tau)))
            fixed.append(float(s))
        sig.append(float(s))
        tmax.append(float(np.max(tau)))
        Ks.append(jr.K)
        Ks_std.append(jr.K_std)
    mc = mohr_coulomb_fit(sig, tmax)
    Ks, Ks_std = np.asarray(Ks), np.asarray(Ks_std)
    w = 1.0 / np.maximum(Ks_std, 1e-9 * np.abs(Ks) + 1e-300) ** 2
    K = float((w * Ks).sum() / w.sum())
    K_std = float(math.sqrt(1.0 / w.sum()))
    return ProcedureResult(
        "shear_box", {"c": mc.c, "phi": mc.phi, "K": K}, {"c": mc.c_std, "phi": mc.phi_std, "K": K_std},
        {"c": "Pa", "phi": "rad", "K": "m"},
        {"area_m2": A, "peak": "largest shear stress of each run", "equations": "4-3, 4-4"},
        ("K is the inverse-variance mean over runs; per-run values in details",)
        + ((f"runs at sigma {', '.join(f'{v:g}' for v in fixed)} Pa still rise at the end of "
            "the travel: their K is fitted with tau_max fixed at the run's peak",)
           if fixed else ()),
        {"sigma_Pa": sig, "tau_max_Pa": tmax, "K_per_run_m": Ks.tolist(),
         "K_per_run_m_std": Ks_std.tolist(), "K_tau_max_fixed_at_sigma_Pa": fixed,
         "mohr_coulomb": mc.as_dict()},
    )


# --------------------------------------------------------------------------- records

#: Record kind (sidecar ``kind``) -> (procedure, columns it reads with their SI units, rig keys).
RECORD_KINDS = {
    "vertical_stiffness": ("vertical_stiffness_ramp", {"deflection": "m", "force": "N"}, ()),
    "drum_cleat": ("drum_cleat_first_mode", {"force": "N"},
                   ("drum_speed_rad_per_s", "[drum_radius_m]", "[wheel_radius_m]")),
    "rotational_step_release": ("rotational_step_release", {"moment": "N_m", "theta": "rad"},
                                ("inertia_kg_m2",)),
    "translational_step_release": ("translational_step_release", {"force": "N", "y": "m"},
                                   ("mass_kg",)),
    "camber_step_release": ("camber_step_release", {"moment": "N_m", "gamma": "rad"},
                            ("inertia_kg_m2",)),
    "lateral_step_release": ("lateral_stiffness_rigid", {"force": "N", "y": "m"}, ("mass_kg",)),
    "lateral_step_release_soil": ("lateral_stiffness_soil", {"force": "N", "y": "m"},
                                  ("mass_kg", "k_l_N_per_m")),
    "soil_vertical_stiffness": ("soil_vertical_stiffness", {"sinkage": "m", "force": "N"}, ()),
    "slip_sweep": ("longitudinal_slip_sweep", {"v": "m_per_s", "omega": "rad_per_s", "fx": "N"},
                   ("radius_m", "[contact_half_length_m]", "[tread_speed_m_per_s]")),
    "cornering_sweep": ("cornering_sweep", {"alpha": "rad", "fy": "N", "[mz]": "N_m"}, ()),
    "rolling_resistance": ("rolling_resistance", {"fx": "N", "fz": "N"}, ()),
    "rolling_resistance_multipass": ("rolling_resistance_multipass",
                                     {"fx": "N", "fz": "N", "pass": "1"}, ()),
    "pressure_sinkage": ("pressure_sinkage", {"z": "m", "p": "Pa", "[b]": "m"},
                         ("[plate_size_m]",)),
    "shear_box": ("shear_box", {"sigma": "Pa", "j": "m", "tau": "Pa"}, ()),
}


#: settings a procedure passes on to a helper through ``**kw`` (accepted by :func:`from_record`)
_FORWARDED = {
    "vertical_stiffness_ramp": ("min_fraction", "n_grid", "t_crit", "rel_tol"),
    **{n: ("hold_fraction", "release_fraction") for n in (
        "rotational_step_release", "translational_step_release", "camber_step_release",
        "lateral_stiffness_rigid", "lateral_stiffness_soil")},
}


def _split_passes(t, fx, fz, pass_no, where):
    """Rows of a multi-pass record grouped by their ``pass`` number (1, 2, ...), in order.

    Each pass must be one contiguous block of rows, numbered 1, 2, ... without gaps."""
    p = np.asarray(pass_no, dtype=float)
    if not np.all(p == np.round(p)) or p.min() < 1:
        raise IdentificationError(f"{where}: column 'pass' must hold whole pass numbers 1, 2, "
                                  f"... (got {p[~(p == np.round(p))][:1].tolist() or p.min()})")
    p = p.astype(int)
    if np.any(np.diff(p) < 0):
        i = int(np.argmax(np.diff(p) < 0)) + 1
        raise IdentificationError(f"{where}: passes must come in order, one block of rows each; "
                                  f"row {i + 1} goes back from pass {p[i - 1]} to {p[i]}")
    numbers = np.unique(p)
    if not np.array_equal(numbers, np.arange(1, numbers.size + 1)):
        raise IdentificationError(f"{where}: pass numbers must run 1..N without gaps, got "
                                  f"{numbers.tolist()}")
    return [(t[p == k], fx[p == k], fz[p == k]) for k in numbers]


def from_record(record, kind: str | None = None, *, mass_kg: float | None = None,
                inertia_kg_m2: float | None = None, k_l_N_per_m: float | None = None,
                drum_speed_rad_per_s: float | None = None, where: str = "record",
                **options) -> ProcedureResult:
    """Run the procedure of a :class:`rigidring.records.Record`.

    The procedure, the columns read (base names, SI units) and the rig settings used are
    listed in :data:`RECORD_KINDS` (``[name]`` marks an optional one). Mass, inertia, ``k_l``
    and drum speed given as arguments take precedence over the sidecar's rig entries
    (``mass_kg``, ``inertia_kg_m2``, ``k_l_N_per_m``, ``drum_speed_rad_per_s``).

    Parameters
    ----------
    record : rigidring.records.Record
    kind : str, optional
        Record kind to run; default ``record.kind``.
    mass_kg, inertia_kg_m2 : float, optional
        Oscillating mass (kg) or inertia (kg m^2) for the step-release kinds.
    k_l_N_per_m : float (N/m), optional
        Rigid-ground lateral stiffness for ``lateral_step_release_soil``.
    drum_speed_rad_per_s : float (rad/s), optional
        Drum speed for ``drum_cleat``.
    where : str
        Name of the record in error messages (its path).
    **options
        Keyword settings of the kind's procedure, passed on (e.g. ``load_window_fraction=(0.2,
        1.0)`` for ``vertical_stiffness``, ``hold_fraction`` for a step release,
        ``f_min_hz``, ``method`` for ``drum_cleat``); one it does not take is refused.

    Raises
    ------
    IdentificationError
        Unknown kind, a missing column or rig entry, a column in the wrong unit, a mass given
        for a rotation (or an inertia for a translation), an option the procedure does not
        take, and the procedure's own errors.
    """
    kind = record.kind if kind is None else kind
    if kind not in RECORD_KINDS:
        raise IdentificationError(f"{where}: no procedure for record kind {kind!r} (known: "
                                  f"{', '.join(sorted(RECORD_KINDS))})")
    name, cols, _ = RECORD_KINDS[kind]
    data = {}
    for c, si in cols.items():
        optional = c.startswith("[")
        c = c.strip("[]")
        if c not in record.columns:
            if optional:
                continue
            raise IdentificationError(
                f"{where}: a {kind} record needs column {c!r} in {si!r} (e.g. '{c}_{si}'); "
                f"it has {', '.join(record.column_names())}")
        if record.units.get(c) != si:
            raise IdentificationError(f"{where}: column {c!r} must be in a unit of {si!r}, got "
                                      f"{record.units.get(c) or 'no unit'!r}")
        data[c] = record.columns[c]
    rig = record.rig

    def rig_value(key, given, what):
        if given is not None:
            return float(given)
        if key in rig:
            return float(rig[key])
        raise IdentificationError(f"{where}: {kind} needs {what}: pass it, or put {key!r} in "
                                  "the sidecar's rig")

    def mass():
        if inertia_kg_m2 is not None:
            raise IdentificationError(f"{where}: {kind} is a translation: give a mass (kg), not "
                                      "an inertia")
        return rig_value("mass_kg", mass_kg, "the oscillating mass (kg)")

    def inertia():
        if mass_kg is not None:
            raise IdentificationError(f"{where}: {kind} is a rotation: give an inertia "
                                      "(kg m^2), not a mass")
        return rig_value("inertia_kg_m2", inertia_kg_m2, "the oscillating inertia (kg m^2)")

    t = record.t
    proc = globals()[name]
    params = inspect.signature(proc).parameters
    takes_kw = any(p.kind is p.VAR_KEYWORD for p in params.values())
    fixed = {"t_s", "drum_speed_rad_per_s", "drum_radius_m", "wheel_radius_m", "mass_kg",
             "inertia_kg_m2", "k_l_N_per_m", "radius_m", "contact_half_length_m",
             "tread_speed_m_per_s"}
    allowed = {k for k, p in params.items() if p.kind is p.KEYWORD_ONLY} - fixed
    if takes_kw:  # the settings the procedure passes on
        allowed |= set(_FORWARDED.get(name, ()))
    for opt in options:
        if opt not in allowed:
            raise IdentificationError(
                f"{where}: option {opt!r} is not a setting of {name} (record kind {kind!r}); "
                f"its settings: {', '.join(sorted(allowed)) or 'none'}")
    if kind == "vertical_stiffness" and options.get("at_load_N") == "condition":
        if "load_N" not in record.condition:
            raise IdentificationError(f"{where}: at_load_N='condition' needs 'load_N' in the "
                                      "sidecar's condition")
        options = {**options, "at_load_N": float(record.condition["load_N"])}
    func = functools.partial(proc, **options) if options else proc
    if kind == "vertical_stiffness":
        return func(data["deflection"], data["force"])
    if kind == "drum_cleat":
        return func(t, data["force"], drum_speed_rad_per_s=rig_value(
            "drum_speed_rad_per_s", drum_speed_rad_per_s, "the drum speed (rad/s)"),
            drum_radius_m=rig.get("drum_radius_m"), wheel_radius_m=rig.get("wheel_radius_m"))
    if kind == "rotational_step_release":
        return func(t, data["moment"], data["theta"], inertia_kg_m2=inertia())
    if kind == "camber_step_release":
        return func(t, data["moment"], data["gamma"], inertia_kg_m2=inertia())
    if kind in ("translational_step_release", "lateral_step_release"):
        return func(t, data["force"], data["y"], mass_kg=mass())
    if kind == "lateral_step_release_soil":
        return func(t, data["force"], data["y"], mass_kg=mass(), k_l_N_per_m=rig_value(
            "k_l_N_per_m", k_l_N_per_m, "the rigid-ground lateral stiffness k_l (N/m)"))
    if kind == "soil_vertical_stiffness":
        return func(data["sinkage"], data["force"])
    if kind == "slip_sweep":
        return func(data["v"], data["omega"], data["fx"],
                    radius_m=rig_value("radius_m", None, "the rolling radius (m)"),
                    contact_half_length_m=rig.get("contact_half_length_m"),
                    tread_speed_m_per_s=rig.get("tread_speed_m_per_s"))
    if kind == "cornering_sweep":
        return func(data["alpha"], data["fy"], data.get("mz"))
    if kind == "rolling_resistance":
        return func(t, data["fx"], data["fz"])
    if kind == "rolling_resistance_multipass":
        return func(_split_passes(t, data["fx"], data["fz"], data["pass"], where))
    if kind == "pressure_sinkage":
        z, p = data["z"], data["p"]
        if "b" in data:
            b = data["b"]
            plates = [(bb, z[b == bb], p[b == bb]) for bb in sorted(set(b.tolist()))]
        else:
            plates = [(rig_value("plate_size_m", None, "the plate size (m)"), z, p)]
        return func(plates)
    # shear_box: rows grouped by normal stress
    s, j, tau = data["sigma"], data["j"], data["tau"]
    return func([(ss, j[s == ss], tau[s == ss]) for ss in sorted(set(s.tolist()))])

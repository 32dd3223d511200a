"""Free-decay estimators: logarithmic decrement, damped-sinusoid least squares, two-peak method.

A free decay of a linear single-degree-of-freedom system (mass ``m``, stiffness ``k``, viscous
damping ``c``) released from rest about an equilibrium ``o`` is

.. math:: y(t) = o + A e^{-\\sigma t} \\cos(\\omega_d t + \\phi),\\qquad
          \\sigma = \\zeta\\omega_n,\\quad \\omega_d = \\omega_n\\sqrt{1-\\zeta^2}.

Every estimator here reduces a record to the pair ``(sigma, omega_d)`` (1/s, rad/s) and its 2 x 2
covariance; :class:`FreeDecayResult` derives from that pair the logarithmic decrement
``delta = sigma tau_d = 2 pi sigma / omega_d``, the damping ratio
``zeta = delta / sqrt(4 pi^2 + delta^2) = sigma / omega_n``, the frequencies, and, for a stated
mass or inertia, the critical damping ``c_c = 2 m omega_n`` and the damping ``c = zeta c_c = 2 m
sigma``, each with a first-order (delta-method) standard error.

Three estimators:

* :func:`log_decrement` uses *all* usable extrema (peaks and troughs, found by tracking half
  periods, located to a sub-sample by a least-squares parabola), removes offset and linear
  drift from the extrema themselves, and regresses log-amplitude on time (weighted) and extremum
  time on half-cycle index;
* :func:`damped_sine_fit` fits the whole record by nonlinear least squares (offset, optional
  drift, and the initial state as nuisance parameters), with covariance ``s^2 (J^T J)^-1``;
* :func:`two_peak` is the hand method of the reference study (Sharifi 2020, Eq. 6-9 to 6-15):
  two sample peaks and their time difference. It is kept only for comparison: its period is
  quantised to the sampling interval, so at a 100 Hz output rate it is wrong by several percent.

References
----------
Inman, D.J. (2014). Engineering Vibration, 4th ed., Sec. 1.6 (logarithmic decrement).
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction,
Eq. 6-9 to 6-15, 6-21 to 6-27, 6-29 to 6-35, 6-37 to 6-43.
Bates, D.M., Watts, D.G. (1988). Nonlinear regression analysis and its applications, Ch. 2
(linearised covariance of least-squares estimates).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "IdentificationError",
    "check_series",
    "samples_per_period",
    "Extrema",
    "find_extrema",
    "FreeDecayResult",
    "TwoPeakResult",
    "log_decrement",
    "damped_sine_fit",
    "two_peak",
    "free_decay",
    "FreeDecaySummary",
    "estimate_noise_std",
    "rough_frequency",
    "MIN_SAMPLES_PER_PERIOD",
]

#: Fewest samples per damped period accepted; below this, peaks and period cannot be located
#: reliably and an aliased record cannot be told from a true one.
MIN_SAMPLES_PER_PERIOD = 8.0


class IdentificationError(ValueError):
    """A record cannot give the requested parameter; the message says why and what is needed."""


# --------------------------------------------------------------------------- input checks


def check_series(t, y, *, name: str = "y", min_samples: int = 16):
    """Validate a time series and return it as two float arrays.

    Parameters
    ----------
    t : array_like (s)
        Sample times, strictly increasing.
    y : array_like (any unit)
        Samples, same length as ``t``.
    name : str
        Name of ``y`` used in error messages.
    min_samples : int
        Fewest samples accepted.

    Raises
    ------
    IdentificationError
        Not 1-D, lengths differ, too short, NaN/inf, or time not strictly increasing.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or y.ndim != 1:
        raise IdentificationError(f"t and {name} must be 1-D arrays (got shapes {t.shape}, {y.shape})")
    if t.size != y.size:
        raise IdentificationError(f"t has {t.size} samples but {name} has {y.size}")
    if t.size < min_samples:
        raise IdentificationError(
            f"record too short: {t.size} samples, at least {min_samples} needed"
        )
    for arr, nm in ((t, "t"), (y, name)):
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.argmax(bad))
            raise IdentificationError(
                f"{nm} has a non-finite value (NaN or inf) at sample {i}: {arr[i]!r}"
            )
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0))
        raise IdentificationError(
            f"time is not strictly increasing at sample {i + 1}: t[{i}]={t[i]!r}, "
            f"t[{i + 1}]={t[i + 1]!r}"
        )
    return t, y


def rough_frequency(t, y) -> float:
    """Frequency (Hz) of the largest peak of the zero-padded, linearly detrended spectrum.

    Used only to seed the estimators; the sampling must be close to uniform.
    """
    n = t.size
    dt = (t[-1] - t[0]) / (n - 1)
    yd = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    nfft = 1 << int(math.ceil(math.log2(8 * n)))
    spec = np.abs(np.fft.rfft(yd, nfft))
    freq = np.fft.rfftfreq(nfft, dt)
    spec[0] = 0.0
    i = int(np.argmax(spec))
    if 0 < i < spec.size - 1 and spec[i - 1] > 0 and spec[i + 1] > 0:
        a, b, c = np.log(spec[i - 1]), np.log(spec[i]), np.log(spec[i + 1])
        den = a - 2 * b + c
        p = 0.5 * (a - c) / den if den < 0 else 0.0
        return float(freq[i] + p * (freq[1] - freq[0]))
    return float(freq[i])


def samples_per_period(t, f_hz: float) -> float:
    """Samples per period of a frequency ``f_hz`` (Hz) at the record's mean sampling rate."""
    fs = (t.size - 1) / (t[-1] - t[0])
    return fs / f_hz if f_hz > 0 else math.inf


def estimate_noise_std(y) -> float:
    """Robust white-noise standard deviation from the second difference of ``y``.

    For white noise of variance s^2 the second difference has variance 6 s^2; the median absolute
    deviation keeps the smooth signal from dominating. The smooth signal still adds a little, so
    the estimate errs high (a conservative noise floor).
    """
    d2 = np.diff(y, 2)
    mad = np.median(np.abs(d2 - np.median(d2)))
    return float(1.4826 * mad / math.sqrt(6.0))


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class FreeDecayResult:
    """Identified free decay: ``(sigma, omega_d)`` with covariance, and everything derived.

    Attributes
    ----------
    method : str
        ``"log_decrement"``, ``"damped_sine_fit"`` or ``"kalman_ukf"``.
    sigma : float (1/s)
        Decay rate ``zeta * omega_n``.
    omega_d : float (rad/s)
        Damped angular frequency.
    cov : tuple of tuple of float
        Covariance of ``(sigma, omega_d)`` (1/s^2, rad/s^2).
    offset : float (unit of y)
        Equilibrium value at the first sample time used.
    drift : float (unit of y per s)
        Linear drift of the equilibrium (0 if not estimated).
    n_used : int
        Extrema (log decrement) or samples (fits) used.
    t_range : tuple of float (s)
        First and last time used.
    samples_per_period : float
        Sampling rate times the damped period.
    """

    method: str
    sigma: float
    omega_d: float
    cov: tuple = ((0.0, 0.0), (0.0, 0.0))
    offset: float = 0.0
    drift: float = 0.0
    n_used: int = 0
    t_range: tuple = (0.0, 0.0)
    samples_per_period: float = math.nan
    extra: dict = field(default_factory=dict, compare=False)

    # --- derived quantities and their first-order standard errors
    def _std(self, grad) -> float:
        c = np.asarray(self.cov, dtype=float)
        g = np.asarray(grad, dtype=float)
        return float(math.sqrt(max(g @ c @ g, 0.0)))

    @property
    def omega_n(self) -> float:
        """Undamped angular natural frequency ``sqrt(sigma^2 + omega_d^2)`` (rad/s)."""
        return math.hypot(self.sigma, self.omega_d)

    @property
    def omega_n_std(self) -> float:
        wn = self.omega_n
        return self._std((self.sigma / wn, self.omega_d / wn))

    @property
    def omega_d_std(self) -> float:
        return self._std((0.0, 1.0))

    @property
    def sigma_std(self) -> float:
        return self._std((1.0, 0.0))

    @property
    def f_d(self) -> float:
        """Damped natural frequency (Hz)."""
        return self.omega_d / (2 * math.pi)

    @property
    def f_d_std(self) -> float:
        return self.omega_d_std / (2 * math.pi)

    @property
    def f_n(self) -> float:
        """Undamped natural frequency (Hz)."""
        return self.omega_n / (2 * math.pi)

    @property
    def f_n_std(self) -> float:
        return self.omega_n_std / (2 * math.pi)

    @property
    def tau_d(self) -> float:
        """Damped period (s)."""
        return 2 * math.pi / self.omega_d

    @property
    def tau_d_std(self) -> float:
        return self._std((0.0, -2 * math.pi / self.omega_d**2))

    @property
    def zeta(self) -> float:
        """Damping ratio ``sigma / omega_n`` (equal to Eq. 6-10 applied to ``delta``)."""
        return self.sigma / self.omega_n

    @property
    def zeta_std(self) -> float:
        wn3 = self.omega_n**3
        return self._std((self.omega_d**2 / wn3, -self.sigma * self.omega_d / wn3))

    @property
    def delta(self) -> float:
        """Logarithmic decrement per full cycle ``2 pi sigma / omega_d``."""
        return 2 * math.pi * self.sigma / self.omega_d

    @property
    def delta_std(self) -> float:
        wd = self.omega_d
        return self._std((2 * math.pi / wd, -2 * math.pi * self.sigma / wd**2))

    def critical_damping(self, mass: float) -> tuple[float, float]:
        """Critical damping ``c_c = 2 m omega_n`` and its standard error.

        Parameters
        ----------
        mass : float (kg, or kg m^2 for a rotation)
            The mass or inertia that oscillates; always stated by the caller.
        """
        m = _positive(mass, "mass")
        return 2 * m * self.omega_n, 2 * m * self.omega_n_std

    def damping(self, mass: float) -> tuple[float, float]:
        """Viscous damping ``c = zeta c_c = 2 m sigma`` (N s/m or N m s/rad) and its standard error."""
        m = _positive(mass, "mass")
        return 2 * m * self.sigma, 2 * m * self.sigma_std

    def stiffness_from_frequency(self, mass: float) -> tuple[float, float]:
        """Stiffness implied by the frequency, ``k = m omega_n^2``, and its standard error."""
        m = _positive(mass, "mass")
        wn = self.omega_n
        return m * wn**2, 2 * m * wn * self.omega_n_std

    def as_dict(self, mass: float | None = None) -> dict:
        """JSON-ready summary; keys name their units (``f_d_hz``, ``sigma_per_s``...)."""
        out = {
            "method": self.method,
            "f_d_hz": self.f_d,
            "f_d_hz_std": self.f_d_std,
            "f_n_hz": self.f_n,
            "f_n_hz_std": self.f_n_std,
            "omega_n_rad_per_s": self.omega_n,
            "omega_n_rad_per_s_std": self.omega_n_std,
            "omega_d_rad_per_s": self.omega_d,
            "omega_d_rad_per_s_std": self.omega_d_std,
            "tau_d_s": self.tau_d,
            "tau_d_s_std": self.tau_d_std,
            "zeta": self.zeta,
            "zeta_std": self.zeta_std,
            "delta": self.delta,
            "delta_std": self.delta_std,
            "sigma_per_s": self.sigma,
            "sigma_per_s_std": self.sigma_std,
            "offset": self.offset,
            "drift_per_s": self.drift,
            "n_used": self.n_used,
            "t_range_s": list(self.t_range),
            "samples_per_period": self.samples_per_period,
        }
        if mass is not None:
            cc, cc_s = self.critical_damping(mass)
            c, c_s = self.damping(mass)
            out.update({"mass": float(mass), "c_c": cc, "c_c_std": cc_s, "c": c, "c_std": c_s})
        return out


@dataclass(frozen=True)
class TwoPeakResult:
    """The reference study's hand method (Eq. 6-9 to 6-15): two peaks, one period.

    Attributes are as printed in the study: ``y1, y2`` the first two positive peaks (sample
    values above ``baseline``), ``t1, t2`` their times (s), ``delta = ln(y1/y2)``,
    ``zeta = delta / sqrt(4 pi^2 + delta^2)``, ``tau_d = t2 - t1``,
    ``omega_d = 2 pi / tau_d``, ``omega_n = omega_d / sqrt(1 - zeta^2)``. No uncertainty: the
    method has none to give (its period error is up to one sampling interval).
    """

    y1: float
    y2: float
    t1: float
    t2: float
    baseline: float

    @property
    def delta(self) -> float:
        return math.log(self.y1 / self.y2)

    @property
    def zeta(self) -> float:
        d = self.delta
        return d / math.sqrt(4 * math.pi**2 + d * d)

    @property
    def tau_d(self) -> float:
        return self.t2 - self.t1

    @property
    def omega_d(self) -> float:
        return 2 * math.pi / self.tau_d

    @property
    def omega_n(self) -> float:
        return 2 * math.pi / (self.tau_d * math.sqrt(1 - self.zeta**2))

    @property
    def f_d(self) -> float:
        return self.omega_d / (2 * math.pi)

    @property
    def f_n(self) -> float:
        return self.omega_n / (2 * math.pi)

    def critical_damping(self, mass: float) -> float:
        """``C_c = 2 m omega_n`` (Eq. 6-14/6-26)."""
        return 2 * _positive(mass, "mass") * self.omega_n

    def damping(self, mass: float) -> float:
        """``c = zeta C_c`` (Eq. 6-15/6-27)."""
        return self.zeta * self.critical_damping(mass)

    def as_dict(self, mass: float | None = None) -> dict:
        out = {
            "method": "two_peak",
            "y1": self.y1, "y2": self.y2, "t1_s": self.t1, "t2_s": self.t2,
            "baseline": self.baseline,
            "delta": self.delta, "zeta": self.zeta, "tau_d_s": self.tau_d,
            "f_d_hz": self.f_d, "f_n_hz": self.f_n,
            "omega_d_rad_per_s": self.omega_d, "omega_n_rad_per_s": self.omega_n,
        }
        if mass is not None:
            out.update({"mass": float(mass), "c_c": self.critical_damping(mass),
                        "c": self.damping(mass)})
        return out


def _positive(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise IdentificationError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise IdentificationError(f"{name} must be finite and > 0, got {value!r}")
    return v


# --------------------------------------------------------------------------- extrema


@dataclass(frozen=True)
class Extrema:
    """Alternating extrema of an oscillation, located to a sub-sample.

    ``t`` (s), ``y`` (unit of the signal), ``sign`` (+1 peak, -1 trough), ``index`` (nearest
    sample), ``ok`` (a parabola with the right curvature was fitted inside its window).
    ``y_gain`` (1) and ``t_gain`` (s^2 per unit of y^2) are the variances of the fitted vertex
    value and time per unit variance of white sample noise: for noise std ``s`` the vertex has
    ``var y* = s^2 y_gain`` and ``var t* = s^2 t_gain`` (first order, least-squares parabola).
    """

    t: np.ndarray
    y: np.ndarray
    sign: np.ndarray
    index: np.ndarray
    ok: np.ndarray
    y_gain: np.ndarray | None = None
    t_gain: np.ndarray | None = None


def _parabola_vertex(t, y, i, m):
    """Least-squares parabola through samples ``i-m .. i+m``.

    Returns ``(t*, y*, ok, gy, gt)``: the vertex, whether the curvature is usable and the
    vertex lies inside the window, and the variances of ``y*`` and ``t*`` per unit variance of
    white sample noise. With ``y = a u^2 + b u + c`` (``u = t - t_i``), ``Cov(a, b, c) =
    s^2 (X^T X)^-1``, ``y* = c - b^2 / 4a`` and ``t* = -b / 2a``; the gradients of the vertex
    with respect to ``(a, b, c)`` carry that covariance to the vertex (delta method).
    """
    lo, hi = i - m, i + m + 1
    if lo < 0 or hi > t.size:
        return t[i], y[i], False, math.inf, math.inf
    tt = t[lo:hi] - t[i]
    X = np.column_stack([tt * tt, tt, np.ones_like(tt)])
    (a, b, c), *_ = np.linalg.lstsq(X, y[lo:hi], rcond=None)
    if a == 0:
        return t[i], y[i], False, math.inf, math.inf
    tv = -b / (2 * a)
    half = max(abs(tt[0]), abs(tt[-1]))
    if abs(tv) > half:
        return t[i], y[i], False, math.inf, math.inf
    C = np.linalg.inv(X.T @ X)
    g_y = np.array([b * b / (4 * a * a), -b / (2 * a), 1.0])
    g_t = np.array([b / (2 * a * a), -1.0 / (2 * a), 0.0])
    return t[i] + tv, c - b * b / (4 * a), True, float(g_y @ C @ g_y), float(g_t @ C @ g_t)


def find_extrema(t, y, f_hz: float | None = None) -> Extrema:
    """Track the alternating extrema of an oscillation through the record.

    Each next extremum is searched within a quarter period either side of half a period after
    the previous one, so noise cannot create spurious extrema; the period estimate follows the
    measured spacing. Each extremum is then refined by a least-squares parabola over about
    +/- 1/8 period (a constant relative amplitude bias, which cancels in the decrement).

    Parameters
    ----------
    t, y : ndarray
        Validated series (see :func:`check_series`).
    f_hz : float, optional
        Oscillation frequency guess (Hz); default: the spectral peak.
    """
    if f_hz is None:
        f_hz = rough_frequency(t, y)
    dt = (t[-1] - t[0]) / (t.size - 1)
    half = 0.5 / f_hz / dt  # half period in samples
    if not math.isfinite(half) or half < 1.5:
        raise IdentificationError("no resolvable oscillation in the record")
    yd = y - np.median(y)
    first = yd[: max(int(2.5 * half), 3)]
    i0 = int(np.argmax(np.abs(first)))
    idx = [i0]
    sgn = [1 if yd[i0] >= 0 else -1]
    m = max(1, int(round(half / 4)))
    while True:
        centre = idx[-1] + half
        lo = int(math.floor(centre - half / 2))
        hi = int(math.ceil(centre + half / 2)) + 1
        if hi > y.size:
            break
        s = -sgn[-1]
        j = lo + int(np.argmax(s * yd[lo:hi]))
        idx.append(j)
        sgn.append(s)
        if len(idx) >= 4:
            # follow the measured spacing (robust to a coarse first guess)
            half = 0.5 * half + 0.5 * (idx[-1] - idx[-3]) / 2.0
            m = max(1, int(round(half / 4)))
    tv = np.empty(len(idx))
    yv = np.empty(len(idx))
    gy = np.empty(len(idx))
    gt = np.empty(len(idx))
    ok = np.empty(len(idx), dtype=bool)
    for k, i in enumerate(idx):
        tv[k], yv[k], good, gy[k], gt[k] = _parabola_vertex(t, y, i, m)
        ok[k] = good and (sgn[k] * (yv[k] - np.median(y)) > 0)
    return Extrema(tv, yv, np.asarray(sgn), np.asarray(idx), ok, gy, gt)


# --------------------------------------------------------------------------- weighted line


def _wls_line(x, y, w):
    """Weighted least-squares line; returns (intercept, slope, cov 2x2, residual scale)."""
    X = np.column_stack([np.ones_like(x), x])
    W = w / w.sum()
    XtW = X.T * W
    A = XtW @ X
    beta = np.linalg.solve(A, XtW @ y)
    r = y - X @ beta
    n = x.size
    s2 = (W * r * r).sum() * n / max(n - 2, 1)
    # cov of beta for weights known up to a common scale: s2/n * A^-1 with normalised weights
    cov = np.linalg.inv(A) * s2 / n
    return beta[0], beta[1], cov, math.sqrt(s2)


# --------------------------------------------------------------------------- estimators


def _check_oscillation(t, y, f_hz: float):
    spp = samples_per_period(t, f_hz)
    if spp < MIN_SAMPLES_PER_PERIOD:
        raise IdentificationError(
            f"aliasing risk: the oscillation at {f_hz:.4g} Hz has only {spp:.2f} samples per "
            f"period (at least {MIN_SAMPLES_PER_PERIOD:g} needed); record at a higher output "
            f"rate, at least {MIN_SAMPLES_PER_PERIOD * f_hz:.4g} Hz"
        )
    return spp


def _envelope_fit(tt, e, sgn, var, o0, d0, a0, s0, fit_drift):
    """Weighted least squares of extrema values on ``o + d t + sgn A exp(-sigma t)``.

    ``var`` are the variances of the extrema values (unit of e squared). The covariance is
    ``(J^T W J)^-1`` (``W = 1/var``), scaled by the reduced chi-square when that exceeds 1
    (model error or noise underestimated). Returns (o, d, A, sigma, cov 2x2 of (ln A, sigma),
    reduced chi-square)."""
    from scipy.optimize import least_squares

    w = 1.0 / np.sqrt(var)

    def unpack(p):
        return (p[0], p[1], p[2], p[3]) if fit_drift else (p[0], 0.0, p[1], p[2])

    def fun(p):
        o, d, a, s = unpack(p)
        return (o + d * tt + sgn * a * np.exp(-s * tt) - e) * w

    def jac(p):
        o, d, a, s = unpack(p)
        ex = np.exp(-s * tt)
        cols = [np.ones_like(tt)] + ([tt] if fit_drift else []) + [sgn * ex, -tt * sgn * a * ex]
        return np.column_stack(cols) * w[:, None]

    p0 = np.array([o0, d0, a0, s0] if fit_drift else [o0, a0, s0])
    sol = least_squares(fun, p0, jac=jac, method="lm", x_scale="jac")
    o, d, a, s = unpack(sol.x)
    r = fun(sol.x)
    J = jac(sol.x)
    dof = max(tt.size - sol.x.size, 1)
    chi2 = float(r @ r) / dof
    try:
        cov = np.linalg.inv(J.T @ J) * max(1.0, chi2)
    except np.linalg.LinAlgError:
        raise IdentificationError("envelope fit is singular: too few extrema") from None
    if not (a > 0 and np.isfinite(cov[-1, -1])):
        raise IdentificationError("envelope fit failed: no decaying oscillation")
    # (A, sigma) -> (ln A, sigma)
    G = np.diag([1.0 / a, 1.0])
    return float(o), float(d), float(a), float(s), G @ cov[-2:, -2:] @ G, chi2


def _wls_line_known(x, y, var):
    """Line ``y = b0 + b1 x`` by least squares with known variances ``var`` of ``y``.

    Returns (b0, b1, cov 2x2, reduced chi-square); the covariance ``(X^T W X)^-1`` is scaled
    by the reduced chi-square when that exceeds 1."""
    X = np.column_stack([np.ones_like(x), x])
    w = 1.0 / var
    A = (X.T * w) @ X
    beta = np.linalg.solve(A, (X.T * w) @ y)
    r = y - X @ beta
    dof = max(x.size - 2, 1)
    chi2 = float((w * r * r).sum()) / dof
    return float(beta[0]), float(beta[1]), np.linalg.inv(A) * max(1.0, chi2), chi2


def _student_factor(dof: int) -> float:
    """``t_{0.975}(dof) / z_{0.975}``: the widening of a 95 % band with an estimated scale."""
    from scipy.stats import norm, t as student

    return float(student.ppf(0.975, max(int(dof), 1)) / norm.ppf(0.975))


def _contiguous(usable, good):
    """Keep the first run of usable extrema (bad-curvature ones inside it are skipped)."""
    usable = usable.copy()
    if usable.any():
        stop = int(np.argmax(usable))
        while stop < usable.size and (usable[stop] or not good[stop]):
            stop += 1
        usable[stop:] = False
    return usable


def _regrid_extrema(t, y, ext: Extrema) -> Extrema:
    """Refit every extremum in a window centred on its *predicted* time.

    A window centred on the noisy arg-max contains the noise spike that made it the arg-max,
    which pulls the vertex towards it (in seeded trials the timing scatter was 1.6-1.8 times
    the parabola's own). Here window ``k`` sits at the sample nearest ``t_0 + k tau_d / 2``
    from a line through the *other* tracked extrema (leave-one-out, weighted by amplitude), so
    its position does not depend on the noise inside it and the vertex variances of
    :func:`_parabola_vertex` hold.
    """
    good = ext.ok
    k = np.arange(ext.t.size, dtype=float)
    if good.sum() < 3:
        return ext
    med = np.median(y)
    # timing error scales as 1 / amplitude: weight the residuals by the amplitude, so the
    # noise-level tail of the tracked extrema does not set the grid
    wgt = np.where(good, np.abs(ext.y - med), 0.0)
    slope, icpt = np.polyfit(k, ext.t, 1, w=wgt)
    dt = (t[-1] - t[0]) / (t.size - 1)
    half = slope / dt
    m = max(1, int(round(half / 4)))
    n = ext.t.size
    tv, yv, gy, gt = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    ok = np.empty(n, dtype=bool)
    idx = np.empty(n, dtype=int)
    for j in range(n):
        # leave-one-out: the line through the *other* extrema places window j, so that its
        # position does not depend on the noise inside it
        wj = wgt.copy()
        wj[j] = 0.0
        sl, ic = np.polyfit(k, ext.t, 1, w=wj) if (wj > 0).sum() >= 2 else (slope, icpt)
        i = int(round((ic + sl * j - t[0]) / dt))
        idx[j] = i
        if i - m < 0 or i + m + 1 > t.size:
            tv[j], yv[j], ok[j], gy[j], gt[j] = ext.t[j], ext.y[j], False, math.inf, math.inf
            continue
        tv[j], yv[j], g, gy[j], gt[j] = _parabola_vertex(t, y, i, m)
        ok[j] = g and bool(ext.sign[j] * (yv[j] - med) > 0)
    if ok.sum() < good.sum() - 2:
        return ext  # the grid does not fit the oscillation: keep the tracked extrema
    return Extrema(tv, yv, ext.sign, idx, ok, gy, gt)


def log_decrement(
    t,
    y,
    *,
    min_extrema: int = 5,
    snr_floor: float = 6.0,
    amplitude_floor: float = 1e-3,
    f_hz: float | None = None,
) -> FreeDecayResult:
    """Logarithmic decrement from all usable extrema, with offset and drift removal.

    Steps: (1) extrema tracked and located to a sub-sample (:func:`find_extrema`); (2) for each
    interior extremum with neighbours ``e_{k-1}, e_k, e_{k+1}`` the local equilibrium
    ``o_k = (e_{k-1} e_{k+1} - e_k^2) / (e_{k-1} + e_{k+1} - 2 e_k)`` (exact for a geometric
    decay about ``o``), and a weighted line ``o(t) = o_0 + d t`` through them (drift);
    (3) amplitudes ``a_k = |e_k - o(t_k)|`` above ``snr_floor`` times the noise and
    ``amplitude_floor`` times the largest; (4) weighted regression
    ``ln a_k = ln A - sigma t_k`` (weights ``a_k^2``, since ``var ln a = s^2 / a^2``), refined,
    with 6 or more extrema, by a least-squares envelope fit of the extrema values
    ``e_k = o + d t_k + s_k A e^{-sigma t_k}`` (``s_k = +-1``; equal noise on every
    extremum, and the offset's uncertainty is carried into that of ``sigma``); and
    ``t_k = t_0 + k tau_d / 2`` (extrema of a damped sinusoid are exactly half a damped period
    apart, timing errors scale as ``1 / a_k``). Standard errors come from the residual scatter
    of each regression.

    Parameters
    ----------
    t : array_like (s)
        Times of the free decay (from release on), strictly increasing, near-uniform.
    y : array_like (any unit)
        Response.
    min_extrema : int
        Fewest usable extrema (peaks plus troughs) required.
    snr_floor : float
        Extrema smaller than this multiple of the noise std of a fitted vertex are not used.
    amplitude_floor : float
        Extrema smaller than this fraction of the largest are not used.
    f_hz : float, optional
        Frequency guess (Hz); default: spectral peak.

    Returns
    -------
    FreeDecayResult

    Notes
    -----
    Error model: white sample noise of std ``s`` (robust second-difference estimate, which errs
    high) carried through each extremum's parabola to its value and time
    (:func:`_parabola_vertex`); windows placed on a leave-one-out grid
    (:func:`_regrid_extrema`); extrema selected on the fitted envelope rather than the noisy
    amplitudes (which biased sigma low); weighted fits with those known variances, scaled by the
    reduced chi-square when it exceeds 1, and widened by Student-t quantiles for few extrema.
    Seeded trials (``tests/identify/test_signals.py``; zeta = 0.05, 50 seeds): the 2-sigma band
    of ``zeta`` covered the truth in 0.96-1.00 of the records at 1 % and 5 % noise, 1 kHz and
    100 Hz, that of ``f_d`` in 0.92-1.00 (200 seeds at 5 % noise: zeta 0.98-0.99, f_d
    0.92-0.94; lightly damped zeta = 0.009 at 2 kHz: 0.91 and 0.92). The extremum timing still
    scatters more than its first-order prediction when the grid misplaces a window by several
    samples, so the f_d band is the tighter of the two. :func:`damped_sine_fit` remains the
    recommended estimate.

    Raises
    ------
    IdentificationError
        Too short, NaN, non-monotonic time, fewer than 8 samples per period (aliasing risk), no
        oscillation, too few usable extrema, or a signal that does not decay.

    References
    ----------
    Inman (2014), Eq. 1.73-1.75; Sharifi (2020), Eq. 6-9 to 6-13 (generalised to all peaks).
    """
    t, y = check_series(t, y)
    f0 = rough_frequency(t, y) if f_hz is None else float(f_hz)
    if not (f0 > 0):
        raise IdentificationError("no oscillation found (the spectrum peaks at 0 Hz)")
    _check_oscillation(t, y, f0)
    ext = find_extrema(t, y, f0)
    k_all = np.arange(ext.t.size)
    good = ext.ok.copy()
    if good.sum() < min_extrema:
        raise IdentificationError(
            f"no usable oscillation: {int(good.sum())} extrema found, at least {min_extrema} needed"
        )
    for _ in range(2):  # a second pass places the grid with the refined vertices (less
        # scatter in the grid, fewer misplaced windows: f_d coverage 0.86 -> 0.92)
        ext = _regrid_extrema(t, y, ext)
    good = ext.ok.copy()
    if good.sum() < min_extrema:
        raise IdentificationError(
            f"no usable oscillation: {int(good.sum())} extrema found, at least {min_extrema} needed"
        )
    # local equilibrium from consecutive triples of good extrema
    e, te = ext.y, ext.t
    trip = good[:-2] & good[1:-1] & good[2:]
    num = e[:-2] * e[2:] - e[1:-1] ** 2
    den = e[:-2] + e[2:] - 2 * e[1:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        o_loc = num / den
    tr = trip & np.isfinite(o_loc) & (np.abs(den) > 0)
    if tr.sum() >= 1:
        w = den[tr] ** 2
        to = te[1:-1][tr]
        if tr.sum() >= 4:
            o0, drift, _, _ = _wls_line(to - t[0], o_loc[tr], w)
        else:
            o0, drift = float(np.average(o_loc[tr], weights=w)), 0.0
    else:
        o0, drift = float(np.median(y)), 0.0
    amp = np.abs(e - (o0 + drift * (te - t[0])))
    noise = estimate_noise_std(y)
    # known error model: white sample noise of std s_eff carried through each parabola
    s_eff = max(noise, 1e-9 * float(amp[good].max()))
    var_e = s_eff**2 * ext.y_gain
    var_t = s_eff**2 * ext.t_gain
    sd_e = np.sqrt(var_e)
    usable = _contiguous(good & (amp > snr_floor * sd_e)
                         & (amp > amplitude_floor * amp[good].max()), good)
    n = int(usable.sum())
    if n < min_extrema:
        raise IdentificationError(
            f"too few usable extrema above the noise: {n} (need {min_extrema}); the signal is "
            f"too short, too noisy, or does not oscillate"
        )
    # preliminary envelope: ln a_k on t_k, var ln a = var e / a^2
    lnA, slope, cov_a, chi2_a = _wls_line_known(te[usable] - t[0], np.log(amp[usable]),
                                                var_e[usable] / amp[usable] ** 2)
    sigma = -slope
    if sigma > 0:
        # select on the *fitted* envelope, not on the noisy amplitudes: keeping only the tail
        # extrema that noise happened to raise above the floor biases sigma low
        pred = np.exp(lnA - sigma * (te - t[0]))
        usable2 = _contiguous(good & (pred > snr_floor * sd_e)
                              & (pred > amplitude_floor * math.exp(lnA)), good)
        if usable2.sum() >= min_extrema:
            usable = usable2
            lnA, slope, cov_a, chi2_a = _wls_line_known(
                te[usable] - t[0], np.log(amp[usable]), var_e[usable] / amp[usable] ** 2)
            sigma = -slope
    n = int(usable.sum())
    sigma_var = cov_a[1, 1]
    chi2 = chi2_a
    if n >= 6 and sigma > 0:
        # envelope fit on the extrema themselves, e_k = o + d t_k + s_k A exp(-sigma t_k),
        # weighted by the vertex variances; the offset's uncertainty enters that of sigma
        o0, drift, a_fit, sigma, cov_env, chi2 = _envelope_fit(
            te[usable] - t[0], e[usable], ext.sign[usable], var_e[usable], o0, drift,
            math.exp(lnA), sigma, fit_drift=tr.sum() >= 4)
        lnA = math.log(a_fit)
        sigma_var = cov_env[1, 1]
        amp = np.abs(e - (o0 + drift * (te - t[0])))
    tk, kk = te[usable], k_all[usable]
    if not (sigma > 2 * math.sqrt(sigma_var)) or sigma <= 0:
        raise IdentificationError(
            f"the signal does not decay: envelope decay rate {sigma:.4g} 1/s with standard "
            f"error {math.sqrt(sigma_var):.2g} 1/s; a free decay with positive damping is needed"
        )
    # extrema are exactly half a damped period apart: t_k = t_0 + k tau_d / 2, with the
    # vertex timing variances as known weights
    _, half_period, cov_t, chi2_t = _wls_line_known(kk.astype(float), tk, var_t[usable])
    tau = 2 * half_period
    tau_var = 4 * cov_t[1, 1]
    # few extrema: widen both variances by (t_{0.975, dof} / z_{0.975})^2, so that the
    # 2-sigma band keeps its 95 % meaning when the residual scale enters
    sigma_var *= _student_factor(n - (4 if n >= 6 else 2)) ** 2
    tau_var *= _student_factor(n - 2) ** 2
    omega_d = 2 * math.pi / tau
    wd_var = (2 * math.pi / tau**2) ** 2 * tau_var
    spp = samples_per_period(t, omega_d / (2 * math.pi))
    _check_oscillation(t, y, omega_d / (2 * math.pi))
    return FreeDecayResult(
        method="log_decrement",
        sigma=float(sigma),
        omega_d=float(omega_d),
        cov=((float(sigma_var), 0.0), (0.0, float(wd_var))),
        offset=float(o0),
        drift=float(drift),
        n_used=n,
        t_range=(float(tk[0]), float(tk[-1])),
        samples_per_period=float(spp),
        extra={"amplitude0": float(math.exp(lnA)), "noise_std": noise,
               "chi2_envelope": float(chi2), "chi2_timing": float(chi2_t)},
    )


def _model(p, tt, drift: bool):
    if drift:
        o, d, a, b, s, w = p
    else:
        o, a, b, s, w = p
        d = 0.0
    env = np.exp(-s * tt)
    c, sn = np.cos(w * tt), np.sin(w * tt)
    return o + d * tt + env * (a * c + b * sn), env, c, sn


def _jac(p, tt, drift: bool):
    if drift:
        o, d, a, b, s, w = p
    else:
        o, a, b, s, w = p
    _, env, c, sn = _model(p, tt, drift)
    osc = env * (a * c + b * sn)
    cols = [np.ones_like(tt)]
    if drift:
        cols.append(tt)
    cols += [env * c, env * sn, -tt * osc, tt * env * (-a * sn + b * c)]
    return np.column_stack(cols)


def _projected_rss(tt, y, s, w, drift):
    env = np.exp(-s * tt)
    cols = [np.ones_like(tt)] + ([tt] if drift else []) + [env * np.cos(w * tt), env * np.sin(w * tt)]
    X = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ coef
    return float(r @ r)


def _require_crossings(t, y, n_min: int = 4):
    """At least ``n_min`` sign changes about the least-squares line: an oscillation."""
    yd = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    n = int(np.count_nonzero(np.diff(np.signbit(yd))))
    if n < n_min:
        raise IdentificationError(
            f"no oscillation: the record crosses its mean line {n} times (at least {n_min} "
            "needed, i.e. two cycles)"
        )


def _initial_guess(t, y, drift):
    """Start for the fit: the log decrement if usable, else a grid over the damping ratio at the
    spectral frequency (the linear parameters are projected out at each grid point)."""
    try:
        ld = log_decrement(t, y)
        return ld.sigma, ld.omega_d
    except IdentificationError as exc:
        if "aliasing" in str(exc):
            raise
    f0 = rough_frequency(t, y)
    if not f0 > 0:
        raise IdentificationError("no oscillation found (the spectrum peaks at 0 Hz)")
    _check_oscillation(t, y, f0)
    _require_crossings(t, y)
    w0 = 2 * math.pi * f0
    tt = t - t[0]
    best = None
    for z in np.geomspace(1e-3, 0.5, 25):
        for wf in (0.98, 0.99, 1.0, 1.01, 1.02):
            rss = _projected_rss(tt, y, z * w0, wf * w0, drift)
            if best is None or rss < best[0]:
                best = (rss, z * w0, wf * w0)
    return best[1], best[2]


def damped_sine_fit(
    t,
    y,
    *,
    drift: bool = False,
    initial: FreeDecayResult | None = None,
) -> FreeDecayResult:
    """Nonlinear least-squares fit of ``o + d t + e^{-sigma t}(a cos omega_d t + b sin omega_d t)``.

    The offset ``o``, drift ``d`` (if ``drift``) and initial state ``(a, b)`` are nuisance
    parameters. The covariance of the estimates is ``s^2 (J^T J)^-1`` with
    ``s^2 = RSS / (n - p)`` (white measurement noise); the uncertainties of all derived
    quantities follow by the delta method.

    Parameters
    ----------
    t : array_like (s)
        Times of the free decay (from release on).
    y : array_like (any unit)
        Response.
    drift : bool
        Also fit a linear drift of the equilibrium.
    initial : FreeDecayResult, optional
        Starting point; default: :func:`log_decrement` of the same record, or, where that has
        too few usable extrema, a grid over the damping ratio at the spectral frequency.

    Notes
    -----
    The estimator is efficient: over 200 seeds (f_n = 9.3 Hz, zeta = 0.05, 2 s, 5 % noise) the
    scatter of ``zeta`` was 3.23 % at a 100 Hz output rate against a Cramer-Rao bound of
    3.31 % (Fisher information ``J^T J / s^2`` at the truth), and 1.14 % against 1.07 % at
    1 kHz. The bound does not fall with record length once the decay is over (3.31 % at 4 s
    too), so at 100 Hz and 5 % noise single records of this mode miss a 5 % damping tolerance
    by necessity; see ``test_fit_is_efficient_at_100hz_5pct_noise``.

    Raises
    ------
    IdentificationError
        As :func:`log_decrement`, or if the fit does not converge or the decay rate is not
        significantly positive.
    """
    from scipy.optimize import least_squares

    t, y = check_series(t, y)
    tt = t - t[0]
    if initial is None:
        s0, w0 = _initial_guess(t, y, drift)
    else:
        s0, w0 = initial.sigma, initial.omega_d
    # linear nuisance parameters for the start: solve with sigma, omega fixed
    env = np.exp(-s0 * tt)
    cols = [np.ones_like(tt)] + ([tt] if drift else []) + [env * np.cos(w0 * tt), env * np.sin(w0 * tt)]
    lin, *_ = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)
    p0 = np.concatenate([lin, [s0, w0]])
    scale = np.max(np.abs(y - np.median(y))) or 1.0

    def fun(p):
        return (_model(p, tt, drift)[0] - y) / scale

    def jac(p):
        return _jac(p, tt, drift) / scale

    sol = least_squares(fun, p0, jac=jac, method="lm", x_scale="jac")
    if not sol.success:
        raise IdentificationError(f"damped-sinusoid fit did not converge: {sol.message}")
    p = sol.x
    npar = p.size
    J = _jac(p, tt, drift)
    r = _model(p, tt, drift)[0] - y
    s2 = float(r @ r) / max(t.size - npar, 1)
    try:
        cov = np.linalg.inv(J.T @ J) * s2
    except np.linalg.LinAlgError:
        raise IdentificationError("damped-sinusoid fit is singular (no oscillation?)") from None
    sigma, omega_d = float(p[-2]), float(abs(p[-1]))
    c2 = cov[-2:, -2:]
    if not (np.all(np.isfinite(c2)) and c2[0, 0] > 0 and c2[1, 1] > 0):
        raise IdentificationError("damped-sinusoid fit is degenerate (no oscillation?)")
    if not sigma > 2 * math.sqrt(c2[0, 0]):
        raise IdentificationError(
            f"the signal does not decay: fitted decay rate {sigma:.4g} 1/s, standard error "
            f"{math.sqrt(c2[0, 0]):.2g} 1/s"
        )
    _check_oscillation(t, y, omega_d / (2 * math.pi))
    return FreeDecayResult(
        method="damped_sine_fit",
        sigma=sigma,
        omega_d=omega_d,
        cov=((float(c2[0, 0]), float(c2[0, 1])), (float(c2[1, 0]), float(c2[1, 1]))),
        offset=float(p[0]),
        drift=float(p[1]) if drift else 0.0,
        n_used=int(t.size),
        t_range=(float(t[0]), float(t[-1])),
        samples_per_period=float(samples_per_period(t, omega_d / (2 * math.pi))),
        extra={"residual_std": math.sqrt(s2), "nfev": int(sol.nfev)},
    )


def two_peak(t, y, *, baseline: float = 0.0) -> TwoPeakResult:
    """The reference study's two-peak estimate (Eq. 6-9 to 6-15), for comparison only.

    ``y1, y2`` are the sample values (no interpolation) of the first two positive interior
    peaks of ``y - baseline``, ``t1, t2`` their sample times. ``baseline`` (unit of y, default 0)
    is the equilibrium from which the study reads its amplitudes (the unloaded position).

    Raises
    ------
    IdentificationError
        Fewer than two positive peaks, or ``y2 >= y1`` (no decay between them).
    """
    t, y = check_series(t, y, min_samples=5)
    yb = y - float(baseline)
    f0 = rough_frequency(t, yb)
    ext = find_extrema(t, yb, f0)
    pos = [int(i) for i, s in zip(ext.index, ext.sign) if s > 0 and 0 < i < y.size - 1]
    if len(pos) < 2:
        raise IdentificationError("two-peak method: fewer than two positive peaks in the record")
    i1, i2 = pos[0], pos[1]
    y1, y2 = yb[i1], yb[i2]
    if not (y1 > 0 and y2 > 0):
        raise IdentificationError("two-peak method: peaks are not above the baseline")
    if y2 >= y1:
        raise IdentificationError(
            f"two-peak method: second peak {y2:.4g} is not below the first {y1:.4g} (no decay)"
        )
    return TwoPeakResult(float(y1), float(y2), float(t[i1]), float(t[i2]), float(baseline))


@dataclass(frozen=True)
class FreeDecaySummary:
    """The three free-decay estimates of one record.

    ``fit`` (damped-sinusoid least squares) is the recommended value. ``log_dec`` or
    ``two_peak`` is ``None`` when that method could not be applied to the record; the reason is
    in ``log_dec_error`` / ``two_peak_error``.
    """

    fit: FreeDecayResult
    log_dec: FreeDecayResult | None
    two_peak: TwoPeakResult | None
    log_dec_error: str | None = None
    two_peak_error: str | None = None

    def as_dict(self, mass: float | None = None) -> dict:
        """JSON-ready: the fit's values at top level (``f_d_hz``, ``f_d_hz_std``, ...), the
        other estimates under ``"log_decrement"`` and ``"two_peak"``."""
        out = self.fit.as_dict(mass)
        out["log_decrement"] = (
            self.log_dec.as_dict(mass) if self.log_dec else {"error": self.log_dec_error}
        )
        out["two_peak"] = (
            self.two_peak.as_dict(mass) if self.two_peak else {"error": self.two_peak_error}
        )
        return out


def free_decay(t, y, *, drift: bool = False, baseline: float = 0.0) -> FreeDecaySummary:
    """Run the three estimators on one free-decay record.

    Parameters
    ----------
    t : array_like (s)
        Times from release on.
    y : array_like (any unit)
        Response.
    drift : bool
        Fit a linear drift of the equilibrium as well.
    baseline : float (unit of y)
        Equilibrium for the two-peak method (the study reads amplitudes from 0).

    Raises
    ------
    IdentificationError
        When the recommended fit cannot be made (bad input, aliasing risk, no decay).
    """
    t, y = check_series(t, y)
    ld, ld_err = None, None
    try:
        ld = log_decrement(t, y)
    except IdentificationError as exc:
        if "aliasing" in str(exc) or "does not decay" in str(exc):
            raise
        ld_err = str(exc)
    fit = damped_sine_fit(t, y, drift=drift, initial=ld)
    tp, tp_err = None, None
    try:
        tp = two_peak(t, y, baseline=baseline)
    except IdentificationError as exc:
        tp_err = str(exc)
    return FreeDecaySummary(fit, ld, tp, ld_err, tp_err)

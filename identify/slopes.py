"""Slopes: stiffness from a load-deflection ramp (automatic linear range), slip stiffness at
zero slip, cornering and aligning-moment stiffness at zero slip angle.

A range is *linear* when adding the next polynomial order does not change the fit: the
curvature coefficient is not significant (``|t| < t_crit``) or the slope it implies changes by
less than ``rel_tol`` across the range. Among the admissible ranges the one with the most
points is chosen, and it is reported with the result.

References
----------
Sharifi, M. (2020), Eq. 3-4 to 3-6, 6-1, 6-16, 6-18, 6-52, 6-53.
Pacejka, H.B. (2012). Tire and vehicle dynamics, 3rd ed., Sec. 1.2 (slip definitions), 3.2
(cornering and aligning stiffness as slopes at zero slip).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from identify.signals import IdentificationError

__all__ = [
    "SlopeResult",
    "secant_at_load",
    "ols_line",
    "linear_range_slope",
    "window_slope",
    "slope_at_zero",
    "slip_ratio",
    "secant_stiffness",
]


@dataclass(frozen=True)
class SlopeResult:
    """Slope of a fitted line with its standard error and the range it was fitted over.

    ``slope`` (unit of y per unit of x), ``slope_std``, ``intercept`` and ``intercept_std``
    (unit of y), ``x_range`` (lo, hi) the fitted range, ``n_points``, ``curvature_t`` the
    t-statistic of the next-order term in that range (for :func:`slope_at_zero`: the degree of
    the local polynomial), ``linear`` whether the range passed the test (if ``False``, the
    least-curved range was used; for :func:`slope_at_zero`, ``False`` means the widest region
    was reached, so the curve may be linear beyond the data), ``residual_std``.
    """

    slope: float
    slope_std: float
    intercept: float
    intercept_std: float
    x_range: tuple
    n_points: int
    curvature_t: float
    linear: bool
    residual_std: float

    def as_dict(self, unit: str = "") -> dict:
        sfx = f"_{unit}" if unit else ""
        return {
            f"slope{sfx}": self.slope, f"slope{sfx}_std": self.slope_std,
            "intercept": self.intercept, "intercept_std": self.intercept_std,
            "x_range": list(self.x_range), "n_points": self.n_points,
            "curvature_t": self.curvature_t, "linear": self.linear,
        }


def _xy(x, y, xname="x", yname="y", min_points=3):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or y.shape != x.shape:
        raise IdentificationError(f"{xname} and {yname} must be 1-D arrays of equal length "
                                  f"(got {x.shape}, {y.shape})")
    for a, nm in ((x, xname), (y, yname)):
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.argmax(bad))
            raise IdentificationError(f"{nm} has a non-finite value at sample {i}: {a[i]!r}")
    if x.size < min_points:
        raise IdentificationError(f"too few points: {x.size}, at least {min_points} needed")
    if np.ptp(x) == 0:
        raise IdentificationError(f"{xname} does not vary; no slope can be fitted")
    return x, y


def ols_line(x, y):
    """Ordinary least-squares line. Returns (slope, slope_std, intercept, intercept_std, s)."""
    n = x.size
    xm = x.mean()
    sxx = float(((x - xm) ** 2).sum())
    b = float(((x - xm) * (y - y.mean())).sum() / sxx)
    a = float(y.mean() - b * xm)
    r = y - a - b * x
    s2 = float(r @ r) / max(n - 2, 1)
    sb = math.sqrt(s2 / sxx)
    sa = math.sqrt(s2 * (1.0 / n + xm * xm / sxx))
    return b, sb, a, sa, math.sqrt(s2)


def _curvature(x, y, extra_powers):
    """t-statistics of the extra polynomial terms, and the relative slope change they imply
    across the range (|d slope| / |slope|)."""
    xm = x.mean()
    h = max(np.ptp(x) / 2, 1e-300)
    u = (x - xm) / h
    cols = [np.ones_like(u), u] + [u**p for p in extra_powers]
    X = np.column_stack(cols)
    n, p = X.shape
    if n <= p:
        return 0.0, 0.0
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ coef
    s2 = float(r @ r) / (n - p)
    cov = np.linalg.pinv(X.T @ X) * s2
    tvals = [abs(coef[2 + j]) / math.sqrt(cov[2 + j, 2 + j]) if cov[2 + j, 2 + j] > 0 else
             (math.inf if coef[2 + j] != 0 else 0.0) for j in range(len(extra_powers))]
    # slope variation over u in [-1, 1]: d/du of sum c_p u^p at the ends
    dslope = sum(abs(p_ * coef[2 + j]) for j, p_ in enumerate(extra_powers))
    rel = dslope / abs(coef[1]) if coef[1] != 0 else math.inf
    return float(max(tvals)), float(rel)


def linear_range_slope(x, y, *, min_fraction: float = 0.3, n_grid: int = 20,
                       t_crit: float = 2.0, rel_tol: float = 0.01,
                       xname: str = "x", yname: str = "y") -> SlopeResult:
    """Slope over the widest linear range of a curve (e.g. force vs deflection of a ramp).

    Candidate ranges run between the ``n_grid + 1`` quantiles of ``x``, spanning at least
    ``min_fraction`` of its range. A range is linear if its quadratic term has ``|t| < t_crit``
    or changes the slope by less than ``rel_tol`` across the range. The admissible range with
    the most points wins (ties: the least curved). If none is admissible, the least-curved
    range is used and ``linear=False``.

    Parameters
    ----------
    x : array_like (e.g. m)
        Abscissa (deflection).
    y : array_like (e.g. N)
        Ordinate (force); its noise is what the standard error describes.
    min_fraction : float
        Shortest admissible range as a fraction of the range of ``x``.
    n_grid : int
        Number of quantile steps for the candidate range ends.
    t_crit, rel_tol : float
        Linearity test (see above).

    Returns
    -------
    SlopeResult
    """
    x, y = _xy(x, y, xname, yname, min_points=6)
    qs = np.quantile(x, np.linspace(0, 1, n_grid + 1))
    span = qs[-1] - qs[0]
    best = None
    fallback = None
    for i in range(n_grid):
        for j in range(i + 1, n_grid + 1):
            lo, hi = qs[i], qs[j]
            if hi - lo < min_fraction * span - 1e-15 * abs(span):
                continue
            sel = (x >= lo) & (x <= hi)
            n = int(sel.sum())
            if n < 6:
                continue
            tq, rel = _curvature(x[sel], y[sel], (2,))
            ok = tq < t_crit or rel < rel_tol
            key = (n, -tq)
            if ok and (best is None or key > best[0]):
                best = (key, lo, hi, tq)
            score = min(tq, rel / rel_tol * t_crit)
            if fallback is None or score < fallback[0]:
                fallback = (score, lo, hi, tq)
    if best is None and fallback is None:
        raise IdentificationError("too few points for a linear-range fit")
    linear = best is not None
    _, lo, hi, tq = best if linear else fallback
    sel = (x >= lo) & (x <= hi)
    b, sb, a, sa, s = ols_line(x[sel], y[sel])
    return SlopeResult(b, sb, a, sa, (float(lo), float(hi)), int(sel.sum()), float(tq), linear, s)


def window_slope(x, y, *, x_window=None, y_window=None, loading_branch: bool = True,
                 xname: str = "x", yname: str = "y") -> SlopeResult:
    """Slope of the least-squares line over a stated window of ``x`` or of ``y``.

    One fixed definition, for comparing curves (e.g. meshes) on the same footing: the
    automatic range of :func:`linear_range_slope` may pick different windows on curves that
    stiffen with load. Exactly one of ``x_window`` and ``y_window`` is given.

    Parameters
    ----------
    x, y : array_like (e.g. m, N)
        Deflection and force of a ramp.
    x_window : (lo, hi), optional
        Window in units of ``x`` (e.g. m of deflection).
    y_window : (lo, hi), optional
        Window in units of ``y`` (e.g. N of load); samples with ``lo <= y <= hi``.
    loading_branch : bool
        Use only the samples up to the largest ``|y|`` (the loading ramp, not a hold or an
        unloading after it); default True.

    Returns
    -------
    SlopeResult
        ``linear`` is True; ``curvature_t`` is the t-statistic of a quadratic term in the
        window (a large value says the curve is not straight there).

    Raises
    ------
    IdentificationError
        Both or neither window given, a window with ``lo >= hi``, or fewer than 6 samples in it.
    """
    x, y = _xy(x, y, xname, yname, min_points=6)
    if (x_window is None) == (y_window is None):
        raise IdentificationError("give exactly one of x_window and y_window")
    win, v, name = ((x_window, x, xname) if x_window is not None else (y_window, y, yname))
    try:
        lo, hi = (float(win[0]), float(win[1]))
    except (TypeError, ValueError, IndexError):
        raise IdentificationError(f"{name} window must be a pair (lo, hi), got {win!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise IdentificationError(f"{name} window must have finite lo < hi, got ({lo}, {hi})")
    n = x.size
    if loading_branch:
        n = int(np.argmax(np.abs(y))) + 1
    sel = np.zeros(x.size, dtype=bool)
    sel[:n] = (v[:n] >= lo) & (v[:n] <= hi)
    if int(sel.sum()) < 6:
        raise IdentificationError(
            f"{int(sel.sum())} samples with {name} in [{lo:.6g}, {hi:.6g}] "
            f"{'on the loading branch ' if loading_branch else ''}(need 6); the record spans "
            f"{name} {v[:n].min():.6g} to {v[:n].max():.6g}")
    tq, _ = _curvature(x[sel], y[sel], (2,))
    b, sb, a, sa, s = ols_line(x[sel], y[sel])
    return SlopeResult(b, sb, a, sa, (float(x[sel].min()), float(x[sel].max())), int(sel.sum()),
                       float(tq), True, s)


def _local_poly(x, y, r, degree, two_sided=False):
    """Polynomial of ``degree`` in ``u = x / r`` fitted by least squares; returns the slope at
    ``x = 0`` (coefficient of u, divided by r), its standard error, intercept and its error.

    For data on both sides of zero, degree 2 and 3 also carry ``u |u|``: tire force curves are
    odd with a ``s |s|`` term (brush model), which no polynomial in ``u`` represents."""
    u = x / r
    X = np.vander(u, degree + 1, increasing=True)
    if two_sided and degree >= 2:
        X = np.column_stack([X, u * np.abs(u)])
    n, p = X.shape
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    res = y - X @ coef
    s2 = float(res @ res) / max(n - p, 1)
    cov = np.linalg.pinv(X.T @ X) * s2
    return (float(coef[1] / r), float(math.sqrt(max(cov[1, 1], 0.0)) / r),
            float(coef[0]), float(math.sqrt(max(cov[0, 0], 0.0))), math.sqrt(s2))


def _diff_noise(y) -> float:
    """Robust noise std of ``y`` from its second differences (MAD), 0 if fewer than 8 points."""
    if y.size < 8:
        return 0.0
    d2 = np.diff(y, 2)
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def slope_at_zero(x, y, *, x_max: float | None = None, degree: int | None = None,
                  min_points: int | None = None, n_grid: int = 24,
                  xname: str = "x", yname: str = "y") -> SlopeResult:
    """Slope at ``x = 0`` by a local polynomial over ``|x| <= r``, the region chosen to minimise
    the estimated mean-square error of the slope.

    A polynomial of ``degree`` (default 2; with data on both sides of zero a ``x |x|`` term is
    added, the shape of the brush model; its linear coefficient is the slope at zero, so the
    curvature of a saturating curve does not bias it to first order) is fitted on regions ``|x| <= r_1 < r_2 < ...`` (a geometric
    grid of the sorted ``|x|``). For each region the bias of that slope is estimated as its
    difference from the slope of a polynomial one degree higher, and the region with the
    smallest ``bias^2 + se^2`` is kept: narrow regions lose on variance, wide ones on bias.
    ``x_max`` fixes the region instead; with ``degree=1`` and ``x_max=0.1`` this is the study's
    straight line through 0-10 % slip (Eq. 6-18). Standard errors use one noise level for all
    regions, from the second differences of ``y`` ordered by ``x`` (or the residual of
    the widest higher-order fit, if smaller); the reported ``slope_std`` is
    ``sqrt(se^2 + (b - b_hi)^2)`` in the chosen region (bias included, conservatively).

    Parameters
    ----------
    x : array_like
        Slip (unit slip) or slip angle (rad).
    y : array_like
        Force (N) or moment (N m).
    x_max : float, optional
        Fix the region to ``|x| <= x_max`` (no search).
    degree : int, optional
        Local polynomial degree (1 to 3).
    min_points : int, optional
        Fewest points in a region (default ``max(degree + 3, 8)``).

    Raises
    ------
    IdentificationError
        Too few points near zero.

    References
    ----------
    Fan, J., Gijbels, I. (1996). Local polynomial modelling and its applications, Ch. 4
    (bandwidth by estimated mean-square error, bias from a higher-order fit).
    """
    x, y = _xy(x, y, xname, yname, min_points=3)
    two_sided = (x > 0).any() and (x < 0).any()
    if degree is None:
        degree = 2
    if not 1 <= degree <= 3:
        raise IdentificationError(f"degree must be 1, 2 or 3, got {degree}")
    if min_points is None:
        min_points = max(degree + 3, 8)
    ax = np.abs(x)
    srt = np.sort(ax)
    if srt.size < min_points:
        raise IdentificationError(f"too few points: {srt.size}, at least {min_points} needed")
    if x_max is not None:
        radii = [float(x_max)]
    else:
        k0 = min_points - 1
        idx = np.unique(np.geomspace(k0 + 1, srt.size, min(n_grid, srt.size - k0)).astype(int) - 1)
        radii = [float(srt[i]) for i in idx if srt[i] > 0]
    # one noise level for all regions (differences of y ordered by x), so that a narrow
    # region's standard error does not rest on a handful of residual degrees of freedom
    order = np.argsort(x, kind="stable")
    noise = _diff_noise(y[order])
    # sparse samples of a curved response inflate the difference estimate: the residual of
    # the widest higher-order fit bounds it from above too
    if x.size > degree + 6:
        s_wide = _local_poly(x, y, float(np.max(ax)), min(degree + 1, 3), two_sided)[4]
        noise = min(noise, s_wide) if noise > 0 else s_wide
    fits = []
    for r in radii:
        sel = ax <= r * (1 + 1e-12)
        if int(sel.sum()) < min_points:
            continue
        b, sb, a, sa, s_res = _local_poly(x[sel], y[sel], r, degree, two_sided)
        if noise > 0:
            scale = noise / max(s_res, 1e-300)
            sb, sa = sb * scale, sa * scale
        fits.append((r, sel, b, sb, a, sa, s_res))
    if not fits:
        raise IdentificationError(f"fewer than {min_points} points near zero {xname}")
    # estimated mean-square error: (bias estimate)^2 + variance. The bias is estimated as the
    # difference from the slope one degree higher; for nested least-squares fits that
    # difference has variance se_hi^2 - se^2, which is removed from its square.
    mse, raw = [], []
    for r, sel, b, sb, *_ in fits:
        if degree < 3 and int(sel.sum()) > degree + 4:
            b_hi, sb_hi, _, _, s_hi = _local_poly(x[sel], y[sel], r, degree + 1, two_sided)
            if noise > 0:
                sb_hi *= noise / max(s_hi, 1e-300)
            raw2 = (b - b_hi) ** 2
            bias2 = max(raw2 - max(sb_hi**2 - sb**2, 0.0), 0.0)
        else:
            raw2 = bias2 = 0.0
        mse.append(bias2 + sb**2)
        raw.append(raw2 + sb**2)
    chosen = int(np.argmin(mse))
    r, sel, b, sb, a, sa, s = fits[chosen]
    # reported uncertainty: variance plus the squared bias estimate, not reduced by its own
    # noise (conservative: an under-estimated bias is what breaks coverage)
    sb = math.sqrt(raw[chosen])
    lo, hi = float(x[sel].min()), float(x[sel].max())
    linear = chosen < len(fits) - 1 or len(fits) == 1
    return SlopeResult(b, sb, a, sa, (lo, hi), int(sel.sum()), float(degree), linear, s)


def slip_ratio(v_m_per_s, omega_rad_per_s, radius_m, *, mode: str = "traction"):
    """Longitudinal slip (unit slip, not percent).

    ``mode="traction"``: ``s = 1 - v / (r omega)`` (Sharifi 2020, Eq. 3-5 without the 100 %);
    ``mode="braking"``: ``s = r omega / v - 1`` (negative when braking; Wong 2008, Eq. 2.54).

    Parameters
    ----------
    v_m_per_s : array_like (m/s)
        Forward speed of the wheel centre.
    omega_rad_per_s : array_like (rad/s)
        Wheel spin rate.
    radius_m : float or array_like (m)
        Rolling radius used in the slip definition (state which: loaded, effective).

    Raises
    ------
    IdentificationError
        Where the denominator is zero, or an unknown mode.
    """
    v = np.asarray(v_m_per_s, dtype=float)
    w = np.asarray(omega_rad_per_s, dtype=float)
    r = np.asarray(radius_m, dtype=float)
    if mode == "traction":
        den = r * w
        name = "r * omega"
    elif mode == "braking":
        den = v
        name = "v"
    else:
        raise IdentificationError(f"slip mode must be 'traction' or 'braking', got {mode!r}")
    den = np.broadcast_to(den, np.broadcast(v, w, r).shape)
    zero = den == 0
    if zero.any():
        i = int(np.argmax(zero.ravel()))
        raise IdentificationError(f"slip undefined at sample {i}: {name} = 0")
    if mode == "traction":
        return 1.0 - v / den
    return r * w / den - 1.0


def secant_stiffness(x, y) -> float:
    """Secant stiffness at the largest load, ``y_max / x(y_max)`` (the study's Eq. 6-1 and
    6-16 read literally: applied load over deflection)."""
    x, y = _xy(x, y)
    i = int(np.argmax(np.abs(y)))
    if x[i] == 0:
        raise IdentificationError("deflection is zero at the largest load")
    return float(y[i] / x[i])


def secant_at_load(deflection_m, force_N, load_N: float) -> tuple[float, float]:
    """The study's Eq. 6-1 on a loading curve: ``k_tot = load_N / x_load``, where ``x_load``
    (m) is the deflection at which the force first reaches ``load_N`` (N), linearly
    interpolated between the two samples around it. Returns ``(k_tot_N_per_m, x_load_m)``;
    NaN for both if the force never reaches the load or the deflection there is not
    positive. Unlike :func:`secant_stiffness` (largest force over its
    deflection), it does not depend on how far the force overshoots the load before the rig
    stops."""
    x = np.asarray(deflection_m, dtype=float)
    f = np.asarray(force_N, dtype=float)
    if not (math.isfinite(load_N) and load_N > 0):
        raise IdentificationError(f"secant_at_load: load_N must be > 0 (N), got {load_N!r}")
    if x.shape != f.shape or x.ndim != 1:
        raise IdentificationError("secant_at_load: deflection_m and force_N must be 1-D arrays of the "
                         f"same length, got shapes {x.shape} and {f.shape}")
    nan = float("nan")
    hit = np.nonzero(f >= load_N)[0]
    if hit.size == 0:
        return nan, nan
    i = int(hit[0])
    if i == 0:
        x_load = float(x[0])
    else:
        w = (load_N - f[i - 1]) / (f[i] - f[i - 1])
        x_load = float(x[i - 1] + w * (x[i] - x[i - 1]))
    if not x_load > 0:
        return nan, nan
    return load_N / x_load, x_load

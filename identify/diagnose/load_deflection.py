"""Load-deflection diagnosis: what a linear spring through the origin gets wrong, and why.

The study defines the total vertical stiffness k_tot as the slope of a straight line through
the origin of the force-deflection record. The candidates, all linear in their parameters and
so fitted by ordinary least squares:

=========================  ===============================================================
model                      force F(delta) (N), deflection delta (m)
=========================  ===============================================================
baseline                   k delta
``progressive_stiffening`` k delta + k2 delta^2 with k2 > 0, or a delta^n with n > 1
                           (the better fit of the two)
``softening``              same, k2 < 0 or n < 1
``hysteresis``             k delta + k2 delta^2 + F_f z, z the Dahl friction state:
                           dz = lam (1 - sign(d delta) z) |d delta|, z(0) = 0
=========================  ===============================================================

The friction element makes the loading branch lie above the unloading branch; the loop area
is the energy lost per loading cycle. Every third point is held out of the fits and
used to measure the prediction error. An effect is named when its likelihood-ratio statistic
n ln(RSS_0/RSS_1) exceeds the chi-square(1) 0.1 % point and it lowers the held-out error; the
hysteresis test is against the quadratic spring, so a curved backbone is not mistaken for a
loop.

References
----------
Wilks S.S. (1938) The large-sample distribution of the likelihood ratio for testing composite
hypotheses, Annals of Mathematical Statistics 9, 60-62.
Masri S.F., Caughey T.K. (1979) A nonparametric identification technique for nonlinear
dynamic problems, J. Applied Mechanics 46, 433-447 (restoring force as a function of state).
Dahl P.R. (1968) A solid friction model, Aerospace Corp. TOR-0158(3107-18)-1.
Wong J.Y. (2008) Theory of Ground Vehicles, 4th ed., Wiley, sec. 1.2 (tire load-deflection).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

from ._records import RecordError, read_columns

__all__ = ["read_load_deflection", "diagnose_load_deflection", "THRESHOLD"]

THRESHOLD = float(stats.chi2.isf(1e-3, 1))


def read_load_deflection(path):
    """Read columns ``deflection_m`` (m) and ``force_N`` (N) in time order."""
    cols = read_columns(path, ("deflection_m", "force_N"))
    d, f = cols["deflection_m"], cols["force_N"]
    check_record(d, f, path)
    return d, f


def check_record(d, f, path="record"):
    """Refuse records that cannot carry a stiffness: too short, constant, no deflection.

    Raises
    ------
    RecordError
    """
    d = np.asarray(d, float)
    f = np.asarray(f, float)
    if d.shape != f.shape or d.ndim != 1:
        raise RecordError(path, "deflection_m and force_N must be columns of equal length")
    if len(d) < 9:
        raise RecordError(path, f"only {len(d)} points; a load-deflection diagnosis needs "
                          "at least 9")
    if np.ptp(d) <= 0 or np.max(np.abs(d)) == 0:
        raise RecordError(path, "constant deflection: column 'deflection_m' does not vary",
                          column="deflection_m")
    if np.ptp(f) <= 0:
        raise RecordError(path, "constant force: column 'force_N' does not vary",
                          column="force_N")


def _branches(d):
    """+1 on loading (up to the largest deflection), -1 after it (unloading)."""
    turn = int(np.argmax(np.abs(d)))
    s = np.ones_like(d)
    s[turn + 1:] = -1.0
    return s, turn


def dahl_shape(d, lam):
    """Unit Dahl friction state along a deflection path: dz = lam (1 - sign(dd) z) |dd|,
    z(0) = 0, integrated exactly per step; the friction force is F_f z (|z| < 1).

    References
    ----------
    Dahl P.R. (1968) A solid friction model, Aerospace Corp. report TOR-0158(3107-18)-1.
    """
    z = np.zeros_like(d)
    for i in range(1, len(d)):
        dd = d[i] - d[i - 1]
        zs = 1.0 if dd > 0 else (-1.0 if dd < 0 else z[i - 1])
        z[i] = zs + (z[i - 1] - zs) * math.exp(-lam * abs(dd))
    return z


def _lstsq(x, f, train):
    coef, *_ = np.linalg.lstsq(x[train], f[train], rcond=None)
    pred = x @ coef
    return coef, pred, float(np.sum((pred - f)[train] ** 2))


def _fit(d, f, s, d_t, model, train):
    if model == "linear":
        return _lstsq(d[:, None], f, train)
    if model == "quadratic":
        return _lstsq(np.column_stack([d, d * d]), f, train)
    if model == "power":
        # F = a |d|^n sign(d): profile over n on a grid, then refine by golden section.
        def rss_of(n):
            return _lstsq((np.abs(d) ** n * np.sign(d))[:, None], f, train)[2]
        grid = np.linspace(0.4, 2.5, 43)
        n0 = grid[int(np.argmin([rss_of(n) for n in grid]))]
        from scipy.optimize import minimize_scalar
        n = minimize_scalar(rss_of, bounds=(max(n0 - 0.05, 0.3), n0 + 0.05),
                            method="bounded").x
        coef, pred, rss = _lstsq((np.abs(d) ** n * np.sign(d))[:, None], f, train)
        return np.array([coef[0], n]), pred, rss
    # Hysteresis: quadratic backbone plus a Dahl friction element; the Dahl rate lam is
    # profiled on a log grid (the friction force enters linearly).
    best = None
    for lam in np.geomspace(1.0, 3000.0, 40) / max(abs(d_t), 1e-12):
        x = np.column_stack([d, d * d, dahl_shape(d, lam)])
        coef, pred, rss = _lstsq(x, f, train)
        if best is None or rss < best[2]:
            best = (np.append(coef, lam), pred, rss)
    return best


def diagnose_load_deflection(deflection_m, force_N, *, hold_every: int = 3,
                             with_candidates: bool = False, path="record") -> dict:
    """Diagnose a load-deflection record.

    Parameters
    ----------
    deflection_m : array (m)
        Deflection in time order (loading, possibly followed by unloading).
    force_N : array (N)
        Force at each point.
    hold_every : int
        Every ``hold_every``-th point is held out of the fits (default 3).

    Returns
    -------
    dict: ``effect`` (progressive_stiffening, softening, hysteresis, none), ``baseline``
    (``k_tot_N_per_m``, ``rms_error`` N on held-out points), ``extended`` (``model``,
    ``params``, ``rms_error``), ``gain``, ``noise_rms`` (N), ``evidence_strength`` (statistic
    over threshold), ``evidence`` (words).
    """
    d = np.asarray(deflection_m, float)
    f = np.asarray(force_N, float)
    check_record(d, f, path)
    s, turn = _branches(d)
    d_t = float(d[turn])
    n_unload = len(d) - turn - 1
    idx = np.arange(len(d))
    hold = idx % hold_every == hold_every - 1
    train = ~hold
    n = int(train.sum())
    fits = {m: _fit(d, f, s, d_t, m, train) for m in ("linear", "quadratic", "power",
                                                       "hysteresis")}
    # The curved spring is the better (by fit RSS) of the quadratic and the power law.
    curved = "power" if fits["power"][2] < fits["quadratic"][2] else "quadratic"
    rms = {m: float(np.sqrt(np.mean((fits[m][1] - f)[hold] ** 2))) for m in fits}
    rss = {m: fits[m][2] for m in fits}
    lr_q = n * math.log(rss["linear"] / max(rss[curved], 1e-300))
    has_loop = n_unload >= 4 and turn >= 4
    lr_h = n * math.log(rss[curved] / max(rss["hysteresis"], 1e-300)) if has_loop else 0.0
    k_lin = float(fits["linear"][0][0])
    if curved == "quadratic":
        k, k2 = fits["quadratic"][0]
        stiffer = k2 > 0
    else:
        a_pow, n_pow = fits["power"][0]
        stiffer = n_pow > 1

    # Secant stiffness over the thirds of the loading range, and the loop opening: evidence.
    load = slice(0, turn + 1)
    dl, fl = d[load], f[load]
    lo, hi = np.percentile(dl, [33.3, 66.7])
    k_lo = float(np.sum(fl[dl <= lo] * dl[dl <= lo]) / max(np.sum(dl[dl <= lo] ** 2), 1e-300))
    k_hi = float(np.sum(fl[dl >= hi] * dl[dl >= hi]) / max(np.sum(dl[dl >= hi] ** 2), 1e-300))
    words_k = (f"secant stiffness {k_lo / 1e3:.4g} kN/m over the first third of the loading "
               f"range and {k_hi / 1e3:.4g} kN/m over the last third "
               f"({100 * (k_hi / k_lo - 1):+.3g} %)")

    candidates = [
        {"candidate": "progressive_stiffening" if stiffer else "softening", "model": curved,
         "lr": lr_q, "threshold": THRESHOLD, "gain": rms["linear"] / max(rms[curved], 1e-300)},
        {"candidate": "hysteresis", "model": "hysteresis", "lr": lr_h, "threshold": THRESHOLD,
         "gain": rms[curved] / max(rms["hysteresis"], 1e-300)},
    ]
    h_coef = fits["hysteresis"][0]
    if has_loop and lr_h > THRESHOLD and rms["hysteresis"] < rms[curved]:
        effect, model, chosen = "hysteresis", "hysteresis", candidates[1]
        z = dahl_shape(d, h_coef[3])
        # Loop area = energy lost per cycle: the friction force integrated over the path.
        loop = float(np.sum(h_coef[2] * 0.5 * (z[1:] + z[:-1]) * np.diff(d)))
        params = {"k_N_per_m": h_coef[0], "k2_N_per_m2": h_coef[1],
                  "friction_force_N": h_coef[2], "dahl_rate_per_m": h_coef[3],
                  "turning_deflection_m": d_t, "loop_energy_J": loop}
        words = (f"hysteresis: the loading branch lies above the unloading branch, by up to "
                 f"{2 * abs(h_coef[2]):.4g} N (a friction element of {abs(h_coef[2]):.4g} N in "
                 f"parallel with the spring, Dahl model); the loop encloses {loop:.4g} J per "
                 f"cycle, which a spring cannot return; {words_k}; the friction term raises "
                 f"the fit statistic by {lr_h:.1f} over the curved spring (threshold "
                 f"{THRESHOLD:.1f})")
    elif lr_q > THRESHOLD and rms[curved] < rms["linear"]:
        effect, model, chosen = candidates[0]["candidate"], curved, candidates[0]
        d_max = float(np.max(d))
        if curved == "quadratic":
            params = {"k_N_per_m": k, "k2_N_per_m2": k2}
            k0, kmax = k, k + 2 * k2 * d_max
        else:
            params = {"a_N_per_m_n": a_pow, "n_1": n_pow}
            k0, kmax = float("nan"), a_pow * n_pow * d_max ** (n_pow - 1)
        params["tangent_stiffness_at_max_N_per_m"] = kmax
        kind = "stiffens" if stiffer else "softens"
        at_zero = (f"tangent stiffness {k0 / 1e3:.4g} kN/m at zero and " if curved ==
                   "quadratic" else f"force grows as deflection to the power {n_pow:.3g}; ")
        words = (f"the spring {kind} with deflection: {at_zero}"
                 f"tangent stiffness {kmax / 1e3:.4g} kN/m at the largest deflection; "
                 f"{words_k}; the curved spring raises the fit statistic by {lr_q:.1f} "
                 f"(threshold {THRESHOLD:.1f})")
    else:
        effect, model = "none", "linear"
        chosen = max(candidates, key=lambda c: c["lr"])
        params = {"k_N_per_m": k_lin}
        words = (f"a straight line through the origin explains the record to the noise level: "
                 f"{words_k}; the best candidate, {chosen['candidate']}, raises the fit "
                 f"statistic by {chosen['lr']:.1f}, below the threshold {THRESHOLD:.1f}")
        if not has_loop:
            words += "; no unloading branch, so hysteresis cannot be tested"
    n_par = {"linear": 1, "quadratic": 2, "power": 2, "hysteresis": 4}[model]
    noise = math.sqrt(rss[model] / max(n - n_par, 1))
    result = {
        "effect": effect,
        "baseline": {"k_tot_N_per_m": k_lin, "rms_error": rms["linear"]},
        "extended": {"model": {"linear": "linear_spring", "quadratic": "quadratic_spring",
                               "power": "power_law_spring",
                               "hysteresis": "quadratic_spring_with_dahl_friction"}[model],
                     "params": {key: float(v) for key, v in params.items()},
                     "rms_error": rms[model]},
        "gain": rms["linear"] / max(rms[model], 1e-300),
        "noise_rms": noise,
        "evidence_strength": chosen["lr"] / chosen["threshold"],
        "evidence": words,
    }
    if with_candidates:
        result["candidates"] = [{k_: (float(v) if isinstance(v, (float, np.floating)) else v)
                                 for k_, v in c.items()} for c in candidates]
    return result

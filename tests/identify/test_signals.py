"""Free-decay estimators against the exact response of a linear oscillator (conftest)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from identify.signals import (
    IdentificationError,
    damped_sine_fit,
    free_decay,
    log_decrement,
    two_peak,
)

from .conftest import damped_free_decay


def _trials(fs, f_n, zeta, noise, seeds=50, duration=1.5, **kw):
    """Identify ``seeds`` noisy records; noise std is ``noise`` times the initial amplitude."""
    t = np.arange(0.0, duration, 1.0 / fs)
    clean = damped_free_decay(t, f_n=f_n, zeta=zeta, **kw)
    out = []
    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        out.append(free_decay(t, clean + noise * rng.standard_normal(t.size)))
    return out


@pytest.mark.parametrize("noise", [0.01, 0.05])
def test_fit_round_trip_and_coverage(noise):
    """Damped-sine least squares on 50 seeded records, 1000 Hz, f_n = 10 Hz, zeta = 0.05.

    Truth: f_d = f_n sqrt(1 - zeta^2). Tolerances: 0.5 % in f_d, 5 % in zeta for every seed;
    the 2-sigma interval of the linearised covariance s^2 (J^T J)^-1 must cover the truth in at
    least 90 % of the seeds (nominal 95 % for white noise).
    """
    f_n, zeta = 10.0, 0.05
    f_d = f_n * math.sqrt(1 - zeta**2)
    res = [s.fit for s in _trials(1000, f_n, zeta, noise)]
    ef = np.array([r.f_d / f_d - 1 for r in res])
    ez = np.array([r.zeta / zeta - 1 for r in res])
    assert np.max(np.abs(ef)) < 0.005
    assert np.max(np.abs(ez)) < 0.05
    cov_f = np.mean([abs(r.f_d - f_d) < 2 * r.f_d_std for r in res])
    cov_z = np.mean([abs(r.zeta - zeta) < 2 * r.zeta_std for r in res])
    assert cov_f >= 0.9 and cov_z >= 0.9, (cov_f, cov_z)


def test_log_decrement_lightly_damped_round_trip():
    """All-peak log decrement on the study's in-plane rotation case (tau_d ~ 0.025 s,
    zeta ~ 0.009) sampled at 2 kHz with 1 % noise and an offset: 0.5 % in f_d, 5 % in zeta for
    all 50 seeds; the offset is removed from the extrema themselves (no prior)."""
    f_n, zeta = 40.0, 0.009
    f_d = f_n * math.sqrt(1 - zeta**2)
    res = [s.log_dec for s in _trials(2000, f_n, zeta, 0.01, offset=0.3)]
    assert all(r is not None for r in res)
    assert max(abs(r.f_d / f_d - 1) for r in res) < 0.005
    assert max(abs(r.zeta / zeta - 1) for r in res) < 0.05
    assert max(abs(r.offset - 0.3) for r in res) < 0.01


def test_log_decrement_removes_drift():
    """A noise-free decay riding on a linear drift: the triple formula
    o_k = (e_{k-1} e_{k+1} - e_k^2)/(e_{k-1} + e_{k+1} - 2 e_k) and a line through the o_k remove
    it; sigma and omega_d come back within 0.3 %."""
    t = np.arange(0, 2.0, 1e-3)
    y = damped_free_decay(t, f_n=12.0, zeta=0.03, offset=0.5, drift=0.2)
    r = log_decrement(t, y)
    wn = 2 * math.pi * 12.0
    assert r.sigma == pytest.approx(0.03 * wn, rel=3e-3)
    assert r.omega_d == pytest.approx(wn * math.sqrt(1 - 0.03**2), rel=3e-3)
    assert r.drift == pytest.approx(0.2, rel=0.05)


def test_100hz_two_peak_fails_fit_holds():
    """At a 100 Hz output rate (the study's periods are multiples of 0.01 s) a 9.3 Hz mode
    has ~10.8 samples per period: the two-peak period t2 - t1 is quantised to 0.01 s and its
    frequency is off by several percent, while the least-squares fit stays within 0.5 % in f_d
    and 5 % in zeta (1 % noise, 50 seeds) and its 2-sigma band still covers the truth in
    >= 90 % of seeds."""
    f_n, zeta = 9.3, 0.05
    f_d = f_n * math.sqrt(1 - zeta**2)
    summ = _trials(100, f_n, zeta, 0.01, duration=2.0)
    fit = [s.fit for s in summ]
    tp = [s.two_peak for s in summ]
    e_fit = np.array([abs(r.f_d / f_d - 1) for r in fit])
    e_tp = np.array([abs(r.f_d / f_d - 1) for r in tp])
    assert e_fit.max() < 0.005
    assert max(abs(r.zeta / zeta - 1) for r in fit) < 0.05
    assert np.mean([abs(r.f_d - f_d) < 2 * r.f_d_std for r in fit]) >= 0.9
    assert np.mean([abs(r.zeta - zeta) < 2 * r.zeta_std for r in fit]) >= 0.9
    assert np.median(e_tp) > 0.02
    assert np.median(e_tp) > 20 * np.median(e_fit)


def test_two_peak_is_the_studys_formula():
    """Noise-free, finely sampled: the two-peak estimate equals Eq. 6-9 to 6-13
    (delta = ln(y1/y2) = sigma tau_d for a damped sinusoid) to sampling precision."""
    t = np.arange(0, 1.0, 1e-5)
    zeta, f_n = 0.05, 10.0
    y = damped_free_decay(t, f_n=f_n, zeta=zeta)
    r = two_peak(t, y)
    wn = 2 * math.pi * f_n
    wd = wn * math.sqrt(1 - zeta**2)
    assert r.delta == pytest.approx(zeta * wn * 2 * math.pi / wd, rel=1e-3)
    assert r.zeta == pytest.approx(zeta, rel=1e-3)
    assert r.tau_d == pytest.approx(2 * math.pi / wd, rel=1e-4)
    assert r.omega_n == pytest.approx(wn, rel=1e-3)
    # Eq. 6-14/6-15 with an explicit mass: c = zeta 2 m omega_n
    assert r.damping(67.2) == pytest.approx(zeta * 2 * 67.2 * wn, rel=2e-3)


def test_damping_constants_need_and_use_the_stated_mass():
    """c = 2 m sigma = zeta 2 sqrt(k m) and c_c = 2 m omega_n for the stated mass; k from the
    frequency is m omega_n^2."""
    m, k, zeta = 37.2, 4.0e5, 0.04
    f_n = math.sqrt(k / m) / (2 * math.pi)
    t = np.arange(0, 1.0, 2e-4)
    r = damped_sine_fit(t, damped_free_decay(t, f_n=f_n, zeta=zeta))
    c, _ = r.damping(m)
    cc, _ = r.critical_damping(m)
    assert c == pytest.approx(2 * zeta * math.sqrt(k * m), rel=1e-6)
    assert cc == pytest.approx(2 * math.sqrt(k * m), rel=1e-6)
    assert r.stiffness_from_frequency(m)[0] == pytest.approx(k, rel=1e-6)
    with pytest.raises(IdentificationError, match="mass"):
        r.damping(0.0)


def test_refuses_aliasing_risk():
    """The study's in-plane rotation (tau_d = 0.025 s printed, 40 Hz) at a 100 Hz output
    rate has 2.5 samples per period: refused, naming the needed rate."""
    t = np.arange(0, 1.0, 0.01)
    y = damped_free_decay(t, f_n=40.0, zeta=0.009)
    with pytest.raises(IdentificationError, match="aliasing risk.*samples per period"):
        free_decay(t, y)


@pytest.mark.parametrize(
    "case, match",
    [
        ("nan", "non-finite"),
        ("nonmono", "strictly increasing"),
        ("short", "too short"),
        ("sine", "does not decay"),
        ("growing", "does not decay"),
        ("flat", "oscillat"),
    ],
)
def test_refuses_bad_input(case, match):
    """Unusable records raise IdentificationError naming the problem."""
    t = np.arange(0, 1.0, 1e-3)
    y = damped_free_decay(t, f_n=10.0, zeta=0.05)
    if case == "nan":
        y[100] = np.nan
    elif case == "nonmono":
        t = t.copy()
        t[50] = t[49]
    elif case == "short":
        t, y = t[:10], y[:10]
    elif case == "sine":
        y = np.cos(2 * math.pi * 10 * t) + 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    elif case == "growing":
        y = np.exp(2.0 * t) * np.cos(2 * math.pi * 10 * t)
    elif case == "flat":
        y = np.exp(-3 * t)
    with pytest.raises(IdentificationError, match=match):
        free_decay(t, y)


@pytest.mark.slow
def test_fit_coverage_100hz_heavier_noise():
    """Slow statistics: 200 seeds at 100 Hz with 5 % noise (9.3 Hz, zeta = 0.05, 2 s): the
    2-sigma band of the fit covers f_d and zeta in >= 90 % of seeds, and the median errors
    stay within 0.5 % and 5 % (single seeds can exceed the zeta tolerance at this noise: the
    Cramer-Rao bound on std(zeta)/zeta for this record is 3.31 %, see
    test_fit_is_efficient_at_100hz_5pct_noise)."""
    f_n, zeta = 9.3, 0.05
    f_d = f_n * math.sqrt(1 - zeta**2)
    fit = [s.fit for s in _trials(100, f_n, zeta, 0.05, seeds=200, duration=2.0)]
    assert np.mean([abs(r.f_d - f_d) < 2 * r.f_d_std for r in fit]) >= 0.9
    assert np.mean([abs(r.zeta - zeta) < 2 * r.zeta_std for r in fit]) >= 0.9
    assert np.median([abs(r.f_d / f_d - 1) for r in fit]) < 0.005
    assert np.median([abs(r.zeta / zeta - 1) for r in fit]) < 0.05


@pytest.mark.parametrize("fs, f_n, duration", [(1000, 10.0, 1.5), (100, 9.3, 2.0)])
@pytest.mark.parametrize("noise", [0.01, 0.05])
def test_log_decrement_uncertainty_covers(fs, f_n, duration, noise):
    """Honest standard error of the all-extrema log decrement (zeta = 0.05, 50 seeds).

    Each extremum's value variance is the white sample noise carried through its least-squares
    parabola, var y* = s^2 g^T (X^T X)^-1 g with g = d y*/d(a, b, c); windows sit on a
    leave-one-out grid t_0 + k tau_d / 2 (an arg-max-centred window contains its own noise
    spike); the envelope fit is weighted with those variances (scaled by the reduced chi-square
    if > 1, widened by Student-t quantiles). The 2-sigma band of zeta must cover the truth in
    >= 90 % of seeds (it was 0.74-0.90 with residual-scale errors and amplitude-based selection),
    and so must that of f_d (timing regression t_k = t_0 + k tau_d / 2 weighted with the
    vertex timing variances; measured 0.92 at 1 kHz and 5 % noise, the tightest case).
    """
    zeta = 0.05
    f_d = f_n * math.sqrt(1 - zeta**2)
    t = np.arange(0.0, duration, 1.0 / fs)
    clean = damped_free_decay(t, f_n=f_n, zeta=zeta)
    res = [log_decrement(t, clean + noise * np.random.default_rng(s).standard_normal(t.size))
           for s in range(50)]
    cov_z = np.mean([abs(r.zeta - zeta) < 2 * r.zeta_std for r in res])
    cov_f = np.mean([abs(r.f_d - f_d) < 2 * r.f_d_std for r in res])
    assert cov_z >= 0.9, cov_z
    assert cov_f >= 0.9, cov_f


def _crlb_zeta(t, f_n, zeta, noise):
    """Cramer-Rao bound on the relative std of zeta for y = o + e^{-sigma t}(a cos + b sin)
    with white noise of std ``noise``: Fisher information J^T J / noise^2 at the truth
    (parameters o, a, b, sigma, omega_d), delta method to zeta = sigma / omega_n."""
    wn = 2 * math.pi * f_n
    s, wd = zeta * wn, wn * math.sqrt(1 - zeta**2)
    a, b = 1.0, s / wd
    env, c, sn = np.exp(-s * t), np.cos(wd * t), np.sin(wd * t)
    J = np.column_stack([np.ones_like(t), env * c, env * sn, -t * env * (a * c + b * sn),
                         t * env * (-a * sn + b * c)])
    C = np.linalg.inv(J.T @ J) * noise**2
    g = np.array([wd**2 / wn**3, -s * wd / wn**3])
    return math.sqrt(g @ C[3:, 3:] @ g) / zeta


def test_fit_is_efficient_at_100hz_5pct_noise():
    """At a 100 Hz output rate and 5 % noise the damped-sine fit sits on the Cramer-Rao bound.

    Record of the slow test: f_n = 9.3 Hz, zeta = 0.05, 2 s (18.6 cycles, but the amplitude
    falls by e^-5.8 over it: the decay time 1/sigma = 0.34 s holds the information). The bound
    on std(zeta)/zeta, from the Fisher information J^T J / s^2 of the five parameters
    (o, a, b, sigma, omega_d), is 3.31 % (3.31 % also at 4 s: a longer record adds nothing),
    so the 5 % tolerance is 1.5 bound-sigmas and single seeds *must* miss it (the first pass saw
    9.1 %); no unbiased estimator can do better. Asserted: the rms error over 50 seeds is within
    0.75-1.35 x the bound (efficient) and every seed within 4.5 x the bound.

    A record on which the bound allows 5 % for every seed at this rate and noise: a lighter
    mode, zeta = 0.005 over 10 s (93 cycles, decay time 3.4 s): bound 1.14 %, so 5 % is
    4.4 bound-sigmas; every one of 50 seeds must be within 5 % in zeta and 0.5 % in f_d.
    """
    f_n = 9.3
    for zeta, duration, every in ((0.05, 2.0, None), (0.005, 10.0, 0.05)):
        t = np.arange(0.0, duration, 0.01)
        bound = _crlb_zeta(t, f_n, zeta, 0.05)
        clean = damped_free_decay(t, f_n=f_n, zeta=zeta)
        f_d = f_n * math.sqrt(1 - zeta**2)
        res = [damped_sine_fit(t, clean + 0.05 * np.random.default_rng(s).standard_normal(t.size))
               for s in range(50)]
        ez = np.array([r.zeta / zeta - 1 for r in res])
        rms = math.sqrt(np.mean(ez**2))
        if every is None:
            assert bound == pytest.approx(0.0331, abs=0.0005)
            assert 0.75 * bound < rms < 1.35 * bound, (rms, bound)
            assert np.max(np.abs(ez)) < 4.5 * bound
        else:
            assert bound < 0.0125
            assert np.max(np.abs(ez)) < every, np.max(np.abs(ez))
            assert max(abs(r.f_d / f_d - 1) for r in res) < 0.005


@pytest.mark.slow
@pytest.mark.parametrize("fs, f_n, zeta, duration", [(1000, 10.0, 0.05, 1.5),
                                                     (100, 9.3, 0.05, 2.0),
                                                     (2000, 40.0, 0.009, 1.5)])
def test_log_decrement_uncertainty_covers_200_seeds(fs, f_n, zeta, duration):
    """Slow statistics for the log-decrement error model: 200 seeds at 5 % noise; the 2-sigma
    bands of zeta and f_d cover the truth in >= 90 % (a binomial 95 % band at p = 0.95 and
    n = 200 reaches down to 0.92), including the study's lightly damped in-plane rotation
    (zeta = 0.009 at 2 kHz, 50-80 extrema used)."""
    f_d = f_n * math.sqrt(1 - zeta**2)
    t = np.arange(0.0, duration, 1.0 / fs)
    clean = damped_free_decay(t, f_n=f_n, zeta=zeta)
    res = [log_decrement(t, clean + 0.05 * np.random.default_rng(s).standard_normal(t.size))
           for s in range(200)]
    assert np.mean([abs(r.zeta - zeta) < 2 * r.zeta_std for r in res]) >= 0.9
    assert np.mean([abs(r.f_d - f_d) < 2 * r.f_d_std for r in res]) >= 0.9

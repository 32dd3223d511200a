"""The unscented-Kalman path for heavy-noise free decays."""

from __future__ import annotations

import math

import numpy as np
import pytest

from identify.kalman import oscillator_transition, ukf_free_decay
from identify.signals import two_peak

from .conftest import damped_free_decay


def test_transition_matrix_is_the_exact_solution():
    """Phi(dt) applied to [y0, v0] equals the closed-form free response at dt."""
    wn, z, dt = 60.0, 0.07, 0.013
    phi = oscillator_transition(wn, z, dt)
    y = damped_free_decay(np.array([dt]), f_n=wn / (2 * math.pi), zeta=z, y0=1.0, v0=0.5)[0]
    assert (phi @ [1.0, 0.5])[0] == pytest.approx(y, rel=1e-12)


def _noisy(seed, noise=0.10):
    t = np.arange(0, 1.5, 1 / 200)
    return t, damped_free_decay(t, f_n=10.0, zeta=0.05) + noise * np.random.default_rng(seed).standard_normal(t.size)


def test_ukf_beats_two_peak_on_heavy_noise():
    """10 % noise (of the initial amplitude), 6 seeds, 200 Hz: the filter's mean absolute
    error in zeta and in f_d is below the two-peak method's, and its zeta is within 15 %."""
    zeta, f_d = 0.05, 10.0 * math.sqrt(1 - 0.05**2)
    ek, et, fk, ft = [], [], [], []
    for seed in range(6):
        t, y = _noisy(seed)
        k = ukf_free_decay(t, y)
        tp = two_peak(t, y)
        ek.append(abs(k.zeta / zeta - 1))
        et.append(abs(tp.zeta / zeta - 1))
        fk.append(abs(k.f_d / f_d - 1))
        ft.append(abs(tp.f_d / f_d - 1))
    assert np.mean(ek) < np.mean(et)
    assert np.mean(fk) < np.mean(ft)
    assert max(ek) < 0.15


@pytest.mark.slow
def test_ukf_coverage_heavy_noise():
    """20 seeds at 10 % noise: the filter's 2-sigma band on zeta covers the truth in >= 90 %."""
    cover = []
    for seed in range(20):
        t, y = _noisy(seed)
        k = ukf_free_decay(t, y)
        cover.append(abs(k.zeta - 0.05) < 2 * k.zeta_std)
    assert np.mean(cover) >= 0.9

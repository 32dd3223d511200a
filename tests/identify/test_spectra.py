"""Spectral estimators: interpolated peaks, half-power damping, drum-cleat first mode."""

from __future__ import annotations

import math

import numpy as np
import pytest

from identify.signals import IdentificationError
from identify.spectra import amplitude_spectrum, first_mode, spectral_peak

from .conftest import damped_free_decay


def test_sinusoid_peak_between_bins():
    """A 37.37 Hz sinusoid in a 1.3 s record (resolution 0.77 Hz) is located to better than
    1e-3 of the raw resolution by the log-parabola on the 8x zero-padded Hann spectrum, and
    its amplitude (coherent-gain corrected) to 0.5 %."""
    t = np.arange(0, 1.3, 1e-3)
    y = 2.5 * np.sin(2 * math.pi * 37.37 * t + 0.4) + 0.3
    pk = spectral_peak(t, y)
    assert abs(pk.f_peak - 37.37) < 1e-3 * pk.df_raw
    assert pk.amplitude == pytest.approx(2.5, rel=5e-3)


def test_half_power_damping_of_a_decay():
    """For a transient that decays inside the record the boxcar spectrum is close to a
    Lorentzian of half-power width sigma/pi (Hz): zeta = (f2 - f1) / (2 f) within 5 %, and the
    peak at f_d within 0.5 %."""
    t = np.arange(0, 4.0, 1e-3)
    f_n, zeta = 20.0, 0.03
    y = damped_free_decay(t, f_n=f_n, zeta=zeta)
    pk = spectral_peak(t, y, window="boxcar", pad_factor=16)
    assert pk.f_peak == pytest.approx(f_n * math.sqrt(1 - zeta**2), rel=5e-3)
    assert pk.zeta_half_power == pytest.approx(zeta, rel=0.05)


def _drum_cleat_force(t, *, f_rot, f_mode, zeta, t_hit):
    """Spindle force on a drum: a static load, a large once-per-revolution line (wheel
    non-uniformity) and its second harmonic, plus the free decay of the first vertical mode
    after a cleat impact at t_hit (Sharifi 2020, Fig. 3-8: the rotation peak comes first)."""
    y = 6000.0 + 400.0 * np.sin(2 * math.pi * f_rot * t) + 150.0 * np.sin(4 * math.pi * f_rot * t)
    after = t >= t_hit
    w_d = 2 * math.pi * f_mode * math.sqrt(1 - zeta**2)
    y[after] += 300.0 * damped_free_decay(t[after] - t_hit, f_n=f_mode, zeta=zeta, y0=0.0, v0=w_d)
    return y


def test_drum_cleat_first_mode_skips_rotation_lines():
    """With the rotation lines (1.77 Hz and harmonics) excluded the first structural mode is
    found at the mode's damped frequency within 0.5 %; the plain largest peak is the rotation
    line, which is what a naive pick of the first spectral peak returns."""
    t = np.arange(0, 3.0, 1e-3)
    f_rot = 11.1 / (2 * math.pi)
    f_mode, zeta = 82.0, 0.05
    y = _drum_cleat_force(t, f_rot=f_rot, f_mode=f_mode, zeta=zeta, t_hit=0.8)
    y += 5.0 * np.random.default_rng(1).standard_normal(t.size)
    naive = spectral_peak(t, y, f_min=0.5)
    assert abs(naive.f_peak - f_rot) < 0.1
    pk = first_mode(t, y, rotation_hz=f_rot, f_min=0.5)
    assert pk.f_peak == pytest.approx(f_mode * math.sqrt(1 - zeta**2), rel=5e-3)


def test_first_mode_refuses_when_only_rotation_lines():
    """A record with nothing but rotation lines (and 1 % noise) has no structural mode: no
    peak outside the excluded lines rises 10 times above the spectral floor."""
    t = np.arange(0, 3.0, 1e-3)
    f_rot = 2.0
    y = np.sin(2 * math.pi * f_rot * t) + 0.3 * np.sin(4 * math.pi * f_rot * t)
    y += 0.01 * np.random.default_rng(2).standard_normal(t.size)
    with pytest.raises(IdentificationError, match="no structural mode"):
        first_mode(t, y, rotation_hz=f_rot, f_min=0.5, f_max=20.0, rel_height=0.5)


def test_spectrum_refuses_non_uniform_sampling():
    t = np.cumsum(np.r_[0.0, np.full(99, 1e-3), 2e-3, np.full(100, 1e-3)])
    with pytest.raises(IdentificationError, match="uniform sampling"):
        amplitude_spectrum(t, np.sin(t))

"""Spectral estimators: windowed, zero-padded FFT; interpolated peak; half-power damping;
the first structural mode of a drum-cleat record with the rotation lines excluded.

For a lightly damped mode the magnitude of the response spectrum near resonance is close to a
Lorentzian, ``|X(f)|^2 ~ 1 / ((f - f_d)^2 + (sigma / 2 pi)^2)``, whose half-power points
(amplitude ``peak / sqrt 2``) are ``f_d -+ sigma / 2 pi``; hence
``zeta ~= (f_2 - f_1) / (2 f_peak)``. For a transient that decays inside the record, use the
rectangular window (``"boxcar"``): a taper reshapes the decay and widens the peak. For a
stationary or periodic signal, use a taper (``"hann"``) to limit leakage from strong lines.

The peak frequency is interpolated on the zero-padded grid by a parabola through the log
magnitudes of the three highest bins (exact for a Gaussian peak, a close fit for a Hann
main lobe).

References
----------
Harris, F.J. (1978). On the use of windows for harmonic analysis with the discrete Fourier
transform. Proc. IEEE 66(1), 51-83.
Ewins, D.J. (2000). Modal testing: theory, practice and application, 2nd ed., Sec. 4.3
(half-power points).
Sharifi, M. (2020), Sec. 3.3.1 and Fig. 3-8 (drum-cleat spectrum: rotation peak first, then the
first vertical mode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from identify.signals import IdentificationError, check_series

__all__ = [
    "Spectrum",
    "SpectralPeak",
    "amplitude_spectrum",
    "spectral_peak",
    "first_mode",
    "rotation_exclusions",
]


@dataclass(frozen=True)
class Spectrum:
    """One-sided amplitude spectrum.

    ``freq`` (Hz), ``amplitude`` (unit of the signal; a sinusoid of amplitude A shows a peak
    of about A), ``df_raw`` (Hz) the resolution ``1 / T`` of the unpadded record, ``window``
    and ``pad_factor`` used.
    """

    freq: np.ndarray
    amplitude: np.ndarray
    df_raw: float
    window: str
    pad_factor: int


@dataclass(frozen=True)
class SpectralPeak:
    """A spectral peak: interpolated frequency (Hz), amplitude, half-power band and damping.

    ``zeta_half_power`` is ``None`` when a half-power point falls outside the searched band or
    inside an excluded band. ``f_std`` is ``None``: the spectral method has no standard error;
    ``df_raw`` states its resolution instead.
    """

    f_peak: float
    amplitude: float
    f_low: float | None
    f_high: float | None
    zeta_half_power: float | None
    df_raw: float
    window: str
    excluded_hz: tuple = ()
    f_std: float | None = None

    def as_dict(self) -> dict:
        return {
            "f_peak_hz": self.f_peak,
            "omega_peak_rad_per_s": 2 * math.pi * self.f_peak,
            "amplitude": self.amplitude,
            "f_low_hz": self.f_low,
            "f_high_hz": self.f_high,
            "zeta_half_power": self.zeta_half_power,
            "resolution_hz": self.df_raw,
            "window": self.window,
            "excluded_hz": [list(b) for b in self.excluded_hz],
        }


def _uniform_dt(t) -> float:
    dt = np.diff(t)
    med = float(np.median(dt))
    if np.max(np.abs(dt - med)) > 1e-6 * med + 1e-12:
        i = int(np.argmax(np.abs(dt - med)))
        raise IdentificationError(
            f"the FFT needs uniform sampling: step {dt[i]!r} s at sample {i} differs from the "
            f"median step {med!r} s; resample the record first"
        )
    return med


def amplitude_spectrum(t, y, *, window: str = "hann", pad_factor: int = 8,
                       detrend: bool = True) -> Spectrum:
    """Windowed, zero-padded one-sided amplitude spectrum of a uniformly sampled record.

    Parameters
    ----------
    t : array_like (s)
        Uniform sample times.
    y : array_like (any unit)
        Signal.
    window : str
        Any :func:`scipy.signal.get_window` name; ``"boxcar"`` for a decaying transient.
    pad_factor : int
        Zero padding: the FFT length is the next power of two >= ``pad_factor * n``.
    detrend : bool
        Remove a least-squares line first (the mean and any drift).

    Raises
    ------
    IdentificationError
        Non-uniform sampling, NaN, non-monotonic time, too short.
    """
    from scipy.signal import get_window

    t, y = check_series(t, y)
    dt = _uniform_dt(t)
    if pad_factor < 1:
        raise IdentificationError(f"pad_factor must be >= 1, got {pad_factor}")
    yy = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0]) if detrend else y
    w = get_window(window, y.size, fftbins=False) if window != "boxcar" else np.ones(y.size)
    nfft = 1 << int(math.ceil(math.log2(pad_factor * y.size)))
    amp = 2.0 * np.abs(np.fft.rfft(yy * w, nfft)) / w.sum()
    freq = np.fft.rfftfreq(nfft, dt)
    return Spectrum(freq, amp, 1.0 / (y.size * dt), window, int(pad_factor))


def rotation_exclusions(rotation_hz, f_max: float, halfwidth_hz: float,
                        n_harmonics: int = 4) -> list[tuple[float, float]]:
    """Bands ``k f_r -+ halfwidth`` (Hz) for every rotation frequency ``f_r`` and harmonics
    ``k = 1 .. n_harmonics`` below ``f_max``."""
    bands = []
    for fr in np.atleast_1d(np.asarray(rotation_hz, dtype=float)):
        if not (math.isfinite(fr) and fr > 0):
            raise IdentificationError(f"rotation frequency must be finite and > 0 Hz, got {fr!r}")
        k = 1
        while k <= n_harmonics and k * fr - halfwidth_hz <= f_max:
            bands.append((k * fr - halfwidth_hz, k * fr + halfwidth_hz))
            k += 1
    return bands


def _interp_peak(freq, amp, i):
    if 0 < i < amp.size - 1 and amp[i - 1] > 0 and amp[i + 1] > 0 and amp[i] > 0:
        a, b, c = np.log(amp[i - 1 : i + 2])
        den = a - 2 * b + c
        if den < 0:
            p = 0.5 * (a - c) / den
            return freq[i] + p * (freq[1] - freq[0]), math.exp(b - 0.25 * (a - c) * p)
    return freq[i], amp[i]


def _half_power(freq, amp, i, allowed, level):
    """Walk out from bin ``i`` to where the amplitude falls under ``level``; linear crossing."""
    lo = i
    while lo > 0 and amp[lo] >= level:
        lo -= 1
        if not allowed[lo]:
            return None, None
    hi = i
    while hi < amp.size - 1 and amp[hi] >= level:
        hi += 1
        if not allowed[hi]:
            return None, None
    if amp[lo] >= level or amp[hi] >= level:
        return None, None
    f1 = freq[lo] + (level - amp[lo]) / (amp[lo + 1] - amp[lo]) * (freq[lo + 1] - freq[lo])
    f2 = freq[hi - 1] + (amp[hi - 1] - level) / (amp[hi - 1] - amp[hi]) * (freq[hi] - freq[hi - 1])
    return float(f1), float(f2)


def _mask(freq, f_min, f_max, exclude):
    allowed = (freq >= f_min) & (freq <= f_max) & (freq > 0)
    for lo, hi in exclude:
        allowed &= ~((freq >= lo) & (freq <= hi))
    return allowed


def _peak_at(spec: Spectrum, i: int, allowed, exclude) -> SpectralPeak:
    fp, ap = _interp_peak(spec.freq, spec.amplitude, i)
    f1, f2 = _half_power(spec.freq, spec.amplitude, i, allowed, ap / math.sqrt(2.0))
    zeta = (f2 - f1) / (2 * fp) if f1 is not None else None
    return SpectralPeak(float(fp), float(ap), f1, f2, zeta, spec.df_raw, spec.window,
                        tuple((float(a), float(b)) for a, b in exclude))


def spectral_peak(t, y, *, f_min: float = 0.0, f_max: float | None = None,
                  exclude_hz=(), window: str = "hann", pad_factor: int = 8) -> SpectralPeak:
    """Largest peak of the amplitude spectrum in ``[f_min, f_max]`` outside ``exclude_hz`` bands.

    Parameters
    ----------
    t, y : array_like (s, any unit)
        Uniformly sampled record.
    f_min, f_max : float (Hz)
        Search band (default: up to the Nyquist frequency).
    exclude_hz : sequence of (lo, hi) (Hz)
        Bands not searched.
    window, pad_factor
        As :func:`amplitude_spectrum`.

    Raises
    ------
    IdentificationError
        No bin left in the band, or the largest value sits on the band edge (no peak).
    """
    spec = amplitude_spectrum(t, y, window=window, pad_factor=pad_factor)
    f_max = spec.freq[-1] if f_max is None else float(f_max)
    allowed = _mask(spec.freq, f_min, f_max, exclude_hz)
    if not allowed.any():
        raise IdentificationError(f"no frequency left to search in [{f_min}, {f_max}] Hz")
    amp = np.where(allowed, spec.amplitude, -np.inf)
    i = int(np.argmax(amp))
    if not (allowed[i - 1] and allowed[min(i + 1, amp.size - 1)]) or i == 0:
        raise IdentificationError(
            f"no spectral peak inside [{f_min}, {f_max}] Hz: the maximum lies on the edge of the "
            f"band at {spec.freq[i]:.4g} Hz"
        )
    return _peak_at(spec, i, allowed, exclude_hz)


def first_mode(t, y, *, rotation_hz, f_min: float = 0.0, f_max: float | None = None,
               halfwidth_hz: float | None = None, n_harmonics: int = 4,
               rel_height: float = 0.2, floor_factor: float = 10.0,
               prominence: float = 0.5,
               window: str = "hann", pad_factor: int = 8) -> SpectralPeak:
    """First structural mode of a drum-cleat (or rolling) record: the lowest-frequency spectral
    peak that is not a rotation line.

    The rotation frequencies of drum and wheel and their first ``n_harmonics`` harmonics are
    excluded (``k f_r -+ halfwidth_hz``); among the remaining local maxima higher than ``rel_height``
    times the largest, the lowest in frequency is returned.

    Parameters
    ----------
    t : array_like (s)
        Uniform sample times.
    y : array_like (N, or any unit)
        Spindle force (or acceleration).
    rotation_hz : float or sequence of float (Hz)
        Rotation frequencies to exclude, e.g. drum ``Omega / 2 pi`` and wheel
        ``Omega R_drum / (2 pi R_wheel)``.
    f_min, f_max : float (Hz)
        Search band; default 0 to Nyquist.
    halfwidth_hz : float (Hz), optional
        Half width of each excluded band; default ``max(6 / T, 0.05 f_r)`` (six raw
        resolution bins: the Hann main lobe is two, and its side lobes have fallen below
        -50 dB at six); bands may overlap.
    n_harmonics : int
        Harmonics of each rotation frequency excluded (default 4).
    rel_height : float
        A candidate must reach this fraction of the largest remaining peak.
    prominence : float
        A candidate's prominence must be at least this fraction of its height (a ripple on
        the flank of a peak is not a peak).
    floor_factor : float
        A candidate must rise this many times above the spectral floor (the median amplitude
        of the searched band), so that leakage skirts and noise are not taken for a mode.

    Raises
    ------
    IdentificationError
        No candidate peak outside the rotation lines.

    References
    ----------
    Sharifi (2020), Sec. 3.3.1 and Fig. 3-8.
    """
    spec = amplitude_spectrum(t, y, window=window, pad_factor=pad_factor)
    f_max = spec.freq[-1] if f_max is None else float(f_max)
    fr = np.atleast_1d(np.asarray(rotation_hz, dtype=float))
    if halfwidth_hz is None:
        halfwidth_hz = max(6.0 * spec.df_raw, 0.05 * float(np.min(fr)))
    excl = rotation_exclusions(fr, f_max, halfwidth_hz, n_harmonics)
    allowed = _mask(spec.freq, f_min, f_max, excl)
    from scipy.signal import find_peaks

    a = spec.amplitude
    am = np.where(allowed, a, 0.0)
    idx, props = find_peaks(am, prominence=0.0)
    # a mode is a local maximum inside the allowed band that stands out from its own skirt
    # (prominence at least half its height), not a ripple on the flank of another peak
    keep = (idx > 0) & (idx < a.size - 1)
    keep &= allowed[np.clip(idx - 1, 0, a.size - 1)] & allowed[np.clip(idx + 1, 0, a.size - 1)]
    keep &= props["prominences"] >= prominence * am[idx]
    cand = idx[keep]
    if cand.size == 0:
        raise IdentificationError(
            "no structural mode found outside the rotation lines and their harmonics; widen "
            "the search band or check rotation_hz"
        )
    floor = float(np.median(a[allowed]))
    cand = cand[a[cand] >= floor_factor * floor]
    if cand.size == 0:
        raise IdentificationError(
            f"no structural mode found outside the rotation lines and their harmonics: no peak "
            f"rises {floor_factor:g} times above the spectral floor ({floor:.3g})"
        )
    top = a[cand].max()
    cand = cand[a[cand] >= rel_height * top]
    return _peak_at(spec, int(cand[0]), allowed, excl)

"""Free decay under heavy noise: an unscented Kalman filter with the oscillator's parameters as
augmented states.

State ``x = [y - o, ydot, ln omega_n, ln zeta, o]``: displacement about the equilibrium, its
rate, the logarithms of the undamped natural frequency and of the damping ratio (logarithms
keep them positive), and the equilibrium ``o``. Between samples the first two states follow the
exact transition of ``y'' + 2 zeta omega_n y' + omega_n^2 y = 0`` over one step ``dt``
(closed-form matrix exponential of the underdamped oscillator); the parameters follow a
random walk of small variance. The measurement is ``y = x_0 + x_4 + noise``. The filter is
run forward once; the parameter estimates and their variances are read at the last sample,
which has seen all the data (for constant parameters a smoother would not change them).

References
----------
Julier, S.J., Uhlmann, J.K. (2004). Unscented filtering and nonlinear estimation. Proc. IEEE
92(3), 401-422.
Wan, E.A., van der Merwe, R. (2000). The unscented Kalman filter for nonlinear estimation
(joint state-parameter estimation). IEEE AS-SPCC.
Labbe, R. (2020). filterpy documentation: UnscentedKalmanFilter, MerweScaledSigmaPoints.
"""

from __future__ import annotations

import math

import numpy as np

from identify.signals import (
    FreeDecayResult,
    IdentificationError,
    _check_oscillation,
    check_series,
    estimate_noise_std,
    rough_frequency,
    samples_per_period,
)

__all__ = ["ukf_free_decay", "oscillator_transition"]


def oscillator_transition(omega_n: float, zeta: float, dt: float) -> np.ndarray:
    """Exact 2 x 2 state transition of ``y'' + 2 zeta omega_n y' + omega_n^2 y = 0`` over ``dt``
    (underdamped, ``0 < zeta < 1``), state ``[y, ydot]``."""
    s = zeta * omega_n
    wd = omega_n * math.sqrt(max(1.0 - zeta * zeta, 1e-12))
    e = math.exp(-s * dt)
    c, sn = math.cos(wd * dt), math.sin(wd * dt)
    return e * np.array([[c + s / wd * sn, sn / wd],
                         [-omega_n * omega_n / wd * sn, c - s / wd * sn]])


def ukf_free_decay(
    t,
    y,
    *,
    noise_std: float | None = None,
    zeta0: float = 0.05,
    ln_zeta_std0: float = 1.5,
    param_walk_std: float = 1e-5,
    f_hz0: float | None = None,
) -> FreeDecayResult:
    """Identify ``omega_n`` and ``zeta`` of a noisy free decay with an unscented Kalman filter.

    Parameters
    ----------
    t : array_like (s)
        Uniform sample times of the free decay (from release on).
    y : array_like (any unit)
        Response.
    noise_std : float (unit of y), optional
        Measurement noise std; default: estimated from the second differences of ``y``.
    zeta0 : float
        Prior damping ratio (the prior on ``ln zeta`` has std ``ln_zeta_std0``).
    param_walk_std : float
        Random-walk std per step of ``ln omega_n`` and ``ln zeta`` (0 would freeze them
        numerically; keep it small for constant parameters).
    f_hz0 : float (Hz), optional
        Prior frequency; default: the spectral peak. Its prior std is 10 %.

    Returns
    -------
    FreeDecayResult
        ``method="kalman_ukf"``; ``sigma``, ``omega_d`` and their covariance propagated from
        the final filter covariance of ``(ln omega_n, ln zeta)``.

    Raises
    ------
    IdentificationError
        As the other free-decay estimators, or a filter that diverges.
    """
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

    t, y = check_series(t, y)
    dt = float(np.median(np.diff(t)))
    if np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise IdentificationError("the Kalman filter needs uniform sampling; resample the record")
    f0 = rough_frequency(t, y) if f_hz0 is None else float(f_hz0)
    if not f0 > 0:
        raise IdentificationError("no oscillation found (the spectrum peaks at 0 Hz)")
    _check_oscillation(t, y, f0)
    r_std = estimate_noise_std(y) if noise_std is None else float(noise_std)
    if not r_std > 0:
        r_std = 1e-9 * (np.ptp(y) or 1.0)

    def fx(x, dt_):
        # oscillator_transition written out: this runs 11 times per sample
        wn = math.exp(x[2])
        z = min(math.exp(x[3]), 0.95)
        s_ = z * wn
        wd = wn * math.sqrt(1.0 - z * z)
        e = math.exp(-s_ * dt_)
        c, sn = math.cos(wd * dt_), math.sin(wd * dt_)
        y0, v0 = x[0], x[1]
        out = x.copy()
        out[0] = e * ((c + s_ / wd * sn) * y0 + sn / wd * v0)
        out[1] = e * (-wn * wn / wd * sn * y0 + (c - s_ / wd * sn) * v0)
        return out

    def hx(x):
        return np.array([x[0] + x[4]])

    points = MerweScaledSigmaPoints(5, alpha=0.5, beta=2.0, kappa=-2.0)
    ukf = UnscentedKalmanFilter(dim_x=5, dim_z=1, dt=dt, fx=fx, hx=hx, points=points)
    o0 = float(np.median(y[-max(y.size // 10, 1):]))
    ukf.x = np.array([y[0] - o0, 0.0, math.log(2 * math.pi * f0), math.log(zeta0), o0])
    amp = float(np.max(np.abs(y - o0)))
    ukf.P = np.diag([(0.2 * amp + r_std) ** 2, (2 * math.pi * f0 * amp) ** 2,
                     0.1**2, ln_zeta_std0**2, (0.2 * amp + r_std) ** 2])
    ukf.R = np.array([[r_std**2]])
    q = param_walk_std**2
    ukf.Q = np.diag([1e-12 * amp**2, 1e-12 * (2 * math.pi * f0 * amp) ** 2, q, q, 1e-12 * amp**2])
    try:
        for yk in y:
            ukf.predict()
            ukf.update(np.array([yk]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise IdentificationError(f"the Kalman filter diverged: {exc}") from None
    # constant parameters: the last filtered estimate has seen all the data
    x0, p0 = ukf.x, ukf.P
    if not np.all(np.isfinite(x0)):
        raise IdentificationError("the Kalman filter diverged (non-finite estimate)")
    wn, z = math.exp(x0[2]), math.exp(x0[3])
    if z >= 0.95:
        raise IdentificationError("the Kalman filter found no underdamped oscillation")
    # (sigma, omega_d) = (z wn, wn sqrt(1 - z^2)) as functions of (ln wn, ln z)
    s = z * wn
    wd = wn * math.sqrt(1 - z * z)
    G = np.array([[s, s], [wd, -wn * z * z / math.sqrt(1 - z * z)]])
    C = G @ p0[2:4, 2:4] @ G.T
    return FreeDecayResult(
        method="kalman_ukf",
        sigma=float(s),
        omega_d=float(wd),
        cov=((float(C[0, 0]), float(C[0, 1])), (float(C[1, 0]), float(C[1, 1]))),
        offset=float(x0[4]),
        n_used=int(y.size),
        t_range=(float(t[0]), float(t[-1])),
        samples_per_period=float(samples_per_period(t, wd / (2 * math.pi))),
        extra={"noise_std": r_std},
    )

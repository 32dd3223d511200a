"""Truth models for the identification tests: closed-form linear oscillators and test curves.

The truth lives here, apart from the estimators, so that a round trip tests the estimators
against physics they do not share code with.
"""

from __future__ import annotations

import math

import numpy as np
import pytest


def damped_free_decay(t, *, f_n, zeta, y0=1.0, v0=0.0, offset=0.0, drift=0.0):
    """Exact free response of m y'' + c y' + k y = 0 released at y0, v0 (t from 0).

    y = o + d t + e^{-sigma t} (y0 cos wd t + (v0 + sigma y0)/wd sin wd t),
    sigma = zeta wn, wd = wn sqrt(1 - zeta^2).
    """
    wn = 2 * math.pi * f_n
    s = zeta * wn
    wd = wn * math.sqrt(1 - zeta**2)
    return offset + drift * t + np.exp(-s * t) * (
        y0 * np.cos(wd * t) + (v0 + s * y0) / wd * np.sin(wd * t)
    )


def step_release(t, *, t_release, k, m, zeta, force, offset=0.0):
    """Static deflection F/k held until t_release, then the free decay of the released spring.

    Returns (force history, response).
    """
    wn = math.sqrt(k / m)
    y_ss = force / k
    y = np.full_like(t, offset + y_ss)
    after = t >= t_release
    y[after] = damped_free_decay(
        t[after] - t_release, f_n=wn / (2 * math.pi), zeta=zeta, y0=y_ss, offset=offset
    )
    f = np.where(after, 0.0, force)
    return f, y


@pytest.fixture
def oscillator():
    return damped_free_decay

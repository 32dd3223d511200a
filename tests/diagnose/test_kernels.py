"""The compiled response kernels equal independent scipy references on small cases.

Theory. simulate_smooth integrates u'' + 2 zeta w u' + w^2 (u + beta u^3) + q u'|u'| = 0 by
RK4 with steps <= 0.06/w (global error ~ (h w)^4, below 1e-6 of the amplitude over 10
cycles); simulate_coulomb is the exact piecewise solution of dry plus viscous friction, so it
must match an event-stopped DOP853 run to integration tolerance, including the final stick
position.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from identify.diagnose._kernels import simulate_coulomb, simulate_smooth

from .truth import _coulomb


def test_smooth_kernel_matches_dop853():
    w, zeta, beta, q, c = 2 * np.pi * 7.0, 0.02, 0.4, 0.3, 0.1
    t = np.linspace(0.0, 10 / 7.0, 1500)
    ref = solve_ivp(lambda _, z: [z[1], -2 * zeta * w * z[1] - w ** 2 * (z[0] + beta * z[0] ** 3)
                                  - q * z[1] * abs(z[1])], (0, t[-1]), [1.0, 0.5], t_eval=t,
                    method="DOP853", rtol=1e-11, atol=1e-12).y[0]
    out = np.empty_like(t)
    simulate_smooth(t, 1.0 + c, 0.5, w, zeta, beta, q, c, out)
    assert np.max(np.abs(out - c - ref)) < 1e-6


def test_coulomb_kernel_matches_event_integration_and_sticks():
    w, zeta, d, c = 2 * np.pi * 5.0, 0.01, 0.03, -0.2
    t = np.linspace(0.0, 4.0, 3000)
    ref = _coulomb(t, 1.0, -2.0, w, zeta, d, c)
    out = np.empty_like(t)
    simulate_coulomb(t, 1.0, -2.0, w, zeta, d, c, out)
    assert np.max(np.abs(out - ref)) < 1e-7
    # At rest inside the dead band |x - c| <= d by the end.
    assert abs(out[-1] - c) <= d and out[-1] == out[-2]

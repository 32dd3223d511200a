"""Smoothing kernel of the SPH soil: the Wendland C2 function in 3-D (scalar inline functions).

W(r, h) = a_d (1 - q/2)^4 (2 q + 1) for q = r/h < 2, 0 otherwise, a_d = 21 / (16 pi h^3).
Its gradient is written as grad_i W_ij = F(r) (x_i - x_j), with
F(r) = dW/dr / r = -5 a_d (1 - q/2)^3 / h^2, so no division by r is needed.

References
----------
Wendland, H. (1995). Piecewise polynomial, positive definite and compactly supported radial
functions of minimal degree. Adv. Comput. Math. 4, 389-396.
Dehnen, W., Aly, H. (2012). Improving convergence in smoothed particle hydrodynamics
simulations without pairing instability. MNRAS 425, 1068-1082 (Table 1, support 2h form).
"""

from __future__ import annotations

import math

from rigidring._jit import njit_serial

__all__ = ["wendland_w", "wendland_f", "wendland_norm", "stress_weight_table",
           "stress_weight"]

#: intervals of the tabulated artificial-stress weight: its cubic Hermite interpolant is
#: within 1e-11 of f^n's largest value for n = 2.55, h = 1.2 dp (5e-11 for n = 4, h = dp)
STRESS_WEIGHT_INTERVALS = 1024


@njit_serial
def wendland_norm(h):
    """a_d = 21 / (16 pi h^3) (1/m^3), the 3-D normalisation of the support-2h Wendland C2."""
    return 21.0 / (16.0 * math.pi * h * h * h)


@njit_serial
def wendland_w(r, h):
    """Kernel value W(r, h) (1/m^3); ``r`` distance (m), ``h`` smoothing length (m)."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return wendland_norm(h) * t * t * t * t * (2.0 * q + 1.0)


@njit_serial
def wendland_f(r, h):
    """F(r) = (dW/dr) / r (1/m^5), so that grad_i W_ij = F(r_ij) (x_i - x_j)."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * wendland_norm(h) * t * t * t / (h * h)


def stress_weight_table(spacing_over_h: float, exponent: float,
                        intervals: int = STRESS_WEIGHT_INTERVALS):
    """Table (intervals + 1, 2) of the artificial-stress weight f^n = (W(r) / W(dp))^n on
    t = 1 - r / (2 h) in [0, 1] (column 0, dimensionless) and its derivative in t times the
    interval width (column 1), for :func:`stress_weight`. ``spacing_over_h`` is dp / h (1),
    ``exponent`` n (1). One ``pow`` per pair costs about as much as the rest of the pair's
    force; the table replaces it by a cubic (NumPy here, built once per solver)."""
    import numpy as np

    t = np.linspace(0.0, 1.0, intervals + 1)
    t_dp = 1.0 - 0.5 * float(spacing_over_h)
    shape_dp = t_dp ** 4 * (5.0 - 4.0 * t_dp)  # W / a_d at r = dp; 2 q + 1 = 5 - 4 t
    f = t ** 4 * (5.0 - 4.0 * t) / shape_dp
    df = 20.0 * t ** 3 * (1.0 - t) / shape_dp
    table = np.empty((intervals + 1, 2))
    table[:, 0] = f ** exponent
    table[:, 1] = exponent * f ** (exponent - 1.0) * df / intervals
    return table


@njit_serial
def stress_weight(t, table):
    """f^n at ``t = 1 - r / (2 h)`` (0 < t <= 1) by cubic Hermite interpolation of
    ``table`` (:func:`stress_weight_table`)."""
    n_int = table.shape[0] - 1
    u = t * n_int
    k = int(u)
    if k >= n_int:
        k = n_int - 1
    w = u - k
    w2 = w * w
    w3 = w2 * w
    return ((2.0 * w3 - 3.0 * w2 + 1.0) * table[k, 0] + (w3 - 2.0 * w2 + w) * table[k, 1]
            + (3.0 * w2 - 2.0 * w3) * table[k + 1, 0] + (w3 - w2) * table[k + 1, 1])

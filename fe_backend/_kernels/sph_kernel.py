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

__all__ = ["wendland_w", "wendland_f", "wendland_norm"]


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

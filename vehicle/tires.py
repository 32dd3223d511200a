"""Tire parameter sets of the tractor: the HLFS front tire from the package tables and a larger
rear tire obtained by a documented similarity rule, packed as arrays for the compiled kernel.

Similarity rule for the rear tire
---------------------------------
The rear tire is the front tire scaled geometrically by ``s = R_rear / R_front`` at the *same
inflation pressure and the same materials* (complete elastic similarity: every stress, the
inflation pressure included, is unchanged). With length ~ s, mass ~ s^3 (same densities) and
stress ~ 1, force ~ s^2 and time ~ s (so that acceleration = force/mass ~ 1/s = length/time^2),
any quantity of dimension L^l M^m T^t scales as

    q_rear = q_front * s^(l + 3 m + t).

Hence: loads, cornering and slip stiffnesses ~ s^2; translational stiffnesses (N/m) ~ s;
rotational stiffnesses (N m/rad) ~ s^3; translational dampings (N s/m) ~ s^2; rotational
dampings ~ s^4; masses ~ s^3; inertias ~ s^5; lengths (R, a, sigma) ~ s; coefficients (rrc,
mu) ~ 1. The rear tire at load ``F`` has the parameters of the front tire at ``F / s^2``,
scaled: the rear table's load axis is the front axis times ``s^2``. A dimensional-analysis rule
of this kind is how tire data are transferred between sizes of one construction when no second
table exists (Pacejka 2012, sec. 4.3.2 on similarity; Rhyne 2005 shows vertical stiffness
~ p sqrt(W D), i.e. ~ s at constant pressure, consistent with this rule).

References
----------
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., sec. 4.3.2.
Rhyne, T.B. (2005). Development of a vertical stiffness relationship for belted radial tires.
Tire Science and Technology 33(3), 136-155.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from rigidring.params import InPlaneParams, OperatingCondition, OutOfPlaneParams, TireParams

__all__ = ["SCALE_EXPONENTS", "scale_tire", "TireSet", "hlfs_tire_set", "KERNEL_SYMBOLS"]

# Exponent of s = R_rear / R_front for every field (l + 3 m + t of its SI dimension).
SCALE_EXPONENTS: dict[str, int] = {
    "m_a": 3, "m_b": 3,
    "I_ay": 5, "I_by": 5, "I_ax": 5, "I_bx": 5,
    "k_bx": 1, "k_bz": 1, "k_vr": 1, "k_cx": 1, "k_soil": 1, "k_by": 1, "k_l": 1, "k_l_soil": 1,
    "c_bx": 2, "c_bz": 2, "c_vr": 2, "c_soil": 2, "c_by": 2, "c_l": 2, "c_l_soil": 2,
    "k_btheta": 3, "k_bgamma": 3, "k_M": 3,
    "c_btheta": 4, "c_bgamma": 4,
    "k_k": 2, "k_f": 2,
    "R": 1, "R_e": 1, "a": 1, "sigma": 1,
    "mu_x": 0, "mu_y": 0, "rrc": 0,
}

# Load-dependent symbols interpolated in the compiled kernel, in this order (SI).
KERNEL_SYMBOLS = ("k_vr", "c_vr", "k_k", "a", "k_f", "k_M", "sigma", "mu_x", "mu_y")


def _scaled_values(obj, s: float) -> dict:
    out = {}
    for name, value in obj.as_dict().items():
        out[name] = None if value is None else value * s ** SCALE_EXPONENTS[name]
    return out


def scale_tire(p: TireParams, s: float) -> TireParams:
    """The tire ``p`` scaled geometrically by ``s`` (see the module docstring), at load
    ``s^2`` times the load of ``p`` and the same pressure.

    Parameters
    ----------
    p : TireParams
        Parameters of the reference tire at one operating condition.
    s : float (-)
        Length scale factor ``R_new / R_ref``, > 0.

    Examples
    --------
    >>> from rigidring.reference import hlfs
    >>> front = hlfs().params(6000.0, 193e3, ground="rigid")
    >>> rear = scale_tire(front, 1.5)
    >>> round(rear.in_plane.k_bz / front.in_plane.k_bz, 6), rear.condition.load
    (1.5, 13500.0)
    """
    if not (s > 0 and math.isfinite(s)):
        raise ValueError(f"s: scale factor must be a positive finite number, got {s!r}")
    cond = p.condition
    if cond is not None:
        cond = OperatingCondition(cond.load * s * s, cond.pressure, cond.speed * math.sqrt(s))
    return TireParams(InPlaneParams(**_scaled_values(p.in_plane, s)),
                      OutOfPlaneParams(**_scaled_values(p.out_of_plane, s)), cond)


@dataclass(frozen=True)
class TireSet:
    """One tire's parameters at the grid loads, for one inflation pressure.

    Attributes
    ----------
    name : str
    pressure_Pa : float (Pa)
    loads_N : numpy.ndarray (N)
        Increasing grid loads.
    params : tuple of TireParams
        Parameters at each grid load (interpolated in pressure by the table).
    """

    name: str
    pressure_Pa: float
    loads_N: np.ndarray
    params: tuple

    def at(self, load_N: float) -> TireParams:
        """Parameters at ``load_N`` by linear interpolation in load (clamped to the grid), the
        same rule the compiled kernel applies to :data:`KERNEL_SYMBOLS`."""
        loads = self.loads_N
        x = min(max(float(load_N), loads[0]), loads[-1])
        i = int(np.clip(np.searchsorted(loads, x) - 1, 0, loads.size - 2))
        t = (x - loads[i]) / (loads[i + 1] - loads[i])
        lo, hi = self.params[i], self.params[i + 1]

        def mix(a, b):
            va, vb = a.as_dict(), b.as_dict()
            return {k: (None if va[k] is None else (1 - t) * va[k] + t * vb[k]) for k in va}

        return TireParams(InPlaneParams(**mix(lo.in_plane, hi.in_plane)),
                          OutOfPlaneParams(**mix(lo.out_of_plane, hi.out_of_plane)),
                          OperatingCondition(x, self.pressure_Pa))

    def kernel_table(self) -> np.ndarray:
        """Array ``(len(KERNEL_SYMBOLS), n_load)`` of the load-dependent values (SI)."""
        out = np.empty((len(KERNEL_SYMBOLS), self.loads_N.size))
        for j, p in enumerate(self.params):
            d = {**p.in_plane.as_dict(), **p.out_of_plane.as_dict()}
            for i, sym in enumerate(KERNEL_SYMBOLS):
                out[i, j] = d[sym]
        return out

    def scaled(self, s: float, name: str) -> "TireSet":
        """This tire scaled by ``s`` (:func:`scale_tire` at every grid load)."""
        return TireSet(name, self.pressure_Pa, self.loads_N * s * s,
                       tuple(scale_tire(p, s) for p in self.params))


def hlfs_tire_set(pressure_Pa: float, I_ay_kg_m2: float | None = None) -> TireSet:
    """The HLFS 220/70B16 tire (:func:`rigidring.reference.hlfs`) at ``pressure_Pa`` on rigid
    ground (the study's soil springs dropped: the soil is modelled by the terrain), at the
    table's grid loads.

    Parameters
    ----------
    pressure_Pa : float (Pa)
        Inflation pressure, within the table's 103-275 kPa.
    I_ay_kg_m2 : float, optional (kg m^2)
        Rim spin inertia including the driveline inertia reflected to the wheel; default the
        reference tire's rim estimate.
    """
    from rigidring.reference import hlfs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hlfs()
    lo, hi = ref.pressures_Pa[0], ref.pressures_Pa[-1]
    if not lo <= pressure_Pa <= hi:
        raise ValueError(
            f"pressure: {pressure_Pa / 1e3:g} kPa is outside the HLFS table "
            f"({lo / 1e3:g}-{hi / 1e3:g} kPa)")
    over = {} if I_ay_kg_m2 is None else {"I_ay": float(I_ay_kg_m2)}
    params = tuple(ref.params(float(L), float(pressure_Pa), ground="rigid", **over)
                   for L in ref.loads_N)
    return TireSet("HLFS 220/70B16", float(pressure_Pa), np.array(ref.loads_N, float), params)

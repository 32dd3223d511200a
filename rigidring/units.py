"""Units: one table of the unit strings the project reads and writes, and their SI factors.

Inside the code every number is SI (N, m, s, kg, rad, Pa). Units appear only at the edge:

* *printed* units, as the reference study prints them (``kN/m``, ``kN.m.s/rad``, ``Ns/m``);
* *column tokens*, the filename-safe form used in CSV headers and JSON keys
  (``k_bz_N_per_m``, ``t_s``, ``c_btheta_N_m_s_per_rad``); a dimensionless column ends in ``_1``.

Two units are compatible when they share an SI token. Converting between incompatible units
is an error, never a guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "Unit",
    "UnitError",
    "unit",
    "to_si",
    "from_si",
    "convert",
    "column_name",
    "split_column",
    "UNITS",
]


class UnitError(ValueError):
    """A unit string is unknown or incompatible with the quantity it labels."""


@dataclass(frozen=True)
class Unit:
    """One unit: its column token, the printed spellings that mean it, and its SI form.

    ``value_si = value * factor``.
    """

    token: str
    factor: float
    si: str
    printed: tuple[str, ...] = ()


def _u(token: str, factor: float, si: str, *printed: str) -> Unit:
    return Unit(token, factor, si, printed)


_DEG = math.pi / 180.0

# token, factor to SI, SI token, printed spellings
UNITS: tuple[Unit, ...] = (
    _u("1", 1.0, "1", "-", "", "1"),
    _u("percent", 0.01, "1", "%"),
    _u("m", 1.0, "m", "m"),
    _u("mm", 1e-3, "m", "mm"),
    _u("s", 1.0, "s", "s", "S"),
    _u("ms", 1e-3, "s", "ms"),
    _u("Hz", 1.0, "Hz", "Hz"),
    _u("rad_per_s", 1.0, "rad_per_s", "rad/s"),
    _u("rpm", 2 * math.pi / 60.0, "rad_per_s", "rpm"),
    _u("rad", 1.0, "rad", "rad"),
    _u("deg", _DEG, "rad", "deg", "°", "degree", "degrees"),
    _u("kg", 1.0, "kg", "kg"),
    _u("t", 1e3, "kg", "ton"),
    _u("kg_m2", 1.0, "kg_m2", "kg m^2", "kg.m^2", "kg·m^2", "kg m2"),
    _u("kg_per_m3", 1.0, "kg_per_m3", "kg/m^3", "kg/m3"),
    _u("N", 1.0, "N", "N"),
    _u("kN", 1e3, "N", "kN"),
    _u("N_m", 1.0, "N_m", "N.m", "Nm", "N m", "N·m"),
    _u("kN_m", 1e3, "N_m", "kN.m", "kNm", "kN m", "kN·m"),
    _u("Pa", 1.0, "Pa", "Pa"),
    _u("kPa", 1e3, "Pa", "kPa"),
    _u("MPa", 1e6, "Pa", "MPa", "N/mm^2"),
    _u("GPa", 1e9, "Pa", "GPa"),
    _u("m_per_s", 1.0, "m_per_s", "m/s"),
    _u("km_per_h", 1.0 / 3.6, "m_per_s", "km/h"),
    _u("m_per_s2", 1.0, "m_per_s2", "m/s^2", "m/s2"),
    _u("N_per_m", 1.0, "N_per_m", "N/m"),
    _u("N_per_mm", 1e3, "N_per_m", "N/mm"),
    _u("kN_per_m", 1e3, "N_per_m", "kN/m"),
    _u("N_s_per_m", 1.0, "N_s_per_m", "Ns/m", "N.s/m", "N s/m", "N·s/m"),
    _u("kN_s_per_m", 1e3, "N_s_per_m", "kNs/m", "kN.s/m", "kN s/m", "kN·s/m", "kN-s/m"),
    _u("N_m_per_rad", 1.0, "N_m_per_rad", "N.m/rad", "Nm/rad", "N m/rad", "N·m/rad"),
    _u("kN_m_per_rad", 1e3, "N_m_per_rad", "kN.m/rad", "kNm/rad", "kN m/rad", "kN·m/rad",
       "kN-m/rad"),
    _u("N_m_s_per_rad", 1.0, "N_m_s_per_rad", "N.m.s/rad", "Nms/rad", "N m s/rad"),
    _u("kN_m_s_per_rad", 1e3, "N_m_s_per_rad", "kN.m.s/rad", "kNms/rad", "kN m s/rad",
       "kN·m·s/rad", "kN-m-s/rad"),
    _u("N_per_rad", 1.0, "N_per_rad", "N/rad"),
    _u("kN_per_rad", 1e3, "N_per_rad", "kN/rad"),
    _u("N_per_deg", 1.0 / _DEG, "N_per_rad", "N/deg"),
    _u("N_per_unit_slip", 1.0, "N_per_unit_slip", "N/unit slip", "N/1"),
    _u("kN_per_unit_slip", 1e3, "N_per_unit_slip", "kN/unit slip"),
    # Bekker k_c and k_phi: N/m^(n+1), N/m^(n+2); kN -> N is 1e3 whatever n (lengths stay m)
    _u("kN_per_m_n1", 1e3, "N_per_m_n1", "kN/m^(n+1)"),
    _u("kN_per_m_n2", 1e3, "N_per_m_n2", "kN/m^(n+2)"),
    _u("per_s", 1.0, "per_s", "1/s", "rad/s (damping)"),
    _u("J", 1.0, "J", "J"),
    _u("W", 1.0, "W", "W"),
    _u("N_per_m_n1", 1.0, "N_per_m_n1", "N/m^(n+1)"),
    _u("N_per_m_n2", 1.0, "N_per_m_n2", "N/m^(n+2)"),
    _u("rad_per_s2", 1.0, "rad_per_s2", "rad/s^2", "rad/s2"),
    _u("m2", 1.0, "m2", "m^2", "m2"),
)

_BY_TOKEN = {u.token: u for u in UNITS}
_BY_PRINTED: dict[str, Unit] = {}
for _unit in UNITS:
    for _p in _unit.printed:
        _BY_PRINTED.setdefault(_p, _unit)
# Longest first, so that ``N_s_per_m`` is found before ``s_per_m`` could be.
_TOKENS_LONGEST_FIRST = sorted(_BY_TOKEN, key=len, reverse=True)


def unit(name: str) -> Unit:
    """Look a unit up by column token (``kN_per_m``) or printed spelling (``kN/m``).

    Raises
    ------
    UnitError
        If the string is not a known unit.
    """
    key = name.strip()
    if key in _BY_TOKEN:
        return _BY_TOKEN[key]
    if key in _BY_PRINTED:
        return _BY_PRINTED[key]
    known = ", ".join(sorted(_BY_TOKEN))
    raise UnitError(f"unknown unit {name!r}; known column tokens: {known}")


def to_si(value, name: str):
    """Convert ``value`` given in unit ``name`` to SI (scalar or numpy array)."""
    return value * unit(name).factor


def from_si(value, name: str):
    """Convert an SI ``value`` to unit ``name``."""
    return value / unit(name).factor


def convert(value, from_unit: str, to_unit: str):
    """Convert between two compatible units; raises :class:`UnitError` if they are not."""
    a, b = unit(from_unit), unit(to_unit)
    if a.si != b.si:
        raise UnitError(
            f"cannot convert {from_unit!r} ({a.si}) to {to_unit!r} ({b.si}): different dimensions"
        )
    return value * (a.factor / b.factor)


def column_name(symbol: str, unit_token: str) -> str:
    """The CSV column name of ``symbol`` in ``unit_token``, e.g. ``k_bz_N_per_m``."""
    return f"{symbol}_{unit(unit_token).token}"


def split_column(name: str) -> tuple[str, str]:
    """Split a ``name_unit`` column into ``(name, unit_token)``.

    The unit is the longest known token that ends the name after an underscore.

    Raises
    ------
    UnitError
        If the name does not end in a known unit token.

    Examples
    --------
    >>> split_column("c_bz_N_s_per_m")
    ('c_bz', 'N_s_per_m')
    >>> split_column("t_s")
    ('t', 's')
    """
    for token in _TOKENS_LONGEST_FIRST:
        suffix = "_" + token
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)], token
    raise UnitError(
        f"column {name!r} does not end in a unit (expected 'name_unit', e.g. 't_s', "
        f"'force_N', 'k_bz_N_per_m', 'zeta_1')"
    )

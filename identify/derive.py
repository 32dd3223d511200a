"""The derivation chain: identification outputs -> complete in-plane and out-of-plane tables.

:func:`derive_tables` takes, per operating condition (vertical load, inflation pressure), the
outputs of the virtual tests (stiffnesses or static load/displacement pairs, first-mode
frequency, free-decay log decrements and periods or damping ratios and frequencies, soil and slip
stiffnesses, contact length, tread speed, cornering and aligning stiffness, rolling resistance)
and the masses and inertias as explicit inputs, and returns the in-plane and out-of-plane
rigid-ring parameters of Sharifi (2020), chapter 6, through :mod:`identify.relations`.

Inputs (SI, per condition; see :data:`INPUTS`)
----------------------------------------------
A free-decay test ``X`` (``btheta``, ``by``, ``bgamma``, ``l``, ``l_soil``) is given either as
``delta_X`` and ``tau_d_X`` (the study's hand method), ``zeta_X`` and ``tau_d_X``, or
``zeta_X`` and ``omega_n_X`` (what :mod:`identify.signals` returns). A static stiffness is given
directly (``k_by``) or as the static displacement with its load (``y_ss`` with ``F_by``).

Variants
--------
``variant="printed"`` reproduces the study's tables:

* vertical damping split with ``c_vr = 2 zeta sqrt(k_vr (m_b + m_a))`` (Eq. 6-6);
* critical damping ``c_c = 2 m omega_n`` with the study's masses: ``I_by`` (6-14), ``I_bx``
  (6-34), ``m_translational`` for the translational test (6-26: printed "m_b, the mass of the
  tire, 67.2 kg", the wheel mass, although the rim is fixed and only the belt moves), and
  ``m_wheel`` for the lateral tests (6-42, 6-50);
* lateral soil stiffness from the series relation of Eq. 6-44, signed: it is negative when
  ``k_l_tot_soil > k_l`` (the study printed its magnitude); the row's ``notes`` say so.

``variant="consistent"``:

* stiffness-proportional split of the same modal damping (see
  :func:`identify.relations.vertical_damping`);
* ``c_c = 2 k / omega_n``, the critical damping of the oscillator that the static stiffness and
  the measured frequency define, which needs no mass; the mass or inertia this implies,
  ``k / omega_n^2``, is returned beside it (``m_eff_X``), to compare with the stated one;
* lateral soil stiffness in series when ``k_l_tot_soil < k_l``, else in parallel
  (``k_l_tot_soil - k_l``, the rut walls acting alongside the carcass), with a note.

``rotational_stiffness="static"`` (default, Eq. 6-8, 6-28: moment / angle) or ``"dynamic"``
(``I omega_n^2`` with the stated inertia) selects how ``k_btheta`` and ``k_bgamma`` are formed.

Outputs
-------
Two lists of dicts, one per condition (sorted by load, then pressure), keyed ``load_N``,
``pressure_Pa`` and ``<symbol>_<SI unit token>`` columns (``k_bz_N_per_m``), plus ``notes``
(a list of strings). Frequencies are labelled by what they are: ``omega_d_X`` is
``2 pi / tau_d``, ``omega_n_X`` the undamped frequency (the study prints ``2 pi / tau_d`` under
the label "un-damped natural frequency, omega_d" in Tables 6-10 to 6-12).

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc thesis,
Ontario Tech University, Eq. 6-1 to 6-55.
"""

from __future__ import annotations

import math
import warnings
from typing import Iterable, Mapping, Sequence

from rigidring.params import SYMBOLS
from rigidring.reference import PrintedRow, printed_rows
from rigidring.units import unit

from . import relations as rel

__all__ = ["INPUTS", "MASSES", "DerivationWarning", "derive_tables", "derive_condition",
           "study_inputs", "to_study_rows", "tables_to_parameter_table", "STUDY_LAYOUT"]


class DerivationWarning(UserWarning):
    """A derived value is physically doubtful (e.g. a negative series spring)."""


# symbol -> (SI unit token, meaning). Alternatives are grouped in _GROUPS below.
INPUTS: dict[str, tuple[str, str]] = {
    "k_tot": ("N_per_m", "total vertical stiffness on rigid ground (Eq. 6-1)"),
    "f": ("Hz", "first vertical mode, drum-cleat test (Eq. 6-3)"),
    "zeta_vertical": ("1", "modal damping ratio of the vertical mode (study: 0.05 assumed)"),
    "k_btheta": ("N_m_per_rad", "in-plane rotational stiffness (Eq. 6-8)"),
    "theta_ss": ("rad", "steady rotation under M_btheta (Eq. 6-8)"),
    "M_btheta": ("N_m", "applied in-plane moment"),
    "k_soil": ("N_per_m", "soil vertical stiffness (Eq. 6-16)"),
    "k_k_soil": ("N_per_unit_slip", "longitudinal slip stiffness at zero slip (Eq. 6-18)"),
    "2a_soil": ("m", "contact length 2a on soil"),
    "v_tr": ("m_per_s", "steady tread speed"),
    "R_e_soil": ("m", "effective rolling radius on soil"),
    "k_by": ("N_per_m", "out-of-plane translational stiffness (Eq. 6-20)"),
    "y_ss": ("m", "steady lateral displacement under F_by"),
    "F_by": ("N", "total lateral force of the translational test"),
    "k_bgamma": ("N_m_per_rad", "out-of-plane rotational stiffness (Eq. 6-28)"),
    "gamma_ss": ("rad", "steady rotation under M_bgamma"),
    "M_bgamma": ("N_m", "applied out-of-plane moment"),
    "k_l": ("N_per_m", "lateral stiffness on rigid ground (Eq. 6-36)"),
    "y_l_ss": ("m", "steady lateral displacement on rigid ground under F_l"),
    "F_l": ("N", "lateral force at the spindle"),
    "k_l_tot_soil": ("N_per_m", "total lateral stiffness on soil"),
    "y_l_ss_soil": ("m", "steady lateral displacement on soil under F_l"),
    "k_f_soil": ("N_per_rad", "cornering stiffness on soil (Eq. 6-52)"),
    "k_M_soil": ("N_m_per_rad", "aligning-moment stiffness on soil (Eq. 6-53)"),
    "RRC_soil": ("1", "rolling resistance coefficient (Eq. 6-55)"),
    "F_x_soil": ("N", "steady mean rolling resistance force"),
    "F_z_soil": ("N", "steady mean vertical load in the rolling test"),
}
_DECAY = {"btheta": ("k_btheta", "I_by", True), "by": ("k_by", "m_translational", False),
          "bgamma": ("k_bgamma", "I_bx", True), "l": ("k_l", "m_wheel", False),
          "l_soil": ("k_l_tot_soil", "m_wheel", False)}
for _x in _DECAY:
    INPUTS[f"delta_{_x}"] = ("1", f"logarithmic decrement, {_x} free decay")
    INPUTS[f"tau_d_{_x}"] = ("s", f"damped period, {_x} free decay")
    INPUTS[f"zeta_{_x}"] = ("1", f"damping ratio, {_x} free decay")
    INPUTS[f"omega_n_{_x}"] = ("rad_per_s", f"undamped frequency, {_x} free decay")

MASSES: dict[str, tuple[str, str]] = {
    "m_b": ("kg", "belt (tire) mass of the vertical mode (study 37.2 kg)"),
    "m_a": ("kg", "rim mass, in Eq. 6-6 (study 30 kg)"),
    "m_wheel": ("kg", "tire + rim, lateral tests (study 67.2 kg)"),
    "m_translational": ("kg", "mass of Eq. 6-26, translational test (study 67.2 kg printed)"),
    "I_by": ("kg_m2", "belt inertia about the spin axis (study 5.586 kg m^2)"),
    "I_bx": ("kg_m2", "belt inertia about the longitudinal axis (study 5.586 kg m^2)"),
}

_VARIANTS = ("printed", "consistent")


def _need(values: Mapping, key: str, where: str) -> float:
    if key not in values or values[key] is None:
        raise KeyError(f"{where}: missing input {key!r} ({INPUTS.get(key, MASSES.get(key))})")
    x = values[key]
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise ValueError(f"{where}: input {key!r} must be a finite number in SI, got {x!r}")
    return float(x)


def _has(values: Mapping, *keys: str) -> bool:
    return all(values.get(k) is not None for k in keys)


def _static(values, k_key, disp_key, load_key, where, notes) -> float | None:
    if _has(values, k_key):
        return _need(values, k_key, where)
    if _has(values, disp_key, load_key):
        return rel.stiffness_from_load(_need(values, load_key, where),
                                       _need(values, disp_key, where))
    if _has(values, disp_key) or _has(values, load_key):
        raise KeyError(f"{where}: {k_key} needs {disp_key!r} and {load_key!r} together")
    return None


def _decay(values, x, where) -> tuple[float, float, float | None] | None:
    """(zeta, omega_n, omega_d or None) of free-decay test x."""
    d, t, z, w = (f"delta_{x}", f"tau_d_{x}", f"zeta_{x}", f"omega_n_{x}")
    if _has(values, z, w):
        zeta, omega_n = _need(values, z, where), _need(values, w, where)
        return zeta, omega_n, omega_n * math.sqrt(1.0 - zeta * zeta)
    if _has(values, t) and (_has(values, z) or _has(values, d)):
        tau = _need(values, t, where)
        zeta = (_need(values, z, where) if _has(values, z)
                else rel.damping_ratio_from_log_decrement(_need(values, d, where)))
        return zeta, rel.undamped_omega(tau, zeta), rel.damped_omega(tau)
    if any(_has(values, k) for k in (d, t, z, w)):
        raise KeyError(f"{where}: free decay {x!r} needs (delta_{x} or zeta_{x}) with "
                       f"tau_d_{x}, or zeta_{x} with omega_n_{x}")
    return None


def _col(symbol: str, token: str) -> str:
    return f"{symbol}_{token}"


def derive_condition(values: Mapping[str, float], masses: Mapping[str, float], *,
                     variant: str = "printed", rotational_stiffness: str = "static",
                     where: str = "") -> tuple[dict, dict]:
    """Derive the in-plane and out-of-plane rows of one condition (see :func:`derive_tables`).

    A group of outputs is derived when its inputs are present; a group given in part raises
    ``KeyError`` naming the missing input.
    """
    if variant not in _VARIANTS:
        raise ValueError(f"variant must be one of {_VARIANTS}, got {variant!r}")
    if rotational_stiffness not in ("static", "dynamic"):
        raise ValueError("rotational_stiffness must be 'static' or 'dynamic', got "
                         f"{rotational_stiffness!r}")
    ip: dict = {}
    oop: dict = {}
    notes_ip: list[str] = []
    notes_oop: list[str] = []

    def mass(key):
        return _need(masses, key, f"{where} masses")

    # vertical: k_tot and the first mode -> k_bz, k_vr; damping split
    if _has(values, "k_tot") or _has(values, "f"):
        k_tot, f = _need(values, "k_tot", where), _need(values, "f", where)
        omega = rel.omega_from_frequency(f)
        k_bz, k_vr = rel.split_series_parallel(k_tot, omega, mass("m_b"))
        zeta = _need(values, "zeta_vertical", where)
        c_bz, c_vr, c_tot = rel.vertical_damping(
            k_bz, k_vr, mass("m_b"), zeta, m_a=mass("m_a") if variant == "printed" else 0.0,
            variant=variant)
        ip.update({"k_tot_N_per_m": k_tot, "f_Hz": f, "omega_rad_per_s": omega,
                   "k_bz_N_per_m": k_bz, "k_vr_N_per_m": k_vr, "k_bx_N_per_m": k_bz,
                   "c_bz_N_s_per_m": c_bz, "c_vr_N_s_per_m": c_vr, "c_tot_N_s_per_m": c_tot,
                   "c_bx_N_s_per_m": c_bz})
        if _has(values, "k_soil"):
            k_soil = _need(values, "k_soil", where)
            ip["k_soil_N_per_m"] = k_soil
            ip["k_tot_soil_N_per_m"] = rel.total_soil_stiffness(k_soil, k_bz, k_vr)
    elif _has(values, "k_soil"):
        raise KeyError(f"{where}: k_tot_soil needs k_tot and f as well as k_soil")

    # free-decay tests
    for x, (k_key, mass_key, rotational) in _DECAY.items():
        target, notes = (ip, notes_ip) if x == "btheta" else (oop, notes_oop)
        disp, load = {"btheta": ("theta_ss", "M_btheta"), "by": ("y_ss", "F_by"),
                      "bgamma": ("gamma_ss", "M_bgamma"), "l": ("y_l_ss", "F_l"),
                      "l_soil": ("y_l_ss_soil", "F_l")}[x]
        k = _static(values, k_key, disp, load, where, notes)
        decay = _decay(values, x, where)
        if k is None and decay is None:
            continue
        if decay is None:
            raise KeyError(f"{where}: {k_key} given without its free decay (delta_{x}, tau_d_{x})")
        zeta, omega_n, omega_d = decay
        if rotational and rotational_stiffness == "dynamic":
            k = rel.rotational_stiffness_from_frequency(mass(mass_key), omega_n)
        if k is None:
            raise KeyError(f"{where}: free decay {x!r} given without {k_key!r} (or {disp!r} "
                           f"with {load!r})")
        if variant == "printed":
            c_c = rel.critical_damping(mass(mass_key), omega_n)
        else:
            c_c = 2.0 * k / omega_n
        unit_k = "N_m_per_rad" if rotational else "N_per_m"
        unit_c = "N_m_s_per_rad" if rotational else "N_s_per_m"
        unit_m = "kg_m2" if rotational else "kg"
        c_sym = {"btheta": "c_btheta", "by": "c_by", "bgamma": "c_bgamma", "l": "c_l",
                 "l_soil": "c_l_soil"}[x]
        target.update({_col(k_key, unit_k): k, f"zeta_{x}_1": zeta,
                       f"omega_n_{x}_rad_per_s": omega_n, f"omega_d_{x}_rad_per_s": omega_d,
                       f"c_c_{x}_{unit_c}": c_c, _col(c_sym, unit_c): rel.damping_constant(
                           zeta, c_c), f"m_eff_{x}_{unit_m}": rel.effective_mass(k, omega_n)})

    # lateral stiffness of the soil, Eq. 6-44
    if "k_l_N_per_m" in oop and "k_l_tot_soil_N_per_m" in oop:
        klt, kl = oop["k_l_tot_soil_N_per_m"], oop["k_l_N_per_m"]
        if variant == "printed" or klt < kl:
            k_ls = rel.lateral_soil_stiffness(klt, kl, variant="printed")
            if k_ls < 0:
                note = (f"k_l_tot_soil = {klt:.6g} N/m > k_l = {kl:.6g} N/m: the series "
                        f"relation of Eq. 6-44 gives k_l_soil = {k_ls:.6g} N/m < 0 (the study "
                        "printed its magnitude)")
                notes_oop.append(note)
                warnings.warn(f"{where}: {note}", DerivationWarning, stacklevel=3)
        else:
            k_ls = rel.lateral_soil_stiffness(klt, kl, variant="parallel")
            notes_oop.append("k_l_tot_soil > k_l: soil spring taken in parallel with the tire "
                             "(k_l_soil = k_l_tot_soil - k_l)")
        oop["k_l_soil_N_per_m"] = k_ls

    # tread, longitudinal (Eq. 6-19)
    if _has(values, "k_k_soil") or _has(values, "2a_soil"):
        kk, length = _need(values, "k_k_soil", where), _need(values, "2a_soil", where)
        ip.update({"k_k_soil_N_per_unit_slip": kk, "2a_soil_m": length,
                   "k_cx_soil_N_per_m": rel.tread_stiffness(kk, length)})
        if _has(values, "v_tr"):
            v = _need(values, "v_tr", where)
            ip.update({"v_tr_m_per_s": v, "c_cx_soil_N_s_per_m": rel.tread_damping(kk, v)})
    if _has(values, "R_e_soil"):
        ip["R_e_soil_m"] = _need(values, "R_e_soil", where)

    # steering and rolling
    for key, token in (("k_f_soil", "N_per_rad"), ("k_M_soil", "N_m_per_rad")):
        if _has(values, key):
            oop[_col(key, token)] = _need(values, key, where)
    if "k_f_soil_N_per_rad" in oop and "k_l_tot_soil_N_per_m" in oop:
        oop["sigma_soil_m"] = rel.relaxation_length(oop["k_f_soil_N_per_rad"],
                                                    oop["k_l_tot_soil_N_per_m"])
    if _has(values, "RRC_soil"):
        oop["RRC_soil_1"] = _need(values, "RRC_soil", where)
    elif _has(values, "F_x_soil", "F_z_soil"):
        oop["RRC_soil_1"] = rel.rolling_resistance(_need(values, "F_x_soil", where),
                                                   _need(values, "F_z_soil", where))
    ip["notes"], oop["notes"] = notes_ip, notes_oop
    return ip, oop


def _conditions(inputs) -> list[tuple[float, float, Mapping]]:
    if isinstance(inputs, Mapping):
        items = [(float(k[0]), float(k[1]), v) for k, v in inputs.items()]
    else:
        items = []
        for i, rec in enumerate(inputs):
            if "load_N" not in rec or "pressure_Pa" not in rec:
                raise KeyError(f"inputs[{i}]: needs 'load_N' and 'pressure_Pa'")
            items.append((float(rec["load_N"]), float(rec["pressure_Pa"]), rec))
    return sorted(items, key=lambda t: (t[0], t[1]))


def derive_tables(inputs, masses: Mapping[str, float], *, variant: str = "printed",
                  rotational_stiffness: str = "static") -> tuple[list[dict], list[dict]]:
    """Complete in-plane and out-of-plane tables from identification outputs.

    Parameters
    ----------
    inputs : dict {(load_N, pressure_Pa): dict} or list of dicts with ``load_N``, ``pressure_Pa``
        SI identification outputs per condition, keyed by the symbols of :data:`INPUTS`.
    masses : dict
        Masses and inertias (kg, kg m^2), keys of :data:`MASSES`; every one used must be given
        (``identify.audit.study_masses()`` gives the study's).
    variant : {"printed", "consistent"}
        See the module docstring.
    rotational_stiffness : {"static", "dynamic"}
        ``k_btheta``, ``k_bgamma`` from moment / angle, or from ``I omega_n^2``.

    Returns
    -------
    in_plane_rows, out_of_plane_rows : list of dict
        One dict per condition, sorted by load then pressure.

    Raises
    ------
    KeyError
        A missing input, naming the condition and the key.
    identify.relations.InfeasibleRelation
        Inputs with no physical solution (e.g. ``m_b omega^2 < 4 k_tot``).

    Examples
    --------
    >>> from identify.audit import study_masses
    >>> ip, oop = derive_tables({(3000.0, 103e3): {"k_tot": 525.9e3, "f": 45.3,
    ...                                            "zeta_vertical": 0.05}}, study_masses())
    >>> round(ip[0]["k_bz_N_per_m"] / 1e3, 1), round(ip[0]["k_vr_N_per_m"] / 1e3, 1)
    (2334.9, 678.8)
    """
    ips, oops = [], []
    for load, pressure, values in _conditions(inputs):
        where = f"condition load {load:g} N, pressure {pressure:g} Pa"
        ip, oop = derive_condition(values, masses, variant=variant,
                                   rotational_stiffness=rotational_stiffness, where=where)
        ips.append({"load_N": load, "pressure_Pa": pressure, **ip})
        oops.append({"load_N": load, "pressure_Pa": pressure, **oop})
    return ips, oops


# ---------------------------------------------------------------------------- the study
_STUDY_SOURCES = {
    # input symbol: (table, printed symbol)
    "k_tot": ("6-2", "k_tot"), "f": ("6-2", "f"),
    "theta_ss": ("6-4", "theta_ss"), "zeta_btheta": ("6-4", "xi"),
    "tau_d_btheta": ("6-4", "tau_d"),
    "k_soil": ("6-5", "k_soil"), "k_k_soil": ("6-6", "k_k_soil"), "2a_soil": ("6-6", "2a_soil"),
    "v_tr": ("6-6", "v_tr"), "R_e_soil": ("6-6", "R_e_soil"),
    "y_ss": ("6-10", "y_ss"), "zeta_by": ("6-10", "xi"), "tau_d_by": ("6-10", "tau_d"),
    "gamma_ss": ("6-11", "gamma_ss"), "zeta_bgamma": ("6-11", "xi"),
    "tau_d_bgamma": ("6-11", "tau_d"),
    "y_l_ss": ("6-12", "y_l_ss"), "zeta_l": ("6-12", "xi"), "tau_d_l": ("6-12", "tau_d"),
    "y_l_ss_soil": ("6-13", "y_l_ss_soil"), "zeta_l_soil": ("6-13", "xi"),
    "tau_d_l_soil": ("6-13", "tau_d"),
    "k_f_soil": ("6-14", "k_f_soil"), "k_M_soil": ("6-15", "k_M_soil"),
    "RRC_soil": ("6-17", "RRC_soil"),
}


def study_inputs(rows: Sequence[PrintedRow] | None = None, *, moment_btheta: float | None = None,
                 rig: Mapping[str, float] | None = None) -> dict:
    """The study's own printed identification outputs per condition, SI, ready for
    :func:`derive_tables` (primary inputs only: no value that the chain derives).

    The damping ratios are the printed ``xi`` (the study's hand identification output, rounded
    as it used them), periods the printed ``tau_d``. The rig loads are those of
    :func:`identify.audit.study_rig`; ``M_btheta`` defaults to the moment that the printed
    ``k_btheta theta_ss`` implies (4200 N m), since the stated 6000 N force on the tire's radius
    cannot produce it (see the audit).
    """
    from .audit import study_rig

    rows = list(rows) if rows is not None else printed_rows()
    index: dict[tuple[str, str], dict] = {}
    for r in rows:
        index.setdefault((r.table, r.symbol), {})[(r.load, r.pressure)] = r.value_si
    r_ = study_rig()
    r_.update(rig or {})
    if moment_btheta is None:
        prods = [index[("6-4", "k_btheta")][c] * index[("6-4", "theta_ss")][c]
                 for c in index.get(("6-4", "k_btheta"), {})]
        moment_btheta = sum(prods) / len(prods) if prods else r_["F_btheta"] * r_["r_btheta"]
    conds = sorted({c for (t, s), v in index.items() if t == "6-2" for c in v})
    out = {}
    for load, p in conds:
        vals: dict = {"zeta_vertical": r_["zeta_vertical"], "M_btheta": moment_btheta,
                      "F_by": r_["F_by"], "M_bgamma": r_["M_bgamma"], "F_l": r_["F_l"]}
        for key, (table, sym) in _STUDY_SOURCES.items():
            src = index.get((table, sym), {})
            v = src.get((load, p), src.get((None, p)))
            if v is not None:
                vals[key] = v
        out[(load, p)] = vals
    return out


# ---------------------------------------------------------------------------- printing
# (table, printed symbol, quantity, derive column, printed unit, one value for all loads,
#  in-plane?) in the layout of the study's Tables 6-1 to 6-21, with consistent units.
def _layout() -> list[tuple]:
    L: list[tuple] = [("6-1", "k_tot", "total vertical stiffness", "k_tot_N_per_m", "kN/m",
                       True, True)]
    for s, q, c, u in (("f", "first mode frequency", "f_Hz", "Hz"),
                       ("omega", "natural frequency", "omega_rad_per_s", "rad/s"),
                       ("k_tot", "total vertical stiffness", "k_tot_N_per_m", "kN/m"),
                       ("k_bz", "sidewall vertical stiffness", "k_bz_N_per_m", "kN/m"),
                       ("k_vr", "residual vertical stiffness", "k_vr_N_per_m", "kN/m")):
        L.append(("6-2", s, q, c, u, False, True))
    for s, q in (("c_bz", "vertical sidewall damping"), ("c_vr", "residual damping"),
                 ("c_tot", "total tire damping")):
        L.append(("6-3", s, q, f"{s}_N_s_per_m", "Ns/m", False, True))
    decay = {"6-4": ("btheta", "theta_ss", "M_btheta", "k_btheta", "c_btheta", True, True),
             "6-10": ("by", "y_ss", "F_by", "k_by", "c_by", True, False),
             "6-11": ("bgamma", "gamma_ss", "M_bgamma", "k_bgamma", "c_bgamma", True, False),
             "6-12": ("l", "y_l_ss", "F_l", "k_l", "c_l", False, False),
             "6-13": ("l_soil", "y_l_ss_soil", "F_l", "k_l_tot_soil", "c_l_soil", False,
                      False)}
    L += [("6-5", "k_soil", "vertical stiffness of soil", "k_soil_N_per_m", "kN/m", False, True),
          ("6-5", "k_tot_soil", "total vertical stiffness on soil", "k_tot_soil_N_per_m", "kN/m",
           False, True)]
    for s, q, c, u in (("k_k_soil", "longitudinal tire stiffness", "k_k_soil_N_per_unit_slip",
                        "kN/unit slip"),
                       ("k_cx_soil", "longitudinal tread stiffness", "k_cx_soil_N_per_m", "kN/m"),
                       ("2a_soil", "projected contact length", "2a_soil_m", "m"),
                       ("R_e_soil", "effective rolling radius", "R_e_soil_m", "m"),
                       ("v_tr", "tread speed", "v_tr_m_per_s", "m/s"),
                       ("k_k_soil/v_tr", "longitudinal tread damping", "c_cx_soil_N_s_per_m",
                        "kN.s/m")):
        L.append(("6-6", s, q, c, u, False, True))
    summary_in = ("k_tot", "k_bz", "k_vr", "c_bz", "c_vr", "c_tot", "k_btheta", "c_btheta",
                  "k_soil", "k_tot_soil", "k_cx_soil", "k_k_soil", "k_k_soil/v_tr", "2a_soil",
                  "R_e_soil")
    for table, (x, disp, _load, k, c, per_pressure, in_plane) in decay.items():
        rot = x in ("btheta", "bgamma")
        ku, cu = ("kN.m/rad", "kN.m.s/rad") if rot else ("kN/m", "kN.s/m")
        disp_unit = "mm" if x.startswith("l") else ("rad" if rot else "m")
        disp_col = f"{disp}_{'rad' if rot else 'm'}"
        rows = [(disp, "steady state displacement", disp_col, disp_unit),
                (k, "stiffness", f"{k}_{'N_m_per_rad' if rot else 'N_per_m'}", ku),
                ("delta", "logarithmic decrement", f"delta_{x}_1", "-"),
                ("xi", "damping ratio", f"zeta_{x}_1", "-"),
                ("tau_d", "damped period of vibration", f"tau_d_{x}_s", "s")]
        if table == "6-4":
            rows += [("omega_n", "undamped natural frequency", f"omega_n_{x}_rad_per_s", "rad/s"),
                     ("omega_d", "damped natural frequency", f"omega_d_{x}_rad_per_s", "rad/s")]
        elif table == "6-13":
            rows.insert(2, ("k_l_soil", "lateral stiffness of soil", "k_l_soil_N_per_m", "kN/m"))
            rows.append(("omega_n", "undamped natural frequency", f"omega_n_{x}_rad_per_s",
                         "rad/s"))
        else:
            rows.append(("omega", "damped natural frequency", f"omega_d_{x}_rad_per_s", "rad/s"))
        rows += [("c_c", "critical damping constant",
                  f"c_c_{x}_{'N_m_s_per_rad' if rot else 'N_s_per_m'}", cu),
                 (c, "damping constant", f"{c}_{'N_m_s_per_rad' if rot else 'N_s_per_m'}", cu)]
        for s, q, col, u in rows:
            L.append((table, s, q, col, u, per_pressure, in_plane))
    L += [("6-14", "k_f_soil", "cornering stiffness, soil", "k_f_soil_N_per_rad", "kN/rad",
           False, False),
          ("6-15", "k_M_soil", "aligning moment stiffness, soil", "k_M_soil_N_m_per_rad",
           "kN.m/rad", False, False),
          ("6-16", "sigma_soil", "relaxation length, soil", "sigma_soil_m", "m", False, False),
          ("6-17", "RRC_soil", "rolling resistance coefficient", "RRC_soil_1", "-", False,
           False)]
    by_symbol = {(t, s): (c, u) for t, s, _q, c, u, _p, _i in L}
    for table, load in (("6-7", 3000.0), ("6-8", 6000.0), ("6-9", 9000.0)):
        for s in summary_in:
            src = next(t for t in ("6-2", "6-3", "6-4", "6-5", "6-6") if (t, s) in by_symbol)
            c, u = by_symbol[(src, s)]
            L.append((table, s, "in-plane summary", c, u, load, True))
    summary_out = ("k_by", "c_by", "k_bgamma", "c_bgamma", "k_l", "c_l", "k_l_tot_soil",
                   "k_l_soil", "c_l_soil", "k_f_soil", "k_M_soil", "sigma_soil", "RRC_soil")
    for table, load in (("6-19", 3000.0), ("6-20", 6000.0), ("6-21", 9000.0)):
        for s in summary_out:
            src = next(t for t in ("6-10", "6-11", "6-12", "6-13", "6-14", "6-15", "6-16",
                                   "6-17") if (t, s) in by_symbol)
            c, u = by_symbol[(src, s)]
            L.append((table, s, "out-of-plane summary", c, u, load, False))
    return L


STUDY_LAYOUT = _layout()


def _fmt(x: float, sig: int) -> str:
    if x == 0 or not math.isfinite(x):
        return repr(x)
    decimals = max(0, sig - 1 - int(math.floor(math.log10(abs(x)))))
    return f"{x:.{decimals}f}"


def to_study_rows(in_plane: Sequence[Mapping], out_of_plane: Sequence[Mapping],
                  inputs=None, *, significant: int = 4) -> list[dict]:
    """Long-form rows in the layout of the study's Tables 6-1 to 6-21 (the format that
    :func:`rigidring.reference.printed_rows` and :func:`identify.audit.audit_tables` read),
    each value printed with ``significant`` significant digits in the study's units (with
    consistent units: N s/m for every translational damper, kN m s/rad for rotational ones).

    ``inputs`` (as given to :func:`derive_tables`) supplies the rows of raw test outputs
    (static displacements, log decrements, periods); without it those rows are left out.
    A table with one value for all loads is printed once per pressure when the values agree
    across loads, else per load. Rows with no value are left out.

    Returns
    -------
    list of dict
        Keys ``table, quantity, symbol, load_N, pressure_kPa, value, unit_as_printed, note``
        (strings, ready for :class:`csv.DictWriter`).
    """
    merged: dict[tuple[float, float], dict] = {}
    for rows in (in_plane, out_of_plane):
        for r in rows:
            merged.setdefault((r["load_N"], r["pressure_Pa"]), {}).update(r)
    if inputs is not None:
        for load, p, vals in _conditions(inputs):
            m = merged.setdefault((load, p), {})
            for key, val in vals.items():
                if key in INPUTS and isinstance(val, (int, float)):
                    m.setdefault(f"{key}_{INPUTS[key][0]}", val)
            for x in _DECAY:
                if f"delta_{x}" not in vals and f"zeta_{x}_1" in m:
                    z = m[f"zeta_{x}_1"]
                    m.setdefault(f"delta_{x}_1", 2 * math.pi * z / math.sqrt(1 - z * z))
                if f"tau_d_{x}" not in vals and f"omega_d_{x}_rad_per_s" in m:
                    m.setdefault(f"tau_d_{x}_s", 2 * math.pi / m[f"omega_d_{x}_rad_per_s"])
    conds = sorted(merged)
    out = []
    for table, symbol, quantity, col, u, per, _in_plane in STUDY_LAYOUT:
        factor = unit(u).factor
        if isinstance(per, float):  # summary table at one load
            selected = [(per, p) for (ld, p) in conds if ld == per]
            loads_as = {c: c[0] for c in selected}
        elif per:
            selected, loads_as = [], {}
            for p in sorted({c[1] for c in conds}):
                here = [c for c in conds if c[1] == p and col in merged[c]]
                if not here:
                    continue
                vals = {_fmt(merged[c][col] / factor, significant) for c in here}
                if len(vals) == 1:
                    selected.append(here[0])
                    loads_as[here[0]] = None
                else:
                    selected += here
                    loads_as.update({c: c[0] for c in here})
        else:
            selected = conds
            loads_as = {c: c[0] for c in conds}
        for c in selected:
            v = merged.get(c, {}).get(col)
            if v is None or not math.isfinite(v):
                continue
            load = loads_as[c]
            out.append({"table": table, "quantity": quantity, "symbol": symbol,
                        "load_N": "" if load is None else _fmt(load, 6).rstrip("0").rstrip("."),
                        "pressure_kPa": repr(round(c[1] / 1e3, 6)),
                        "value": _fmt(v / factor, significant), "unit_as_printed": u,
                        "note": ""})
    return out


def tables_to_parameter_table(in_plane: Sequence[Mapping], out_of_plane: Sequence[Mapping],
                              name: str = "derived"):
    """The derived rows as a :class:`rigidring.tables.ParameterTable` (wide-form CSV/JSON),
    with every column whose symbol and unit are known; the conditions must form a full grid."""
    from rigidring.tables import ParameterTable
    from rigidring.units import split_column

    merged: dict[tuple[float, float], dict] = {}
    for rows in (in_plane, out_of_plane):
        for r in rows:
            merged.setdefault((r["load_N"], r["pressure_Pa"]), {}).update(
                {k: v for k, v in r.items() if k not in ("load_N", "pressure_Pa", "notes")})
    loads = sorted({c[0] for c in merged})
    pressures = sorted({c[1] for c in merged})
    missing = [(ld, p) for ld in loads for p in pressures if (ld, p) not in merged]
    if missing:
        raise ValueError(f"the conditions do not form a full load x pressure grid: missing "
                         f"{missing}")
    columns = sorted({k for m in merged.values() for k in m})
    values, units = {}, {}
    for colname in columns:
        if not all(colname in merged[(ld, p)] for ld in loads for p in pressures):
            continue
        symbol, token = split_column(colname)
        values[symbol] = [[merged[(ld, p)][colname] for p in pressures] for ld in loads]
        if symbol not in SYMBOLS or SYMBOLS[symbol].unit != token:
            units[symbol] = token
    notes = sorted({n for rows in (in_plane, out_of_plane) for r in rows
                    for n in r.get("notes", [])})
    return ParameterTable(loads, pressures, values, name=name, meta={"notes": notes},
                          units=units)


def iter_derived_columns(rows: Iterable[Mapping]) -> list[str]:
    """The value columns present in derived rows (for writers)."""
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in ("load_N", "pressure_Pa", "notes") and k not in cols:
                cols.append(k)
    return cols


# ---------------------------------------------------------------------------- file inputs
def _si_entry(key: str, value, where: str, allowed: Mapping[str, tuple[str, str]]):
    """``name_unit`` key -> (symbol, SI value), checked against ``allowed``."""
    from rigidring.units import UnitError, split_column

    try:
        symbol, token = split_column(key)
    except UnitError as exc:
        raise ValueError(f"{where}: {exc}") from None
    if symbol not in allowed:
        raise ValueError(f"{where}: unknown input {symbol!r} (key {key!r}); known: "
                         f"{', '.join(sorted(allowed))}")
    u = unit(token)
    if u.si != allowed[symbol][0]:
        raise ValueError(f"{where}: key {key!r} is in {token!r} ({u.si}), but {symbol} is in "
                         f"{allowed[symbol][0]}: use e.g. {symbol}_{allowed[symbol][0]}")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where}: key {key!r} must be a finite number, got {value!r}")
    return symbol, float(value) * u.factor


_AXES = {"load": ("N", "vertical load"), "pressure": ("Pa", "inflation pressure")}


def read_inputs_json(path) -> tuple[dict, dict]:
    """Read identification outputs from a JSON file; returns ``(inputs, masses)`` in SI.

    Format (every key ``name_unit``; any known unit of the right dimension is accepted)::

        {"masses": {"m_b_kg": 37.2, "m_a_kg": 30.0, "I_by_kg_m2": 5.586, ...},
         "common": {"zeta_vertical_1": 0.05, "F_l_N": 1500},
         "conditions": [{"load_N": 3000, "pressure_kPa": 103,
                         "k_tot_kN_per_m": 525.9, "f_Hz": 45.3, ...}, ...]}

    ``common`` entries apply to every condition (a condition's own entry wins). ``masses`` may
    be absent (then pass them separately).

    Raises
    ------
    rigidring.errors.DataFileError
        Not JSON, no ``conditions``, an unknown key or unit, a wrong dimension, NaN, or a
        condition without load or pressure; naming the file and the entry.
    """
    import json
    from pathlib import Path

    from rigidring.errors import DataFileError

    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except json.JSONDecodeError as exc:
        raise DataFileError(path, f"not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("conditions"), list) \
            or not doc["conditions"]:
        raise DataFileError(path, "expected an object with a non-empty list 'conditions' "
                            "(and optional 'masses', 'common')")
    try:
        masses = dict(_si_entry(k, v, "masses", MASSES) for k, v in
                      (doc.get("masses") or {}).items())
        common = dict(_si_entry(k, v, "common", INPUTS) for k, v in
                      (doc.get("common") or {}).items())
        inputs: dict = {}
        for i, cond in enumerate(doc["conditions"]):
            where = f"conditions[{i}]"
            if not isinstance(cond, dict):
                raise ValueError(f"{where}: expected an object")
            axes, vals = {}, dict(common)
            for k, v in cond.items():
                if k.split("_", 1)[0] in _AXES and k.split("_", 1)[0] not in axes \
                        and not k.startswith(("pressure_sinkage",)):
                    sym, x = _si_entry(k, v, where, _AXES)
                    axes[sym] = x
                else:
                    sym, x = _si_entry(k, v, where, INPUTS)
                    vals[sym] = x
            missing = [a for a in _AXES if a not in axes]
            if missing:
                raise ValueError(f"{where}: missing {', '.join(m + '_<unit>' for m in missing)} "
                                 "(e.g. load_N, pressure_kPa)")
            key = (axes["load"], axes["pressure"])
            if key in inputs:
                raise ValueError(f"{where}: duplicate condition {key}")
            inputs[key] = vals
    except ValueError as exc:
        raise DataFileError(path, str(exc)) from None
    return inputs, masses


# record kind -> (decay suffix or None, {procedure output symbol: derive input}); which
# procedure runs a kind, with which columns and rig keys, is procedures.RECORD_KINDS' business
_RECORD_OUTPUTS = {
    "vertical_stiffness": (None, {"k_tot": "k_tot"}),
    "drum_cleat": (None, {"f": "f"}),
    "rotational_step_release": ("btheta", {"k_btheta": "k_btheta"}),
    "translational_step_release": ("by", {"k_by": "k_by"}),
    "camber_step_release": ("bgamma", {"k_bgamma": "k_bgamma"}),
    "lateral_step_release": ("l", {"k_l": "k_l"}),
    "lateral_step_release_soil": ("l_soil", {"k_l_tot_soil": "k_l_tot_soil"}),
    "soil_vertical_stiffness": (None, {"k_soil": "k_soil"}),
    "slip_sweep": (None, {"k_k": "k_k_soil"}),
    "cornering_sweep": (None, {"k_f": "k_f_soil", "k_M": "k_M_soil"}),
    "rolling_resistance": (None, {"rrc": "RRC_soil"}),
}
# slip-sweep rig entries that are derive inputs themselves: rig key -> (input, factor)
_SLIP_RIG_INPUTS = {"contact_half_length_m": ("2a_soil", 2.0),
                    "tread_speed_m_per_s": ("v_tr", 1.0),
                    "effective_radius_m": ("R_e_soil", 1.0)}


def records_to_inputs(directory, masses: Mapping[str, float]) -> dict:
    """Run the identification procedure of every test record in ``directory`` (CSV + JSON
    sidecar, :mod:`rigidring.records`) and collect the outputs per condition as
    :func:`derive_tables` inputs.

    Each record goes through :func:`identify.procedures.from_record` (the one mapping from
    record kind to procedure, columns and rig keys: :data:`identify.procedures.RECORD_KINDS`);
    this function only adds what the chain needs on top. The record's ``condition``
    (``load_N``, ``pressure_Pa``) selects the row. Free decays contribute ``zeta_X`` and
    ``omega_n_X`` (mass-free), so that the damping is formed by :func:`derive_tables` with the
    masses given there. The step-release procedures are given the oscillating mass from
    ``masses`` (``I_by``, ``m_translational``, ``I_bx``, ``m_wheel``; a mass given here takes
    precedence over the record's rig ``mass_kg`` / ``inertia_kg_m2``). Slip sweeps take
    ``radius_m`` from the rig, and pass ``contact_half_length_m`` (as ``2a_soil``),
    ``tread_speed_m_per_s`` (``v_tr``) and ``effective_radius_m`` (``R_e_soil``) on when
    present; the soil lateral test takes ``k_l`` from the rigid-ground record of the same
    condition (else the rig's ``k_l_N_per_m``). ``zeta_vertical`` is not measured by these
    records: give it in ``common``.

    Raises
    ------
    ValueError
        An empty directory, a record of a kind the chain does not use or without load and
        pressure, two records of one kind at one condition; the procedures' errors
        (:class:`identify.signals.IdentificationError`, a ``ValueError``) name the file.
    """
    from pathlib import Path

    from rigidring.records import read_record

    from . import procedures as P

    directory = Path(directory)
    if not directory.is_dir():
        raise ValueError(f"{directory}: not a directory")
    paths = sorted(p for p in directory.glob("*.csv") if p.with_suffix(".json").is_file())
    if not paths:
        raise ValueError(f"{directory}: no test records (CSV files with a JSON sidecar)")
    recs = []
    for path in paths:
        rec = read_record(path)
        if rec.kind not in _RECORD_OUTPUTS:
            raise ValueError(f"{path}: record kind {rec.kind!r} is not used by the derivation "
                             f"chain (known: {', '.join(sorted(_RECORD_OUTPUTS))})")
        cond = rec.condition
        if "load_N" not in cond or "pressure_Pa" not in cond:
            raise ValueError(f"{path}: the sidecar's condition needs load and pressure")
        recs.append((path, rec, (float(cond["load_N"]), float(cond["pressure_Pa"]))))
    # rigid-ground lateral tests first: the soil test needs their k_l
    recs.sort(key=lambda t: t[1].kind == "lateral_step_release_soil")
    out: dict = {}
    seen: set = set()
    for path, rec, key in recs:
        if (rec.kind, key) in seen:
            raise ValueError(f"{path}: a second {rec.kind!r} record at load {key[0]:g} N, "
                             f"pressure {key[1]:g} Pa")
        seen.add((rec.kind, key))
        vals = out.setdefault(key, {})
        x, mapping = _RECORD_OUTPUTS[rec.kind]
        kw: dict = {}
        if x is not None:
            m_key, rotation = _DECAY[x][1], _DECAY[x][2]
            if masses.get(m_key) is not None:
                kw["inertia_kg_m2" if rotation else "mass_kg"] = _need(masses, m_key, "masses")
            elif ("inertia_kg_m2" if rotation else "mass_kg") not in rec.rig:
                _need(masses, m_key, "masses")  # names the missing mass
        if rec.kind == "lateral_step_release_soil" and "k_l" in vals:
            kw["k_l_N_per_m"] = float(vals["k_l"])
        r = P.from_record(rec, where=str(path), **kw)
        if rec.kind == "slip_sweep":
            for rig_key, (target, factor) in _SLIP_RIG_INPUTS.items():
                if rig_key in rec.rig:
                    vals[target] = factor * float(rec.rig[rig_key])
        for sym, target in mapping.items():
            if sym in r:
                vals[target] = float(r[sym])
        if x is not None:
            vals[f"zeta_{x}"], vals[f"omega_n_{x}"] = float(r["zeta"]), float(r["omega_n"])
    return out

"""Tyre property files (``.tir``) for the rigid-ring parameters of one operating condition.

The file follows the MF-Swift layout: ``[SECTION]`` headers, ``KEY = value`` lines, ``$``
comments, strings in single quotes. All values are SI (``[UNITS]`` must say meter, newton,
radians, kg, second).

Mapping (rigid-ring symbol <-> MF-Swift key)
--------------------------------------------
MF-Swift's structural frequencies are the undamped natural frequencies (Hz) of the rigid belt
with the rim fixed and the tire free of the ground; its ``DAMP_*`` are the damping ratios of
those modes (``c = 2 zeta sqrt(k m)``):

=============================  ====================================================
``[INERTIA] BELT_MASS``        ``m_b`` (kg)
``[INERTIA] BELT_IXX``         ``I_bx`` (kg m^2)
``[INERTIA] BELT_IYY``         ``I_by`` (kg m^2)
``[INERTIA] MASS, IXX, IYY``   tyre mass and inertias; the rigid-ring model lumps the
                               tyre into belt and rim, so they default to the belt values
                               (the study's 37.2 kg is both tire and belt mass)
``[STRUCTURAL] FREQ_LONG``     fore-aft and vertical: ``k_bx = k_bz = BELT_MASS (2 pi f)^2``
``[STRUCTURAL] FREQ_LAT``      lateral: ``k_by = BELT_MASS (2 pi f)^2``
``[STRUCTURAL] FREQ_YAW``      yaw and camber: ``k_bgamma = BELT_IXX (2 pi f)^2``
``[STRUCTURAL] FREQ_WINDUP``   wind-up: ``k_btheta = BELT_IYY (2 pi f)^2``
``[STRUCTURAL] DAMP_LONG``     ``c_bz = c_bx = 2 zeta sqrt(k_bz m_b)``
``[STRUCTURAL] DAMP_LAT``      ``c_by = 2 zeta sqrt(k_by m_b)``
``[STRUCTURAL] DAMP_YAW``      ``c_bgamma = 2 zeta sqrt(k_bgamma I_bx)``
``[STRUCTURAL] DAMP_WINDUP``   ``c_btheta = 2 zeta sqrt(k_btheta I_by)``
``[STRUCTURAL] DAMP_RESIDUAL`` residual damping proportional to stiffness (s):
                               ``c_vr = DAMP_RESIDUAL k_vr``
``[STRUCTURAL] LATERAL_STIFFNESS``       overall lateral stiffness on rigid ground, ``k_l``
``[STRUCTURAL] LONGITUDINAL_STIFFNESS``  overall longitudinal stiffness, rim to ground, the
                               series ``1 / (1/k_bx + R^2/k_btheta + 1/k_cx)`` (belt
                               translation, belt rotation with lever arm ``R``, tread)
``[VERTICAL] VERTICAL_STIFFNESS``  overall vertical stiffness on rigid ground, the series
                               ``1 / (1/k_bz + 1/k_vr)``
``[VERTICAL] VERTICAL_DAMPING``    the series of dampers ``c_bz c_vr / (c_bz + c_vr)``
                               (the study's ``c_tot``, Eq. 6-7); 0 if either is 0
``[VERTICAL] FNOMIN``          the load of the operating condition (N)
``[OPERATING_CONDITIONS] INFLPRES, NOMPRES``  the pressure (Pa)
``[DIMENSION] UNLOADED_RADIUS`` ``R``; ``WIDTH``, ``RIM_RADIUS`` if given
=============================  ====================================================

Assumptions: the belt is rigid (one mode per direction); ``k_bx = k_bz`` (an axisymmetric
sidewall) when only ``FREQ_LONG`` is known; the yaw mode of MF-Swift is taken as the camber
mode of the rigid ring (rotation about the longitudinal axis, ``I_bx``); the lever arm of the
belt rotation in ``LONGITUDINAL_STIFFNESS`` is the unloaded radius. ``YAW_STIFFNESS`` has no
counterpart in the rigid-ring model and is written only when given.

``[RIGID_RING]``
    Every parameter field of :class:`~rigidring.params.InPlaneParams` and
    :class:`~rigidring.params.OutOfPlaneParams` (upper-case field name: ``K_BZ``, ``I_AX``,
    ``K_SOIL``...), exact SI values as ``repr`` floats; this holds the keys MF-Swift has no slot
    for (rim mass and inertias, ``k_cx``, ``k_k``, ``R_e``, ``a``, soil springs, slip and
    relaxation values) and repeats the ones it has, so that the round trip is exact. An absent
    ``K_SOIL`` / ``K_L_SOIL`` means rigid ground. On reading, every MF-Swift key present must
    equal, to ``1e-9`` relative, what the ``[RIGID_RING]`` values imply (else the file was
    edited in one place only: error naming the key's line); the exact values are used. A file without ``[RIGID_RING]`` (a foreign MF-Swift file) yields what
    the standard keys imply.

References
----------
Schmeitz, A.J.C., Besselink, I.J.M., Jansen, S.T.H. (2007). TNO MF-Swift. Vehicle System
Dynamics 45(S1), 121-137.
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., Ch. 9 (rigid-ring model).
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path

from ._io import atomic_write
from .errors import DataFileError
from .params import SYMBOLS, InPlaneParams, OperatingCondition, OutOfPlaneParams, \
    ParameterError, TireParams

__all__ = ["TirFile", "read_tir", "write_tir", "tir_text", "structural_values",
           "RIGID_RING_SECTION"]

RIGID_RING_SECTION = "RIGID_RING"
_UNITS = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg",
          "TIME": "second"}
_AGREE_RTOL = 1e-9
_IN_FIELDS = tuple(f.name for f in fields(InPlaneParams))
_OUT_FIELDS = tuple(f.name for f in fields(OutOfPlaneParams))
_ALL_FIELDS = tuple(dict.fromkeys(_IN_FIELDS + _OUT_FIELDS))
_OPTIONAL = ("k_soil", "k_l_soil")
_REQUIRED = {"INERTIA": ("BELT_MASS", "BELT_IXX", "BELT_IYY"),
             "STRUCTURAL": ("FREQ_LONG", "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP")}


def _key(name: str) -> str:
    return name.upper()


_FIELD_OF_KEY = {_key(n): n for n in _ALL_FIELDS}


# ------------------------------------------------------------------------- mapping
def _freq(k: float, m: float) -> float:
    return math.sqrt(k / m) / (2.0 * math.pi)


def _zeta(c: float, k: float, m: float) -> float:
    return c / (2.0 * math.sqrt(k * m))


def _series(*xs: float) -> float:
    return 1.0 / sum(1.0 / x for x in xs)


def structural_values(p: TireParams) -> dict[str, dict[str, float]]:
    """The MF-Swift keys implied by ``p``: ``{section: {KEY: SI value}}`` (see module doc)."""
    ip, op = p.in_plane, p.out_of_plane
    c_vert = (ip.c_bz * ip.c_vr / (ip.c_bz + ip.c_vr)) if ip.c_bz > 0 and ip.c_vr > 0 else 0.0
    return {
        "INERTIA": {"BELT_MASS": ip.m_b, "BELT_IXX": op.I_bx, "BELT_IYY": ip.I_by},
        "VERTICAL": {"VERTICAL_STIFFNESS": _series(ip.k_bz, ip.k_vr),
                     "VERTICAL_DAMPING": c_vert},
        "STRUCTURAL": {
            "LONGITUDINAL_STIFFNESS": _series(ip.k_bx, ip.k_btheta / ip.R**2,
                                              ip.k_cx),
            "LATERAL_STIFFNESS": op.k_l,
            "FREQ_LONG": _freq(ip.k_bz, ip.m_b),
            "FREQ_LAT": _freq(op.k_by, op.m_b),
            "FREQ_YAW": _freq(op.k_bgamma, op.I_bx),
            "FREQ_WINDUP": _freq(ip.k_btheta, ip.I_by),
            "DAMP_LONG": _zeta(ip.c_bz, ip.k_bz, ip.m_b),
            "DAMP_LAT": _zeta(op.c_by, op.k_by, op.m_b),
            "DAMP_YAW": _zeta(op.c_bgamma, op.k_bgamma, op.I_bx),
            "DAMP_WINDUP": _zeta(ip.c_btheta, ip.k_btheta, ip.I_by),
            "DAMP_RESIDUAL": ip.c_vr / ip.k_vr,
        },
    }


# (section, key) -> (symbols, function of them): what a rigid-ring set implies for each key
_IMPLIED = {
    ("INERTIA", "BELT_MASS"): (("m_b",), lambda m: m),
    ("INERTIA", "BELT_IXX"): (("I_bx",), lambda i: i),
    ("INERTIA", "BELT_IYY"): (("I_by",), lambda i: i),
    ("STRUCTURAL", "FREQ_LONG"): (("k_bz", "m_b"), _freq),
    ("STRUCTURAL", "FREQ_LAT"): (("k_by", "m_b"), _freq),
    ("STRUCTURAL", "FREQ_YAW"): (("k_bgamma", "I_bx"), _freq),
    ("STRUCTURAL", "FREQ_WINDUP"): (("k_btheta", "I_by"), _freq),
    ("STRUCTURAL", "DAMP_LONG"): (("c_bz", "k_bz", "m_b"), _zeta),
    ("STRUCTURAL", "DAMP_LAT"): (("c_by", "k_by", "m_b"), _zeta),
    ("STRUCTURAL", "DAMP_YAW"): (("c_bgamma", "k_bgamma", "I_bx"), _zeta),
    ("STRUCTURAL", "DAMP_WINDUP"): (("c_btheta", "k_btheta", "I_by"), _zeta),
    ("STRUCTURAL", "DAMP_RESIDUAL"): (("c_vr", "k_vr"), lambda c, k: c / k),
    ("STRUCTURAL", "LATERAL_STIFFNESS"): (("k_l",), lambda k: k),
    ("STRUCTURAL", "LONGITUDINAL_STIFFNESS"): (
        ("k_bx", "k_btheta", "R", "k_cx"), lambda kx, kt, r, kc: _series(kx, kt / r**2, kc)),
    ("VERTICAL", "VERTICAL_STIFFNESS"): (("k_bz", "k_vr"), lambda a, b: _series(a, b)),
    ("VERTICAL", "VERTICAL_DAMPING"): (
        ("c_bz", "c_vr"), lambda a, b: a * b / (a + b) if a > 0 and b > 0 else 0.0),
    ("DIMENSION", "UNLOADED_RADIUS"): (("R",), lambda r: r),
    ("VERTICAL", "FNOMIN"): (("load",), lambda x: x),
    ("OPERATING_CONDITIONS", "INFLPRES"): (("pressure",), lambda x: x),
}


# ------------------------------------------------------------------------- writing
def tir_text(p: TireParams, *, name: str = "rigid-ring tire", width_m: float | None = None,
             rim_radius_m: float | None = None, tyre_mass_kg: float | None = None,
             tyre_ixx_kg_m2: float | None = None, tyre_iyy_kg_m2: float | None = None,
             yaw_stiffness_N_m_per_rad: float | None = None, comment: str = "") -> str:
    """The ``.tir`` text of ``p`` (see :func:`write_tir`)."""
    if not isinstance(p, TireParams):
        raise TypeError(f"expected TireParams, got {type(p).__name__}")
    if p.condition is None:
        raise ParameterError("condition: a .tir file describes one operating condition; "
                             "TireParams.condition is None")
    ip, op, cond = p.in_plane, p.out_of_plane, p.condition
    sv = structural_values(p)
    out: list[str] = []

    def sec(title: str) -> None:
        out.append("$" + "-" * 70)
        out.append(f"[{title}]")

    def put(key: str, value, note: str = "") -> None:
        if isinstance(value, str):
            text = f"'{value}'"
        else:
            value = float(value)
            if not math.isfinite(value):
                raise ParameterError(f"{key}: value {value!r} is not finite")
            text = repr(value)
        out.append((f"{key:<24s}= {text:<24s}" + (f" $ {note}" if note else "")).rstrip())

    out.append(f"$ {name}: rigid-ring parameters at one operating condition, written by "
               "rigidring.tir (SI units)")
    for line in comment.splitlines():
        out.append(f"$ {line}")
    sec("MDI_HEADER")
    put("FILE_TYPE", "tir")
    put("FILE_VERSION", 3.0)
    put("FILE_FORMAT", "ASCII")
    sec("UNITS")
    for k, v in _UNITS.items():
        put(k, v)
    sec("MODEL")
    put("PROPERTY_FILE_FORMAT", "MF-SWIFT-STYLE RIGID-RING")
    put("TYRE_MODEL", "rigid ring (rigidring package)")
    sec("DIMENSION")
    put("UNLOADED_RADIUS", ip.R, "m, free tyre radius")
    if width_m is not None:
        put("WIDTH", width_m, "m, nominal section width")
    if rim_radius_m is not None:
        put("RIM_RADIUS", rim_radius_m, "m, nominal rim radius")
    sec("OPERATING_CONDITIONS")
    put("INFLPRES", cond.pressure, "Pa, inflation pressure")
    put("NOMPRES", cond.pressure, "Pa, nominal pressure")
    sec("INERTIA")
    put("MASS", ip.m_b if tyre_mass_kg is None else tyre_mass_kg, "kg, tyre mass")
    put("IXX", op.I_bx if tyre_ixx_kg_m2 is None else tyre_ixx_kg_m2,
        "kg m^2, tyre diametral inertia")
    put("IYY", ip.I_by if tyre_iyy_kg_m2 is None else tyre_iyy_kg_m2,
        "kg m^2, tyre polar inertia")
    put("BELT_MASS", sv["INERTIA"]["BELT_MASS"], "kg, m_b")
    put("BELT_IXX", sv["INERTIA"]["BELT_IXX"], "kg m^2, I_bx")
    put("BELT_IYY", sv["INERTIA"]["BELT_IYY"], "kg m^2, I_by")
    sec("VERTICAL")
    put("FNOMIN", cond.load, "N, vertical load of this condition")
    put("VERTICAL_STIFFNESS", sv["VERTICAL"]["VERTICAL_STIFFNESS"],
        "N/m, 1/(1/k_bz + 1/k_vr), rigid ground")
    put("VERTICAL_DAMPING", sv["VERTICAL"]["VERTICAL_DAMPING"],
        "N s/m, c_bz c_vr/(c_bz + c_vr)")
    sec("STRUCTURAL")
    st = sv["STRUCTURAL"]
    notes = {
        "LONGITUDINAL_STIFFNESS": "N/m, 1/(1/k_bx + R^2/k_btheta + 1/k_cx)",
        "LATERAL_STIFFNESS": "N/m, k_l on rigid ground",
        "FREQ_LONG": "Hz, sqrt(k_bz/m_b)/(2 pi), rim fixed, free of the ground",
        "FREQ_LAT": "Hz, sqrt(k_by/m_b)/(2 pi)",
        "FREQ_YAW": "Hz, sqrt(k_bgamma/I_bx)/(2 pi)",
        "FREQ_WINDUP": "Hz, sqrt(k_btheta/I_by)/(2 pi)",
        "DAMP_LONG": "-, c_bz/(2 sqrt(k_bz m_b))",
        "DAMP_LAT": "-, c_by/(2 sqrt(k_by m_b))",
        "DAMP_YAW": "-, c_bgamma/(2 sqrt(k_bgamma I_bx))",
        "DAMP_WINDUP": "-, c_btheta/(2 sqrt(k_btheta I_by))",
        "DAMP_RESIDUAL": "s, c_vr/k_vr",
    }
    for key, value in st.items():
        put(key, value, notes[key])
    if yaw_stiffness_N_m_per_rad is not None:
        put("YAW_STIFFNESS", yaw_stiffness_N_m_per_rad, "N m/rad, given by the writer")
    sec(RIGID_RING_SECTION)
    out.append("$ exact SI values of every rigid-ring field (upper-case field names)")
    values = {**ip.as_dict(), **op.as_dict()}
    for name in _ALL_FIELDS:
        v = values[name]
        if v is None:
            continue
        sym = SYMBOLS.get(name)
        put(_key(name), v, f"{sym.unit}, {sym.meaning}" if sym else "")
    put("LOAD", cond.load, "N")
    put("PRESSURE", cond.pressure, "Pa")
    put("SPEED", cond.speed, "m/s")
    return "\n".join(out) + "\n"


def write_tir(path, p: TireParams, **kwargs) -> Path:
    """Write ``p`` (with its operating condition) as a ``.tir`` file, atomically.

    Parameters
    ----------
    path : str or Path
    p : TireParams
        Must carry ``condition`` (load N, pressure Pa).
    name, width_m, rim_radius_m, tyre_mass_kg, tyre_ixx_kg_m2, tyre_iyy_kg_m2,
    yaw_stiffness_N_m_per_rad, comment
        Optional extra content (SI); see :func:`tir_text` and the module docstring.
    """
    path = Path(path)
    text = tir_text(p, **kwargs)
    return atomic_write(path, lambda fh: fh.write(text), newline="\n")


# ------------------------------------------------------------------------- reading
@dataclass(frozen=True)
class _Entry:
    text: str
    line: int


@dataclass(frozen=True)
class TirFile:
    """A parsed ``.tir`` file: ``sections[SECTION][KEY]`` holds the raw text and line."""

    path: str
    sections: dict = field(default_factory=dict)
    section_lines: dict = field(default_factory=dict)

    def has(self, section: str, key: str) -> bool:
        return key in self.sections.get(section, {})

    def _entry(self, section: str, key: str) -> _Entry:
        if section not in self.sections:
            raise DataFileError(self.path, f"missing section [{section}]")
        if key not in self.sections[section]:
            raise DataFileError(self.path, f"missing key {key} in section [{section}] "
                                f"(section starts at line {self.section_lines[section]})",
                                row=self.section_lines[section])
        return self.sections[section][key]

    def string(self, section: str, key: str) -> str:
        e = self._entry(section, key)
        return e.text.strip().strip("'\"")

    def number(self, section: str, key: str) -> float:
        """The value of ``KEY`` in ``[SECTION]`` as a finite float.

        Raises
        ------
        DataFileError
            On a missing section or key, or a value that is not a finite number, naming the
            file and line (``row`` is the line number).
        """
        e = self._entry(section, key)
        try:
            v = float(e.text)
        except ValueError:
            raise DataFileError(self.path, f"[{section}] {key}: expected a number, got "
                                f"{e.text!r}", row=e.line, column=key) from None
        if not math.isfinite(v):
            raise DataFileError(self.path, f"[{section}] {key}: value must be finite, got "
                                f"{e.text!r}", row=e.line, column=key)
        return v

    def line(self, section: str, key: str) -> int:
        return self._entry(section, key).line

    # ----------------------------------------------------------------- interpretation
    def standard_values(self) -> dict[str, float]:
        """The rigid-ring symbols implied by the MF-Swift keys alone (SI)."""
        out: dict[str, float] = {}
        two_pi = 2.0 * math.pi
        # The belt inertia and the four structural modes are what makes a file a rigid-ring
        # (MF-Swift) file: refuse one without them.
        for section, keys in _REQUIRED.items():
            for key in keys:
                self.number(section, key)
        if self.has("INERTIA", "BELT_MASS"):
            out["m_b"] = self.number("INERTIA", "BELT_MASS")
        if self.has("INERTIA", "BELT_IXX"):
            out["I_bx"] = self.number("INERTIA", "BELT_IXX")
        if self.has("INERTIA", "BELT_IYY"):
            out["I_by"] = self.number("INERTIA", "BELT_IYY")
        modes = (("FREQ_LONG", "DAMP_LONG", "m_b", ("k_bz", "k_bx"), ("c_bz", "c_bx")),
                 ("FREQ_LAT", "DAMP_LAT", "m_b", ("k_by",), ("c_by",)),
                 ("FREQ_YAW", "DAMP_YAW", "I_bx", ("k_bgamma",), ("c_bgamma",)),
                 ("FREQ_WINDUP", "DAMP_WINDUP", "I_by", ("k_btheta",), ("c_btheta",)))
        for fkey, dkey, inertia, ks, cs in modes:
            if not self.has("STRUCTURAL", fkey) or inertia not in out:
                continue
            k = out[inertia] * (two_pi * self.number("STRUCTURAL", fkey)) ** 2
            for s in ks:
                out[s] = k
            if self.has("STRUCTURAL", dkey):
                c = 2.0 * self.number("STRUCTURAL", dkey) * math.sqrt(k * out[inertia])
                for s in cs:
                    out[s] = c
        if self.has("VERTICAL", "VERTICAL_STIFFNESS") and "k_bz" in out:
            kv = self.number("VERTICAL", "VERTICAL_STIFFNESS")
            rest = 1.0 / kv - 1.0 / out["k_bz"]
            if rest <= 0:
                raise DataFileError(self.path, f"[VERTICAL] VERTICAL_STIFFNESS {kv!r} N/m is not "
                                    f"below the sidewall k_bz {out['k_bz']!r} N/m implied by "
                                    "FREQ_LONG: no residual spring k_vr can be in series",
                                    row=self.line("VERTICAL", "VERTICAL_STIFFNESS"),
                                    column="VERTICAL_STIFFNESS")
            out["k_vr"] = 1.0 / rest
            if self.has("STRUCTURAL", "DAMP_RESIDUAL"):
                out["c_vr"] = self.number("STRUCTURAL", "DAMP_RESIDUAL") * out["k_vr"]
        if self.has("STRUCTURAL", "LATERAL_STIFFNESS"):
            out["k_l"] = self.number("STRUCTURAL", "LATERAL_STIFFNESS")
        if self.has("DIMENSION", "UNLOADED_RADIUS"):
            out["R"] = self.number("DIMENSION", "UNLOADED_RADIUS")
        if (self.has("STRUCTURAL", "LONGITUDINAL_STIFFNESS")
                and all(s in out for s in ("k_bx", "k_btheta", "R"))):
            kx = self.number("STRUCTURAL", "LONGITUDINAL_STIFFNESS")
            rest = 1.0 / kx - 1.0 / out["k_bx"] - out["R"] ** 2 / out["k_btheta"]
            if rest > 0:
                out["k_cx"] = 1.0 / rest
        return out

    def rigid_ring(self) -> dict[str, float]:
        """Flat ``{symbol: SI value}`` of every rigid-ring parameter the file holds.

        Values of ``[RIGID_RING]`` are used where present, after checking that they agree
        with the MF-Swift keys (see the module docstring); the rest come from the standard
        keys. Includes ``load`` (N) and ``pressure`` (Pa) when present.

        Raises
        ------
        DataFileError
            If ``[RIGID_RING]`` and the standard keys disagree, naming both lines.
        """
        self._check_units()
        std = self.standard_values()
        exact: dict[str, float] = {}
        rr = self.sections.get(RIGID_RING_SECTION, {})
        for key in rr:
            if key in _FIELD_OF_KEY:
                exact[_FIELD_OF_KEY[key]] = self.number(RIGID_RING_SECTION, key)
            elif key in ("LOAD", "PRESSURE", "SPEED"):
                exact[key.lower()] = self.number(RIGID_RING_SECTION, key)
            else:
                raise DataFileError(self.path, f"[{RIGID_RING_SECTION}] unknown key {key}; known: "
                                    f"{sorted(_FIELD_OF_KEY)} and LOAD, PRESSURE, SPEED",
                                    row=rr[key].line, column=key)
        out = {**std, **exact}
        if exact:
            self._check_agreement(out, rr)
        if "load" not in out and self.has("VERTICAL", "FNOMIN"):
            out["load"] = self.number("VERTICAL", "FNOMIN")
        if "pressure" not in out and self.has("OPERATING_CONDITIONS", "INFLPRES"):
            out["pressure"] = self.number("OPERATING_CONDITIONS", "INFLPRES")
        return out

    def _check_agreement(self, v: dict, rr: dict) -> None:
        """Every MF-Swift key present must equal what the [RIGID_RING] values imply."""
        for (section, key), (symbols, fn) in _IMPLIED.items():
            if not self.has(section, key) or not all(s in v and v[s] is not None
                                                     for s in symbols):
                continue
            want = fn(*(v[s] for s in symbols))
            got = self.number(section, key)
            if abs(got - want) > _AGREE_RTOL * max(abs(got), abs(want)):
                used = ", ".join(f"{_key(s)} (line {rr[_key(s)].line})" if _key(s) in rr
                                 else s for s in symbols)
                raise DataFileError(
                    self.path, f"[{section}] {key} = {got!r} disagrees with {want!r} implied "
                    f"by [{RIGID_RING_SECTION}] {used}; the file was edited in one place only",
                    row=self.line(section, key), column=key)

    def _check_units(self) -> None:
        units = self.sections.get("UNITS", {})
        for key, want in _UNITS.items():
            if key in units:
                got = units[key].text.strip().strip("'\"").lower()
                if got != want:
                    raise DataFileError(self.path, f"[UNITS] {key} = {got!r}: only SI files are "
                                        f"read (expected {want!r})", row=units[key].line,
                                        column=key)

    def params(self) -> TireParams:
        """:class:`TireParams` from the file (needs every required field).

        Raises
        ------
        ParameterError
            Naming the fields the file does not give (a foreign MF-Swift file lacks the rim
            and tread values) or an invalid value.
        """
        v = self.rigid_ring()
        need = [f.name for f in fields(InPlaneParams) + fields(OutOfPlaneParams)
                if f.default is MISSING and f.name not in v]
        if need:
            raise ParameterError(f"{sorted(set(need))}: not given by {self.path} (a file "
                                 f"without [{RIGID_RING_SECTION}] lacks them)")
        ip = InPlaneParams(**{k: v.get(k) for k in _IN_FIELDS if k in v or k in _OPTIONAL})
        op = OutOfPlaneParams(**{k: v.get(k) for k in _OUT_FIELDS if k in v or k in _OPTIONAL})
        cond = None
        if "load" in v and "pressure" in v:
            cond = OperatingCondition(v["load"], v["pressure"], v.get("speed", 0.0))
        return TireParams(ip, op, cond)


def read_tir(path) -> TirFile:
    """Parse a ``.tir`` file.

    Raises
    ------
    DataFileError
        Naming file and line, on: a key outside any section, a line that is neither a section,
        a ``KEY = value`` pair nor a comment, a duplicate key in a section, a duplicate
        section, or an empty file.
    """
    path = Path(path)
    with open(path, encoding="utf-8-sig") as fh:
        lines = fh.read().splitlines()
    sections: dict[str, dict[str, _Entry]] = {}
    starts: dict[str, int] = {}
    current = None
    for n, raw in enumerate(lines, start=1):
        text = _strip_comment(raw).strip()
        if not text:
            continue
        if text.startswith("["):
            if not text.endswith("]") or len(text) < 3:
                raise DataFileError(path, f"malformed section header {raw.strip()!r}", row=n)
            current = text[1:-1].strip().upper()
            if current in sections:
                raise DataFileError(path, f"duplicate section [{current}] (first at line "
                                    f"{starts[current]})", row=n)
            sections[current] = {}
            starts[current] = n
            continue
        if "=" not in text:
            raise DataFileError(path, f"expected 'KEY = value', got {raw.strip()!r}", row=n)
        if current is None:
            raise DataFileError(path, "key before any [SECTION] header", row=n)
        key, value = (s.strip() for s in text.split("=", 1))
        key = key.upper()
        if not key or not value:
            raise DataFileError(path, f"expected 'KEY = value', got {raw.strip()!r}", row=n)
        if key in sections[current]:
            raise DataFileError(path, f"duplicate key {key} in [{current}] (first at line "
                                f"{sections[current][key].line})", row=n, column=key)
        sections[current][key] = _Entry(value, n)
    if not sections:
        raise DataFileError(path, "no [SECTION] found: not a tyre property file", row=1)
    return TirFile(str(path), sections, starts)


def _strip_comment(line: str) -> str:
    """Drop a ``$`` or ``!`` comment that is not inside quotes."""
    quote = None
    for i, ch in enumerate(line):
        if ch in "'\"":
            quote = None if quote == ch else (ch if quote is None else quote)
        elif ch in "$!" and quote is None:
            return line[:i]
    return line

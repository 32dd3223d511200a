"""TYDEX (``.tdx``) export and import of test records, so that rig measurements feed ``identify``.

A TYDEX file (format release 1.3, Unrau and Zamow 1997) is plain text in sections::

    **HEADER           keyword (cols 1-10), description (11-40), value (51-80):
                       RELEASE, MEASID, SUPPLIER, DATE, CLCKTIME
    **COMMENTS         free text
    **CONSTANTS        keyword, description, unit (41-50), value (51-80): test constants
                       (FZW wheel load, INFLPRES inflation pressure, LONGVEL speed, ...)
    **MEASURCHANNELS   name (1-10), description (11-40), unit (41-50), conversion factor
                       (51-60), measurement offset (61-70), physical offset (71-80)
    **MEASURDATA       one row per sample, one number per channel, whitespace separated
    **END

Mapping to :class:`rigidring.records.Record`
--------------------------------------------
* Channels: TYDEX standard names where the record column has one (:data:`STANDARD_CHANNELS`:
  ``t`` <-> ``RUNTIME``, ``fx`` <-> ``FXW``, ``fz`` <-> ``FZW``, ``alpha`` <-> ``SLIPANGL``, ...);
  any other column is written under its base name in capitals, cut to 8 characters (numbered
  if two clash; the full name is kept in the ``rigidring-record`` comment). Reading maps the standard names back, other names to lower case, or
  as the ``channels=`` argument says (``{"DEFL": "deflection"}``).
* Units: written as printed spellings (``N``, ``N.m``, ``m/s``, ``rad``, ``-``); read with
  :func:`rigidring.units.unit` (``mm``, ``kN``, ``deg``, ``km/h``, ``kPa`` ... accepted), each
  value ``raw * factor`` converted to SI. Non-zero offsets are refused (their convention
  differs between tools: apply them before import).
* Condition: ``FZW``, ``INFLPRES``, ``LONGVEL`` constants <-> ``load_N``, ``pressure_Pa``,
  ``speed_m_per_s``.
* What TYDEX has no place for (record kind, rig settings, source, column descriptions) is kept
  in ``**COMMENTS`` lines starting ``rigidring-record:`` (JSON, split over lines); a file from
  another tool has none, and ``kind=`` then names the test.

Errors (:class:`TydexError`, a :class:`~rigidring.errors.DataFileError`) name the file and the
line number (1-based) with the expected form.

References
----------
Unrau, H.-J., Zamow, J. (1997). TYDEX-Format: Description and Reference Manual, Release 1.3.
Initiated by the International Tyre Working Group.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from ._io import atomic_write
from .errors import DataFileError
from .records import Record, RecordError
from .units import UnitError, unit

__all__ = ["TydexError", "write_tdx", "read_tdx", "STANDARD_CHANNELS", "TYDEX_RELEASE"]

TYDEX_RELEASE = "1.3"

#: record base name -> (TYDEX channel name, description)
STANDARD_CHANNELS = {
    "t": ("RUNTIME", "Running time"),
    "fx": ("FXW", "Longitudinal force, W-axis"),
    "fy": ("FYW", "Lateral force, W-axis"),
    "fz": ("FZW", "Vertical force, W-axis"),
    "mx": ("MXW", "Overturning moment, W-axis"),
    "my": ("MYW", "Rolling resistance moment"),
    "mz": ("MZW", "Aligning moment, W-axis"),
    "alpha": ("SLIPANGL", "Slip angle"),
    "gamma": ("INCLANGL", "Inclination angle"),
    "kappa": ("LONGSLIP", "Longitudinal slip"),
    "v": ("LONGVEL", "Longitudinal velocity"),
    "omega": ("ROTSPEED", "Wheel rotational speed"),
}
_FROM_STANDARD = {v[0]: k for k, v in STANDARD_CHANNELS.items()}
# condition key (SI) -> (TYDEX constant, description)
_CONDITION = {"load_N": ("FZW", "Wheel load"), "pressure_Pa": ("INFLPRES", "Inflation pressure"),
              "speed_m_per_s": ("LONGVEL", "Longitudinal velocity")}
_SECTIONS = ("**HEADER", "**COMMENTS", "**CONSTANTS", "**MEASURCHANNELS", "**MEASURDATA",
             "**END")
_META = "rigidring-record:"


class TydexError(DataFileError):
    """A malformed TYDEX file, or a record that cannot be written as one."""

    def __init__(self, path, message: str, *, line: int | None = None):
        self.line = line
        super().__init__(path, message if line is None else f"line {line}: {message}")


def _printed(token: str) -> str:
    u = unit(token)
    return next((p for p in u.printed if p and " " not in p), u.token)


def _field(text: str, width: int) -> str:
    return f"{text:<{width}.{width}s}"


def _line(name: str, desc: str, unit_text: str, *values: str) -> str:
    s = _field(name, 10) + _field(desc, 30) + _field(unit_text, 10)
    return (s + "".join(f"{v:<10s}" if len(v) <= 10 else " " + v for v in values)).rstrip()


def write_tdx(path, record: Record, *, measid: str | None = None,
              supplier: str = "rigidring", dated: bool = True) -> Path:
    """Write ``record`` as a TYDEX 1.3 file (atomically: temporary file, then rename).

    ``dated=False`` leaves out the DATE and CLCKTIME header lines, so that the same record
    always gives the same bytes (campaign outputs are compared byte for byte).

    Values are written in SI (factor 1, offsets 0) with ``repr`` precision, so that
    :func:`read_tdx` returns the same record.

    Raises
    ------
    TydexError
        Two columns mapping to one standard channel.
    """
    path = Path(path)
    if not isinstance(record, Record):
        raise TypeError(f"expected a Record, got {type(record).__name__}")
    names, seen = {}, {}
    for base in record.columns:
        if base in STANDARD_CHANNELS:
            ch = STANDARD_CHANNELS[base][0]
        else:
            # at most 8 characters; a longer name is cut (and numbered if that clashes), the
            # full name travels in the rigidring-record comment
            ch = "".join(c for c in base.upper() if c.isalnum() or c == "_")[:8] or "CH"
            n = 1
            while ch in seen:
                n += 1
                ch = f"{ch[:8 - len(str(n))]}{n}"
        if ch in seen:
            raise TydexError(path, f"columns {seen[ch]!r} and {base!r} both map to channel {ch}")
        seen[ch] = base
        names[base] = ch
    if any(u == "" for u in record.units.values()):
        raise TydexError(path, "columns without a unit cannot be written")
    desc = record.meta.get("columns", {})
    meta = {"kind": record.kind, "rig": record.rig, "source": record.meta.get("source", ""),
            "columns": {ch: [b, str(desc.get(b, ""))] for b, ch in names.items()},
            "condition": {k: v for k, v in record.condition.items() if k not in _CONDITION}}
    meta_text = json.dumps(meta, sort_keys=True, separators=(",", ":"), allow_nan=False)
    now = time.gmtime()
    lines = ["**HEADER",
             _line("RELEASE", "Release of TYDEX-Format", "", TYDEX_RELEASE),
             _line("MEASID", "Measurement ID", "", measid or record.kind),
             _line("SUPPLIER", "Data supplier", "", supplier)]
    if dated:
        lines += [_line("DATE", "Date", "", time.strftime("%d-%m-%Y", now)),
                  _line("CLCKTIME", "Clock time", "", time.strftime("%H:%M:%S", now))]
    lines += ["**COMMENTS",
             f"Test record '{record.kind}' written by rigidring.tydex (values in SI)."]
    for i in range(0, len(meta_text), 60):
        lines.append(f"{_META} {meta_text[i:i + 60]}")
    lines.append("**CONSTANTS")
    for key, (ch, what) in _CONDITION.items():
        if key in record.condition:
            tok = key.split("_", 1)[1]
            lines.append(_line(ch, what, _printed(tok), repr(float(record.condition[key]))))
    lines.append("**MEASURCHANNELS")
    for base, ch in names.items():
        desc = STANDARD_CHANNELS[base][1] if base in STANDARD_CHANNELS else \
            str(record.meta.get("columns", {}).get(base, base))
        lines.append(_line(ch, desc, _printed(record.units[base]), "1", "0", "0"))
    lines.append("**MEASURDATA")
    data = np.column_stack(list(record.columns.values()))
    lines.extend(" ".join(repr(float(v)) for v in row) for row in data)
    lines.append("**END")
    text = "\n".join(lines) + "\n"
    return atomic_write(path, lambda fh: fh.write(text), encoding="ascii", errors="replace",
                        newline="\n")


def _split_channel(path, no: int, line: str):
    """(name, description, unit, numbers) of a MEASURCHANNELS or CONSTANTS line."""
    head = line[:10].strip()
    if len(line) > 50 and head and " " not in head and line[40:50].strip() \
            and all(_is_number(v) for v in line[50:].split()):
        # fixed columns: name 1-10, description 11-40, unit 41-50, values from 51
        name, desc, u = head, line[10:40].strip(), line[40:50].strip()
        nums = [float(v) for v in line[50:].split()]
    else:
        # free format: NAME description... unit value(s)
        tokens = line.split()
        nums = []
        while len(tokens) > 2 and _is_number(tokens[-1]):
            nums.insert(0, float(tokens.pop()))
        if len(tokens) < 2:
            raise TydexError(path, f"expected 'NAME description unit value(s)', got {line!r}",
                             line=no)
        name, u, desc = tokens[0], tokens[-1], " ".join(tokens[1:-1])
    if not nums:
        raise TydexError(path, f"{name}: no numeric value after the unit", line=no)
    try:
        u_obj = unit(u if u else "-")
    except UnitError:
        raise TydexError(path, f"{name}: unknown unit {u!r} (expected e.g. s, N, N.m, m, mm, "
                         "rad, deg, m/s, km/h, Pa, kPa, '-')", line=no) from None
    return name, desc, u_obj, nums


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def read_tdx(path, *, kind: str | None = None, channels: dict | None = None) -> Record:
    """Read a TYDEX file as a :class:`~rigidring.records.Record` (SI).

    Parameters
    ----------
    path : str or Path
    kind : str, optional
        Record kind (``free_decay``, ``slip_sweep``, ...); default the one stored by
        :func:`write_tdx`, else ``"unknown"``.
    channels : dict, optional
        TYDEX channel name -> record base name, for non-standard names (``{"DEFL":
        "deflection"}``); overrides the defaults.

    Raises
    ------
    TydexError
        A missing or misplaced section, a malformed channel or constant line, an unknown unit,
        a non-zero offset, a data row with the wrong number of values or a non-number, no
        time channel (``RUNTIME``), time not increasing; naming the line.
    """
    path = Path(path)
    try:
        raw = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise TydexError(path, f"cannot read: {exc}") from None
    sections: dict[str, list[tuple[int, str]]] = {}
    order = []
    current = None
    for no, line in enumerate(raw, start=1):
        s = line.strip()
        if s.startswith("**"):
            name = s.split()[0].upper()
            if name in sections:
                raise TydexError(path, f"section {name} appears twice", line=no)
            sections[name] = []
            order.append((name, no))
            current = name
            if name == "**END":
                break
            continue
        if current is None:
            if s:
                raise TydexError(path, f"text before **HEADER: {s[:40]!r}", line=no)
            continue
        if s and not s.startswith("!"):
            sections[current].append((no, line.rstrip()))
    for need in ("**HEADER", "**MEASURCHANNELS", "**MEASURDATA", "**END"):
        if need not in sections:
            raise TydexError(path, f"missing section {need} (a TYDEX file has "
                             f"{', '.join(_SECTIONS)})", line=len(raw))
    known_order = [n for n, _ in order if n in _SECTIONS]
    if known_order != sorted(known_order, key=_SECTIONS.index):
        no = next(n for (nm, n) in order if nm == "**MEASURDATA")
        raise TydexError(path, f"sections out of order: {', '.join(known_order)}", line=no)
    # rigidring metadata
    meta_text = "".join(l.strip()[len(_META):].strip() for _, l in sections.get("**COMMENTS", [])
                        if l.strip().startswith(_META))
    meta = {}
    if meta_text:
        try:
            meta = json.loads(meta_text)
        except json.JSONDecodeError as exc:
            no = next(n for n, l in sections["**COMMENTS"] if l.strip().startswith(_META))
            raise TydexError(path, f"{_META} comment lines are not valid JSON ({exc})",
                             line=no) from None
    condition = dict(meta.get("condition", {}))
    by_constant = {v[0]: k for k, v in _CONDITION.items()}
    for no, line in sections.get("**CONSTANTS", []):
        name, _, u, nums = _split_channel(path, no, line)
        if name in by_constant:
            key = by_constant[name]
            if u.si != key.split("_", 1)[1]:
                raise TydexError(path, f"constant {name} in {u.token!r}, expected a unit of "
                                 f"{key.split('_', 1)[1]}", line=no)
            condition[key] = nums[0] * u.factor
    names = dict(_FROM_STANDARD)
    names.update({k: b for k, (b, _) in meta.get("columns", {}).items()})
    names.update(channels or {})
    chans = []
    for no, line in sections["**MEASURCHANNELS"]:
        name, desc, u, nums = _split_channel(path, no, line)
        factor = nums[0]
        offsets = nums[1:]
        if any(o != 0 for o in offsets):
            raise TydexError(path, f"channel {name}: non-zero offsets {offsets} are not "
                             "supported (apply them to the data before import)", line=no)
        if not (math.isfinite(factor) and factor != 0):
            raise TydexError(path, f"channel {name}: conversion factor must be a finite "
                             f"non-zero number, got {factor!r}", line=no)
        base = names.get(name, name.lower())
        if any(c[0] == base for c in chans):
            raise TydexError(path, f"channel {name}: record column {base!r} given twice", line=no)
        chans.append((base, desc, u, factor, no))
    if not chans:
        raise TydexError(path, "no channels in **MEASURCHANNELS",
                         line=next(n for nm, n in order if nm == "**MEASURCHANNELS"))
    if "t" not in [c[0] for c in chans]:
        raise TydexError(path, "no time channel: expected RUNTIME (s) in **MEASURCHANNELS",
                         line=chans[0][4])
    rows = sections["**MEASURDATA"]
    if not rows:
        raise TydexError(path, "no data rows in **MEASURDATA",
                         line=next(n for nm, n in order if nm == "**MEASURDATA"))
    data = np.empty((len(rows), len(chans)))
    for i, (no, line) in enumerate(rows):
        vals = line.split()
        if len(vals) != len(chans):
            raise TydexError(path, f"{len(vals)} values, expected {len(chans)} (one per "
                             "channel)", line=no)
        for j, v in enumerate(vals):
            try:
                x = float(v)
            except ValueError:
                raise TydexError(path, f"channel {chans[j][0]!r}: expected a number, got "
                                 f"{v!r}", line=no) from None
            if not math.isfinite(x):
                raise TydexError(path, f"channel {chans[j][0]!r}: value must be finite, got "
                                 f"{v!r}", line=no)
            data[i, j] = x
    order_t = [c[0] for c in chans].index("t")
    idx = [order_t] + [j for j in range(len(chans)) if j != order_t]
    cols, units, desc = {}, {}, {}
    for j in idx:
        base, d, u, factor, _ = chans[j]
        cols[base] = data[:, j] * factor * u.factor
        units[base] = u.si
        desc[base] = d
    for b, d in meta.get("columns", {}).values():
        if b in desc:
            desc[b] = d
    bad = np.flatnonzero(np.diff(cols["t"]) <= 0)
    if bad.size:
        raise TydexError(path, "time (RUNTIME) must be strictly increasing", line=rows[int(
            bad[0]) + 1][0])
    try:
        return Record(kind or meta.get("kind", "unknown"), cols, units, condition,
                      dict(meta.get("rig", {})),
                      {"source": meta.get("source", f"TYDEX file {path.name}"), "columns": desc,
                       "path": str(path)})
    except RecordError as exc:
        raise TydexError(path, str(exc)) from None

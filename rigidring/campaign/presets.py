"""Presets: which virtual tests a campaign runs, with which rig settings, identified how.

A preset is data: a JSON file ``rigidring/campaign/presets/<name>.json`` (or any path given
to :func:`load_preset`). Adding a preset is adding a file. Format ``rigidring-preset/1``::

    {"format": "rigidring-preset/1", "name": "rigid-ring-smoke", "description": "...",
     "loads_N": [3000.0, 6000.0, 9000.0], "pressures_Pa": [103000.0, 193000.0, 275000.0],
     "seed": 2020,
     "masses": "rigidring.campaign.smoke:masses",
     "derive": {"variant": "consistent", "rotational_stiffness": "static"},
     "tests": [
       {"kind": "rotational_step_release", "ground": "rigid",
        "simulate": "rigidring.campaign.smoke:rotational_step_release",
        "rig": {"moment_N_m": 1000.0, "dt_s": 1e-4, ...},
        "identify": "identify.procedures:from_record",
        "identify_masses": {"inertia_kg_m2": "I_by"},
        "outputs": {"k_btheta": "k_btheta", "zeta": "zeta_btheta", "omega_n": "omega_n_btheta"}},
       ...]}

``loads_N`` and ``pressures_Pa`` are the default grid. ``masses`` names a function
``(tire, load_N, pressure_Pa) -> {key of identify.derive.MASSES: SI value}``; an optional
``masses_rig`` object is passed to it as keyword ``rig`` (e.g. the FE mesh whose masses the
derivation must use: ``fe_backend.rigs.campaign:masses``). Per test:
``ground`` is ``"rigid"`` or ``"soil"`` (a soil test's store key includes the soil);
``simulate`` and ``identify`` are dotted names (see :mod:`rigidring.campaign.tasks`); ``rig``
entries carry units in their keys and enter the store key; ``identify_masses`` passes
``masses[value]`` to the identifying function as keyword ``key``; ``outputs`` maps the
identified symbols to the inputs of :func:`identify.derive.derive_tables`, or to
``"report:<name>"`` for a value that is identified and reported (``tables/identified.csv|json``,
column ``<name>_<SI unit>``) but not derived, e.g. a soil's Bekker parameters, or ``k_tot``
in a preset without the vertical-mode test that its derivation needs.

Optional per test: ``identify_options`` (keyword settings of the identifying function, e.g.
``{"load_window_fraction": [0.2, 1.0]}``; they enter the identification's store key) and
``varies_with``, the operating-condition components the test depends on: a subset of
``["load", "pressure"]``, default both. A belt step release with the tire in the air depends
on the pressure only (``["pressure"]``), a soil-only test on neither (``[]``): such a test runs
once per distinct value of what it depends on (its task condition has ``load_N = 0`` or
``pressure_Pa = 0`` for "not applicable") and its result serves every condition of the grid.

Optional per test: ``only_at``, a list of conditions ``[{"load_N": ..., "pressure_Pa": ...}]``
(N, Pa): the test runs only at those conditions of the campaign's grid (none if the grid has
none of them), e.g. an expensive coupled test at the middle condition of a cheap preset. Its
outputs then exist at those conditions only, so map them to ``"report:<name>"`` (a derived
table keeps only the columns every condition has).

Optional per test: ``cost_s``, the expected compute time (s, one core) of one of its tasks.
It only orders the submission (the most expensive tasks first, so that a long task does not
start last and leave the other workers idle at the end); it is not part of any store key and
results do not depend on it. Default 0 (preset order).

Optional ``pending``: tests the preset is meant to have whose simulator does not exist yet,
``[{"kind": ..., "ground": ..., "simulate": "<dotted name to come>", "reason": "..."}]``. They
are never run or faked: the campaign definition and the report list them as not available.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import DataFileError

__all__ = ["PRESET_FORMAT", "Preset", "TestSpec", "load_preset", "preset_names", "PRESET_DIR"]

PRESET_FORMAT = "rigidring-preset/1"
PRESET_DIR = Path(__file__).with_name("presets")
_DOTTED = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")
_KIND = re.compile(r"^[a-z0-9_]+$")


@dataclass(frozen=True)
class TestSpec:
    """One virtual test of a preset (see the module docstring)."""

    kind: str
    ground: str
    simulate: str
    rig: dict
    identify: str
    identify_masses: dict
    outputs: dict
    identify_options: dict = field(default_factory=dict)
    varies_with: tuple = ("load", "pressure")
    only_at: tuple = ()
    cost_s: float = 0.0

    def runs_at(self, load_N: float, pressure_Pa: float) -> bool:
        """Whether the test runs at this condition of the grid (see ``only_at``)."""
        return not self.only_at or (float(load_N), float(pressure_Pa)) in self.only_at


@dataclass(frozen=True)
class Preset:
    """A campaign preset: its tests, default grid, masses and derivation settings."""

    name: str
    description: str
    loads_N: tuple
    pressures_Pa: tuple
    seed: int
    masses: str
    derive: dict
    tests: tuple
    path: str
    pending: tuple = ()
    masses_rig: dict | None = None

    def as_dict(self) -> dict:
        return {"format": PRESET_FORMAT, "name": self.name, "description": self.description,
                "loads_N": list(self.loads_N), "pressures_Pa": list(self.pressures_Pa),
                "seed": self.seed, "masses": self.masses, "derive": dict(self.derive),
                "tests": [_test_dict(t) for t in self.tests],
                "pending": [dict(p) for p in self.pending],
                **({"masses_rig": dict(self.masses_rig)} if self.masses_rig is not None else {})}


def _test_dict(t: TestSpec) -> dict:
    d = {**t.__dict__, "varies_with": list(t.varies_with)}
    d.pop("only_at")
    if not t.cost_s:
        d.pop("cost_s")
    if t.only_at:
        d["only_at"] = [{"load_N": a, "pressure_Pa": b} for a, b in t.only_at]
    return d


def preset_names() -> list[str]:
    """Names of the presets shipped with the package."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.json"))


def _grid(path, doc, key, unit):
    vals = doc.get(key)
    if not isinstance(vals, list) or not vals or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0
            for v in vals):
        raise DataFileError(path, f"{key!r} must be a non-empty list of positive numbers ({unit})",
                            column=key)
    return tuple(float(v) for v in vals)


def load_preset(name_or_path) -> Preset:
    """Read a preset by shipped name (:func:`preset_names`) or from a JSON file path.

    Raises
    ------
    DataFileError
        Unknown name, not JSON, wrong format, or a malformed entry (naming the test index and
        the key, with the expected form).
    """
    p = Path(str(name_or_path))
    if not (p.suffix == ".json" and p.is_file()):
        p = PRESET_DIR / f"{name_or_path}.json"
        if not p.is_file():
            raise DataFileError(str(name_or_path), f"unknown preset; shipped presets: "
                                f"{', '.join(preset_names())} (or give a path to a "
                                f"{PRESET_FORMAT} JSON file)")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise DataFileError(p, f"not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != PRESET_FORMAT:
        raise DataFileError(p, f"expected an object with \"format\": {PRESET_FORMAT!r}",
                            column="format")
    for key in ("name", "masses"):
        if not isinstance(doc.get(key), str) or not doc[key]:
            raise DataFileError(p, f"{key!r} must be a non-empty string", column=key)
    if not _DOTTED.match(doc["masses"]):
        raise DataFileError(p, "'masses' must be a dotted name 'package.module:function'",
                            column="masses")
    tests = doc.get("tests")
    if not isinstance(tests, list) or not tests:
        raise DataFileError(p, "'tests' must be a non-empty list of test objects", column="tests")
    specs = []
    seen = set()
    for i, t in enumerate(tests):
        where = f"tests[{i}]"
        if not isinstance(t, dict):
            raise DataFileError(p, f"{where}: expected an object", column=where)
        kind = t.get("kind")
        if not isinstance(kind, str) or not _KIND.match(kind):
            raise DataFileError(p, f"{where}.kind: expected a name [a-z0-9_]+, got {kind!r}",
                                column=f"{where}.kind")
        if kind in seen:
            raise DataFileError(p, f"{where}: kind {kind!r} appears twice", column=f"{where}.kind")
        seen.add(kind)
        if t.get("ground") not in ("rigid", "soil"):
            raise DataFileError(p, f"{where}.ground: expected 'rigid' or 'soil', got "
                                f"{t.get('ground')!r}", column=f"{where}.ground")
        for key in ("simulate", "identify"):
            if not isinstance(t.get(key), str) or not _DOTTED.match(t[key]):
                raise DataFileError(p, f"{where}.{key}: expected a dotted name "
                                    f"'package.module:function', got {t.get(key)!r}",
                                    column=f"{where}.{key}")
        for key in ("rig", "identify_masses", "outputs", "identify_options"):
            if not isinstance(t.get(key, {}), dict):
                raise DataFileError(p, f"{where}.{key}: expected an object", column=f"{where}.{key}")
        if not t.get("outputs"):
            raise DataFileError(p, f"{where}.outputs: map at least one identified symbol to a "
                                "derive_tables input", column=f"{where}.outputs")
        varies = t.get("varies_with", ["load", "pressure"])
        if not isinstance(varies, list) or not set(varies) <= {"load", "pressure"} or len(
                set(varies)) != len(varies):
            raise DataFileError(p, f"{where}.varies_with: expected a list of distinct names from "
                                f"['load', 'pressure'], got {varies!r}",
                                column=f"{where}.varies_with")
        only = t.get("only_at", [])
        ok = isinstance(only, list) and all(
            isinstance(c, dict) and set(c) == {"load_N", "pressure_Pa"} and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                and v > 0 for v in c.values()) for c in only)
        if not ok:
            raise DataFileError(p, f"{where}.only_at: expected a list of conditions "
                                "{\"load_N\": N, \"pressure_Pa\": Pa} (positive numbers), got "
                                f"{only!r}", column=f"{where}.only_at")
        cost = t.get("cost_s", 0.0)
        if isinstance(cost, bool) or not isinstance(cost, (int, float)) or not (
                math.isfinite(cost) and cost >= 0):
            raise DataFileError(p, f"{where}.cost_s: expected the expected compute time of one "
                                f"task in seconds (a number >= 0), got {cost!r}",
                                column=f"{where}.cost_s")
        specs.append(TestSpec(kind, t["ground"], t["simulate"], dict(t.get("rig", {})),
                              t["identify"], dict(t.get("identify_masses", {})),
                              dict(t["outputs"]), dict(t.get("identify_options", {})),
                              tuple(v for v in ("load", "pressure") if v in varies),
                              tuple((float(c["load_N"]), float(c["pressure_Pa"]))
                                    for c in only), float(cost)))
    pending = doc.get("pending", [])
    if not isinstance(pending, list):
        raise DataFileError(p, "'pending' must be a list of objects", column="pending")
    for i, t in enumerate(pending):
        where = f"pending[{i}]"
        if not isinstance(t, dict):
            raise DataFileError(p, f"{where}: expected an object", column=where)
        for key in ("kind", "ground", "simulate", "reason"):
            if not isinstance(t.get(key), str) or not t[key]:
                raise DataFileError(p, f"{where}.{key}: expected a non-empty string",
                                    column=f"{where}.{key}")
        if t["kind"] in seen:
            raise DataFileError(p, f"{where}: kind {t['kind']!r} is also a test",
                                column=f"{where}.kind")
    masses_rig = doc.get("masses_rig")
    if masses_rig is not None and not isinstance(masses_rig, dict):
        raise DataFileError(p, "'masses_rig' must be an object (passed to the masses function "
                            "as keyword rig)", column="masses_rig")
    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise DataFileError(p, f"'seed' must be an integer, got {seed!r}", column="seed")
    return Preset(doc["name"], str(doc.get("description", "")),
                  _grid(p, doc, "loads_N", "N"), _grid(p, doc, "pressures_Pa", "Pa"), seed,
                  doc["masses"], dict(doc.get("derive", {})), tuple(specs), str(p),
                  tuple(dict(t) for t in pending),
                  dict(masses_rig) if masses_rig is not None else None)

"""Campaign task functions running the coupled tire-soil rigs (:mod:`rigidring.campaign.tasks`
signature: ``task`` with ``tire``, ``soil``, ``condition`` (``load_N``, ``pressure_Pa``) and
``rig`` settings with units in their keys; each returns the rig's
:class:`rigidring.records.Record` with the task's condition).

Named in a preset by dotted name, e.g. ``"fe_backend.coupling.campaign:soil_vertical_stiffness"``.

``rig`` keys: the mesh keys of :mod:`fe_backend.rigs.campaign` (``mesh``, ``n_theta_1``,
``n_section_1``, ``n_rubber_1``, ``n_lug_1``, ``lug_count_1``), ``bed`` (a preset name of
:data:`fe_backend.coupling.BED_PRESETS`, default ``coarse``; ``stress`` for the stress rig,
the rig's own 0.72 m wide bed for the cornering rig) or
the bed fields ``bed_length_m``, ``bed_width_m``, ``bed_depth_m``, ``bed_spacing_m``,
``bed_settle_s`` (overriding the preset's), and every field of the rig's dataclass with its
unit suffix (``friction_angle_deg``, ``speed_m_per_s``, ``passes_1``, ``target_dt_s``, ...).
The tire kernels run on one thread. Beds are cached (``RIGIDRING_BED_CACHE``).
"""

from __future__ import annotations

import math
from dataclasses import fields, replace
from typing import Mapping

__all__ = ["soil_vertical_stiffness", "rolling_resistance", "soil_stress_at_depth",
           "lateral_step_release_soil", "slip_sweep", "cornering_sweep", "prepare",
           "stick_lateral_force", "STICK_FRACTION"]

_BED_KEYS = {"bed_length_m": "length_m", "bed_width_m": "width_m", "bed_depth_m": "depth_m",
             "bed_spacing_m": "spacing_m", "bed_settle_s": "settle_s"}
_RENAMED = {"passes_1": "passes"}


def _build(cls, task: Mapping, default_bed: str, build_tire: bool = True):
    from ..rigs.campaign import _MESH_KEYS, fe_tire, tire_kwargs
    from .bed import BED_PRESETS

    rig = dict(task["rig"])
    names = {f.name for f in fields(cls)} - {"pressure_Pa", "soil", "bed", "cache_dir"}
    kw, bed_kw = {}, {}
    for key, value in rig.items():
        if key in _MESH_KEYS or key == "bed":
            continue
        if key in _BED_KEYS:
            bed_kw[_BED_KEYS[key]] = float(value)
            continue
        name = _RENAMED.get(key, key)
        if name not in names:
            raise ValueError(f"rig: {key!r} is not a setting of {cls.__name__}; expected one of "
                             f"{sorted(names)}, bed keys {sorted(_BED_KEYS)}, 'bed' or a mesh "
                             f"key {list(_MESH_KEYS)}")
        if name in ("loads_N", "depths_m", "slip_angles_deg"):
            value = tuple(float(v) for v in value)
        elif name == "passes":
            value = int(value)
        kw[name] = value
    bed_name = rig.get("bed", default_bed)
    if bed_name is None:  # the rig's own default bed (the cornering rig's wide one)
        base = next(f.default for f in fields(cls) if f.name == "bed")
    elif bed_name in BED_PRESETS:
        base = BED_PRESETS[bed_name]
    else:
        raise ValueError(f"rig: unknown bed {bed_name!r}; expected one of {sorted(BED_PRESETS)}")
    bed = replace(base, **bed_kw)
    c = task["condition"]
    r = cls(pressure_Pa=float(c["pressure_Pa"]), soil=task.get("soil", "clayey_loam"), bed=bed,
            **kw)
    if not build_tire:
        tire_kwargs(task["tire"], rig)
        return r, None, c
    return r, fe_tire(task["tire"], rig), c


def _with_condition(record, c):
    cond = dict(record.condition)
    cond.update({"load_N": float(c["load_N"]), "pressure_Pa": float(c["pressure_Pa"])})
    return replace(record, condition=cond)


def _sinkage(task: Mapping, build_tire: bool = True):
    from .rigs import SoilSinkageRig

    rig = dict(task["rig"])
    if "loads_N" not in rig:
        load = float(task["condition"]["load_N"])
        rig["loads_N"] = [load / 3, 2 * load / 3, load]
    return _build(SoilSinkageRig, {**task, "rig": rig}, "coarse", build_tire)


def _rolling(task: Mapping, build_tire: bool = True):
    from .rigs import RollingResistanceRig

    rig = dict(task["rig"])
    rig.setdefault("load_N", float(task["condition"]["load_N"]))
    return _build(RollingResistanceRig, {**task, "rig": rig}, "coarse", build_tire)


def _stress(task: Mapping, build_tire: bool = True):
    from .rigs import StressAtDepthRig

    return _build(StressAtDepthRig, task, "stress", build_tire)


def _at_load(cls_name: str, default_bed: str):
    """Maker for a rig of :mod:`fe_backend.coupling` run at the task's load."""
    def make(task: Mapping, build_tire: bool = True):
        from .. import coupling

        rig = dict(task["rig"])
        rig.setdefault("load_N", float(task["condition"]["load_N"]))
        return _build(getattr(coupling, cls_name), {**task, "rig": rig}, default_bed,
                      build_tire)
    return make


_lateral = _at_load("LateralOnSoilRig", "coarse")
_slip = _at_load("SlipSweepRig", "coarse")
_cornering = _at_load("CorneringRig", None)


def soil_vertical_stiffness(task: Mapping):
    """Tire pressed into the soil to the task's load (:class:`fe_backend.coupling.
    SoilSinkageRig`, loads 1/3, 2/3 and 3/3 of it unless ``loads_N`` is given); record kind
    ``soil_vertical_stiffness``."""
    r, tire, c = _sinkage(task)
    out = r.run(tire)
    if not out["run"]["reached_load"]:
        raise RuntimeError(f"soil_vertical_stiffness: the soil force did not reach "
                           f"{max(r.loads_N):g} N within max_press_s")
    return _with_condition(out["record"], c)


def rolling_resistance(task: Mapping):
    """Towed tire at the task's load, one or ``passes_1`` passes over the same soil
    (:class:`fe_backend.coupling.RollingResistanceRig`); record kind ``rolling_resistance``
    or ``rolling_resistance_multipass``."""
    r, tire, c = _rolling(task)
    return _with_condition(r.run(tire)["record"], c)


def soil_stress_at_depth(task: Mapping):
    """Vertical stress at depth under the rolling tire (:class:`fe_backend.coupling.
    StressAtDepthRig`; the load is the rig's ``load_N``, default 2000 N as in the study, not
    the task's); record kind ``soil_stress_at_depth``."""
    r, tire, c = _stress(task)
    rec = r.run(tire)["record"]
    return replace(rec, condition={**rec.condition, "pressure_Pa": float(c["pressure_Pa"])})


#: largest lateral load of the lateral step release, as a fraction of the Coulomb friction
#: limit ``tan(friction angle) F_z`` of the rigid-ground comparison: a stiffness is measured
#: where the contact patch sticks; at 3 kN the study's 1.5 kN is 85 % of the limit on
#: clayey loam's 30.5 deg, the patch slides and the rigid-ground hold is never reached
STICK_FRACTION = 0.5


def stick_lateral_force(lateral_force_N: float, load_N: float,
                        friction_angle_deg: float) -> float:
    """Lateral load (N) of a stiffness test at vertical load ``load_N`` (N): the rig's
    ``lateral_force_N`` (N), or :data:`STICK_FRACTION` of the friction limit
    ``tan(friction_angle_deg) load_N`` where that is smaller."""
    limit = math.tan(math.radians(friction_angle_deg)) * load_N
    return float(min(lateral_force_N, STICK_FRACTION * limit))


def lateral_step_release_soil(task: Mapping):
    """Lateral spindle load on soil and release at the task's load
    (:class:`fe_backend.coupling.LateralOnSoilRig`), after the same procedure on rigid ground
    (:func:`fe_backend.coupling.lateral.rigid_ground_lateral`, same tire and friction), whose
    k_l the record carries for Eq. 6-44; record kind ``lateral_step_release_soil``. Unless
    the task's ``rig`` gives ``lateral_force_N``, the load is the rig's 1.5 kN capped at
    :data:`STICK_FRACTION` of the friction limit (:func:`stick_lateral_force`; 884 N at 3 kN
    on clayey loam), the same on soil and on rigid ground, and the record's rig settings
    carry the value used."""
    from .lateral import rigid_ground_lateral

    r, tire, c = _lateral(task)
    if "lateral_force_N" not in task["rig"]:
        r = replace(r, lateral_force_N=stick_lateral_force(r.lateral_force_N, r.load_N,
                                                           r.friction_angle_deg))
    k_rigid = float(rigid_ground_lateral(tire, r)["k_l_N_per_m"])
    if not k_rigid > 0.0:
        raise RuntimeError(f"lateral_step_release_soil: the rigid-ground comparison did not "
                           f"reach {r.lateral_force_N:g} N")
    return _with_condition(replace(r, k_l_rigid_N_per_m=k_rigid).run(tire)["record"], c)


def slip_sweep(task: Mapping):
    """Spun-up tire released onto the soil at the task's load, slip 100 % to 0 %
    (:class:`fe_backend.coupling.SlipSweepRig`); record kind ``slip_sweep``."""
    r, tire, c = _slip(task)
    return _with_condition(r.run(tire)["record"], c)


def cornering_sweep(task: Mapping):
    """Slip-angle sweep on the soil at the task's load (:class:`fe_backend.coupling.
    CorneringRig`, a fresh copy of the virgin bed per angle); record kind
    ``cornering_sweep`` (one row per angle)."""
    r, tire, c = _cornering(task)
    return _with_condition(r.run(tire)["record"], c)


def prepare(name: str, task: Mapping, *, build_tire: bool = True):
    """The coupled rig of task function ``name`` (e.g. ``"rolling_resistance"``) for
    ``task`` and its FE tire, built and validated but not run (no bed is settled):
    ``(rig, tire)`` (``tire`` None with ``build_tire=False``: mesh keys validated only).
    Raises ``ValueError`` for a bad rig key, bed or mesh, as the task function would."""
    makers = {"soil_vertical_stiffness": _sinkage, "rolling_resistance": _rolling,
              "soil_stress_at_depth": _stress, "lateral_step_release_soil": _lateral,
              "slip_sweep": _slip, "cornering_sweep": _cornering}
    if name not in makers:
        raise ValueError(f"{name!r} is not a task function of {__name__}; expected one of "
                         f"{sorted(makers)}")
    r, tire, _ = makers[name](task, build_tire)
    return r, tire

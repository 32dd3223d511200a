"""Campaign task functions running the FE rigs (:mod:`rigidring.campaign.tasks` signature).

Each function takes the task inputs (``tire``, ``condition`` with ``load_N`` and
``pressure_Pa``, ``rig`` settings with units in their keys) and returns the rig's
:class:`rigidring.records.Record`, with the task's operating condition in its ``condition``.
They are named in a preset by dotted name, e.g. ``"fe_backend.rigs.campaign:vertical_stiffness"``.

Mesh keys of ``rig`` (all optional): ``mesh`` (a preset name of
:data:`fe_backend.tire.mesh.PRESETS`: ``"coarse"``, ``"standard"``, ``"fine"``; default
``"coarse"``), or the divisions ``n_theta_1``, ``n_section_1``, ``n_rubber_1``, ``n_lug_1`` (a
:class:`fe_backend.tire.mesh.MeshResolution`; ``n_rubber_1`` and ``n_lug_1`` default 1), and
``lug_count_1`` (0: a tire without lugs; default the HLFS geometry), ``integration`` (a key of
:data:`fe_backend.tire.model.INTEGRATION`, e.g. ``"lugs"``: selectively reduced integration of
the lug hexahedra; default one-point). Every other key is a field
of the rig's dataclass with its unit suffix (``inflation_s``, ``press_speed_m_per_s``, ...).
The kernels run on one thread (``threads=1``): the campaign runs tasks in parallel, and a
fixed thread count keeps a result independent of the machine.
"""

from __future__ import annotations

from dataclasses import fields, replace
from typing import Mapping

__all__ = ["TIRES", "fe_tire", "tire_kwargs", "prepare", "masses", "vertical_stiffness",
           "rotational_step_release", "translational_step_release", "camber_step_release",
           "drum_cleat", "longitudinal_stiffness", "lateral_step_release"]

#: campaign tire name -> HLFS-family FE tire builder
TIRES = ("hlfs",)

_MESH_KEYS = ("mesh", "n_theta_1", "n_section_1", "n_rubber_1", "n_lug_1", "lug_count_1",
              "integration")
_DIVISIONS = ("n_theta_1", "n_section_1", "n_rubber_1", "n_lug_1")


def fe_tire(tire: str, rig: Mapping):
    """The FE tire ``tire`` with the mesh keys of ``rig`` (see the module docstring)."""
    from ..tire.model import hlfs_tire

    return hlfs_tire(**tire_kwargs(tire, rig))


def tire_kwargs(tire: str, rig: Mapping) -> dict:
    """The keyword arguments of :func:`fe_backend.tire.model.hlfs_tire` for the mesh keys of
    ``rig``, validated (``ValueError`` naming the key) without building the mesh."""
    from ..tire.mesh import PRESETS, MeshResolution, TireGeometry

    if tire not in TIRES:
        raise ValueError(f"tire: no FE model of {tire!r}; known: {', '.join(TIRES)}")
    kw = {}
    divisions = [k for k in _DIVISIONS if k in rig]
    if "mesh" in rig:
        if divisions:
            raise ValueError(f"rig: give either 'mesh' (a preset name) or the divisions "
                             f"{list(_DIVISIONS)}, not both (got 'mesh' and {divisions})")
        if rig["mesh"] not in PRESETS:
            raise ValueError(f"rig: mesh {rig['mesh']!r} is not a mesh preset; expected one of "
                             f"{sorted(PRESETS)}")
        kw["resolution"] = rig["mesh"]
    elif divisions:
        kw["resolution"] = MeshResolution(n_theta=int(rig.get("n_theta_1", 24)),
                                          n_section=int(rig.get("n_section_1", 8)),
                                          n_rubber=int(rig.get("n_rubber_1", 1)),
                                          n_lug=int(rig.get("n_lug_1", 1)))
    if "lug_count_1" in rig:
        kw["geometry"] = TireGeometry.hlfs(lug_count=int(rig["lug_count_1"]))
    if "integration" in rig:
        from ..tire.model import INTEGRATION

        if rig["integration"] not in INTEGRATION:
            raise ValueError(f"rig: integration {rig['integration']!r} is not a choice of "
                             f"fe_backend.tire.model.INTEGRATION; expected one of "
                             f"{sorted(INTEGRATION)}")
        kw["integration"] = rig["integration"]
    return kw


def masses(tire: str, load_N: float, pressure_Pa: float, *, rig: Mapping | None = None) -> dict:
    """Masses and inertias of the FE tire ``tire`` with the mesh keys of ``rig`` (kg, kg m^2),
    keyed as ``identify.derive.MASSES``, for a campaign preset's derivation (its
    ``"masses": "fe_backend.rigs.campaign:masses"`` with ``"masses_rig"`` the preset's mesh):
    ``m_b`` the whole tire (the study's Eq. 6-3 uses the tire mass, 37.2 kg printed),
    ``m_a`` the rim, ``m_wheel`` both, ``m_translational`` the belt (parts of
    :data:`fe_backend.rigs.belt.BELT_PARTS`, the body the translational step release moves),
    ``I_by`` and ``I_bx`` the belt's inertias about the spin and the longitudinal axis (about
    the wheel centre). Lumped nodal masses of the mesh; independent of load and pressure."""
    key = (tire, tuple(sorted((k, v) for k, v in dict(rig or {}).items() if k in _MESH_KEYS)))
    if key not in _MASSES:
        import numpy as np

        from ..tire.solver import ExplicitSolver
        from .belt import BELT_PARTS

        t = fe_tire(tire, dict(key[1]))
        s = ExplicitSolver(t.explicit_model(pressure_Pa=0.0), threads=1)
        m = s.physical_mass
        belt = np.setdiff1d(t.part_nodes(BELT_PARTS), t.mesh.bead_nodes)
        x = t.mesh.X[belt]
        mb = m[belt]
        _MASSES[key] = {"m_b": float(m.sum()), "m_a": float(t.rim_mass_kg),
                        "m_wheel": float(m.sum() + t.rim_mass_kg),
                        "m_translational": float(mb.sum()),
                        "I_by": float(np.sum(mb * (x[:, 0] ** 2 + x[:, 2] ** 2))),
                        "I_bx": float(np.sum(mb * (x[:, 1] ** 2 + x[:, 2] ** 2)))}
    return dict(_MASSES[key])


_MASSES: dict = {}


def _rig_kwargs(cls, rig: Mapping, kind: str) -> dict:
    names = {f.name for f in fields(cls)}
    kw = {}
    for key, value in rig.items():
        if key in _MESH_KEYS:
            continue
        if key not in names or key in ("threads", "pressure_Pa", "load_N"):
            raise ValueError(f"rig: {key!r} is not a setting of {kind} ({cls.__name__}); "
                             f"expected one of {sorted(names - {'threads', 'pressure_Pa', 'load_N'})}"
                             f" or a mesh key {list(_MESH_KEYS)}")
        kw[key] = value
    return kw


def _with_condition(record, task: Mapping):
    c = task["condition"]
    cond = dict(record.condition)
    cond.update({"load_N": float(c["load_N"]), "pressure_Pa": float(c["pressure_Pa"])})
    return replace(record, condition=cond)


def _pressed_rig(cls, task: Mapping, kind: str):
    """Rig ``cls`` of a ground test at the task's pressure and load, one thread."""
    c = task["condition"]
    return cls(pressure_Pa=float(c["pressure_Pa"]), load_N=float(c["load_N"]), threads=1,
               **_rig_kwargs(cls, task["rig"], kind))


def _run_pressed(rig, task: Mapping, failure: str):
    """Run ``rig`` on the task's tire; its record with the task's condition, or a
    ``RuntimeError`` saying ``failure`` when the press did not reach the load."""
    out = rig.run(fe_tire(task["tire"], task["rig"]))
    if not out["run"]["reached_load"]:
        raise RuntimeError(failure)
    return _with_condition(out["record"], task)


def _vertical_rig(task: Mapping):
    from .vertical import VerticalStiffnessRig

    return _pressed_rig(VerticalStiffnessRig, task, "vertical_stiffness")


def vertical_stiffness(task: Mapping):
    """Ramp-load vertical stiffness on rigid ground (:class:`fe_backend.rigs.VerticalStiffnessRig`)
    to the task's load at its pressure; record kind ``vertical_stiffness``."""
    load = float(task["condition"]["load_N"])
    return _run_pressed(_vertical_rig(task), task, f"vertical_stiffness: the ground force did "
                        f"not reach {load:g} N within max_press_s")


def _belt_rig(task: Mapping, mode: str, kind: str):
    from .belt import BeltStepReleaseRig

    kw = _rig_kwargs(BeltStepReleaseRig, task["rig"], kind)
    if "mode" in kw:
        raise ValueError(f"rig: 'mode' is set by the test kind {kind!r}; remove it")
    return BeltStepReleaseRig(mode=mode, pressure_Pa=float(task["condition"]["pressure_Pa"]),
                              threads=1, **kw)


def _belt(task: Mapping, mode: str, kind: str):
    r = _belt_rig(task, mode, kind)
    return _with_condition(r.run(fe_tire(task["tire"], task["rig"]))["record"], task)


def rotational_step_release(task: Mapping):
    """In-plane rotational belt step release, rim held, tire in the air
    (:class:`fe_backend.rigs.BeltStepReleaseRig`, mode ``"rotational"``) at the task's
    pressure; record kind ``rotational_step_release`` (its rig entries carry the belt inertia
    ``inertia_kg_m2`` for identification). The load does not enter (tire in the air)."""
    return _belt(task, "rotational", "rotational_step_release")


def translational_step_release(task: Mapping):
    """Out-of-plane translational belt step release (lateral force at the top and bottom of
    the belt), rim held, tire in the air, at the task's pressure; record kind
    ``translational_step_release`` (rig entry ``mass_kg``: the belt mass)."""
    return _belt(task, "translational", "translational_step_release")


def camber_step_release(task: Mapping):
    """Out-of-plane rotational belt step release (opposite lateral forces at the top and
    bottom: a moment about the longitudinal axis), rim held, tire in the air, at the task's
    pressure; record kind ``camber_step_release`` (rig entry ``inertia_kg_m2``: the belt
    inertia about x)."""
    return _belt(task, "camber", "camber_step_release")


def _drum_rig(task: Mapping):
    from .drum import DrumCleatRig

    return _pressed_rig(DrumCleatRig, task, "drum_cleat")


def drum_cleat(task: Mapping):
    """Drum-cleat test (:class:`fe_backend.rigs.DrumCleatRig`) at the task's load and
    pressure; record kind ``drum_cleat`` (spindle force for the first vertical mode)."""
    load = float(task["condition"]["load_N"])
    return _run_pressed(_drum_rig(task), task, f"drum_cleat: the drum force did not reach "
                        f"{load:g} N while pressing")


def _longitudinal_rig(task: Mapping):
    from .longitudinal import LongitudinalStiffnessRig

    return _pressed_rig(LongitudinalStiffnessRig, task, "longitudinal_stiffness")


def longitudinal_stiffness(task: Mapping):
    """Longitudinal tread stiffness on rigid ground, wheel not spinning
    (:class:`fe_backend.rigs.LongitudinalStiffnessRig`: press to the task's load at its
    pressure, drive the rim to 1500 N, hold, release); record kind ``longitudinal_stiffness``
    (``x_m`` rim-to-ground displacement, ``force_N``; its run entries carry ``k_cx_N_per_m``)."""
    r = _longitudinal_rig(task)
    out = r.run(fe_tire(task["tire"], task["rig"]))
    if not out["run"]["reached_force"]:
        raise RuntimeError("longitudinal_stiffness: the longitudinal force did not reach "
                           f"{r.longitudinal_force_N:g} N within max_s")
    return _with_condition(out["record"], task)


def _lateral_rig(task: Mapping):
    from .lateral import LateralStiffnessRig

    return _pressed_rig(LateralStiffnessRig, task, "lateral_step_release")


def lateral_step_release(task: Mapping):
    """Lateral stiffness on rigid ground with release (:class:`fe_backend.rigs.
    LateralStiffnessRig`, force control, the study's Sec. 6.3: press to the task's load at its
    pressure, ramp a lateral spindle force, default 1500 N, hold, release and let the wheel
    ring); record kind ``lateral_step_release`` (``force``, ``y``; rig entry ``mass_kg``: the
    oscillating wheel), which ``identify`` turns into ``k_l`` and the free decay for
    ``c_l``."""
    r = _lateral_rig(task)
    return _run_pressed(r, task, f"lateral_step_release: the vertical load {r.load_N:g} N "
                        "was not reached while pressing")


_PREPARE = {
    "vertical_stiffness": _vertical_rig,
    "rotational_step_release": lambda t: _belt_rig(t, "rotational", "rotational_step_release"),
    "translational_step_release": lambda t: _belt_rig(t, "translational",
                                                      "translational_step_release"),
    "camber_step_release": lambda t: _belt_rig(t, "camber", "camber_step_release"),
    "drum_cleat": _drum_rig,
    "longitudinal_stiffness": _longitudinal_rig,
    "lateral_step_release": _lateral_rig,
}


def prepare(name: str, task: Mapping, *, build_tire: bool = True):
    """The rig of task function ``name`` (e.g. ``"drum_cleat"``) for ``task``, and its FE
    tire, built and validated but not run: ``(rig, tire)`` (``tire`` None with
    ``build_tire=False``: the mesh keys are validated, the mesh is not built). Raises
    ``ValueError`` for a bad rig key or value, as the task function would before simulating
    anything (used to check a preset without running it)."""
    if name not in _PREPARE:
        raise ValueError(f"{name!r} is not a task function of {__name__}; expected one of "
                         f"{sorted(_PREPARE)}")
    rig = _PREPARE[name](task)
    if not build_tire:
        tire_kwargs(task["tire"], task["rig"])
        return rig, None
    return rig, fe_tire(task["tire"], task["rig"])

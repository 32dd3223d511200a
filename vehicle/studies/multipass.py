"""Multi-pass rutting on soft soil: rut depth and rolling resistance over repeated passes.

The tractor drives ``passes`` times along the same line over a soil strip at a constant wheel
speed (locked driveline, no drawbar). Before each pass it is put back at the start at rest and
:meth:`vehicle.terrain.SoftSoil.new_pass` is called: with the soil memory on, the ruts of the
previous passes stay (the soil below them has been pressed and reloads elastically, Wong 2008
sec. 2.5); with it off the soil is virgin again. Over a measuring section of the strip each pass
reports, per axle: the sinkage the pass added to the rut (rut depth after minus before, mean
over the section and the two wheel tracks), the contact depth below the original surface, and
the rolling resistance coefficient ``(H + |M_rr| / R_e) / F_z`` (soil compaction plus tire
hysteresis), time-averaged while the axle is on the section.

References
----------
Wong, J.Y. (2008). Theory of Ground Vehicles, 4th ed., Wiley, sec. 2.5 (repetitive loading).
Holm, I.C. (1969). Multi-pass behaviour of pneumatic tires. J. Terramechanics 6(3), 47-71.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import _kernels as K
from ..build import WHEELS, TractorParams
from ..sim import TractorSim
from ..terrain import SoftSoil
from ._common import plot, run, write_csv

__all__ = ["multipass_study"]


def multipass_study(params: TractorParams | None = None, *, soil="clayey_loam",
                    passes: int = 2, memory: bool = True, speed_m_per_s: float = 1.5,
                    section_m=(3.0, 6.0), out_dir: str | Path | None = None) -> dict:
    """Repeated passes in the same ruts.

    Parameters
    ----------
    params : TractorParams, optional
    soil : str or BekkerSoil
    passes : int
        Number of passes (>= 1).
    memory : bool
        Soil memory between passes (see :class:`vehicle.terrain.SoftSoil`).
    speed_m_per_s : float (m/s)
        Circumferential wheel speed.
    section_m : (float, float) (m)
        Measuring section of the strip (x of the wheel centres).
    out_dir : path, optional
        Where to write ``multipass.csv`` and ``multipass.png``.

    Returns
    -------
    dict
        Lists per pass: ``pass``, ``rut_added_front_m``, ``rut_added_rear_m``,
        ``rut_depth_m`` (after the pass), ``sinkage_front_m``, ``sinkage_rear_m`` (contact depth
        below the original surface), ``rrc_front``, ``rrc_rear``.
    """
    params = params or TractorParams()
    passes = int(passes)
    if passes < 1:
        raise ValueError(f"passes: expected >= 1, got {passes!r}")
    x0, x1 = float(section_m[0]), float(section_m[1])
    if not 0.5 < x0 < x1:
        raise ValueError(f"section: expected 0.5 < x0 < x1 (m), got {section_m!r}")
    terrain = SoftSoil(soil, x_range_m=(-2.0, x1 + 4.0), memory=memory)
    sim = TractorSim(params, terrain)
    tracks = []
    for w, (n, ax, side) in enumerate(WHEELS):
        if ax == 1:
            tracks.append(side * params.track_rear_m / 2)
    xs = np.arange(x0, x1, terrain.cell_m)
    keys = ("pass", "rut_added_front_m", "rut_added_rear_m", "rut_depth_m", "sinkage_front_m",
            "sinkage_rear_m", "rrc_front", "rrc_rear")
    rows = {k: [] for k in keys}
    L = params.wheelbase_m
    for k in range(passes):
        terrain.new_pass()
        before = np.mean([terrain.rut_depth(xs, y) for y in tracks])
        sim.place(0.0)
        sim.set_wheel_speed(speed_m_per_s)
        acc = {a: {"Fz": [], "res": [], "z": []} for a in (0, 1)}

        def record(s):
            wo = s.wo
            for a, sl in ((0, slice(0, 2)), (1, slice(2, 4))):
                xw = s.data.qpos[0] + (L if a == 0 else 0.0)
                if x0 <= xw <= x1:
                    acc[a]["Fz"].append(wo[sl, K.O_FZ].sum())
                    acc[a]["res"].append((wo[sl, K.O_H]
                                          + np.abs(wo[sl, K.O_MRR]) / wo[sl, K.O_RE]).sum())
                    acc[a]["z"].append(wo[sl, K.O_SINK].mean())

        while sim.data.qpos[0] < x1 + 0.3:
            run(sim, 0.05, record=record, every_steps=10)
            if sim.time > 60.0:
                raise RuntimeError("multipass: the tractor did not cross the section in 60 s")
        # the rear wheels leave the section last: their rut is the front rut deepened
        after = np.mean([terrain.rut_depth(xs, y) for y in tracks])
        rows["pass"].append(k + 1)
        rows["rut_depth_m"].append(float(after))
        rows["rut_added_front_m"].append(float(np.mean(acc[0]["z"])) - float(before))
        rows["rut_added_rear_m"].append(float(after) - float(np.mean(acc[0]["z"])))
        rows["sinkage_front_m"].append(float(np.mean(acc[0]["z"])))
        rows["sinkage_rear_m"].append(float(np.mean(acc[1]["z"])))
        # time-averaged resistance over time-averaged load
        rows["rrc_front"].append(float(np.sum(acc[0]["res"]) / np.sum(acc[0]["Fz"])))
        rows["rrc_rear"].append(float(np.sum(acc[1]["res"]) / np.sum(acc[1]["Fz"])))
        if sim.warnings():
            raise RuntimeError(f"MuJoCo warnings in the multipass run: {sim.warnings()}")
    # for comparison: the reference study's single-pass RRC of the front tire (Table 6-17,
    # clayey loam, FE/SPH simulation) at the front static load and the set pressure
    Ff = sim.axle_loads_static[0]
    rrc_ref = sim.tire_sets[0].at(Ff / 2).in_plane.rrc
    result = {**rows, "memory": bool(memory), "soil": terrain.soil.name,
              "speed_m_per_s": speed_m_per_s, "pressure_Pa": params.pressure_Pa,
              "reference_rrc_single_pass_front": rrc_ref}
    if out_dir is not None:
        out = Path(out_dir)
        write_csv(out / "multipass.csv", rows)
        plot(out / "multipass.png", rows["pass"],
             {"rut depth (cm)": np.array(rows["rut_depth_m"]) * 100,
              "RRC front x10": np.array(rows["rrc_front"]) * 10,
              "RRC rear x10": np.array(rows["rrc_rear"]) * 10},
             "pass", "cm  /  -", f"Multi-pass on {terrain.soil.name}, memory "
             f"{'on' if memory else 'off'}")
    return result

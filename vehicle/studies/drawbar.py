"""Drawbar pull and tractive efficiency versus slip on soft soil.

The driven wheels are servoed to a circumferential speed ``v_w`` (locked driveline); a PI
controller on the drawbar force holds the forward speed at ``v = v_w (1 - i)`` for each target
slip ``i``. Each slip point starts on virgin soil and is averaged, after settling, over a
window. Reported per point (time averages):

* slip ``i = 1 - v / (omega R_e)`` measured (mean over the driven wheels);
* drawbar pull ``F_db`` (N), gross traction ``sum F_x`` (tread forces), motion resistance
  ``sum H`` (soil compaction) and the Mohr-Coulomb limit ``sum (A c + W tan phi)`` with the
  contact areas and loads of the simulation;
* powers: engine ``P_e = sum T omega_rim``, drawbar ``F_db v``, slip
  ``sum F_x (omega R_e - v_x)``, rolling resistance ``sum (H v_x - M_rr omega)``; the power
  balance error ``|P_e - (P_db + P_slip + P_rr)| / P_e``; tractive efficiency ``P_db / P_e``.

References
----------
Wong, J.Y. (2008). Theory of Ground Vehicles, 4th ed., Wiley, sec. 4.1-4.2 (drawbar
performance, tractive efficiency ``eta = F_d V / (M omega)``).
Janosi, Z., Hanamoto, B. (1961). Proc. 1st ISTVS Conf.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import _kernels as K
from ..build import TractorParams
from ..sim import TractorSim
from ..terrain import SoftSoil
from ._common import SpeedHold, forward_speed, plot, run, write_csv

__all__ = ["drawbar_study"]


def drawbar_study(params: TractorParams | None = None, *, soil="clayey_loam",
                  slips=(0.05, 0.1, 0.2, 0.3, 0.5), wheel_speed_m_per_s: float = 1.5,
                  settle_s: float = 5.0, window_s: float = 2.0,
                  out_dir: str | Path | None = None) -> dict:
    """Drawbar test on soft soil.

    Parameters
    ----------
    params : TractorParams, optional
        Tractor (``drive`` selects 2WD or 4WD).
    soil : str or BekkerSoil
        Soil (default clayey loam).
    slips : sequence of float (-)
        Target slips, 0 < i < 1.
    wheel_speed_m_per_s : float (m/s)
        Circumferential speed ``omega R_e`` of the driven wheels.
    settle_s, window_s : float (s)
    out_dir : path, optional
        Where to write ``drawbar.csv`` and ``drawbar.png``.

    Returns
    -------
    dict
        Lists per point: ``slip``, ``target_slip``, ``drawbar_pull_N``,
        ``tractive_efficiency``, ``gross_traction_N``, ``motion_resistance_N``,
        ``mohr_coulomb_limit_N``, ``engine_power_W``, ``drawbar_power_W``, ``slip_power_W``,
        ``rolling_resistance_power_W``, ``power_balance_errors``, ``speed_m_per_s``,
        ``sinkage_front_m``, ``sinkage_rear_m``; scalar ``power_balance_error`` (the largest, a
        fraction).
    """
    params = params or TractorParams()
    slips = [float(s) for s in slips]
    if not slips or min(slips) <= 0 or max(slips) >= 1:
        raise ValueError(f"slips: expected values in (0, 1), got {slips!r}")
    if not wheel_speed_m_per_s > 0:
        raise ValueError(f"wheel speed: must be > 0 m/s, got {wheel_speed_m_per_s!r}")
    keys = ("target_slip", "slip", "drawbar_pull_N", "tractive_efficiency", "gross_traction_N",
            "motion_resistance_N", "mohr_coulomb_limit_N", "engine_power_W", "drawbar_power_W",
            "slip_power_W", "rolling_resistance_power_W", "power_balance_errors",
            "speed_m_per_s", "sinkage_front_m", "sinkage_rear_m")
    rows = {k: [] for k in keys}
    for i_t in slips:
        terrain = SoftSoil(soil)
        sim = TractorSim(params, terrain)
        run(sim, 1.0)  # sink in at rest
        v_t = wheel_speed_m_per_s * (1.0 - i_t)
        sim.set_wheel_speed(wheel_speed_m_per_s)
        hold = SpeedHold(v_t, kp=2.0e4, ki=4.0e4, sign=-1.0)
        driven = sim.wi[:, K.WI_DRIVEN] > 0

        def control(s):
            s.set_drawbar(max(hold(forward_speed(s)), -5e3))

        acc = {k: [] for k in ("Fdb", "v", "Pe", "Pslip", "Prr", "Fx", "H", "Fmc", "slip", "zf",
                               "zr")}

        def record(s):
            wo = s.wo
            v = forward_speed(s)
            Fdb = s.vc[K.C_DRAWBAR]
            spin = wo[:, K.O_SPIN]
            Re = wo[:, K.O_RE]
            vx = wo[:, K.O_VX]
            acc["Fdb"].append(Fdb)
            acc["v"].append(v)
            acc["Pe"].append(float(np.sum(s.wheel_torques() * s.rim_speeds())))
            acc["Pslip"].append(float(np.sum(wo[:, K.O_FX] * (spin * Re - vx))))
            acc["Prr"].append(float(np.sum(wo[:, K.O_H] * vx - wo[:, K.O_MRR] * spin)))
            acc["Fx"].append(float(wo[:, K.O_FX].sum()))
            acc["H"].append(float(wo[:, K.O_H].sum()))
            acc["Fmc"].append(float(wo[:, K.O_FMC].sum()))
            sl = 1.0 - vx[driven] / (spin[driven] * Re[driven])
            acc["slip"].append(float(sl.mean()))
            acc["zf"].append(float(wo[:2, K.O_SINK].mean()))
            acc["zr"].append(float(wo[2:, K.O_SINK].mean()))

        run(sim, settle_s, control)
        run(sim, window_s, control, every_steps=5, record=record)
        a = {k: float(np.mean(v)) for k, v in acc.items()}
        P_db = float(np.mean(np.array(acc["Fdb"]) * np.array(acc["v"])))
        err = abs(a["Pe"] - (P_db + a["Pslip"] + a["Prr"])) / abs(a["Pe"])
        rows["target_slip"].append(i_t)
        rows["slip"].append(a["slip"])
        rows["drawbar_pull_N"].append(a["Fdb"])
        rows["tractive_efficiency"].append(P_db / a["Pe"])
        rows["gross_traction_N"].append(a["Fx"])
        rows["motion_resistance_N"].append(a["H"])
        rows["mohr_coulomb_limit_N"].append(a["Fmc"])
        rows["engine_power_W"].append(a["Pe"])
        rows["drawbar_power_W"].append(P_db)
        rows["slip_power_W"].append(a["Pslip"])
        rows["rolling_resistance_power_W"].append(a["Prr"])
        rows["power_balance_errors"].append(err)
        rows["speed_m_per_s"].append(a["v"])
        rows["sinkage_front_m"].append(a["zf"])
        rows["sinkage_rear_m"].append(a["zr"])
        if sim.warnings():
            raise RuntimeError(f"MuJoCo warnings in the drawbar run: {sim.warnings()}")
    result = {**rows, "power_balance_error": max(rows["power_balance_errors"]),
              "soil": terrain.soil.name, "drive": params.drive,
              "wheel_speed_m_per_s": wheel_speed_m_per_s, "pressure_Pa": params.pressure_Pa}
    if out_dir is not None:
        out = Path(out_dir)
        write_csv(out / "drawbar.csv", rows)
        plot(out / "drawbar.png", rows["slip"],
             {"drawbar pull (kN)": np.array(rows["drawbar_pull_N"]) / 1e3,
              "gross traction (kN)": np.array(rows["gross_traction_N"]) / 1e3,
              "Mohr-Coulomb limit (kN)": np.array(rows["mohr_coulomb_limit_N"]) / 1e3,
              "tractive efficiency (-)": rows["tractive_efficiency"]},
             "slip (-)", "kN  /  -", f"Drawbar performance on {terrain.soil.name}, "
             f"{params.drive}")
    return result

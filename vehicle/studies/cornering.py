"""Steady-state circular test on rigid level ground (ISO 4138 constant-radius method).

For each target lateral acceleration the tractor drives on a circle of radius ``radius_m`` at
``v = sqrt(a_y R)``: a PI speed controller sets the total drive torque and a PI curvature
controller sets the single-track steer angle (Ackermann on the front wheels in the kernel).
Over the last ``window_s`` seconds the study measures

* the path radius by a least-squares circle fit of the centre-of-mass track (Kasa 1976) and the
  speed, hence ``v^2 / R``;
* the lateral (centripetal) acceleration of the centre of mass from its sampled velocity
  (central differences), independently of the circle fit;
* steer angle, slip angle of each tire (kernel output) and the single-track (bicycle)
  prediction ``alpha_axle = F_y,axle / C_axle`` with ``F_y,f = m a_y l_r / L``,
  ``F_y,r = m a_y l_f / L`` and ``C_axle`` the sum of the table cornering stiffnesses
  ``k_f`` of the axle's tires at their static loads;
* the understeer gradient ``d(delta)/d(a_y/g)`` (deg/g) and its single-track value
  ``(m_f g / C_f - m_r g / C_r)``.

References
----------
ISO 4138:2021 Passenger cars -- Steady-state circular driving behaviour -- Open-loop methods.
Gillespie, T.D. (1992). Fundamentals of Vehicle Dynamics, SAE, ch. 6 (eq. 6-15, 6-16).
Kasa, I. (1976). A circle fitting procedure and its error analysis. IEEE Trans. Instrum. Meas.
25(1), 8-14.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import _kernels as K
from ..build import TractorParams
from ..sim import TractorSim
from ._common import SpeedHold, forward_speed, plot, run, write_csv

__all__ = ["cornering_study", "fit_circle"]


def fit_circle(x, y):
    """Least-squares circle through points (Kasa 1976): returns ``(xc, yc, R)`` (m)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    A = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    c, *_ = np.linalg.lstsq(A, b, rcond=None)
    xc, yc = c[0] / 2, c[1] / 2
    return xc, yc, math.sqrt(c[2] + xc * xc + yc * yc)


def cornering_study(params: TractorParams | None = None, *, radius_m: float = 20.0,
                    lateral_accelerations_m_s2=(0.5, 1.0, 1.5, 2.0), settle_s: float = 8.0,
                    window_s: float = 3.0, out_dir: str | Path | None = None) -> dict:
    """Steady cornering: steer and slip angles versus lateral acceleration.

    Parameters
    ----------
    params : TractorParams, optional
    radius_m : float (m)
        Circle radius (default 20 m).
    lateral_accelerations_m_s2 : sequence of float (m/s^2)
        Target lateral accelerations; speed ``sqrt(a_y R)``.
    settle_s, window_s : float (s)
        Settling time and averaging window per point.
    out_dir : path, optional
        Where to write ``cornering.csv`` and ``cornering.png``.

    Returns
    -------
    dict
        Lists per point (``lateral_acceleration_m_s2`` measured, ``v2_over_R_m_s2``,
        ``radius_fit_m``, ``speed_m_per_s``, ``steer_angle_deg``, ``slip_angle_front_deg``,
        ``slip_angle_rear_deg``, ``bicycle_slip_angle_front_deg``,
        ``bicycle_slip_angle_rear_deg``) and ``understeer_gradient_deg_per_g``,
        ``bicycle_understeer_gradient_deg_per_g``.
    """
    params = params or TractorParams()
    if not radius_m > 0:
        raise ValueError(f"radius: must be > 0 m, got {radius_m!r}")
    acc = [float(a) for a in lateral_accelerations_m_s2]
    if not acc or min(acc) <= 0:
        raise ValueError("lateral accelerations: expected positive values (m/s^2)")
    rows = {k: [] for k in ("target_m_s2", "lateral_acceleration_m_s2", "v2_over_R_m_s2",
                            "radius_fit_m", "speed_m_per_s", "steer_angle_deg",
                            "slip_angle_front_deg", "slip_angle_rear_deg",
                            "bicycle_slip_angle_front_deg", "bicycle_slip_angle_rear_deg",
                            "newton_lateral_acceleration_m_s2")}
    C_f = C_r = None
    for a_t in acc:
        v = math.sqrt(a_t * radius_m)
        sim = TractorSim(params)
        sim.place(0.0, speed_m_per_s=v)
        mass = sim.total_mass_kg()
        Ff, Fr = sim.static_axle_loads()
        front, rear = sim.tire_sets
        C_f = 2 * front.at(Ff / 2).out_of_plane.k_f
        C_r = 2 * rear.at(Fr / 2).out_of_plane.k_f
        L = params.wheelbase_m
        speed = SpeedHold(v, kp=3000.0, ki=1500.0, u0=params.rrc_rigid * mass * 9.81 * 0.5)
        st = {"i": 0.0}
        dt = 0.01
        ch = sim.vi[K.V_CHASSIS]

        def control(s):
            s.set_drive_torque(speed(forward_speed(s)))
            vv = max(forward_speed(s), 0.5)
            e = 1.0 / radius_m - s.chassis_yaw_rate() / vv
            st["i"] += e * dt
            s.set_steer(L / radius_m + 3.0 * e + 4.0 * st["i"])

        rec = {"x": [], "y": [], "steer": [], "alpha": [], "fy": []}

        def record(s):
            c = s.data.subtree_com[ch]
            rec["x"].append(c[0])
            rec["y"].append(c[1])
            rec["steer"].append(s.vc[K.C_STEER])
            rec["alpha"].append(s.wo[:, K.O_ALPHA].copy())
            rec["fy"].append(s.wo[:, K.O_FY].copy())

        run(sim, settle_s, control)
        run(sim, window_s, control, record=record)
        x = np.array(rec["x"])
        y = np.array(rec["y"])
        _, _, R_fit = fit_circle(x, y)
        vx = np.gradient(x, dt)
        vy = np.gradient(y, dt)
        ax_ = np.gradient(vx, dt)
        ay_ = np.gradient(vy, dt)
        sl = slice(2, -2)
        speed_m = float(np.mean(np.hypot(vx[sl], vy[sl])))
        a_meas = float(np.mean(np.hypot(ax_[sl], ay_[sl])))
        alpha = np.array(rec["alpha"])
        a_f = float(np.degrees(alpha[:, :2].mean()))
        a_r = float(np.degrees(alpha[:, 2:].mean()))
        # single-track prediction with the same cornering stiffnesses
        l_f = L * Fr / (Ff + Fr)
        l_r = L - l_f
        Fyf = mass * a_meas * l_r / L
        Fyr = mass * a_meas * l_f / L
        rows["target_m_s2"].append(a_t)
        rows["lateral_acceleration_m_s2"].append(a_meas)
        rows["v2_over_R_m_s2"].append(speed_m ** 2 / R_fit)
        rows["radius_fit_m"].append(R_fit)
        rows["speed_m_per_s"].append(speed_m)
        rows["steer_angle_deg"].append(float(np.degrees(np.mean(rec["steer"]))))
        rows["slip_angle_front_deg"].append(a_f)
        rows["slip_angle_rear_deg"].append(a_r)
        rows["bicycle_slip_angle_front_deg"].append(math.degrees(Fyf / C_f))
        rows["bicycle_slip_angle_rear_deg"].append(math.degrees(Fyr / C_r))
        rows["newton_lateral_acceleration_m_s2"].append(float(np.array(rec["fy"]).sum(1).mean()
                                                              / mass))
    g = 9.81
    ay = np.array(rows["lateral_acceleration_m_s2"])
    delta = np.array(rows["steer_angle_deg"])
    K_us = float(np.polyfit(ay / g, delta, 1)[0]) if len(ay) > 1 else float("nan")
    K_bic = math.degrees(Ff / C_f - Fr / C_r)
    result = {**rows, "radius_m": radius_m, "understeer_gradient_deg_per_g": K_us,
              "bicycle_understeer_gradient_deg_per_g": K_bic,
              "cornering_stiffness_front_axle_N_per_rad": C_f,
              "cornering_stiffness_rear_axle_N_per_rad": C_r,
              "pressure_Pa": params.pressure_Pa}
    if not math.isfinite(K_us):
        result["understeer_gradient_deg_per_g"] = None
    if out_dir is not None:
        out = Path(out_dir)
        write_csv(out / "cornering.csv", rows)
        plot(out / "cornering.png", rows["lateral_acceleration_m_s2"],
             {"steer (deg)": rows["steer_angle_deg"],
              "slip front (deg)": rows["slip_angle_front_deg"],
              "slip rear (deg)": rows["slip_angle_rear_deg"],
              "bicycle front (deg)": rows["bicycle_slip_angle_front_deg"],
              "bicycle rear (deg)": rows["bicycle_slip_angle_rear_deg"]},
             "lateral acceleration (m/s^2)", "angle (deg)",
             f"Steady cornering, R = {radius_m:g} m")
    return result

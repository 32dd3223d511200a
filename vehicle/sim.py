"""The tractor simulation: MuJoCo model + compiled rigid-ring tire forces + terrain.

:class:`TractorSim` owns the MjModel/MjData, the tire tables packed as arrays, the terrain
arrays and the per-wheel states. :meth:`TractorSim.step` is the inner loop: ``mj_step1``, one
call of the compiled :func:`vehicle._kernels.tire_forces` over all wheels, ``mj_step2``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from . import _kernels as K
from .build import WHEELS, TractorParams, axle_static_loads, tractor_xml
from .terrain import FlatGround

__all__ = ["TractorSim", "WHEEL_NAMES", "OUTPUT_NAMES"]

WHEEL_NAMES = tuple(n for n, _, _ in WHEELS)
OUTPUT_NAMES = ("Fx_N", "Fy_N", "Fz_N", "Mz_N_m", "Mrr_N_m", "H_N", "kappa_1", "alpha_rad",
                "deflection_m", "sinkage_m", "px_m", "py_m", "pz_m", "R_e_m", "F_limit_N",
                "spin_rad_per_s", "vx_m_per_s", "vy_m_per_s", "torque_N_m", "contact_length_m",
                "F_mohr_coulomb_N")


class TractorSim:
    """The tractor on a terrain.

    Parameters
    ----------
    params : TractorParams, optional
    terrain : FlatGround, RoadProfile or SoftSoil, optional (default flat rigid ground)
    timestep_s : float (s)
        MuJoCo step (default 1 ms).
    plain_contacts : bool
        Use MuJoCo's own cylinder-plane contacts for the tires instead of the rigid-ring contact
        kernel (flat ground only; the reference of the speed benchmark).
    x0_m : float (m)
        Initial x of the rear axle.
    sensors : bool
        Evaluate the model's sensors (the seat accelerometer ``seat_acc``) every step. Off by
        default: an accelerometer makes MuJoCo run ``mj_rnePostConstraint`` (body
        accelerations and interaction forces) each step, about 6 % of the step; turn it on when
        ``data.sensordata`` is read (:mod:`vehicle.studies.cleat` does).

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    wo : numpy.ndarray (4, N_WO)
        Outputs of the last step per wheel (columns :data:`OUTPUT_NAMES`), wheels in
        :data:`WHEEL_NAMES` order.
    """

    def __init__(self, params: TractorParams | None = None, terrain=None, *,
                 timestep_s: float = 1e-3, plain_contacts: bool = False, x0_m: float = 0.0,
                 sensors: bool = False):
        self.params = params or TractorParams()
        self.terrain = terrain if terrain is not None else FlatGround()
        self.plain_contacts = bool(plain_contacts)
        if self.plain_contacts and not isinstance(self.terrain, FlatGround) or (
                self.plain_contacts and self.terrain.kind != K.FLAT):
            raise ValueError("plain_contacts: only on FlatGround at height 0")
        self.xml = tractor_xml(self.params, plain_contacts=plain_contacts, timestep_s=timestep_s)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        if not sensors:
            m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        front, rear = self.params.tire_sets()
        self.tire_sets = (front, rear)
        if front.loads_N.size != rear.loads_N.size:
            raise ValueError("front and rear tables must have the same number of loads")
        self.tab_loads = np.stack([front.loads_N, rear.loads_N]).astype(float)
        self.tab = np.stack([front.kernel_table(), rear.kernel_table()])
        nw = len(WHEELS)
        self.wi = np.zeros((nw, K.N_WI), np.int64)
        self.wc = np.zeros((nw, K.N_WC))
        Ff, Fr = axle_static_loads(self.params)
        self.axle_loads_static = (Ff, Fr)
        self.ws = np.zeros((nw, K.N_WS))
        for w, (n, ax, _) in enumerate(WHEELS):
            tp = (front if ax == 0 else rear).params[0].in_plane
            self.wi[w, K.WI_BELT] = m.body(f"belt_{n}").id
            self.wi[w, K.WI_RIM] = m.body(f"rim_{n}").id
            self.wi[w, K.WI_MOTOR] = m.actuator(f"drive_{n}").id
            self.wi[w, K.WI_SERVO] = m.actuator(f"servo_{n}").id
            self.wi[w, K.WI_TYPE] = ax
            self.wi[w, K.WI_DRIVEN] = 1 if (ax == 1 or self.params.drive == "4WD") else 0
            self.wi[w, K.WI_AXLE] = ax
            self.wc[w, K.WC_R] = tp.R
            self.wc[w, K.WC_WIDTH] = 0.22 * tp.R / 0.42
            self.wc[w, K.WC_RRC] = self.params.rrc_rigid
            self.wc[w, K.WC_MU] = self.params.mu_rigid
            self.ws[w, K.S_FZ] = (Ff if ax == 0 else Fr) / 2
        self.wo = np.zeros((nw, K.N_WO))
        self.vi = np.array([m.body("chassis").id, m.actuator("steer_fl").id,
                            m.actuator("steer_fr").id, int(self.wi[:, K.WI_DRIVEN].sum())],
                           np.int64)
        hitch = m.site("hitch")
        self.vc = np.zeros(K.N_VC)
        self.vc[K.C_WHEELBASE] = self.params.wheelbase_m
        self.vc[K.C_TRACK] = self.params.track_front_m
        self.vc[K.C_DT] = m.opt.timestep
        self.vc[K.C_VEPS] = 0.1
        self.vc[K.C_GAIN] = 2000.0
        self.vc[K.C_TMAX] = 2.0e4
        self.vc[K.C_HX], self.vc[K.C_HY], self.vc[K.C_HZ] = m.site_pos[hitch.id]
        self._step1, self._step2 = K.mujoco_step_addresses()
        self._rim_dof = np.array([m.joint(f"spin_rim_{n}").dofadr[0] for n, _, _ in WHEELS])
        self._servo_gain(0.0)
        self._refresh_terrain()
        self.place(x0_m)

    # ------------------------------------------------------------------ set-up
    def _refresh_terrain(self) -> None:
        self.tp, self.prof, self.grid = self.terrain.arrays()
        d = self.data
        self._args = (d.xpos, d.xipos, d.xmat, d.cvel, d.subtree_com, d.xfrc_applied, d.ctrl,
                      self.wi, self.wc, self.tab_loads, self.tab, self.ws, self.wo, self.tp,
                      self.prof, self.grid, self.vc, self.vi)

    def place(self, x0_m: float = 0.0, speed_m_per_s: float = 0.0) -> None:
        """Put the tractor at rest (or rolling at ``speed``) at x = ``x0_m`` with every tire at
        its static deflection ``load / k_tot`` above the terrain at x0."""
        d, m = self.data, self.model
        mujoco.mj_resetData(m, d)
        Ff, Fr = axle_static_loads(self.params)
        front, rear = self.tire_sets
        pf, pr = front.at(Ff / 2).in_plane, rear.at(Fr / 2).in_plane
        zr = pr.R - Fr / 2 / pr.k_tot
        zf = pf.R - Ff / 2 / pf.k_tot
        h = 0.0
        if self.terrain.kind == K.PROFILE:
            h = float(self.terrain.height(x0_m))
        pitch = math.atan2((zr - pr.R) - (zf - pf.R), self.params.wheelbase_m)
        d.qpos[0:3] = (x0_m, 0.0, h + zr)
        d.qpos[3:7] = (math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0)
        # sidewall preload of the static load
        for n, ax, _ in WHEELS:
            p = pf if ax == 0 else pr
            F = (Ff if ax == 0 else Fr) / 2
            d.qpos[m.joint(f"bz_{n}").qposadr[0]] = -(F - p.m_b * 9.81) / p.k_bz
        if speed_m_per_s:
            d.qvel[0] = speed_m_per_s
            for n, ax, _ in WHEELS:
                p = pf if ax == 0 else pr
                om = speed_m_per_s / (p.R - (Ff if ax == 0 else Fr) / 2 / p.k_vr / 3)
                d.qvel[m.joint(f"spin_rim_{n}").dofadr[0]] = om
                d.qvel[m.joint(f"spin_belt_{n}").dofadr[0]] = om
        self.ws[:, K.S_U] = 0.0
        self.ws[:, K.S_V] = 0.0
        self.ws[:, K.S_Z] = 0.0
        self.ws[:, K.S_DZ] = 0.0
        self.ws[:, K.S_FZ] = [(Ff if ax == 0 else Fr) / 2 for _, ax, _ in WHEELS]
        mujoco.mj_forward(m, d)

    # ------------------------------------------------------------------ inputs
    def set_steer(self, angle_rad: float) -> None:
        """Single-track (bicycle) steering angle (rad, + left); the kernel applies Ackermann."""
        self.vc[K.C_STEER] = angle_rad

    def _servo_gain(self, kv: float) -> None:
        for w in range(len(WHEELS)):
            a = self.wi[w, K.WI_SERVO]
            g = kv if self.wi[w, K.WI_DRIVEN] else 0.0
            self.model.actuator_gainprm[a, 0] = g
            self.model.actuator_biasprm[a, 2] = -g

    def set_drive_torque(self, torque_N_m: float) -> None:
        """Total drive torque (N m), split equally over the driven wheels (open differentials)."""
        if self.vc[K.C_MODE] != K.MODE_TORQUE:
            self._servo_gain(0.0)
        self.vc[K.C_MODE] = K.MODE_TORQUE
        self.vc[K.C_DRIVE] = torque_N_m

    def set_wheel_speed(self, rim_speed_m_per_s: float, gain_N_m_s: float = 2.0e5) -> None:
        """Servo every driven wheel to the circumferential speed ``omega R_e = rim_speed`` (m/s)
        with a velocity actuator of gain ``gain`` (N m per rad/s, integrated implicitly): a
        locked driveline (4WD: front and rear at the same circumferential speed)."""
        self.vc[K.C_MODE] = K.MODE_SPEED
        self.vc[K.C_DRIVE] = rim_speed_m_per_s
        self._servo_gain(gain_N_m_s)

    def wheel_torques(self) -> np.ndarray:
        """Drive torque on each rim (N m) of the last step (motor plus speed servo)."""
        f = self.data.actuator_force
        return f[self.wi[:, K.WI_MOTOR]] + f[self.wi[:, K.WI_SERVO]]

    def rim_speeds(self) -> np.ndarray:
        """Spin rate of each rim relative to its hub (rad/s): the driveline speed."""
        return self.data.qvel[self._rim_dof]

    def set_drawbar(self, force_N: float) -> None:
        """Horizontal drawbar pull (N) at the hitch, backwards along the chassis heading."""
        self.vc[K.C_DRAWBAR] = force_N

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps: ``mj_step1``, compiled tire forces, ``mj_step2``."""
        m, d = self.model, self.data
        if self.plain_contacts:
            for _ in range(n):
                self._apply_plain()
                mujoco.mj_step(m, d)
            return
        K.run_steps(int(n), self._step1, self._step2, m._address, d._address, *self._args)

    def step_python(self, n: int = 1) -> None:
        """As :meth:`step`, with the loop in Python (``mj_step1``, kernel, ``mj_step2``): the
        reference that the compiled loop must reproduce exactly."""
        m, d = self.model, self.data
        f = K.tire_forces
        for _ in range(n):
            mujoco.mj_step1(m, d)
            f(*self._args)
            mujoco.mj_step2(m, d)

    def _apply_plain(self) -> None:
        # drive and steering inputs only (MuJoCo computes the contacts)
        d = self.data
        dl = self.vc[K.C_STEER]
        d.ctrl[self.vi[K.V_STEER_L]] = dl
        d.ctrl[self.vi[K.V_STEER_R]] = dl
        for w in range(len(WHEELS)):
            d.ctrl[self.wi[w, K.WI_MOTOR]] = (self.vc[K.C_DRIVE] / self.vi[K.V_NDRIVEN]
                                              if self.wi[w, K.WI_DRIVEN] else 0.0)

    # ------------------------------------------------------------------ read-out
    @property
    def time(self) -> float:
        return float(self.data.time)

    def chassis_velocity(self) -> np.ndarray:
        """Linear velocity (m/s, world) of the chassis frame origin (rear axle centre)."""
        return self.data.qvel[0:3].copy()

    def chassis_yaw_rate(self) -> float:
        """Yaw rate (rad/s, world z)."""
        return float(self.data.cvel[self.vi[K.V_CHASSIS], 2])

    def outputs(self) -> dict[str, np.ndarray]:
        """Per-wheel outputs of the last step: name -> array of 4 (wheel order fl, fr, rl, rr)."""
        return {name: self.wo[:, i].copy() for i, name in enumerate(OUTPUT_NAMES)}

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counters that are non-zero."""
        out = {}
        for i in range(int(mujoco.mjtWarning.mjNWARNING)):
            if self.data.warning[i].number:
                out[mujoco.mjtWarning(i).name] = int(self.data.warning[i].number)
        return out

    def total_mass_kg(self) -> float:
        return float(self.model.body_subtreemass[self.vi[K.V_CHASSIS]])

    def static_axle_loads(self) -> tuple[float, float]:
        """Front and rear axle loads (N) of the compiled model by statics: the weight of the
        whole tractor split by its centre of mass between the axle contact points."""
        m, d = self.model, self.data
        ch = self.vi[K.V_CHASSIS]
        W = m.body_subtreemass[ch] * 9.81
        h = d.xmat[ch].reshape(3, 3)[:, 0]  # chassis heading
        xc = d.subtree_com[ch] @ h
        xf = 0.5 * (d.xpos[m.body("belt_fl").id] + d.xpos[m.body("belt_fr").id]) @ h
        xr = 0.5 * (d.xpos[m.body("belt_rl").id] + d.xpos[m.body("belt_rr").id]) @ h
        Ff = W * (xc - xr) / (xf - xr)
        return float(Ff), float(W - Ff)

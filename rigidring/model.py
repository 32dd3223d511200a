"""The rigid-ring tire model: named states, inputs and outputs, equations of motion, simulation.

Degrees of freedom (SI, wheel frame: x forward, y left, z up; rotations positive about +y
and +x, so forward rolling has ``omega > 0``):

* rim (wheel hub): ``x_a, z_a, theta_a, y_a``; each is *free* (driven by a spindle force or the
  drive torque, with gravity) or *prescribed* (follows an input acceleration, default 0, i.e.
  constant velocity from the initial state);
* rigid belt: ``x_b, z_b, theta_b`` in plane, ``y_b`` and ``gamma_b`` (rotation about x) out of
  plane, joined to the rim by sidewall springs and dampers ``k_bx, c_bx, k_bz, c_bz,
  k_btheta, c_btheta, k_by, c_by, k_bgamma, c_bgamma`` (rim camber ``gamma_a`` is an input);
* contact (massless): normal force from the residual spring ``k_vr, c_vr`` in series with the
  soil ``k_soil`` (unilateral, :func:`rigidring.contact.vertical_contact_force`); longitudinal
  tread deflection ``u_x`` (tread spring ``k_cx`` in series with the slip damper ``k_k/|V|``,
  relaxation length ``sigma_x = k_k / k_cx``); lateral tread deflection ``u_y`` (residual lateral
  spring ``k_cy`` in series with the soil ``k_l_soil``, stiffness ``k_cy,eff``, and the slip
  damper ``k_f/|V|``, contact relaxation length ``sigma_c = k_f / k_cy,eff``). Both forces
  saturate at ``mu F_z``. Rolling resistance ``-rrc F_z R_e`` (signed by the belt's spin ``omega_b``,
  smooth through 0, so its power is never positive) and the brush aligning moment act at the
  contact.

The rolling speed ``|V|`` of the relaxation equations is the spindle's forward speed
``|v_xa|`` (Pacejka 2012, eq. 7.7). The total lateral relaxation length of the tire on the
ground is then ``k_f / k_l,tot`` (the structural compliance of the sidewall adds
``k_f (1/k_by + R^2/k_bgamma)`` to ``sigma_c``), which is how the reference study defines it
(``sigma = k_f / k_l_tot``); :attr:`RigidRingModel.relaxation_length_m` reports it.
``OutOfPlaneParams.sigma`` is not used by the equations: a consistent parameter set has
``sigma == relaxation_length_m``. For the HLFS set at 6 kN, 193 kPa on clayey loam the model
gives 0.123 m against the printed 0.064 m, because the study's ``k_l_tot_soil`` (420 kN/m)
exceeds its rigid-ground ``k_l`` (288 kN/m), which a soil spring in series cannot do.

Vertical damping on soil: the Kelvin-Voigt residual element (``k_vr, c_vr``) in series with the
soil (``k_soil, c_soil``) is replaced by one Kelvin-Voigt element with ``k_c = k_vr k_soil /
(k_vr + k_soil)`` and ``c_c = c_vr (k_c/k_vr)^2 + c_soil (k_c/k_soil)^2``, the series
combination exact to first order in the damping (low-frequency limit); on rigid ground
``k_c = k_vr``, ``c_c = c_vr`` exactly.

The equations are in :func:`rigidring._integrate.rhs_kernel`; :func:`rhs` is the pure
``rhs(t, x, u, params)`` wrapper used by ``solve_ivp`` and by the linearisation.

References
----------
Zegelaar, P.W.A., Pacejka, H.B. (1997). Dynamic tyre responses to brake torque variations.
Vehicle System Dynamics 27(S1).
Maurice, J.P. (2000). Short wavelength and dynamic tyre behaviour under lateral and combined
slip conditions. PhD thesis, TU Delft.
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., ch. 7 and 9.
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, ch. 6.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import MISSING, dataclass, field
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

from . import _integrate as K
from .contact import series_stiffness
from .params import InPlaneParams, OutOfPlaneParams, ParameterError, TireParams
from .road import EffectiveRoad, RoadProfile, effective_road

__all__ = ["STATES", "INPUTS", "OUTPUTS", "RIM_DOFS", "RigidRingModel", "Simulation", "rhs",
           "pack", "params_from_symbols", "ModelError"]

#: Names of the state vector entries, ``name_unittoken``.
STATES: tuple[str, ...] = (
    "x_a_m", "z_a_m", "theta_a_rad", "y_a_m", "x_b_m", "z_b_m", "theta_b_rad", "y_b_m",
    "gamma_b_rad",
    "vx_a_m_per_s", "vz_a_m_per_s", "omega_a_rad_per_s", "vy_a_m_per_s", "vx_b_m_per_s",
    "vz_b_m_per_s", "omega_b_rad_per_s", "vy_b_m_per_s", "omegax_b_rad_per_s",
    "u_x_m", "u_y_m",
)
#: Names of the inputs. Spindle forces act on free rim DOFs, accelerations on prescribed ones.
INPUTS: tuple[str, ...] = (
    "F_xa_N", "F_za_N", "T_a_N_m", "F_ya_N",
    "a_xa_m_per_s2", "a_za_m_per_s2", "alpha_a_rad_per_s2", "a_ya_m_per_s2",
    "psi_rad", "gamma_a_rad", "w_road_m", "wdot_road_m_per_s", "beta_road_rad",
)
#: Names of the outputs: contact forces (on the tire, at the ground), axle loads (tire on rim).
OUTPUTS: tuple[str, ...] = (
    "F_x_N", "F_y_N", "F_z_N", "M_z_N_m", "M_rr_N_m", "F_axle_x_N", "F_axle_z_N", "F_axle_y_N",
    "T_axle_N_m", "omega_a_rad_per_s", "omega_b_rad_per_s", "kappa_1", "alpha_t_rad",
    "deflection_m",
)
#: Rim degrees of freedom that can be free or prescribed.
RIM_DOFS: tuple[str, ...] = ("x", "z", "theta", "y")

assert len(STATES) == K.N_STATE and len(INPUTS) == K.N_INPUT and len(OUTPUTS) == K.N_OUTPUT


class ModelError(ValueError):
    """Bad model input: unknown state/input name, wrong vector length, bad rim specification."""


def params_from_symbols(values: Mapping[str, float | None]) -> TireParams:
    """Build :class:`TireParams` from a flat mapping of SI symbol values.

    Keys are the dataclass field names (``m_b``, ``k_bz``, ..., see :data:`rigidring.SYMBOLS`);
    fields shared by both sets (``m_a``, ``m_b``, ``R``) appear once. Unknown keys are an error.
    """
    f_in = set(InPlaneParams.__dataclass_fields__)
    f_out = set(OutOfPlaneParams.__dataclass_fields__)
    unknown = sorted(set(values) - f_in - f_out)
    if unknown:
        raise ParameterError(f"{unknown}: not rigid-ring parameter names; known: "
                             f"{sorted(f_in | f_out)}")
    missing = sorted(n for n in (f_in | f_out) if n not in values
                     and (InPlaneParams.__dataclass_fields__.get(n) or
                          OutOfPlaneParams.__dataclass_fields__.get(n)).default is
                     MISSING)
    if missing:
        raise ParameterError(f"{missing}: missing parameter values (SI)")
    ip = InPlaneParams(**{k: v for k, v in values.items() if k in f_in})
    op = OutOfPlaneParams(**{k: v for k, v in values.items() if k in f_out})
    return TireParams(ip, op)


def pack(params: TireParams, *, gravity_m_per_s2: float = 9.81, v_eps_m_per_s: float = 0.1,
         omega_eps_rad_per_s: float = 0.3) -> np.ndarray:
    """Flat SI parameter vector of the compiled kernels (layout in :mod:`rigidring._integrate`).

    Derived values: contact stiffness ``k_c`` and damping ``c_c`` (module docstring),
    ``sigma_x = k_k / k_cx``, lateral contact stiffness ``k_cy,eff = k_cy`` in series with
    ``k_l_soil``, ``sigma_c = k_f / k_cy,eff``.
    """
    ip: InPlaneParams = params.in_plane
    op: OutOfPlaneParams = params.out_of_plane
    p = np.zeros(K.N_PARAM)
    k_c = ip.k_contact
    if ip.k_soil is None:
        c_c = ip.c_vr
    else:
        c_c = ip.c_vr * (k_c / ip.k_vr) ** 2 + ip.c_soil * (k_c / ip.k_soil) ** 2
    k_cy = series_stiffness(op.k_cy, math.inf if op.k_l_soil is None else op.k_l_soil)
    p[K.P_MA] = ip.m_a
    p[K.P_MB] = ip.m_b
    p[K.P_IAY] = ip.I_ay
    p[K.P_IBY] = ip.I_by
    p[K.P_KBX] = ip.k_bx
    p[K.P_CBX] = ip.c_bx
    p[K.P_KBZ] = ip.k_bz
    p[K.P_CBZ] = ip.c_bz
    p[K.P_KBTH] = ip.k_btheta
    p[K.P_CBTH] = ip.c_btheta
    p[K.P_KC] = k_c
    p[K.P_CC] = c_c
    p[K.P_KCX] = ip.k_cx
    p[K.P_SIGX] = ip.k_k / ip.k_cx
    p[K.P_R] = ip.R
    p[K.P_RE] = ip.R_e
    p[K.P_MUX] = ip.mu_x
    p[K.P_RRC] = ip.rrc
    p[K.P_IBX] = op.I_bx
    p[K.P_KBY] = op.k_by
    p[K.P_CBY] = op.c_by
    p[K.P_KBGA] = op.k_bgamma
    p[K.P_CBGA] = op.c_bgamma
    p[K.P_KCY] = k_cy
    p[K.P_SIGY] = op.k_f / k_cy
    p[K.P_KF] = op.k_f
    p[K.P_KM] = op.k_M
    p[K.P_MUY] = op.mu_y
    p[K.P_G] = gravity_m_per_s2
    p[K.P_VEPS] = v_eps_m_per_s
    p[K.P_OMEPS] = omega_eps_rad_per_s
    p[K.P_RLAT] = op.R
    p[K.P_INV_MA] = 1.0 / ip.m_a
    p[K.P_INV_MB] = 1.0 / ip.m_b
    p[K.P_INV_IAY] = 1.0 / ip.I_ay
    p[K.P_INV_IBY] = 1.0 / ip.I_by
    p[K.P_INV_IBX] = 1.0 / op.I_bx
    p[K.P_ROAD_INV_DX] = 1.0
    p[K.P_INV_RE] = 1.0 / ip.R_e
    p[K.P_INV_SIGX] = 1.0 / p[K.P_SIGX]
    p[K.P_INV_SIGY] = 1.0 / p[K.P_SIGY]
    return p


def _rim_flags(rim) -> np.ndarray:
    if isinstance(rim, str):
        if rim == "fixed":
            free = ()
        elif rim == "free":
            free = RIM_DOFS
        else:
            free = (rim,)
    else:
        free = tuple(rim)
    bad = [d for d in free if d not in RIM_DOFS]
    if bad:
        raise ModelError(f"rim: unknown DOF(s) {bad}; expected 'fixed', 'free' or a subset of "
                         f"{RIM_DOFS} to leave free")
    return np.array([1 if d in free else 0 for d in RIM_DOFS], dtype=np.int64)


@dataclass
class Simulation:
    """A simulated run: times (s), states and outputs, with their names."""

    t_s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    method: str
    dt_s: float | None = None
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        """A column by name (state or output), e.g. ``sim["F_axle_z_N"]``."""
        if name == "t_s":
            return self.t_s
        if name in STATES:
            return self.x[:, STATES.index(name)]
        if name in OUTPUTS:
            return self.y[:, OUTPUTS.index(name)]
        raise ModelError(f"{name!r}: not a state or output; states {STATES}, outputs {OUTPUTS}")

    def to_csv(self, path: str | Path, columns: Iterable[str] | None = None) -> Path:
        """Write ``t_s`` and the named columns (default all states and outputs); JSON sidecar
        ``<path>.json`` holds ``meta`` (parameters, inputs, integrator)."""
        path = Path(path)
        names = list(columns) if columns is not None else list(STATES) + list(OUTPUTS)
        cols = [self.t_s] + [self[n] for n in names]
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t_s"] + names)
            for row in np.column_stack(cols):
                w.writerow([repr(float(v)) for v in row])
        sidecar = path.with_name(path.name + ".json")
        sidecar.write_text(json.dumps({"method": self.method, "dt_s": self.dt_s, **self.meta},
                                      indent=2, default=float))
        return path


class RigidRingModel:
    """Rigid-ring tire: parameters, rim constraints and road, with compiled and reference solvers.

    Parameters
    ----------
    params : TireParams
        In-plane and out-of-plane parameters, SI.
    rim : str or iterable of str
        ``"fixed"`` (default: every rim DOF prescribed), ``"free"`` (all free) or the free DOFs,
        a subset of ``("x", "z", "theta", "y")``.
    road : RoadProfile or EffectiveRoad or None
        Road under the tire; ``None`` is flat at height 0. A :class:`RoadProfile` is turned into
        its effective input with :func:`rigidring.road.effective_road` (``envelop`` chooses).
    envelop : bool
        Use the enveloping two-point follower (default) or the raw profile.
    gravity_m_per_s2 : float
        Gravity (default 9.81 m/s^2); 0 for free-vibration checks about the unloaded state.
    v_eps_m_per_s, omega_eps_rad_per_s : float
        Regularisation speeds of the slip ratio output and the rolling-resistance moment
        (default 0.1 m/s and 0.3 rad/s: the moment is 99.5 % of its rolling value at 1 m/s;
        near rest it acts as a rotational damper ``rrc F_z R_e / omega_eps`` on the belt,
        which both fixed-step schemes resolve at dt = 0.1 ms).
    """

    states = STATES
    inputs = INPUTS
    outputs = OUTPUTS

    def __init__(self, params: TireParams, *, rim="fixed",
                 road: RoadProfile | EffectiveRoad | None = None, envelop: bool = True,
                 gravity_m_per_s2: float = 9.81, v_eps_m_per_s: float = 0.1,
                 omega_eps_rad_per_s: float = 0.3):
        if not isinstance(params, TireParams):
            raise ModelError(f"params: expected TireParams, got {type(params).__name__}")
        self.params = params
        self.rim = tuple(d for d, f in zip(RIM_DOFS, _rim_flags(rim)) if f)
        self.flags = _rim_flags(rim)
        self.p = pack(params, gravity_m_per_s2=gravity_m_per_s2, v_eps_m_per_s=v_eps_m_per_s,
                      omega_eps_rad_per_s=omega_eps_rad_per_s)
        for k, f in zip(K.P_FREE, self.flags):
            self.p[k] = float(f)
        if road is None:
            eff = EffectiveRoad(0.0, 1.0, np.zeros(0), np.zeros(0), np.zeros(0))
        elif isinstance(road, RoadProfile):
            eff = effective_road(road, R_m=params.in_plane.R, a_m=params.in_plane.a,
                                 envelop=envelop)
        elif isinstance(road, EffectiveRoad):
            eff = road
        else:
            raise ModelError(f"road: expected RoadProfile, EffectiveRoad or None, got {road!r}")
        self.road = eff
        self.road_table = np.ascontiguousarray(np.vstack([eff.w_m, eff.dw_dx_1, eff.beta_rad]))
        self.p[K.P_ROAD_X0] = float(eff.x0_m)
        self.p[K.P_ROAD_INV_DX] = 1.0 / float(eff.dx_m)

    # ---- derived quantities
    @property
    def relaxation_length_m(self) -> float:
        """Total lateral relaxation length of the model on the ground (m):
        ``k_f / k_l,tot`` with ``1/k_l,tot = 1/k_by + R^2/k_bgamma + 1/k_cy,eff``."""
        op = self.params.out_of_plane
        comp = 1 / op.k_by + op.R ** 2 / op.k_bgamma + 1 / self.p[K.P_KCY]
        return op.k_f * comp

    # ---- vectors by name
    def input_vector(self, values: Mapping[str, float] | None = None, **kw) -> np.ndarray:
        """Input vector from names (``INPUTS``); unnamed inputs are 0."""
        return _vector(INPUTS, {**(values or {}), **kw}, "input")

    def state_vector(self, values: Mapping[str, float] | None = None, **kw) -> np.ndarray:
        """State vector from names (``STATES``); unnamed states are 0."""
        return _vector(STATES, {**(values or {}), **kw}, "state")

    # ---- equations
    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``dx/dt`` at state ``x`` and input ``u`` (the model is autonomous: ``t`` unused)."""
        dxdt = np.empty(K.N_STATE)
        K.rhs_kernel(_as_state(x), _as_input(u), self.p, self.road_table, dxdt)
        return dxdt

    def output(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Output vector (``OUTPUTS``) at state ``x`` and input ``u``."""
        y = np.empty(K.N_OUTPUT)
        K.outputs_kernel(_as_state(x), _as_input(u), self.p, self.road_table, y)
        return y

    def energy(self, x: np.ndarray, u: np.ndarray | None = None) -> float:
        """Mechanical energy (J): kinetic + sidewall, contact and tread springs + gravity, minus
        the potential of constant spindle forces and drive torque on free rim DOFs (``u``).

        Conserved when every damper is zero, ``rrc = 0``, the spindle is at rest in x (so the
        slip damper ``k/|V|`` is open) and the inputs are constant.
        """
        p = self.p
        x = _as_state(x)
        u = np.zeros(K.N_INPUT) if u is None else _as_input(u)
        ip, op = self.params.in_plane, self.params.out_of_plane
        kin = 0.5 * (ip.m_a * (x[K.VX_A] ** 2 + x[K.VZ_A] ** 2 + x[K.VY_A] ** 2)
                     + ip.I_ay * x[K.OM_A] ** 2
                     + ip.m_b * (x[K.VX_B] ** 2 + x[K.VZ_B] ** 2 + x[K.VY_B] ** 2)
                     + ip.I_by * x[K.OM_B] ** 2 + op.I_bx * x[K.OMX_B] ** 2)
        pot = 0.5 * (p[K.P_KBX] * (x[K.X_B] - x[K.X_A]) ** 2
                     + p[K.P_KBZ] * (x[K.Z_B] - x[K.Z_A]) ** 2
                     + p[K.P_KBTH] * (x[K.TH_B] - x[K.TH_A]) ** 2
                     + p[K.P_KBY] * (x[K.Y_B] - x[K.Y_A]) ** 2
                     + p[K.P_KBGA] * (x[K.GA_B] - u[K.IN_GAMMA]) ** 2
                     + p[K.P_KCX] * x[K.U_X] ** 2 + p[K.P_KCY] * x[K.U_Y] ** 2)
        w = K.road_at(x[K.X_B], p[K.P_ROAD_X0], p[K.P_ROAD_INV_DX], self.road_table[K.ROAD_W])
        d = w - (x[K.Z_B] - p[K.P_R])
        if d > 0:
            pot += 0.5 * p[K.P_KC] * d * d
        g = p[K.P_G]
        grav = g * ip.m_b * x[K.Z_B]
        if self.flags[K.F_Z]:
            grav += g * ip.m_a * x[K.Z_A] - u[K.IN_FZA] * x[K.Z_A]
        if self.flags[K.F_X]:
            grav -= u[K.IN_FXA] * x[K.X_A]
        if self.flags[K.F_TH]:
            grav -= u[K.IN_TA] * x[K.TH_A]
        if self.flags[K.F_Y]:
            grav -= u[K.IN_FYA] * x[K.Y_A]
        return float(kin + pot + grav)

    # ---- operating points
    def steady_state(self, load_N: float, *, speed_m_per_s: float = 0.0,
                     drive_torque_N_m: float = 0.0, psi_rad: float = 0.0,
                     gamma_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """State and input of steady rolling (or standing) on a flat road at height 0.

        ``load_N`` is the normal contact force (N). The rim is placed so that every free DOF is
        in equilibrium with the returned spindle forces (``F_za_N`` carries the load minus the
        wheel weight, ``F_xa_N`` the rolling resistance and drive force, ``F_ya_N`` the lateral
        force). Tread deflections take their steady values: ``F_x = (T + M_rr)/R_e`` and
        ``F_y = k_f tan(psi)``, each limited to ``mu F_z``.

        Returns
        -------
        x0 : ndarray, u0 : ndarray
        """
        if not (math.isfinite(load_N) and load_N > 0):
            raise ModelError(f"load_N: must be > 0 (N), got {load_N!r}")
        p = self.p
        ip = self.params.in_plane
        g = p[K.P_G]
        V = float(speed_m_per_s)
        x = np.zeros(K.N_STATE)
        u = np.zeros(K.N_INPUT)
        d = load_N / p[K.P_KC]
        x[K.Z_B] = p[K.P_R] - d
        f_sz = ip.m_b * g - load_N  # sidewall force on the belt
        x[K.Z_A] = x[K.Z_B] + f_sz / p[K.P_KBZ]
        # The rolling-resistance moment is signed by the belt spin, which the steady slip sets:
        # a fixed point, contractive because the moment saturates (a few passes suffice).
        omega = V / p[K.P_RE]
        for _ in range(50):
            m_rr = float(K.rolling_resistance_moment(p[K.P_RRC], load_N, p[K.P_RE], omega,
                                                     p[K.P_OMEPS]))
            fx = (drive_torque_N_m + m_rr) / p[K.P_RE]
            fx = max(-p[K.P_MUX] * load_N, min(p[K.P_MUX] * load_N, fx))
            omega_new = (V + abs(V) * fx / p[K.P_KCX] / p[K.P_SIGX]) / p[K.P_RE]
            if omega_new == omega:
                break
            omega = omega_new
        fy = self.params.out_of_plane.k_f * math.tan(psi_rad) * (1.0 if V >= 0 else -1.0)
        fy = max(-p[K.P_MUY] * load_N, min(p[K.P_MUY] * load_N, fy))
        u_x = fx / p[K.P_KCX]
        u_y = fy / p[K.P_KCY]
        x[K.U_X] = u_x
        x[K.U_Y] = u_y
        # longitudinal: belt offset by the tread force, spin set by the steady slip
        x[K.X_B] = fx / p[K.P_KBX]
        x[K.VX_A] = x[K.VX_B] = V
        x[K.OM_A] = x[K.OM_B] = (V + abs(V) * u_x / p[K.P_SIGX]) / p[K.P_RE]
        # wind-up carries the drive torque
        x[K.TH_B] = -drive_torque_N_m / p[K.P_KBTH]
        # lateral: sidewall translation and camber carry F_y
        x[K.Y_B] = fy / p[K.P_KBY]
        x[K.GA_B] = gamma_rad + p[K.P_RLAT] * fy / p[K.P_KBGA]
        u[K.IN_FZA] = f_sz + ip.m_a * g
        u[K.IN_FXA] = -fx
        u[K.IN_TA] = drive_torque_N_m
        u[K.IN_FYA] = -fy
        u[K.IN_PSI] = psi_rad
        u[K.IN_GAMMA] = gamma_rad
        return x, u

    # ---- simulation
    def simulate(self, t_end_s: float, x0: np.ndarray, u=None, *, dt_s: float = 1e-4,
                 stride: int = 1, method: str = "rk4", rtol: float = 1e-10,
                 atol: float = 1e-12, max_step_s: float | None = None) -> Simulation:
        """Simulate from ``x0`` over ``[0, t_end_s]``.

        Parameters
        ----------
        t_end_s : float (s)
        x0 : array (``STATES``)
        u : array, mapping, callable or None
            Constant input vector / name mapping, or ``u(t) -> array`` sampled every ``dt_s``
            and interpolated linearly (for both methods, so they see the same input).
        dt_s : float (s)
            Fixed step of the compiled integrators (default 1e-4 s), and output interval.
        stride : int
            Keep every ``stride``-th step (default 1).
        method : {"rk4", "verlet", "solve_ivp"}
            ``"rk4"`` (default): compiled classical RK4, 4 rhs evaluations per step, global
            error O(dt^4), the accurate path. ``"verlet"``: compiled real-time scheme, one rhs
            evaluation per step, second order, symplectic without damping, exact tread
            relaxation (:func:`rigidring._integrate.integrate_verlet`; stable for
            ``omega dt < 2``). ``"solve_ivp"``: the reference path
            ``scipy.integrate.solve_ivp`` (DOP853 with ``rtol``, ``atol``) on the same
            ``rhs``, evaluated at the same times.
        """
        if not (t_end_s > 0 and dt_s > 0):
            raise ModelError("t_end_s and dt_s must be > 0 (s)")
        n_steps = int(round(t_end_s / dt_s))
        stride = max(1, int(stride))
        u_t0, u_dt, u_table = self._input_table(u, n_steps, dt_s)
        x0 = _as_state(x0).copy()
        if method in _FIXED_STEP:
            n_out = n_steps // stride + 1
            xs = np.empty((n_out, K.N_STATE))
            ys = np.empty((n_out, K.N_OUTPUT))
            _FIXED_STEP[method](x0, 0.0, dt_s, n_steps, stride, self.p, self.road_table,
                                u_t0, u_dt, u_table, xs, ys)
            t = dt_s * stride * np.arange(n_out)
            return Simulation(t, xs, ys, method, dt_s)
        if method == "solve_ivp":
            from scipy.integrate import solve_ivp

            t_eval = dt_s * stride * np.arange(n_steps // stride + 1)
            u_buf = np.empty(K.N_INPUT)
            p, road = self.p, self.road_table

            def fun(t, x):
                K.input_at(t, u_t0, u_dt, u_table, u_buf)
                dxdt = np.empty(K.N_STATE)
                K.rhs_kernel(x, u_buf, p, road, dxdt)
                return dxdt

            sol = solve_ivp(fun, (0.0, t_eval[-1]), x0, method="DOP853", t_eval=t_eval,
                            rtol=rtol, atol=atol,
                            max_step=np.inf if max_step_s is None else max_step_s)
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed: {sol.message}")
            xs = sol.y.T.copy()
            ys = np.empty((xs.shape[0], K.N_OUTPUT))
            for i, t in enumerate(sol.t):
                K.input_at(t, u_t0, u_dt, u_table, u_buf)
                K.outputs_kernel(xs[i], u_buf, p, road, ys[i])
            return Simulation(sol.t, xs, ys, "solve_ivp", None, {"nfev": int(sol.nfev)})
        raise ModelError(f"method: expected one of {tuple(_FIXED_STEP) + ('solve_ivp',)}, "
                         f"got {method!r}")

    def _input_table(self, u, n_steps: int, dt_s: float):
        if u is None:
            return 0.0, 1.0, np.zeros((1, K.N_INPUT))
        if callable(u):
            t = dt_s * np.arange(n_steps + 1)
            table = np.array([_as_input(u(ti)) for ti in t])
            return 0.0, dt_s, np.ascontiguousarray(table)
        if isinstance(u, Mapping):
            u = self.input_vector(u)
        return 0.0, 1.0, _as_input(u).reshape(1, -1).copy()


#: Compiled fixed-step integrators by ``method`` name (same signature).
_FIXED_STEP = {"rk4": K.integrate_rk4, "verlet": K.integrate_verlet}


def rhs(t: float, x: np.ndarray, u: np.ndarray, params: RigidRingModel | TireParams
        ) -> np.ndarray:
    """Equations of motion ``dx/dt = f(t, x, u; params)`` as a pure function.

    ``params`` is a :class:`RigidRingModel` (parameters, rim constraints, road) or a
    :class:`TireParams` (rim fixed, flat road).
    """
    model = params if isinstance(params, RigidRingModel) else RigidRingModel(params)
    return model.rhs(t, x, u)


def _vector(names: tuple[str, ...], values: Mapping[str, float], what: str) -> np.ndarray:
    v = np.zeros(len(names))
    for k, val in values.items():
        if k not in names:
            raise ModelError(f"{k!r}: not a model {what}; expected one of {names}")
        v[names.index(k)] = float(val)
    return v


def _as_state(x) -> np.ndarray:
    x = np.ascontiguousarray(x, dtype=float)
    if x.shape != (K.N_STATE,):
        raise ModelError(f"state vector: expected shape ({K.N_STATE},) ordered as {STATES}, "
                         f"got {x.shape}")
    return x


def _as_input(u) -> np.ndarray:
    u = np.ascontiguousarray(u, dtype=float)
    if u.shape != (K.N_INPUT,):
        raise ModelError(f"input vector: expected shape ({K.N_INPUT},) ordered as {INPUTS}, "
                         f"got {u.shape}")
    return u


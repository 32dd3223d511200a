"""Linearisation of the rigid-ring tire to a python-control ``StateSpace``; modes, FRFs, decays.

The Jacobians ``A = df/dx``, ``B = df/du``, ``C = dg/dx``, ``D = dg/du`` of the compiled
equations of motion (:func:`rigidring.model.rhs`) and outputs are taken by central differences
at an operating point. The model is piecewise linear about a contact operating point (springs,
dampers, relaxation ``|V| u / sigma`` at ``V != 0``, saturation inactive), so central
differences are exact up to round-off there; at nonlinear points (rolling-resistance
regularisation, road slope trigonometry) the truncation error is O(h^2) with ``h ~ 1e-6``
relative.

States of prescribed rim DOFs (position and velocity) are dropped by default: they are fixed by
the rig, not dynamics. Inputs and outputs are kept by name.

References
----------
Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed., ch. 9 (rigid-ring modes).
python-control developers (2024). python-control 0.10 documentation: ``ss``, ``frequency_response``,
``step_response``, ``initial_response``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import _integrate as K
from .model import INPUTS, OUTPUTS, STATES, ModelError, RigidRingModel

__all__ = ["linearize", "Mode", "modes", "frf", "step", "free_decay", "decay_estimate",
           "MODE_NAMES"]

#: Descriptive names of the coordinates, used to name modes by their dominant coordinate.
MODE_NAMES = {
    "x_a_m": "rim fore-aft", "z_a_m": "rim vertical", "theta_a_rad": "rim rotation",
    "y_a_m": "rim lateral", "x_b_m": "belt fore-aft", "z_b_m": "belt vertical",
    "theta_b_rad": "belt wind-up (rotation about y)", "y_b_m": "belt lateral",
    "gamma_b_rad": "belt camber (rotation about x)",
    "u_x_m": "longitudinal tread relaxation", "u_y_m": "lateral tread relaxation",
}

_RIM_STATES = {"x": ("x_a_m", "vx_a_m_per_s"), "z": ("z_a_m", "vz_a_m_per_s"),
               "theta": ("theta_a_rad", "omega_a_rad_per_s"), "y": ("y_a_m", "vy_a_m_per_s")}


def _jacobian(f, z0: np.ndarray, rel: float = 1e-6) -> np.ndarray:
    f0 = f(z0)
    J = np.empty((f0.size, z0.size))
    for j in range(z0.size):
        h = rel * max(1.0, abs(z0[j]))
        zp = z0.copy()
        zm = z0.copy()
        zp[j] += h
        zm[j] -= h
        J[:, j] = (f(zp) - f(zm)) / (2.0 * h)
    return J


def linearize(model: RigidRingModel, x0: np.ndarray, u0: np.ndarray, *,
              states: Sequence[str] | None = None, inputs: Sequence[str] | None = None,
              outputs: Sequence[str] | None = None, name: str = "rigid_ring"):
    """Linear state-space model about ``(x0, u0)`` as a named ``control.StateSpace``.

    Parameters
    ----------
    model : RigidRingModel
    x0, u0 : arrays (``STATES``, ``INPUTS``)
        Operating point, e.g. from :meth:`RigidRingModel.steady_state`. It need not be an
        equilibrium (the linear model then describes deviations about the tangent).
    states : names, optional
        States to keep (default: all but those of prescribed rim DOFs).
    inputs, outputs : names, optional
        Inputs and outputs to keep (default: all).

    Returns
    -------
    control.StateSpace
        With ``states``, ``inputs``, ``outputs`` named as in :mod:`rigidring.model`.
    """
    import control

    x0 = np.asarray(x0, float)
    u0 = np.asarray(u0, float)
    if states is None:
        drop = {s for d, pair in _RIM_STATES.items() if d not in model.rim for s in pair}
        states = [s for s in STATES if s not in drop]
    inputs = list(INPUTS) if inputs is None else list(inputs)
    outputs = list(OUTPUTS) if outputs is None else list(outputs)
    for kind, names, known in (("state", states, STATES), ("input", inputs, INPUTS),
                               ("output", outputs, OUTPUTS)):
        bad = [n for n in names if n not in known]
        if bad:
            raise ModelError(f"{bad}: not model {kind}s; expected names from {known}")
    si = [STATES.index(s) for s in states]
    ui = [INPUTS.index(s) for s in inputs]
    oi = [OUTPUTS.index(s) for s in outputs]

    def with_x(z):
        x = x0.copy()
        x[si] = z
        return x

    def with_u(v):
        u = u0.copy()
        u[ui] = v
        return u

    A = _jacobian(lambda z: model.rhs(0.0, with_x(z), u0)[si], x0[si])
    B = _jacobian(lambda v: model.rhs(0.0, x0, with_u(v))[si], u0[ui])
    C = _jacobian(lambda z: model.output(0.0, with_x(z), u0)[oi], x0[si])
    D = _jacobian(lambda v: model.output(0.0, x0, with_u(v))[oi], u0[ui])
    return control.ss(A, B, C, D, states=list(states), inputs=inputs, outputs=outputs,
                      name=name)


@dataclass(frozen=True)
class Mode:
    """One eigen-mode of a linear model.

    ``frequency_Hz`` is the undamped natural frequency ``|lambda| / 2 pi`` (0 for a real,
    first-order mode), ``damped_frequency_Hz`` is ``|Im lambda| / 2 pi``, ``damping_ratio``
    is ``-Re lambda / |lambda|`` (1 for a real mode), ``time_constant_s`` is ``-1/Re lambda``.
    ``shape`` maps state names to the complex eigenvector entries (largest weighted entry 1).
    """

    name: str
    eigenvalue: complex
    frequency_Hz: float
    damped_frequency_Hz: float
    damping_ratio: float
    time_constant_s: float
    dominant_state: str
    shape: dict

    @property
    def omega_n_rad_per_s(self) -> float:
        return 2 * np.pi * self.frequency_Hz

    def as_dict(self) -> dict:
        return {"name": self.name, "frequency_Hz": self.frequency_Hz,
                "damped_frequency_Hz": self.damped_frequency_Hz,
                "damping_ratio": self.damping_ratio, "time_constant_s": self.time_constant_s,
                "dominant_state": self.dominant_state,
                "eigenvalue_real_per_s": float(self.eigenvalue.real),
                "eigenvalue_imag_rad_per_s": float(self.eigenvalue.imag)}


def _weights(model: RigidRingModel | None, states: Sequence[str]) -> np.ndarray:
    """sqrt(mass) per state for velocity states, sqrt(stiffness) for tread states: the modal
    energy of a coordinate is then proportional to (weight * |entry|)^2."""
    w = np.zeros(len(states))
    if model is None:
        return np.ones(len(states))
    ip, op = model.params.in_plane, model.params.out_of_plane
    p = model.p
    mass = {"vx_a_m_per_s": ip.m_a, "vz_a_m_per_s": ip.m_a, "omega_a_rad_per_s": ip.I_ay,
            "vy_a_m_per_s": ip.m_a, "vx_b_m_per_s": ip.m_b, "vz_b_m_per_s": ip.m_b,
            "omega_b_rad_per_s": ip.I_by, "vy_b_m_per_s": ip.m_b, "omegax_b_rad_per_s": op.I_bx}
    for i, s in enumerate(states):
        if s in mass:
            w[i] = np.sqrt(mass[s])
        elif s == "u_x_m":
            w[i] = np.sqrt(p[K.P_KCX])
        elif s == "u_y_m":
            w[i] = np.sqrt(p[K.P_KCY])
    return w


def _coordinate(state: str) -> str:
    """Position state of a velocity state (``vz_b_m_per_s`` -> ``z_b_m``)."""
    table = {"vx_a_m_per_s": "x_a_m", "vz_a_m_per_s": "z_a_m", "omega_a_rad_per_s": "theta_a_rad",
             "vy_a_m_per_s": "y_a_m", "vx_b_m_per_s": "x_b_m", "vz_b_m_per_s": "z_b_m",
             "omega_b_rad_per_s": "theta_b_rad", "vy_b_m_per_s": "y_b_m",
             "omegax_b_rad_per_s": "gamma_b_rad"}
    return table.get(state, state)


def modes(sys, model: RigidRingModel | None = None, *, zero_tol_per_s: float = 1e-6
          ) -> list[Mode]:
    """Eigen-modes of ``sys`` sorted by frequency (real modes last, by time constant).

    Zero eigenvalues (rigid-body motions, ignorable coordinates, frozen tread states) with
    ``|lambda| < zero_tol_per_s`` (1/s) are left out; each complex pair appears once. The mode
    is named after its dominant coordinate, by modal kinetic energy (``sqrt(m) |v|``) for
    oscillatory modes and by tread-spring energy for real ones (``model`` gives the masses;
    without it, raw magnitudes are compared).
    """
    A = np.asarray(sys.A)
    names = [s.name if hasattr(s, "name") else str(s) for s in _state_labels(sys)]
    lam, vec = np.linalg.eig(A)
    w = _weights(model, names)
    out = []
    for k, lk in enumerate(lam):
        if abs(lk) < zero_tol_per_s or lk.imag < -1e-12 * abs(lk):
            continue
        v = vec[:, k]
        score = np.abs(v) * w
        if not np.any(score > 0):
            score = np.abs(v)
        j = int(np.argmax(score))
        v = v / v[j] if v[j] != 0 else v
        dom = _coordinate(names[j])
        base = MODE_NAMES.get(dom, dom)
        real = abs(lk.imag) <= 1e-9 * abs(lk)
        wn = abs(lk)
        out.append(Mode(
            name=base + (" (real)" if real and not dom.startswith("u_") else ""),
            eigenvalue=complex(lk),
            frequency_Hz=0.0 if real else float(wn / (2 * np.pi)),
            damped_frequency_Hz=0.0 if real else float(abs(lk.imag) / (2 * np.pi)),
            damping_ratio=1.0 if real else float(-lk.real / wn),
            time_constant_s=float(-1.0 / lk.real) if lk.real != 0 else float("inf"),
            dominant_state=dom,
            shape={n: complex(c) for n, c in zip(names, v)},
        ))
    out.sort(key=lambda m: (m.frequency_Hz == 0.0, m.frequency_Hz or m.time_constant_s))
    return out


def _state_labels(sys):
    labels = getattr(sys, "state_labels", None)
    if labels is None:
        return [f"x[{i}]" for i in range(sys.nstates)]
    return labels


def frf(sys, input: str, output: str, omega_rad_per_s) -> np.ndarray:
    """Complex frequency response ``output / input`` at ``omega_rad_per_s`` (rad/s).

    Units: output unit per input unit, e.g. (rad/s)/(N m) for ``T_a_N_m -> omega_a_rad_per_s``.
    """
    A, B, C, D = (np.asarray(M) for M in (sys.A, sys.B, sys.C, sys.D))
    i = list(sys.input_labels).index(input)
    o = list(sys.output_labels).index(output)
    n = A.shape[0]
    omega = np.atleast_1d(np.asarray(omega_rad_per_s, float))
    out = np.empty(omega.size, complex)
    eye = np.eye(n)
    for k, wk in enumerate(omega):
        out[k] = C[o] @ np.linalg.solve(1j * wk * eye - A, B[:, i]) + D[o, i]
    return out


def step(sys, input: str, output: str, timepts):
    """Response of ``output`` to a unit step of ``input`` (``control.step_response``)."""
    import control

    i = list(sys.input_labels).index(input)
    o = list(sys.output_labels).index(output)
    resp = control.step_response(sys, timepts, input=i, output=o)
    return resp.time, np.squeeze(resp.outputs)


def free_decay(sys, x0_dev: dict, timepts, output: str | None = None):
    """Free response from the state deviation ``x0_dev`` (state name -> value) at rest inputs
    (``control.initial_response``); returns times and the outputs (or one named output)."""
    import control

    labels = list(sys.state_labels)
    X0 = np.zeros(sys.nstates)
    for k, v in x0_dev.items():
        if k not in labels:
            raise ModelError(f"{k!r}: not a state of this linear model; states {labels}")
        X0[labels.index(k)] = v
    resp = control.initial_response(sys, timepts, X0)
    if output is None:
        return resp.time, resp.outputs
    return resp.time, np.asarray(resp.outputs)[list(sys.output_labels).index(output)]


def decay_estimate(t_s: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Undamped natural frequency (Hz) and damping ratio of a single-mode free decay.

    ``y`` is the signal about its equilibrium. A first estimate from the zero crossings (damped
    period) and the logarithmic decrement of successive peaks is refined by a least-squares fit
    of ``A exp(-zeta omega_n t) cos(omega_d t + phi)`` (scipy ``curve_fit``); then
    ``omega_n = sqrt(s^2 + omega_d^2)`` and ``zeta = s / omega_n``.
    """
    from scipy.optimize import curve_fit

    t = np.asarray(t_s, float)
    y = np.asarray(y, float)
    s = np.signbit(y)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    if idx.size < 4:
        raise ValueError("decay_estimate: fewer than 4 zero crossings; record too short")
    tz = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    Td = 2 * np.mean(np.diff(tz))
    wd = 2 * np.pi / Td
    # peaks between crossings
    amps, tp = [], []
    for a, b in zip(idx[:-1], idx[1:]):
        k = a + 1 + int(np.argmax(np.abs(y[a + 1:b + 1])))
        amps.append(abs(y[k]))
        tp.append(t[k])
    slope = np.polyfit(tp, np.log(amps), 1)[0]
    sig = max(-slope, 0.0)
    phi0 = 0.0 if y[0] >= 0 else np.pi

    def model(tt, A, sg, w, ph):
        return A * np.exp(-sg * tt) * np.cos(w * tt + ph)

    popt, _ = curve_fit(model, t, y, p0=[abs(y[0]) or max(amps), sig, wd, phi0], maxfev=20000)
    sg, w = popt[1], abs(popt[2])
    wn = np.hypot(sg, w)
    return float(wn / (2 * np.pi)), float(sg / wn)

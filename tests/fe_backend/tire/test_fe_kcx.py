"""The vertical load of the tangential rigs (issue #4, k_cx mesh convergence): the shared
press stage and the servo that holds the study's dead vertical load."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fe_backend.rigs._ground import LoadServo, press_until_load


class _SpringRim:
    """A prescribed rim on a linear vertical spring ``F = k d`` (d: travel down), stepped
    like the explicit solver: the rim velocity array is read once per step, ``stop_when``
    is called at output times. Only the part of ``ExplicitSolver.run`` the press and the
    servo use."""

    def __init__(self, k_N_per_m: float, dt_s: float):
        self.k, self.dt, self.t, self.d = k_N_per_m, dt_s, 0.0, 0.0
        self.v = np.zeros(6)

    def force(self) -> float:
        return self.k * self.d

    def run(self, t_end_s, output_interval_s=None, probes=None, stop_when=None):
        n_out = max(1, int(round(output_interval_s / self.dt)))
        steps, hist = 0, {"t_s": [], "f_N": []}
        while self.t < t_end_s - 0.5 * self.dt:
            self.d -= self.v[2] * self.dt
            self.t += self.dt
            steps += 1
            if steps % n_out == 0:
                hist["t_s"].append(self.t)
                hist["f_N"].append(self.force())
                if stop_when is not None and stop_when(self):
                    break
        return {k: np.asarray(v) for k, v in hist.items()}


def test_press_stops_at_the_travel_the_spring_needs_for_the_load():
    """Pressing at a speed that rises as ``v (1 - cos(pi t / T)) / 2`` over ``T`` and is then
    constant, the travel is ``v (t - T / 2)`` after the blend; a spring of stiffness ``k``
    carries the load ``L`` at ``t = L / (k v) + T / 2``. The press must stop at the first
    output at or after that time (outputs every 10 steps of 1 us), leave the rim at rest and
    report the load reached; with a load out of reach within ``max_s`` it reports it was not
    reached."""
    k, v, blend, load = 3e5, 0.25, 0.01, 6000.0
    rim = _SpringRim(k, 1e-6)
    res, reached = press_until_load(rim, rim.v, rim.force, load, speed_m_per_s=v,
                                    blend_s=blend, max_s=0.3, output_interval_s=1e-5)
    t_closed = load / (k * v) + blend / 2
    assert reached
    assert rim.v[2] == 0.0
    assert t_closed <= rim.t < t_closed + 1e-5 + 1e-9
    assert rim.force() == pytest.approx(load, rel=2e-4)
    rim2 = _SpringRim(k, 1e-6)
    _, reached2 = press_until_load(rim2, rim2.v, rim2.force, load, speed_m_per_s=v,
                                   blend_s=blend, max_s=0.5 * t_closed, output_interval_s=1e-5)
    assert not reached2 and rim2.force() < load


@pytest.mark.parametrize("k_ratio", [1.0, 2.0, 0.5])
def test_load_servo_error_decays_with_the_closed_form_rate(k_ratio):
    """The servo prescribes ``v = -(L - F_f) / (k_est tau)`` with ``F_f`` the force's
    exponential average over ``tau_f``; on a spring ``F = k d`` the error ``e = L - F`` obeys
    ``tau_f tau' e'' + tau' e' + e = 0`` with ``tau' = tau k_est / k``. For ``tau' > 4
    tau_f`` (stiffness estimated right or too high) both roots are real and the slow one,
    ``s = (-tau' + sqrt(tau'^2 - 4 tau_f tau')) / (2 tau_f tau')``, is the decay rate of the
    error: measured from the error's logarithm over 3-8 tau' within 5 %. With the stiffness
    underestimated by half the roots are complex (a damped oscillation, envelope rate
    ``-1 / (2 tau_f)``): the loop stays stable. Every case ends within 0.1 % of the load."""
    k_true, tau, tau_f, load = 3e5, 0.01, 2e-3, 6000.0
    rim = _SpringRim(k_true, 1e-6)
    rim.d = 0.9 * load / k_true  # start 10 % low
    servo = LoadServo(load, rim.force, tau_s=tau, stiffness_N_per_m=k_ratio * k_true,
                      filter_s=tau_f)

    def stop(sv):
        sv.v[2] = servo.velocity(sv.t)
        return False

    h = rim.run(0.2, output_interval_s=2e-5, stop_when=stop)
    tp = tau * k_ratio
    disc = tp * tp - 4 * tau_f * tp
    e = np.abs(load - h["f_N"])
    if disc > 0:
        rate = (-tp + math.sqrt(disc)) / (2 * tau_f * tp)
        sel = (h["t_s"] > 3 * tp) & (h["t_s"] < 8 * tp)
        slope = np.polyfit(h["t_s"][sel], np.log(e[sel]), 1)[0]
        assert slope == pytest.approx(rate, rel=0.05)
    assert np.all(np.isfinite(h["f_N"]))
    assert abs(h["f_N"][-1] / load - 1) < 1e-3


def test_load_servo_rejects_non_positive_settings():
    """A servo with a zero time constant or stiffness estimate has no meaning: the error
    names the field."""
    with pytest.raises(ValueError, match="tau_s"):
        LoadServo(6000.0, lambda: 0.0, tau_s=0.0)
    with pytest.raises(ValueError, match="stiffness_N_per_m"):
        LoadServo(6000.0, lambda: 0.0, stiffness_N_per_m=-1.0)

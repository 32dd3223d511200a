"""The vertical load of the tangential rigs (issue #4, k_cx mesh convergence): the shared
press stage."""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend.rigs._ground import press_until_load


class _SpringRim:
    """A prescribed rim on a linear vertical spring ``F = k d`` (d: travel down), stepped
    like the explicit solver: the rim velocity array is read once per step, ``stop_when``
    is called at output times. Only the part of ``ExplicitSolver.run`` the press uses."""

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

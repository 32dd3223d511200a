"""Shared helpers of the studies: chunked stepping with a controller, CSV and PNG output."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .. import _kernels as K


def run(sim, seconds: float, control=None, every_steps: int = 10, record=None):
    """Step ``sim`` for ``seconds``, calling ``control(sim)`` and ``record(sim)`` every
    ``every_steps`` steps (the compiled loop runs in between)."""
    n = int(round(seconds / sim.model.opt.timestep))
    done = 0
    while done < n:
        k = min(every_steps, n - done)
        if control is not None:
            control(sim)
        sim.step(k)
        done += k
        if record is not None:
            record(sim)


class SpeedHold:
    """PI controller of the chassis forward speed acting on one input (drive torque or drawbar
    force): ``u = u0 + kp e + ki int e``, ``e = sign (v_target - v)``."""

    def __init__(self, v_target, kp, ki, u0=0.0, sign=1.0, dt=0.01):
        self.v, self.kp, self.ki, self.u0, self.sign, self.dt = v_target, kp, ki, u0, sign, dt
        self.i = 0.0

    def __call__(self, v):
        e = self.sign * (self.v - v)
        self.i += e * self.dt
        return self.u0 + self.kp * e + self.ki * self.i


def forward_speed(sim) -> float:
    """Chassis speed (m/s) along its heading."""
    d = sim.data
    ch = sim.vi[K.V_CHASSIS]
    h = d.xmat[ch].reshape(3, 3)[:, 0]
    return float(d.qvel[0] * h[0] + d.qvel[1] * h[1])


def write_csv(path: Path, columns: dict) -> Path:
    """Write equal-length columns (names carry their unit token) to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(columns)
    data = [np.asarray(columns[n], float).ravel() for n in names]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*data):
            w.writerow([repr(float(x)) for x in row])
    return path


def write_json(path: Path, obj: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=2, allow_nan=False), encoding="utf-8")
    return path


def plot(path: Path, x, ys: dict, xlabel: str, ylabel: str, title: str) -> Path:
    """Line plot of several series against ``x`` (matplotlib, Agg backend)."""
    try:
        import matplotlib
    except ImportError:
        raise ImportError("PNG plots need matplotlib: pip install 'rigidring[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    for label, y in ys.items():
        ax.plot(x, y, "o-" if len(np.atleast_1d(x)) < 30 else "-", label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path

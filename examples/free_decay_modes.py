"""Free-decay modes of the HLFS rigid ring: simulate, identify, compare with the linear model.

For each belt coordinate the rim is held fixed and the belt released from a small offset; the
compiled RK4 run (dt = 0.1 ms) is identified by a damped-cosine fit
(:func:`rigidring.linear.decay_estimate`) and compared with the eigenvalues of the linearised
model (:func:`rigidring.linear.modes`). The vertical mode is taken standing on the ground
(sidewall and residual springs in parallel), the others with the tire lifted off the ground
(MF-Swift's FREQ_* definition: belt on its sidewall springs only).

    python examples/free_decay_modes.py [--json]
"""

from __future__ import annotations

import argparse
import json
import warnings

import numpy as np

from rigidring import linear
from rigidring._integrate import P_G
from rigidring.model import RigidRingModel

#: (state, on the ground?, offset in SI, simulated time in s)
CASES = (
    ("z_b_m", True, 1e-3, 0.4),
    ("x_b_m", False, 1e-3, 0.5),
    ("theta_b_rad", False, 1e-3, 2.0),
    ("y_b_m", False, 1e-3, 0.6),
    ("gamma_b_rad", False, 1e-3, 0.8),
)


def hlfs_params(load_N: float = 6000.0, pressure_Pa: float = 193e3):
    """HLFS reference parameters on rigid ground (masses, sidewall and residual springs)."""
    from rigidring.reference import hlfs

    with warnings.catch_warnings():
        # the reference loader announces the study's unit slips once; not the point here
        warnings.simplefilter("ignore")
        return hlfs().params(load_N, pressure_Pa, ground="rigid")


def identify_modes(params=None, *, load_N: float = 6000.0, dt_s: float = 1e-4) -> list[dict]:
    """Identified and linear-model frequency (Hz) and damping ratio (-) of each belt mode."""
    params = hlfs_params(load_N) if params is None else params
    model = RigidRingModel(params, rim="fixed")
    ground_eq, u0 = model.steady_state(load_N)
    ip = params.in_plane
    lifted_eq = model.state_vector(z_a_m=2 * ip.R,
                                   z_b_m=2 * ip.R - ip.m_b * model.p[P_G] / ip.k_bz)
    out = []
    for state, ground, offset, t_end in CASES:
        x_eq = ground_eq if ground else lifted_eq
        i = model.states.index(state)
        x0 = x_eq.copy()
        x0[i] += offset
        sim = model.simulate(t_end, x0, u0, dt_s=dt_s)
        f_id, z_id = linear.decay_estimate(sim.t_s, sim[state] - x_eq[i])
        sys = linear.linearize(model, x_eq, u0)
        cand = [m for m in linear.modes(sys, model) if m.dominant_state == state]
        lin = min(cand, key=lambda m: abs(m.frequency_Hz - f_id))
        out.append({"state": state, "mode": lin.name, "on_ground": ground,
                    "frequency_Hz": f_id, "damping_ratio": z_id,
                    "linear_frequency_Hz": lin.frequency_Hz,
                    "linear_damping_ratio": lin.damping_ratio})
    return out


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args(argv)
    res = identify_modes()
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"{'mode':40s} {'f id (Hz)':>10s} {'f lin (Hz)':>10s} {'zeta id':>9s} "
              f"{'zeta lin':>9s}")
        for r in res:
            print(f"{r['mode']:40s} {r['frequency_Hz']:10.3f} {r['linear_frequency_Hz']:10.3f} "
                  f"{r['damping_ratio']:9.5f} {r['linear_damping_ratio']:9.5f}")
    return res


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    main()

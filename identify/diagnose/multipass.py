"""Multi-pass rolling resistance on soft soil: soil memory between passes.

Baseline (no memory): the tire rolls on a soil that responds the same way at every pass, so
every pass is like the first. Extended (memory): the soil is compacted plastically and
remembers it. Its pressure-sinkage law is Bekker's virgin curve p = k z^n (p in Pa, z the
depth below the original surface in m, k = k_c/b + k_phi); after a pass that reached the
depth z_m at the pressure p_m = k z_m^n, the soil rebounds along Wong's unloading line of
slope k_u, so the rut surface is at z_r = z_m - p_m/k_u, and on the next pass it reloads along
that line up to (z_m, p_m) and follows the virgin curve beyond it:

    p(z) = 0                     z < z_r
    p(z) = k_u (z - z_r)         z_r <= z <= z_m
    p(z) = k z^n                 z > z_m

The rut depth is carried from pass to pass. The wheel is a rigid wheel of diameter D and width
b (Bekker's rigid-wheel theory: normal stress on the front arc only, z(x) = z_w - x^2/D):

    W = b integral_0^{x_e} p(z_w - x^2/D) dx,   R = b integral_{z_r}^{z_w} p(z) dz,

solved for the wheel depth z_w, and RRC = R / W (the compaction resistance; the tire's own
hysteresis and bulldozing are neglected). The rigid-wheel assumption holds when the ground
pressure under the rigid wheel is below the inflation pressure (Bekker's criterion, carcass
stiffness neglected); the result says so.

Calibration uses the given passes only: the soil modulus k from the measured plate sinkage
(48 mm at 80 kPa for the study's clayey loam) with an assumed exponent n (0.5; clayey
soils lie near it in Wong's tables), times a tire-to-plate factor s_k fitted to the measured
RRC; the extended model also fits k_u. The baseline fits s_k alone with every pass computed
as a first pass.

References
----------
Bekker M.G. (1956) Theory of Land Locomotion, University of Michigan Press (p = (k_c/b +
k_phi) z^n; rigid-wheel compaction resistance).
Wong J.Y. (2008) Theory of Ground Vehicles, 4th ed., Wiley, sec. 2.4.1 (repetitive loading,
unloading-reloading line) and sec. 2.7 (rolling resistance of rigid wheels and tires, Eq.
2.77-2.83; multi-pass).
Wong J.Y. (1989) Terramechanics and Off-Road Vehicles, Elsevier, ch. 3 (multi-pass).
Holm I.C. (1969) Multi-pass behaviour of pneumatic tires, J. Terramechanics 6(3), 47-71.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from rigidring.reference import tire_description

from ._records import RecordError, read_columns

__all__ = ["SoilState", "soil_modulus_from_plate", "wheel_pass", "simulate_passes",
           "calibrate", "predict_multipass", "read_multipass"]


@dataclass(frozen=True)
class SoilState:
    """Memory of the soil under the track: deepest virgin sinkage z_m (m) and the rebounded
    rut surface z_r (m), both below the original surface. A fresh soil is (0, 0)."""

    z_max_m: float = 0.0
    z_rut_m: float = 0.0


def soil_modulus_from_plate(pressure_Pa: float, sinkage_m: float, n: float) -> float:
    """Bekker modulus k = p / z^n (N/m^(n+2)) from one plate pressure-sinkage point."""
    if pressure_Pa <= 0 or sinkage_m <= 0 or not 0 < n < 2:
        raise ValueError("plate pressure and sinkage must be > 0 and n in (0, 2), got "
                         f"p={pressure_Pa} Pa, z={sinkage_m} m, n={n}")
    return pressure_Pa / sinkage_m ** n


def _pressure(z, k, n, k_u, state: SoilState):
    z = np.asarray(z, float)
    virgin = k * np.maximum(z, 0.0) ** n
    if state.z_max_m <= 0:
        return virgin
    reload = k_u * np.maximum(z - state.z_rut_m, 0.0)
    return np.where(z > state.z_max_m, virgin, np.minimum(reload, k * state.z_max_m ** n))


_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(200)


def _integral(fun, a, b):
    """Gauss-Legendre integral of fun over [a, b] in 4 panels (the kink at z_m is mild)."""
    edges = np.linspace(a, b, 5)
    total = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        x = 0.5 * (hi - lo) * _NODES + 0.5 * (hi + lo)
        total += 0.5 * (hi - lo) * float(np.dot(_WEIGHTS, fun(x)))
    return total


def wheel_pass(load_N, diameter_m, width_m, k, n, k_u, state: SoilState):
    """One pass of a rigid wheel over soil with memory ``state``.

    Parameters
    ----------
    load_N : float (N)
    diameter_m, width_m : float (m)
    k : float (N/m^(n+2))
        Bekker modulus of the virgin curve.
    n : float (1)
    k_u : float (N/m^3)
        Slope of the unloading-reloading line.
    state : SoilState

    Returns
    -------
    rrc : float (1)
        Compaction resistance over load.
    new_state : SoilState
    info : dict (``wheel_depth_m``, ``ground_pressure_Pa`` at the bottom of the wheel)
    """
    z_r = state.z_rut_m

    def load_at(z_w):
        x_e = math.sqrt(max(diameter_m * (z_w - z_r), 0.0))
        return width_m * _integral(lambda x: _pressure(z_w - x * x / diameter_m, k, n, k_u,
                                                        state), 0.0, x_e)

    hi = z_r + 0.01
    while load_at(hi) < load_N:
        hi = z_r + 2 * (hi - z_r)
        if hi - z_r > 5.0:
            raise ValueError(f"the soil cannot carry {load_N} N: sinkage beyond 5 m")
    z_w = optimize.brentq(lambda z: load_at(z) - load_N, z_r, hi, xtol=1e-10)
    resistance = width_m * _integral(lambda z: _pressure(z, k, n, k_u, state), z_r, z_w)
    z_m = max(state.z_max_m, z_w)
    p_m = k * z_m ** n
    new = SoilState(z_m, max(z_m - p_m / k_u, 0.0))
    return resistance / load_N, new, {"wheel_depth_m": z_w,
                                      "ground_pressure_Pa": float(_pressure(z_w, k, n, k_u,
                                                                            state))}


def simulate_passes(load_N, n_passes, *, diameter_m, width_m, k, n, k_u, memory=True):
    """RRC of passes 1..n_passes over the same track (memory=False: every pass is fresh)."""
    state = SoilState()
    out, infos = [], []
    for _ in range(n_passes):
        rrc, new, info = wheel_pass(load_N, diameter_m, width_m, k, n, k_u,
                                    state if memory else SoilState())
        out.append(rrc)
        infos.append(info)
        state = new
    return np.asarray(out), infos


def read_multipass(path):
    """Read columns ``load_N`` (N), ``pressure_kPa`` (kPa), ``pass`` (1, 2, ...),
    ``rrc_measured`` (1). Returns a dict of arrays."""
    cols = read_columns(path, ("load_N", "pressure_kPa", "pass", "rrc_measured"))
    passes = cols["pass"]
    bad = np.flatnonzero((passes < 1) | (passes != np.round(passes)))
    if bad.size:
        raise RecordError(path, f"pass must be an integer >= 1, got {passes[bad[0]]}",
                          row=int(bad[0]) + 2, column="pass")
    bad = np.flatnonzero(cols["load_N"] <= 0)
    if bad.size:
        raise RecordError(path, "load must be > 0 N", row=int(bad[0]) + 2, column="load_N")
    return cols


def calibrate(rows, *, n_exponent=0.5, plate_sinkage_m=0.048, plate_pressure_Pa=80e3,
              diameter_m=None, width_m=None, memory=True):
    """Fit s_k (and k_u if ``memory``) to the measured RRC of the given passes.

    Returns a dict of the model (SI) and the fit residual.
    """
    tire = tire_description()
    diameter_m = tire["outer_diameter_m"] if diameter_m is None else diameter_m
    width_m = tire["section_width_m"] if width_m is None else width_m
    k_plate = soil_modulus_from_plate(plate_pressure_Pa, plate_sinkage_m, n_exponent)
    loads = np.asarray(rows["load_N"], float)
    passes = np.asarray(rows["pass"], int)
    rrc = np.asarray(rows["rrc_measured"], float)
    n_max = int(passes.max())

    def model(p):
        s_k = math.exp(p[0])
        k_u = math.exp(p[1]) if memory else 1e30
        pred = np.empty_like(rrc)
        for w in np.unique(loads):
            sim, _ = simulate_passes(w, n_max, diameter_m=diameter_m, width_m=width_m,
                                     k=s_k * k_plate, n=n_exponent, k_u=k_u, memory=memory)
            sel = loads == w
            pred[sel] = sim[passes[sel] - 1]
        return pred

    # Start k_u at ten times the secant modulus of the plate point (rebound ~10 %).
    k_u0 = 10 * plate_pressure_Pa / plate_sinkage_m
    x0 = [0.0, math.log(k_u0)] if memory else [0.0]
    sol = optimize.least_squares(lambda p: model(p) - rrc, x0, method="trf",
                                 bounds=([-5, math.log(k_u0 / 100)], [5, math.log(k_u0 * 1e3)])
                                 if memory else ([-5], [5]))
    s_k = math.exp(sol.x[0])
    out = {"diameter_m": diameter_m, "width_m": width_m, "n_1": n_exponent,
           "k_plate_N_per_m_n_plus_2": k_plate, "tire_to_plate_factor_1": s_k,
           "k_N_per_m_n_plus_2": s_k * k_plate,
           "fit_rms_1": float(np.sqrt(np.mean(sol.fun ** 2)))}
    if memory:
        out["k_u_N_per_m3"] = math.exp(sol.x[1])
    return out


def _predict(model, load_N, pass_number, memory):
    sim, infos = simulate_passes(load_N, pass_number, diameter_m=model["diameter_m"],
                                 width_m=model["width_m"], k=model["k_N_per_m_n_plus_2"],
                                 n=model["n_1"], k_u=model.get("k_u_N_per_m3", 1e30),
                                 memory=memory)
    return float(sim[-1]), infos[-1]


def predict_multipass(rows, pass_number: int, *, n_exponent=0.5, plate_sinkage_m=0.048,
                      plate_pressure_Pa=80e3) -> dict:
    """Calibrate both models on the given passes and predict pass ``pass_number``.

    Returns
    -------
    dict: ``predictions`` (per load and pressure: ``load_N``, ``pressure_kPa``, ``pass``,
    ``rrc_baseline``, ``rrc_extended``) and ``model`` (both calibrations, the assumptions).
    """
    if pass_number < 1:
        raise ValueError(f"--pass must be >= 1, got {pass_number}")
    passes = np.asarray(rows["pass"], int)
    if len(np.unique(passes)) < 2:
        raise ValueError("the memory model needs at least two measured passes "
                         f"(got passes {sorted(set(passes.tolist()))})")
    kw = dict(n_exponent=n_exponent, plate_sinkage_m=plate_sinkage_m,
              plate_pressure_Pa=plate_pressure_Pa)
    groups = sorted({(float(w), float(p)) for w, p in zip(rows["load_N"],
                                                          rows["pressure_kPa"])})
    # One calibration per inflation pressure (the rigid-wheel soil model ignores inflation).
    preds, models = [], {}
    for pressure in sorted({p for _, p in groups}):
        sel = np.asarray(rows["pressure_kPa"]) == pressure
        sub = {key: np.asarray(v)[sel] for key, v in rows.items()}
        if len(np.unique(sub["pass"])) < 2:
            raise ValueError(f"at {pressure:g} kPa only pass {int(sub['pass'][0])} is "
                             "measured; the memory model needs at least two measured passes")
        base = calibrate(sub, memory=False, **kw)
        ext = calibrate(sub, memory=True, **kw)
        models[f"{pressure:g}_kPa"] = {"baseline": base, "extended": ext}
        for w, p in groups:
            if p != pressure:
                continue
            rb, _ = _predict(base, w, pass_number, False)
            re_, info = _predict(ext, w, pass_number, True)
            rigid = info["ground_pressure_Pa"] < p * 1e3
            preds.append({"load_N": w, "pressure_kPa": p, "pass": int(pass_number),
                          "rrc_baseline": rb, "rrc_extended": re_,
                          "wheel_depth_extended_m": info["wheel_depth_m"],
                          "rigid_wheel_valid": bool(rigid)})
    return {"predictions": preds, "model": {
        "baseline": "rigid wheel on a Bekker soil without memory: every pass like the first",
        "extended": "rigid wheel on a Bekker soil with Wong's unloading-reloading line; rut "
                    "depth and maximum pressure carried from pass to pass",
        "assumed": {"n_1": n_exponent, "plate_sinkage_m": plate_sinkage_m,
                    "plate_pressure_Pa": plate_pressure_Pa,
                    "neglected": "tire hysteresis, bulldozing, slip sinkage, kc/b width effect "
                                 "(folded into the fitted tire-to-plate factor)"},
        "calibrated_on_passes": sorted(set(passes.tolist())),
        "fits": models}}

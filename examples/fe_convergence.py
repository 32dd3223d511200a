"""Mesh convergence of the HLFS 220/70B16 FE tire: vertical stiffness per mesh preset.

Runs the virtual vertical-stiffness test (``VerticalStiffnessRig``: inflate, press on rigid
ground to the load) on each requested mesh preset, identifies ``k_tot`` from each record with
``identify`` (as for a measured record), and prints one JSON object: per preset the element
counts, the through-thickness layers, the stable time step, the three stiffness figures
(``identify``'s slope over the linear range it selects, with that range; the rig's own
fit above 20 % of the load; and the secant load / deflection at the load), the wall time, and the trend (each preset's difference from
the finest preset run, and whether the stiffness falls monotonically with refinement, as a
displacement-based model's stiffness should). Run:

    NUMBA_NUM_THREADS=2 python examples/fe_convergence.py [pressure_kPa] [load_N] [preset ...]

defaults 193 kPa, 6000 N, ``coarse standard`` (``standard`` takes several minutes on 2 cores,
``coarse`` a few; ``fine`` far longer).

With ``--kcx`` as the first argument it runs the longitudinal tread-stiffness test instead
(``LongitudinalStiffnessRig`` as the calibration runs it: 193 kPa, 5898 N, 1500 N, rim
locked, 4 us mass scaling, dynamic relaxation, no release) through
:func:`fe_backend.rigs.longitudinal.tangential_compliance_split` and prints,
per preset, ``k_cx`` and its series shares (sidewall, tread, contact), the held vertical
force and the contact (nodes, lug nodes, lug blocks, sliding fraction)::

    NUMBA_NUM_THREADS=1 python examples/fe_convergence.py --kcx [preset ...]

Measured 2026-12-24 (printed cards, selectively integrated lugs, 193 kPa, 6 kN; rig fit over
20-100 % of the load / Eq. 6-1 secant, N/mm): ``coarse`` 84 x 26 336.9 / 287.4, ``standard``
168 x 32 327.7 / 278.9, ``fine`` 336 x 56 (3 rubber, 3 lug layers; 60 984 hexahedra, dt 1.39
us, 106 907 steps, 1606 s on one thread) 317.6 / 267.3. Against fine: coarse +6.1 / +7.5 %,
standard +3.2 / +4.3 %; monotonic, but the standard-to-fine step (which also adds layers
through the thickness) is as large as coarse-to-standard, so the meshes are not yet in the
asymptotic range and no convergence order is claimed.

Issue #4 acceptance: ``coarse`` and ``standard`` differ by less than 10 % in vertical
stiffness. The convergence check uses the rig's fit (one fixed load window, 20-100 % of the
load, the same on every mesh) and the secant; ``identify``'s slope is printed too, but it
picks its own window on each curve (the force-deflection curve is progressive, so the slope
depends on the window) and is a less steady measure of convergence.
"""

from __future__ import annotations

import json
import sys
import time

ORDER = ("coarse", "standard", "fine")


def run_preset(preset: str, pressure_kPa: float = 193.0, load_N: float = 6000.0) -> dict:
    """Vertical-stiffness test on one mesh preset; stiffnesses in N/m, times in s."""
    from fe_backend.rigs import VerticalStiffnessRig
    from fe_backend.tire.model import hlfs_tire
    from identify.procedures import from_record

    tire = hlfs_tire(preset)
    summary = tire.mesh.summary()
    t0 = time.perf_counter()
    out = VerticalStiffnessRig(pressure_Pa=pressure_kPa * 1e3, load_N=load_N).run(tire)
    wall = time.perf_counter() - t0
    ident = from_record(out["record"])
    run = out["run"]
    return {"preset": preset, "resolution": summary["resolution"],
            "nodes": summary["nodes"], "hexahedra": summary["hexahedra"],
            "membrane_triangles": summary["membrane_triangles"],
            "dt_s": run["dt_s"], "steps": run["steps"], "wall_s": wall,
            "threads": run["threads"], "reached_load": run["reached_load"],
            "k_tot_N_per_m": float(ident.value["k_tot"]),
            "k_tot_linear_range_m": [float(v) for v in ident.settings["linear_range_m"]],
            "k_tot_rig_fit_N_per_m": float(out["k_tot_N_per_m"]),
            "k_tot_secant_N_per_m": float(ident.details["k_tot_secant"]),
            "max_deflection_m": run["max_deflection_m"],
            "energy_balance_error_1": max(run["energy_balance_error_inflation_1"],
                                          run["energy_balance_error_loading_1"])}


def trend(results: list[dict]) -> dict:
    """Relative difference of each preset's stiffness from the finest preset run (1), for
    the three stiffness figures, and whether each figure falls monotonically with refinement
    (ordered coarse < standard < fine)."""
    rs = sorted(results, key=lambda r: ORDER.index(r["preset"]))
    ref = rs[-1]
    out = {"reference_preset": ref["preset"]}
    for key in ("k_tot_N_per_m", "k_tot_rig_fit_N_per_m", "k_tot_secant_N_per_m"):
        vals = [r[key] for r in rs]
        out[key] = {"relative_difference_to_reference_1":
                    {r["preset"]: r[key] / ref[key] - 1.0 for r in rs},
                    "decreasing_with_refinement": all(a > b for a, b in zip(vals, vals[1:]))}
    return out


def main(pressure_kPa: float = 193.0, load_N: float = 6000.0,
         presets: tuple[str, ...] = ("coarse", "standard")) -> dict:
    """Run every preset; return ``{"condition": ..., "by_mesh": {...}, "trend": {...}}``."""
    for p in presets:
        if p not in ORDER:
            raise ValueError(f"unknown mesh preset {p!r}; expected some of {ORDER}")
    results = [run_preset(p, pressure_kPa, load_N) for p in presets]
    return {"condition": {"pressure_Pa": pressure_kPa * 1e3, "load_N": load_N},
            "by_mesh": {r["preset"]: r for r in results}, "trend": trend(results)}


def run_kcx(preset: str, material_set: str = "printed", **settings) -> dict:
    """Longitudinal tread stiffness on one mesh preset with its compliance split (N/m, m,
    N; see :func:`fe_backend.rigs.longitudinal.tangential_compliance_split`), with the
    calibration's rig (:func:`fe_backend.tire.calibrate.tangential_rig`: 193 kPa, 5898 N,
    1500 N, rim locked, displacement control, dynamic relaxation; ``RigSettings`` fields
    override its defaults)."""
    from dataclasses import replace

    from fe_backend.rigs.longitudinal import tangential_compliance_split
    from fe_backend.tire.calibrate import RigSettings, measured_targets, tangential_rig

    st = replace(RigSettings(), mesh=preset, **settings)
    tire = st.tire(None, material_set)
    t0 = time.perf_counter()
    out = tangential_compliance_split(tangential_rig("k_cx", measured_targets()["k_cx"], st),
                                      tire)
    out.update(preset=preset, material_set=material_set,
               hexahedra=int(len(tire.mesh.hex_conn)),
               lug_area_meshed_m2=tire.mesh.info["lug_area_meshed_m2"],
               total_wall_s=time.perf_counter() - t0)
    return out


def main_kcx(presets: tuple[str, ...] = ("coarse", "standard"), **rig) -> dict:
    """``run_kcx`` on every preset, with each preset's k_cx relative to the finest run."""
    for p in presets:
        if p not in ORDER:
            raise ValueError(f"unknown mesh preset {p!r}; expected some of {ORDER}")
    rs = sorted((run_kcx(p, **rig) for p in presets), key=lambda r: ORDER.index(r["preset"]))
    ref = rs[-1]
    return {"by_mesh": {r["preset"]: r for r in rs},
            "trend": {"reference_preset": ref["preset"],
                      "k_cx_relative_difference_to_reference_1":
                          {r["preset"]: r["k_N_per_m"] / ref["k_N_per_m"] - 1 for r in rs}}}


if __name__ == "__main__":
    if sys.argv[1:2] == ["--kcx"]:
        print(json.dumps(main_kcx(tuple(sys.argv[2:]) or ("coarse", "standard")), indent=1,
                         default=float))
        sys.exit(0)
    nums = [float(a) for a in sys.argv[1:3]]
    names = tuple(sys.argv[3:]) or ("coarse", "standard")
    print(json.dumps(main(*nums, presets=names), indent=1))

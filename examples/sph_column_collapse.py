"""Granular column collapse in the SPH soil: run-out against aspect ratio vs Lube et al. (2005).

Run: ``python examples/sph_column_collapse.py [--aspect-ratios 0.5 1 1.5 3 4] [--json]``.
For each aspect ratio a = H0 / L0 a quasi-2-D column (L0 = 0.1 m, c = 0, phi = 30 deg sand on
a rough Coulomb floor, :class:`fe_backend.soil.collapse.ColumnCollapseRig`) is released and
run to rest; the table lists the normalised run-out (L_inf - L0) / L0, Lube et al. (2005)'s
1.2 a (a <= 1.8) or 1.9 a^(2/3) (a >= 2.8), their ratio, H_inf / H0 and the time to rest.
``sweep()`` returns the rows (checked by the slow test in tests/fe_backend/soil).

The particle spacing is chosen per aspect ratio so that the column holds about 400 particles
per slab layer (``SPACING``): the shorter side of the column is resolved by 10 to 24 spacings.
"""

from __future__ import annotations

import argparse
import json
import time

from fe_backend.soil.collapse import ColumnCollapseRig, lube_2005_runout

LENGTH = 0.1  # m, L0
#: particle spacing (m) per aspect ratio (L0 / 24 ... L0 / 10)
SPACING = {0.5: LENGTH / 24, 1.0: LENGTH / 20, 1.5: LENGTH / 16, 3.0: LENGTH / 10,
           4.0: LENGTH / 10}
ASPECT_RATIOS = (0.5, 1.0, 1.5, 3.0, 4.0)


def spacing_for(a: float) -> float:
    """Spacing (m) of aspect ratio ``a``: the table's, else about 400 particles per layer."""
    if a in SPACING:
        return SPACING[a]
    return min(LENGTH, a * LENGTH) / max(10.0, min(24.0, (400.0 * min(a, 1 / a)) ** 0.5))


def row(a: float, refine: float = 1.0) -> dict:
    """One collapse (spacing :func:`spacing_for` / ``refine``): the rig's result with Lube's
    run-out and the ratio to it."""
    t0 = time.perf_counter()
    dp = spacing_for(a) / refine
    res = ColumnCollapseRig(aspect_ratio=a, length=LENGTH, spacing=dp).run()
    out = res.as_dict()
    out["spacing_m"] = dp
    out["lube_2005_runout_ratio_1"] = lube_2005_runout(a)
    out["ratio_to_lube_1"] = res.runout_ratio / out["lube_2005_runout_ratio_1"]
    out["farthest_ratio_to_lube_1"] = (out["runout_farthest_ratio_1"]
                                       / out["lube_2005_runout_ratio_1"])
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def sweep(aspect_ratios=ASPECT_RATIOS, refine: float = 1.0) -> list[dict]:
    return [row(float(a), refine) for a in aspect_ratios]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aspect-ratios", type=float, nargs="+", default=list(ASPECT_RATIOS),
                    help="H0 / L0 values (1), default 0.5 1 1.5 3 4 (not in 1.8..2.8, "
                         "Lube's unfitted transition)")
    ap.add_argument("--refine", type=float, default=1.0,
                    help="divide every spacing by this factor (1), default 1")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = ap.parse_args(argv)
    rows = sweep(args.aspect_ratios, args.refine)
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'a':>5} {'dp mm':>6} {'run-out':>8} {'Lube':>6} {'ratio':>6} {'farthest':>8} "
          f"{'H/H0':>6} {'t_rest s':>8} {'wall s':>7}")
    for r in rows:
        t_rest = r["time_to_rest_s"]
        print(f"{r['aspect_ratio_1']:5.2f} {r['spacing_m'] * 1e3:6.2f} {r['runout_ratio_1']:8.3f} "
              f"{r['lube_2005_runout_ratio_1']:6.3f} {r['ratio_to_lube_1']:6.3f} "
              f"{r['farthest_ratio_to_lube_1']:8.3f} "
              f"{r['final_height_ratio_1']:6.3f} "
              f"{t_rest if t_rest is None else round(t_rest, 3)!s:>8} {r['wall_time_s']:7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

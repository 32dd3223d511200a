"""Drawbar performance of the tractor on clayey loam, 2WD against 4WD, at 193 kPa.

Run: ``python examples/vehicle_drawbar.py`` (a few minutes). ``result()`` returns both study
results; prints pull and tractive efficiency versus slip.
"""

from __future__ import annotations


def result(slips=(0.05, 0.1, 0.2, 0.3, 0.5), settle_s: float = 5.0, window_s: float = 2.0):
    from vehicle.build import TractorParams
    from vehicle.studies.drawbar import drawbar_study

    return {drive: drawbar_study(TractorParams(drive=drive), slips=slips, settle_s=settle_s,
                                 window_s=window_s) for drive in ("2WD", "4WD")}


if __name__ == "__main__":
    for drive, r in result().items():
        print(drive)
        for s, dp, eta in zip(r["slip"], r["drawbar_pull_N"], r["tractive_efficiency"]):
            print(f"  slip {s:5.3f}  pull {dp / 1e3:7.2f} kN  efficiency {eta:6.3f}")
        print(f"  power balance error {r['power_balance_error']:.2%}")

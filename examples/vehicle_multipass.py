"""Soil damage over repeated passes: the tractor drives three times in the same ruts on clayey
loam, with the soil memory on and off, and prints rut depth and rolling resistance per pass.

Run: ``python examples/vehicle_multipass.py`` (about a minute). ``result()`` returns the two
study results; ``tests/vehicle/test_examples.py`` checks what it shows.
"""

from __future__ import annotations

import json


def result(passes: int = 3, section_m=(3.0, 6.0)) -> dict:
    from vehicle.studies.multipass import multipass_study

    return {"memory_on": multipass_study(passes=passes, memory=True, section_m=section_m),
            "memory_off": multipass_study(passes=passes, memory=False, section_m=section_m)}


if __name__ == "__main__":
    r = result()
    for key in ("memory_on", "memory_off"):
        print(key, json.dumps({k: r[key][k] for k in ("rut_depth_m", "rrc_front", "rrc_rear")}))

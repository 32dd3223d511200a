"""The campaign benchmark's estimate with ``--task-scale``: the measured time of a test kind
multiplied by a measured cost ratio (e.g. a shorter soil bed for the same test), the
overridden ones left alone."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_campaign",
                                                  ROOT / "benchmarks" / "campaign.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_task_scale_multiplies_measured_times_not_overrides(tmp_path):
    """Two conditions of the quick preset; the press into the soil measured 100 s and 120 s,
    the drum 40 s at one condition: a scale 0.5 on the press halves both measured times
    (sum 110 s instead of 220 s), a scale on a kind given by ``--task-seconds`` does not apply
    (the override is already the new time), and the basis says how each time was made."""
    from rigidring.campaign.runner import Campaign

    b = _bench()
    store = tmp_path / "old" / "store"
    store.mkdir(parents=True)
    ev = []
    for i, (kind, load, sec) in enumerate([("soil_vertical_stiffness", 6000.0, 100.0),
                                           ("soil_vertical_stiffness", 9000.0, 120.0),
                                           ("drum_cleat", 6000.0, 40.0)]):
        ev.append({"event": "submit", "key": f"k{i}", "kind": kind, "load_N": load,
                   "pressure_Pa": 193e3})
        ev.append({"event": "done", "key": f"k{i}", "seconds": sec})
    (store / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in ev))
    c = Campaign("hlfs", "clayey_loam", "quick", tmp_path / "c", loads_N=[6000.0, 9000.0],
                 pressures_Pa=[193e3])
    meas = b._measured([tmp_path / "old"])
    base = b.estimate(c, meas, {}, jobs=1, post_s=0.0)
    est = b.estimate(c, meas, {"drum_cleat": 10.0}, jobs=1, post_s=0.0,
                     scales={"soil_vertical_stiffness": 0.5, "drum_cleat": 3.0})
    assert base["per_kind_sum_s"]["soil_vertical_stiffness"] == pytest.approx(220.0)
    assert est["per_kind_sum_s"]["soil_vertical_stiffness"] == pytest.approx(110.0)
    assert est["per_kind_sum_s"]["drum_cleat"] == pytest.approx(20.0)  # 2 x the override
    assert est["basis"]["soil_vertical_stiffness"] == ["same condition x 0.5 (--task-scale)"]
    assert est["tasks_sum_s"] == pytest.approx(base["tasks_sum_s"] - 110.0 - 80.0 + 20.0)

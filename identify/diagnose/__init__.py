"""Diagnosis: show what a model gets wrong in measured data, name the physical cause among
competing hypotheses, fit the extended model, and measure the gain on held-out data.

Public entry points (the numerical modules load on first use):

- :func:`identify.diagnose.free_decay.diagnose_free_decay` (``rigidring diagnose free-decay``)
- :func:`identify.diagnose.load_deflection.diagnose_load_deflection`
  (``rigidring diagnose load-deflection``)
- :func:`identify.diagnose.multipass.predict_multipass` (``rigidring predict multipass``)
"""

from __future__ import annotations

import importlib

__all__ = ["diagnose_free_decay", "diagnose_load_deflection", "predict_multipass"]

_WHERE = {
    "diagnose_free_decay": "free_decay",
    "diagnose_load_deflection": "load_deflection",
    "predict_multipass": "multipass",
}


def __getattr__(name):
    if name in _WHERE:
        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(name)

"""Campaigns: the virtual test matrix of a tire on a soil, run, stored, identified, tabulated.

Public names (imported on first use, so that ``rigidring --help`` stays light):
:class:`Campaign`, :func:`run_campaign`, :func:`campaign_status`, :class:`RunSummary`,
:func:`load_preset`, :func:`preset_names`, :func:`write_report`, :func:`progress_bar`,
:func:`resolve` (the task registry: dotted names ``"package.module:function"``).

Modules: :mod:`.presets` (presets as data), :mod:`.tasks` (task inputs, registry, compute),
:mod:`.runner` (local pool, in-process or dask execution; outputs), :mod:`.smoke` (the
``rigid-ring-smoke`` virtual tests), :mod:`.report`, :mod:`.progress`.
"""

from __future__ import annotations

import importlib

__all__ = ["Campaign", "run_campaign", "campaign_status", "RunSummary", "CampaignError",
           "load_preset", "preset_names", "write_report", "progress_bar", "resolve"]

_WHERE = {"Campaign": "runner", "run_campaign": "runner", "campaign_status": "runner",
          "RunSummary": "runner", "CampaignError": "runner", "load_preset": "presets",
          "preset_names": "presets", "write_report": "report", "progress_bar": "progress",
          "resolve": "tasks"}


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

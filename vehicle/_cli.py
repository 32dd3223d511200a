"""Registers the vehicle subcommands (rigidring vehicle ...)."""

from __future__ import annotations

import importlib

_PARTS = ("vehicle.studies._cli",)


def register(sub) -> None:
    for name in _PARTS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(sub)

"""Registers the back end subcommands (fe ..., soil ...)."""

from __future__ import annotations

import importlib

_PARTS = ("fe_backend.tire._cli", "fe_backend.soil._cli")


def register(sub) -> None:
    for name in _PARTS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(sub)

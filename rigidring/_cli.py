"""Registers the rigidring package subcommands (demo, tables, tir, simulate, modes)."""

from __future__ import annotations

import importlib

_PARTS = ("rigidring._cli_data", "rigidring._cli_model", "rigidring._cli_demo")


def register(sub) -> None:
    for name in _PARTS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(sub)

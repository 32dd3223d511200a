"""Registers the identify package's subcommands (identify, derive, audit-tables, diagnose,
predict, validate). Each part lives beside its code; this module only collects them."""

from __future__ import annotations

import importlib

_PARTS = ("identify._cli_identify", "identify._cli_audit", "identify.diagnose._cli")


def register(sub) -> None:
    for name in _PARTS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(sub)

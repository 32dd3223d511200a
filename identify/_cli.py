"""Registers the identify package's subcommands (identify, derive, audit-tables, diagnose,
predict, validate). Each part lives beside its code; this module only collects them."""

from __future__ import annotations

from rigidring.cli import register_parts

_PARTS = ("identify._cli_identify", "identify._cli_audit", "identify.diagnose._cli")


def register(sub) -> None:
    register_parts(sub, _PARTS)

"""Registers the vehicle subcommands (rigidring vehicle ...)."""

from __future__ import annotations

from rigidring.cli import register_parts

_PARTS = ("vehicle.studies._cli",)


def register(sub) -> None:
    register_parts(sub, _PARTS)

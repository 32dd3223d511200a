"""Registers the rigidring package subcommands (demo, tables, tir, simulate, modes)."""

from __future__ import annotations

from rigidring.cli import register_parts

_PARTS = ("rigidring._cli_data", "rigidring._cli_model", "rigidring._cli_demo",
          "rigidring.campaign._cli")


def register(sub) -> None:
    register_parts(sub, _PARTS)

"""The ``rigidring`` command line: one program, one subcommand per job.

Each package registers its own subcommands through a small ``_cli`` module that imports only
``argparse`` at start-up; the heavy modules are imported inside the handlers, so that
``rigidring --help`` is instant. A handler returns the process exit code:
0 success, 2 bad input (a clear message on stderr), 1 any other failure.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys

__all__ = ["main", "build_parser", "print_json", "fail", "register_parts"]

# Packages whose ``_cli.register(subparsers)`` adds subcommands, in --help order.
_PLUGINS = ("rigidring._cli", "identify._cli", "fe_backend._cli", "vehicle._cli")


def print_json(obj) -> None:
    """Print ``obj`` as JSON on stdout (NaN and inf are refused: they are not JSON)."""
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def fail(message: str, code: int = 2) -> int:
    """Report bad input on stderr and return the exit code."""
    print(f"rigidring: error: {message}", file=sys.stderr)
    return code


def register_parts(sub, names) -> None:
    """Call ``register(sub)`` of each module in ``names`` that exists (a part not yet written
    is skipped; an import error inside an existing part is raised)."""
    for name in names:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and (name == exc.name or name.startswith(exc.name + ".")):
                continue
            raise
        module.register(sub)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rigidring",
        description=(
            "Tire and vehicle dynamics on soft soil: rigid-ring tire tables, identification "
            "from test data, an explicit FE tire and SPH soil, and a MuJoCo tractor. "
            "All inputs and outputs are SI unless a flag names another unit."
        ),
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    register_parts(sub, _PLUGINS)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "handler", None):
        parser.print_help()
        return 0
    # Errors in user input are ValueErrors (UnitError, ParameterError, DataFileError, ...).
    try:
        return int(args.handler(args) or 0)
    except (ValueError, FileNotFoundError, IsADirectoryError) as exc:
        return fail(str(exc))
    except KeyboardInterrupt:
        return fail("interrupted", 130)
    except BrokenPipeError:
        # The reader (e.g. ``| head``) closed the pipe: not an error of ours. Point stdout at
        # devnull so that the interpreter's final flush does not raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Lazy re-exports (PEP 562) for package ``__init__`` modules.

A package lists ``{module: (names...)}``; each name is imported from its module on first
attribute access, so that importing the package (as the ``rigidring`` command line does for
``--help``) loads neither NumPy nor Numba.
"""

from __future__ import annotations

import importlib


def lazy_exports(package: str, exports: dict[str, tuple[str, ...]]):
    """``(__getattr__, __dir__, __all__)`` for ``package``; module names may be relative."""
    where = {name: mod for mod, names in exports.items() for name in names}
    public = sorted(where)

    def __getattr__(name: str):
        mod = where.get(name)
        if mod is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(mod, package), name)
        setattr(importlib.import_module(package), name, value)
        return value

    def __dir__():
        return sorted(set(vars(importlib.import_module(package))) | set(public))

    return __getattr__, __dir__, public

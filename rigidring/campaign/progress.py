"""Progress bars for campaigns and long simulations: tqdm on a terminal, silent otherwise.

:func:`progress_bar` returns a tqdm bar (with rate and ETA) when stderr is a terminal, tqdm is
installed, ``quiet`` is false and the environment variable ``RIGIDRING_PROGRESS`` is not
``0``; otherwise an object with the same ``update``, ``set_postfix_str`` and ``close``
methods that does nothing. Long simulations (the FE and SPH rigs) should use it for their
time loop, so that batch and CI runs stay quiet and the log file carries the record.

Examples
--------
>>> with progress_bar(100, desc="drum cleat", unit="step", quiet=True) as bar:
...     for _ in range(100):
...         bar.update(1)
"""

from __future__ import annotations

import os
import sys

__all__ = ["progress_bar", "progress_enabled"]


class _Silent:
    """A progress bar that shows nothing."""

    def update(self, n: int = 1) -> None:
        pass

    def set_postfix_str(self, s: str = "") -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def progress_enabled(quiet: bool = False) -> bool:
    """Whether a bar would be shown (terminal, tqdm installed, not quiet, not disabled)."""
    if quiet or os.environ.get("RIGIDRING_PROGRESS", "1") == "0":
        return False
    if not (hasattr(sys.stderr, "isatty") and sys.stderr.isatty()):
        return False
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def progress_bar(total: int, *, desc: str = "", unit: str = "it", quiet: bool = False,
                 position: int | None = None):
    """A progress bar of ``total`` steps (see the module docstring)."""
    if not progress_enabled(quiet):
        return _Silent()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, dynamic_ncols=True, position=position,
                leave=position is None)

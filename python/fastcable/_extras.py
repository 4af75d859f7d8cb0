"""The optional dependencies of the paper's study and its report.

The library (cables, robots, kinematics) needs numpy and scipy only; the
report's figures need matplotlib and the progress bars rich, installed with
``pip install "fastcable[report]"``.
"""

from __future__ import annotations

import importlib

REPORT_EXTRA = 'pip install "fastcable[report]"'


def require(what: str, *modules: str) -> None:
    """Import ``modules``, or raise ``ImportError`` saying that ``what`` needs
    the report extras and how to install them."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            raise ImportError(
                f"{what} needs {name}, one of the report extras: {REPORT_EXTRA} "
                f"(or pip install '.[report]' in a checkout)"
            ) from None

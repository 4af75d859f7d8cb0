"""The optional dependencies: the paper's study and its report, and Dask.

The library (cables, robots, kinematics) needs numpy and scipy only; the
report's figures need matplotlib and the progress bars rich, installed with
``pip install "fastcable[report]"``; :mod:`fastcable.distributed` needs dask
and distributed, installed with ``pip install "fastcable[distributed]"``.
"""

from __future__ import annotations

import importlib

REPORT_EXTRA = 'pip install "fastcable[report]"'


def require(what: str, *modules: str, extra: str = "report") -> None:
    """Import ``modules``, or raise ``ImportError`` saying that ``what`` needs
    the optional dependencies of ``extra`` and how to install them."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            raise ImportError(
                f'{what} needs {name}, one of the {extra} extras: pip install "fastcable[{extra}]" '
                f"(or pip install '.[{extra}]' in a checkout)"
            ) from None

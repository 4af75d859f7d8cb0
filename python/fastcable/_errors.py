"""The exceptions fastcable raises, and the per-row status codes of batches.

* ``ValueError``: invalid input; ``.argument`` and ``.value`` name it.
* :class:`ConvergenceError` (a ``RuntimeError``): a solve did not converge;
  ``.iterations`` and ``.residual`` say how far it got.
* :class:`SlackCableError` (a ``ValueError``): the pose or lengths need a
  slack or compressed cable, one that sags to the ground, or tensions
  outside the cables' limits; ``.cable`` is its 0-based index (the message
  numbers it from 1, as the CLI's columns do: "cable 5 (index 4)"),
  ``.tension`` the tension asked of it (N: non-positive where slack, 0 at
  the ground, the tension outside a limit otherwise).
* :class:`SingularConfigurationError` (a ``ValueError``): the wrench matrix
  is singular there.

Every exception raised by a batch also carries ``.row``, the index of the
first failing row.
"""

from __future__ import annotations

from typing import Final

from fastcable._core import STATUS as _core_status
from fastcable._core import ConvergenceError, SingularConfigurationError, SlackCableError

__all__ = [
    "STATUS",
    "ConvergenceError",
    "SingularConfigurationError",
    "SlackCableError",
]

#: Per-row status codes of ``on_error="mask"`` batches (the core's).
STATUS: Final[dict[int, str]] = dict(sorted(_core_status.items()))

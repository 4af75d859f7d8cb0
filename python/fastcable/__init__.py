"""fastcable: kinematics and statics of cable-driven parallel robots with heavy, elastic cables.

The exact elastic catenary runs in microseconds per pose (Rust core), so it
can drive a large cable robot in real time; the straight-line model and the
paper's compensation polynomial are here too, for comparison.

>>> import fastcable as fc
>>> robot = fc.fast_model()
>>> ik = robot.ik([0, 0, 8.4, 0, 0, 0], cable="catenary")
>>> fk = robot.fk(ik.lengths, cable="catenary")
"""

from fastcable._core import __version__
from fastcable._errors import (
    STATUS,
    ConvergenceError,
    SingularConfigurationError,
    SlackCableError,
)
from fastcable.cable import (
    CatenarySolution,
    EndTensions,
    catenary_end_tensions,
    catenary_forces,
    catenary_profile,
    catenary_shape,
    catenary_solve,
    line_tension,
    line_unstrained_length,
)
from fastcable.manipulator import FkResult, IkResult, Manipulator, fast_model

__all__ = [
    "STATUS",
    "CatenarySolution",
    "ConvergenceError",
    "EndTensions",
    "FkResult",
    "IkResult",
    "Manipulator",
    "SingularConfigurationError",
    "SlackCableError",
    "__version__",
    "catenary_end_tensions",
    "catenary_forces",
    "catenary_profile",
    "catenary_shape",
    "catenary_solve",
    "fast_model",
    "line_tension",
    "line_unstrained_length",
]

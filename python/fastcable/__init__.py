"""fastcable: kinematics and statics of cable-driven parallel robots with heavy, elastic cables.

The exact elastic catenary runs in microseconds per pose (Rust core), so it
can drive a large cable robot in real time; the straight-line model is here
too, for comparison. The paper's study (its compensation polynomial, its
trajectories and the report) is :mod:`fastcable.paper`, which this package
does not import.

>>> import fastcable as fc
>>> robot = fc.fast_model()
>>> ik = robot.ik([0, 0, 8.4, 0, 0, 0], cable="catenary")
>>> fk = robot.fk(ik.lengths, cable="catenary")
"""

from fastcable import caspr, reach
from fastcable._core import __version__
from fastcable._errors import (
    STATUS,
    ConvergenceError,
    SingularConfigurationError,
    SlackCableError,
)
from fastcable.cable import (
    CatenaryShape,
    CatenarySolution,
    EndTensions,
    catenary_end_tensions,
    catenary_forces,
    catenary_profile,
    catenary_shape,
    catenary_solve,
    catenary_stretched_length,
    line_tension,
    line_unstrained_length,
)
from fastcable.calibration import Calibration, calibrate
from fastcable.dynamics import CableModes, Modes, Simulation, TensionViolation, cable_modes
from fastcable.manipulator import (
    FkResult,
    IkResult,
    Manipulator,
    ParameterJacobian,
    Tracker,
    WrenchFeasibility,
    fast_model,
    load_model,
    models,
)
from fastcable.uncertainty import MonteCarlo, Sensitivity, monte_carlo, sensitivity
from fastcable.workspace import DEFAULT_WORKSPACE, Workspace

__all__ = [
    "DEFAULT_WORKSPACE",
    "STATUS",
    "CableModes",
    "Calibration",
    "CatenaryShape",
    "CatenarySolution",
    "ConvergenceError",
    "EndTensions",
    "FkResult",
    "IkResult",
    "Manipulator",
    "Modes",
    "MonteCarlo",
    "ParameterJacobian",
    "Sensitivity",
    "Simulation",
    "SingularConfigurationError",
    "SlackCableError",
    "TensionViolation",
    "Tracker",
    "Workspace",
    "WrenchFeasibility",
    "__version__",
    "cable_modes",
    "calibrate",
    "caspr",
    "catenary_end_tensions",
    "catenary_forces",
    "catenary_profile",
    "catenary_shape",
    "catenary_solve",
    "catenary_stretched_length",
    "fast_model",
    "line_tension",
    "line_unstrained_length",
    "load_model",
    "models",
    "monte_carlo",
    "reach",
    "sensitivity",
]

"""fastcable: kinematics and statics of cable-driven parallel robots with heavy, elastic cables.

The exact elastic catenary runs in microseconds per pose (Rust core), so it
can drive a large cable robot in real time; the straight-line model and the
paper's compensation polynomial are here too, for comparison.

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
from fastcable.compensation import (
    PAPER,
    Fit,
    Polynomial,
    commanded_lengths,
    fit_ga,
    fit_least_squares,
    pose_errors,
)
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
from fastcable.study import StudyConfig, StudyResult, run_study
from fastcable.trajectories import (
    Trajectory,
    arc_trajectory,
    circle_trajectory,
    line_trajectory,
    paper_trajectories,
)
from fastcable.uncertainty import MonteCarlo, Sensitivity, monte_carlo, sensitivity
from fastcable.workspace import DEFAULT_WORKSPACE, Workspace

__all__ = [
    "DEFAULT_WORKSPACE",
    "PAPER",
    "STATUS",
    "CableModes",
    "Calibration",
    "CatenaryShape",
    "CatenarySolution",
    "ConvergenceError",
    "EndTensions",
    "Fit",
    "FkResult",
    "IkResult",
    "Manipulator",
    "Modes",
    "MonteCarlo",
    "ParameterJacobian",
    "Polynomial",
    "Sensitivity",
    "Simulation",
    "SingularConfigurationError",
    "SlackCableError",
    "StudyConfig",
    "StudyResult",
    "TensionViolation",
    "Tracker",
    "Trajectory",
    "Workspace",
    "WrenchFeasibility",
    "__version__",
    "arc_trajectory",
    "cable_modes",
    "calibrate",
    "caspr",
    "catenary_end_tensions",
    "catenary_forces",
    "catenary_profile",
    "catenary_shape",
    "catenary_solve",
    "catenary_stretched_length",
    "circle_trajectory",
    "commanded_lengths",
    "fast_model",
    "fit_ga",
    "fit_least_squares",
    "line_tension",
    "line_trajectory",
    "line_unstrained_length",
    "load_model",
    "models",
    "monte_carlo",
    "paper_trajectories",
    "pose_errors",
    "reach",
    "run_study",
    "sensitivity",
]

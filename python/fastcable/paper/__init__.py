"""The paper's study: *A Modeling Method of the Cable Driven Parallel
Manipulator for FAST*, section 3, redone with fastcable.

The paper corrects the straight-line cable model with a seven-coefficient
polynomial (its eq. 34), fitted by a genetic algorithm, and measures three
trajectories on the FAST 40 m similarity model. This package holds that
study: the compensation polynomial and its fits
(:mod:`~fastcable.paper.compensation`), the paper's trajectories
(:mod:`~fastcable.paper.trajectories`), the whole study as one function
(:mod:`~fastcable.paper.study`), its report and figures
(:mod:`~fastcable.paper.report`, :mod:`~fastcable.paper.plots`), and the
reports built on them: the sensitivity of the full-scale telescope
(:mod:`~fastcable.paper.sensitivity_report`) and a controller tracking the
paper's trajectories in time (:mod:`~fastcable.paper.tracking`,
:mod:`~fastcable.paper.tracking_report`).

It is built on the library's public modules (and the package's argument
checks), and the library never imports it: ``import fastcable`` leaves it
unloaded.

>>> from fastcable.paper import PAPER, commanded_lengths, paper_trajectories
>>> import fastcable as fc
>>> robot = fc.fast_model()
>>> circle = paper_trajectories()["circle"]
>>> lengths = commanded_lengths(robot, circle.poses, PAPER)
"""

from fastcable.paper.compensation import (
    PAPER,
    Fit,
    Polynomial,
    commanded_lengths,
    fit_ga,
    fit_least_squares,
    polynomial_from_measurements,
    pose_errors,
)
from fastcable.paper.study import StudyConfig, StudyResult, run_study
from fastcable.paper.trajectories import (
    Trajectory,
    arc_trajectory,
    circle_trajectory,
    line_trajectory,
    paper_trajectories,
    workspace_trajectories,
)

__all__ = [
    "PAPER",
    "Fit",
    "Polynomial",
    "StudyConfig",
    "StudyResult",
    "Trajectory",
    "arc_trajectory",
    "circle_trajectory",
    "commanded_lengths",
    "fit_ga",
    "fit_least_squares",
    "line_trajectory",
    "paper_trajectories",
    "polynomial_from_measurements",
    "pose_errors",
    "run_study",
    "workspace_trajectories",
]

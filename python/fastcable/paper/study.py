"""The paper's whole study (section 3) on the FAST similarity model, as one function.

:func:`run_study` samples the workspace (a fit set and a held-out validation
set), measures the line model's modeling error (eq. 28), evaluates the
paper's printed compensation polynomial (eq. 35), fits the polynomial two
ways (the paper's evolutionary search, :func:`~fastcable.paper.compensation.fit_ga`,
and Gauss-Newton, :func:`~fastcable.paper.compensation.fit_least_squares`), and
runs the three trajectories for five strategies: the line model alone, the
paper's coefficients, the two fits, and the exact catenary IK. It writes no
files; :mod:`fastcable.paper.report` turns its :class:`StudyResult` into a report.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from fastcable._extras import require
from fastcable.manipulator import Manipulator, fast_model
from fastcable.paper.compensation import (
    PAPER,
    Correction,
    CorrectionName,
    Fit,
    Objective,
    commanded_lengths,
    error_norms,
    fit_ga,
    fit_least_squares,
    pose_errors,
)
from fastcable.paper.trajectories import Trajectory, paper_trajectories, workspace_trajectories
from fastcable.workspace import DEFAULT_WORKSPACE, Workspace

__all__ = [
    "STRATEGIES",
    "STRATEGY_LABELS",
    "ErrorSet",
    "StudyConfig",
    "StudyResult",
    "TrajectoryResult",
    "run_study",
]

Float = npt.NDArray[np.float64]

#: The strategies compared, in report order.
STRATEGIES: tuple[str, ...] = ("line", "paper", "ga", "least_squares", "catenary")
#: Human-readable names of :data:`STRATEGIES`.
STRATEGY_LABELS: dict[str, str] = {
    "line": "line model alone",
    "paper": "paper's coefficients (eq. 35, as printed)",
    "ga": "GA fit (differential evolution)",
    "least_squares": "least-squares fit (Gauss-Newton)",
    "catenary": "exact catenary IK",
}


@dataclass(frozen=True)
class StudyConfig:
    """Sizes and options of the study.

    Attributes
    ----------
    n_fit : int
        Fit-set poses (both fits use the same set).
    n_validation : int
        Held-out validation poses (also the line-model error map).
    rate_hz : float
        Control rate at which the trajectories are sampled (Hz).
    ga_popsize, ga_maxiter : int
        Differential evolution's population per coefficient and generation bound.
    ga_bound_mm : float
        Half-width of the GA's search box in each whitened coordinate (mm RMS).
    ga_tol : float
        Differential evolution's relative convergence tolerance.
    eps0_mm : float
        The constraint of eq. 30 (mm).
    """

    n_fit: int = 240
    n_validation: int = 2000
    rate_hz: float = 10.0
    ga_popsize: int = 10
    ga_maxiter: int = 200
    ga_bound_mm: float = 30.0
    ga_tol: float = 1e-3
    eps0_mm: float = 1.0

    @classmethod
    def quick(cls) -> StudyConfig:
        """A small version that runs in seconds (for tests and a first look)."""
        return cls(n_fit=40, n_validation=300, rate_hz=1.0, ga_maxiter=60)


@dataclass(frozen=True)
class ErrorSet:
    """Pose errors of one strategy on a set of target poses.

    Attributes
    ----------
    errors : (n, 6) ndarray
        ``FK_catenary(commanded) - target`` (m, rad); NaN where FK failed.
    position_mm : (n,) ndarray
        Position error |[ex, ey, ez]| (mm).
    orientation_mrad : (n,) ndarray
        Angle of the rotation from the target orientation to the reached one (mrad).
    """

    errors: Float
    position_mm: Float
    orientation_mrad: Float

    @classmethod
    def of(cls, errors: Float, targets: Float) -> ErrorSet:
        """Errors (n, 6) at targets (n, 6)."""
        pos, ori = error_norms(errors, targets)
        return cls(errors, pos, ori)

    @property
    def n_failed(self) -> int:
        """Rows whose FK failed."""
        return int(np.sum(~np.isfinite(self.position_mm)))

    def summary(self) -> dict[str, float]:
        """``rms_mm``, ``max_mm``, ``rms_mrad``, ``max_mrad`` (NaN if any row failed)."""
        p, o = self.position_mm, self.orientation_mrad
        return {
            "rms_mm": float(np.sqrt(np.mean(p**2))),
            "max_mm": float(np.max(p)) if len(p) else math.nan,
            "rms_mrad": float(np.sqrt(np.mean(o**2))),
            "max_mrad": float(np.max(o)) if len(o) else math.nan,
        }


@dataclass(frozen=True)
class TrajectoryResult:
    """A trajectory and each strategy's pose error along it (FK run along the path).

    Attributes
    ----------
    trajectory : Trajectory
    errors : dict of str to ErrorSet
        By strategy name (:data:`STRATEGIES`).
    """

    trajectory: Trajectory
    errors: dict[str, ErrorSet]


@dataclass
class StudyResult:
    """Everything the report needs: samples, errors, fits, trajectories and timings.

    Attributes
    ----------
    config : StudyConfig
    seed : int
    quick : bool
    robot : Manipulator
    workspace : Workspace
    fit_poses, validation_poses : (n, 6) ndarrays
        The fit set and the held-out set (m, rad).
    polynomials : dict of str to Polynomial
        ``paper``, ``ga``, ``least_squares``.
    fits : dict of str to Fit
        ``ga``, ``least_squares``.
    validation : dict of str to ErrorSet
        Held-out errors per strategy (:data:`STRATEGIES`).
    needed_correction : (n_validation, 6) ndarray
        The exact correction per cable, IK_catenary - IK_line lengths (m).
    corrections : dict of str to (n_validation, 6) ndarray
        Each polynomial's dl0 per cable (m).
    trajectories : dict of str to TrajectoryResult
        ``line``, ``arc``, ``circle``.
    paper_diagnostics : dict
        What the printed coefficients give, and under a few alternative readings.
    speed : dict
        Measured wall time per pose of IK and FK (microseconds).
    map_poses : (m, 6) ndarray
        A polar grid on the crown surface and on the workspace's top (m, rad).
    map_line : ErrorSet
        The line model's error on ``map_poses``.
    timings : dict of str to float
        Wall time of each step (s).
    seconds : float
        Wall time of the whole study (s).
    limits_lifted : bool
        The model has tension limits, which the study (of the kinematics) left out.
    fk_default_failures : int
        Held-out poses where FK of the exact lengths from the model's default
        start failed (the error of the exact IK is then from the target).
    full_pose : FullPoseResult or None
        The full-pose objective and the richer correction against eq. 29.
    """

    config: StudyConfig
    seed: int
    quick: bool
    robot: Manipulator
    workspace: Workspace
    fit_poses: Float
    validation_poses: Float
    polynomials: dict[str, Correction]
    fits: dict[str, Fit]
    validation: dict[str, ErrorSet]
    needed_correction: Float
    corrections: dict[str, Float]
    trajectories: dict[str, TrajectoryResult]
    paper_diagnostics: dict[str, Any]
    speed: dict[str, float]
    map_poses: Float
    map_line: ErrorSet
    timings: dict[str, float] = field(default_factory=dict)
    seconds: float = 0.0
    limits_lifted: bool = False
    fk_default_failures: int = 0
    full_pose: FullPoseResult | None = None


#: The corrections :class:`FullPoseResult` compares: name -> (correction, objective).
FULL_POSE_FITS: dict[str, tuple[CorrectionName, Objective]] = {
    "least_squares": ("paper", "position"),
    "pose": ("paper", "pose"),
    "quadratic": ("quadratic", "position"),
    "quadratic_pose": ("quadratic", "pose"),
}
#: Their labels in the report.
FULL_POSE_LABELS: dict[str, str] = {
    "least_squares": "eq. 29: 7 coefficients, position",
    "pose": "7 coefficients, full pose",
    "quadratic": "quadratic (10), position",
    "quadratic_pose": "quadratic (10), full pose",
}


@dataclass(frozen=True)
class FullPoseResult:
    """The compensation fitted to the full pose and with the richer correction,
    against eq. 29's fit (:data:`FULL_POSE_FITS`).

    Attributes
    ----------
    orientation_weight_m : float
        Metres of residual per radian of orientation error in the full-pose
        objective (the platform's largest attachment radius).
    fits : dict of str to Fit
    validation : dict of str to ErrorSet
        Held-out errors of each.
    trajectories : dict of str to dict of str to ErrorSet
        Per trajectory, each one's errors along it (FK run along the path).
    """

    orientation_weight_m: float
    fits: dict[str, Fit]
    validation: dict[str, ErrorSet]
    trajectories: dict[str, dict[str, ErrorSet]]


# ---------------------------------------------------------------------------
# progress display
# ---------------------------------------------------------------------------
Advance = Callable[..., None]


class _Progress:
    """Rich progress bars on stderr, or nothing."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self._bar: Any = None

    @contextmanager
    def live(self) -> Iterator[_Progress]:
        if not self.enabled:
            yield self
            return
        require("progress bars (progress=True)", "rich")
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        console = Console(file=sys.stderr)
        with Progress(
            TextColumn("{task.description:<34}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[note]}"),
            TimeElapsedColumn(),
            console=console,
        ) as bar:
            self._bar = bar
            yield self
        self._bar = None

    @contextmanager
    def task(self, description: str, total: int) -> Iterator[Advance]:
        if self._bar is None:

            def noop(*_: Any, **__: Any) -> None:
                return None

            yield noop
            return
        bar = self._bar
        tid = bar.add_task(description, total=total, note="")

        def advance(steps: int = 1, note: str = "") -> None:
            bar.update(tid, advance=steps, note=note)

        try:
            yield advance
        finally:
            bar.update(tid, completed=total)


# ---------------------------------------------------------------------------
# the study
# ---------------------------------------------------------------------------
def _strategy_lengths(
    robot: Manipulator, poses: Float, strategy: str, polys: dict[str, Correction]
) -> Float:
    if strategy == "catenary":
        out: Float = robot.ik(poses, cable="catenary").lengths
        return out
    return commanded_lengths(robot, poses, None if strategy == "line" else polys[strategy])


def _needed_rms_mm(robot: Manipulator, poses: Float) -> float:
    """RMS (mm) of the exact correction IK_catenary - IK_line over ``poses``: the
    scale of the GA's box (three times it, at least the configured one)."""
    d = robot.ik(poses, cable="catenary").lengths - robot.ik(poses, cable="line").lengths
    return float(np.sqrt(np.mean(d**2))) * 1e3


def _paper_diagnostics(
    robot: Manipulator, poses: Float, needed: Float, base: ErrorSet
) -> dict[str, Any]:
    """The printed coefficients' correction beside the needed one, and a few readings."""
    ik = robot.ik(poses, cable="line")
    printed = PAPER(ik.span, ik.height, ik.H)
    readings: dict[str, Float] = {
        "as printed": printed,
        "sign reversed (lengths shortened)": -printed,
        "L read as the chord |B - A|": PAPER(ik.chord, ik.height, ik.H),
        "H read as the tension T": PAPER(ik.span, ik.height, ik.tension),
    }
    out: dict[str, Any] = {
        "dl0_mean_mm": float(np.mean(printed) * 1e3),
        "dl0_std_mm": float(np.std(printed) * 1e3),
        "needed_mean_mm": float(np.mean(needed) * 1e3),
        "needed_std_mm": float(np.std(needed) * 1e3),
        "correlation_with_needed": float(np.corrcoef(printed.ravel(), needed.ravel())[0, 1]),
        "scale_that_best_fits_needed": float(np.sum(printed * needed) / np.sum(printed * printed)),
        "readings": {},
    }
    for name, dl in readings.items():
        e = ErrorSet.of(pose_errors(robot, poses, ik.lengths + dl), poses)
        out["readings"][name] = e.summary()
    out["line_model"] = base.summary()
    return out


def _speed(robot: Manipulator, poses: Float) -> dict[str, float]:
    """Wall time per pose (microseconds) of batched IK/FK and of one-pose calls."""
    n = len(poses)
    out: dict[str, float] = {"n_batch": float(n)}
    t = time.perf_counter()
    ik_line = robot.ik(poses, cable="line")
    out["ik_line_batch_us"] = (time.perf_counter() - t) / n * 1e6
    t = time.perf_counter()
    ik_cat = robot.ik(poses, cable="catenary")
    out["ik_catenary_batch_us"] = (time.perf_counter() - t) / n * 1e6
    t = time.perf_counter()
    robot.fk(ik_cat.lengths, cable="catenary", guess=poses)
    out["fk_catenary_batch_us"] = (time.perf_counter() - t) / n * 1e6
    m = min(n, 200)
    t = time.perf_counter()
    for q in poses[:m]:
        robot.ik(q, cable="catenary")
    out["ik_catenary_single_us"] = (time.perf_counter() - t) / m * 1e6
    t = time.perf_counter()
    for q in poses[:m]:
        robot.ik(q, cable="line")
    out["ik_line_single_us"] = (time.perf_counter() - t) / m * 1e6
    del ik_line
    return out


def run_study(
    *,
    robot: Manipulator | None = None,
    workspace: Workspace | None = None,
    quick: bool = False,
    seed: int = 0,
    progress: bool = True,
    config: StudyConfig | None = None,
) -> StudyResult:
    """Redo the paper's section 3 on ``robot`` (default: the FAST similarity model).

    Parameters
    ----------
    robot : Manipulator, optional
        Default :func:`fastcable.fast_model`.
    workspace : Workspace, optional
        Default :data:`fastcable.workspace.DEFAULT_WORKSPACE` (docs/spec.md).
    quick : bool
        Use :meth:`StudyConfig.quick` (seconds) unless ``config`` is given.
    seed : int
        Seeds the samples and the GA; the same seed gives the same result.
    progress : bool
        Show progress bars on stderr (rich, one of the report extras:
        ``ImportError`` without it).
    config : StudyConfig, optional
        Sizes and options; overrides ``quick``.

    Returns
    -------
    StudyResult
    """
    t_start = time.perf_counter()
    robot = fast_model() if robot is None else robot
    # The modeling error is that of the kinematics: tension limits (a
    # workspace question, see fastcable.reach) are not part of it.
    limits_lifted = robot.has_limits
    if limits_lifted:
        robot = robot.without_limits()
    workspace = DEFAULT_WORKSPACE if workspace is None else workspace
    cfg = config if config is not None else (StudyConfig.quick() if quick else StudyConfig())
    timings: dict[str, float] = {}
    fit_rng, val_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    fit_poses = workspace.sample(cfg.n_fit, fit_rng)
    val_poses = workspace.sample(cfg.n_validation, val_rng)
    # The paper's trajectories on its workspace; the same three laid on any other.
    if workspace == DEFAULT_WORKSPACE:
        trajs = paper_trajectories(rate_hz=cfg.rate_hz)
    else:
        trajs = workspace_trajectories(workspace, rate_hz=cfg.rate_hz)
    bars = _Progress(progress)

    with bars.live():
        # -- the line model's error over the held-out set, and the needed correction
        t = time.perf_counter()
        line_val = ErrorSet.of(
            pose_errors(robot, val_poses, commanded_lengths(robot, val_poses, None)), val_poses
        )
        ik_line = robot.ik(val_poses, cable="line")
        needed = robot.ik(val_poses, cable="catenary").lengths - ik_line.lengths
        map_poses = workspace.grid(9, 24, [0.0, 1.0])
        map_line = ErrorSet.of(
            pose_errors(robot, map_poses, commanded_lengths(robot, map_poses, None)), map_poses
        )
        timings["line model error"] = time.perf_counter() - t

        # -- fits
        polys: dict[str, Correction] = {"paper": PAPER}
        fits: dict[str, Fit] = {}
        t = time.perf_counter()
        with bars.task("least-squares fit (Gauss-Newton)", 10) as adv:
            ls = fit_least_squares(
                robot, fit_poses, progress=lambda k, f: adv(1, f"RMS {f:.4f} mm")
            )
        fits["least_squares"] = ls
        timings["least-squares fit"] = time.perf_counter() - t
        t = time.perf_counter()
        with bars.task("GA fit (differential evolution)", cfg.ga_maxiter) as adv:
            ga = fit_ga(
                robot,
                fit_poses,
                seed=seed,
                popsize=cfg.ga_popsize,
                max_iterations=cfg.ga_maxiter,
                bound_mm=max(cfg.ga_bound_mm, 2.0 * _needed_rms_mm(robot, fit_poses)),
                eps0_mm=cfg.eps0_mm,
                rtol=cfg.ga_tol,
                progress=lambda k, f: adv(1, f"best {f:.4f} mm"),
            )
        fits["ga"] = ga
        timings["GA fit"] = time.perf_counter() - t
        polys["ga"] = ga.polynomial
        polys["least_squares"] = ls.polynomial

        # -- held-out evaluation
        t = time.perf_counter()
        validation: dict[str, ErrorSet] = {"line": line_val}
        corrections: dict[str, Float] = {}
        for name in ("paper", "ga", "least_squares"):
            dl = polys[name](ik_line.span, ik_line.height, ik_line.H)
            corrections[name] = dl
            validation[name] = ErrorSet.of(
                pose_errors(robot, val_poses, ik_line.lengths + dl), val_poses
            )
        # FK from the model's default start (not the target, where it would
        # start at rest); where that fails (far from the home pose, as at
        # full scale), from the target, and counted
        exact = robot.ik(val_poses, cable="catenary").lengths
        fk_cat = robot.fk(exact, cable="catenary", on_error="mask")
        reached = np.array(np.atleast_2d(fk_cat.poses))
        default_failures = np.flatnonzero(np.atleast_1d(fk_cat.status) != 0)
        if default_failures.size:
            bad = default_failures
            reached[bad] = val_poses[bad] + pose_errors(robot, val_poses[bad], exact[bad])
        validation["catenary"] = ErrorSet.of(reached - val_poses, val_poses)
        diag = _paper_diagnostics(robot, val_poses, needed, line_val)
        timings["held-out evaluation"] = time.perf_counter() - t

        # -- trajectories
        t = time.perf_counter()
        traj_results: dict[str, TrajectoryResult] = {}
        with bars.task("trajectories x strategies", len(trajs) * len(STRATEGIES)) as adv:
            for tname, traj in trajs.items():
                errs: dict[str, ErrorSet] = {}
                for s in STRATEGIES:
                    lengths = _strategy_lengths(robot, traj.poses, s, polys)
                    e = pose_errors(robot, traj.poses, lengths, sequence=True)
                    errs[s] = ErrorSet.of(e, traj.poses)
                    adv(1, f"{tname}: {s}")
                traj_results[tname] = TrajectoryResult(traj, errs)
        timings["trajectories"] = time.perf_counter() - t

        # -- the full pose: eq. 29's fit against the full-pose objective and
        # the richer correction, held out and along the trajectories
        t = time.perf_counter()
        weight = float(np.max(np.linalg.norm(robot.attachments, axis=1)))
        pose_fits: dict[str, Fit] = {"least_squares": ls}
        with bars.task("full-pose fits", len(FULL_POSE_FITS) - 1) as adv:
            for name, (corr, obj) in FULL_POSE_FITS.items():
                if name != "least_squares":
                    pose_fits[name] = fit_least_squares(
                        robot,
                        fit_poses,
                        objective=obj,
                        correction=corr,
                        orientation_weight_m=weight,
                    )
                    adv(1, name)
        pose_val = {
            name: ErrorSet.of(
                pose_errors(robot, val_poses, commanded_lengths(robot, val_poses, f.polynomial)),
                val_poses,
            )
            for name, f in pose_fits.items()
        }
        pose_trajs = {
            tname: {
                name: ErrorSet.of(
                    pose_errors(
                        robot,
                        traj.poses,
                        commanded_lengths(robot, traj.poses, f.polynomial),
                        sequence=True,
                    ),
                    traj.poses,
                )
                for name, f in pose_fits.items()
            }
            for tname, traj in trajs.items()
        }
        full_pose = FullPoseResult(weight, pose_fits, pose_val, pose_trajs)
        timings["full-pose fits"] = time.perf_counter() - t

        t = time.perf_counter()
        speed = _speed(robot, trajs["circle"].poses)
        timings["speed measurement"] = time.perf_counter() - t

    return StudyResult(
        config=cfg,
        seed=seed,
        quick=quick,
        robot=robot,
        workspace=workspace,
        fit_poses=fit_poses,
        validation_poses=val_poses,
        polynomials=polys,
        fits=fits,
        validation=validation,
        needed_correction=needed,
        corrections=corrections,
        trajectories=traj_results,
        paper_diagnostics=diag,
        speed=speed,
        map_poses=map_poses,
        map_line=map_line,
        timings=timings,
        seconds=time.perf_counter() - t_start,
        limits_lifted=limits_lifted,
        fk_default_failures=int(default_failures.size),
        full_pose=full_pose,
    )

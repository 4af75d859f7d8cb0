"""The ``fastcable simulate`` command's report: three commands along a trajectory.

Writes ``report.md`` (the commands' position and orientation errors),
``results.json`` and two figures: the platform's position error over time
for each command (``tracking.png``) and the static command's cable tensions
at both ends beside their limits (``tensions.png``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fastcable import ConvergenceError
from fastcable.dynamics import ModeCable
from fastcable.paper.tracking import COMMANDS, Tracking, track
from fastcable.paper.trajectories import Trajectory, paper_trajectories, workspace_trajectories
from fastcable.workspace import workspace_from_config

if TYPE_CHECKING:
    from fastcable.manipulator import Manipulator

__all__ = ["TrackingReport", "trajectories_of", "write_tracking_report"]


@dataclass(frozen=True)
class TrackingReport:
    """What :func:`write_tracking_report` wrote, and the runs it made.

    Attributes
    ----------
    runs : dict
        The :class:`~fastcable.paper.tracking.Tracking` of each command.
    report, results : Path
        ``report.md`` and ``results.json``.
    figures : dict
        ``"tracking"`` and ``"tensions"``: the figures' paths.
    failed : dict
        Why a command could not run, by command.
    """

    runs: dict[str, Tracking]
    report: Path
    results: Path
    figures: dict[str, Path]
    failed: dict[str, str]


def trajectories_of(robot: Manipulator) -> dict[str, Trajectory]:
    """The paper's line, arc and circle over the robot's workspace (the paper's own for FAST 40 m)."""
    table = robot.config.get("workspace")
    if table is None:
        return paper_trajectories()
    return workspace_trajectories(workspace_from_config(table))


def write_tracking_report(
    robot: Manipulator,
    out: str | Path,
    *,
    trajectory: str = "circle",
    speed_factor: float = 1.0,
    gust: tuple[float, float, float] | None = None,
    cable: ModeCable = "lumped",
    segments: int = 10,
    duration: float | None = None,
    name: str = "the model",
    progress: Callable[[str], None] | None = None,
) -> TrackingReport:
    """Run the three commands along ``trajectory`` and write the report into ``out``.

    ``gust`` (N) is a (1 - cos) force on the platform over the middle fifth
    of the run. See :func:`fastcable.paper.tracking.track` for the rest.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = trajectories_of(robot)
    if trajectory not in paths:
        raise ValueError(f"trajectory must be one of {', '.join(paths)}, got {trajectory!r}")
    path = paths[trajectory]
    runs: dict[str, Tracking] = {}
    failed: dict[str, str] = {}
    for command in COMMANDS:
        if progress is not None:
            progress(f"{command} command")
        try:
            runs[command] = track(
                robot,
                path,
                command,
                speed_factor=speed_factor,
                cable=cable,
                segments=segments,
                gust=gust,
                duration=duration,
            )
        except (ValueError, ConvergenceError) as exc:
            # One command's failure (its start, say) leaves the others' runs.
            failed[command] = str(exc)
    if not runs:
        raise ConvergenceError(f"no command could be run: {failed}")
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = {
        "tracking": _plot_errors(plt, runs, out_dir / "tracking.png", path, speed_factor),
        "tensions": _plot_tensions(
            plt, robot, runs.get("static", next(iter(runs.values()))), out_dir / "tensions.png"
        ),
    }
    speed = path.speed * speed_factor
    rows = {
        c: {
            "position_rms_mm": r.rms_mm,
            "position_max_mm": r.max_mm,
            "orientation_max_mrad": float(np.max(r.orientation_error_mrad)),
            "steps": r.simulation.steps,
            "rejected": r.simulation.rejected,
            "violation": None
            if r.simulation.violation is None
            else {
                "t_s": r.simulation.violation.t,
                "cable": r.simulation.violation.cable + 1,
                "tension_n": r.simulation.violation.tension,
            },
        }
        for c, r in runs.items()
    }
    results = out_dir / "results.json"
    results.write_text(
        json.dumps(
            {
                "model": name,
                "trajectory": trajectory,
                "speed_m_per_s": speed,
                "speed_factor": speed_factor,
                "cable": cable,
                "segments": segments,
                "gust_n": None if gust is None else list(gust),
                "duration_s": float(next(iter(runs.values())).simulation.t[-1]),
                "commands": rows,
                "failed": failed,
            },
            indent=2,
        )
        + "\n",
        encoding="utf-8",
    )
    lines = [
        f"# The {trajectory} on {name}, commanded three ways",
        "",
        f"The platform runs the {trajectory} at {speed * 1e3:.4g} mm/s ({speed_factor:g} times "
        f"the trajectory's speed) from rest, its speed rising over the first 5 s, on "
        + (f"lumped cables ({segments} segments each)" if cable == "lumped" else f"{cable} cables")
        + (f", with a gust of {list(gust)} N over the middle fifth" if gust else "")
        + ". Each command is the lengths for each sample's target, the winches moving "
        "linearly between samples.",
        "",
        "| command | position RMS (mm) | max (mm) | orientation max (mrad) | steps | first limit violation |",
        "|---|---|---|---|---|---|",
    ]
    for c, row in rows.items():
        v = runs[c].simulation.violation
        where = "none" if v is None else f"cable {v.cable + 1} at {v.t:.3g} s ({v.tension:.4g} N)"
        lines.append(
            f"| {c} | {row['position_rms_mm']:.3f} | {row['position_max_mm']:.3f} | "
            f"{row['orientation_max_mrad']:.3f} | {row['steps']} | {where} |"
        )
    for c, why in failed.items():
        lines.append(f"| {c} | did not run: {why} | | | | |")
    lines += [
        "",
        "- line: the line model's IK, blind to the cables' sag;",
        "- static: the exact catenary IK of each target;",
        "- feedforward: the catenary IK of each target under the wrench -(m a, J alpha) "
        "its motion asks of the cables.",
        "",
        "![Position error](tracking.png)",
        "",
        "![Tensions](tensions.png)",
        "",
    ]
    report = out_dir / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return TrackingReport(runs, report, results, figures, failed)


def _plot_errors(
    plt: object, runs: dict[str, Tracking], path: Path, trajectory: Trajectory, factor: float
) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))  # type: ignore[attr-defined]
    for c, r in runs.items():
        ax.plot(r.simulation.t, r.position_error_mm, label=f"{c}: RMS {r.rms_mm:.3g} mm", lw=1)
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position error (mm)")
    ax.set_title(f"{trajectory.name} at {factor:g}x its speed: the platform's error by command")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)  # type: ignore[attr-defined]
    return path


def _plot_tensions(plt: object, robot: Manipulator, run: Tracking, path: Path) -> Path:
    sim = run.simulation
    fig, ax = plt.subplots(figsize=(8, 4))  # type: ignore[attr-defined]
    for i in range(robot.n_cables):
        (line,) = ax.plot(sim.t, sim.tension_platform[:, i], lw=0.6, label=f"cable {i + 1}")
        ax.plot(sim.t, sim.tension_anchor[:, i], lw=0.6, ls="--", color=line.get_color())
    for limit in (robot.tension_min, robot.tension_max):
        for value in np.unique(limit[np.isfinite(limit) & (limit > 0)]):
            ax.axhline(value, color="k", lw=0.8, ls=":")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tension (N)")
    ax.set_title(f"{run.command} command: tensions at the platform (solid) and anchor (dashed)")
    ax.legend(ncol=3, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)  # type: ignore[attr-defined]
    return path

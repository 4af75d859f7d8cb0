"""The ``fastcable workspace`` report: where a robot can hold its platform,
line model against catenary.

For one model: the wrench-feasibility margin on a grid over its frame
(the platform level, at the home orientation), the feasible volume of each
cable model and the volume only one of them calls feasible, and a
horizontal and a vertical cross section of the margin through the home
pose with both boundaries drawn over each other. Writes ``report.md``,
``results.json`` and the figures into a directory.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from fastcable._arrays import CableName
from fastcable._core import __version__
from fastcable._extras import require
from fastcable.manipulator import Manipulator
from fastcable.reach import MarginGrid, margin_grid

__all__ = ["WorkspaceReport", "frame_box", "write_workspace_report"]

Float = npt.NDArray[np.float64]
Progress = Callable[[str], None]


def frame_box(robot: Manipulator) -> tuple[Float, Float]:
    """The box the report maps (m): around the home position, 0.9 of the way
    to the nearest anchor horizontally, from a third of that below the home
    height up to 0.9 of the way to the anchors' lowest top."""
    home = np.asarray(robot.home[:3], dtype=np.float64)
    reach_xy = 0.9 * float(np.min(np.hypot(*(robot.anchors[:, :2] - home[:2]).T)))
    top = home[2] + 0.9 * (float(robot.anchors[:, 2].min()) - home[2])
    lo = np.array([home[0] - reach_xy, home[1] - reach_xy, home[2] - reach_xy / 3])
    hi = np.array([home[0] + reach_xy, home[1] + reach_xy, top])
    return lo, hi


@dataclass(frozen=True)
class WorkspaceReport:
    """What :func:`write_workspace_report` wrote and measured."""

    report: Path
    results: Path
    figures: dict[str, Path]
    volumes_m3: dict[str, float]


def write_workspace_report(
    robot: Manipulator,
    out: str | Path,
    *,
    name: str,
    cables: Sequence[CableName] = ("line", "catenary"),
    n: int = 41,
    section_n: int = 161,
    wrench: npt.ArrayLike | None = None,
    progress: Progress | None = None,
) -> WorkspaceReport:
    """Map the wrench-feasible workspace of ``robot`` and write the report into ``out``.

    Parameters
    ----------
    robot : Manipulator
    out : path
        Output directory (created).
    name : str
        The model's name, for the report.
    cables : sequence of {"line", "catenary"}
        The cable models to compare.
    n : int
        Grid points per axis of the volume grid (n^3 poses per cable model).
    section_n : int
        Grid points per axis of each cross section.
    wrench : array_like, (6,) or (k, 6), optional
        External wrench(es) the platform must hold besides its weight, as
        for :meth:`fastcable.Manipulator.wrench_feasible`.
    progress : callable, optional
        Called with a description before each step.
    """
    require("the workspace report", "matplotlib")
    t0 = time.perf_counter()
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _: None)
    lo, hi = frame_box(robot)
    angles = (float(robot.home[3]), float(robot.home[4]), float(robot.home[5]))
    used = list(dict.fromkeys(cables))
    home = np.asarray(robot.home[:3], dtype=np.float64)
    grids: dict[str, MarginGrid] = {}
    timings: dict[str, float] = {}
    for cable in used:
        say(f"{cable} volume grid ({n}^3 poses)")
        t = time.perf_counter()
        axes = [np.linspace(lo[k], hi[k], n) for k in range(3)]
        grids[cable] = margin_grid(robot, *axes, cable=cable, orientation=angles, wrench=wrench)
        timings[f"{cable} grid"] = time.perf_counter() - t
    volumes = {c: g.volume_m3 for c, g in grids.items()}
    only: dict[str, float] = {}
    if len(grids) == 2:
        cell = grids[used[0]].volume_m3 / max(int(grids[used[0]].feasible.sum()), 1)
        a, b = grids["line"].feasible, grids["catenary"].feasible
        only = {
            "line only": float(np.count_nonzero(a & ~b)) * cell,
            "catenary only": float(np.count_nonzero(b & ~a)) * cell,
        }
    sections: dict[str, dict[str, Any]] = {}
    for plane in ("horizontal", "vertical"):
        say(f"{plane} cross section")
        u = np.linspace(lo[0], hi[0], section_n)
        v = (
            np.linspace(lo[1], hi[1], section_n)
            if plane == "horizontal"
            else np.linspace(lo[2], hi[2], section_n)
        )
        margins: dict[str, Float] = {}
        for cable in used:
            y: npt.ArrayLike
            z: npt.ArrayLike
            if plane == "horizontal":
                y, z = v, [home[2], home[2] + 1e-9]
            else:
                y, z = [home[1], home[1] + 1e-9], v
            g = margin_grid(robot, u, y, z, cable=cable, orientation=angles, wrench=wrench)
            margins[cable] = g.margin[:, 0, :] if plane == "vertical" else g.margin[:, :, 0]
        sections[plane] = {"u": u, "v": v, "margins": margins}
    say("figures")
    figures = _figures(out_dir, name, sections, home)
    seconds = time.perf_counter() - t0
    results = {
        "fastcable": __version__,
        "model": name,
        "n_cables": robot.n_cables,
        "box_m": {"lower": lo.tolist(), "upper": hi.tolist()},
        "orientation_rad": list(angles),
        "grid_points_per_axis": n,
        "external_wrenches": [] if wrench is None else np.atleast_2d(wrench).tolist(),
        "volumes_m3": volumes,
        "only_one_feasible_m3": only,
        "timings_s": timings,
        "seconds": seconds,
    }
    results_path = out_dir / "results.json"
    results_path.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    report_path = out_dir / "report.md"
    report_path.write_text(_markdown(results, figures), encoding="utf-8")
    return WorkspaceReport(report_path, results_path, figures, volumes)


def _figures(
    out_dir: Path, name: str, sections: dict[str, dict[str, Any]], home: Float
) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths: dict[str, Path] = {}
    styles = {"line": ("tab:blue", "--"), "catenary": ("tab:red", "-")}
    for plane, sec in sections.items():
        fig, ax = plt.subplots(figsize=(6.4, 5.2), layout="constrained")
        first = next(iter(sec["margins"]))
        shown = "catenary" if "catenary" in sec["margins"] else first
        m = np.where(np.isfinite(sec["margins"][shown]), sec["margins"][shown], np.nan)
        levels = np.linspace(np.nanmin(m), np.nanmax(m), 21) if np.isfinite(m).any() else 10
        cs = ax.contourf(sec["u"], sec["v"], m.T, levels=levels, cmap="viridis")
        fig.colorbar(cs, ax=ax, label=f"{shown} margin (N)")
        for cable, margin in sec["margins"].items():
            colour, dash = styles[cable]
            filled = np.where(np.isfinite(margin), margin, -1e300)
            ax.contour(sec["u"], sec["v"], filled.T, levels=[0.0], colors=colour, linestyles=dash)
            ax.plot([], [], color=colour, linestyle=dash, label=f"{cable} boundary")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)" if plane == "horizontal" else "z (m)")
        where = f"z = {home[2]:.2f} m" if plane == "horizontal" else f"y = {home[1]:.2f} m"
        ax.set_title(f"{name}: margin, {plane} section at {where}")
        ax.set_aspect("equal")
        ax.legend(loc="lower right")
        path = out_dir / f"margin_{plane}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths[plane] = path
    return paths


def _vector(v: Sequence[float]) -> str:
    """A short vector for prose: ``(-8.07, -8.07, 0.9)``, at most 4 significant digits."""
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def _markdown(res: dict[str, Any], figures: dict[str, Path]) -> str:
    lines = [
        f"# Wrench-feasible workspace of `{res['model']}` ({res['n_cables']} cables)",
        "",
        "Where every cable stays within its tension limits while it holds the platform, at the home",
        f"orientation {_vector(res['orientation_rad'])} rad, over the box "
        f"{_vector(res['box_m']['lower'])} to {_vector(res['box_m']['upper'])} m "
        f"({res['grid_points_per_axis']}^3 grid points per cable model).",
        "",
    ]
    if res["external_wrenches"]:
        lines += [
            "Besides its weight the platform holds each of these external wrenches (force N at its",
            "centre, moment N m about it, inertial frame): "
            + "; ".join(_vector(w) for w in res["external_wrenches"])
            + ".",
            "",
        ]
    lines += ["| cable model | feasible volume (m^3) |", "|---|---|"]
    lines += [f"| {c} | {v:.4g} |" for c, v in res["volumes_m3"].items()]
    if res["only_one_feasible_m3"]:
        lines += ["", "| only one calls it feasible | volume (m^3) |", "|---|---|"]
        lines += [f"| {k} | {v:.4g} |" for k, v in res["only_one_feasible_m3"].items()]
    lines += [""]
    lines += [f"![{plane} section]({p.name})" for plane, p in figures.items()]
    lines += ["", f"fastcable {res['fastcable']}, {res['seconds']:.1f} s.", ""]
    return "\n".join(lines)

"""The ``fastcable sensitivity`` report: how the model's parameter errors
move the platform, to first order and by Monte Carlo.

For one model, over its workspace: the first-order position and orientation
error one standard uncertainty of each parameter causes
(:func:`fastcable.uncertainty.sensitivity`), and the distribution of the
pose error when all of them are off at once
(:func:`fastcable.uncertainty.monte_carlo`) for the exact model's commands
and for the line model compensated by the paper's polynomial (fitted by
least squares on the nominal model). Writes ``report.md``,
``results.json`` and ``sensitivity.png`` into a directory.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from fastcable import __version__
from fastcable._extras import require
from fastcable.manipulator import Manipulator
from fastcable.paper.compensation import commanded_lengths, fit_least_squares
from fastcable.uncertainty import (
    PARAMETERS,
    UNCERTAINTY,
    MonteCarlo,
    Sensitivity,
    monte_carlo,
    sensitivity,
)
from fastcable.workspace import workspace_from_config

__all__ = ["SensitivityReport", "write_sensitivity_report"]

Float = npt.NDArray[np.float64]
Progress = Callable[[str], None]


@dataclass(frozen=True)
class SensitivityReport:
    """What :func:`write_sensitivity_report` wrote and measured."""

    report: Path
    results: Path
    figure: Path
    sensitivity: Sensitivity
    monte_carlo: MonteCarlo


def write_sensitivity_report(
    robot: Manipulator,
    out: str | Path,
    *,
    name: str,
    poses: int = 300,
    samples: int = 200,
    seed: int = 0,
    uncertainty: Mapping[str, float] | None = None,
    progress: Progress | None = None,
) -> SensitivityReport:
    """Write the sensitivity report of ``robot`` into ``out``.

    Parameters
    ----------
    robot : Manipulator
        The nominal model (its tension limits are left out: this is about
        where the platform goes).
    out : path
        Output directory (created).
    name : str
        The model's name, for the report.
    poses : int
        Poses sampled from the model's workspace (the first-order figures
        and each Monte Carlo sample's).
    samples : int
        Monte Carlo samples.
    seed : int
        Seed of the poses and the draws.
    uncertainty : mapping of str to float, optional
        Standard uncertainties (default :data:`fastcable.uncertainty.UNCERTAINTY`).
    progress : callable, optional
        Called with a description before each step.
    """
    require("the sensitivity report", "matplotlib")
    t0 = time.perf_counter()
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _: None)
    kin = robot.without_limits() if robot.has_limits else robot
    table = dict(UNCERTAINTY if uncertainty is None else uncertainty)
    rng = np.random.default_rng(seed)
    workspace = workspace_from_config(robot.config.get("workspace"))
    q = workspace.sample(poses, rng)
    say(f"first-order sensitivity ({poses} poses)")
    sens = sensitivity(kin, q, PARAMETERS, uncertainty=table)
    say("compensation polynomial (least squares on the nominal model)")
    fit = fit_least_squares(kin, workspace.sample(poses, rng))
    say(f"Monte Carlo ({samples} samples of {poses} poses)")
    mc = monte_carlo(
        kin,
        q,
        samples=samples,
        seed=seed,
        uncertainty=table,
        commands={"compensated": commanded_lengths(kin, q, fit.polynomial)},
    )
    say("figure")
    figure = _figure(out_dir, name, sens, mc)
    results: dict[str, Any] = {
        "fastcable": __version__,
        "model": name,
        "poses": poses,
        "samples": samples,
        "seed": seed,
        "uncertainty": table,
        "first_order": {
            k: {"position_mm": p, "orientation_mrad": o}
            for k, (p, o) in sens.by_parameter().items()
        },
        "first_order_total_position_rms_mm": sens.predicted_rms_mm(),
        "monte_carlo": mc.summary(),
        "fk_failures": mc.failed,
        "compensation": fit.polynomial.as_dict(),
        "seconds": time.perf_counter() - t0,
    }
    results_path = out_dir / "results.json"
    results_path.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    report_path = out_dir / "report.md"
    report_path.write_text(_markdown(results, figure), encoding="utf-8")
    return SensitivityReport(report_path, results_path, figure, sens, mc)


def _figure(out_dir: Path, name: str, sens: Sensitivity, mc: MonteCarlo) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = sens.by_parameter()
    labels = list(groups)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    y = np.arange(len(labels))
    a.barh(y - 0.2, [groups[k][0] for k in labels], height=0.4, label="position (mm)")
    a.barh(y + 0.2, [groups[k][1] for k in labels], height=0.4, label="orientation (mrad)")
    a.set_yticks(y, [f"{k} ({_uncertainty_text(k, mc.uncertainty)})" for k in labels])
    a.invert_yaxis()
    a.set_xlabel("RMS pose error over the workspace, first order")
    a.set_title(f"{name}: one standard uncertainty of each parameter")
    a.legend(loc="lower right")
    for key, colour in (("exact", "tab:red"), ("compensated", "tab:blue")):
        if key in mc.position_mm:
            v = mc.position_mm[key]
            v = v[np.isfinite(v)]
            b.hist(v, bins=60, histtype="step", color=colour, label=f"{key} model's commands")
    b.set_xlabel("position error (mm), every sample and pose")
    b.set_ylabel("count")
    b.set_title(
        f"Monte Carlo, all parameters at once ({len(next(iter(mc.position_mm.values())))} samples)"
    )
    b.legend()
    path = out_dir / "sensitivity.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _uncertainty_text(name: str, table: Mapping[str, float]) -> str:
    u = table.get(name, 0.0)
    return f"{100 * u:g}%" if name in ("mass", "w", "ea") else f"{1e3 * u:g} mm"


def _markdown(res: dict[str, Any], figure: Path) -> str:
    unc = res["uncertainty"]
    lines = [
        f"# Parameter sensitivity of `{res['model']}`",
        "",
        "The controller commands its nominal model's lengths; the platform hangs where the real",
        "parameters put it. Standard uncertainties assumed: "
        + ", ".join(f"{k} {_uncertainty_text(k, unc)}" for k in unc)
        + " (mass, w and EA relative, of every cable at once; each anchor and attachment",
        "coordinate and each winch's length offset on its own).",
        "",
        f"## First order ({res['poses']} workspace poses)",
        "",
        "| parameter | uncertainty | position RMS (mm) | orientation RMS (mrad) |",
        "|---|---|---|---|",
    ]
    for k, v in res["first_order"].items():
        lines.append(
            f"| {k} | {_uncertainty_text(k, unc)} | {v['position_mm']:.3g} | "
            f"{v['orientation_mrad']:.3g} |"
        )
    lines += [
        "",
        f"All at once, to first order: {res['first_order_total_position_rms_mm']:.3g} mm RMS.",
        "",
        f"## Monte Carlo ({res['samples']} samples, seed {res['seed']})",
        "",
        "| commands | position RMS (mm) | p50 | p95 | p99 | max | orientation RMS (mrad) |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, s in res["monte_carlo"].items():
        lines.append(
            f"| {k} | {s['position_rms_mm']:.3g} | {s['position_p50_mm']:.3g} | "
            f"{s['position_p95_mm']:.3g} | {s['position_p99_mm']:.3g} | "
            f"{s['position_max_mm']:.3g} | {s['orientation_rms_mrad']:.3g} |"
        )
    lines += [
        "",
        "The compensated line model's error includes the polynomial's own residual on the",
        "nominal model; FK failures per command model: "
        + ", ".join(f"{k} {v}" for k, v in res["fk_failures"].items())
        + ".",
        "",
        f"![sensitivity]({figure.name})",
        "",
        f"fastcable {res['fastcable']}, {res['seconds']:.1f} s.",
        "",
    ]
    return "\n".join(lines)

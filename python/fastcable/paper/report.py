"""Turn a :class:`~fastcable.paper.study.StudyResult` into ``report.md``, ``results.json`` and PNGs.

``results.json`` holds at least these keys (the contract of ``fastcable
reproduce``; more are added beside them):

* ``line_model_error``: {rms_mm, max_mm, n};
* ``compensation``: {paper, ga, least_squares}, each {coefficients {a1..d},
  rms_mm, max_mm}, on the held-out set;
* ``trajectories``: {line, arc, circle}, each {points, and per strategy
  line, paper, ga, least_squares, catenary: {rms_mm, max_mm, rms_mrad}};
* ``seconds``: the run's wall time.

Every number is finite or ``null``: the file is strict JSON.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation  # type: ignore[import-untyped]

from fastcable import __version__
from fastcable._extras import require
from fastcable.manipulator import Manipulator, fast_model
from fastcable.paper.compensation import COEFFICIENT_NAMES, PAPER_RMS_MM, Fit
from fastcable.paper.study import (
    FULL_POSE_LABELS,
    STRATEGIES,
    STRATEGY_LABELS,
    ErrorSet,
    StudyConfig,
    StudyResult,
)
from fastcable.paper.trajectories import PAPER_MEASURED_RMS_MM

__all__ = ["ReportFiles", "against_paper", "results_dict", "write_report"]


@dataclass(frozen=True)
class ReportFiles:
    """Paths of what :func:`write_report` wrote.

    Attributes
    ----------
    report : Path
        ``report.md``.
    results : Path
        ``results.json``.
    figures : dict of str to Path
        The PNGs by key.
    """

    report: Path
    results: Path
    figures: dict[str, Path]


def _clean(x: Any) -> Any:
    """JSON-ready copy: numpy scalars and arrays to Python, NaN and inf to None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, np.generic):
        return _clean(x.item())
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, Path):
        return str(x)
    return x


def against_paper(result: StudyResult) -> list[dict[str, Any]]:
    """The paper's reported numbers beside this run's: each row a quantity,
    the paper's value (or ``None`` where it reports none) and ours."""
    val = result.validation
    ga, ls, printed = (
        val["ga"].summary(),
        val["least_squares"].summary(),
        val["paper"].summary(),
    )
    out: list[dict[str, Any]] = [
        {
            "quantity": "printed coefficients (eq. 35), held-out RMS position error (mm)",
            "paper": PAPER_RMS_MM,
            "ours": printed["rms_mm"],
        },
        {
            "quantity": "GA fit (the paper's method), held-out RMS position error (mm)",
            "paper": PAPER_RMS_MM,
            "ours": ga["rms_mm"],
        },
        {
            "quantity": "least-squares fit, held-out RMS position error (mm)",
            "paper": None,
            "ours": ls["rms_mm"],
        },
        {
            "quantity": "GA fit, largest error on its fit set (mm; eq. 30 asks <= 1)",
            "paper": None,
            "ours": result.fits["ga"].max_mm,
        },
    ]
    for name, tr in result.trajectories.items():
        out += [
            {
                "quantity": f"{name}: RMS position error (mm), {STRATEGY_LABELS[s]}",
                "paper": PAPER_MEASURED_RMS_MM[name] if s == "ga" else None,
                "ours": tr.errors[s].summary()["rms_mm"],
            }
            for s in ("ga", "least_squares", "catenary")
        ]
    return out


def results_dict(result: StudyResult, *, command: str = "") -> dict[str, Any]:
    """The content of ``results.json`` (JSON-ready, NaN-free)."""
    line = result.validation["line"]
    comp: dict[str, Any] = {}
    for name in ("paper", "ga", "least_squares"):
        s = result.validation[name].summary()
        entry: dict[str, Any] = {
            "coefficients": result.polynomials[name].as_dict(),
            **s,
            "n": len(result.validation_poses),
        }
        if name in result.fits:
            f = result.fits[name]
            entry["fit_set"] = {
                "rms_mm": f.rms_mm,
                "max_mm": f.max_mm,
                "constraint_met": f.feasible,
                "n": len(result.fit_poses),
                "iterations": f.iterations,
                "fk_evaluations": f.nfev,
                "seconds": f.seconds,
                "settings": dict(f.settings),
            }
        comp[name] = entry
    comp["paper"]["paper_reported_rms_mm"] = PAPER_RMS_MM
    comp["catenary"] = {
        **result.validation["catenary"].summary(),
        "n": len(result.validation_poses),
    }
    trajs: dict[str, Any] = {}
    for name, tr in result.trajectories.items():
        t = tr.trajectory
        trajs[name] = {
            "points": len(t),
            "duration_s": t.duration,
            "rate_hz": result.config.rate_hz,
            "speed_mm_per_s": t.speed * 1e3,
            "path_length_m": t.path_length,
            "paper_measured_rms_mm": PAPER_MEASURED_RMS_MM[name],
            **{s: {**tr.errors[s].summary(), "failed": tr.errors[s].n_failed} for s in STRATEGIES},
        }
    ws = result.workspace
    out = {
        "fastcable_version": __version__,
        "command": command,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "seed": result.seed,
        "quick": result.quick,
        "config": asdict(result.config),
        "workspace": {**asdict(ws), "description": ws.describe()},
        "line_model_error": {
            **line.summary(),
            "n": len(result.validation_poses),
            "mean_error_mm": (np.nanmean(line.errors[:, :3], axis=0) * 1e3).tolist(),
        },
        "compensation": comp,
        "paper_coefficients_diagnostics": result.paper_diagnostics,
        "trajectories": trajs,
        "full_pose": _full_pose_dict(result),
        "speed_us_per_pose": result.speed,
        "against_paper": against_paper(result),
        "timings_s": result.timings,
        "seconds": result.seconds,
    }
    cleaned: dict[str, Any] = _clean(out)
    return cleaned


def _full_pose_dict(result: StudyResult) -> dict[str, Any] | None:
    fp = result.full_pose
    if fp is None:
        return None
    return {
        "orientation_weight_m": fp.orientation_weight_m,
        "fits": {
            name: {
                "coefficients": f.polynomial.as_dict(),
                "settings": dict(f.settings),
                "held_out": fp.validation[name].summary(),
                "trajectories": {t: e[name].summary() for t, e in fp.trajectories.items()},
            }
            for name, f in fp.fits.items()
        },
    }


# ---------------------------------------------------------------------------
# report.md
# ---------------------------------------------------------------------------
def _cable_weight_ratio(robot: Manipulator) -> float:
    """The cables' total weight (w times the chord) at the home pose over the platform's."""
    q = robot.home
    rot = Rotation.from_euler("ZYX", q[5:2:-1]).as_matrix()
    points = robot.attachments @ rot.T + q[:3]
    chords = np.linalg.norm(robot.anchors - points, axis=1)
    return float(np.sum(robot.w * chords) / robot.weight)


def _f(x: float, digits: int = 3) -> str:
    if x is None or not math.isfinite(x):
        return "—"
    if x != 0 and (abs(x) < 10 ** (-digits) or abs(x) >= 1e6):
        return f"{x:.2e}"
    return f"{x:.{digits}f}"


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


@dataclass(frozen=True)
class _Context:
    """What every section of ``report.md`` reads."""

    result: StudyResult
    res: dict[str, Any]
    figs: dict[str, Path]
    command: str
    cfg: StudyConfig
    val: dict[str, ErrorSet]
    comp: dict[str, Any]
    ga_fit: Fit
    ls_fit: Fit
    line_s: dict[str, float]
    diag: dict[str, Any]
    name: str | None


def _title(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    res = ctx.res
    command = ctx.command
    name = ctx.name
    add("# The paper's study, redone: line model, compensation polynomial, exact catenary\n")
    on = (
        "the FAST 40 m similarity model (Table 1)"
        if name is None
        else f"the model `{name}` ({result.robot.config['model'].get('description', '')})"
    )
    add(
        "*A Modeling Method of the Cable Driven Parallel Manipulator for FAST*, section 3, "
        f"on {on}, by `fastcable` "
        f"{__version__}. Run: `{command or 'fastcable reproduce'}`"
        f"{' (--quick: a small version, not the study)' if result.quick else ''}, "
        f"seed {result.seed}, {res['created']}, {result.seconds:.1f} s on "
        f"{os.cpu_count()} cores ({platform.machine()}).\n"
    )

    return md


def _headline(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    figs = ctx.figs
    val = ctx.val
    comp = ctx.comp
    ga_fit = ctx.ga_fit
    ls_fit = ctx.ls_fit
    line_s = ctx.line_s
    name = ctx.name
    add("## Headline\n")
    rows = [
        [
            "line model alone (eq. 28)",
            f"{_f(line_s['rms_mm'])} / {_f(line_s['max_mm'])}",
            "not given",
        ],
        [
            "paper's coefficients (eq. 35), as printed",
            f"{_f(comp['paper']['rms_mm'])} / {_f(comp['paper']['max_mm'])}",
            f"{PAPER_RMS_MM} (its own fit)",
        ],
        [
            "GA fit (differential evolution, the paper's method)",
            f"{_f(comp['ga']['rms_mm'])} / {_f(comp['ga']['max_mm'])}",
            f"{PAPER_RMS_MM}",
        ],
        [
            "least-squares fit (Gauss-Newton), same 7 coefficients",
            f"{_f(comp['least_squares']['rms_mm'])} / {_f(comp['least_squares']['max_mm'])}",
            "—",
        ],
        [
            "exact catenary IK",
            f"{_f(comp['catenary']['rms_mm'], 2)} / {_f(comp['catenary']['max_mm'], 2)}",
            "—",
        ],
    ]
    add(
        _table(
            [
                f"strategy (held-out workspace, {len(result.validation_poses)} poses)",
                "ours: RMS / max position error (mm)",
                "paper (mm)",
            ],
            rows,
        )
    )
    ga_s, ls_s = val["ga"].summary(), val["least_squares"].summary()
    if name is not None:
        # another model: the paper's fit and coefficients are the 40 m model's
        add(
            f"\nThe line model leaves the platform {_f(line_s['rms_mm'], 1)} mm RMS from where it "
            f"should be. Refitted on this model, the paper's seven-coefficient polynomial brings "
            f"that to {_f(ga_s['rms_mm'], 4)} mm by the paper's own method (GA) and "
            f"{_f(ls_s['rms_mm'], 4)} mm by least squares "
            f"({_f(line_s['rms_mm'] / ls_s['rms_mm'], 0)}x less than the line model's), "
            f"against the paper's 0.788 mm on its 40 m model; the paper's printed coefficients, "
            f"fitted to that model, do not carry over ({_f(comp['paper']['rms_mm'], 1)} mm). "
            "Both fits trade orientation for position (they fit position only, as eq. 29 does). "
            "The exact catenary IK has no modeling error at all and costs microseconds per pose.\n"
        )
    else:
        add(
            f"\nThe line model leaves the platform {_f(line_s['rms_mm'], 1)} mm RMS from where it "
            f"should be; the paper's printed coefficients, evaluated as printed, repair only "
            f"{_f(100 * (1 - comp['paper']['rms_mm'] / line_s['rms_mm']), 0)} % of that. Refitted, "
            f"the same seven-coefficient polynomial does up to {_f(PAPER_RMS_MM / ls_s['rms_mm'], 0)}x "
            f"better than the paper's fit: {_f(ga_s['rms_mm'], 4)} mm RMS by the paper's own method "
            f"(GA) and {_f(ls_s['rms_mm'], 4)} mm by least squares, which needs "
            f"{_f(ga_fit.nfev / max(ls_fit.nfev, 1), 0)}x fewer FK evaluations "
            f"({_f(ls_fit.seconds, 2)} s against {_f(ga_fit.seconds, 1)} s)"
            + (
                ". Both reach the same optimum: the paper's 0.788 mm was the limit of its search, "
                "not of its polynomial."
                if abs(ga_s["rms_mm"] - ls_s["rms_mm"]) < 0.05 * ls_s["rms_mm"]
                else "."
            )
            + " Both trade orientation for position (they fit position only, as eq. 29 does). "
            "The exact catenary IK has no modeling error at all and costs microseconds per pose.\n"
        )
    trows = []
    for name, tr in result.trajectories.items():
        cells = [name, f"{PAPER_MEASURED_RMS_MM[name]}"]
        for s in STRATEGIES:
            cells.append(_f(tr.errors[s].summary()["rms_mm"]))
        trows.append(cells)
    add(
        _table(
            [
                "trajectory RMS (mm)",
                "paper, measured on the real model",
                *(STRATEGY_LABELS[s] for s in STRATEGIES),
            ],
            trows,
        )
    )
    add(
        "\nThe paper's trajectory figures are total-station measurements on the real model, "
        "with every real-world error in them; ours are the modeling error alone, the pose the "
        "exact catenary statics reach under the commanded lengths. They are beside each other, "
        "not the same quantity.\n"
    )
    add(f"![Trajectory error along the circle]({figs['trajectory_circle'].name})\n")

    return md


def _what_was_run(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    cfg = ctx.cfg
    name = ctx.name
    add("## What was run\n")
    model_name = result.robot.config.get("model", {}).get("name", "fast-40m")
    add(
        f"* Model: {result.robot!r}"
        + ("; towers B_i and platform points a_j of eqs. 18-19" if name is None else "")
        + ", poses `[x, y, z, alpha, beta, gamma]` with `R = Rz(gamma) Ry(beta) Rx(alpha)`.\n"
        f"* Workspace: {result.workspace.describe()}.\n"
        f"* Samples (uniform in area and height, seeded): fit set {cfg.n_fit} poses, "
        f"held-out validation set {cfg.n_validation} poses (independent draws), and a polar "
        f"grid of {len(result.map_poses)} poses on the crown surface and on the top for the maps.\n"
        "* Error of a strategy: command its unstrained lengths, find where the platform hangs "
        "by the exact elastic-catenary FK (started at the target), and subtract the target: "
        "position error |ε| in mm, orientation error the angle of the rotation between the "
        "reached and target orientations, in mrad.\n"
        f"* Trajectories sampled at {cfg.rate_hz:g} Hz, FK run along each path (each pose "
        "starts from the previous one).\n"
        f"* The cables' weight against the platform's, at the home pose: "
        f"{_cable_weight_ratio(result.robot):.3g} (the FAST 40 m model: "
        f"{_cable_weight_ratio(fast_model()):.3g}). The line model leaves out this weight and "
        "the sag it causes, so its error grows with this ratio and with the cables' length.\n"
        + (
            "* Tension limits: the model's are left out of this study of the kinematics (each "
            "cable only pulls); where the limits let the platform go is the wrench-feasible "
            f"workspace (`fastcable workspace --model {model_name}`).\n"
            if result.limits_lifted
            else ""
        )
        + (
            f"* FK of the exact lengths from the model's default start failed at "
            f"{result.fk_default_failures} of {cfg.n_validation} held-out poses (the start is "
            "the home pose, too far from them); the exact IK's error there is from FK started "
            "at the target.\n"
            if result.fk_default_failures
            else ""
        )
    )

    return md


def _line_model(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    res = ctx.res
    figs = ctx.figs
    line_s = ctx.line_s
    diag = ctx.diag
    add("## 1. The line model's error over the workspace\n")
    me = res["line_model_error"]["mean_error_mm"]
    add(
        f"With the line model's lengths the platform hangs {_f(me[2], 1)} mm too high on average "
        f"(mean error [{_f(me[0])}, {_f(me[1])}, {_f(me[2])}] mm): the sagging cables need "
        f"{_f(diag['needed_mean_mm'], 1)} ± {_f(diag['needed_std_mm'], 1)} mm more unstrained "
        "length than the straight ones. The error grows towards the crown surface and the rim.\n"
    )
    add(
        _table(
            ["", "RMS (mm)", "max (mm)", "RMS (mrad)", "max (mrad)", "n"],
            [
                [
                    "line model, held-out",
                    _f(line_s["rms_mm"]),
                    _f(line_s["max_mm"]),
                    _f(line_s["rms_mrad"]),
                    _f(line_s["max_mrad"]),
                    str(len(result.validation_poses)),
                ]
            ],
        )
    )
    add(f"\n![Line-model error]({figs['line_model_error'].name})\n")

    return md


def _compensation(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    figs = ctx.figs
    comp = ctx.comp
    ga_fit = ctx.ga_fit
    ls_fit = ctx.ls_fit
    line_s = ctx.line_s
    add("## 2. The compensation polynomial (eq. 34)\n")
    hdr = ["held-out", "RMS (mm)", "max (mm)", "RMS (mrad)", "max (mrad)", "paper (mm)"]
    crow = []
    for name in ("paper", "ga", "least_squares"):
        c = comp[name]
        crow.append(
            [
                STRATEGY_LABELS[name],
                _f(c["rms_mm"], 4),
                _f(c["max_mm"], 4),
                _f(c["rms_mrad"]),
                _f(c["max_mrad"]),
                f"{PAPER_RMS_MM}" if name != "least_squares" else "—",
            ]
        )
    add(_table(hdr, crow))
    add("")
    add(
        _table(
            [
                "fit",
                "fit-set RMS (mm)",
                "fit-set max (mm)",
                "eq. 30 met",
                "iterations",
                "FK poses evaluated",
                "seconds",
            ],
            [
                [
                    STRATEGY_LABELS[f.method],
                    _f(f.rms_mm, 4),
                    _f(f.max_mm, 4),
                    "yes" if f.feasible else "**no**",
                    str(f.iterations),
                    f"{f.nfev:,}",
                    _f(f.seconds, 2),
                ]
                for f in (ga_fit, ls_fit)
            ],
        )
    )
    add("\nCoefficients (the paper's scaling of eq. 34: dl0 in metres, L and h in m, H in N):\n")
    add(
        _table(
            ["", *COEFFICIENT_NAMES],
            [
                [STRATEGY_LABELS[n], *(f"{v:.6g}" for v in result.polynomials[n].as_array())]
                for n in ("paper", "ga", "least_squares")
            ],
        )
    )
    gs = ga_fit.settings
    add(
        "\n**The GA fit.** `scipy.optimize.differential_evolution` on eq. 29 (RMS position "
        "error through the exact catenary FK) with eq. 30 as a penalty: objective = RMS + "
        f"{gs.get('penalty')} * max(0, max error - ε0), "
        f"ε0 = {gs.get('eps0_mm')} mm (mm). Scaling: it searches the fit set's eq. 34 terms "
        "whitened (SVD of the 7 per-coefficient length columns over all fit-set cables), so "
        "each search coordinate moves the cable lengths by 1 mm RMS along an orthogonal "
        "direction; this uses only the line model's L, h and H, no FK and no error. Bounds: "
        f"±{gs.get('bounds_mm', [0, 0])[1]:g} mm in every coordinate (more than the line "
        "model's own error). Population "
        f"{gs.get('population')} ({gs.get('popsize')} per coordinate), seeded Latin hypercube, "
        f"strategy best1bin, mutation {gs.get('mutation')}, recombination "
        f"{gs.get('recombination')}, at most {gs.get('maxiter')} generations, tol "
        f"{gs.get('tol')}, no polishing, not seeded with the least-squares answer; each "
        f"generation's whole population is one batched FK call of "
        f"{gs.get('population', 0) * gs.get('n_samples', 0):,} poses. "
        f"Stopped after {ga_fit.iterations} generations: {gs.get('message')}\n"
    )
    add(
        "**The least-squares fit.** Gauss-Newton on the 3n position residuals of the same fit "
        "set, from all coefficients zero (the line model), with a central-difference Jacobian "
        "through the catenary FK in the same whitened coordinates (the base point and the 14 "
        "perturbed coefficient sets in one FK call). The correction is linear in the "
        "coefficients and the pose error nearly linear in the correction, so it converges in "
        f"{ls_fit.iterations} steps.\n"
    )
    ga_v, ls_v = comp["ga"], comp["least_squares"]
    add(
        "Both fits minimise the position error only, as eq. 29 does; they leave the "
        f"orientation error at {_f(ga_v['rms_mrad'], 2)} / {_f(ls_v['rms_mrad'], 2)} mrad RMS "
        f"against the line model's {_f(line_s['rms_mrad'], 2)} mrad: the seven-coefficient "
        "polynomial trades orientation for position. The exact catenary IK has neither error.\n"
    )
    add(f"![Compensation]({figs['compensation'].name})\n")
    add(f"![Convergence of the fits]({figs['convergence'].name})\n")

    return md


def _printed_coefficients(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    comp = ctx.comp
    line_s = ctx.line_s
    diag = ctx.diag
    add("### The paper's printed coefficients under our conventions\n")
    add(
        f"Evaluated exactly as printed (eq. 35), the polynomial adds "
        f"{_f(diag['dl0_mean_mm'], 2)} ± {_f(diag['dl0_std_mm'], 2)} mm per cable where "
        f"{_f(diag['needed_mean_mm'], 2)} ± {_f(diag['needed_std_mm'], 2)} mm is needed: it "
        f"follows the needed correction's shape (correlation "
        f"{_f(diag['correlation_with_needed'], 3)}) but is about "
        f"{_f(diag['scale_that_best_fits_needed'], 1)} times too small, so it removes only part "
        f"of the line model's error (held-out RMS {_f(comp['paper']['rms_mm'], 2)} mm against "
        f"{_f(line_s['rms_mm'], 2)} mm). The paper does not say enough to tell why (its model "
        "may differ from Table 1 and docs/spec.md in something unstated); none of the simple "
        "readings below repairs it, so the headline is the printed one.\n"
    )
    add(
        _table(
            ["reading of eq. 35", "held-out RMS (mm)", "max (mm)"],
            [[k, _f(v["rms_mm"], 2), _f(v["max_mm"], 2)] for k, v in diag["readings"].items()],
        )
    )
    add("")

    return md


def _trajectories(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    figs = ctx.figs
    add("## 3. Trajectories (the paper's Figs. 12-14)\n")
    for name, tr in result.trajectories.items():
        t = tr.trajectory
        add(
            f"### {name}: {len(t)} poses, {t.duration:.1f} s at {t.speed * 1e3:g} mm/s, "
            f"{t.path_length:.3f} m; the paper measured RMS {PAPER_MEASURED_RMS_MM[name]} mm\n"
        )
        add(
            _table(
                ["strategy", "RMS (mm)", "max (mm)", "RMS (mrad)", "max (mrad)"],
                [
                    [
                        STRATEGY_LABELS[s],
                        _f(tr.errors[s].summary()["rms_mm"], 4),
                        _f(tr.errors[s].summary()["max_mm"], 4),
                        _f(tr.errors[s].summary()["rms_mrad"]),
                        _f(tr.errors[s].summary()["max_mrad"]),
                    ]
                    for s in STRATEGIES
                ],
            )
        )
        add(f"\n![{name} trajectory]({figs[f'trajectory_{name}'].name})\n")

    return md


def _full_pose(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    fp = result.full_pose
    if fp is not None:
        add("## 4. Compensating the full pose\n")
        add(
            "Eq. 29 fits the correction to the position error alone, which leaves the "
            "orientation to whatever that fit gives it. Beside it: the same seven "
            "coefficients fitted to the full pose (the position error and the orientation "
            f"error's rotation vector times {fp.orientation_weight_m:g} m/rad, the "
            "platform's largest attachment radius), and the full quadratic in (L, h, H) (ten "
            "coefficients: the paper's terms and the three products), fitted either way. "
            "Held out, and along the trajectories (FK run along the path):\n"
        )
        rows = []
        for name in fp.fits:
            v = fp.validation[name].summary()
            row = [FULL_POSE_LABELS[name], _f(v["rms_mm"], 4), _f(v["rms_mrad"], 4)]
            for tname in fp.trajectories:
                e = fp.trajectories[tname][name].summary()
                row.append(f"{_f(e['rms_mm'], 3)} / {_f(e['rms_mrad'], 3)}")
            rows.append(row)
        add(
            _table(
                [
                    "correction, objective",
                    "held out RMS (mm)",
                    "held out RMS (mrad)",
                    *(f"{tname}: mm / mrad" for tname in fp.trajectories),
                ],
                rows,
            )
        )
        add("")

    return md


def _cables(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    figs = ctx.figs
    add("## 5. The cables\n")
    add(
        "Each cable hangs a few hundred millimetres below its chord; that sag, not the "
        "stretch, is what the line model misses.\n"
    )
    add(f"![Cable profiles]({figs['cable_profiles'].name})\n")

    return md


def _real_time(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    sp = result.speed
    add("## 6. The exact model in real time\n")
    add(
        f"Measured here on the circle's {int(sp['n_batch']):,} poses: exact catenary IK "
        f"{_f(sp['ik_catenary_batch_us'], 2)} µs per pose in a batch, "
        f"{_f(sp['ik_catenary_single_us'], 1)} µs for a single-pose call from Python "
        f"(line model: {_f(sp['ik_line_batch_us'], 2)} and {_f(sp['ik_line_single_us'], 1)} µs); "
        f"catenary FK {_f(sp['fk_catenary_batch_us'], 2)} µs per pose. A 10 Hz controller has "
        "100 000 µs per step: the exact model costs well under 0.1 % of it, and makes the "
        "compensation polynomial unnecessary.\n"
    )

    return md


def _against_paper(ctx: _Context) -> list[str]:
    md: list[str] = []
    add = md.append
    result = ctx.result
    res = ctx.res
    add("## Against the paper\n")
    add(
        "The paper's trajectory numbers are total-station measurements on the real model; "
        "ours are the modeling error alone (see above). A dash: the paper reports none.\n"
    )
    add(
        _table(
            ["quantity", "paper", "this run"],
            [
                [r["quantity"], "—" if r["paper"] is None else _f(r["paper"], 3), _f(r["ours"], 4)]
                for r in res["against_paper"]
            ],
        )
    )
    add("\n## Run time\n")
    add(
        _table(
            ["step", "seconds"],
            [[k, _f(v, 2)] for k, v in result.timings.items()]
            + [["total (with figures and files)", _f(result.seconds, 1)]],
        )
    )
    add("")
    return md


def _markdown(result: StudyResult, res: dict[str, Any], figs: dict[str, Path], command: str) -> str:
    val = result.validation
    c = _Context(
        result=result,
        res=res,
        figs=figs,
        command=command,
        cfg=result.config,
        val=val,
        comp=res["compensation"],
        ga_fit=result.fits["ga"],
        ls_fit=result.fits["least_squares"],
        line_s=val["line"].summary(),
        diag=result.paper_diagnostics,
        name=result.robot.config.get("model", {}).get("name"),
    )
    sections = (
        _title,
        _headline,
        _what_was_run,
        _line_model,
        _compensation,
        _printed_coefficients,
        _trajectories,
        _full_pose,
        _cables,
        _real_time,
        _against_paper,
    )
    return "\n".join(line for section in sections for line in section(c))


def write_report(
    result: StudyResult,
    out: str | Path,
    *,
    command: str = "",
    started: float | None = None,
    on_figure: Callable[[str], None] | None = None,
) -> ReportFiles:
    """Write the PNGs, ``results.json`` and ``report.md`` of ``result`` into ``out``.

    Parameters
    ----------
    result : StudyResult
    out : path
        Directory (created if missing).
    command : str
        The command line, for the record.
    started : float, optional
        ``time.perf_counter()`` at the start of the run: the recorded
        ``seconds`` then include the figures and files. Default: the study's
        own time plus that of this function.
    on_figure : callable, optional
        Called with each figure's key once it is written (for progress).

    Returns
    -------
    ReportFiles
    """
    t0 = time.perf_counter()
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    require("the report's figures", "matplotlib")
    from fastcable.paper.plots import save_all  # matplotlib is imported only when drawing

    figs = save_all(result, out_dir, on_figure=on_figure)
    result.timings["figures"] = time.perf_counter() - t0
    result.seconds = (
        time.perf_counter() - started
        if started is not None
        else result.seconds + (time.perf_counter() - t0)
    )
    res = results_dict(result, command=command)
    results_path = out_dir / "results.json"
    results_path.write_text(json.dumps(res, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    report_path = out_dir / "report.md"
    report_path.write_text(_markdown(result, res, figs, command), encoding="utf-8")
    return ReportFiles(report=report_path, results=results_path, figures=figs)

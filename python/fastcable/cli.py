"""The ``fastcable`` command: reproduce the paper's study, or solve IK/FK from the shell.

    fastcable reproduce [--model NAME | --config FILE] [-o DIR] [--quick] [--seed N] [--quiet]
    fastcable ik X Y Z ALPHA BETA GAMMA [--model NAME | --config FILE] [--cable catenary|line]
                 [--deg] [--format json|csv] [-o FILE]
    fastcable ik -i POSES.csv ...
    fastcable fk L1 ... Lm [--guess X Y Z A B G] ...
    fastcable fk -i LENGTHS.csv ...
    fastcable calibrate --lengths LENGTHS.csv --poses POSES.csv [--params ...] [-o MODEL.toml]
    fastcable workspace [--model NAME | --config FILE] [--cable both|catenary|line] [-o DIR]
                        [--wrench FX FY FZ MX MY MZ ...]
    fastcable sensitivity [--model NAME | --config FILE] [-o DIR] [--poses N] [--samples N]
                          [--seed N]

``-i/--input`` names what is read, ``--format`` and ``-o/--output`` what is
written. Usage errors (unknown options, a wrong count of numbers) exit with
status 2; errors of the solve or the data (invalid input, slack cables, no
convergence, unreadable files) print one line on stderr and exit with 1.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import math
import shlex
import sys
import textwrap
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from fastcable._arrays import CableName
from fastcable._core import __version__
from fastcable._errors import ConvergenceError
from fastcable._extras import require
from fastcable.manipulator import Manipulator, fast_model, load_model
from fastcable.workspace import CROWN_RADIUS, workspace_from_config

__all__ = ["build_parser", "main"]

Float = npt.NDArray[np.float64]

_POSE_NAMES = ("x", "y", "z", "alpha", "beta", "gamma")
_DESCRIPTION = """\
Kinematics and statics of the FAST telescope's six-cable feed support with
heavy, elastic cables (the FAST 40 m similarity model by default).

The main job is `fastcable reproduce`: it redoes the paper's whole study
(section 3: the line model's modeling error, the compensation polynomial,
the three trajectories) and writes a report with figures. `ik` and `fk`
solve one pose or length set, or a CSV file of many.
"""
_EPILOG = """\
examples:
  fastcable reproduce                         full study into ./fastcable-report
  fastcable reproduce --quick -o /tmp/r       a small version in seconds
  fastcable ik 0 0 8.4 0 0 0                  unstrained lengths at a pose (m, rad)
  fastcable ik 2 0 8.7 0 -6 0 --deg           angles in degrees
  fastcable ik -i poses.csv --format csv      many poses, CSV out
  fastcable ik 0.5 -0.3 2.2 0 0 0 --model cogiro   another robot
  fastcable fk 21.8 21.8 21.8 21.8 21.8 21.8  where the platform hangs
  fastcable workspace --model cogiro          where the robot can hold its platform
  fastcable sensitivity --model fast-500m     what parameter errors cost in pose error

units: SI (m, N, rad; degrees with --deg). Poses are x y z alpha beta gamma
with R = Rz(gamma) Ry(beta) Rx(alpha); cables are numbered 1..m in the
model's order. Exit status: 0 done, 1 the solve or the data failed, 2 usage.
"""


class _Formatter(argparse.RawDescriptionHelpFormatter):
    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30, width=90)


class _UsageError(ValueError):
    """The command line itself is wrong (exit status 2, as argparse's own)."""


def _model_options(parser: argparse.ArgumentParser) -> None:
    which = parser.add_mutually_exclusive_group()
    which.add_argument(
        "--model",
        metavar="NAME",
        default="fast-40m",
        help="a shipped model (fastcable.models(); default: %(default)s)",
    )
    which.add_argument("--config", metavar="FILE", help="a model file (TOML)")


def _robot(args: argparse.Namespace) -> Manipulator:
    if args.config:
        return Manipulator.from_toml(args.config)
    return fast_model() if args.model == "fast-40m" else load_model(args.model)


def _add_modes_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    what = "the platform's natural frequencies on its heavy cables, with a figure of the lowest"
    mod = sub.add_parser(
        "modes",
        help=what,
        description=textwrap.fill(
            "The lowest undamped modes at a pose on lumped-mass cables (converged in the "
            "segment count unless --segments is given), with the platform's share of each "
            "mode's energy, the cable that holds the rest, and the quasi-static catenary's "
            "and line model's frequencies beside them. Writes modes.png (the lowest modes' "
            "cable shapes) and modes.json into DIR.",
            width=80,
        ),
        formatter_class=_Formatter,
    )
    mod.add_argument(
        "--pose",
        nargs=6,
        type=float,
        metavar="Q",
        help="X Y Z ALPHA BETA GAMMA (m, rad; default: the model's home pose)",
    )
    mod.add_argument("--deg", action="store_true", help="pose angles in degrees")
    mod.add_argument("-n", type=int, default=12, help="how many modes (default: %(default)s)")
    mod.add_argument("--segments", type=int, help="segments per cable (default: converged)")
    mod.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        default="fastcable-modes",
        help="output directory (default: %(default)s)",
    )
    _model_options(mod)


def _add_simulate_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    what = "the platform's motion along a trajectory under three winch commands"
    sim = sub.add_parser(
        "simulate",
        help=what,
        description=textwrap.fill(
            "Runs a trajectory (the paper's line, arc or circle over the model's workspace) "
            "from rest with the winches on the line model's IK, the exact static IK and the "
            "static IK with a feed-forward of the platform's inertia, on lumped or quasi-static "
            "cables. Writes report.md, results.json, tracking.png (the platform's error over "
            "time) and tensions.png (the tensions at both ends beside their limits) into DIR.",
            width=80,
        ),
        formatter_class=_Formatter,
    )
    sim.add_argument("--trajectory", choices=("circle", "line", "arc"), default="circle")
    sim.add_argument(
        "--speed-factor",
        type=float,
        default=1.0,
        metavar="K",
        help="run K times faster than the trajectory's speed (default: %(default)s)",
    )
    sim.add_argument(
        "--gust",
        nargs=3,
        type=float,
        metavar=("FX", "FY", "FZ"),
        help="a (1 - cos) gust of this peak force (N) over the middle fifth of the run",
    )
    sim.add_argument(
        "--cable",
        choices=("lumped", "catenary", "line"),
        default="lumped",
        help="the cables' model (default: %(default)s)",
    )
    sim.add_argument(
        "--segments", type=int, default=10, help="lumped segments per cable (default: 10)"
    )
    sim.add_argument("--duration", type=float, metavar="S", help="run only the first S seconds")
    sim.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        default="fastcable-simulation",
        help="output directory (default: %(default)s)",
    )
    sim.add_argument("--quiet", action="store_true", help="no progress or summary")
    _model_options(sim)


def _add_reproduce_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``reproduce`` command: the paper's study."""
    r = sub.add_parser(
        "reproduce",
        help="redo the paper's study and write report.md, results.json and figures",
        description=textwrap.fill(
            "Redo the paper's section 3 on the FAST similarity model: the line model's "
            "modeling error over the workspace, the compensation polynomial (the paper's "
            "printed coefficients, a GA fit and a least-squares fit, on a held-out set), and "
            "the line, arc and circle trajectories for five strategies (line model, paper's "
            "coefficients, GA, least squares, exact catenary IK). Writes report.md, "
            "results.json and PNG figures into DIR. The full run takes about a minute on "
            "two cores; --quick takes seconds.",
            width=80,
        ),
        formatter_class=_Formatter,
    )
    r.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        default="fastcable-report",
        help="output directory (default: %(default)s)",
    )
    r.add_argument(
        "--quick", action="store_true", help="a small version that runs in seconds (for tests)"
    )
    r.add_argument(
        "--seed", type=int, default=0, metavar="N", help="seed of samples and GA (default: 0)"
    )
    r.add_argument("--quiet", action="store_true", help="no progress bars or summary")
    _model_options(r)
    w = r.add_argument_group(
        "workspace (default: the model file's [workspace], else docs/spec.md's sphere "
        "crown; the paper's three trajectories are laid on it)"
    )
    w.add_argument(
        "--radius",
        type=float,
        default=None,
        metavar="M",
        help="largest radius (m; FAST: 2.0)",
    )
    w.add_argument(
        "--bottom",
        type=float,
        default=None,
        metavar="Z",
        help="crown's lowest point z (m; FAST: 8.4)",
    )
    w.add_argument(
        "--crown-radius",
        type=float,
        default=None,
        metavar="M",
        help=f"crown's radius of curvature (m; FAST: {CROWN_RADIUS:.4f})",
    )
    w.add_argument(
        "--thickness",
        type=float,
        default=None,
        metavar="M",
        help="height above the crown (m; FAST: 1.0)",
    )
    w.add_argument(
        "--tilt",
        type=float,
        default=None,
        metavar="DEG",
        help="lean at the largest radius (deg; FAST: 6.0)",
    )


def _add_workspace_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``workspace`` command: the wrench-feasible workspace's maps."""
    wsp = sub.add_parser(
        "workspace",
        help="map where the robot can hold its platform, line model against catenary",
        description=textwrap.fill(
            "Map the wrench-feasible workspace (every cable within its tension limits) on a "
            "grid over the robot's frame at the home orientation, for the line model and the "
            "catenary: their volumes, the volume only one calls feasible, and a horizontal and "
            "a vertical cross section of the margin with both boundaries. Writes report.md, "
            "results.json and figures into DIR.",
            width=80,
        ),
        formatter_class=_Formatter,
    )
    wsp.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        default="fastcable-workspace",
        help="output directory (default: %(default)s)",
    )
    wsp.add_argument(
        "--cable",
        choices=("both", "catenary", "line"),
        default="both",
        help="cable models to map (default: %(default)s)",
    )
    wsp.add_argument(
        "--grid", type=int, default=41, metavar="N", help="grid points per axis (default: 41)"
    )
    wsp.add_argument(
        "--wrench",
        type=float,
        nargs=6,
        action="append",
        metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
        help="an external wrench the platform must hold besides its weight: force (N) at "
        "its centre and moment (N m) about it, inertial frame; repeat for a set, each held "
        "on its own",
    )
    wsp.add_argument("--quiet", action="store_true", help="no progress or summary")
    _model_options(wsp)


def _add_sensitivity_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``sensitivity`` command: what parameter errors cost."""
    sen = sub.add_parser(
        "sensitivity",
        help="how the model's parameter errors move the platform: first order and Monte Carlo",
        description=textwrap.fill(
            "Over the model's workspace: the position and orientation error one standard "
            "uncertainty of each parameter (mass, w, EA, anchors, attachments, length offsets) "
            "causes to first order, and the error distribution when all are off at once, for "
            "the exact model's commands and the compensated line model's. Writes report.md, "
            "results.json and sensitivity.png into DIR.",
            width=80,
        ),
        formatter_class=_Formatter,
    )
    sen.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        default="fastcable-sensitivity",
        help="output directory (default: %(default)s)",
    )
    sen.add_argument(
        "--poses", type=int, default=300, metavar="N", help="workspace poses (default: 300)"
    )
    sen.add_argument(
        "--samples", type=int, default=200, metavar="N", help="Monte Carlo samples (default: 200)"
    )
    sen.add_argument("--seed", type=int, default=0, help="seed of poses and draws (default: 0)")
    sen.add_argument("--quiet", action="store_true", help="no progress or summary")
    _model_options(sen)


def _add_calibrate_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``calibrate`` command: the model's parameters from measurements."""
    cal = sub.add_parser(
        "calibrate",
        help="identify the model's parameters from commanded lengths and measured poses",
        description=textwrap.fill(
            "Fit the model to measurements: the exact catenary FK of each row of commanded "
            "unstrained lengths (LENGTHS.csv, one column per cable, m) should put the platform "
            "where it was measured (POSES.csv: x y z, or x y z alpha beta gamma; m, rad). "
            "Levenberg-Marquardt on the parameters named by --params; prints each estimate "
            "with its standard deviation and the combinations the data cannot separate, and "
            "writes the identified model as a model file (TOML), its length offsets in its "
            "[calibration] table.",
            width=80,
        ),
        formatter_class=_Formatter,
    )
    cal.add_argument(
        "--lengths", required=True, metavar="LENGTHS.csv", help="commanded lengths (m)"
    )
    cal.add_argument("--poses", required=True, metavar="POSES.csv", help="measured poses (m, rad)")
    cal.add_argument(
        "--params",
        nargs="+",
        default=["w", "ea", "length_offsets"],
        choices=(
            "mass",
            "w",
            "ea",
            "w_per_cable",
            "ea_per_cable",
            "anchors",
            "attachments",
            "length_offsets",
        ),
        help="parameters to fit (default: w ea length_offsets)",
    )
    cal.add_argument(
        "--prior",
        action="store_true",
        help="weigh the fit against the default uncertainties of fastcable.uncertainty "
        "(mass 1%%, w 2%%, EA 5%%, anchors 5 mm, attachments 2 mm, offsets 2 mm): the "
        "posterior's estimate and covariance, honest where the data see little",
    )
    cal.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="calibrated.toml",
        help="model file to write (default: %(default)s)",
    )
    cal.add_argument("--quiet", action="store_true", help="no summary")
    _model_options(cal)


def _add_kinematics_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``ik and fk`` commands: one pose or a table of them."""
    for name, what, count_name in (
        ("ik", "pose", "X Y Z ALPHA BETA GAMMA"),
        ("fk", "lengths", "L1 ... Lm"),
    ):
        help_text = (
            "inverse kinematics: the unstrained cable lengths that hold a pose"
            if name == "ik"
            else "forward kinematics: where the platform hangs on given unstrained lengths"
        )
        s = sub.add_parser(
            name, help=help_text, description=help_text + ".", formatter_class=_Formatter
        )
        s.add_argument(
            "values",
            nargs="*",
            type=float,
            metavar=count_name.split()[0],
            help=f"one {what}: {count_name} ({'m, rad' if name == 'ik' else 'm'})",
        )
        numbers = "6 numbers" if name == "ik" else "m numbers, one per cable"
        s.add_argument(
            "-i",
            "--input",
            metavar="FILE",
            help=f"read many: rows of {numbers} ({count_name}), optional header; '-' = stdin",
        )
        s.add_argument("--csv", dest="input", help=argparse.SUPPRESS)  # the former name of -i
        _model_options(s)
        s.add_argument(
            "--cable",
            choices=("catenary", "line"),
            default="catenary",
            help="cable model (default: %(default)s)",
        )
        s.add_argument(
            "--format",
            choices=("json", "csv"),
            default="json",
            help="output format (default: %(default)s)",
        )
        s.add_argument(
            "--deg", action="store_true", help="pose angles in degrees (input and output)"
        )
        s.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
        if name == "fk":
            s.add_argument(
                "--guess",
                nargs=6,
                type=float,
                metavar="Q",
                help="starting pose X Y Z ALPHA BETA GAMMA (default: the model's home)",
            )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``fastcable`` command."""
    p = argparse.ArgumentParser(
        prog="fastcable",
        description=_DESCRIPTION,
        epilog=_EPILOG,
        formatter_class=_Formatter,
    )
    p.add_argument("--version", action="version", version=f"fastcable {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    sub.required = False

    _add_reproduce_parser(sub)
    _add_workspace_parser(sub)
    _add_sensitivity_parser(sub)
    _add_modes_parser(sub)
    _add_simulate_parser(sub)
    _add_calibrate_parser(sub)
    _add_kinematics_parsers(sub)
    return p


# ---------------------------------------------------------------------------
# ik / fk
# ---------------------------------------------------------------------------
def _read_rows(args: argparse.Namespace, what: str, width: int) -> Float:
    if args.input is not None and args.values:
        raise _UsageError(f"give either {width} numbers or --input, not both ({what})")
    if args.input is None:
        if len(args.values) != width:
            raise _UsageError(f"{what} needs exactly {width} numbers, got {len(args.values)}")
        return np.array([args.values], dtype=np.float64)
    return _read_table(args.input, (width,))


def _read_table(path: str, widths: tuple[int, ...]) -> Float:
    """Rows of numbers from a CSV file (``-``: stdin), all of one of ``widths``;
    a header line and ``#`` comments are skipped."""
    text = sys.stdin.read() if path == "-" else Path(path).read_text(encoding="utf-8")
    rows: list[list[float]] = []
    for k, rec in enumerate(csv.reader(io.StringIO(text))):
        cells = [c.strip() for c in rec if c.strip() != ""]
        if not cells or cells[0].startswith("#"):
            continue
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            if not rows and k == 0:
                continue  # a header line
            raise ValueError(f"{path}: line {k + 1}: not numbers: {','.join(cells)}") from None
        wanted = (len(rows[0]),) if rows else widths
        if len(vals) not in wanted:
            expected = " or ".join(str(w) for w in wanted)
            raise ValueError(f"{path}: line {k + 1}: expected {expected} numbers, got {len(vals)}")
        rows.append(vals)
    if not rows:
        raise ValueError(f"{path}: no rows")
    return np.array(rows, dtype=np.float64)


def _cmd_calibrate(args: argparse.Namespace) -> int:
    import tomli_w

    from fastcable.calibration import PARAMETERS, calibrate
    from fastcable.parameters import general_config
    from fastcable.uncertainty import UNCERTAINTY

    robot = _robot(args)
    lengths = _read_table(args.lengths, (robot.n_cables,))
    poses = _read_table(args.poses, (3, 6))
    if len(poses) != len(lengths):
        raise ValueError(f"{args.poses}: {len(poses)} rows for {len(lengths)} rows of lengths")
    cal = calibrate(robot, lengths, poses, args.params, prior=UNCERTAINTY if args.prior else None)
    cfg = general_config(cal.robot)
    cfg["calibration"] = {
        "parameters": list(args.params),
        "prior": bool(args.prior),
        "length_offsets_m": [float(v) for v in np.ravel(cal.estimates.get("length_offsets", []))],
        "residual_mm": cal.residual_mm,
        "measurements": len(poses),
    }
    Path(args.output).write_text(tomli_w.dumps(cfg), encoding="utf-8")
    if not args.quiet:
        for name in args.params:
            est, sd = np.asarray(cal.estimates[name]), np.asarray(cal.std[name])
            unit = PARAMETERS[name]
            if est.ndim == 0:
                print(f"  {name}: {float(est):.6g} +- {float(sd):.2g} {unit}")
            else:
                print(
                    f"  {name}: [{' '.join(f'{v:.6g}' for v in est.ravel())}] "
                    f"+- [{' '.join(f'{v:.2g}' for v in sd.ravel())}] {unit}"
                )
        print(f"  residual: {cal.residual_mm:.4g} mm RMS over {len(poses)} measurements")
        for combo in cal.unidentifiable:
            terms = " ".join(f"{v:+.2f} {k}" for k, v in combo.items())
            print(f"  not separable by these data: {terms}")
        print(f"  model: {args.output}")
    return 0


def _angles_in(q: Float, deg: bool) -> Float:
    q = q.copy()
    if deg:
        q[:, 3:] = np.radians(q[:, 3:])
    return q


def _angles_out(q: Float, deg: bool) -> Float:
    q = np.array(q, dtype=np.float64, copy=True)
    if deg:
        q[:, 3:] = np.degrees(q[:, 3:])
    return q


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _emit(records: list[dict[str, Any]], fmt: str, stream: TextIO) -> None:
    if fmt == "json":
        # One key per line, each list on one line: readable and still strict JSON.
        blocks = []
        for r in records:
            items = [
                f"    {json.dumps(k)}: {json.dumps(_jsonable(v), allow_nan=False)}"
                for k, v in r.items()
            ]
            blocks.append("  {\n" + ",\n".join(items) + "\n  }")
        stream.write("[\n" + ",\n".join(blocks) + "\n]\n")
        return
    header: list[str] = []
    for k, v in records[0].items():
        header += [f"{k}{i + 1}" for i in range(len(v))] if isinstance(v, list) else [k]
    w = csv.writer(stream, lineterminator="\n")
    w.writerow(header)
    for r in records:
        row: list[Any] = []
        for v in r.values():
            row += [repr(float(x)) for x in v] if isinstance(v, list) else [v]
        w.writerow(row)


def _jsonable(v: Any) -> Any:
    if isinstance(v, list):
        return [_num(x) for x in v]
    if isinstance(v, float):
        return _num(v)
    return v


def _pose_record(q: Float) -> dict[str, Any]:
    return {n: float(v) for n, v in zip(_POSE_NAMES, q, strict=True)}


def _cmd_ik(robot: Manipulator, args: argparse.Namespace, stream: TextIO) -> int:
    poses = _angles_in(_read_rows(args, "a pose", 6), args.deg)
    ik = robot.ik(poses, cable=args.cable)
    shown = _angles_out(poses, args.deg)
    recs = []
    for k in range(len(poses)):
        recs.append(
            {
                **_pose_record(shown[k]),
                "l": ik.lengths[k].tolist(),
                "H": ik.H[k].tolist(),
                "V_A": ik.V_A[k].tolist(),
                "T": ik.tension[k].tolist(),
            }
        )
    _emit(recs, args.format, stream)
    return 0


def _cmd_fk(robot: Manipulator, args: argparse.Namespace, stream: TextIO) -> int:
    lengths = _read_rows(args, "a length set", robot.n_cables)
    guess = None
    if args.guess is not None:
        guess = _angles_in(np.array([args.guess], dtype=np.float64), args.deg)
    fk = robot.fk(lengths, cable=args.cable, guess=guess)
    poses = _angles_out(fk.poses, args.deg)
    recs = []
    for k in range(len(lengths)):
        recs.append(
            {
                "l": lengths[k].tolist(),
                **_pose_record(poses[k]),
                "converged": bool(fk.converged[k]),
                "H": fk.H[k].tolist(),
                "V_A": fk.V_A[k].tolist(),
            }
        )
    _emit(recs, args.format, stream)
    return 0


# ---------------------------------------------------------------------------
# reproduce
# ---------------------------------------------------------------------------
def _cmd_reproduce(args: argparse.Namespace, argv: Sequence[str]) -> int:
    require("fastcable reproduce", "matplotlib", "rich")
    from fastcable.paper.report import write_report
    from fastcable.paper.study import STRATEGIES, run_study

    t0 = time.perf_counter()
    show = not args.quiet
    bars = show and sys.stderr.isatty()
    robot = _robot(args)
    base = workspace_from_config(robot.config.get("workspace"))
    given = {
        "radius": args.radius,
        "bottom": args.bottom,
        "crown_radius": args.crown_radius,
        "thickness": args.thickness,
        "tilt": None if args.tilt is None else math.radians(args.tilt),
    }
    workspace = dataclasses.replace(base, **{k: v for k, v in given.items() if v is not None})
    result = run_study(
        robot=robot, quick=args.quick, seed=args.seed, progress=bars, workspace=workspace
    )
    command = "fastcable " + " ".join(shlex.quote(a) for a in argv)
    if bars:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        n_figures = 4 + len(result.trajectories)
        with Progress(
            TextColumn("{task.description:<34}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[note]}"),
            console=Console(file=sys.stderr),
        ) as bar:
            task = bar.add_task("figures and report", total=n_figures, note="")
            files = write_report(
                result,
                args.output,
                command=command,
                started=t0,
                on_figure=lambda key: bar.update(task, advance=1, note=f"{key}.png"),
            )
    else:
        files = write_report(result, args.output, command=command, started=t0)
    if show:
        v = result.validation
        print(f"fastcable reproduce{' --quick' if args.quick else ''}: {result.seconds:.1f} s")
        print(
            f"  line model error (held-out): RMS {v['line'].summary()['rms_mm']:.3f} mm, "
            f"max {v['line'].summary()['max_mm']:.3f} mm"
        )
        for name in ("paper", "ga", "least_squares"):
            s = v[name].summary()
            print(f"  {name:<14} held-out RMS {s['rms_mm']:.4f} mm, max {s['max_mm']:.4f} mm")
        print("  trajectory RMS (mm): " + "  ".join(f"{s:>13}" for s in STRATEGIES))
        for tname, tr in result.trajectories.items():
            cells = "  ".join(f"{tr.errors[s].summary()['rms_mm']:13.4g}" for s in STRATEGIES)
            print(f"  {tname:<19} {cells}")
        print(f"  report: {files.report}")
    return 0


def _cmd_workspace(args: argparse.Namespace) -> int:
    require("fastcable workspace", "matplotlib", "rich")
    from rich.console import Console
    from rich.progress import Progress, TextColumn, TimeElapsedColumn

    from fastcable.workspace_report import write_workspace_report

    if not 3 <= args.grid <= 401:
        raise _UsageError(f"--grid must be from 3 to 401, got {args.grid}")
    robot = _robot(args)
    name = args.config or args.model
    cables: tuple[CableName, ...] = ("line", "catenary") if args.cable == "both" else (args.cable,)
    console = Console(file=sys.stderr)
    columns = (TextColumn("{task.description}"), TimeElapsedColumn())
    with Progress(*columns, console=console, disable=args.quiet) as bar:
        task = bar.add_task("starting", total=None)
        report = write_workspace_report(
            robot,
            args.output,
            name=name,
            cables=cables,
            n=args.grid,
            wrench=args.wrench,
            progress=lambda step: bar.update(task, description=step),
        )
    if not args.quiet:
        for cable, volume in report.volumes_m3.items():
            print(f"  {cable}: {volume:.4g} m^3 feasible")
        print(f"  report: {report.report}")
    return 0


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    require("fastcable sensitivity", "matplotlib", "rich")
    from rich.console import Console
    from rich.progress import Progress, TextColumn, TimeElapsedColumn

    from fastcable.paper.sensitivity_report import write_sensitivity_report

    if not 1 <= args.poses <= 100_000:
        raise _UsageError(f"--poses must be from 1 to 100000, got {args.poses}")
    if not 1 <= args.samples <= 100_000:
        raise _UsageError(f"--samples must be from 1 to 100000, got {args.samples}")
    robot = _robot(args)
    console = Console(file=sys.stderr)
    columns = (TextColumn("{task.description}"), TimeElapsedColumn())
    with Progress(*columns, console=console, disable=args.quiet) as bar:
        task = bar.add_task("starting", total=None)
        report = write_sensitivity_report(
            robot,
            args.output,
            name=args.config or args.model,
            poses=args.poses,
            samples=args.samples,
            seed=args.seed,
            progress=lambda step: bar.update(task, description=step),
        )
    if not args.quiet:
        for key, row in report.monte_carlo.summary().items():
            print(f"  {key} commands: {row['position_rms_mm']:.3g} mm RMS")
        print(f"  report: {report.report}")
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    require("fastcable modes", "matplotlib")
    from fastcable.modes_report import modes_figure, modes_table

    robot = _robot(args)
    pose = np.array(args.pose if args.pose is not None else robot.home, dtype=float)
    if args.deg:
        pose[3:] = np.radians(pose[3:])
    modes = robot.modes(pose, n=args.n, segments=args.segments)
    print("\n".join(modes_table(robot, pose, modes)))
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    figure = modes_figure(modes, out / "modes.png")
    record = {
        "pose": pose.tolist(),
        "segments": int(modes.segments),
        "frequency_hz": modes.frequency_hz.tolist(),
        "platform_energy": modes.platform_energy.tolist(),
        "platform_shape": modes.platform_shape.tolist(),
        "cable": (modes.cable + 1).tolist(),
        "direction": modes.direction.tolist(),
    }
    (out / "modes.json").write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    print(f"\n  figure: {figure}\n  data: {out / 'modes.json'}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    require("fastcable simulate", "matplotlib")
    from fastcable.paper.tracking_report import write_tracking_report

    if not (math.isfinite(args.speed_factor) and args.speed_factor > 0):
        raise _UsageError(f"--speed-factor must be > 0, got {args.speed_factor}")
    robot = _robot(args)

    def say(step: str) -> None:
        if not args.quiet:
            print(f"  running the {step}", file=sys.stderr)

    report = write_tracking_report(
        robot,
        args.output,
        trajectory=args.trajectory,
        speed_factor=args.speed_factor,
        gust=None if args.gust is None else tuple(args.gust),
        cable=args.cable,
        segments=args.segments,
        duration=args.duration,
        name=args.config or args.model,
        progress=say,
    )
    if not args.quiet:
        for command, run in report.runs.items():
            print(f"  {command}: {run.rms_mm:.3g} mm RMS, {run.max_mm:.3g} mm max")
        for command, why in report.failed.items():
            print(f"  {command}: did not run: {why}")
        print(f"  report: {report.report}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``fastcable`` command with ``argv`` (default ``sys.argv[1:]``); the exit status.

    0 when done; fastcable errors (invalid input, slack cables, no
    convergence) and unreadable files print one line on stderr and return 1;
    a wrong count of numbers returns 2, as argparse's usage errors exit.
    """
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(args_list)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        if args.command == "reproduce":
            return _cmd_reproduce(args, args_list)
        if args.command == "workspace":
            return _cmd_workspace(args)
        if args.command == "calibrate":
            return _cmd_calibrate(args)
        if args.command == "sensitivity":
            return _cmd_sensitivity(args)
        if args.command == "modes":
            return _cmd_modes(args)
        if args.command == "simulate":
            return _cmd_simulate(args)
        robot = _robot(args)
        run = _cmd_ik if args.command == "ik" else _cmd_fk
        if args.output:
            with Path(args.output).open("w", encoding="utf-8", newline="") as out:
                return run(robot, args, out)
        return run(robot, args, sys.stdout)
    except _UsageError as exc:
        print(f"fastcable {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, ConvergenceError, OSError, ImportError) as exc:
        print(f"fastcable {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("fastcable: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())

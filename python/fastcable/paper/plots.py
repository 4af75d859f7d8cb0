"""The study's figures (matplotlib, Agg backend): PNG files a person can read at a glance.

Each function draws one figure from a :class:`~fastcable.paper.study.StudyResult`,
saves it to ``path`` and returns the path. Every axis carries its unit;
log axes clip values below a stated floor and say so in the legend.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, cast

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from fastcable._arrays import Distribution
from fastcable.cable import catenary_profile
from fastcable.manipulator import Manipulator
from fastcable.paper.compensation import PAPER_RMS_MM
from fastcable.paper.study import STRATEGIES, STRATEGY_LABELS, StudyResult
from fastcable.paper.trajectories import PAPER_MEASURED_RMS_MM
from fastcable.workspace import DEFAULT_WORKSPACE

__all__ = [
    "COLORS",
    "FIGURE_KEYS",
    "FLOOR_MM",
    "FLOOR_MRAD",
    "plot_cable_profiles",
    "plot_compensation",
    "plot_convergence",
    "plot_line_model_error",
    "plot_trajectory",
    "save_all",
]

#: The figures :func:`save_all` draws, without the trajectories' (``trajectory_<name>``).
FIGURE_KEYS: tuple[str, ...] = ("line_model_error", "compensation", "convergence", "cable_profiles")

Float = npt.NDArray[np.float64]

#: Values below these are drawn at the floor on log axes (mm, mrad).
FLOOR_MM: float = 1e-6
FLOOR_MRAD: float = 1e-6
#: Short strategy names for legends.
SHORT_LABELS: dict[str, str] = {
    "line": "line model alone",
    "paper": "paper's coefficients",
    "ga": "GA fit",
    "least_squares": "least-squares fit",
    "catenary": "exact catenary IK",
}
#: One colour per strategy, the same in every figure.
COLORS: dict[str, str] = {
    "line": "#d62728",
    "paper": "#ff7f0e",
    "ga": "#1f77b4",
    "least_squares": "#2ca02c",
    "catenary": "#7f7f7f",
}
_STYLE: dict[str, Any] = {
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 9.5,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "figure.dpi": 110,
    "savefig.dpi": 110,
}


@contextmanager
def _style() -> Iterator[None]:
    with plt.rc_context(cast(Any, _STYLE)):
        yield


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


def _height_above_crown(result: StudyResult, poses: Float) -> Float:
    ws = result.workspace
    r = np.hypot(poses[:, 0] - ws.center[0], poses[:, 1] - ws.center[1])
    out: Float = poses[:, 2] - ws.crown(r)
    return out


def _radius(result: StudyResult, poses: Float) -> Float:
    ws = result.workspace
    out: Float = np.hypot(poses[:, 0] - ws.center[0], poses[:, 1] - ws.center[1])
    return out


def plot_line_model_error(result: StudyResult, path: Path) -> Path:
    """The line model's modeling error (eq. 28) over the workspace.

    Maps of |eps| on the crown surface and on the workspace's top (a polar
    grid), and |eps| and the orientation error of the held-out samples
    against the radius.
    """
    q = result.validation_poses
    e = result.validation["line"]
    r = _radius(result, q)
    dz = _height_above_crown(result, q)
    mq = result.map_poses
    me = result.map_line.position_mm
    mdz = _height_above_crown(result, mq)
    top = mdz > 0.5 * result.workspace.thickness
    levels = MaxNLocator(14).tick_values(float(np.nanmin(me)), float(np.nanmax(me)))
    with _style():
        fig, ax = plt.subplots(2, 2, figsize=(13, 10.5))
        fig.subplots_adjust(wspace=0.25, hspace=0.28, top=0.9)
        for a, sel, where in (
            (ax[0, 0], ~top, "on the crown surface (workspace bottom)"),
            (ax[0, 1], top, f"{result.workspace.thickness:g} m above the crown (workspace top)"),
        ):
            cs = a.tricontourf(mq[sel, 0], mq[sel, 1], me[sel], levels=levels, cmap="viridis")
            a.plot(mq[sel, 0], mq[sel, 1], "k.", ms=1.5, alpha=0.4)
            a.set_aspect("equal")
            a.set_xlabel("x (m)")
            a.set_ylabel("y (m)")
            a.set_title(f"({'a' if a is ax[0, 0] else 'b'}) |ε| {where}", fontsize=11)
        fig.colorbar(cs, ax=ax[0, :], label="line-model position error |ε| (mm)", shrink=0.85)

        sc1 = ax[1, 0].scatter(r, e.position_mm, c=dz, s=8, cmap="plasma")
        ax[1, 0].set_xlabel("horizontal radius r (m)")
        ax[1, 0].set_ylabel("position error |ε| (mm)")
        ax[1, 0].set_title(f"(c) position error of {len(q)} held-out poses")
        sc2 = ax[1, 1].scatter(r, e.orientation_mrad, c=dz, s=8, cmap="plasma")
        ax[1, 1].set_xlabel("horizontal radius r (m)")
        ax[1, 1].set_ylabel("orientation error (mrad)")
        ax[1, 1].set_title("(d) orientation error of the same poses")
        fig.colorbar(sc2, ax=ax[1, :], label="height above the crown (m)", shrink=0.85)
        del sc1
        s = e.summary()
        ez = e.errors[:, 2] * 1e3
        fig.suptitle(
            "Modeling error of the line model (eq. 28): IK by the line, FK by the exact catenary\n"
            f"held-out RMS {s['rms_mm']:.2f} mm, max {s['max_mm']:.2f} mm "
            f"(the platform sits {np.mean(ez):.1f} mm too high on average); "
            f"orientation RMS {s['rms_mrad']:.2f} mrad",
            y=0.975,
        )
        return _save(fig, path)


def plot_compensation(result: StudyResult, path: Path) -> Path:
    """The polynomial's correction against the exact one, and the residual error after it."""
    q = result.validation_poses
    need_mm = result.needed_correction.ravel() * 1e3
    with _style():
        fig, ax = plt.subplots(2, 2, figsize=(13, 10.5))
        fig.subplots_adjust(wspace=0.28, hspace=0.32)
        a = ax[0, 0]
        lo, hi = float(need_mm.min()), float(need_mm.max())
        a.plot([lo, hi], [lo, hi], color="k", lw=1, ls="--", label="exact (dl0 = needed)")
        for name in ("paper", "ga", "least_squares"):
            a.scatter(
                need_mm,
                result.corrections[name].ravel() * 1e3,
                s=4,
                alpha=0.5,
                color=COLORS[name],
                label=STRATEGY_LABELS[name],
            )
        a.set_xlabel("needed correction per cable: l0_catenary - l0_line (mm)")
        a.set_ylabel("polynomial's correction dl0 (mm)")
        a.set_title("(a) eq. 34's correction against the exact one")
        top = max(
            float(need_mm.max()), *(float(v.max()) * 1e3 for v in result.corrections.values())
        )
        a.set_ylim(0.0, top * 1.4)  # room for the legend above the points
        a.legend(loc="upper left", markerscale=3)

        a = ax[0, 1]
        all_err = np.concatenate(
            [result.validation[s].position_mm for s in ("line", "paper", "ga", "least_squares")]
        )
        pos = all_err[np.isfinite(all_err) & (all_err > 0)]
        bins = np.geomspace(max(float(pos.min()), 1e-4) * 0.8, float(pos.max()) * 1.25, 70)
        for name in ("line", "paper", "ga", "least_squares"):
            v = result.validation[name]
            a.hist(
                v.position_mm,
                bins=bins,
                histtype="stepfilled",
                alpha=0.45,
                color=COLORS[name],
                label=f"{STRATEGY_LABELS[name]}: RMS {v.summary()['rms_mm']:.3g} mm",
            )
        a.axvline(1.0, color="k", ls="--", lw=1, label="eq. 30 bound ε0 = 1 mm")
        a.axvline(PAPER_RMS_MM, color="k", ls=":", lw=1.2, label="paper's fit: RMS 0.788 mm")
        a.set_xscale("log")
        a.set_xlabel("held-out position error |ε| (mm, log scale)")
        a.set_ylabel("number of poses")
        a.set_title("(b) held-out position error after compensation")
        a.legend(loc="upper left", fontsize=8.5)
        a.set_ylim(0, a.get_ylim()[1] * 1.45)

        for a, name in ((ax[1, 0], "ga"), (ax[1, 1], "least_squares")):
            v = result.validation[name]
            sc = a.scatter(q[:, 0], q[:, 1], c=v.position_mm, s=9, cmap="viridis")
            a.set_aspect("equal")
            a.set_xlabel("x (m)")
            a.set_ylabel("y (m)")
            s = v.summary()
            a.set_title(
                f"({'c' if name == 'ga' else 'd'}) held-out |ε| after the {STRATEGY_LABELS[name]}:\n"
                f"RMS {s['rms_mm']:.3f} mm, max {s['max_mm']:.3f} mm",
                fontsize=11,
            )
            fig.colorbar(sc, ax=a, label="|ε| (mm)", shrink=0.9)
        return _save(fig, path)


def plot_convergence(result: StudyResult, path: Path) -> Path:
    """Best fit-set objective against iteration for both fits."""
    ga = result.fits["ga"]
    ls = result.fits["least_squares"]
    with _style():
        fig, ax = plt.subplots(1, 2, figsize=(13, 4.5))
        fig.subplots_adjust(wspace=0.25)
        ax[0].semilogy(np.arange(1, len(ga.history) + 1), ga.history, color=COLORS["ga"])
        ax[0].axhline(PAPER_RMS_MM, color="k", ls=":", label="paper's fit: RMS 0.788 mm")
        ax[0].axhline(ls.rms_mm, color=COLORS["least_squares"], ls="--", label="least squares")
        ax[0].set_xlabel("generation")
        ax[0].set_ylabel("best objective: RMS + penalty (mm)")
        ax[0].set_title(
            f"(a) GA: {ga.iterations} generations, {ga.nfev:,} FK poses, {ga.seconds:.1f} s"
        )
        ax[0].legend()
        steps = np.arange(0, len(ls.history) + 1)
        line_rms = float(np.sqrt(np.mean(np.sum(_line_fit_errors(result) ** 2, axis=1))))
        ax[1].semilogy(steps, [line_rms, *ls.history], "o-", color=COLORS["least_squares"])
        ax[1].axhline(PAPER_RMS_MM, color="k", ls=":", label="paper's fit: RMS 0.788 mm")
        ax[1].set_xlabel("Gauss-Newton step")
        ax[1].set_ylabel("fit-set RMS position error (mm)")
        ax[1].set_xticks(steps)
        ax[1].set_title(
            f"(b) least squares: {ls.iterations} steps, {ls.nfev:,} FK poses, {ls.seconds:.2f} s"
        )
        ax[1].legend()
        return _save(fig, path)


def _line_fit_errors(result: StudyResult) -> Float:
    """Line-model position error vectors on the fit set (mm), (n, 3)."""
    from fastcable.paper.compensation import commanded_lengths, pose_errors

    q = result.fit_poses
    e = pose_errors(result.robot, q, commanded_lengths(result.robot, q, None))
    out: Float = e[:, :3] * 1e3
    return out


def plot_trajectory(result: StudyResult, name: str, path: Path) -> Path:
    """Pose error against time along one trajectory for every strategy (cf. the paper's Figs. 12-14)."""
    tr = result.trajectories[name]
    t = tr.trajectory.times
    with _style():
        fig, ax = plt.subplots(2, 1, figsize=(15, 8.5), sharex=True)
        fig.subplots_adjust(hspace=0.12)
        for s in STRATEGIES:
            v = tr.errors[s]
            summ = v.summary()
            name_s = SHORT_LABELS[s]
            lab = f"{name_s}: RMS {summ['rms_mm']:.3g} mm"
            olab = f"{name_s}: RMS {summ['rms_mrad']:.3g} mrad"
            if summ["max_mm"] < FLOOR_MM:
                lab = f"{name_s}: max {summ['max_mm']:.0e} mm, drawn at {FLOOR_MM:g}"
            if summ["max_mrad"] < FLOOR_MRAD:
                olab = f"{name_s}: max {summ['max_mrad']:.0e} mrad, drawn at {FLOOR_MRAD:g}"
            ax[0].plot(t, np.maximum(v.position_mm, FLOOR_MM), color=COLORS[s], lw=1.3, label=lab)
            ax[1].plot(
                t, np.maximum(v.orientation_mrad, FLOOR_MRAD), color=COLORS[s], lw=1.3, label=olab
            )
        ax[0].axhline(
            PAPER_MEASURED_RMS_MM[name],
            color="k",
            ls="--",
            lw=1,
            label=f"paper, measured on the real model: RMS {PAPER_MEASURED_RMS_MM[name]} mm",
        )
        ax[0].set_yscale("log")
        ax[0].set_ylim(FLOOR_MM * 0.5, 200)
        ax[0].set_ylabel("position error |ε| (mm, log)")
        ax[0].set_title(
            f"{name} trajectory (cf. the paper's Fig. {FIGURE[name]}): {len(t)} poses at {result.config.rate_hz:g} Hz, "
            f"{tr.trajectory.speed * 1e3:g} mm/s, {tr.trajectory.path_length:.3f} m"
        )
        ax[0].legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        ax[1].set_yscale("log")
        ax[1].set_ylim(FLOOR_MRAD * 0.5, 200)
        ax[1].set_ylabel("orientation error (mrad, log)")
        ax[1].set_xlabel("time (s)")
        ax[1].legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        return _save(fig, path)


#: The paper's figure of each trajectory's measured accuracy.
FIGURE: dict[str, int] = {"line": 12, "arc": 13, "circle": 14}

#: Poses of the cable-profile figure: (label, pose).
PROFILE_POSES: tuple[tuple[str, tuple[float, ...]], ...] = (
    ("workspace bottom (0, 0, 8.4) m, level", (0.0, 0.0, 8.4, 0.0, 0.0, 0.0)),
    ("arc end (2, 0, 8.7) m, β = -6°", (2.0, 0.0, 8.7, 0.0, -np.radians(6.0), 0.0)),
    ("line top (0, 0, 9.4) m, level", (0.0, 0.0, 9.4, 0.0, 0.0, 0.0)),
)


def profile_poses(result: StudyResult) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """The cable-profile figure's poses: :data:`PROFILE_POSES` on the default
    workspace, else the bottom of the line, the end of the arc and the top
    of the line of the study's own trajectories."""
    if result.workspace == DEFAULT_WORKSPACE:
        return PROFILE_POSES

    def named(what: str, q: Float) -> tuple[str, tuple[float, ...]]:
        x, y, z = (float(v) for v in q[:3])
        return (f"{what} ({x:.3g}, {y:.3g}, {z:.3g}) m", tuple(float(v) for v in q))

    line = result.trajectories["line"].trajectory.poses
    arc = result.trajectories["arc"].trajectory.poses
    return (
        named("workspace bottom", line[0]),
        named("arc end", arc[-1]),
        named("line top", line[-1]),
    )


def plot_cable_profiles(result: StudyResult, path: Path, *, exaggeration: float = 5.0) -> Path:
    """The catenaries at a few poses, the sag below the chord exaggerated ``exaggeration`` x."""
    robot = result.robot
    cmap = plt.get_cmap("tab10")
    poses = profile_poses(result)
    with _style():
        fig, ax = plt.subplots(1, len(poses), figsize=(16, 5.6), sharey=True)
        for k, (label, pose) in enumerate(poses):
            a = ax[k]
            ik = robot.ik(np.array(pose), cable="catenary")
            z_a = robot.anchors[:, 2] - ik.height
            keys = [
                (round(float(ik.span[j]), 4), round(float(ik.height[j]), 4))
                for j in range(robot.n_cables)
            ]
            for i in range(robot.n_cables):
                if keys[i] in keys[:i]:
                    continue  # drawn already: the same geometry as an earlier cable
                prof = catenary_profile(
                    float(ik.H[i]), float(ik.V_A[i]), float(ik.lengths[i]), robot.ea[i], robot.w[i]
                )
                x, z = prof[:, 0], prof[:, 1]
                chord = float(ik.height[i]) * x / float(ik.span[i])
                sag = chord - z
                same = [j + 1 for j in range(robot.n_cables) if keys[j] == keys[i]]
                who = f"cables {', '.join(map(str, same))}" if len(same) > 1 else f"cable {i + 1}"
                a.plot(x, z_a[i] + chord, color=cmap(i), ls="--", lw=0.9)
                a.plot(
                    x,
                    z_a[i] + chord - exaggeration * sag,
                    color=cmap(i),
                    lw=1.8,
                    label=f"{who}: sag {sag.max() * 1e3:.0f} mm, H {ik.H[i]:.0f} N",
                )
            a.set_title(label, fontsize=11)
            a.set_xlabel("horizontal distance from the platform point A (m)")
            a.legend(loc="upper left", fontsize=8.5)
        ax[0].set_ylabel("height z (m)")
        fig.suptitle(
            f"Cable profiles by the elastic catenary (solid) with the sag below the chord (dashed) "
            f"exaggerated {exaggeration:g}x; labels give the true largest vertical sag and H",
            y=0.99,
        )
        fig.subplots_adjust(wspace=0.08, top=0.86)
        return _save(fig, path)


def _draw_trajectory(result: StudyResult, name: str, path: Path) -> Path:
    return plot_trajectory(result, name, path)


def save_all(
    result: StudyResult,
    out: Path,
    *,
    on_figure: Callable[[str], None] | None = None,
) -> dict[str, Path]:
    """Draw every figure into directory ``out``; returns {figure key: path}.

    ``on_figure(key)`` is called after each figure is written (for progress).
    """
    out = Path(out)
    jobs: list[tuple[str, Callable[[Path], Path]]] = [
        ("line_model_error", lambda p: plot_line_model_error(result, p)),
        ("compensation", lambda p: plot_compensation(result, p)),
        ("convergence", lambda p: plot_convergence(result, p)),
    ]
    for name in result.trajectories:
        jobs.append((f"trajectory_{name}", functools.partial(_draw_trajectory, result, name)))
    jobs.append(("cable_profiles", lambda p: plot_cable_profiles(result, p)))
    paths: dict[str, Path] = {}
    for key, draw in jobs:
        paths[key] = draw(out / f"{key}.png")
        if on_figure is not None:
            on_figure(key)
    return paths


def plot_tensions_along(
    robot: Manipulator,
    poses: npt.ArrayLike,
    path: Path,
    *,
    along: npt.ArrayLike,
    xlabel: str,
    title: str,
    distribution: Distribution = "min_norm",
) -> Path:
    """Each cable's tension at the platform along a path of poses (n, 6),
    catenary (solid) and line model (dotted), with the cables' tension limits.

    ``along`` (n,) is the abscissa (e.g. a coordinate of the path, m); poses
    without an admissible distribution are left out. Where the catenary holds
    a cable at a limit the curve is marked.
    """
    q = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    x = np.asarray(along, dtype=np.float64)
    cat = robot.ik(q, cable="catenary", distribution=distribution, on_error="mask")
    line = robot.ik(q, cable="line", distribution=distribution, on_error="mask")
    t_cat = cat.tension
    cmap = plt.get_cmap("tab10")
    with _style():
        fig, ax = plt.subplots(figsize=(9, 5))
        for i in range(robot.n_cables):
            ax.plot(x, t_cat[:, i], color=cmap(i % 10), lw=1.4, label=f"cable {i + 1}")
            ax.plot(x, line.tension[:, i], color=cmap(i % 10), lw=0.9, ls=":")
            at = cat.active[:, i] != 0
            ax.plot(x[at], t_cat[at, i], "o", color=cmap(i % 10), ms=3)
        top = float(np.nanmax(t_cat)) * 1.25
        for value in np.unique(robot.tension_min):
            ax.axhline(value, color="k", lw=1.0, ls="--")
            ax.annotate(
                f"t_min = {value:g} N", (x[0], value), xytext=(4, 4), textcoords="offset points"
            )
        for value in np.unique(robot.tension_max):
            if np.isfinite(value) and value <= top:
                ax.axhline(value, color="k", lw=1.0, ls="--")
            elif np.isfinite(value):
                ax.annotate(
                    f"t_max = {value:g} N (above)",
                    (x[0], top),
                    xytext=(4, -14),
                    textcoords="offset points",
                )
        ax.set_ylim(0.0, top)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("tension at the platform (N)")
        ax.set_title(title)
        ax.legend(ncol=4, fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.14))
        return _save(fig, path)

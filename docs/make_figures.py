"""Figures of the docs site that the study's report does not make.

python docs/make_figures.py      # writes docs/figures/{cogiro_tensions,fast_workspace,fast500_sensitivity,fast_modes,payout}.png
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import fastcable as fc
import numpy as np
from fastcable.paper.plots import plot_tensions_along

OUT = Path(__file__).parent / "figures"


def cogiro_tensions() -> Path:
    """CoGiRo's eight cables from its frame's centre out towards the +x side,
    where the distribution holds cables at their lower limit."""
    robot = fc.load_model("cogiro")
    x = np.linspace(0.0, 5.95, 300)
    poses = np.zeros((len(x), 6))
    poses[:, 0] = x
    poses[:, 2] = 2.5
    return plot_tensions_along(
        robot,
        poses,
        OUT / "cogiro_tensions.png",
        along=x,
        xlabel="x of the platform's centre of mass (m), y = 0, z = 2.5 m, level",
        title="CoGiRo, min_norm distribution: catenary (solid, dots at a limit) and line (dotted)",
    )


def fast_workspace() -> Path:
    """FAST's wrench-feasible workspace, vertical section through the home
    pose: the catenary's margin with the line and catenary boundaries."""
    from fastcable.workspace_report import write_workspace_report

    with tempfile.TemporaryDirectory() as tmp:
        report = write_workspace_report(fc.fast_model(), tmp, name="fast-40m")
        path = OUT / "fast_workspace.png"
        shutil.copyfile(report.figures["vertical"], path)
    return path


def fast500_sensitivity() -> Path:
    """The full-scale FAST's first-order sensitivity and its Monte Carlo."""
    from fastcable.paper.sensitivity_report import write_sensitivity_report

    with tempfile.TemporaryDirectory() as tmp:
        report = write_sensitivity_report(fc.load_model("fast-500m"), tmp, name="fast-500m")
        path = OUT / "fast500_sensitivity.png"
        shutil.copyfile(report.figure, path)
    return path


def fast_modes() -> Path:
    """FAST 40 m's four lowest modes on lumped cables at (0, 0, 8.4) m."""
    from fastcable.modes_report import modes_figure

    modes = fc.fast_model().modes([0.0, 0.0, 8.4, 0.0, 0.0, 0.0], n=4)
    return modes_figure(modes, OUT / "fast_modes.png")


def payout() -> Path:
    """FAST 40 m hauling 1.5 m in on every cable over 4 s, 10 segments a cable:
    the anchor's tension with the pay-out shared by all segments, taken by
    the end segment alone, and the static catenary's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = fc.fast_model()
    t = np.arange(0.0, 6.0, 0.005)
    s = np.clip(t / 4.0, 0, 1)
    lengths = (
        robot.ik(robot.home).lengths[None, :] - 1.5 * (s**3 * (10 - 15 * s + 6 * s**2))[:, None]
    )
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for payout, label in (("end", "end segment alone"), ("uniform", "every segment (fastcable)")):
        sim = robot.simulate(t, lengths, segments=10, payout=payout)
        ax.plot(t, sim.tension_anchor[:, 0], lw=0.9, label=f"{label}: {sim.steps} steps")
    static = robot.simulate(t, lengths, "catenary")
    ax.plot(t, static.tension_anchor[:, 0], "k--", lw=0.8, label="static catenary")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tension at anchor 1 (N)")
    ax.set_title("Hauling 1.5 m in over 4 s: the pay-out shared by every segment or by the last")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = OUT / "payout.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(cogiro_tensions())
    print(fast_workspace())
    print(fast500_sensitivity())
    print(fast_modes())
    print(payout())

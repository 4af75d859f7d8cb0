"""Wide sweeps: how many rows IK and the catenary margin solve or refuse.

Usage::

    python benches/answer_sweep.py [--n 200000] [--seed 0]

Poses far outside each robot's workspace, with ``on_error="mask"``; the
table counts each status of ``fastcable.STATUS``, the margins at -inf,
and of the rows refused (slack, or -inf) those the ground alone refuses
(the same robot without its ground answers them). Models: FAST 40 m over
|x|, |y| <= 6 m, z 3-15 m, tilts <= 0.2 rad; fast-500m and CoGiRo over boxes of the same
proportion about their home poses; two redundant robots with FAST's heavy
cables (``tests/robots.py``: 8 and 12 cables on a 20 m ring) over +-3 m,
tilts <= 0.05 rad. A row "not converged" is one the solver gave up on; the
goal is none.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import fastcable as fc
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from robots import heavy_ring  # the tests' heavy-cable redundant robots


def box(rng: np.random.Generator, n: int, centre, half, tilt: float) -> np.ndarray:
    """n poses uniform in the box centre +- half (m) and tilts +- tilt (rad)."""
    q = np.tile(np.asarray(centre, dtype=float), (n, 1))
    q[:, :3] += rng.uniform(-1.0, 1.0, (n, 3)) * np.asarray(half)
    q[:, 3:] += rng.uniform(-tilt, tilt, (n, 3))
    return q


SLACK = next(code for code, name in fc.STATUS.items() if name == "slack cable")


def counts(status: np.ndarray) -> str:
    return ", ".join(
        f"{fc.STATUS[int(s)]} {int(c)}"
        for s, c in zip(*np.unique(status, return_counts=True), strict=True)
    )


def without_ground(robot: fc.Manipulator) -> fc.Manipulator:
    """The same robot with no ground: its cables may sag to any depth."""
    config = copy.deepcopy(robot.config)
    config.get("environment", {}).pop("ground_z_m", None)
    return fc.Manipulator.from_dict(config)


def held_off_by_the_ground(robot: fc.Manipulator, q: np.ndarray, call: str, out) -> int:
    """Of the rows refused (IK: a slack cable; margin: -inf), how many the
    robot without its ground answers: those the ground alone refuses."""
    if call == "ik":
        refused = np.flatnonzero(out.status == SLACK)
        if not len(refused):
            return 0
        again = without_ground(robot).ik(q[refused], on_error="mask").status
        return int(np.count_nonzero(again == 0))
    refused = np.flatnonzero((out.status == 0) & (out.margin == -np.inf))
    if not len(refused):
        return 0
    again = without_ground(robot).wrench_feasible(q[refused], "catenary", on_error="mask")
    return int(np.count_nonzero((again.status == 0) & (again.margin > -np.inf)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    fast500 = fc.load_model("fast-500m")
    cogiro = fc.load_model("cogiro")
    cases = [
        ("fast-40m", fc.fast_model(), (0.0, 0.0, 9.0, 0, 0, 0), (6.0, 6.0, 6.0), 0.2, ("ik",)),
        ("fast-500m", fast500, fast500.home, (75.0, 75.0, 75.0), 0.2, ("ik",)),
        ("cogiro", cogiro, cogiro.home, (6.0, 4.0, 2.0), 0.2, ("ik", "margin")),
        (
            "ring-8",
            heavy_ring(8, 0.3, 0.0, 213.0),
            (0.0, 0.0, 9.0, 0, 0, 0),
            (3.0, 3.0, 3.0),
            0.05,
            ("ik", "margin"),
        ),
        (
            "ring-12",
            heavy_ring(12, 0.15, 0.1, 320.0),
            (0.0, 0.0, 9.0, 0, 0, 0),
            (3.0, 3.0, 3.0),
            0.05,
            ("ik", "margin"),
        ),
    ]
    for name, robot, centre, half, tilt, what in cases:
        rng = np.random.default_rng(args.seed)
        n = args.n if "margin" not in what else args.n // 10
        q = box(rng, n, centre, half, tilt)
        for call in what:
            t0 = time.perf_counter()
            if call == "ik":
                out = robot.ik(q, on_error="mask")
            else:
                out = robot.wrench_feasible(q, "catenary", on_error="mask")
            took = time.perf_counter() - t0
            extra = ""
            if robot.ground is not None:
                extra = f"; of the refused, held off by the ground {held_off_by_the_ground(robot, q, call, out)}"
            if call == "margin":
                extra = f", at -inf {int(np.count_nonzero(out.margin == -np.inf))}" + extra
            print(
                f"{name:9} catenary {call:6} {n:7d} rows: {counts(out.status)}{extra} ({took:.1f} s)"
            )


if __name__ == "__main__":
    main()

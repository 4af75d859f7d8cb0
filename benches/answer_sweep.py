"""Wide sweeps: how many rows IK and the catenary margin solve or refuse.

Usage::

    python benches/answer_sweep.py [--n 200000] [--seed 0]

Poses far outside each robot's workspace, with ``on_error="mask"``; the
table counts each status of ``fastcable.STATUS`` (slack includes a cable
that would sag below the ground). Models: FAST 40 m over |x|, |y| <= 6 m,
z 3-15 m, tilts <= 0.2 rad; fast-500m and CoGiRo over boxes of the same
proportion about their home poses; two redundant robots with FAST's heavy
cables (``tests/robots.py``: 8 and 12 cables on a 20 m ring) over +-3 m,
tilts <= 0.05 rad. A row "not converged" is one the solver gave up on; the
goal is none.
"""

from __future__ import annotations

import argparse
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


def counts(status: np.ndarray) -> str:
    return ", ".join(
        f"{fc.STATUS[int(s)]} {int(c)}"
        for s, c in zip(*np.unique(status, return_counts=True), strict=True)
    )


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
                status = robot.ik(q, on_error="mask").status
            else:
                status = robot.wrench_feasible(q, "catenary", on_error="mask").status
            took = time.perf_counter() - t0
            print(f"{name:9} catenary {call:6} {n:7d} rows: {counts(status)} ({took:.1f} s)")


if __name__ == "__main__":
    main()

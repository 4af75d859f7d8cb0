"""Many cables: what IK and the margins cost as the number of cables grows.

Usage::

    python benches/bench_many_cables.py [--n 2000] [--sizes 6,8,12,16,24,32]

The ring family of ``tests/robots.py``: m = 6 to 32 cables with FAST's
heavy cable from anchors on a 20 m circle at 18 m, attachments turned by
+-0.3 rad on the platform's 0.5 m circle and raised by +-0.1 m in turn,
40 kg of platform per cable, limits 50-5000 N. Poses: ``--n`` uniform in
+-1 m about (0, 0, 8.5), z 8-9 m, tilts <= 0.03 rad (seed 0). One thread
(``RAYON_NUM_THREADS=1`` is set before fastcable loads). Each cell is the
median over ``--repeat`` runs of the whole sample, per pose; the last
columns are the margins' costs over the IK's of the same cable model and
the rows each call did not converge on.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

os.environ["RAYON_NUM_THREADS"] = "1"

import fastcable as fc
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from robots import heavy_ring


def ring(m: int) -> fc.Manipulator:
    """The family's robot of m cables."""
    return heavy_ring(m, 0.3, 0.1, 40.0 * m, limits=(50.0, 5000.0))


def sample(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    q = np.zeros((n, 6))
    q[:, :2] = rng.uniform(-1.0, 1.0, (n, 2))
    q[:, 2] = rng.uniform(8.0, 9.0, n)
    q[:, 3:] = rng.uniform(-0.03, 0.03, (n, 3))
    return q


def timed(call, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = call()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sizes", default="6,8,12,16,24,32")
    args = ap.parse_args()
    q = sample(args.n)
    print(f"{args.n} poses, one thread, median of {args.repeat} (us a pose)")
    print(
        "| m | line IK | catenary IK | line margin | catenary margin "
        "| line margin / IK | catenary margin / IK | margins not converged |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for m in (int(s) for s in args.sizes.split(",")):
        robot = ring(m)
        cells = {}
        for cable in ("line", "catenary"):
            t_ik, _ = timed(lambda c=cable, r=robot: r.ik(q, c, on_error="mask"), args.repeat)
            t_m, res = timed(
                lambda c=cable, r=robot: r.wrench_feasible(q, c, on_error="mask"), args.repeat
            )
            cells[cable] = (t_ik / len(q) * 1e6, t_m / len(q) * 1e6, int(np.sum(res.status == 2)))
        (li, lm, ln), (ci, cm, cn) = cells["line"], cells["catenary"]
        print(
            f"| {m} | {li:.1f} | {ci:.1f} | {lm:.1f} | {cm:.1f} | {lm / li:.2f} | {cm / ci:.2f} "
            f"| {ln + cn} of {len(q)} |",
            flush=True,
        )


if __name__ == "__main__":
    main()

"""FK's iterations and accuracy against its tolerance, on 10^4 poses a model.

Usage::

    python benches/fk_tolerance.py [--n 10000] [--seed 5]

For each shipped model and cable model: lengths from IK at seeded poses
around the model's home (+-2 m, +-0.04 rad), then FK at each tolerance. The
table gives the mean and largest iteration count (the seed's included), the
largest pose error against a solve at 1e-13 (m and rad alike), whether every
pose took at least as many iterations as at the looser tolerance before, and
the time a pose (median of three batches on every core).
"""

from __future__ import annotations

import argparse
import time

import fastcable as fc
import numpy as np

TOLERANCES = (1e-2, 1e-4, 1e-6, 1e-9, 1e-11)
CASES = (
    ("fast-40m", "catenary"),
    ("fast-40m", "line"),
    ("fast-500m", "catenary"),
    ("cogiro", "catenary"),
    ("cogiro", "line"),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    print(
        f"{'model':9} {'cable':8} {'tolerance':>9} {'mean its':>8} {'max its':>7} {'max error':>9} {'monotone':>8} {'time/pose':>10}"
    )
    for name, cable in CASES:
        robot = fc.load_model(name)
        rng = np.random.default_rng(args.seed)
        q = np.tile(np.asarray(robot.home), (args.n, 1))
        q[:, :3] += rng.uniform(-2.0, 2.0, (args.n, 3))
        q[:, 3:] += rng.uniform(-0.04, 0.04, (args.n, 3))
        ik = robot.ik(q, cable, on_error="mask")
        lengths = ik.lengths[ik.status == 0]
        tight = robot.fk(lengths, cable, tolerance=1e-13, on_error="mask")
        previous = None
        for tol in TOLERANCES:
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                run = robot.fk(lengths, cable, tolerance=tol, on_error="mask")
                times.append(time.perf_counter() - t0)
            good = (run.status == 0) & (tight.status == 0)
            error = np.abs(run.poses[good] - tight.poses[good]).max()
            its = run.iterations[good]
            monotone = "" if previous is None else str(bool(np.all(its >= previous[good])))
            print(
                f"{name:9} {cable:8} {tol:9.0e} {its.mean():8.2f} {its.max():7d} {error:9.1e} "
                f"{monotone:>8} {np.median(times) / len(lengths) * 1e6:8.2f} us"
            )
            # Looser first: each tighter run must take at least as many.
            previous = run.iterations
        print(f"{'':18} {len(lengths)} poses, {(tight.status != 0).sum()} without a tight answer")


if __name__ == "__main__":
    main()

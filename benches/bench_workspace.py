"""Benchmark: a whole workspace map, the wrench-feasibility margin on a grid.

Times ``fastcable.reach.margin_grid`` in one run, side by side, on every
core the machine gives the batch (rayon's default; ``RAYON_NUM_THREADS``
to choose):

* FAST 40 m with tension limits 300-1100 N, level platform, x and y within
  2.5 m of the axis, z 8.3-9.6 m: ``--n`` points per axis (100: 10^6 poses),
  the catenary and the line model;
* CoGiRo over its 50 mm pulleys (8 cables: the catenary's sequential linear
  programming), its frame at the home orientation, ``--n-cogiro`` points per
  axis.

Each figure is the median over ``--repeats`` runs, with the per-pose time
and the feasible share.

    python benches/bench_workspace.py               # 100^3 FAST poses, 40^3 CoGiRo
    python benches/bench_workspace.py --n 50 --repeats 1
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from typing import Literal

import fastcable as fc
import numpy as np
from fastcable import reach


def timed(
    label: str,
    robot: fc.Manipulator,
    axes: tuple[np.ndarray, ...],
    cable: Literal["catenary", "line"],
    repeats: int,
) -> None:
    times = []
    grid = None
    for _ in range(repeats):
        start = time.perf_counter()
        grid = reach.margin_grid(robot, *axes, cable=cable)
        times.append(time.perf_counter() - start)
    assert grid is not None
    n = grid.margin.size
    median = statistics.median(times)
    share = float(grid.feasible.mean())
    print(
        f"{label:<34} {cable:<9} {n:>9} poses  {median:7.3f} s  {median / n * 1e6:6.2f} us/pose  "
        f"feasible {100 * share:5.1f}%  (min {min(times):.3f} s, max {max(times):.3f} s)"
    )


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "--n", type=int, default=100, help="grid points per axis on FAST (default 100: 10^6 poses)"
    )
    p.add_argument("--n-cogiro", type=int, default=40, help="grid points per axis on CoGiRo")
    p.add_argument("--repeats", type=int, default=3, help="runs per figure (their median)")
    args = p.parse_args()
    threads = os.environ.get("RAYON_NUM_THREADS", f"all ({os.cpu_count()} cores)")
    print(f"threads: {threads}")
    fast = fc.fast_model(tension_min=300.0, tension_max=1100.0)
    axes = (
        np.linspace(-2.5, 2.5, args.n),
        np.linspace(-2.5, 2.5, args.n),
        np.linspace(8.3, 9.6, args.n),
    )
    cables: tuple[Literal["catenary", "line"], ...] = ("catenary", "line")
    for cable in cables:
        timed("FAST 40 m, 300-1100 N", fast, axes, cable, args.repeats)
    cogiro = fc.load_model("cogiro")
    k = args.n_cogiro
    frame = (np.linspace(-6.5, 6.5, k), np.linspace(-4.5, 4.5, k), np.linspace(0.5, 4.5, k))
    for cable in cables:
        timed("CoGiRo over its pulleys", cogiro, frame, cable, args.repeats)


if __name__ == "__main__":
    main()

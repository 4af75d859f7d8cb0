"""Benchmark: one pose per call from Python, as a control loop calls it.

On the FAST 40 m model, along a seeded trajectory of ``--n`` poses (a
Lissajous path over the default workspace, 1 cm / 10 mrad apart at most),
times in one run, side by side:

* the batch: ``robot.ik(poses)`` and ``robot.fk(lengths, guess=previous)``
  of the first 5000 poses on one thread (``RAYON_NUM_THREADS=1``, set here),
  per pose: the solve with the batch's own bookkeeping;
* single calls: ``robot.ik(q)``, ``robot.fk(l, guess=q_prev)``, per call;
* the tracker: ``trk.ik(q, out=...)``, ``trk.fk(l, out=...)`` (FK from the
  previous pose), per call;
* the wrench-feasibility margin with limits of 300-1100 N, both cable
  models, as a batch and as single calls ``robot.wrench_feasible(q)``;
* one cable: ``fc.catenary_forces`` of Python floats against MoorPy's
  ``catenary`` on the same cable, and the batch per cable;
* a scipy formulation of the catenary IK (``tests/reference.py``, the 18
  equations by ``scipy.optimize.root``) on ``--scipy-n`` poses.

Each per-call figure is the median over ``--repeats`` passes of the total
time over the calls; the latency percentiles are of individual calls
(``time.perf_counter_ns`` around each, its own cost included), from the
pass over all ``--n`` poses.

    python benches/bench_realtime.py            # n = 1e5
    python benches/bench_realtime.py --n 20000 --repeats 3
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import io
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Literal

os.environ["RAYON_NUM_THREADS"] = "1"  # the batch figures are one core's
os.environ.setdefault("PYTHONBREAKPOINT", "0")  # MoorPy calls breakpoint() on some error paths
os.environ.setdefault("MPLBACKEND", "Agg")  # MoorPy imports matplotlib.pyplot

import fastcable as fc
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import reference  # the tests' independent scipy formulations

CABLE = (19.57, 9.6, 21.805, 8.0425e6, 0.5145 * 9.81)  # span, height, l0, EA, w of a FAST cable


def trajectory(n: int) -> np.ndarray:
    """n poses along a Lissajous path over FAST's default workspace."""
    t = np.linspace(0.0, 1.0, n)
    turns = n / 4000.0  # steps of at most about 1 cm
    x = 1.5 * np.sin(2 * np.pi * turns * t)
    y = 1.2 * np.sin(2 * np.pi * 1.3 * turns * t)
    r = np.hypot(x, y)
    rc = (2.0**2 + 0.3**2) / (2 * 0.3)
    z = 8.4 + rc - np.sqrt(rc**2 - r**2) + 0.3
    tilt = -np.radians(6.0) * r / 2.0
    phi = np.arctan2(y, x)
    return np.column_stack([x, y, z, -tilt * np.sin(phi), tilt * np.cos(phi), np.zeros(n)])


def per_call(run: Callable[[], object], calls: int, repeats: int) -> float:
    """Median over ``repeats`` passes of the time per call (s) of ``run``, which makes ``calls`` calls."""
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        runs.append((time.perf_counter() - t0) / calls)
    return statistics.median(runs)


def latencies(call: Callable[[int], object], n: int) -> np.ndarray:
    """Each call's wall time (s), call(k) for k < n."""
    out = np.empty(n)
    clock = time.perf_counter_ns
    for k in range(n):
        t0 = clock()
        call(k)
        out[k] = clock() - t0
    return out * 1e-9


def moorpy_per_call(repeats: int, calls: int = 2000) -> float:
    from moorpy.Catenary import catenary

    span, height, l0, ea, w = CABLE

    def run() -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            for _ in range(calls):
                catenary(span, height, l0, ea, w, CB=-1e6, Tol=1e-10, MaxIter=200)

    return per_call(run, calls, repeats)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=100_000, help="trajectory poses")
    p.add_argument("--repeats", type=int, default=5, help="passes per figure (median)")
    p.add_argument("--scipy-n", type=int, default=50, help="poses through the scipy formulation")
    a = p.parse_args()

    robot = fc.fast_model()
    poses = trajectory(a.n)
    lengths = robot.ik(poses).lengths
    n, reps = a.n, a.repeats
    us = 1e6

    rows: list[tuple[str, float, float, float]] = []  # name, batch, single, tracker (s per pose)
    # batches of 5000 poses: larger ones add the cost of their outputs' memory
    chunk = min(n, 5000)
    batch_ik = per_call(lambda: robot.ik(poses[:chunk]), chunk, reps)
    rows_q = list(poses)  # the poses as the loop would hold them, one (6,) array each
    rows_l = list(lengths)
    rows_prev = list(np.vstack([poses[:1], poses[:-1]]))

    def single_ik_pass() -> None:
        for q in rows_q:
            robot.ik(q)

    single_ik = per_call(single_ik_pass, n, reps)
    trk = robot.tracker()
    buf = np.empty(robot.n_cables)

    def tracker_ik_pass() -> None:
        for q in rows_q:
            trk.ik(q, out=buf)

    tracker_ik = per_call(tracker_ik_pass, n, reps)
    rows.append(("catenary IK", batch_ik, single_ik, tracker_ik))

    previous = np.array(rows_prev[:chunk])
    batch_fk = per_call(lambda: robot.fk(lengths[:chunk], guess=previous), chunk, reps)

    def single_fk_pass() -> None:
        for lk, q in zip(rows_l, rows_prev, strict=True):
            robot.fk(lk, guess=q)

    single_fk = per_call(single_fk_pass, n, reps)
    pose = np.empty(6)

    def track_fk() -> None:
        trk.reset()
        for lk in rows_l:  # the first from the default start, then warm
            trk.fk(lk, out=pose)

    tracker_fk = per_call(track_fk, n, reps)
    rows.append(("catenary FK, from the previous pose", batch_fk, single_fk, tracker_fk))
    batch_fk0 = per_call(lambda: robot.fk(lengths[:2000]), 2000, reps)

    def single_fk0_pass() -> None:
        for lk in rows_l[:2000]:
            robot.fk(lk)

    single_fk0 = per_call(single_fk0_pass, 2000, reps)

    def track_fk0() -> None:
        for lk in rows_l[:2000]:
            trk.reset()
            trk.fk(lk, out=pose)

    rows.append(
        ("catenary FK, default start", batch_fk0, single_fk0, per_call(track_fk0, 2000, reps))
    )

    # the wrench-feasibility margin with tension limits (no tracker)
    limited = fc.fast_model(tension_min=300.0, tension_max=1100.0)
    kinds: tuple[Literal["catenary", "line"], ...] = ("catenary", "line")
    for kind in kinds:

        def batch_margin_pass(c: Literal["catenary", "line"] = kind) -> None:
            limited.wrench_feasible(poses[:chunk], c)

        def single_margin_pass(c: Literal["catenary", "line"] = kind) -> None:
            for q in rows_q:
                limited.wrench_feasible(q, c)

        batch_margin = per_call(batch_margin_pass, chunk, reps)

        rows.append(
            (
                f"{kind} wrench margin, 300-1100 N",
                batch_margin,
                per_call(single_margin_pass, n, reps),
                float("nan"),
            )
        )

    print(f"FAST 40 m, {n} trajectory poses, one core; time per pose (us), median of {reps} passes")
    print(f"{'':38s} {'batch':>8s} {'single call':>12s} {'tracker':>8s}   over the batch")
    for name, b, s, t in rows:
        tracker = "" if np.isnan(t) else f", tracker +{(t - b) * us:.2f}"
        print(
            f"{name:38s} {b * us:8.2f} {s * us:12.2f} {t * us:8.2f}   "
            f"single +{(s - b) * us:.2f}{tracker}"
        )

    gc.disable()  # a collection inside a timed call would be Python's latency, not ours
    lat_single = latencies(lambda k: robot.ik(rows_q[k]), n)
    lat_ik = latencies(lambda k: trk.ik(rows_q[k], out=buf), n)
    trk.reset()
    lat_fk = latencies(lambda k: trk.fk(rows_l[k], out=pose), n)
    gc.enable()
    its = []
    trk.reset()
    for lk in rows_l:
        trk.fk(lk, out=pose)
        its.append(trk.iterations)
    print(
        f"\nlatency of single calls over the {n} poses (us): p50 / p99 / p99.9 / max, p99.9 / p50"
    )
    for name, lat in (
        ("robot.ik(q)", lat_single),
        ("trk.ik(q)", lat_ik),
        ("trk.fk(l), warm", lat_fk[1:]),
    ):
        p50, p99, p999 = np.percentile(lat, [50, 99, 99.9])
        print(
            f"  {name:16s} {p50 * us:6.2f} / {p99 * us:6.2f} / {p999 * us:6.2f} / "
            f"{lat.max() * us:7.1f}   {p999 / p50:.2f}x"
        )

    print(
        f"  trk.fk(l), warm: {np.median(its[1:]):.0f} iterations (median), at most {max(its[1:])}"
    )

    span, height, l0, ea, w = CABLE
    cables = tuple(np.full(100_000, v) for v in CABLE)

    def one_pass() -> None:
        for _ in range(20_000):
            fc.catenary_forces(span, height, l0, ea, w)

    one = per_call(one_pass, 20_000, reps)
    batch_one = per_call(lambda: fc.catenary_forces(*cables), 100_000, reps)
    mp = moorpy_per_call(reps)
    print(
        f"\none FAST cable (us): batch {batch_one * us:.3f}, fc.catenary_forces(floats) {one * us:.3f} "
        f"(+{(one - batch_one) * us:.2f}), MoorPy catenary {mp * us:.1f}: {mp / one:.0f}x MoorPy"
    )

    k = min(a.scipy_n, n)
    args = (robot.towers, robot.attachments)
    t0 = time.perf_counter()
    for q in poses[:k]:
        ref = reference.catenary_ik_square(*args, q, robot.mass, robot.gravity, robot.ea, robot.w)
    scipy_pose = (time.perf_counter() - t0) / k
    np.testing.assert_allclose(ref["lengths"], robot.ik(poses[k - 1]).lengths, atol=1e-8)
    print(
        f"catenary IK, scipy formulation (tests/reference.py), {k} poses: {scipy_pose * us:.0f} us per pose: "
        f"{scipy_pose / single_ik:.0f}x a single call, {scipy_pose / tracker_ik:.0f}x the tracker"
    )


if __name__ == "__main__":
    main()

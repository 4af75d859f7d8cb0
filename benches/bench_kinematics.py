"""Time IK and FK of the FAST model from Python, per pose, on 1 and on N threads.

Usage::

    python benches/bench_kinematics.py [--n 100000] [--repeats 5]

Each configuration runs in its own subprocess (rayon's pool size is fixed at
first use, by ``RAYON_NUM_THREADS``), on the same seeded poses of the default
workspace, and reports the median of ``--repeats`` runs. The table gives the
time per pose and the speed-up of the parallel run over the single-threaded
one, measured side by side in one invocation.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

WORKER = r"""
import json, sys, time
import numpy as np
import fastcable as fc

n, repeats, seed = (int(a) for a in sys.argv[1:4])
rng = np.random.default_rng(seed)
r = 2.0 * np.sqrt(rng.random(n))
phi = rng.random(n) * 2 * np.pi
rc = (2.0**2 + 0.3**2) / (2 * 0.3)
z = 8.4 + rc - np.sqrt(rc**2 - r**2) + rng.random(n)
tilt = -np.radians(6.0) * r / 2.0
# small-angle Z-Y-X angles of the tilt about (-sin phi, cos phi, 0)
poses = np.column_stack([r * np.cos(phi), r * np.sin(phi), z,
                         -tilt * np.sin(phi), tilt * np.cos(phi), np.zeros(n)])
robot = fc.fast_model()
out = {}
for cable in ("catenary", "line"):
    t_ik, t_fk, t_seq = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter(); ik = robot.ik(poses, cable); t_ik.append(time.perf_counter() - t0)
        t0 = time.perf_counter(); robot.fk(ik.lengths, cable); t_fk.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        robot.fk(ik.lengths, cable, guess=poses); t_seq.append(time.perf_counter() - t0)
    out[cable] = {"ik": float(np.median(t_ik)) / n, "fk": float(np.median(t_fk)) / n,
                  "fk_guess": float(np.median(t_seq)) / n}
print(json.dumps(out))
"""


def run(threads: int, n: int, repeats: int, seed: int) -> dict[str, dict[str, float]]:
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    res = subprocess.run(
        [sys.executable, "-c", WORKER, str(n), str(repeats), str(seed)],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    out: dict[str, dict[str, float]] = json.loads(res.stdout)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000, help="poses per batch (default 1e5)")
    ap.add_argument("--repeats", type=int, default=5, help="runs per configuration (median)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument(
        "--threads", type=int, default=os.cpu_count() or 2, help="parallel run's threads"
    )
    args = ap.parse_args()
    t0 = time.perf_counter()
    one = run(1, args.n, args.repeats, args.seed)
    many = run(args.threads, args.n, args.repeats, args.seed)
    print(
        f"fastcable kinematics, {args.n} poses of the default workspace, median of {args.repeats}"
    )
    print(f"{'model':9} {'call':22} {'1 thread':>12} {args.threads:>2} threads {'speed-up':>9}")
    names = {"ik": "ik", "fk": "fk (default start)", "fk_guess": "fk (guess = the pose)"}
    for cable in ("catenary", "line"):
        for key, label in names.items():
            a, b = one[cable][key], many[cable][key]
            print(f"{cable:9} {label:22} {a * 1e6:9.2f} us {b * 1e6:8.2f} us {a / b:8.2f}x")
    print(f"({time.perf_counter() - t0:.0f} s; per-pose times include the Python call overhead)")


if __name__ == "__main__":
    main()

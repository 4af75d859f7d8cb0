"""Dynamics, side by side in one run: fastcable's ring-down against MoorDyn's.

    python benches/bench_dynamics.py [--segments 10 20 40] [--duration 5] [--repeats 3]

FAST 40 m at its home pose, kicked 1 mm in x and z from rest, lumped cables
of N segments in both. MoorDyn (tests/dynamics_reference.py sets it up)
integrates explicitly with RK4 at 70% of the largest step it is stable at
for N: RK4's limit is 2.8 / omega_max, omega_max = 2 (N / l0) sqrt(EA / mu)
the highest axial mode of a segment, so 2.0 / omega_max (5e-4 s for 10
segments, 1e-4 s for 40); fastcable with its implicit, error-controlled
integrator at its default tolerances (rtol 1e-4, atol 1e-7) and at rtol
1e-3, atol 1e-6, a tolerance at which the two paths still agree within the
2% of the motion that the MoorDyn comparison asks (the tests hold both).
Prints, per N, the median wall time of each over ``--repeats`` runs, their
ratio, each one's speed against real time, and how far apart the two
platform paths end up (the largest difference over the run relative to the
motion); then the same ring-down on quasi-static catenary cables, with the
implicit and the trigonometric integrators side by side, against a run at
rtol 1e-10. Also the modes at 40 segments (12 of them) of one pose and of 10^4
poses, and the quasi-static modes of those poses.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import fastcable as fc
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from controller_loop import loop_in_python  # the tests' controller loop in Python
from dynamics_reference import moordyn_ringdown  # the tests' MoorDyn harness

#: (rtol, atol): the defaults, and the loosest of the guide's table that stays
#: within the MoorDyn comparison's 2%.
TOLERANCES = ((1e-4, 1e-7), (1e-3, 1e-6))

#: The quasi-static ring-downs, one after the other: the implicit integrator's
#: default first (the others' speed is quoted against it), then the
#: trigonometric integrator at its default and at 2e-2.
QUASI_STATIC: tuple[tuple[str, dict[str, object]], ...] = (
    ("implicit, default (rtol 1e-4)", {}),
    ("trigonometric, default (rtol 1e-2)", {"integrator": "trigonometric"}),
    ("trigonometric, rtol 2e-2", {"integrator": "trigonometric", "rtol": 2e-2, "atol": 2e-5}),
)


def _median(f, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _controller_in_the_loop(robot, t, lengths, start, repeats: int) -> None:
    """The same ring-down under a controller called at every time of ``t``
    (a proportional law on the platform's height), its loop in Rust against
    the same loop written in Python."""
    z0 = robot.home[2]

    def law(ti: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return lengths + 0.05 * (q[2] - z0)

    print(f"  a controller at {1 / (t[1] - t[0]):.0f} Hz, quasi-static catenary cables:")
    for integrator in ("implicit", "trigonometric"):
        ours_s, ours = _median(
            lambda i=integrator: robot.simulate(t, law, "catenary", initial=start, integrator=i),
            repeats,
        )
        loop_s, loop = _median(
            lambda i=integrator: loop_in_python(robot, t, law, start, i), repeats
        )
        same = np.max(np.abs(loop["poses"] - ours.poses))
        print(
            f"    {integrator:13s} loop in Rust {ours_s * 1e3:6.2f} ms "
            f"({t[-1] / ours_s:5,.0f}x real time, {ours.steps} steps), in Python "
            f"{loop_s * 1e3:6.2f} ms: {loop_s / ours_s:4.2f}x faster; paths differ by {same:.1e} m"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--segments", type=int, nargs="+", default=[10, 20, 40])
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    robot = fc.fast_model()
    pose = robot.home
    lengths = robot.ik(pose).lengths
    kick = np.array([1e-3, 0, 1e-3, 0, 0, 0])
    t = np.arange(0.0, args.duration + 1e-9, 0.01)
    mu = robot.w[0] / robot.gravity
    print(f"FAST 40 m ring-down, {args.duration:g} s simulated, median of {args.repeats}")
    for n in args.segments:
        dt = 2.0 / (2 * n / lengths[0] * np.sqrt(robot.ea[0] / mu))
        dt = float(f"{dt:.1g}")
        theirs_s, theirs = _median(
            lambda n=n, dt=dt: moordyn_ringdown(
                robot.towers,
                robot.attachments,
                lengths,
                robot.ea,
                robot.w,
                robot.mass,
                np.diag(robot.inertia),
                robot.gravity,
                pose,
                segments=n,
                duration=args.duration,
                kick=kick,
                dt=dt,
            ),
            args.repeats,
        )
        path = np.array([np.interp(t, theirs.t, theirs.poses[:, k]) for k in (0, 2)]).T
        print(
            f"  N = {n:3d}: MoorDyn RK4 at {dt:g} s {theirs_s:7.3f} s "
            f"({args.duration / theirs_s:5.2f}x real time)"
        )
        for rtol, atol in TOLERANCES:
            ours_s, ours = _median(
                lambda n=n, rtol=rtol, atol=atol: robot.simulate(
                    t,
                    np.tile(lengths, (len(t), 1)),
                    initial=pose + kick,
                    segments=n,
                    rtol=rtol,
                    atol=atol,
                ),
                args.repeats,
            )
            gap = np.max(np.abs(ours.poses[:, [0, 2]] - path), axis=0) / np.ptp(path, axis=0)
            print(
                f"    fastcable at rtol {rtol:g}, atol {atol:g}: {ours_s:7.3f} s "
                f"({args.duration / ours_s:6.1f}x real time, {ours.steps} steps); "
                f"ratio to MoorDyn {theirs_s / ours_s:5.1f}; paths apart by "
                f"{100 * gap[0]:.2f}% (x), {100 * gap[1]:.2f}% (z) of the motion"
            )
    held = np.tile(lengths, (len(t), 1))
    exact = robot.simulate(t, held, "catenary", initial=pose + kick, rtol=1e-10, atol=1e-13)
    motion = np.ptp(exact.poses[:, [0, 2]], axis=0)
    print("  quasi-static catenary cables, against a run at rtol 1e-10:")
    times = {}
    for name, kw in QUASI_STATIC:
        quasi_s, quasi = _median(
            lambda kw=kw: robot.simulate(t, held, "catenary", initial=pose + kick, **kw),
            args.repeats,
        )
        times[name] = quasi_s
        off = np.max(np.abs(quasi.poses[:, [0, 2]] - exact.poses[:, [0, 2]]), axis=0) / motion
        print(
            f"    {name:34s} {quasi_s * 1e3:6.2f} ms ({args.duration / quasi_s:6,.0f}x real time, "
            f"{quasi.steps:3d} steps); off by {100 * off[0]:.2f}% (x), {100 * off[1]:.2f}% (z) "
            f"of the motion; {times[QUASI_STATIC[0][0]] / quasi_s:4.2f}x the implicit default"
        )
    _controller_in_the_loop(robot, t, lengths, pose + kick, args.repeats)
    one, _ = _median(lambda: robot.modes(pose, segments=40, n=12), 20)
    print(f"modes, 40 segments, 12 modes, one pose: {one * 1e3:.2f} ms")
    rng = np.random.default_rng(0)
    q = np.tile(pose, (10_000, 1))
    q[:, :2] += rng.uniform(-1.5, 1.5, (10_000, 2))
    q[:, 2] += rng.uniform(-0.5, 0.5, 10_000)
    batch, _ = _median(lambda: robot.modes(q, segments=40, n=12), 1)
    print(f"modes, 40 segments, 12 modes, 10^4 poses on every core: {batch:.1f} s")
    quasi, _ = _median(lambda: robot.modes(q, "catenary", n=6), 3)
    print(f"quasi-static catenary modes, 10^4 poses on every core: {quasi * 1e3:.0f} ms")


if __name__ == "__main__":
    main()

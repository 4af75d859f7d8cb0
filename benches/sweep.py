"""Sweep: IK and FK over a pose grid far wider than the FAST workspace.

Every pose of a grid over |x|, |y| <= 10 m, 2 <= z <= 16 m and tilts
|alpha|, |beta|, |gamma| <= ``--tilt-deg`` (``--n-per-axis`` points per axis,
ends included, so n^6 poses), plus ``--n-random`` uniform random poses of the
same box (``--seed``), goes through the inverse kinematics with
``on_error="mask"`` for each cable model. Every row must come back either
solved or refused with a documented status (``fastcable.STATUS``). Solved
rows are checked (the platform's net wrench at the pose with those lengths
is zero) and go through the forward kinematics from the default guess
(``on_error="mask"``): each must round-trip to the pose (1e-9 m, 1e-9 rad)
or be refused with a documented status. A converged FK answer that is not
the pose is a *wrong answer*; the script says whether it is at least another
equilibrium. FK refusals after a successful IK are listed: the IK said the
pose is feasible.

    python benches/sweep.py                               # 7^6 grid + 100k random
    python benches/sweep.py --n-per-axis 5 --n-random 0   # grid only
    python benches/sweep.py --tilt-deg 10 --cable line

Exit status 1 if any wrong answer or undocumented status was seen.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass, field

import fastcable as fc
import numpy as np
import numpy.typing as npt

Float = npt.NDArray[np.float64]

#: Round-trip tolerances of FK(IK(q)) against q.
POS_TOL = 1e-9  # m
ANG_TOL = 1e-9  # rad
#: Relative tolerance of the net wrench at a solution, against the platform's
#: weight plus the sum of the cable tensions (N; moments also per metre).
WRENCH_RTOL = 1e-7

BOX = {"x": (-10.0, 10.0), "y": (-10.0, 10.0), "z": (2.0, 16.0)}
STATUS_COLUMNS = {
    0: "solved",
    3: "slack",
    4: "singular",
    2: "not-conv",
    1: "invalid",
    5: "other",
}


def sample_poses(n_per_axis: int, tilt_deg: float, n_random: int = 0, seed: int = 0) -> Float:
    """Grid (n^6 poses, ends included) plus ``n_random`` uniform poses of the box, (N, 6)."""
    t = np.deg2rad(tilt_deg)
    lo = np.array([BOX["x"][0], BOX["y"][0], BOX["z"][0], -t, -t, -t])
    hi = np.array([BOX["x"][1], BOX["y"][1], BOX["z"][1], t, t, t])
    parts = []
    if n_per_axis > 0:
        axes = [
            np.linspace(a, b, n_per_axis) if n_per_axis > 1 else np.array([(a + b) / 2])
            for a, b in zip(lo, hi, strict=True)
        ]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 6)
        parts.append(grid)
    if n_random > 0:
        rng = np.random.default_rng(seed)
        parts.append(lo + (hi - lo) * rng.random((n_random, 6)))
    if not parts:
        return np.zeros((0, 6))
    return np.ascontiguousarray(np.concatenate(parts))


def wrench_ok(
    robot: fc.Manipulator, q: Float, lengths: Float, cable: str, tension: Float
) -> np.ndarray:
    """Rows where the net wrench of cables ``lengths`` plus weight at ``q`` is zero."""
    if len(q) == 0:
        return np.zeros(0, bool)
    w = robot.wrench(q, lengths, cable)
    scale = robot.weight + tension.sum(axis=1)
    arm = 1.0 + float(np.max(np.linalg.norm(robot.platform_points, axis=1)))
    f_ok = np.max(np.abs(w[:, :3]), axis=1) <= WRENCH_RTOL * scale
    m_ok = np.max(np.abs(w[:, 3:]), axis=1) <= WRENCH_RTOL * scale * arm
    return np.asarray(f_ok & m_ok)


def round_trip_error(fk_poses: Float, q: Float) -> tuple[Float, Float]:
    """Largest position (m) and angle (rad, wrapped) difference per row."""
    dp = np.max(np.abs(fk_poses[:, :3] - q[:, :3]), axis=1)
    da = np.angle(np.exp(1j * (fk_poses[:, 3:] - q[:, 3:])))
    return dp, np.max(np.abs(da), axis=1)


@dataclass
class SweepResult:
    """Counts and notable rows of one cable model's sweep."""

    cable: str
    n: int
    ik_counts: dict[int, int]
    fk_counts: dict[int, int]
    ik_wrong: int = 0  # IK "solved" but the wrench is not zero: a wrong answer
    fk_round_trip: int = 0  # FK converged to the pose
    fk_elsewhere_equilibrium: int = 0  # FK converged to another equilibrium: wrong answer
    fk_elsewhere_not_equilibrium: int = 0  # FK converged to a non-equilibrium: wrong answer
    undocumented: int = 0  # a status outside fastcable.STATUS
    max_pos_err: float = 0.0
    max_ang_err: float = 0.0
    ik_seconds: float = 0.0
    fk_seconds: float = 0.0
    fk_failures: list[tuple[Float, int, int, float]] = field(default_factory=list)
    wrong: list[tuple[str, Float, Float]] = field(default_factory=list)
    ik_not_converged: list[Float] = field(default_factory=list)

    @property
    def wrong_answers(self) -> int:
        return self.ik_wrong + self.fk_elsewhere_equilibrium + self.fk_elsewhere_not_equilibrium


def _count(status: npt.NDArray[np.int8]) -> dict[int, int]:
    values, counts = np.unique(status.astype(np.int64), return_counts=True)
    return {int(v): int(c) for v, c in zip(values, counts, strict=True)}


def _merge(a: dict[int, int], b: dict[int, int]) -> dict[int, int]:
    return {k: a.get(k, 0) + b.get(k, 0) for k in set(a) | set(b)}


def sweep(
    robot: fc.Manipulator,
    q: Float,
    cable: str,
    *,
    chunk: int = 100_000,
    keep: int = 50,
) -> SweepResult:
    """IK then FK of every pose of ``q`` (N, 6) with ``cable``; see the module docstring."""
    res = SweepResult(cable=cable, n=len(q), ik_counts={}, fk_counts={})
    for start in range(0, len(q), chunk):
        qc = q[start : start + chunk]
        t0 = time.perf_counter()
        ik = robot.ik(qc, cable, on_error="mask")
        res.ik_seconds += time.perf_counter() - t0
        res.ik_counts = _merge(res.ik_counts, _count(ik.status))
        res.undocumented += int(np.sum(~np.isin(ik.status, list(fc.STATUS))))
        nc = np.flatnonzero(ik.status == 2)
        res.ik_not_converged.extend(qc[i] for i in nc[: max(0, keep - len(res.ik_not_converged))])
        ok = ik.status == 0
        q_ok, l_ok, t_ok = qc[ok], ik.lengths[ok], ik.tension[ok]
        good_ik = wrench_ok(robot, q_ok, l_ok, cable, t_ok)
        res.ik_wrong += int(np.sum(~good_ik))
        for i in np.flatnonzero(~good_ik)[:keep]:
            res.wrong.append(("IK wrench", q_ok[i], l_ok[i]))
        if len(q_ok) == 0:
            continue
        t0 = time.perf_counter()
        fk = robot.fk(l_ok, cable, on_error="mask")
        res.fk_seconds += time.perf_counter() - t0
        res.fk_counts = _merge(res.fk_counts, _count(fk.status))
        res.undocumented += int(np.sum(~np.isin(fk.status, list(fc.STATUS))))
        conv = fk.status == 0
        dp, da = round_trip_error(fk.poses, q_ok)
        back = conv & (dp <= POS_TOL) & (da <= ANG_TOL)
        res.fk_round_trip += int(np.sum(back))
        if np.any(back):
            res.max_pos_err = max(res.max_pos_err, float(np.max(dp[back])))
            res.max_ang_err = max(res.max_ang_err, float(np.max(da[back])))
        elsewhere = np.flatnonzero(conv & ~back)
        if len(elsewhere):
            eq = wrench_ok(
                robot,
                fk.poses[elsewhere],
                l_ok[elsewhere],
                cable,
                np.hypot(fk.H[elsewhere], fk.V_A[elsewhere]),
            )
            res.fk_elsewhere_equilibrium += int(np.sum(eq))
            res.fk_elsewhere_not_equilibrium += int(np.sum(~eq))
            for i in elsewhere[:keep]:
                res.wrong.append(("FK elsewhere", q_ok[i], fk.poses[i]))
        for i in np.flatnonzero(~conv):
            if len(res.fk_failures) >= keep:
                break
            res.fk_failures.append(
                (q_ok[i], int(fk.status[i]), int(fk.iterations[i]), float(fk.residual[i]))
            )
    return res


def format_table(results: Iterable[SweepResult]) -> str:
    """The counts table: one IK and one FK line per cable model."""
    cols = list(STATUS_COLUMNS.values())
    head = f"{'cable':<9} {'stage':<3} {'rows':>9} " + " ".join(f"{c:>9}" for c in cols)
    head += f" {'round-trip':>10} {'wrong':>6}"
    lines = [head, "-" * len(head)]
    for r in results:
        for stage, counts, n in (
            ("IK", r.ik_counts, r.n),
            ("FK", r.fk_counts, r.ik_counts.get(0, 0)),
        ):
            cells = " ".join(f"{counts.get(code, 0):>9}" for code in STATUS_COLUMNS)
            if stage == "IK":
                extra = f" {'':>10} {r.ik_wrong:>6}"
            else:
                extra = f" {r.fk_round_trip:>10} "
                extra += f"{r.fk_elsewhere_equilibrium + r.fk_elsewhere_not_equilibrium:>6}"
            lines.append(f"{r.cable:<9} {stage:<3} {n:>9} {cells}{extra}")
    return "\n".join(lines)


def format_details(r: SweepResult, limit: int = 20) -> str:
    """Timings, worst round-trip errors and the notable rows of one model."""
    out = [
        f"[{r.cable}] IK {r.ik_seconds:.2f} s, FK {r.fk_seconds:.2f} s; "
        f"round trip max |dp| = {r.max_pos_err:.3g} m, max |da| = {r.max_ang_err:.3g} rad; "
        f"undocumented statuses: {r.undocumented}"
    ]
    if r.fk_elsewhere_equilibrium or r.fk_elsewhere_not_equilibrium:
        out.append(
            f"  FK converged away from the pose: {r.fk_elsewhere_equilibrium} at another "
            f"equilibrium, {r.fk_elsewhere_not_equilibrium} not at an equilibrium"
        )
    for kind, a, b in r.wrong[:limit]:
        out.append(
            f"  WRONG {kind}: q = {np.array2string(a, precision=6)} -> {np.array2string(b, precision=9)}"
        )
    if r.fk_failures:
        n_fail = sum(v for k, v in r.fk_counts.items() if k != 0)
        out.append(f"  FK refused {n_fail} poses the IK solved (first {min(limit, n_fail)}):")
        for qf, st, its, resid in r.fk_failures[:limit]:
            out.append(
                f"    q = {np.array2string(qf, precision=4, separator=', ')}  "
                f"{fc.STATUS.get(st, st)}, {its} iterations, residual {resid:.3g}"
            )
    if r.ik_not_converged:
        n_nc = r.ik_counts.get(2, 0)
        out.append(f"  IK did not converge at {n_nc} poses (first {min(limit, n_nc)}):")
        for qn in r.ik_not_converged[:limit]:
            out.append(f"    q = {np.array2string(qn, precision=4, separator=', ')}")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--n-per-axis", type=int, default=7, help="grid points per axis (n^6 poses)")
    p.add_argument(
        "--tilt-deg", type=float, default=30.0, help="bound on |alpha|, |beta|, |gamma| (deg)"
    )
    p.add_argument("--n-random", type=int, default=100_000, help="extra uniform random poses")
    p.add_argument("--seed", type=int, default=0, help="seed of the random poses")
    p.add_argument("--cable", choices=["catenary", "line", "both"], default="both")
    p.add_argument("--limit", type=int, default=20, help="notable rows listed per model")
    args = p.parse_args(argv)
    if args.n_per_axis < 0 or args.n_random < 0 or not 0 <= args.tilt_deg < 90:
        p.error("need n-per-axis >= 0, n-random >= 0, 0 <= tilt-deg < 90")

    robot = fc.fast_model()
    q = sample_poses(args.n_per_axis, args.tilt_deg, args.n_random, args.seed)
    cables = ["catenary", "line"] if args.cable == "both" else [args.cable]
    print(
        f"fastcable {fc.__version__}: {len(q)} poses ({args.n_per_axis}^6 grid + "
        f"{args.n_random} random, seed {args.seed}); |x|, |y| <= 10 m, z 2-16 m, "
        f"tilts <= {args.tilt_deg:g} deg"
    )
    results = []
    for cable in cables:
        results.append(sweep(robot, q, cable, keep=max(args.limit, 1)))
    print(format_table(results))
    for r in results:
        print(format_details(r, args.limit))
    bad = sum(r.wrong_answers + r.undocumented for r in results)
    print("no wrong answers" if bad == 0 else f"{bad} WRONG ANSWERS OR UNDOCUMENTED STATUSES")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

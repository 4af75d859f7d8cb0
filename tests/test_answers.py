"""An answer at every pose: IK solves, or refuses with its physical reason.

The sweep is FAST 40 m's wide box (|x|, |y| <= 6 m, z 3-15 m, tilts <= 0.2
rad), far outside its workspace, where many poses need a slack cable. A
refusal there must be a certificate, not a solver that ran out of
iterations: the refused rows where the line model still holds the pose are
checked against an independent scipy solve of the same 18 equations.
"""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest
import reference as ref
from robots import heavy_ring
from scipy.optimize import root


def _wide_box(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = np.zeros((n, 6))
    q[:, :2] = rng.uniform(-6.0, 6.0, (n, 2))
    q[:, 2] = rng.uniform(3.0, 15.0, n)
    q[:, 3:] = rng.uniform(-0.2, 0.2, (n, 3))
    return q


@pytest.fixture(scope="module")
def sweep(robot: fc.Manipulator) -> tuple[np.ndarray, fc.IkResult, fc.IkResult]:
    q = _wide_box(40_000, 23)
    return q, robot.ik(q, on_error="mask"), robot.ik(q, "line", on_error="mask")


def test_catenary_ik_answers_every_pose_of_a_wide_sweep(robot, sweep):
    q, cat, _ = sweep
    # Solved or slack: nothing else in this box (no row runs out of iterations).
    assert set(np.unique(cat.status).tolist()) <= {0, 3}
    solved = cat.status == 0
    assert 0.2 * len(q) < solved.sum() < 0.5 * len(q)
    net = robot.wrench(q[solved], cat.lengths[solved])
    assert np.abs(net[:, :3]).max() <= 1e-6 * robot.weight


def _physical_roots(robot: fc.Manipulator, q: np.ndarray, line_tension: np.ndarray) -> list[dict]:
    """Every root of the catenary IK's 18 equations scipy finds from a spread
    of starts (the line solution with its tensions floored at 0.1% to 100% of
    the weight a cable, its weakest cable 1 to 3 times longer), kept where
    every H is positive and no cable dips below the ground."""
    anchors, attachments, ea = robot.anchors, robot.attachments, robot.ea
    prob, chord = ref._catenary_problem(
        anchors,
        attachments,
        q,
        robot.mass,
        robot.gravity,
        ea,
        robot.w,
        np.full(6, -np.inf),
        np.full(6, np.inf),
        None,
    )
    weakest = int(np.argmin(line_tension / (robot.w * chord)))
    roots = []
    for floor in (1e-3, 1e-2, 1e-1, 1.0):
        for stretch in (1.0, 1.5, 3.0):
            y0 = ref._line_seed(prob, np.maximum(line_tension, floor * prob.force_scale), chord)
            y0[weakest] *= stretch
            sol = root(prob.eq, y0, jac=True, method="hybr", tol=1e-14)
            if not np.all(np.isfinite(sol.x)) or np.linalg.norm(prob.eq(sol.x)[0]) > 1e-9:
                continue
            x = prob.result(sol.x)
            if np.any(x["H"] <= 0.0):
                continue
            # The lowest point of a cable that leaves A downwards (V_A < 0).
            s = np.where(x["V_A"] < 0.0, -x["V_A"] / robot.w, 0.0)
            _, dip = ref.catenary_shape(x["H"], x["V_A"], np.maximum(s, 1e-300), ea, robot.w)
            low = ref.platform_points(anchors, attachments, q)[:, 2] + np.where(s > 0, dip, 0.0)
            if np.all(low >= robot.ground):
                roots.append(x)
    return roots


def test_slack_where_the_line_model_holds_is_confirmed_independently(robot, sweep):
    q, cat, line = sweep
    # Refused rows the line model holds with positive tensions: the
    # catenary's weight decides, and the continuation's fold refuses them.
    rows = np.flatnonzero((cat.status == 3) & (line.status == 0))
    assert len(rows) > 20
    for i in rows[:: max(1, len(rows) // 12)][:12]:
        roots = _physical_roots(robot, q[i], line.tension[i])
        assert roots == [], (i, q[i].tolist(), [r["lengths"].tolist() for r in roots])
    # The same search finds the answer where IK solves a pose whose weakest
    # line tension is as small for its cable's weight.
    line_ratio = (line.tension / (robot.w * line.chord)).min(axis=1)
    near = np.flatnonzero((cat.status == 0) & (line.status == 0) & (line_ratio < 0.2))
    assert len(near) > 12
    for i in near[:: max(1, len(near) // 6)][:6]:
        roots = _physical_roots(robot, q[i], line.tension[i])
        assert any(np.allclose(r["lengths"], cat.lengths[i], rtol=1e-8) for r in roots), i


@pytest.mark.parametrize(
    ("m", "offset", "dz", "mass"),
    [(8, 0.3, 0.0, 213.0), (8, 0.15, 0.1, 213.0), (12, 0.15, 0.1, 320.0)],
)
def test_catenary_margin_steps_keep_every_length_positive(m, offset, dz, mass):
    """Far outside the workspace the margin's SLP widens its trust region to
    find a feasible step; no step may drive a length through zero (which
    a cable solve then refused as invalid input, status 1, at valid poses)."""
    robot = heavy_ring(m, offset, dz, mass)
    rng = np.random.default_rng(m)
    q = np.zeros((4000, 6))
    q[:, :3] = rng.uniform(-3.0, 3.0, (4000, 3))
    q[:, 2] += 9.0
    q[:, 3:] = rng.uniform(-0.05, 0.05, (4000, 3))
    if (m, offset, dz) == (8, 0.15, 0.1):
        # Poses where a step did (found by a sweep of 2e4 poses).
        q[:3] = [
            [1.92923134, -2.41782302, 7.73869648, 0.04372345, 0.02199097, 0.04975136],
            [1.79998406, 2.84349958, 8.17174753, -0.02058629, -0.02720551, 0.04454618],
            [0.62520017, 2.87944109, 8.0396883, -0.03619709, 0.01414073, 0.04265761],
        ]
    ws = robot.wrench_feasible(q, "catenary", on_error="mask")
    assert not np.any(ws.status == 1)
    assert set(np.unique(ws.status).tolist()) <= {0, 2}


def test_fk_from_the_default_start_reaches_every_pose_ik_solved(robot):
    """FK with no guess returns every pose whose lengths IK gave, near the
    workspace's edge too: where neither the line model's seed nor the home
    pose is within the coupled Newton's reach, a continuation in the lengths
    from the home pose's takes it there."""
    rng = np.random.default_rng(1)
    q = np.zeros((2000, 6))
    q[:, :2] = rng.uniform(-3.0, 3.0, (2000, 2))
    q[:, 2] = rng.uniform(5.0, 12.0, 2000)
    q[:, 3:] = rng.uniform(-0.05, 0.05, (2000, 3))
    # A pose of this sweep (cable 1 at 64 N) that neither start reached.
    q[0] = [-2.98080278, 2.57064309, 5.67563256, -0.04153314, -0.02563156, 0.02868348]
    ik = robot.ik(q, on_error="mask")
    solved = ik.status == 0
    assert solved[0] and solved.sum() > 1900
    fk = robot.fk(ik.lengths[solved], on_error="mask")
    assert np.all(fk.status == 0)
    np.testing.assert_allclose(fk.poses, q[solved], rtol=0, atol=1e-9)

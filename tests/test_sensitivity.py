"""Parameter sensitivity and Monte Carlo: the first-order pose error against
implicit differentiation of the tests' own scipy IK, and the sampled
distribution against the first-order propagation."""

from __future__ import annotations

import json

import fastcable as fc
import numpy as np
import pytest
from fastcable.paper.compensation import PAPER, commanded_lengths, pose_errors
from fastcable.uncertainty import UNCERTAINTY, monte_carlo, perturbed, sensitivity
from reference import catenary_ik_square
from scipy.spatial.transform import Rotation


def reference_lengths(robot: fc.Manipulator, q, changes=None) -> np.ndarray:
    """The scipy catenary IK of the robot with ``changes`` (relative mass/w/EA, anchor moves)."""
    c = changes or {}
    return catenary_ik_square(
        robot.towers + c.get("anchors", 0.0),
        robot.attachments,
        q,
        robot.mass * (1 + c.get("mass", 0.0)),
        robot.gravity,
        robot.ea * (1 + c.get("ea", 0.0)),
        robot.w * (1 + c.get("w", 0.0)),
    )["lengths"]


def test_first_order_error_is_the_implicit_derivative_of_an_independent_ik() -> None:
    """At fixed commands L, IK_p(q(p)) = L - offsets: dq/dp = -(dIK/dq)^-1 dIK/dp, both
    derivatives by central differences of the scipy IK of tests/reference.py."""
    robot = fc.fast_model()
    q = np.array([0.8, -0.5, 8.9, 0.02, -0.03, 0.01])
    sens = sensitivity(robot, q[None, :], ["mass", "w", "ea", "anchors", "length_offsets"])
    h = 1e-5
    dik_dq = np.column_stack(
        [
            (reference_lengths(robot, q + h * e) - reference_lengths(robot, q - h * e)) / (2 * h)
            for e in np.eye(6)
        ]
    )
    anchor = np.zeros((6, 3))
    anchor[2, 1] = 1.0
    cases = {
        # label: (d IK / d parameter per its SI unit)
        "mass": lambda s: {"mass": s / robot.mass},
        "w": lambda s: {"w": s / robot.w[0]},
        "ea": lambda s: {"ea": s / robot.ea[0]},
        "anchors[2].y": lambda s: {"anchors": s * anchor},
    }
    for label, change in cases.items():
        step = {"mass": 0.1, "w": 1e-3, "ea": 1e3, "anchors[2].y": 1e-4}[label]
        dik_dp = (
            reference_lengths(robot, q, change(step)) - reference_lengths(robot, q, change(-step))
        ) / (2 * step)
        want = -np.linalg.solve(dik_dq, dik_dp)
        got = sens.jacobian[0, :, sens.labels.index(label)]
        check(q, want, got, label)
    # a winch paying out more: IK(q) = L + offset
    for i in (0, 4):
        want = np.linalg.solve(dik_dq, np.eye(6)[i])
        check(q, want, sens.jacobian[0, :, sens.labels.index(f"length_offsets[{i}]")], "offset")


#: The reference's own error: its central differences of a smooth IK (relative
#: steps near 1e-5) and the scipy solves' tolerance.
RTOL = 1e-7


def check(q: np.ndarray, euler_rate: np.ndarray, got: np.ndarray, label: str) -> None:
    """``got`` (position, rotation vector per unit) against a pose derivative in Euler
    angles, to :data:`RTOL`."""
    np.testing.assert_allclose(got[:3], euler_rate[:3], rtol=RTOL, atol=1e-9, err_msg=label)
    h = 1e-6
    r = [Rotation.from_euler("ZYX", (q + s * h * euler_rate)[5:2:-1]) for s in (1, -1)]
    rotvec = (r[1].inv() * r[0]).as_rotvec() / (2 * h)
    np.testing.assert_allclose(got[3:], rotvec, rtol=RTOL, atol=1e-9, err_msg=label)


def test_monte_carlo_spread_is_the_first_order_propagation() -> None:
    """With uncertainties small enough for the first order, the sampled mean
    squared position error is trace(J diag(u^2) J^T) averaged over the poses."""
    robot = fc.fast_model()
    q = fc.DEFAULT_WORKSPACE.sample(12, np.random.default_rng(4))
    small = {k: 0.1 * v for k, v in UNCERTAINTY.items()}
    sens = sensitivity(robot, q, uncertainty=small)
    mc = monte_carlo(robot, q, samples=400, seed=9, uncertainty=small)
    assert mc.failed == {"exact": 0}
    sampled = float(np.sqrt(np.mean(mc.position_mm["exact"] ** 2)))
    assert sampled == pytest.approx(sens.predicted_rms_mm(), rel=0.1)
    # twice the uncertainty, twice the error (first order)
    twice = monte_carlo(
        robot, q, samples=400, seed=9, uncertainty={k: 2 * v for k, v in small.items()}
    )
    ratio = np.sqrt(np.mean(twice.position_mm["exact"] ** 2)) / sampled
    assert ratio == pytest.approx(2.0, rel=0.02)
    # per-parameter contributions add up to the whole, in squares
    total = np.sqrt(sum(p**2 for p, _ in sens.by_parameter().values()))
    assert total == pytest.approx(sens.predicted_rms_mm(), rel=1e-9)


def test_without_uncertainty_the_errors_are_the_commands_own() -> None:
    """No parameter error: the exact model's commands land on the targets; the
    compensated line model's errors are those of :func:`pose_errors`."""
    robot = fc.fast_model()
    q = fc.DEFAULT_WORKSPACE.sample(20, np.random.default_rng(2))
    poly = PAPER
    mc = monte_carlo(
        robot,
        q,
        samples=2,
        uncertainty={"w": 0.0},
        commands={"compensated": commanded_lengths(robot, q, poly)},
    )
    assert np.max(mc.position_mm["exact"]) < 1e-6
    want = np.linalg.norm(pose_errors(robot, q, commanded_lengths(robot, q, poly))[:, :3], axis=1)
    np.testing.assert_allclose(mc.position_mm["compensated"][0], want * 1e3, rtol=1e-6)
    assert set(mc.summary()) == {"exact", "compensated"}


def test_perturbed_models_and_bad_input() -> None:
    robot = fc.fast_model()
    q = fc.DEFAULT_WORKSPACE.sample(5, np.random.default_rng(0))
    same, offsets = perturbed(robot, {})
    np.testing.assert_array_equal(same.ik(q).lengths, robot.ik(q).lengths)
    np.testing.assert_array_equal(offsets, np.zeros(6))
    heavier, _ = perturbed(robot, {"mass": 0.1, "w": [0.0, 0.1, 0, 0, 0, 0]})
    assert heavier.mass == pytest.approx(1.1 * robot.mass)
    np.testing.assert_allclose(heavier.w, robot.w * [1, 1.1, 1, 1, 1, 1])
    with pytest.raises(ValueError, match="changes"):
        perturbed(robot, {"stiffness": 0.1})
    with pytest.raises(ValueError, match="params"):
        sensitivity(robot, q, ["cables"])
    with pytest.raises(ValueError, match="uncertainty"):
        sensitivity(robot, q, ["mass"], uncertainty={"mass": -0.1})
    with pytest.raises(ValueError, match="uncertainty"):
        sensitivity(robot, q, ["mass"], uncertainty={"w": 0.1})
    with pytest.raises(ValueError, match="poses"):
        sensitivity(robot, q[:, :3])
    with pytest.raises(ValueError, match="samples"):
        monte_carlo(robot, q, samples=0)
    with pytest.raises(ValueError, match="uncertainty"):
        monte_carlo(robot, q, uncertainty={"ea": np.nan})


def test_the_command_writes_its_report(tmp_path) -> None:
    from fastcable.cli import main

    out = tmp_path / "sens"
    argv = ["sensitivity", "--poses", "12", "--samples", "3", "-o", str(out), "--quiet"]
    assert main(argv) == 0
    res = json.loads((out / "results.json").read_text())
    assert set(res["first_order"]) == set(fc.uncertainty.PARAMETERS)
    assert set(res["monte_carlo"]) == {"exact", "compensated"}
    assert (out / "sensitivity.png").stat().st_size > 10_000
    assert "| anchors | 5 mm |" in (out / "report.md").read_text()
    assert main(["sensitivity", "--samples", "0", "-o", str(out)]) == 2

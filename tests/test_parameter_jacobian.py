"""``Manipulator.parameter_jacobian``: every named view against central
differences of the public FK of perturbed models, for both shipped robots'
kinds of cables (fixed anchors, pulleys), and its error handling."""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest
from fastcable.parameters import general_config
from fastcable.workspace import workspace_from_config


def differences(robot, lengths, poses, name, i, axis, step):
    """d FK / d one parameter by central differences of rebuilt models."""

    def solve(s):
        lens = lengths.copy()
        kw = {}
        if name == "mass":
            kw["mass"] = robot.mass + s
        elif name == "lengths":
            lens[:, i] += s
        elif name in ("w", "ea"):
            v = (robot.w if name == "w" else robot.ea).copy()
            v[i] += s
            kw[name] = v
        else:
            pts = (robot.towers if name == "anchors" else robot.attachments).copy()
            pts[i, axis] += s
            kw[name] = pts
        model = fc.Manipulator.from_dict(general_config(robot, **kw))
        return model.fk(lens, "catenary", guess=poses).poses

    return (solve(step) - solve(-step)) / (2 * step)


@pytest.mark.parametrize("model", ["fast-40m", "fast-500m"])
def test_every_view_matches_differences_of_fk(model) -> None:
    robot = fc.load_model(model)
    rng = np.random.default_rng(4)
    ws = workspace_from_config(robot.config["workspace"]) if "workspace" in robot.config else None
    # poses the cables hold within their limits (at full scale not all of the cap)
    q = (ws or fc.DEFAULT_WORKSPACE).sample(60, rng)
    ik = robot.ik(q, "catenary", on_error="mask")
    q, lengths = q[ik.ok][:5], ik.lengths[ik.ok][:5]
    assert len(q) == 5
    poses = robot.fk(lengths, "catenary", guess=q).poses
    jac = robot.parameter_jacobian(poses, lengths)
    m = robot.n_cables
    assert jac.matrix.shape == (5, 6, 1 + 9 * m)
    cases = [
        ("mass", None, None, 1e-4 * robot.mass, jac.mass),
        ("lengths", 1, None, 1e-4, jac.lengths[:, :, 1]),
        ("w", 2, None, 1e-4 * robot.w[2], jac.w[:, :, 2]),
        ("ea", 3, None, 1e-4 * robot.ea[3], jac.ea[:, :, 3]),
        ("anchors", 4, 2, 1e-4, jac.anchors[:, :, 4, 2]),
        ("attachments", 5, 0, 1e-4, jac.attachments[:, :, 5, 0]),
    ]
    for name, i, axis, step, exact in cases:
        diff = differences(robot, lengths, poses, name, i, axis, step)
        scale = np.max(np.abs(exact))
        assert scale > 0, name
        np.testing.assert_allclose(exact, diff, atol=1e-5 * scale, err_msg=name)


def test_one_pose_and_bad_rows() -> None:
    robot = fc.fast_model()
    q = np.array([0.5, -0.2, 8.9, 0.0, 0.01, 0.0])
    lengths = robot.ik(q).lengths
    one = robot.parameter_jacobian(q, lengths)
    assert one.mass.shape == (6,) and one.anchors.shape == (6, 6, 3)
    many = robot.parameter_jacobian(np.vstack([q, q]), np.vstack([lengths, lengths]))
    np.testing.assert_array_equal(many.matrix[1], one.matrix)
    with pytest.raises(ValueError, match="lengths"):
        robot.parameter_jacobian(q, lengths[:5])
    # a row of negative lengths fails alone
    masked = robot.parameter_jacobian(
        np.vstack([q, q]), np.vstack([lengths, -lengths]), on_error="mask"
    )
    assert np.all(np.isfinite(masked.matrix[0])) and np.all(np.isnan(masked.matrix[1]))

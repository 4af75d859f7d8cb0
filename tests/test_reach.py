"""The wrench-feasible workspace: grid margins, the ray boundary, trajectories."""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest
from fastcable import reach


def limited() -> fc.Manipulator:
    return fc.fast_model(tension_min=300.0, tension_max=1100.0)


def test_grid_margins_are_the_poses_margins() -> None:
    robot = limited()
    x, y, z = np.linspace(-2, 2, 9), np.linspace(-2, 2, 7), np.linspace(8.4, 9.4, 5)
    g = reach.margin_grid(robot, x, y, z, cable="line", orientation=(0.0, 0.02, 0.0))
    assert g.margin.shape == (9, 7, 5)
    i, j, k = 3, 5, 2
    want = robot.wrench_feasible([x[i], y[j], z[k], 0.0, 0.02, 0.0], "line").margin
    assert g.margin[i, j, k] == want
    cell = (x[1] - x[0]) * (y[1] - y[0]) * (z[1] - z[0])
    assert g.volume_m3 == pytest.approx(g.feasible.sum() * cell)
    with pytest.raises(ValueError, match="x"):
        reach.margin_grid(robot, [1.0], y, z)


def test_ray_boundary_agrees_with_a_fine_grid() -> None:
    """Bisection along 400 rays and a grid of 5 cm cells find the same region:
    the ray points sit on the boundary to the bisection's tolerance, and the
    volumes agree to the grid's resolution over the boundary's area."""
    robot = limited()
    centre = np.array([0.0, 0.0, 8.9])
    radius = 2.0  # the region within this ball of the centre
    b = reach.boundary_rays(robot, centre, max_radius=radius, rays=400, cable="line", tol=1e-4)
    cut = b.radii < radius
    assert cut.any() and (~cut).any()  # the ball cuts the region, and the region the ball
    eps = 2e-4
    zeros = np.zeros((cut.sum(), 3))
    dirs, r = b.directions[cut], b.radii[cut]
    just_in = robot.wrench_feasible(np.hstack([centre + (r - eps)[:, None] * dirs, zeros]), "line")
    just_out = robot.wrench_feasible(np.hstack([centre + (r + eps)[:, None] * dirs, zeros]), "line")
    assert just_in.feasible.all() and not just_out.feasible.any()
    h = 0.05
    axes = [np.arange(centre[k] - radius - h, centre[k] + radius + 2 * h, h) for k in range(3)]
    g = reach.margin_grid(robot, *axes, cable="line")
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    in_ball = np.linalg.norm(mesh - centre, axis=-1) <= radius
    grid_volume = np.count_nonzero(g.feasible & in_ball) * h**3
    p, q, s = (b.points[b.triangles[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(q - p, s - p), axis=1).sum()
    # the grid's cells straddle the boundary by up to half a diagonal; the
    # mesh's flat faces cut the curved boundary's chords by about r dtheta^2 / 8
    tolerance = area * (h * np.sqrt(3) / 2 + 0.01)
    assert abs(grid_volume - b.volume_m3) <= tolerance, (grid_volume, b.volume_m3, tolerance)
    # the faces point outward: the volume is positive, and the outward
    # normals of a closed mesh sum to zero
    normals = np.cross(q - p, s - p)
    assert b.volume_m3 > 0 and np.abs(normals.sum(axis=0)).max() < 1e-9 * np.abs(normals).sum()


def test_catenary_boundary_and_orientation_rule() -> None:
    robot = limited()
    rule = lambda p: fc.workspace.lean_orientation(p, tilt_per_radius=np.radians(6.0) / 2.0)  # noqa: E731
    b = reach.boundary_rays(
        robot, [0.0, 0.0, 8.9], max_radius=3.0, rays=64, cable="catenary", orientation=rule
    )
    poses = np.hstack([b.points, rule(b.points)])
    inner = np.hstack([b.points - 1e-3 * b.directions, rule(b.points - 1e-3 * b.directions)])
    assert robot.wrench_feasible(inner, "catenary").feasible[b.radii < 3.0].all()
    assert np.isfinite(robot.wrench_feasible(poses, "catenary").margin[b.radii < 3.0]).any()
    with pytest.raises(ValueError, match="centre"):
        reach.boundary_rays(robot, [0.0, 0.0, 30.0], max_radius=1.0)


def test_trajectory_margin_finds_the_first_infeasible_sample() -> None:
    robot = limited()
    t = np.linspace(0.0, 1.0, 201)
    poses = np.column_stack([4.0 * t, 0 * t, 8.9 + 0 * t, 0 * t, 0 * t, 0 * t])
    margin, first = reach.trajectory_margin(robot, poses, cable="catenary")
    assert first is not None and margin[first] < 0 and np.all(margin[:first] >= 0)
    ok, none = reach.trajectory_margin(robot, poses[:5], cable="catenary")
    assert none is None and ok.shape == (5,)


def test_workspace_report_for_both_models(tmp_path) -> None:
    import json

    from fastcable import cli

    out = tmp_path / "fast"
    assert cli.main(["workspace", "--grid", "15", "-o", str(out), "--quiet"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert set(res["volumes_m3"]) == {"line", "catenary"}
    assert set(res["only_one_feasible_m3"]) == {"line only", "catenary only"}
    assert all(v >= 0 for v in res["volumes_m3"].values())
    assert (out / "margin_horizontal.png").stat().st_size > 0
    assert (out / "margin_vertical.png").stat().st_size > 0
    assert "line" in (out / "report.md").read_text()
    # the eight-cable robot: both cable models too
    out8 = tmp_path / "cogiro"
    assert (
        cli.main(["workspace", "--model", "cogiro", "--grid", "9", "-o", str(out8), "--quiet"]) == 0
    )
    res8 = json.loads((out8 / "results.json").read_text())
    assert set(res8["volumes_m3"]) == {"line", "catenary"}
    assert all(v > 0 for v in res8["volumes_m3"].values())
    # a set of wind loads to hold: a smaller workspace, said in the report
    wind = ["--wrench", "150", "0", "0", "0", "0", "0", "--wrench", "0", "150", "0", "0", "0", "0"]
    out9 = tmp_path / "cogiro-wind"
    args = ["workspace", "--model", "cogiro", "--grid", "9", "-o", str(out9), "--quiet"]
    assert cli.main([*args, *wind]) == 0
    res9 = json.loads((out9 / "results.json").read_text())
    assert len(res9["external_wrenches"]) == 2
    for cable, volume in res9["volumes_m3"].items():
        assert volume < res8["volumes_m3"][cable]
    assert "external wrenches" in (out9 / "report.md").read_text()
    assert cli.main(["workspace", "--grid", "2", "-o", str(out), "--quiet"]) == 2


def test_crown_margin_samples_the_workspace_with_its_lean() -> None:
    # limits that hold part of the crown
    robot = fc.fast_model(tension_min=300.0, tension_max=900.0)
    ws = fc.workspace.DEFAULT_WORKSPACE
    got = reach.crown_margin(robot, n=2000, seed=4, cable="line")
    want = ws.sample(2000, np.random.default_rng(4))
    np.testing.assert_array_equal(got.poses, want)
    np.testing.assert_array_equal(got.margin, robot.wrench_feasible(want, "line").margin)
    assert 0.0 < got.share < 1.0
    assert got.volume_m3 == pytest.approx(got.share * np.pi * ws.radius**2 * ws.thickness)
    # the lean: a rotation about the horizontal tangent, growing with the radius
    from scipy.spatial.transform import Rotation

    a, b, g = got.poses[:, 3], got.poses[:, 4], got.poses[:, 5]
    rotvec = Rotation.from_euler("ZYX", np.column_stack([g, b, a])).as_rotvec()
    r = np.hypot(got.poses[:, 0], got.poses[:, 1])
    np.testing.assert_allclose(np.linalg.norm(rotvec, axis=1), ws.tilt * r / ws.radius, atol=1e-12)
    np.testing.assert_allclose(rotvec[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(
        np.einsum("ij,ij->i", rotvec[:, :2], got.poses[:, :2]), 0.0, atol=1e-12
    )
    with pytest.raises(ValueError, match="n"):
        reach.crown_margin(robot, n=0)

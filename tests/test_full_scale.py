"""The full-scale FAST (``fast-500m``): the model file against its sources,
the paper's study at full scale, and what the study needs there (FK followed
from the exact lengths, tension limits left out, trajectories and the GA's
box scaled to the workspace)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import fastcable as fc
import numpy as np
import pytest
from fastcable import cli
from fastcable.paper.compensation import commanded_lengths, pose_errors
from fastcable.paper.trajectories import workspace_trajectories
from fastcable.workspace import workspace_from_config


@pytest.fixture(scope="module")
def big() -> fc.Manipulator:
    return fc.load_model("fast-500m")


def test_model_file_follows_its_sources(big: fc.Manipulator) -> None:
    # CASPR's FAST: towers every 60 deg from 30 deg on a 300 m circle, 270 m up;
    # the cabin's points on a 6.5 m circle at 60, 180, 300 deg, two cables each
    angles = np.degrees(np.arctan2(big.towers[:, 1], big.towers[:, 0])) % 360
    np.testing.assert_allclose(angles, [30, 90, 150, 210, 270, 330], atol=1e-4)
    np.testing.assert_allclose(np.hypot(big.towers[:, 0], big.towers[:, 1]), 300.0, atol=1e-4)
    np.testing.assert_allclose(big.towers[:, 2], 270.0)
    a = big.attachments
    np.testing.assert_allclose(np.hypot(a[:, 0], a[:, 1]), 6.5, atol=1e-4)
    np.testing.assert_allclose(
        np.degrees(np.arctan2(a[:, 1], a[:, 0])) % 360, [60, 60, 180, 180, 300, 300], atol=1e-3
    )
    assert big.mass == 30091.8
    np.testing.assert_array_equal(big.tension_min, 1.2e5)
    np.testing.assert_array_equal(big.tension_max, 1.2e6)
    # the assumed strand: 60 mm, fill factor 0.77, E = 1.6e11 Pa, steel 7850 kg/m^3
    # with 2% for the lay, grade 1570 MPa at 0.9 spinning efficiency
    area = 0.77 * math.pi * 0.06**2 / 4
    np.testing.assert_allclose(big.ea, 1.6e11 * area, rtol=1e-4)
    np.testing.assert_allclose(big.w, 7850 * area * 1.02 * 9.81, rtol=1e-4)
    assert 0.9 * 1570e6 * area / 1.2e6 >= 2.5
    # the focal surface: radius R - f = 300 (1 - 0.4611) m about (0, 0, 300) m, out to
    # a zenith angle of 40 deg
    ws = workspace_from_config(big.config["workspace"])
    focal = 300.0 * (1 - 0.4611)
    assert ws.crown_radius == pytest.approx(focal, abs=0.05)
    assert ws.bottom == pytest.approx(300.0 - focal, abs=0.05)
    assert ws.radius == pytest.approx(focal * math.sin(math.radians(40)), abs=0.05)


def test_limits_at_full_scale_hold_only_with_the_sag(big: fc.Manipulator) -> None:
    """With CASPR's 120 kN - 1.2 MN the straight cables hold none of the focal
    surface's cap (at the centre the line model's tension is the lower limit), the
    catenary, whose tensions carry the cables' weight too, a good part of it."""
    crown = {c: fc.reach.crown_margin(big, n=1000, cable=c) for c in ("line", "catenary")}
    assert crown["line"].share == 0.0
    assert 0.3 < crown["catenary"].share < 0.9
    free = big.without_limits()
    assert big.has_limits and not free.has_limits
    for c in ("line", "catenary"):
        assert fc.reach.crown_margin(free, n=300, cable=c).share == 1.0


def test_pose_errors_follow_the_equilibrium_from_the_exact_lengths(big: fc.Manipulator) -> None:
    """The line model's lengths are metres off at full scale: FK from the target
    fails, the continuation from the exact lengths reaches an equilibrium of them
    (IK there gives back the commanded lengths)."""
    free = big.without_limits()
    ws = workspace_from_config(big.config["workspace"])
    q = ws.sample(40, np.random.default_rng(2))
    lengths = commanded_lengths(free, q, None)
    direct = free.fk(lengths, "catenary", guess=q, on_error="mask")
    assert np.any(direct.status != 0)  # the case the continuation is for
    reached = q + pose_errors(free, q, lengths)
    assert np.all(np.isfinite(reached))
    back = free.ik(reached, "catenary")
    np.testing.assert_allclose(back.lengths, lengths, rtol=0, atol=1e-7)
    # metres of error: the line model at full scale
    assert np.sqrt(np.mean(np.sum((reached - q)[:, :3] ** 2, axis=1))) > 1.0


def test_trajectories_scale_with_the_workspace() -> None:
    base = fc.DEFAULT_WORKSPACE
    wide = fc.workspace.Workspace(radius=20.0, bottom=8.4, crown_radius=50.0)
    small, large = workspace_trajectories(base), workspace_trajectories(wide)
    for name in ("line", "arc", "circle"):
        assert large[name].speed == pytest.approx(10 * small[name].speed)
    # the circle: ten times the length at ten times the speed, as many samples
    assert len(large["circle"].poses) == len(small["circle"].poses)


def test_the_study_runs_at_full_scale(tmp_path: Path) -> None:
    out = tmp_path / "fast-500m"
    argv = ["reproduce", "--model", "fast-500m", "--quick", "-o", str(out), "--quiet"]
    assert cli.main(argv) == 0
    res = json.loads((out / "results.json").read_text())
    held = res["compensation"]
    line = res["line_model_error"]["rms_mm"]
    assert line > 1000.0  # metres: the line model at full scale
    assert held["least_squares"]["rms_mm"] < 0.1 * line
    assert held["catenary"]["max_mm"] < 1e-6
    report = (out / "report.md").read_text()
    assert "left out of this study" in report and "fastcable workspace --model fast-500m" in report
    assert "weight against the platform's" in report

"""Tests of the paper's study (issue 4): workspace, trajectories, compensation, report, CLI.

The conventions are those of docs/spec.md. Reference values
are computed here independently (geometry by hand, eq. 34 on a hand-worked
example); the study runs once in its ``--quick`` form (seconds).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import fastcable as fc
import fastcable.paper
import numpy as np
import pytest
from fastcable import cli
from fastcable.paper.compensation import (
    COEFFICIENT_NAMES,
    PAPER,
    Polynomial,
    commanded_lengths,
    error_norms,
    fit_ga,
    pose_errors,
)
from fastcable.paper.study import STRATEGIES, StudyResult, run_study
from fastcable.paper.trajectories import (
    arc_trajectory,
    circle_trajectory,
    line_trajectory,
    paper_trajectories,
)
from fastcable.workspace import CROWN_RADIUS, Workspace
from scipy.spatial.transform import Rotation

DEG = math.pi / 180.0


def rotation(poses: np.ndarray) -> Rotation:
    """R = Rz(gamma) Ry(beta) Rx(alpha) of (n, 6) poses."""
    return Rotation.from_euler("ZYX", np.asarray(poses)[:, [5, 4, 3]])


# ---------------------------------------------------------------------------
# workspace
# ---------------------------------------------------------------------------
def test_crown_radius_passes_through_the_arc_end() -> None:
    assert CROWN_RADIUS == pytest.approx((2**2 + 0.3**2) / 0.6)
    ws = Workspace()
    assert ws.crown(0.0) == pytest.approx(8.4)
    assert ws.crown(2.0) == pytest.approx(8.7, abs=1e-12)


def test_workspace_samples_fill_the_crown_uniformly(rng: np.random.Generator) -> None:
    ws = Workspace()
    q = ws.sample(4000, rng)
    assert q.shape == (4000, 6)
    r = np.hypot(q[:, 0], q[:, 1])
    dz = q[:, 2] - (8.4 + CROWN_RADIUS - np.sqrt(CROWN_RADIUS**2 - r**2))
    assert r.max() <= 2.0 + 1e-12
    assert dz.min() >= -1e-12 and dz.max() <= 1.0 + 1e-12
    # uniform in area: half the samples inside r = sqrt(2); uniform in height
    assert np.mean(r < math.sqrt(2.0)) == pytest.approx(0.5, abs=0.03)
    assert np.mean(dz < 0.5) == pytest.approx(0.5, abs=0.03)
    phi = np.arctan2(q[:, 1], q[:, 0])
    assert np.mean(phi > 0) == pytest.approx(0.5, abs=0.03)
    # the same generator state gives the same samples
    assert np.array_equal(
        Workspace().sample(5, np.random.default_rng(1)), ws.sample(5, np.random.default_rng(1))
    )


def test_workspace_orientation_leans_towards_the_axis(rng: np.random.Generator) -> None:
    ws = Workspace()
    q = ws.sample(500, rng)
    r = np.hypot(q[:, 0], q[:, 1])
    phi = np.arctan2(q[:, 1], q[:, 0])
    rv = rotation(q).as_rotvec()
    angle = np.linalg.norm(rv, axis=1)
    np.testing.assert_allclose(angle, 6 * DEG * r / 2.0, atol=1e-12)
    # rotation by -angle about (-sin phi, cos phi, 0) == +angle about (sin phi, -cos phi, 0)
    expected = np.column_stack([np.sin(phi), -np.cos(phi), np.zeros_like(phi)]) * angle[:, None]
    np.testing.assert_allclose(rv, expected, atol=1e-12)
    # the platform's normal tips towards the axis
    normal = rotation(q).apply([0.0, 0.0, 1.0])
    assert np.all(np.sum(normal[:, :2] * q[:, :2], axis=1) <= 1e-15)
    np.testing.assert_allclose(ws.orientation_for(q[:, :3]), q[:, 3:], atol=1e-14)


def test_workspace_orientation_by_hand() -> None:
    ws = Workspace()
    on_x = ws.orientation_for([2.0, 0.0, 8.7])
    np.testing.assert_allclose(on_x, [0.0, -6 * DEG, 0.0], atol=1e-14)
    on_y = ws.orientation_for([0.0, 1.0, 9.0])
    np.testing.assert_allclose(on_y, [3 * DEG, 0.0, 0.0], atol=1e-14)


def test_workspace_is_configurable(rng: np.random.Generator) -> None:
    ws = Workspace(radius=1.0, bottom=9.0, thickness=0.2, tilt=0.0, center=(0.5, 0.0))
    q = ws.sample(300, rng)
    assert np.hypot(q[:, 0] - 0.5, q[:, 1]).max() <= 1.0
    assert q[:, 2].min() >= 9.0 and np.all(q[:, 3:] == 0.0)
    with pytest.raises(ValueError, match="radius"):
        Workspace(radius=-1.0)


# ---------------------------------------------------------------------------
# trajectories
# ---------------------------------------------------------------------------
def _speeds(tr: fastcable.paper.Trajectory) -> np.ndarray:
    return np.linalg.norm(np.diff(tr.poses[:, :3], axis=0), axis=1) / np.diff(tr.times)


def test_line_trajectory() -> None:
    tr = line_trajectory()
    np.testing.assert_allclose(tr.poses[0], [0, 0, 8.4, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(tr.poses[-1], [0, 0, 9.4, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(_speeds(tr), 2.3e-3, rtol=1e-9)
    np.testing.assert_allclose(np.diff(tr.times)[:-1], 0.1, rtol=1e-9)
    assert tr.duration == pytest.approx(1.0 / 2.3e-3)
    assert np.all(tr.poses[:, 3:] == 0.0)


def test_arc_trajectory() -> None:
    tr = arc_trajectory()
    q = tr.poses
    np.testing.assert_allclose(q[0], [0, 0, 8.4, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(q[-1], [2.0, 0, 8.7, 0, -6 * DEG, 0], atol=1e-12)
    # on the cap's meridian in the XZ plane
    centre = np.array([0.0, 0.0, 8.4 + CROWN_RADIUS])
    np.testing.assert_allclose(np.linalg.norm(q[:, :3] - centre, axis=1), CROWN_RADIUS, atol=1e-12)
    assert np.all(q[:, 1] == 0.0)
    # beta in proportion to the arc length, other angles zero
    s = CROWN_RADIUS * np.arcsin(q[:, 0] / CROWN_RADIUS)
    np.testing.assert_allclose(q[:, 4], -6 * DEG * s / s[-1], atol=1e-12)
    assert np.all(q[:, [3, 5]] == 0.0)
    # arc speed 2.5 mm/s (chords of 0.25 mm on a 6.8 m radius: equal to 1e-9)
    np.testing.assert_allclose(_speeds(tr)[:-1], 2.5e-3, rtol=1e-8)


def test_circle_trajectory() -> None:
    tr = circle_trajectory()
    q = tr.poses
    np.testing.assert_allclose(q[0, :3], [2.0, 0, 8.7], atol=1e-15)
    np.testing.assert_allclose(q[-1, :3], [2.0, 0, 8.7], atol=1e-9)
    np.testing.assert_allclose(np.hypot(q[:, 0], q[:, 1]), 2.0, atol=1e-12)
    np.testing.assert_allclose(q[:, 2], 8.7)
    np.testing.assert_allclose(_speeds(tr)[:-1], 6.3e-3, rtol=1e-8)
    assert tr.path_length == pytest.approx(4 * math.pi, rel=1e-6)
    # rotated by -6 deg about the horizontal tangent (-sin phi, cos phi, 0)
    phi = np.arctan2(q[:, 1], q[:, 0])
    tangent = np.column_stack([-np.sin(phi), np.cos(phi), np.zeros_like(phi)])
    np.testing.assert_allclose(rotation(q).as_rotvec(), -6 * DEG * tangent, atol=1e-12)
    assert len(tr) == pytest.approx(10 * 4 * math.pi / 6.3e-3, abs=2)


def test_trajectory_rate() -> None:
    trs = paper_trajectories(rate_hz=2.0)
    assert set(trs) == {"line", "arc", "circle"}
    np.testing.assert_allclose(np.diff(trs["arc"].times)[:-1], 0.5)


# ---------------------------------------------------------------------------
# the compensation polynomial
# ---------------------------------------------------------------------------
def test_paper_polynomial_as_printed_by_hand() -> None:
    # eq. 35 at L = 20 m, h = 10 m, H = 800 N, worked by hand:
    # (8.3721*400 - 3.5328*20 - 9.8747*100 - 7.1498*10) e-6      = 2219.2160e-6
    # (-5.0527e-4*640000 + 0.0894e-2*800 - 3.2483) e-6          = -325.9059e-6
    assert PAPER(20.0, 10.0, 800.0) == pytest.approx(1893.3101e-6, rel=1e-12)
    assert PAPER.as_dict() == {
        "a1": 8.3721,
        "a2": 3.5328,
        "b1": 9.8747,
        "b2": 7.1498,
        "c1": 5.0527,
        "c2": 0.0894,
        "d": 3.2483,
    }


def test_polynomial_is_linear_in_its_coefficients(rng: np.random.Generator) -> None:
    L, h, H = rng.uniform(17, 22, 10), rng.uniform(8, 10, 10), rng.uniform(600, 1000, 10)
    c = rng.normal(size=7) * 100
    poly = Polynomial.from_array(c)
    np.testing.assert_allclose(Polynomial.features(L, h, H) @ c, poly(L, h, H), rtol=1e-12)
    assert tuple(poly.as_dict()) == COEFFICIENT_NAMES
    with pytest.raises(ValueError):
        Polynomial.from_array([1.0, 2.0])


def test_commanded_lengths_and_pose_errors(robot: fc.Manipulator) -> None:
    q = np.array([[0.5, -0.3, 8.8, 0.01, -0.02, 0.0]])
    ik = robot.ik(q, cable="line")
    np.testing.assert_allclose(commanded_lengths(robot, q, None), ik.lengths)
    np.testing.assert_allclose(
        commanded_lengths(robot, q, PAPER), ik.lengths + PAPER(ik.span, ik.height, ik.H)
    )
    e = pose_errors(robot, q, ik.lengths)
    fk = robot.fk(ik.lengths, cable="catenary")
    np.testing.assert_allclose(e, fk.poses - q, atol=1e-12)
    pos, ori = error_norms(e, q)
    assert pos[0] == pytest.approx(np.linalg.norm(e[0, :3]) * 1e3)
    assert 0 < ori[0] < 0.02 * 1e3


def test_ga_is_seeded_and_reproducible(robot: fc.Manipulator) -> None:
    q = Workspace().sample(8, np.random.default_rng(3))
    a = fit_ga(robot, q, seed=5, popsize=5, max_iterations=4)
    b = fit_ga(robot, q, seed=5, popsize=5, max_iterations=4)
    assert a.polynomial == b.polynomial
    assert a.iterations == 4 and a.nfev > 4 * 35 * 8


# ---------------------------------------------------------------------------
# the study (quick)
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def study() -> StudyResult:
    return run_study(quick=True, seed=0, progress=False)


def test_ga_meets_its_constraint_on_its_fit_set(study: StudyResult) -> None:
    ga = study.fits["ga"]
    robot, q = study.robot, study.fit_poses
    # recomputed here: FK of the commanded lengths at every fit pose
    e = pose_errors(robot, q, commanded_lengths(robot, q, ga.polynomial))
    norms = np.linalg.norm(e[:, :3], axis=1) * 1e3
    assert norms.max() <= 1.0
    assert norms.max() == pytest.approx(ga.max_mm, rel=1e-6)
    assert math.sqrt(np.mean(norms**2)) == pytest.approx(ga.rms_mm, rel=1e-6)
    assert ga.feasible
    assert study.validation["ga"].summary()["rms_mm"] <= 0.79


def test_least_squares_beats_ga(study: StudyResult) -> None:
    ls, ga = study.fits["least_squares"], study.fits["ga"]
    assert ls.rms_mm <= ga.rms_mm  # on the fit set both minimise
    v_ls = study.validation["least_squares"].summary()
    v_ga = study.validation["ga"].summary()
    assert v_ls["rms_mm"] < v_ga["rms_mm"]
    assert v_ls["rms_mm"] <= 0.1 and v_ls["max_mm"] <= 0.25


def test_line_model_error_and_paper_coefficients(study: StudyResult) -> None:
    line = study.validation["line"].summary()
    assert 15.0 < line["rms_mm"] < 30.0  # the sag costs about 2 cm
    assert study.validation["paper"].summary()["rms_mm"] < line["rms_mm"]


def test_exact_catenary_strategy_has_no_trajectory_error(study: StudyResult) -> None:
    for name, tr in study.trajectories.items():
        assert set(tr.errors) == set(STRATEGIES)
        cat = tr.errors["catenary"]
        assert cat.n_failed == 0, name
        assert np.max(cat.position_mm) < 1e-6, name
        assert np.max(cat.orientation_mrad) < 1e-6, name
        assert tr.errors["least_squares"].summary()["rms_mm"] <= 0.2, name


# ---------------------------------------------------------------------------
# fastcable reproduce --quick
# ---------------------------------------------------------------------------
FIGURES = (
    "line_model_error.png",
    "compensation.png",
    "convergence.png",
    "trajectory_line.png",
    "trajectory_arc.png",
    "trajectory_circle.png",
    "cable_profiles.png",
)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 0
    return out


def _strict_json(path: Path) -> Any:
    def refuse(name: str) -> None:
        raise ValueError(f"non-finite number {name} in {path}")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=refuse)


def test_reproduce_writes_the_report(report_dir: Path) -> None:
    for f in ("report.md", "results.json", *FIGURES):
        assert (report_dir / f).is_file(), f
        assert (report_dir / f).stat().st_size > 1000, f
    for f in FIGURES:
        assert (report_dir / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (report_dir / "report.md").read_text(encoding="utf-8")
    for f in FIGURES:
        assert f"]({f})" in md, f  # every figure inline
    for s in ("0.78841", "1.001", "0.929", "1.703", "a1", "Run time", "Workspace"):
        assert s in md


def test_results_json_has_the_required_keys(report_dir: Path) -> None:
    res = _strict_json(report_dir / "results.json")
    assert {"line_model_error", "compensation", "trajectories", "seconds"} <= set(res)
    assert {"rms_mm", "max_mm", "n"} <= set(res["line_model_error"])
    assert isinstance(res["seconds"], float) and res["seconds"] > 0
    for name in ("paper", "ga", "least_squares"):
        entry = res["compensation"][name]
        assert {"coefficients", "rms_mm", "max_mm"} <= set(entry)
        assert list(entry["coefficients"]) == list(COEFFICIENT_NAMES)
    assert res["compensation"]["paper"]["coefficients"] == PAPER.as_dict()
    assert set(res["trajectories"]) == {"line", "arc", "circle"}
    for name, tr in res["trajectories"].items():
        assert isinstance(tr["points"], int) and tr["points"] > 10, name
        for s in ("line", "paper", "ga", "least_squares", "catenary"):
            assert {"rms_mm", "max_mm", "rms_mrad"} <= set(tr[s]), (name, s)
            assert all(isinstance(tr[s][k], float) for k in ("rms_mm", "max_mm", "rms_mrad"))
        assert tr["catenary"]["max_mm"] < 1e-6
    ga = res["compensation"]["ga"]["fit_set"]
    assert ga["constraint_met"] and ga["max_mm"] <= 1.0
    assert res["compensation"]["least_squares"]["rms_mm"] < res["compensation"]["ga"]["rms_mm"]


# ---------------------------------------------------------------------------
# fastcable ik / fk
# ---------------------------------------------------------------------------
def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    rc = cli.main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_cli_ik_fk_one_pose(robot: fc.Manipulator, capsys: pytest.CaptureFixture[str]) -> None:
    pose = [0.3, -0.2, 8.9, 0.01, -0.03, 0.02]
    rc, out, _ = _run(capsys, "ik", *map(str, pose))
    assert rc == 0
    (rec,) = json.loads(out)
    np.testing.assert_allclose(rec["l"], robot.ik(pose).lengths, rtol=1e-14)
    np.testing.assert_allclose([rec[k] for k in ("x", "y", "z", "alpha", "beta", "gamma")], pose)
    rc, out, _ = _run(capsys, "fk", *map(repr, rec["l"]))
    assert rc == 0
    (back,) = json.loads(out)
    assert back["converged"] is True
    got = [back[k] for k in ("x", "y", "z", "alpha", "beta", "gamma")]
    np.testing.assert_allclose(got, pose, atol=1e-9)
    # degrees in and out, and the line model
    rc, out, _ = _run(capsys, "ik", "2", "0", "8.7", "0", "-6", "0", "--deg", "--cable", "line")
    (rec,) = json.loads(out)
    assert rec["beta"] == pytest.approx(-6.0)
    want = robot.ik([2, 0, 8.7, 0, -6 * DEG, 0], cable="line").lengths
    np.testing.assert_allclose(rec["l"], want, rtol=1e-14)


def test_cli_csv_round_trip(
    robot: fc.Manipulator, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    poses = Workspace().sample(7, np.random.default_rng(11))
    src = tmp_path / "poses.csv"
    src.write_text(
        "x,y,z,alpha,beta,gamma\n"
        + "\n".join(",".join(repr(float(v)) for v in p) for p in poses)
        + "\n"
    )
    ik_csv = tmp_path / "ik.csv"
    rc, _, _ = _run(capsys, "ik", "--input", str(src), "--format", "csv", "-o", str(ik_csv))
    assert rc == 0
    rows = list(csv.DictReader(io.StringIO(ik_csv.read_text())))
    assert len(rows) == 7
    lengths = np.array([[float(r[f"l{i}"]) for i in range(1, 7)] for r in rows])
    np.testing.assert_allclose(lengths, robot.ik(poses).lengths, rtol=1e-15)
    src2 = tmp_path / "lengths.csv"
    src2.write_text("\n".join(",".join(repr(float(v)) for v in r) for r in lengths) + "\n")
    rc, out, _ = _run(capsys, "fk", "--csv", str(src2), "--format", "csv")  # the former -i
    assert rc == 0
    back = list(csv.DictReader(io.StringIO(out)))
    got = np.array([[float(r[k]) for k in ("x", "y", "z", "alpha", "beta", "gamma")] for r in back])
    np.testing.assert_allclose(got, poses, atol=1e-9)
    assert all(r["converged"] == "True" for r in back)


def test_cli_errors_are_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    rc, out, err = _run(capsys, "ik", "1", "2", "3")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "6 numbers" in err
    # the solve or the data failing is not a usage error: status 1
    rc, _, err = _run(capsys, "ik", "0", "0", "30", "0", "0", "0")  # above the towers
    assert rc == 1 and err.startswith("fastcable ik: error:") and "Traceback" not in err
    rc, _, err = _run(capsys, "fk", "--input", str(tmp_path / "missing.csv"))
    assert rc == 1 and err.count("\n") == 1
    bad = tmp_path / "bad.csv"
    bad.write_text("1,2,3\n")
    rc, _, err = _run(capsys, "fk", "-i", str(bad))
    assert rc == 1 and "expected 6 numbers" in err
    rc, _, err = _run(capsys, "ik", "0", "0", "8.4", "0", "0", "0", "--model", "nope")
    assert rc == 1 and "nope" in err


def test_cli_solves_any_model(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    cogiro = fc.load_model("cogiro")
    pose = [0.5, -0.3, 2.2, 0.0, 0.0, 0.0]
    rc, out, _ = _run(capsys, "ik", *map(str, pose), "--model", "cogiro")
    assert rc == 0
    (rec,) = json.loads(out)
    np.testing.assert_allclose(rec["l"], cogiro.ik(pose).lengths, rtol=1e-14)
    rc, out, _ = _run(capsys, "fk", *map(repr, rec["l"]), "--model", "cogiro", "--format", "csv")
    assert rc == 0
    (back,) = list(csv.DictReader(io.StringIO(out)))
    assert {f"l{i}" for i in range(1, 9)} <= set(back)
    got = [float(back[k]) for k in ("x", "y", "z", "alpha", "beta", "gamma")]
    np.testing.assert_allclose(got, pose, atol=1e-9)
    # eight numbers for eight cables: six are a usage error
    rc, _, err = _run(capsys, "fk", *map(repr, rec["l"][:6]), "--model", "cogiro")
    assert rc == 2 and "8 numbers" in err
    # a model file
    path = tmp_path / "fast.toml"
    path.write_text((Path(fc.__file__).parent / "data" / "models" / "fast-40m.toml").read_text())
    rc, out, _ = _run(capsys, "ik", "0", "0", "8.4", "0", "0", "0", "--config", str(path))
    assert rc == 0
    np.testing.assert_allclose(
        json.loads(out)[0]["l"], fc.fast_model().ik([0, 0, 8.4, 0, 0, 0]).lengths
    )


def test_help_reads_and_exits_zero() -> None:
    env = dict(os.environ)
    for argv in (["--help"], ["reproduce", "--help"], ["ik", "--help"], ["fk", "--help"]):
        p = subprocess.run(
            [sys.executable, "-m", "fastcable", *argv],
            capture_output=True,
            text=True,
            env=env,
            timeout=60,
        )
        assert p.returncode == 0, p.stderr
        assert "usage: fastcable" in p.stdout
    p = subprocess.run(
        [sys.executable, "-m", "fastcable", "--help"], capture_output=True, text=True, timeout=60
    )
    for word in ("reproduce", "ik", "fk", "examples"):
        assert word in p.stdout


def test_workspace_trajectories_are_the_papers_on_its_workspace() -> None:
    """Laid on the default workspace, the three trajectories are the paper's paths."""
    from fastcable.paper.trajectories import workspace_trajectories

    mine = workspace_trajectories(fc.DEFAULT_WORKSPACE)
    for name, paper in fastcable.paper.paper_trajectories().items():
        np.testing.assert_allclose(mine[name].poses, paper.poses, rtol=0, atol=1e-12)
        np.testing.assert_allclose(mine[name].times, paper.times, rtol=0, atol=1e-12)


def test_the_study_runs_on_the_eight_cable_robot(tmp_path: Path) -> None:
    """`reproduce --model cogiro`: its own workspace ([workspace] of the model
    file), the paper's trajectories laid on it, the report naming the model."""
    out = tmp_path / "cogiro"
    assert cli.main(["reproduce", "--model", "cogiro", "--quick", "-o", str(out), "--quiet"]) == 0
    report = (out / "report.md").read_text()
    assert "`cogiro`" in report and "8 cables" in report
    res = json.loads((out / "results.json").read_text())
    traj = res["trajectories"]
    assert {"line", "arc", "circle"} <= set(traj)
    # The exact catenary IK leaves no trajectory error on this robot either.
    assert all(traj[t]["catenary"]["max_mm"] < 1e-6 for t in ("line", "arc", "circle"))


def test_the_full_pose_fits_are_reported_against_eq29(study: StudyResult) -> None:
    """The study's section 4: the four corrections held out and along every
    trajectory; the full-pose objective repairs the orientation eq. 29 gives up."""
    from fastcable.paper.report import results_dict

    fp = study.full_pose
    assert fp is not None and set(fp.fits) == {
        "least_squares",
        "pose",
        "quadratic",
        "quadratic_pose",
    }
    assert fp.fits["least_squares"] is study.fits["least_squares"]
    eq29, pose = fp.validation["least_squares"].summary(), fp.validation["pose"].summary()
    assert pose["rms_mrad"] < eq29["rms_mrad"] / 4
    res = results_dict(study)["full_pose"]
    assert res["orientation_weight_m"] == pytest.approx(0.5)
    for name, entry in res["fits"].items():
        assert set(entry["trajectories"]) == set(study.trajectories), name
        assert entry["settings"]["objective"] in ("position", "pose")

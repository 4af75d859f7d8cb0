"""Dynamics: one cable against Irvine and Caughey's theory, the robot's modes
against the quasi-static limit, an independent scipy formulation of the
lumped model and a MoorDyn ring-down, and the model's new fields."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import fastcable as fc
import numpy as np
import pytest
from controller_loop import loop_in_python
from dynamics_reference import lumped_modes_reference, moordyn_ringdown, spectral_peaks
from fastcable.manipulator import euler_rates_to_rotation
from scipy.linalg import eigh
from scipy.optimize import brentq

G = 9.81


def _level_cable(lam2: float) -> tuple[float, float, float, float, float]:
    """A level cable of span 100 m, w = 10 N/m and H = 10 kN (sag ratio 1/80)
    whose EA gives Irvine's lambda^2; its unstrained length from the catenary."""
    span, w, h = 100.0, 10.0, 1.0e4
    sag = w * span**2 / (8 * h)
    le = span * (1 + 8 * (sag / span) ** 2)
    ea = lam2 * h * le / ((w * span / h) ** 2 * span)
    l0 = brentq(
        lambda l0: fc.catenary_forces(span, 0.0, l0, ea, w)[0] - h, span * 0.99, span * 1.01
    )
    return span, l0, ea, w, h


def _symmetric_roots(lam2: float, count: int) -> list[float]:
    """Roots of tan(x/2) = x/2 - (4/lambda^2)(x/2)^3, one on each (k pi, (k + 2) pi), k odd."""
    f = lambda x: math.tan(x / 2) - x / 2 + 4 / lam2 * (x / 2) ** 3  # noqa: E731
    eps = 1e-9
    return [
        brentq(f, (2 * k + 1) * math.pi + eps, (2 * k + 3) * math.pi - eps) for k in range(count)
    ]


@pytest.mark.parametrize("lam2", [1.0, 10.0, 4 * math.pi**2, 100.0, 1000.0])
def test_one_cable_matches_irvine_and_caughey(lam2: float) -> None:
    span, l0, ea, w, h = _level_cable(lam2)
    m = fc.cable_modes(span, 0.0, l0, ea, w, n=4, gravity=G)
    # Irvine's m is the mass per metre of the strained cable (its strain H / EA).
    mass = w / G / (1 + h / ea)
    scale = span / math.sqrt(h / mass) * 2 * math.pi  # omega_bar per Hz
    inplane = sorted(_symmetric_roots(lam2, 3) + [2 * math.pi * k for k in (1, 2)])[:4]
    np.testing.assert_allclose(m.in_plane_hz * scale, inplane, rtol=2e-3)
    np.testing.assert_allclose(
        m.out_of_plane_hz * scale, [math.pi * k for k in (1, 2, 3, 4)], rtol=2e-3
    )
    if lam2 == 4 * math.pi**2:
        # The crossover: the first symmetric mode meets the first antisymmetric one at 2 pi.
        np.testing.assert_allclose(m.in_plane_hz[:2] * scale, 2 * math.pi, rtol=2e-3)
    elif lam2 < 4 * math.pi**2:
        assert m.in_plane_hz[0] * scale < 2 * math.pi  # symmetric first
    else:
        assert m.in_plane_hz[0] * scale == pytest.approx(
            2 * math.pi, rel=2e-3
        )  # antisymmetric first


def test_cable_modes_converge_at_second_order() -> None:
    span, l0, ea, w, _ = _level_cable(100.0)
    f = [fc.cable_modes(span, 0.0, l0, ea, w, n=2, segments=s).in_plane_hz for s in (20, 40, 80)]
    ratio = (f[1] - f[0]) / (f[2] - f[1])
    np.testing.assert_allclose(ratio, 4.0, rtol=0.05)


def test_inclined_cable_modes() -> None:
    # At any inclination: a 45 deg cable's modes are finite, ascending and converged.
    m = fc.cable_modes(20.0, 20.0, 28.4, 8.0e6, 5.0, n=3)
    finer = fc.cable_modes(20.0, 20.0, 28.4, 8.0e6, 5.0, n=3, segments=4 * m.segments)
    np.testing.assert_allclose(m.in_plane_hz, finer.in_plane_hz, rtol=1e-4)
    np.testing.assert_allclose(m.out_of_plane_hz, finer.out_of_plane_hz, rtol=1e-4)
    assert np.all(np.diff(m.in_plane_hz) > 0)


def _platform_mass(robot: fc.Manipulator, pose: np.ndarray) -> np.ndarray:
    r = euler_rates_to_rotation(pose)  # only for shape; the rotation itself:
    a, b, c = pose[3:]
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    rot = rz @ ry @ rx
    assert r.shape == (1, 3, 3)
    m = np.zeros((6, 6))
    m[:3, :3] = robot.mass * np.eye(3)
    m[3:, 3:] = rot @ robot.inertia @ rot.T
    return m


@pytest.mark.parametrize("cable", ["catenary", "line"])
@pytest.mark.parametrize("model", ["fast-40m", "cogiro"])
def test_quasi_static_modes_are_the_stiffness_eigenpairs(cable: str, model: str) -> None:
    robot = fc.load_model(model)
    pose = (
        np.array([0.4, -0.3, 9.1, 0.02, -0.01, 0.03])
        if model == "fast-40m"
        else np.array([0.5, -0.3, 2.2, 0.01, 0.0, 0.02])
    )
    modes = robot.modes(pose, cable, n=6)
    k = robot.stiffness(pose, cable, basis="twist")
    values, vectors = eigh((k + k.T) / 2, _platform_mass(robot, pose))
    np.testing.assert_allclose(modes.frequency_hz, np.sqrt(values) / (2 * np.pi), rtol=1e-9)
    # Shapes: the same vectors up to sign (distinct frequencies here).
    for i in range(6):
        v = vectors[:, i] * np.sign(vectors[np.argmax(np.abs(vectors[:, i])), i])
        s = modes.platform_shape[i] * np.sign(modes.platform_shape[i][np.argmax(np.abs(v))])
        np.testing.assert_allclose(s, v, atol=1e-7 * np.max(np.abs(v)))
    np.testing.assert_array_equal(modes.platform_energy, 1.0)


def test_lumped_modes_match_an_independent_scipy_formulation() -> None:
    # tests/dynamics_reference.py: its own equilibrium and a finite-difference
    # Hessian, dense eigh; FAST off centre and tilted, 10 segments.
    robot = fc.fast_model()
    pose = np.array([0.8, -0.5, 9.4, 0.03, -0.02, 0.05])
    lengths = robot.ik(pose).lengths
    ref = lumped_modes_reference(
        robot.towers,
        robot.attachments,
        lengths,
        robot.ea,
        robot.w,
        robot.mass,
        robot.inertia,
        robot.gravity,
        pose,
        segments=10,
        n=12,
    )
    modes = robot.modes(pose, lengths=lengths, segments=10, n=12)
    np.testing.assert_allclose(modes.frequency_hz, ref.frequency_hz, rtol=1e-7)
    np.testing.assert_allclose(modes.platform_energy, ref.platform_energy, atol=1e-6)
    np.testing.assert_allclose(modes.pose, ref.pose, atol=1e-9)


def test_lumped_equilibrium_tends_to_the_catenary_pose() -> None:
    robot = fc.fast_model()
    pose = np.array([0.5, 0.2, 9.0, 0.0, 0.01, 0.0])
    err = [np.max(np.abs(robot.modes(pose, segments=s, n=1).pose - pose)) for s in (10, 20, 40)]
    np.testing.assert_allclose(err[0] / err[1], 4.0, rtol=0.1)
    np.testing.assert_allclose(err[1] / err[2], 4.0, rtol=0.1)


def _moordyn(
    robot: fc.Manipulator,
    pose: np.ndarray,
    lengths: np.ndarray,
    kick: np.ndarray,
    duration: float,
    *,
    segments: int = 10,
    dt: float = 5e-4,
    damping: np.ndarray | None = None,
) -> Any:
    """MoorDyn's ring-down of ``robot`` (``segments`` a cable, RK4 at ``dt``,
    axial ``damping`` BA) from rest at ``pose + kick`` on ``lengths``."""
    assert robot.inertia is not None
    return moordyn_ringdown(
        robot.towers,
        robot.attachments,
        lengths,
        robot.ea,
        robot.w,
        robot.mass,
        np.diag(robot.inertia),
        robot.gravity,
        pose,
        segments=segments,
        duration=duration,
        kick=kick,
        dt=dt,
        damping=damping,
    )


def test_moordyn_ring_down_peaks_are_lumped_modes() -> None:
    # FAST 40 m at its home pose, 10 segments per cable in both: a 1 mm kick in
    # x and one in z, 20 s of MoorDyn (0.05 Hz bins, an isolated peak located
    # to about 3e-4 Hz).
    pytest.importorskip("moordyn")
    robot = fc.fast_model()
    pose = robot.home
    lengths = robot.ik(pose).lengths
    modes = robot.modes(pose, segments=10, n=12)
    platform = modes.frequency_hz[modes.platform_energy > 1e-6]
    found = []
    # The strongest peaks each kick excites: x with pitch (two), z (one).
    for kick, strongest in (([1e-3, 0, 0, 0, 0, 0], 2), ([0, 0, 1e-3, 0, 0, 0], 1)):
        run = _moordyn(robot, pose, lengths, np.array(kick), duration=20.0)
        keep = run.t > 2.0
        peaks, _ = spectral_peaks(run.t[keep], run.poses[keep], 0.3, 3.0, strongest)
        found.extend(peaks)
    assert len(found) >= 3
    for f in found:
        nearest = platform[np.argmin(np.abs(platform - f))]
        assert abs(f - nearest) <= 0.01 * nearest, (f, platform)


def test_batch_is_the_single_pose_call() -> None:
    robot = fc.fast_model()
    poses = np.array([[0.0, 0.0, 8.6, 0, 0, 0], [0.6, -0.2, 9.2, 0.01, 0, 0.02]])
    batch = robot.modes(poses, segments=12, n=6)
    for i, q in enumerate(poses):
        one = robot.modes(q, segments=12, n=6)
        np.testing.assert_array_equal(batch.frequency_hz[i], one.frequency_hz)
        np.testing.assert_array_equal(batch.platform_shape[i], one.platform_shape)
    np.testing.assert_array_equal(batch.status, 0)


def test_modes_need_an_inertia_and_clear_input() -> None:
    bare = fc.fast_model(inertia=None)
    assert bare.inertia is None
    with pytest.raises(ValueError, match="inertia_kg_m2"):
        bare.modes(bare.home)
    robot = fc.fast_model()
    with pytest.raises(ValueError, match="cable"):
        robot.modes(robot.home, "rigid")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="segments"):
        robot.modes(robot.home, segments=1)
    with pytest.raises(ValueError, match="n"):
        robot.modes(robot.home, "catenary", n=7)
    with pytest.raises(ValueError, match="n"):
        fc.cable_modes(10.0, 0.0, 10.1, 1e6, 1.0, n=0)
    masked = robot.modes(
        np.array([robot.home, [0, 0, 30.0, 0, 0, 0]]), segments=8, n=3, on_error="mask"
    )
    assert masked.status[0] == 0 and masked.status[1] != 0
    assert np.all(np.isnan(masked.frequency_hz[1])) and np.all(np.isfinite(masked.frequency_hz[0]))


@pytest.mark.parametrize(
    ("inertia", "why"),
    [
        ([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], "symmetric"),
        ([1.0, -1.0, 1.0], "positive definite"),
        ([[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]], "positive definite"),
        ([1.0, 2.0], "3x3"),
    ],
)
def test_bad_inertia_is_refused(inertia: object, why: str) -> None:
    with pytest.raises(ValueError, match=f"inertia_kg_m2.*{why}"):
        fc.fast_model(inertia=inertia)


def test_model_files_carry_inertia_and_damping() -> None:
    np.testing.assert_allclose(fc.fast_model().inertia, np.diag([13.3125, 13.3125, 26.625]))
    cogiro = fc.load_model("cogiro")
    np.testing.assert_allclose(cogiro.inertia, cogiro.inertia.T)
    assert cogiro.inertia[0, 2] == pytest.approx(-3.012)
    assert fc.load_model("fast-500m").inertia[2, 2] == pytest.approx(635689.3)
    cfg = fc.fast_model().config
    cfg["cable"]["damping_n_s"] = 50.0
    np.testing.assert_array_equal(fc.Manipulator.from_dict(cfg).damping, 50.0)
    cfg["cable"]["damping_n_s"] = -1.0
    with pytest.raises(ValueError, match="damping_n_s"):
        fc.Manipulator.from_dict(cfg)


def test_modes_command_prints_the_table_and_writes_the_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fastcable import cli

    out = tmp_path / "modes"
    argv = ["modes", "--pose", "0", "0", "8.4", "0", "0", "0", "-n", "4", "--segments", "16"]
    assert cli.main([*argv, "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    record = json.loads((out / "modes.json").read_text())
    assert (out / "modes.png").stat().st_size > 10_000
    assert len(record["frequency_hz"]) == 4 and record["segments"] == 16
    assert f"{record['frequency_hz'][0]:.4f}" in printed
    assert "quasi-static catenary" in printed
    assert cli.main(["modes", "--model", "nowhere", "-o", str(out)]) == 1


def _free_spans(robot: fc.Manipulator, ik: fc.IkResult) -> tuple[np.ndarray, np.ndarray]:
    """Each cable's static exit point and free unstrained length over its pulley:
    l0 = l_free + r theta / (1 + T_C / EA), T_C the tension at the exit point."""
    free = np.array(ik.lengths, dtype=float)
    for _ in range(50):
        t_c = np.hypot(ik.H, ik.V_A + robot.w * free)
        free = ik.lengths - robot.pulley_radius * ik.wrap_angles / (1 + t_c / robot.ea)
    return np.asarray(ik.exit_points), free


@pytest.mark.parametrize("model", ["fast-pulleys", "cogiro"])
def test_lumped_modes_over_pulleys_hold_the_exit_points(model: str) -> None:
    # Over a pulley the free span runs from the static exit point: the
    # independent reference of fixed anchors at those points with the free
    # lengths is the same lumped model.
    if model == "cogiro":
        robot, pose = fc.load_model("cogiro"), np.array([0.5, -0.3, 2.2, 0.01, 0.0, 0.02])
    else:
        robot = fc.fast_model(pulley_radius=0.15)
        pose = np.array([0.8, -0.5, 9.4, 0.03, -0.02, 0.05])
    ik = robot.ik(pose)
    anchors, free = _free_spans(robot, ik)
    ref = lumped_modes_reference(
        anchors,
        robot.attachments,
        free,
        robot.ea,
        robot.w,
        robot.mass,
        robot.inertia,
        robot.gravity,
        pose,
        segments=8,
        n=10,
    )
    modes = robot.modes(pose, lengths=ik.lengths, segments=8, n=10)
    np.testing.assert_allclose(modes.frequency_hz, ref.frequency_hz, rtol=1e-7)
    np.testing.assert_allclose(modes.pose, ref.pose, atol=1e-8)


def _held(
    robot: fc.Manipulator, t: np.ndarray, pose: np.ndarray, cable: str = "catenary"
) -> np.ndarray:
    return np.tile(robot.ik(pose, cable).lengths, (len(t), 1))


def test_simulation_follows_a_moordyn_ring_down() -> None:
    # The same lumped robot (10 segments a cable) kicked 1 mm in x and z from
    # rest, cables on their catenaries: fastcable's implicit integration
    # against MoorDyn's explicit RK4 at 5e-4 s, over 5 s.
    pytest.importorskip("moordyn")
    robot = fc.fast_model()
    pose = robot.home
    kick = np.array([1e-3, 0, 1e-3, 0, 0, 0])
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    ours = robot.simulate(t, _held(robot, t, pose), initial=pose + kick, segments=10, rtol=1e-6)
    run = _moordyn(robot, pose, _held(robot, t, pose)[0], kick, duration=5.0)
    theirs = np.array([np.interp(t, run.t, run.poses[:, k]) for k in range(3)]).T
    for k in (0, 2):
        motion = np.ptp(theirs[:, k])
        assert motion > 5e-4
        assert np.max(np.abs(ours.poses[:, k] - theirs[:, k])) < 0.02 * motion, k


def test_the_speed_benchs_loose_tolerance_still_follows_moordyn() -> None:
    # benches/bench_dynamics.py times the 40-segment ring-down at rtol 1e-3
    # too, as a run within the 2% this comparison asks: hold it to that,
    # against MoorDyn's RK4 at 1e-4 s (70% of its stable step at 40 segments).
    pytest.importorskip("moordyn")
    robot = fc.fast_model()
    pose = robot.home
    kick = np.array([1e-3, 0, 1e-3, 0, 0, 0])
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    held = _held(robot, t, pose)
    ours = robot.simulate(t, held, initial=pose + kick, segments=40, rtol=1e-3, atol=1e-6)
    run = _moordyn(robot, pose, held[0], kick, duration=5.0, segments=40, dt=1e-4)
    for k in (0, 2):
        theirs = np.interp(t, run.t, run.poses[:, k])
        motion = np.ptp(theirs)
        assert motion > 5e-4
        assert np.max(np.abs(ours.poses[:, k] - theirs)) < 0.02 * motion, k


def test_damped_simulation_follows_a_damped_moordyn_ring_down() -> None:
    # The same ring-down with axial damping BA = 1e4 N s on every cable (about
    # half a percent of critical in the vertical mode), MoorDyn's RK4 at 1e-4 s
    # (the damping's own explicit limit is near 1.3e-4 s): the paths agree to
    # 2% of the motion, while the damping moves the vertical path by far more.
    pytest.importorskip("moordyn")
    robot = fc.fast_model(damping=1e4)
    pose = robot.home
    kick = np.array([1e-3, 0, 1e-3, 0, 0, 0])
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    held = _held(robot, t, pose)
    ours = robot.simulate(t, held, initial=pose + kick, segments=10)
    undamped = fc.fast_model().simulate(t, held, initial=pose + kick, segments=10)
    run = _moordyn(robot, pose, held[0], kick, duration=5.0, dt=1e-4, damping=robot.damping)
    theirs = np.array([np.interp(t, run.t, run.poses[:, k]) for k in range(3)]).T
    for k in (0, 2):
        motion = np.ptp(theirs[:, k])
        assert np.max(np.abs(ours.poses[:, k] - theirs[:, k])) < 0.02 * motion, k
    assert np.max(np.abs(undamped.poses[:, 2] - theirs[:, 2])) > 0.05 * np.ptp(theirs[:, 2])


def test_states_between_steps_agree_with_steps_that_stop_there() -> None:
    # A table of constant lengths lets the steps run past the sample times
    # (the states there interpolated); a controller's command, held between
    # the times, makes every step stop at each. Both are the same motion. (A
    # lumped cable's tension at its end also carries the axial ringing that
    # neither run resolves, so only the static cables' tensions are compared.)
    robot = fc.fast_model()
    pose = robot.home
    kick = pose + np.array([1e-3, 0, 1e-3, 0, 2e-4, 0])
    t = np.arange(0.0, 2.0 + 1e-9, 0.002)
    held = _held(robot, t, pose)
    for cable in ("lumped", "catenary"):
        tol = {"segments": 10, "rtol": 1e-7, "atol": 1e-10}
        free = robot.simulate(t, held, cable, initial=kick, **tol)
        stops = robot.simulate(t, lambda ti, q, v: held[0], cable, initial=kick, **tol)
        assert free.steps < 0.7 * stops.steps, cable
        motion = np.ptp(stops.poses[:, :3], axis=0).max()
        assert np.max(np.abs(free.poses - stops.poses)) < 5e-4 * motion, cable
        np.testing.assert_allclose(free.energy, stops.energy, rtol=1e-10)
        if cable == "catenary":
            scale = np.ptp(stops.tension_platform)
            assert np.max(np.abs(free.tension_platform - stops.tension_platform)) < 1e-3 * scale


def test_undamped_simulation_keeps_its_energy_and_rings_at_its_modes() -> None:
    # The energy's error, measured against the motion's own kinetic energy
    # (not the total, which the platform's height dominates), stays bounded:
    # no larger at the end than at the start, and smaller as the tolerance
    # tightens.
    robot = fc.fast_model()
    pose = robot.home
    t = np.arange(0.0, 20.0, 0.01)
    quarter = len(t) // 4
    for cable in ("lumped", "catenary"):
        errors = []
        for rtol in (1e-4, 1e-6):
            sim = robot.simulate(
                t,
                _held(robot, t, pose),
                cable,
                initial=pose + np.array([0, 0, 1e-3, 0, 0, 0]),
                segments=10,
                rtol=rtol,
                atol=rtol * 1e-3,
            )
            kinetic = 0.5 * robot.mass * np.max(np.sum(sim.velocities[:, :3] ** 2, axis=1))
            error = np.abs(sim.energy - sim.energy[0]) / kinetic
            assert np.max(error[-quarter:]) < 1.5 * np.max(error[:quarter]), (cable, rtol)
            errors.append(np.max(error))
        assert errors[0] < 1e-3 and errors[1] < 1e-4, (cable, errors)
        modes = robot.modes(pose, cable, segments=10, n=6)
        (peak,), _ = spectral_peaks(sim.t[200:], sim.poses[200:, 2:3], 0.3, 5.0, 1)
        nearest = modes.frequency_hz[np.argmin(np.abs(modes.frequency_hz - peak))]
        assert abs(peak - nearest) < 0.01 * nearest, (cable, peak, modes.frequency_hz)


def test_a_controller_holding_the_lengths_holds_the_platform() -> None:
    robot = fc.fast_model()
    pose = np.array([0.5, -0.3, 9.0, 0.01, 0.0, 0.0])
    lengths = robot.ik(pose).lengths
    calls = []

    def controller(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        calls.append(t)
        return lengths

    t = np.linspace(0.0, 1.0, 11)
    sim = robot.simulate(t, controller, "catenary")
    assert calls == pytest.approx(list(t))
    np.testing.assert_allclose(sim.poses, np.tile(pose, (11, 1)), atol=1e-9)
    np.testing.assert_allclose(sim.lengths, np.tile(lengths, (11, 1)))


def test_a_controller_sees_each_recorded_state_and_its_errors_go_on() -> None:
    # The controller is called at each time after the first with the state
    # recorded there (its command held since the time before), and what it
    # raises reaches the caller as it is; a wrong shape is refused by name.
    robot = fc.fast_model()
    pose = robot.home
    lengths = robot.ik(pose).lengths
    seen: list[tuple[float, np.ndarray, np.ndarray]] = []

    def pay_out(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        seen.append((t, q.copy(), v.copy()))
        return lengths + 1e-3 * t

    t = np.linspace(0.0, 0.2, 21)
    kick = pose + np.array([1e-3, 0, 0, 0, 0, 0])
    sim = robot.simulate(t, pay_out, "catenary", initial=kick, integrator="trigonometric")
    assert [s[0] for s in seen] == list(t)
    np.testing.assert_array_equal(np.array([s[1] for s in seen[1:]]), sim.poses[1:])
    np.testing.assert_array_equal(np.array([s[2] for s in seen[1:]]), sim.velocities[1:])
    np.testing.assert_allclose(sim.lengths, lengths + 1e-3 * t[:, None])
    assert sim.poses[-1, 2] < pose[2] - 1e-4  # paid out, the platform sinks

    class Stop(Exception):
        pass

    def fails(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if t > 0.1:
            raise Stop(t)
        return lengths

    with pytest.raises(Stop) as stopped:
        robot.simulate(t, fails, "catenary", initial=kick)
    assert stopped.value.args == (t[11],)
    with pytest.raises(ValueError, match="lengths") as bad:
        robot.simulate(t, lambda ti, q, v: lengths if ti == 0 else lengths[:5], "catenary")
    assert bad.value.argument == "lengths"  # type: ignore[attr-defined]


@pytest.mark.parametrize("integrator", ["implicit", "trigonometric"])
def test_a_controller_runs_the_loop_written_over_the_simulator(integrator: str) -> None:
    # robot.simulate's controller loop (in Rust) against the same loop in
    # Python, record for record and to the bit; and each recorded state's
    # tensions and energy against a full evaluation of that state under the
    # command that held until it.
    robot = fc.fast_model()
    pose = robot.home
    base = robot.ik(pose).lengths
    start = pose + np.array([1e-2, 0, 1e-2, 5e-3, 0, 0])

    def law(ti: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return base + 0.05 * (q[2] - pose[2]) - 2e-3 * ti

    t = np.linspace(0.0, 0.5, 51)
    sim = robot.simulate(t, law, "catenary", initial=start, integrator=integrator)  # type: ignore[arg-type]
    loop = loop_in_python(robot, t, law, start, integrator)
    for name, values in loop.items():
        np.testing.assert_array_equal(getattr(sim, name), values, err_msg=name)
    held = np.vstack([sim.lengths[:1], sim.lengths[:-1]])
    for k in range(0, len(t), 5):
        full = robot.simulate(
            [t[k]], held[k : k + 1], "catenary", initial=np.r_[sim.poses[k], sim.velocities[k]]
        )
        np.testing.assert_allclose(sim.tension_platform[k], full.tension_platform[0], rtol=1e-9)
        assert abs(sim.energy[k] - full.energy[0]) < 1e-6, k


def test_a_steady_wrench_moves_the_mean_pose_by_the_stiffness() -> None:
    robot = fc.fast_model()
    pose = robot.home
    t = np.arange(0.0, 30.0, 0.01)
    force = np.zeros((len(t), 6))
    force[:, 0] = 50.0
    sim = robot.simulate(t, _held(robot, t, pose), "catenary", wrench=force)
    k = robot.stiffness(pose, basis="twist")
    static = np.linalg.solve(k, force[0])
    mean = np.mean(sim.poses[:, 0] - pose[0])
    assert mean == pytest.approx(static[0], rel=0.03)


@pytest.mark.parametrize("cable", ["catenary", "lumped"])
def test_a_sudden_load_is_followed_to_the_tolerance(cable: str) -> None:
    # A 300 N load steps on at 0.5 s (two rows at one time). The step after
    # it starts from the acceleration under the load: the path stays within
    # a few rtol of its amplitude of a run at rtol 1e-9, as a smooth run
    # does (from the acceleration before the jump it was 8-14 rtol off).
    robot = fc.fast_model()
    lengths = robot.ik(robot.home).lengths
    t = np.r_[np.linspace(0.0, 0.5, 6), np.linspace(0.5, 2.5, 21)]
    load = np.zeros((len(t), 6))
    load[6:, 0] = 300.0
    held = np.tile(lengths, (len(t), 1))
    kw: dict[str, Any] = {"segments": 10} if cable == "lumped" else {}
    ref = robot.simulate(t, held, cable, wrench=load, rtol=1e-9, atol=1e-12, **kw)
    run = robot.simulate(t, held, cable, wrench=load, rtol=1e-4, atol=1e-7, **kw)
    amplitude = np.ptp(ref.poses[6:, 0])
    assert amplitude > 0.01
    assert np.abs(run.poses[6:, 0] - ref.poses[6:, 0]).max() < 3e-4 * amplitude


def test_tension_limits_are_checked_along_the_run() -> None:
    robot = fc.fast_model(tension_max=900.0)
    pose = robot.home
    t = np.linspace(0.0, 1.0, 21)
    lengths = robot.without_limits().ik(pose).lengths
    sim = robot.simulate(
        t, np.tile(lengths, (21, 1)), "catenary", initial=pose + np.array([0, 0, 0.01, 0, 0, 0])
    )
    assert sim.violation is not None
    assert sim.violation.tension > 900.0
    assert 0 <= sim.violation.cable < 6


def test_smooth_pay_out_gives_a_smooth_tension() -> None:
    # 5 cm paid out on every cable over 10 s (a smootherstep: no jump in the
    # command's acceleration), every segment taking its share: the lumped
    # model's tension follows the static catenary's of the same lengths,
    # with no step from one sample to the next.
    robot = fc.fast_model()
    pose = robot.home
    t = np.arange(0.0, 10.0, 0.01)
    s = t / 10.0
    ramp = 0.05 * s**3 * (10 - 15 * s + 6 * s**2)
    lengths = robot.ik(pose).lengths[None, :] + ramp[:, None]
    sim = robot.simulate(t, lengths, segments=20, rtol=1e-6)
    static = robot.simulate(t, lengths, "catenary", rtol=1e-6)
    tension = sim.tension_platform[:, 0]
    np.testing.assert_allclose(tension, static.tension_platform[:, 0], rtol=0.02)
    assert np.max(np.abs(np.diff(tension))) < 1.0  # N per 10 ms
    assert sim.poses[-1, 2] < pose[2] - 0.02  # the platform went down


def test_simulate_refuses_bad_input() -> None:
    robot = fc.fast_model()
    t = np.linspace(0.0, 1.0, 5)
    good = _held(robot, t, robot.home)
    with pytest.raises(ValueError, match="t"):
        robot.simulate(t[::-1], good)
    with pytest.raises(ValueError, match="lengths"):
        robot.simulate(t, good[:, :5])
    with pytest.raises(ValueError, match="inertia_kg_m2"):
        fc.fast_model(inertia=None).simulate(t, good)
    with pytest.raises(ValueError, match="initial"):
        robot.simulate(t, good, initial=[0.0, 1.0])
    with pytest.raises(ValueError, match="lengths"):
        robot.simulate(t, lambda *_: np.ones(3))


def test_feed_forward_takes_the_lag_away_at_speed() -> None:
    # The circle at 100 times the paper's speed on quasi-static catenaries:
    # the line model's command misses by its modeling error, the static one
    # by the platform's inertia, and the feed-forward of it takes most away.
    from fastcable.paper.tracking import track
    from fastcable.paper.trajectories import circle_trajectory

    robot = fc.fast_model()
    runs = {
        c: track(robot, circle_trajectory(), c, speed_factor=100.0, cable="catenary", duration=8.0)
        for c in ("line", "static", "feedforward")
    }
    assert runs["line"].rms_mm > 15.0
    assert runs["static"].rms_mm < 3.0
    assert runs["feedforward"].rms_mm < 0.3 * runs["static"].rms_mm


def test_simulate_command_writes_its_report(tmp_path: Path) -> None:
    from fastcable import cli

    out = tmp_path / "sim"
    argv = ["simulate", "--speed-factor", "100", "--cable", "catenary", "--duration", "3"]
    assert cli.main([*argv, "--gust", "50", "0", "0", "-o", str(out), "--quiet"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert set(results["commands"]) == {"line", "static", "feedforward"}
    assert (out / "tracking.png").exists() and (out / "tensions.png").exists()
    assert "feedforward" in (out / "report.md").read_text()
    assert cli.main(["simulate", "--speed-factor", "-1", "-o", str(out)]) == 2


def test_a_batch_of_runs_is_the_runs_one_by_one() -> None:
    # Gusts of three sizes and a heavier platform, in one parallel batch:
    # each run is the single simulation of the same inputs, bit for bit.
    from fastcable.dynamics import simulate, simulate_batch
    from fastcable.paper.tracking import gust_wrench

    robot = fc.fast_model()
    t = np.arange(0.0, 3.0, 0.02)
    held = _held(robot, t, robot.home)
    gusts = np.array([gust_wrench(t, [f, 0.0, 0.0], start=0.5, duration=1.0) for f in (0, 50, 100)])
    runs = simulate_batch(robot, t, held, wrench=gusts, segments=8)
    for run, gust in zip(runs, gusts, strict=True):
        one = simulate(robot, t, held, wrench=gust, segments=8)
        assert run is not None
        np.testing.assert_array_equal(run.poses, one.poses)
        np.testing.assert_array_equal(run.tension_anchor, one.tension_anchor)
        assert (run.steps, run.rejected) == (one.steps, one.rejected)
    assert np.ptp(runs[2].poses[:, 0]) > np.ptp(runs[1].poses[:, 0]) > np.ptp(runs[0].poses[:, 0])
    draws = [robot, fc.fast_model(mass=250.0)]
    heavy = simulate_batch(draws, t, held, "catenary")
    assert heavy[0] is not None and heavy[1] is not None
    assert heavy[1].poses[-1, 2] < heavy[0].poses[-1, 2]  # the heavier platform sinks


def test_uniform_pay_out_against_the_end_segment_alone() -> None:
    # Hauling 1.5 m in over 4 s on 10 segments of 2.2 m: shared by every
    # segment, the anchor's tension follows smoothly; taken by the end
    # segment alone (as explicit lumped codes do) it shakes: its sample-to-
    # sample changes change far more (the largest change itself is the
    # platform's ringing when the haul stops, alike in both). Past that
    # segment's length the end-segment pay-out fails.
    robot = fc.fast_model()
    t = np.arange(0.0, 6.0, 0.005)
    s = np.clip(t / 4.0, 0, 1)
    smooth = s**3 * (10 - 15 * s + 6 * s**2)
    base = robot.ik(robot.home).lengths[None, :]
    runs = {
        p: robot.simulate(t, base - 1.5 * smooth[:, None], segments=10, payout=p)
        for p in ("uniform", "end")
    }
    shake = {p: np.max(np.abs(np.diff(r.tension_anchor[:, 0], 2))) for p, r in runs.items()}
    assert shake["uniform"] < 0.25 * shake["end"], shake
    with pytest.raises(ValueError, match="end segment"):
        robot.simulate(t, base - 2.5 * smooth[:, None], segments=10, payout="end")
    far = robot.simulate(t, base - 2.5 * smooth[:, None], segments=10)
    assert far.poses[-1, 2] > robot.home[2] + 0.5  # hauled up


def test_a_large_kick_follows_moordyn_too() -> None:
    # A 1 cm / 5 mrad kick (the sagging cables' nonlinear range), the same
    # 10 segments and no damping in both: the platform's path over the
    # first 3 s within 2% of its amplitude.
    pytest.importorskip("moordyn")
    robot = fc.fast_model()
    pose = robot.home
    kick = np.array([0.01, 0.0, 0.0, 0.0, 0.005, 0.0])
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    lengths = _held(robot, t, pose)
    ours = robot.simulate(t, lengths, initial=pose + kick, segments=10, rtol=1e-6)
    run = _moordyn(robot, pose, lengths[0], kick, duration=3.0)
    theirs = np.interp(t, run.t, run.poses[:, 0])
    amplitude = np.max(np.abs(theirs - pose[0]))
    assert np.max(np.abs(ours.poses[:, 0] - theirs)) < 0.02 * amplitude


def test_at_rest_the_lumped_model_stays_in_its_equilibrium() -> None:
    # Constant lengths from IK: the lumped platform starts and stays in its
    # own equilibrium, which tends to FK's pose as the segments grow.
    robot = fc.fast_model()
    pose = np.array([0.4, -0.2, 9.1, 0.01, 0.0, 0.0])
    t = np.linspace(0.0, 2.0, 21)
    offsets = []
    for segments in (10, 20, 40):
        sim = robot.simulate(t, _held(robot, t, pose), segments=segments)
        np.testing.assert_allclose(sim.poses, np.tile(sim.poses[0], (21, 1)), atol=1e-9)
        offsets.append(np.max(np.abs(sim.poses[0] - pose)))
    assert 3.5 < offsets[0] / offsets[1] < 4.5 and 3.5 < offsets[1] / offsets[2] < 4.5


@pytest.mark.slow
def test_energy_holds_over_a_thousand_periods() -> None:
    # 1000 periods of each model's lowest mode (about 1200 s on lumped
    # cables, 600 s quasi-static) after a 1 mm kick, no damping.
    robot = fc.fast_model()
    pose = robot.home
    kick = pose + np.array([1e-3, 0, 1e-3, 0, 0, 0])
    for cable, segments in (("lumped", 6), ("catenary", None)):
        lowest = robot.modes(pose, cable, segments=segments, n=1).frequency_hz[0]
        t = np.linspace(0.0, 1000.0 / lowest, 2001)
        sim = robot.simulate(t, _held(robot, t, pose), cable, initial=kick, segments=segments)
        drift = np.max(np.abs(sim.energy - sim.energy[0])) / abs(sim.energy[0])
        assert drift < 1e-6, (cable, drift)


def test_slow_winches_follow_the_static_path() -> None:
    # Paying 10 cm out on every cable over T: the quasi-static platform's
    # distance from the static FK path falls as the motion slows.
    robot = fc.fast_model()
    pose = robot.home
    base = robot.ik(pose).lengths
    gaps = []
    for duration in (2.0, 20.0):
        t = np.linspace(0.0, duration, 201)
        s = t / duration
        lengths = base[None, :] + 0.1 * (s**3 * (10 - 15 * s + 6 * s**2))[:, None]
        sim = robot.simulate(t, lengths, "catenary")
        static = robot.fk(lengths, guess=pose, sequence=True).poses
        gaps.append(np.max(np.abs(sim.poses[:, :3] - static[:, :3])))
    assert gaps[1] < 0.05 * gaps[0]

"""The trigonometric integrator of the quasi-static models, against the
implicit integrator run to rtol 1e-10 (an independent method: Suzuki's
composition of the trapezoidal rule) on FAST 40 m."""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest

BIG_KICK = np.array([1e-2, 0.0, 1e-2, 0.0, 5e-3, 0.0])
SMALL_KICK = np.array([1e-3, 0.0, 1e-3, 0.0, 0.0, 0.0])


def _ring_down(
    robot: fc.Manipulator, kick: np.ndarray, duration: float, cable: str = "catenary", **kw: object
) -> fc.Simulation:
    pose = robot.home
    t = np.arange(0.0, duration + 1e-9, 0.01)
    held = np.tile(robot.ik(pose, cable).lengths, (len(t), 1))
    return robot.simulate(t, held, cable, initial=pose + kick, **kw)  # type: ignore[arg-type]


def _off(run: fc.Simulation, ref: fc.Simulation) -> float:
    # The largest error in x, z and the pitch over the run, per cent of each
    # one's motion.
    motion = np.ptp(ref.poses[:, [0, 2, 4]], axis=0)
    return float(100 * np.max(np.abs(run.poses[:, [0, 2, 4]] - ref.poses[:, [0, 2, 4]]) / motion))


@pytest.mark.parametrize("kick", [SMALL_KICK, BIG_KICK], ids=["1 mm", "1 cm and 5 mrad"])
def test_the_ring_down_follows_a_tight_implicit_run(kick: np.ndarray) -> None:
    # At its default tolerance, well inside the 2% of the MoorDyn comparison,
    # in fewer steps than the implicit integrator's default takes.
    robot = fc.fast_model()
    ref = _ring_down(robot, kick, 3.0, rtol=1e-10, atol=1e-13)
    run = _ring_down(robot, kick, 3.0, integrator="trigonometric")
    implicit = _ring_down(robot, kick, 3.0)
    assert _off(run, ref) < 1.0
    assert run.steps < implicit.steps
    # The tensions between the steps, from both ends' expansions and a
    # Newton step: as close as the path.
    swing = np.ptp(ref.tension_platform, axis=0)
    assert np.max(np.abs(run.tension_platform - ref.tension_platform) / swing) < 0.01


def test_the_energy_between_steps_is_the_states_own() -> None:
    # Each recorded state's energy against a full evaluation of that state
    # (a run of no time started there), on the 1 cm ring-down.
    robot = fc.fast_model()
    pose = robot.home
    run = _ring_down(robot, BIG_KICK, 1.0, integrator="trigonometric")
    held = robot.ik(pose).lengths[None, :]
    full = [
        robot.simulate([0.0], held, "catenary", initial=np.r_[q, v]).energy[0]
        for q, v in zip(run.poses[::7], run.velocities[::7], strict=True)
    ]
    rest = robot.simulate([0.0], held, "catenary", initial=pose).energy[0]
    kick = run.energy[0] - rest
    assert kick > 1.0
    assert np.max(np.abs(run.energy[::7] - full)) < 1e-5 * kick


def test_the_error_falls_with_the_tolerance() -> None:
    robot = fc.fast_model()
    ref = _ring_down(robot, BIG_KICK, 2.0, rtol=1e-10, atol=1e-13)
    errors = [
        _off(
            _ring_down(robot, BIG_KICK, 2.0, integrator="trigonometric", rtol=r, atol=r * 1e-3), ref
        )
        for r in (1e-2, 1e-3, 1e-4)
    ]
    assert errors[0] > 3 * errors[1] > 9 * errors[2], errors


def test_at_rest_it_stays_at_the_pose() -> None:
    robot = fc.fast_model()
    pose = np.array([0.4, -0.2, 9.1, 0.01, 0.0, 0.0])
    t = np.linspace(0.0, 5.0, 11)
    held = np.tile(robot.ik(pose).lengths, (len(t), 1))
    sim = robot.simulate(t, held, "catenary", initial=pose, integrator="trigonometric")
    np.testing.assert_allclose(sim.poses, np.tile(pose, (len(t), 1)), atol=1e-9)
    # Nothing to follow: from 1 ms the steps double up to the integrator's
    # longest, 0.5 s (the implicit one's longest, 0.05 s, takes 100 steps).
    assert sim.steps < 25


def test_the_line_model_and_a_gust_on_winches_in_motion() -> None:
    # Paying out 5 cm on every cable over 2 s under a 500 N gust that rises
    # and falls: both integrators on the line model and on the catenary.
    robot = fc.fast_model()
    pose = robot.home
    t = np.linspace(0.0, 3.0, 61)
    s = np.clip(t / 2.0, 0.0, 1.0)
    gust = np.zeros((len(t), 6))
    gust[:, 1] = 500.0 * np.sin(np.pi * np.clip(t - 0.5, 0.0, 1.5) / 1.5)
    for cable in ("line", "catenary"):
        base = robot.ik(pose, cable).lengths
        lengths = base[None, :] + 0.05 * (s**2 * (3 - 2 * s))[:, None]
        kw = {"initial": pose, "wrench": gust}
        ref = robot.simulate(t, lengths, cable, rtol=1e-10, atol=1e-13, **kw)  # type: ignore[arg-type]
        run = robot.simulate(t, lengths, cable, integrator="trigonometric", **kw)  # type: ignore[arg-type]
        implicit = robot.simulate(t, lengths, cable, **kw)  # type: ignore[arg-type]
        motion = np.ptp(ref.poses[:, 1:3], axis=0)  # y (the gust) and z (the winches)
        assert np.all(motion > 1e-3)
        assert np.max(np.abs(run.poses[:, 1:3] - ref.poses[:, 1:3]) / motion) < 0.01, cable
        assert run.steps < implicit.steps, cable


def test_a_controller_and_a_sudden_load() -> None:
    # A controller pulling every cable in by 2 cm over a second (its new
    # lengths held between the samples, a jump at each) and a 300 N load
    # stepped on at 0.5 s: the path within 1% of its motion of a tight
    # implicit run of the same.
    robot = fc.fast_model()
    pose = robot.home
    base = robot.ik(pose).lengths

    def controller(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return base - 0.02 * min(t, 1.0)

    t = np.linspace(0.0, 1.5, 31)
    load = np.zeros((len(t), 6))
    load[t >= 0.5, 0] = 300.0
    kw = {"initial": pose, "wrench": load}
    ref = robot.simulate(t, controller, "catenary", rtol=1e-10, atol=1e-13, **kw)  # type: ignore[arg-type]
    run = robot.simulate(t, controller, "catenary", integrator="trigonometric", **kw)  # type: ignore[arg-type]
    motion = np.ptp(ref.poses[:, [0, 2]], axis=0)
    assert np.all(motion > 1e-3)
    assert np.max(np.abs(run.poses[:, [0, 2]] - ref.poses[:, [0, 2]]) / motion) < 0.01


def test_over_pulleys_the_states_between_are_evaluated_in_full() -> None:
    robot = fc.fast_model(pulley_radius=0.15)
    ref = _ring_down(robot, BIG_KICK, 1.0, rtol=1e-10, atol=1e-13)
    run = _ring_down(robot, BIG_KICK, 1.0, integrator="trigonometric")
    assert _off(run, ref) < 1.0
    swing = np.ptp(ref.tension_platform, axis=0)
    assert np.max(np.abs(run.tension_platform - ref.tension_platform) / swing) < 0.01


def test_a_batch_takes_the_integrator_too() -> None:
    robot = fc.fast_model()
    pose = robot.home
    t = np.linspace(0.0, 1.0, 11)
    held = np.tile(robot.ik(pose).lengths, (len(t), 1))
    starts = np.array([pose + SMALL_KICK, pose + BIG_KICK])
    runs = fc.dynamics.simulate_batch(
        robot, t, held, "catenary", initial=starts, integrator="trigonometric"
    )
    for run, start in zip(runs, starts, strict=True):
        one = robot.simulate(t, held, "catenary", initial=start, integrator="trigonometric")
        assert run is not None
        np.testing.assert_array_equal(run.poses, one.poses)


def test_it_is_refused_for_the_lumped_cables_and_unknown_names() -> None:
    robot = fc.fast_model()
    t = np.linspace(0.0, 1.0, 3)
    held = np.tile(robot.ik(robot.home).lengths, (len(t), 1))
    with pytest.raises(ValueError, match="integrator"):
        robot.simulate(t, held, "lumped", integrator="trigonometric")
    with pytest.raises(ValueError, match="integrator"):
        robot.simulate(t, held, "catenary", integrator="rk4")  # type: ignore[arg-type]

"""A controller in the loop: winches commanded along a trajectory, the platform's motion.

Three commands, each the lengths for the target pose of a sample of the
trajectory, the winches moving linearly from one sample's lengths to the
next (a smooth command, no steps):

* ``"line"``: the line model's IK (massless straight cables);
* ``"static"``: the exact catenary IK (the static answer, sag included);
* ``"feedforward"``: the catenary IK of the target under the inertial wrench
  the motion asks of the cables, -(m a, J alpha) from the trajectory's own
  acceleration, so that the cables supply the platform's inertia as well as
  its weight.

The run starts from rest: the trajectory's speed ramps up smoothly over the
first ``ramp`` seconds (its acceleration a smoothstep), so that the start
does not kick the platform. At the paper's speeds the motion is quasi-static and the static command
leaves no error beyond the dynamics; faster, the platform lags and rings on
its cables, and the feed-forward takes the lag away.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from fastcable._arrays import invalid
from fastcable.dynamics import ModeCable, Simulation
from fastcable.manipulator import euler_rates_to_rotation
from fastcable.paper.trajectories import Trajectory

if TYPE_CHECKING:
    from fastcable.manipulator import Manipulator

__all__ = ["COMMANDS", "Command", "Tracking", "gust_wrench", "track"]

Float = npt.NDArray[np.float64]
Command = Literal["line", "static", "feedforward"]
#: The commands :func:`track` knows.
COMMANDS: tuple[Command, ...] = ("line", "static", "feedforward")


@dataclass(frozen=True)
class Tracking:
    """One command's run along a trajectory.

    Attributes
    ----------
    command : str
        ``"line"``, ``"static"`` or ``"feedforward"``.
    target : ndarray, (n_t, 6)
        The trajectory's poses at the simulation's times.
    simulation : Simulation
        The platform's motion, tensions and commanded lengths.
    position_error_mm : ndarray, (n_t,)
        Distance of the platform's centre from the target's (mm).
    orientation_error_mrad : ndarray, (n_t,)
        Angle of the platform's rotation from the target's (mrad).
    """

    command: str
    target: Float
    simulation: Simulation
    position_error_mm: Float
    orientation_error_mrad: Float

    @property
    def rms_mm(self) -> float:
        """RMS position error (mm)."""
        return float(np.sqrt(np.mean(self.position_error_mm**2)))

    @property
    def max_mm(self) -> float:
        """Largest position error (mm)."""
        return float(np.max(self.position_error_mm))


def gust_wrench(times: Float, force: npt.ArrayLike, *, start: float, duration: float) -> Float:
    """A (1 - cos) gust of peak ``force`` (3,) (N) from ``start`` for ``duration`` (s): (n_t, 6)."""
    f = np.asarray(force, dtype=np.float64)
    if f.shape != (3,) or not np.all(np.isfinite(f)):
        raise invalid("gust", force, "must be 3 finite forces (N)")
    s = np.clip((times - start) / duration, 0.0, 1.0)
    shape = 0.5 * (1.0 - np.cos(2.0 * np.pi * s))
    out = np.zeros((len(times), 6))
    out[:, :3] = shape[:, None] * f
    return out


def _rotation(poses: Float) -> Float:
    a, b, c = poses[:, 3], poses[:, 4], poses[:, 5]
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    r = np.empty((len(poses), 3, 3))
    r[:, 0] = np.stack([cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa], axis=-1)
    r[:, 1] = np.stack([sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa], axis=-1)
    r[:, 2] = np.stack([-sb, cb * sa, cb * ca], axis=-1)
    return r


def _inertial_wrench(robot: Manipulator, times: Float, poses: Float) -> Float:
    """-(m a, J alpha) along sampled poses (n_t, 6), alpha from the Euler angles' rates."""
    assert robot.inertia is not None
    acc = np.gradient(np.gradient(poses, times, axis=0), times, axis=0)
    alpha = np.einsum("nij,nj->ni", euler_rates_to_rotation(poses), acc[:, 3:])
    rot = _rotation(poses)
    inertia = np.einsum("nij,jk,nlk->nil", rot, robot.inertia, rot)
    out = np.empty_like(poses)
    out[:, :3] = -robot.mass * acc[:, :3]
    out[:, 3:] = -np.einsum("nij,nj->ni", inertia, alpha)
    return out


def _angle_between(a: Float, b: Float) -> Float:
    rel = np.einsum("nji,njk->nik", _rotation(a), _rotation(b))
    cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return np.asarray(np.arccos(cos), dtype=np.float64)


def _ramped(path_times: Float, ramp: float) -> Float:
    """The times at which a run whose speed rises over ``ramp`` s reaches the
    samples the full-speed run reaches at ``path_times``.

    Path time tau(t) = ramp (u^3 - u^4 / 2) for u = t / ramp < 1 (the speed a
    smoothstep of t), then t - ramp / 2.
    """
    if ramp == 0:
        return path_times
    u = np.linspace(0.0, 1.0, 2001)
    tau = ramp * (u**3 - u**4 / 2)
    during = path_times < ramp / 2
    out = path_times + ramp / 2
    out[during] = ramp * np.interp(path_times[during], tau, u)
    return np.asarray(out, dtype=np.float64)


def track(
    robot: Manipulator,
    trajectory: Trajectory,
    command: Command = "static",
    *,
    speed_factor: float = 1.0,
    cable: ModeCable = "lumped",
    segments: int = 10,
    gust: npt.ArrayLike | None = None,
    duration: float | None = None,
    ramp: float = 5.0,
    rtol: float = 1e-4,
    atol: float = 1e-6,
) -> Tracking:
    """Run ``trajectory`` ``speed_factor`` times faster with the winches on ``command``.

    Parameters
    ----------
    robot : Manipulator
        A model with a platform inertia.
    trajectory : Trajectory
        The target poses and their times (at the trajectory's own speed).
    command : {"line", "static", "feedforward"}
        How the lengths are computed from the target (see the module).
    speed_factor : float
        How many times faster than the trajectory's speed to run it.
    cable : {"lumped", "catenary", "line"}
        The cables' model in the simulation.
    segments : int
        Segments per cable of the lumped model.
    gust : array_like, (3,), optional
        The peak force (N) of a (1 - cos) gust on the platform over the
        middle fifth of the run (:func:`gust_wrench`).
    duration : float, optional
        Run only the first ``duration`` seconds.
    ramp : float
        Seconds over which the speed rises from rest to the trajectory's
        (scaled) speed; 0 for a start at full speed.
    rtol, atol : float
        The simulation's local error tolerances (see
        :func:`fastcable.dynamics.simulate`).

    Returns
    -------
    Tracking
    """
    if command not in COMMANDS:
        raise invalid("command", command, f"must be one of {', '.join(COMMANDS)}")
    if not (np.isfinite(speed_factor) and speed_factor > 0):
        raise invalid("speed_factor", speed_factor, "must be finite and > 0")
    if not (np.isfinite(ramp) and ramp >= 0):
        raise invalid("ramp", ramp, "must be finite and >= 0")
    times = _ramped(trajectory.times / speed_factor, ramp)
    poses = trajectory.poses
    if duration is not None:
        keep = times <= duration
        times, poses = times[keep], poses[keep]
    # Six cables have one tension distribution: the commands hold the
    # target whatever the limits, and the run reports where they are left.
    plan = robot.without_limits() if robot.has_limits and robot.n_cables == 6 else robot
    if command == "feedforward":
        inertial = _inertial_wrench(robot, times, poses)
        lengths = plan.loaded_lengths(poses, inertial, "catenary")
    else:
        lengths = np.atleast_2d(plan.ik(poses, "line" if command == "line" else "catenary").lengths)
    span = float(times[-1] - times[0])
    loads = None
    if gust is not None:
        loads = gust_wrench(times, gust, start=times[0] + 0.4 * span, duration=0.2 * span)
    sim = robot.simulate(
        times,
        lengths,
        cable,
        segments=segments,
        wrench=loads,
        rtol=rtol,
        atol=atol,
        guess=poses[0],
    )
    position = 1e3 * np.linalg.norm(sim.poses[:, :3] - poses[:, :3], axis=1)
    orientation = 1e3 * _angle_between(sim.poses, poses)
    return Tracking(command, poses, sim, position, orientation)

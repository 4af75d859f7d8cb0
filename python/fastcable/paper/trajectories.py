"""The paper's three experimental trajectories (Figs. 8-10), as docs/spec.md fixes them.

* line: (0, 0, 8.4) -> (0, 0, 9.4) m, level, at 2.3 mm/s;
* arc: (0, 0, 8.4) -> (2, 0, 8.7) m along the crown cap's meridian in the XZ
  plane, beta from 0 to -6 deg in proportion to the arc length, at 2.5 mm/s;
* circle: centre (0, 0, 8.7) m, radius 2 m, horizontal, starting at
  (2, 0, 8.7) m counter-clockwise; at polar angle phi the platform is
  rotated by -6 deg about the horizontal tangent (-sin phi, cos phi, 0);
  at 6.3 mm/s.

Motions are quasi-static and sampled at a control rate (10 Hz by default):
every 1/rate seconds from t = 0, plus the end point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fastcable.workspace import CROWN_RADIUS, DEFAULT_WORKSPACE, Workspace, lean_orientation

__all__ = [
    "PAPER_MEASURED_RMS_MM",
    "Trajectory",
    "arc_trajectory",
    "circle_trajectory",
    "line_trajectory",
    "paper_trajectories",
    "workspace_trajectories",
]

Float = npt.NDArray[np.float64]

#: The paper's measured RMS accuracy on the real 40 m model (mm), all real-world errors included.
PAPER_MEASURED_RMS_MM: dict[str, float] = {"line": 1.001, "arc": 0.929, "circle": 1.703}


@dataclass(frozen=True)
class Trajectory:
    """A sampled quasi-static path of the platform.

    Attributes
    ----------
    name : str
    times : (n,) ndarray
        Time of each sample (s), from 0.
    poses : (n, 6) ndarray
        Target poses [x, y, z, alpha, beta, gamma] (m, rad).
    speed : float
        Nominal speed of the platform centre (m/s).
    """

    name: str
    times: Float
    poses: Float
    speed: float

    def __len__(self) -> int:
        return len(self.times)

    @property
    def duration(self) -> float:
        """Duration (s)."""
        return float(self.times[-1])

    @property
    def path_length(self) -> float:
        """Length of the sampled path of the platform centre (m)."""
        return float(np.sum(np.linalg.norm(np.diff(self.poses[:, :3], axis=0), axis=1)))


def _times(length: float, speed: float, rate_hz: float) -> Float:
    if not (speed > 0 and rate_hz > 0 and length > 0):
        raise ValueError(
            f"speed, rate_hz and the path length must be > 0, got {speed}, {rate_hz}, {length}"
        )
    duration = length / speed
    t = np.arange(0.0, duration, 1.0 / rate_hz)
    if duration - t[-1] > 1e-9 * duration:
        t = np.append(t, duration)
    else:
        t[-1] = duration
    return t


def line_trajectory(
    *,
    start: tuple[float, float, float] = (0.0, 0.0, 8.4),
    end: tuple[float, float, float] = (0.0, 0.0, 9.4),
    speed: float = 2.3e-3,
    rate_hz: float = 10.0,
) -> Trajectory:
    """A straight, level path from ``start`` to ``end`` (m) at ``speed`` (m/s)."""
    a = np.asarray(start, dtype=np.float64)
    b = np.asarray(end, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    t = _times(length, speed, rate_hz)
    f = (speed * t / length)[:, None]
    pos = a + f * (b - a)
    return Trajectory("line", t, np.hstack([pos, np.zeros((len(t), 3))]), speed)


def arc_trajectory(
    *,
    bottom: float = 8.4,
    crown_radius: float = CROWN_RADIUS,
    end_x: float = 2.0,
    tilt: float = math.radians(6.0),
    speed: float = 2.5e-3,
    rate_hz: float = 10.0,
) -> Trajectory:
    """Along the crown cap's meridian in the XZ plane from (0, 0, ``bottom``) to x = ``end_x``.

    The cap's centre is (0, 0, bottom + crown_radius); beta goes from 0 to
    ``-tilt`` (rad) in proportion to the arc length (the platform leans
    towards the axis); ``speed`` in m/s.
    """
    if not 0 < end_x < crown_radius:
        raise ValueError(f"end_x must be in (0, crown_radius), got {end_x}")
    theta_end = math.asin(end_x / crown_radius)
    length = crown_radius * theta_end
    t = _times(length, speed, rate_hz)
    s = speed * t
    theta = s / crown_radius
    poses = np.zeros((len(t), 6))
    poses[:, 0] = crown_radius * np.sin(theta)
    poses[:, 2] = bottom + crown_radius * (1.0 - np.cos(theta))
    poses[:, 4] = -tilt * s / length
    return Trajectory("arc", t, poses, speed)


def circle_trajectory(
    *,
    center: tuple[float, float, float] = (0.0, 0.0, 8.7),
    radius: float = 2.0,
    tilt: float = math.radians(6.0),
    speed: float = 6.3e-3,
    rate_hz: float = 10.0,
) -> Trajectory:
    """One horizontal turn about ``center`` (m), leaning by ``tilt`` (rad) towards the axis.

    Starts at polar angle 0 and runs counter-clockwise at ``speed`` (m/s).
    """
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    length = 2.0 * math.pi * radius
    t = _times(length, speed, rate_hz)
    phi = speed * t / radius
    pos = np.column_stack(
        [
            center[0] + radius * np.cos(phi),
            center[1] + radius * np.sin(phi),
            np.full(len(t), center[2]),
        ]
    )
    ori = lean_orientation(pos, tilt_per_radius=tilt / radius, center=(center[0], center[1]))
    return Trajectory("circle", t, np.hstack([pos, ori]), speed)


def paper_trajectories(*, rate_hz: float = 10.0) -> dict[str, Trajectory]:
    """The line, arc and circle of docs/spec.md, sampled at ``rate_hz``."""
    return {
        "line": line_trajectory(rate_hz=rate_hz),
        "arc": arc_trajectory(rate_hz=rate_hz),
        "circle": circle_trajectory(rate_hz=rate_hz),
    }


def workspace_trajectories(workspace: Workspace, *, rate_hz: float = 10.0) -> dict[str, Trajectory]:
    """The paper's three trajectories laid on any workspace, at the paper's speeds
    scaled with the workspace's radius (``radius / 2 m``, one for the paper's).

    * line: up the axis from the crown's lowest point by the workspace's thickness;
    * arc: along the crown's meridian in the plane y = center's y, out to the
      workspace's radius, leaning by the workspace's tilt at its end (a flat
      crown gives a straight horizontal segment);
    * circle: one turn of the workspace's radius at the crown's height there.

    For the default workspace these are :func:`paper_trajectories`' paths, so
    a workspace of any size gets as many samples as the paper's.
    """
    k = workspace.radius / DEFAULT_WORKSPACE.radius
    cx, cy = workspace.center
    z0 = workspace.bottom
    line = line_trajectory(
        start=(cx, cy, z0),
        end=(cx, cy, z0 + workspace.thickness),
        speed=2.3e-3 * k,
        rate_hz=rate_hz,
    )
    rim = float(workspace.crown(workspace.radius))
    if math.isinf(workspace.crown_radius):
        flat = line_trajectory(
            start=(cx, cy, z0),
            end=(cx + workspace.radius, cy, z0),
            speed=2.5e-3 * k,
            rate_hz=rate_hz,
        )
        poses = flat.poses.copy()
        poses[:, 4] = -workspace.tilt * (poses[:, 0] - cx) / workspace.radius
        arc = Trajectory("arc", flat.times, poses, flat.speed)
    else:
        arc = arc_trajectory(
            bottom=z0,
            crown_radius=workspace.crown_radius,
            end_x=workspace.radius,
            tilt=workspace.tilt,
            speed=2.5e-3 * k,
            rate_hz=rate_hz,
        )
        arc.poses[:, 0] += cx
        arc.poses[:, 1] += cy
    circle = circle_trajectory(
        center=(cx, cy, rim),
        radius=workspace.radius,
        tilt=workspace.tilt,
        speed=6.3e-3 * k,
        rate_hz=rate_hz,
    )
    return {"line": line, "arc": arc, "circle": circle}

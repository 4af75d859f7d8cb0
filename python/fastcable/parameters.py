"""The model's parameters as vectors: their names, layout and derivatives.

Calibration (:mod:`fastcable.calibration`) and the uncertainty analysis
(:mod:`fastcable.uncertainty`) both see a robot as a vector of named
parameters: ``"mass"`` (kg), ``"w"`` (N/m) and ``"ea"`` (N) for every cable
at once, ``"w_per_cable"`` and ``"ea_per_cable"`` one per cable,
``"anchors"`` and ``"attachments"`` (3 per cable, m) and
``"length_offsets"`` (1 per cable, m). This module holds what both need: the
layout of such a vector, the columns of the core's parameter Jacobian it
selects, a robot rebuilt with changed parameters, and the orientation error
with its derivative.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from fastcable._arrays import invalid

if TYPE_CHECKING:
    from fastcable.manipulator import Manipulator, ParameterJacobian

__all__ = [
    "Layout",
    "general_config",
    "orientation_rate",
    "orientation_residual",
    "parameter_columns",
    "parameter_labels",
    "parameter_layout",
]

Float = npt.NDArray[np.float64]

#: (name, number of scalars, shape) of each named parameter, in order.
Layout = list[tuple[str, int, tuple[int, ...]]]


def general_config(
    robot: Manipulator,
    *,
    mass: float | None = None,
    w: Float | None = None,
    ea: Float | None = None,
    anchors: Float | None = None,
    attachments: Float | None = None,
) -> dict[str, Any]:
    """``robot``'s configuration in the general schema (one table per cable),
    with any of its parameters replaced."""
    m = robot.n_cables
    w_ = robot.w if w is None else np.broadcast_to(w, (m,))
    ea_ = robot.ea if ea is None else np.broadcast_to(ea, (m,))
    b = robot.anchors if anchors is None else anchors
    a = robot.attachments if attachments is None else attachments
    cables: list[dict[str, Any]] = []
    for i in range(m):
        c: dict[str, Any] = {
            "anchor_m": [float(v) for v in b[i]],
            "attachment_m": [float(v) for v in a[i]],
            "ea_n": float(ea_[i]),
            "weight_n_per_m": float(w_[i]),
        }
        if robot.tension_min[i] > 0.0:
            c["tension_min_n"] = float(robot.tension_min[i])
        if np.isfinite(robot.tension_max[i]):
            c["tension_max_n"] = float(robot.tension_max[i])
        if robot.pulley_radius[i] > 0.0:
            c["pulley"] = {"radius_m": float(robot.pulley_radius[i])}
        cables.append(c)
    cfg: dict[str, Any] = {
        "platform": {"mass_kg": float(robot.mass if mass is None else mass)},
        "environment": {"gravity_m_per_s2": float(robot.gravity)},
        "solver": {"home_pose": [float(v) for v in robot.home]},
        "cables": cables,
    }
    if np.isfinite(robot.ground):
        cfg["environment"]["ground_z_m"] = float(robot.ground)
    for key in ("model", "workspace"):
        if key in robot.config:
            cfg[key] = robot.config[key]
    return cfg


def parameter_layout(robot: Manipulator, params: Sequence[str]) -> Layout:
    """The named parameters ``params`` of ``robot`` as (name, size, shape) blocks,
    in order; ``ValueError`` for an unknown name or a global and a per-cable
    value of the same quantity together."""
    m = robot.n_cables
    shapes = {
        "mass": (),
        "w": (),
        "ea": (),
        "w_per_cable": (m,),
        "ea_per_cable": (m,),
        "anchors": (m, 3),
        "attachments": (m, 3),
        "length_offsets": (m,),
    }
    out = []
    for a, b in (("w", "w_per_cable"), ("ea", "ea_per_cable")):
        if a in params and b in params:
            raise invalid("params", b, f"cannot be fitted together with {a!r}")
    for p in params:
        if p not in shapes:
            raise invalid("params", p, f"must be among {sorted(shapes)}")
        shape = shapes[p]
        out.append((p, int(np.prod(shape)) if shape else 1, shape))
    return out


def parameter_labels(layout: Layout) -> list[str]:
    """One label per scalar of ``layout``: ``"mass"``, ``"w_per_cable[2]"``, ``"anchors[0].x"``."""
    labels: list[str] = []
    for name, _, shape in layout:
        if not shape:
            labels.append(name)
        elif len(shape) == 1:
            labels += [f"{name}[{i}]" for i in range(shape[0])]
        else:
            labels += [f"{name}[{i}].{c}" for i in range(shape[0]) for c in "xyz"]
    return labels


def parameter_columns(jacobian: ParameterJacobian, layout: Layout, model: Manipulator) -> Float:
    """The columns of named parameters, (n, 6, k), from the core's parameter
    Jacobian of n poses: d pose per unit of each scalar (kg, N/m, N, m). A
    global ``"w"`` or ``"ea"`` is one factor on every cable's value, so per
    unit of their mean each cable's moves by its value over the mean."""
    n = len(jacobian.mass)
    cols = []
    for name, size, _ in layout:
        if name == "mass":
            cols.append(jacobian.mass[:, :, None])
        elif name in ("w", "ea"):
            v = model.w if name == "w" else model.ea
            block = (jacobian.w if name == "w" else jacobian.ea) * (v / np.mean(v))
            cols.append(block.sum(axis=2, keepdims=True))
        elif name == "w_per_cable":
            cols.append(jacobian.w)
        elif name == "ea_per_cable":
            cols.append(jacobian.ea)
        elif name == "length_offsets":
            cols.append(jacobian.lengths)
        else:
            block = jacobian.anchors if name == "anchors" else jacobian.attachments
            cols.append(block.reshape(n, 6, size))
    out: Float = np.concatenate(cols, axis=2)
    return out


def orientation_residual(reached: Float, target: Float) -> Float:
    """The rotation vector (n, 3) (rad) taking the target orientation to the reached one."""
    from scipy.spatial.transform import Rotation  # type: ignore[import-untyped]

    ra = Rotation.from_euler("ZYX", reached[:, 5:2:-1])
    rb = Rotation.from_euler("ZYX", target[:, 5:2:-1])
    out: Float = (rb.inv() * ra).as_rotvec()
    return out


def orientation_rate(reached: Float, target: Float) -> Float:
    """d(rotation vector of :func:`orientation_residual`) / d(alpha, beta,
    gamma) of the reached pose, (n, 3, 3), by central differences of its
    closed form."""
    h = 1e-7
    out = np.empty((len(reached), 3, 3))
    for k in range(3):
        up, down = reached.copy(), reached.copy()
        up[:, 3 + k] += h
        down[:, 3 + k] -= h
        out[:, :, k] = (orientation_residual(up, target) - orientation_residual(down, target)) / (
            2 * h
        )
    return out

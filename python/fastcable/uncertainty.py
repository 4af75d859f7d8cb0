"""Parameter sensitivity: how far the platform lands from its target when
the model's parameters are not the installation's.

The controller commands the unstrained lengths its nominal model gives for
a target pose; the platform hangs where the real parameters put it, the
catenary FK of the real robot at those lengths (plus each winch's length
offset). Two views of that error over a workspace:

* :func:`sensitivity`, first order: the derivative of the reached pose
  with respect to every scalar parameter (the core's implicit derivative
  of the equilibrium, one batched call), and the pose error one standard
  uncertainty of each parameter causes;
* :func:`monte_carlo`, the distribution: seeded samples of all parameters
  at once from independent normal distributions, the pose error of each
  sample's robot over the workspace, for the exact model's commands and for
  any other commands given (a compensated line model's, say).

Parameters are those of :mod:`fastcable.calibration` (``"mass"``, ``"w"``,
``"ea"`` scaling every cable at once; ``"anchors"``, ``"attachments"`` per
point and axis; ``"length_offsets"`` per winch). Uncertainties are relative
for mass, w and EA (0.01 is 1%) and in metres for the others.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fastcable._arrays import CableName, as_float_array, invalid
from fastcable.manipulator import Manipulator
from fastcable.parameters import (
    general_config,
    orientation_rate,
    orientation_residual,
    parameter_columns,
    parameter_labels,
    parameter_layout,
)
from fastcable.workspace import DEFAULT_WORKSPACE, Workspace

__all__ = [
    "PARAMETERS",
    "UNCERTAINTY",
    "MonteCarlo",
    "Sensitivity",
    "Synthetic",
    "draw_changes",
    "monte_carlo",
    "perturbed",
    "sensitivity",
    "synthetic_measurements",
]

Float = npt.NDArray[np.float64]

#: Default standard uncertainties (assumptions, for a surveyed installation
#: with catalogue cables): mass, w and EA relative, points and lengths in m.
UNCERTAINTY: dict[str, float] = {
    "mass": 0.01,
    "w": 0.02,
    "ea": 0.05,
    "anchors": 0.005,
    "attachments": 0.002,
    "length_offsets": 0.002,
}

#: The relative parameters (their uncertainty is a fraction of the value).
RELATIVE = ("mass", "w", "ea")

#: The parameters these studies know: those of :mod:`fastcable.calibration`
#: with w and EA of every cable at once.
PARAMETERS: tuple[str, ...] = tuple(UNCERTAINTY)


def perturbed(robot: Manipulator, changes: Mapping[str, Any]) -> tuple[Manipulator, Float]:
    """``robot`` with parameter changes applied, and the length offsets.

    Parameters
    ----------
    robot : Manipulator
        The nominal model.
    changes : mapping of str to float or array
        ``"mass"``, ``"w"``, ``"ea"``: relative changes (0.01 is 1% more; a
        scalar for every cable, or (m,) for w and EA); ``"anchors"``,
        ``"attachments"``: displacements (m, 3) (m); ``"length_offsets"``:
        (m,) (m), what the winch pays out beyond the command.

    Returns
    -------
    (Manipulator, ndarray (m,))
        The changed robot and the length offsets (zeros where not given).
    """
    unknown = sorted(set(changes) - set(PARAMETERS))
    if unknown:
        raise invalid("changes", unknown[0], f"must be among {sorted(PARAMETERS)}")
    m = robot.n_cables

    def scaled(name: str, value: Any) -> Any:
        c = changes.get(name)
        return None if c is None else value * (1.0 + np.asarray(c, dtype=np.float64))

    model = Manipulator.from_dict(
        general_config(
            robot,
            mass=None if "mass" not in changes else float(scaled("mass", robot.mass)),
            w=scaled("w", robot.w),
            ea=scaled("ea", robot.ea),
            anchors=None
            if "anchors" not in changes
            else robot.anchors + np.asarray(changes["anchors"], dtype=np.float64),
            attachments=None
            if "attachments" not in changes
            else robot.attachments + np.asarray(changes["attachments"], dtype=np.float64),
        )
    )
    offsets = np.broadcast_to(
        np.asarray(changes.get("length_offsets", 0.0), dtype=np.float64), (m,)
    ).copy()
    return model, offsets


def _checked_table(uncertainty: Mapping[str, float] | None) -> dict[str, float]:
    """``uncertainty`` (default :data:`UNCERTAINTY`) checked: known names,
    finite, non-negative."""
    table = dict(UNCERTAINTY if uncertainty is None else uncertainty)
    unknown = sorted(set(table) - set(PARAMETERS))
    if unknown:
        raise invalid("uncertainty", unknown[0], f"must be among {sorted(PARAMETERS)}")
    for name, value in table.items():
        if not (np.isfinite(value) and value >= 0):
            raise invalid("uncertainty", value, f"{name}: must be finite and >= 0")
    return table


def draw_changes(
    robot: Manipulator,
    rng: np.random.Generator,
    uncertainty: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """One draw of every parameter's change, for :func:`perturbed`.

    Each from a zero-mean normal distribution of its standard deviation in
    ``uncertainty`` (default :data:`UNCERTAINTY`): mass, w and EA one
    relative change of every cable together, each anchor and attachment
    coordinate and each length offset on its own (m).

    Raises
    ------
    ValueError
        For unknown names or bad deviations.
    """
    m = robot.n_cables
    shapes = {"anchors": (m, 3), "attachments": (m, 3), "length_offsets": (m,)}
    return {
        name: rng.normal(0.0, sd, shapes.get(name, ()))
        for name, sd in _checked_table(uncertainty).items()
    }


@dataclass(frozen=True)
class Synthetic:
    """A drawn truth and what a survey of it would measure (see
    :func:`synthetic_measurements`).

    Attributes
    ----------
    truth : Manipulator
        The robot with its drawn parameters.
    values : dict of str to float or ndarray
        The truth's value of each parameter of :data:`PARAMETERS`, as
        :func:`fastcable.calibrate` estimates them (w and EA of the first
        cable: every cable's moved by one factor).
    offsets : ndarray, (m,)
        The winches' length offsets (m).
    poses : ndarray, (n, 6)
        The targets whose nominal catenary IK was commanded.
    lengths : ndarray, (n, m)
        The commanded lengths (m).
    measured : ndarray, (n, 6) or (n, 3)
        The truth's FK of the commands plus their offsets, with noise.
    """

    truth: Manipulator
    values: dict[str, Any]
    offsets: Float
    poses: Float
    lengths: Float
    measured: Float


def synthetic_measurements(
    robot: Manipulator,
    rng: np.random.Generator,
    n: int,
    *,
    full: bool = False,
    noise_m: float = 1e-4,
    orientation_noise_rad: float = 2e-4,
    uncertainty: Mapping[str, float] | None = None,
    workspace: Workspace = DEFAULT_WORKSPACE,
) -> Synthetic:
    """A truth drawn around ``robot`` and noisy measurements of it: what to
    plan or check a calibration with.

    One draw of every parameter (:func:`draw_changes`), ``n`` targets of
    ``workspace``, their nominal catenary IK as the commands, the truth's
    FK of them (its offsets added) with normal noise of ``noise_m`` per
    coordinate and ``orientation_noise_rad`` per angle.

    Parameters
    ----------
    robot : Manipulator
        The nominal model.
    rng : numpy.random.Generator
        The draws' source (the parameters, the targets, the noise, in that order).
    n : int
        Number of measured poses.
    full : bool
        Measure full poses (n, 6), not positions (n, 3).
    noise_m, orientation_noise_rad : float
        Standard deviations of the measurement noise (m, rad).
    uncertainty : mapping of str to float, optional
        As for :func:`draw_changes`.
    workspace : Workspace
        Where the targets are sampled.

    Returns
    -------
    Synthetic
    """
    truth, offsets = perturbed(robot, draw_changes(robot, rng, uncertainty))
    q = workspace.sample(n, rng)
    lengths = robot.ik(q, "catenary").lengths
    measured = truth.fk(lengths + offsets, "catenary", guess=q).poses.copy()
    measured[:, :3] += rng.normal(0, noise_m, (n, 3))
    measured[:, 3:] += rng.normal(0, orientation_noise_rad, (n, 3))
    values: dict[str, Any] = {
        "mass": truth.mass,
        "w": float(truth.w[0]),
        "ea": float(truth.ea[0]),
        "anchors": truth.anchors,
        "attachments": truth.attachments,
        "length_offsets": offsets,
    }
    return Synthetic(
        truth=truth,
        values=values,
        offsets=offsets,
        poses=q,
        lengths=lengths,
        measured=measured if full else measured[:, :3],
    )


def _target_poses(poses: npt.ArrayLike) -> Float:
    """``poses`` as an (n, 6) float array; ValueError naming them otherwise."""
    q: Float = np.atleast_2d(as_float_array(poses, "poses"))
    if q.ndim != 2 or q.shape[1] != 6:
        raise invalid("poses", q.shape, "must have shape (n, 6)")
    return q


def _pose_difference(reached: Float, target: Float) -> Float:
    """Position (m) and rotation vector (rad) of ``reached`` from ``target``, (n, 6)."""
    out: Float = np.hstack([reached[:, :3] - target[:, :3], orientation_residual(reached, target)])
    return out


@dataclass(frozen=True)
class Sensitivity:
    """First-order pose error per parameter (see :func:`sensitivity`).

    Attributes
    ----------
    labels : list of str
        The scalar parameters, e.g. ``"anchors[2].z"`` (as
        :attr:`fastcable.calibration.Calibration.labels`).
    poses : ndarray, (n, 6)
        Where (m, rad).
    jacobian : ndarray, (n, 6, k)
        d(reached pose)/d(parameter) at the commanded lengths: position (m)
        and rotation vector (rad) per unit of each parameter (kg, N/m, N
        for mass, w and EA; m for the others).
    uncertainty : ndarray, (k,)
        Each scalar's standard uncertainty in its SI unit.
    position_mm, orientation_mrad : ndarray, (k,)
        The RMS over the poses of the position (mm) and orientation (mrad)
        error one standard uncertainty of each scalar causes.
    """

    labels: list[str]
    poses: Float
    jacobian: Float
    uncertainty: Float
    position_mm: Float
    orientation_mrad: Float

    def by_parameter(self) -> dict[str, tuple[float, float]]:
        """Per parameter name, the position (mm) and orientation (mrad) RMS
        error of all its scalars' uncertainties together (independent: their
        squares add)."""
        out: dict[str, tuple[float, float]] = {}
        for label, p, o in zip(self.labels, self.position_mm, self.orientation_mrad, strict=True):
            name = label.split("[")[0]
            p0, o0 = out.get(name, (0.0, 0.0))
            out[name] = (p0 + float(p) ** 2, o0 + float(o) ** 2)
        return {k: (float(np.sqrt(p)), float(np.sqrt(o))) for k, (p, o) in out.items()}

    def predicted_rms_mm(self) -> float:
        """RMS position error (mm) over the poses of every uncertainty at once,
        to first order: sqrt(mean over poses of |J_p diag(u)|_F^2)."""
        jp = self.jacobian[:, :3, :] * self.uncertainty
        return float(np.sqrt(np.mean(np.sum(jp**2, axis=(1, 2))))) * 1e3


def _uncertainty_of(
    robot: Manipulator, layout: list[tuple[str, int, tuple[int, ...]]], table: Mapping[str, float]
) -> Float:
    """Each scalar's standard uncertainty in SI units."""
    nominal = {"mass": robot.mass, "w": float(np.mean(robot.w)), "ea": float(np.mean(robot.ea))}
    out = []
    for name, size, _ in layout:
        if name not in table:
            raise invalid("uncertainty", name, "has no entry for this parameter")
        u = float(table[name])
        if not (np.isfinite(u) and u >= 0):
            raise invalid("uncertainty", u, f"{name}: must be finite and >= 0")
        out.append(np.full(size, u * nominal[name] if name in RELATIVE else u))
    return np.concatenate(out)


def sensitivity(
    robot: Manipulator,
    poses: npt.ArrayLike,
    params: Sequence[str] = PARAMETERS,
    *,
    cable: CableName = "catenary",
    uncertainty: Mapping[str, float] | None = None,
) -> Sensitivity:
    """First-order pose error of ``robot``'s parameters at ``poses``.

    The commands are the nominal model's exact IK of the poses (with cable
    model ``cable``); the derivative of FK's answer for them in every
    parameter is the core's (:meth:`Manipulator.parameter_jacobian`), one
    batched call.

    Parameters
    ----------
    robot : Manipulator
        The nominal model.
    poses : array_like, (n, 6)
        Target poses (m, rad).
    params : sequence of str
        Names among :data:`PARAMETERS`.
    cable : {"catenary", "line"}
    uncertainty : mapping of str to float, optional
        Standard uncertainty per parameter name (default :data:`UNCERTAINTY`).

    Returns
    -------
    Sensitivity

    Raises
    ------
    ValueError
        For unknown parameters, bad poses or uncertainties.
    """
    q = _target_poses(poses)
    layout = parameter_layout(robot, params)
    labels = parameter_labels(layout)
    u = _uncertainty_of(robot, layout, UNCERTAINTY if uncertainty is None else uncertainty)
    lengths = robot.ik(q, cable).lengths
    # the nominal robot reaches the targets: its parameter Jacobian there,
    # the angles' rates turned into the rotation vector's
    dq = parameter_columns(robot.parameter_jacobian(q, lengths, cable), layout, robot)
    jac = np.concatenate(
        [dq[:, :3, :], np.einsum("nij,njk->nik", orientation_rate(q, q), dq[:, 3:, :])], axis=1
    )
    scaled = jac * u
    return Sensitivity(
        labels=labels,
        poses=q,
        jacobian=jac,
        uncertainty=u,
        position_mm=np.sqrt(np.mean(np.sum(scaled[:, :3, :] ** 2, axis=1), axis=0)) * 1e3,
        orientation_mrad=np.sqrt(np.mean(np.sum(scaled[:, 3:, :] ** 2, axis=1), axis=0)) * 1e3,
    )


@dataclass(frozen=True)
class MonteCarlo:
    """The pose error over a workspace for sampled parameters (see :func:`monte_carlo`).

    Attributes
    ----------
    uncertainty : dict of str to float
        The standard uncertainties sampled (relative for mass, w and EA).
    poses : ndarray, (n, 6)
    position_mm, orientation_mrad : dict of str to ndarray, (samples, n)
        Per command model (``"exact"`` and the keys of ``commands``), each
        sample's position (mm) and orientation (mrad) error
        at each pose; NaN where FK failed.
    failed : dict of str to int
        FK failures per command model.
    """

    uncertainty: dict[str, float]
    poses: Float
    position_mm: dict[str, Float]
    orientation_mrad: dict[str, Float]
    failed: dict[str, int]

    def summary(self) -> dict[str, dict[str, float]]:
        """Per command model: the RMS over samples and poses, and the 50th,
        95th and 99th percentiles and maximum over all of them (mm, mrad)."""
        out: dict[str, dict[str, float]] = {}
        for key, pos in self.position_mm.items():
            ori = self.orientation_mrad[key]
            p, o = pos[np.isfinite(pos)], ori[np.isfinite(ori)]
            row = {"position_rms_mm": float(np.sqrt(np.mean(p**2)))}
            for pct in (50, 95, 99):
                row[f"position_p{pct}_mm"] = float(np.percentile(p, pct))
            row["position_max_mm"] = float(np.max(p))
            row["orientation_rms_mrad"] = float(np.sqrt(np.mean(o**2)))
            row["orientation_p95_mrad"] = float(np.percentile(o, 95))
            out[key] = row
        return out


def monte_carlo(
    robot: Manipulator,
    poses: npt.ArrayLike,
    *,
    samples: int = 200,
    seed: int = 0,
    uncertainty: Mapping[str, float] | None = None,
    commands: Mapping[str, npt.ArrayLike] | None = None,
) -> MonteCarlo:
    """Pose errors of ``samples`` robots drawn around ``robot``, at ``poses``.

    Each sample draws every parameter of ``uncertainty`` at once from a
    zero-mean normal distribution of that standard deviation (mass, w and
    EA a relative change of every cable together, each anchor and
    attachment coordinate and each length offset on its own), then takes the
    sample's catenary FK (one batched call, from the targets) of the
    commands of the nominal model: its exact catenary IK, and beside it any
    other commands given (the lengths another model of the nominal robot
    commands for the same targets).

    Parameters
    ----------
    robot : Manipulator
        The nominal model.
    poses : array_like, (n, 6)
        Target poses (m, rad).
    samples : int
        Number of sampled robots (>= 1).
    seed : int
        Seed of the draws.
    uncertainty : mapping of str to float, optional
        Standard deviations by parameter name (default :data:`UNCERTAINTY`).
    commands : mapping of str to array_like (n, m), optional
        More command sets by name, each the unstrained lengths (m) commanded
        for ``poses``: e.g. ``{"compensated": lengths}`` from a line model
        with a compensation polynomial
        (:func:`fastcable.paper.compensation.commanded_lengths`). The name
        ``"exact"`` is taken.

    Returns
    -------
    MonteCarlo

    Raises
    ------
    ValueError
        For bad poses, a non-positive sample count or bad uncertainties.
    """
    q = _target_poses(poses)
    if not (isinstance(samples, int) and samples >= 1):
        raise invalid("samples", samples, "must be an integer >= 1")
    table = _checked_table(uncertainty)
    sets = {
        "exact": robot.ik(q, "catenary").lengths,
        **_checked_commands(commands, len(q), robot.n_cables),
    }
    rng = np.random.default_rng(seed)
    pos = {k: np.empty((samples, len(q))) for k in sets}
    ori = {k: np.empty((samples, len(q))) for k in sets}
    failed = dict.fromkeys(sets, 0)
    for s in range(samples):
        model, offsets = perturbed(robot, draw_changes(robot, rng, table))
        for key, lengths in sets.items():
            fk = model.fk(lengths + offsets, "catenary", guess=q, on_error="mask")
            d = _pose_difference(np.atleast_2d(fk.poses), q)
            pos[key][s] = np.linalg.norm(d[:, :3], axis=1) * 1e3
            ori[key][s] = np.linalg.norm(d[:, 3:], axis=1) * 1e3
            failed[key] += int(np.count_nonzero(np.atleast_1d(fk.status) != 0))
    return MonteCarlo(
        uncertainty=table, poses=q, position_mm=pos, orientation_mrad=ori, failed=failed
    )


def _checked_commands(
    commands: Mapping[str, npt.ArrayLike] | None, n: int, m: int
) -> dict[str, Float]:
    """``commands`` as (n, m) float arrays by name; ``ValueError`` naming
    ``commands`` for a bad name or shape."""
    out: dict[str, Float] = {}
    for name, lengths in (commands or {}).items():
        if not isinstance(name, str) or name == "exact":
            raise invalid("commands", name, 'must be named by strings other than "exact"')
        arr = as_float_array(lengths, f"commands[{name!r}]")
        if arr.shape != (n, m):
            raise invalid(f"commands[{name!r}]", arr.shape, f"must be ({n}, {m}): lengths per pose")
        out[name] = arr
    return out

"""The cable robot: inverse and forward kinematics, statics, stiffness.

A robot has m >= 6 cables on one 6-DOF platform. Poses are
``q = [x, y, z, alpha, beta, gamma]`` (m, rad) with
``R = Rz(gamma) @ Ry(beta) @ Rx(alpha)``; every per-cable array has m
entries, ordered as the model lists its cables. Methods take one row (6,)
(or (m,) lengths) or a batch (n, 6) / (n, m) and answer in the same shape;
batches run in parallel in Rust with the GIL released, and their results do
not depend on the number of threads.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from fastcable import _core
from fastcable._arrays import (
    Basis,
    CableName,
    Distribution,
    OnError,
    as_float_array,
    as_row,
    as_rows,
    as_rows6,
    check_cable,
    check_distribution,
    check_options,
    invalid,
    raise_errors,
)
from fastcable.caspr import caspr_config
from fastcable.config import (
    fast_config,
    load_toml,
    model_config,
    model_names,
    resolve,
    with_overrides,
    write_toml,
)
from fastcable.dynamics import Controller, Integrator, ModeCable, Modes, Simulation
from fastcable.dynamics import modes as robot_modes
from fastcable.dynamics import simulate as robot_simulate

__all__ = [
    "FkResult",
    "IkResult",
    "Manipulator",
    "Tracker",
    "WrenchFeasibility",
    "fast_model",
    "load_model",
    "models",
]

Tracker = _core.Tracker

Float = npt.NDArray[np.float64]
_R = TypeVar("_R")


_NO_WRENCH = np.zeros((0, 6))


def _out(a: npt.NDArray[Any], single: bool) -> npt.NDArray[Any]:
    return a[0] if single else a


class _FromCore:
    """A result whose fields may still be in the core's answer of one pose.

    A single-pose call returns the core's solution object and turns each
    field into its array (or numpy scalar) the first time it is read: one
    object per call instead of a dozen arrays, the largest cost of a
    single-pose call after the solve.
    """

    def __getattr__(self, name: str) -> Any:
        # Only reached for a field not yet read (or a missing attribute).
        state = self.__dict__
        solution = state.get("_solution")
        if solution is None or name not in type(self).__dataclass_fields__:  # type: ignore[attr-defined]
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        if name == "status":
            value: Any = np.int8(0)
        elif name == "iterations":
            value = np.uint32(solution.iterations)
        elif name == "residual":
            value = np.float64(solution.residual)
        else:
            value = getattr(solution, name)
        state[name] = value
        return value

    def __getstate__(self) -> dict[str, Any]:
        return {f: getattr(self, f) for f in type(self).__dataclass_fields__}  # type: ignore[attr-defined]


class _MarginPose:
    """The core's margin of one pose and the wrench that sets it, whose fields
    :class:`WrenchFeasibility` reads as numpy scalars when they are read."""

    __slots__ = ("_value", "_which")

    def __init__(self, value: float, which: int) -> None:
        self._value = value
        self._which = which

    @property
    def feasible(self) -> np.bool_:
        return np.bool_(self._value >= 0.0)

    @property
    def margin(self) -> np.float64:
        return np.float64(self._value)

    @property
    def worst(self) -> np.intp:
        return np.intp(self._which)


def _single(cls: type[_R], solution: object) -> _R:
    """A result of ``cls`` (frozen) reading its fields from the core's ``solution``."""
    obj = object.__new__(cls)
    obj.__dict__["_solution"] = solution
    return obj


@dataclass(frozen=True)
class IkResult(_FromCore):
    """Inverse kinematics at one pose (arrays (m,)) or n poses ((n, m), (n,)).

    Attributes
    ----------
    lengths : ndarray
        Unstrained cable lengths l0 (m).
    H, V_A : ndarray
        Horizontal tension and vertical force at the platform (N). For the
        line model H = T L / l and V_A = T h / l.
    span, height, chord : ndarray
        Horizontal span L, height h = z_B - z_A and chord |B - A| (m).
    active : ndarray of float
        Where each tension sits in its limits: -1 at ``tension_min``, +1 at
        ``tension_max``, 0 between (NaN in failed rows).
    exit_points : ndarray, (m, 3) or (n, m, 3)
        Where each cable leaves its anchor towards the platform (m): the
        anchor, or the exit point on its pulley.
    wrap_angles : ndarray
        Each cable's wrap angle on its pulley (rad), 0 without one.
    iterations : ndarray or int
        Newton iterations (0 for the direct line model).
    residual : ndarray or float
        Final scaled residual (dimensionless).
    status : ndarray of int8 or int
        0 where solved, else a code of ``fastcable.STATUS`` (``on_error="mask"``).
    """

    lengths: Float
    H: Float
    V_A: Float
    span: Float
    height: Float
    chord: Float
    active: Float
    exit_points: Float
    wrap_angles: Float
    iterations: npt.NDArray[np.uint32]
    residual: Float
    status: npt.NDArray[np.int8]

    @property
    def tension(self) -> Float:
        """Tension at the platform end (N): sqrt(H^2 + V_A^2)."""
        return np.hypot(self.H, self.V_A)

    @property
    def ok(self) -> npt.NDArray[np.bool_]:
        """True where the pose was solved."""
        return np.asarray(self.status == 0)


@dataclass(frozen=True)
class FkResult(_FromCore):
    """Forward kinematics of one length set or n of them.

    Attributes
    ----------
    poses : ndarray
        Equilibrium poses [x, y, z, alpha, beta, gamma] (m, rad); NaN where failed.
    H, V_A : ndarray
        End forces at the platform (N), (m,) or (n, m).
    exit_points : ndarray, (m, 3) or (n, m, 3)
        Where each cable leaves its anchor towards the platform (m).
    wrap_angles : ndarray
        Each cable's wrap angle on its pulley (rad), 0 without one.
    iterations : ndarray or int
        Newton iterations, every stage included.
    residual : ndarray or float
        Final scaled statics residual.
    status : ndarray of int8 or int
        0 where solved, else a code of ``fastcable.STATUS``.
    """

    poses: Float
    H: Float
    V_A: Float
    exit_points: Float
    wrap_angles: Float
    iterations: npt.NDArray[np.uint32]
    residual: Float
    status: npt.NDArray[np.int8]

    @property
    def converged(self) -> npt.NDArray[np.bool_]:
        """True where FK converged."""
        return np.asarray(self.status == 0)

    ok = converged


@dataclass(frozen=True)
class WrenchFeasibility(_FromCore):
    """Whether the cables can hold the platform at poses within their tension limits.

    Attributes
    ----------
    feasible : ndarray of bool, () or (n,)
        ``margin >= 0``: the poses IK solves.
    margin : ndarray, () or (n,)
        The largest, over every admissible force distribution (for six
        cables the only one), of the smallest distance of any cable's lowest
        tension above its ``tension_min`` and highest tension below its
        ``tension_max`` (N); ``-inf`` where no catenary can hold the pose
        (a cable would push or sag to the ground), NaN in failed rows.
    status : ndarray of int8
        0 where determined, else a code of ``fastcable.STATUS`` (``on_error="mask"``).
    worst : ndarray of int, () or (n,)
        Under a set of wrenches: the index of the one that sets the margin
        (0 for a single wrench or none).
    """

    feasible: npt.NDArray[np.bool_]
    margin: Float
    status: npt.NDArray[np.int8]
    worst: npt.NDArray[np.intp]


@dataclass(frozen=True)
class ParameterJacobian:
    """How equilibrium poses move with the model's parameters: d pose / d parameter.

    By implicit differentiation of the force balance at each pose (the
    platform's stiffness against each parameter's wrench at fixed geometry),
    the catenary's sag and stretch included. Rows of each array are d[x, y,
    z, alpha, beta, gamma] (m, rad) per unit of the parameter; a leading
    (n,) axis for several poses.

    Attributes
    ----------
    mass : ndarray, (6,) or (n, 6)
        Per kg of platform mass.
    lengths, w, ea : ndarray, (6, m) or (n, 6, m)
        Per metre of each cable's unstrained length, per N/m of its weight,
        per N of its EA.
    anchors, attachments : ndarray, (6, m, 3) or (n, 6, m, 3)
        Per metre of each cable's anchor (inertial frame) and attachment
        point (platform frame) along x, y, z.
    matrix : ndarray, (6, 1 + 9 m) or (n, 6, 1 + 9 m)
        All of them as columns: the mass, then per cable its length, w, EA,
        anchor x, y, z and attachment x, y, z.
    """

    mass: Float
    lengths: Float
    w: Float
    ea: Float
    anchors: Float
    attachments: Float
    matrix: Float

    @classmethod
    def from_matrix(cls, matrix: Float, single: bool) -> ParameterJacobian:
        """The named views of a (n, 6, 1 + 9 m) matrix."""
        n, _, cols = matrix.shape
        per = matrix[:, :, 1:].reshape(n, 6, (cols - 1) // 9, 9)
        return cls(
            mass=_out(matrix[:, :, 0], single),
            lengths=_out(per[..., 0], single),
            w=_out(per[..., 1], single),
            ea=_out(per[..., 2], single),
            anchors=_out(per[..., 3:6], single),
            attachments=_out(per[..., 6:9], single),
            matrix=_out(matrix, single),
        )


class Manipulator:
    """A cable-driven parallel robot with heavy elastic cables: m >= 6 cables, one platform.

    Build one with :func:`fast_model`, :func:`load_model`, :meth:`from_dict`
    or :meth:`from_toml`. Instances are immutable and may be used by several
    threads: setting an attribute raises ``AttributeError``, since the arrays
    and numbers mirror the Rust model, which cannot change. Build another
    robot instead (:func:`fast_model` takes keyword overrides). A robot
    pickles as its configuration, so process pools, joblib and Dask workers
    can take it.

    Attributes
    ----------
    n_cables : int
        The number of cables m.
    anchors : (m, 3) ndarray
        Anchor points B_i (m), inertial frame (with a pulley: its entry
        point P).
    towers : (m, 3) ndarray
        The same array, by the name of FAST's tower tops.
    attachments : (m, 3) ndarray
        Each cable's platform point (m), platform frame.
    platform_points : (k, 3) ndarray
        The distinct platform points a_j (m), platform frame.
    attachment : (m,) ndarray of int
        0-based platform point of each cable: ``attachments = platform_points[attachment]``.
    ea, w : (m,) ndarray
        Axial stiffness EA0 (N) and weight per unstrained metre (N/m).
    tension_min, tension_max : (m,) ndarray
        Each cable's tension limits (N), ``inf`` for no upper limit.
    pulley_radius : (m,) ndarray
        Radius of each cable's pulley at its anchor (m), 0 for a fixed
        exit point; with a pulley ``anchors`` holds its entry point P.
    mass, gravity : float
        Platform mass (kg), g (m/s^2).
    inertia : (3, 3) ndarray or None
        The platform's inertia about its centre of mass in platform axes
        (kg m^2); None for a model without dynamics.
    damping : (m,) ndarray
        Each cable's axial damping BA (N s).
    home : (6,) ndarray
        FK's default starting pose.
    ground : float
        Height of the ground (m), -inf for none: catenary IK raises
        SlackCableError where a cable would sag below it.
    config : dict
        The configuration it was built from (a copy).
    """

    def __init__(self, config: Mapping[str, Any], *, source: str = "config") -> None:
        if not isinstance(config, Mapping):
            raise ValueError(
                f"{source}: a configuration must be a mapping, got {type(config).__name__}"
            )
        r = resolve(config, source)
        self._config = copy.deepcopy(dict(config))
        self._source = source
        self.anchors = r.model.anchors
        self.towers = self.anchors
        self.attachments = r.model.attachments
        self.platform_points = r.platform_points
        self.attachment = r.attachment
        self.ea = r.ea
        self.w = r.w
        self.tension_min = r.tension_min
        self.tension_max = r.tension_max
        self.pulley_radius = r.pulley_radius
        self.n_cables = len(self.anchors)
        self.mass = r.mass
        self.gravity = r.gravity
        self.home = r.home
        self.ground = r.ground
        self.inertia = r.inertia
        self.damping = r.damping
        arrays = (self.anchors, self.attachments, self.platform_points, self.attachment)
        limits = (self.tension_min, self.tension_max, self.pulley_radius)
        for a in (*arrays, self.ea, self.w, *limits, self.home, self.damping):
            a.flags.writeable = False
        if self.inertia is not None:
            self.inertia.flags.writeable = False
        self._core = r.model
        object.__setattr__(self, "_frozen", True)

    def __setattr__(self, name: str, value: Any) -> None:
        if getattr(self, "_frozen", False):
            raise AttributeError(
                f"Manipulator is immutable (its Rust model would not follow): "
                f"build another one instead of setting {name!r}, "
                f"e.g. fc.fast_model(mass=...) or Manipulator.from_dict(...)"
            )
        object.__setattr__(self, name, value)

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"Manipulator is immutable: cannot delete {name!r}")

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the configuration: a process pool, joblib or Dask worker
        rebuilds the same robot (its Rust model is built again from it)."""
        return (_rebuild, (self._config, self._source))

    @property
    def config(self) -> dict[str, Any]:
        """The configuration it was built from (a copy: changing it changes no robot)."""
        return copy.deepcopy(self._config)

    @classmethod
    def from_dict(cls, config: Mapping[str, Any]) -> Manipulator:
        """A robot from a configuration dict (the schema of docs/spec.md, "General robots")."""
        return cls(config, source="config dict")

    @classmethod
    def from_toml(cls, path: str | Path) -> Manipulator:
        """A robot from a TOML file (the schema of docs/spec.md, "General robots")."""
        return cls(load_toml(path), source=str(path))

    @classmethod
    def from_caspr(
        cls,
        bodies_xml: str | Path,
        cables_xml: str | Path,
        cable: Mapping[str, Any],
        *,
        cable_set: str | None = None,
        name: str | None = None,
        inertia_products: Literal["tensor", "cad"] = "tensor",
    ) -> Manipulator:
        """A robot from CASPR's model files (one link, ``cable_ideal`` cables).

        CASPR's ideal cables have no stiffness or weight: ``cable`` gives
        the ``[cable]`` table (``ea_n`` or ``diameter_m`` with
        ``youngs_modulus_pa``; ``weight_n_per_m`` or ``density_kg_per_m``).
        See :func:`fastcable.caspr.caspr_config` for the arguments and how
        CASPR's frames, angles and inertia map onto fastcable's.
        """
        config = caspr_config(
            bodies_xml,
            cables_xml,
            cable,
            cable_set=cable_set,
            name=name,
            inertia_products=inertia_products,
        )
        return cls(config, source=f"{bodies_xml} and {cables_xml}")

    def to_toml(self, path: str | Path) -> None:
        """Write the robot's configuration as a model file :meth:`from_toml` reads back."""
        write_toml(self._config, path)

    @property
    def weight(self) -> float:
        """Platform weight m g (N)."""
        return self.mass * self.gravity

    @property
    def has_limits(self) -> bool:
        """Whether any cable has a tension limit beyond tautness (t_min > 0 or t_max < inf)."""
        return bool(np.any(self.tension_min > 0.0) or np.any(np.isfinite(self.tension_max)))

    def without_limits(self) -> Manipulator:
        """The same robot with every cable's tension limits lifted (0 to infinity).

        IK then only asks every cable to pull; the kinematics of a pose it
        solves are those of the limited robot wherever that one solves it
        too (for six cables; with more the distribution may differ).
        """
        cfg = self.config
        for table in [cfg.get("cable", {}), *cfg.get("cables", [])]:
            table.pop("tension_min_n", None)
            table.pop("tension_max_n", None)
        return Manipulator(cfg, source="a robot without tension limits")

    def __repr__(self) -> str:
        name = self._config.get("model", {}).get("name")
        named = f"{name!r}, " if name else ""
        return (
            f"Manipulator({named}{self.n_cables} cables, mass={self.mass} kg, "
            f"EA={self.ea[0]:.6g} N, w={self.w[0]:.6g} N/m, "
            f"{len(self.platform_points)} platform points)"
        )

    def ik(
        self,
        poses: npt.ArrayLike,
        cable: CableName = "catenary",
        *,
        on_error: OnError = "raise",
        tolerance: float = 1e-12,
        max_iterations: int = 60,
        distribution: Distribution = "min_norm",
    ) -> IkResult:
        """Inverse kinematics: the unstrained lengths that hold the platform at ``poses``.

        Parameters
        ----------
        poses : array_like, (6,) or (n, 6)
            [x, y, z, alpha, beta, gamma] (m, rad).
        cable : {"catenary", "line"}
            Cable model: Irvine's elastic catenary (exact) or the straight line.
        on_error : {"raise", "mask"}
            Raise for the first failed row (``.row`` says which), or mark failed
            rows with NaN and a non-zero ``status``.
        tolerance : float
            Relative tolerance of the cable equations.
        max_iterations : int
            Bound on Newton iterations.
        distribution : {"min_norm", "closest_to_mean"}
            How a redundant robot (m > 6) shares the load: the tensions of
            least squared norm, or closest to the middle of each cable's
            limits, under the equilibrium and the limits (a strictly convex
            QP). Six cables have one distribution, checked against the limits.

        Raises
        ------
        ValueError, SlackCableError, SingularConfigurationError, ConvergenceError
        """
        tol, its_max = check_options(tolerance, max_iterations)
        if on_error == "raise":
            pose = as_row(poses, "poses", 6)
            if pose is not None:
                solution = self._core.ik_pose(
                    pose,
                    check_cable(cable),
                    tolerance=tol,
                    max_iterations=its_max,
                    distribution=check_distribution(distribution),
                )
                return _single(IkResult, solution)
        q, single = as_rows6(poses, "poses")
        out = self._core.ik(
            q,
            check_cable(cable),
            tolerance=tol,
            max_iterations=its_max,
            raise_errors=raise_errors(on_error),
            distribution=check_distribution(distribution),
        )
        return IkResult(**{k: _out(v, single) for k, v in out.items()})

    def fk(
        self,
        lengths: npt.ArrayLike,
        cable: CableName = "catenary",
        guess: npt.ArrayLike | None = None,
        *,
        sequence: bool = False,
        on_error: OnError = "raise",
        tolerance: float = 1e-11,
        max_iterations: int = 60,
    ) -> FkResult:
        """Forward kinematics: where the platform hangs on cables of unstrained ``lengths``.

        Parameters
        ----------
        lengths : array_like, (m,) or (n, m)
            Unstrained lengths l0 (m).
        cable : {"catenary", "line"}
            Cable model.
        guess : array_like, (6,) or (n, 6), optional
            Starting pose(s). Default: the line model's FK from the model's
            home pose (for the catenary), the home pose (for the line).
        sequence : bool
            Treat rows as an ordered trajectory: each row starts from the
            previous row's solution (serial), the first from ``guess`` (one
            pose; several raise ``ValueError``). Otherwise rows are
            independent and run in parallel.
        on_error, max_iterations
            As for :meth:`ik`.
        tolerance : float
            The accuracy of the answer's pose: m for its position, rad for
            its angles. FK stops after a full Newton step shorter than this,
            which leaves an error far below it (the convergence is
            quadratic), or where the statics are solved to rounding. The
            iterates do not depend on it, so a looser tolerance takes the
            same path and stops sooner: on FAST 40 m, 1e-2 (a centimetre)
            takes 10.7 iterations on average, the default 12.5 (the start's
            included; ``benches/fk_tolerance.py``). Below the rounding floor
            the floor is what it returns.

        Raises
        ------
        ValueError, SlackCableError, SingularConfigurationError, ConvergenceError
        """
        tol, its_max = check_options(tolerance, max_iterations)
        if on_error == "raise":
            row = as_row(lengths, "lengths", self.n_cables)
            start = None if guess is None else as_row(guess, "guess", 6)
            if row is not None and (guess is None or start is not None):
                solution = self._core.fk_pose(
                    row, check_cable(cable), start, tolerance=tol, max_iterations=its_max
                )
                return _single(FkResult, solution)
        lengths_2d, single = as_rows(lengths, "lengths", self.n_cables)
        if guess is None:
            g = np.zeros((0, 6))
        else:
            g, _ = as_rows6(guess, "guess")
        out = self._core.fk(
            lengths_2d,
            check_cable(cable),
            g,
            sequence=bool(sequence),
            tolerance=tol,
            max_iterations=its_max,
            raise_errors=raise_errors(on_error),
        )
        return FkResult(**{k: _out(v, single) for k, v in out.items()})

    def tracker(
        self,
        cable: CableName = "catenary",
        *,
        tolerance: float = 1e-12,
        max_iterations: int = 60,
        distribution: Distribution = "min_norm",
    ) -> Tracker:
        """A solver for control loops: IK and FK of one pose per call.

        ``trk.ik(q)`` (q (6,)) returns the lengths (m,), ``trk.fk(lengths)``
        the pose (6,), each filling ``out=`` (a float64 array of that shape)
        when given; ``trk.H``, ``trk.V_A`` (m,), ``trk.iterations`` and
        ``trk.residual`` describe the last solve. FK starts from the last two
        calls' poses extrapolated linearly (from the previous pose after one
        call or a jump of more than 5 cm or 50 mrad; from the default start
        on the first call, after ``trk.reset()`` and after a failure). The tracker keeps its own
        scratch state (nothing is allocated in Rust per call) and releases
        the GIL while it solves; use one per thread. Errors raise as
        :meth:`ik` and :meth:`fk` do.

        Parameters
        ----------
        cable, tolerance, max_iterations, distribution
            As for :meth:`ik`.

        Examples
        --------
        >>> import fastcable as fc, numpy as np
        >>> trk = fc.fast_model().tracker()
        >>> lengths = trk.ik(np.array([0.5, 0.0, 8.8, 0.0, 0.0, 0.0]))
        >>> pose = trk.fk(lengths)
        """
        tol, its_max = check_options(tolerance, max_iterations)
        return _core.Tracker(
            self._core,
            check_cable(cable),
            tolerance=tol,
            max_iterations=its_max,
            distribution=check_distribution(distribution),
        )

    def wrench_feasible(
        self,
        poses: npt.ArrayLike,
        cable: CableName = "catenary",
        *,
        wrench: npt.ArrayLike | None = None,
        on_error: OnError = "raise",
        tolerance: float = 1e-12,
        max_iterations: int = 60,
    ) -> WrenchFeasibility:
        """Wrench feasibility of ``poses`` (6,) or (n, 6): ``feasible`` and ``margin`` (N).

        The line model's margin is the linear program over the distributions
        (the unique tensions for six cables), solved exactly by the dual
        simplex method on its six equilibrium rows; the catenary's, for six
        cables, is that of the unique catenary distribution with each
        cable's lowest and highest tension, and for more the same program on
        the catenary equations (sequential linear programming in the cables'
        lowest tensions from the line model's optimum, Newton on the optimal
        face where it is not a vertex, every cable kept taut). Poses no catenary distribution holds get ``-inf``; where
        internal forces can raise every tension without bound, ``+inf``.
        ``feasible`` is where :meth:`ik` succeeds.

        Parameters
        ----------
        poses : array_like, (6,) or (n, 6)
            Poses (m, rad).
        cable : {"catenary", "line"}
            Cable model.
        wrench : array_like, (6,) or (k, 6), optional
            External wrench on the platform besides its weight: force at O'
            (N) and moment about O' (N m), inertial frame (e.g. wind on the
            feed). With k wrenches the platform must hold each of them (one
            at a time, each with its own distribution): the margin is the
            smallest over them and ``worst`` names the one that sets it.
            Default: the weight alone.
        on_error, tolerance, max_iterations
            As for :meth:`ik`.
        """
        tol, its_max = check_options(tolerance, max_iterations)
        if wrench is None:
            loads = _NO_WRENCH
        else:
            loads = np.ascontiguousarray(np.atleast_2d(as_float_array(wrench, "wrench")))
            if loads.ndim != 2 or loads.shape[1] != 6 or loads.shape[0] == 0:
                raise invalid("wrench", loads.shape, "must have shape (6,) or (k, 6), k >= 1")
            if not np.all(np.isfinite(loads)):
                raise invalid("wrench", loads.tolist(), "must be finite")
        if on_error == "raise":
            pose = as_row(poses, "poses", 6)
            if pose is not None:
                value, which = self._core.wrench_margin_pose(
                    pose, check_cable(cable), loads, tolerance=tol, max_iterations=its_max
                )
                return _single(WrenchFeasibility, _MarginPose(value, which))
        q, single = as_rows6(poses, "poses")
        out = self._core.wrench_margin(
            q,
            check_cable(cable),
            loads,
            tolerance=tol,
            max_iterations=its_max,
            raise_errors=raise_errors(on_error),
        )
        margin, worst = out["margin"], out["worst"]
        feasible = np.asarray(margin >= 0.0)
        index = np.where(np.isfinite(worst), worst, 0).astype(np.intp)
        return WrenchFeasibility(
            feasible=_out(feasible, single),
            margin=_out(margin, single),
            status=_out(out["status"], single),
            worst=_out(index, single),
        )

    def stiffness(
        self,
        poses: npt.ArrayLike,
        cable: CableName = "catenary",
        *,
        lengths: npt.ArrayLike | None = None,
        basis: Basis = "euler",
        on_error: OnError = "raise",
        tolerance: float = 1e-12,
    ) -> Float:
        """The platform's stiffness matrix K = -d(wrench)/d(pose) at fixed lengths, (6, 6) or (n, 6, 6).

        The wrench (N, N m about O', inertial frame) is that of the cables and
        the weight on the platform. Each cable's sag and stretch are included.

        Parameters
        ----------
        poses : array_like, (6,) or (n, 6)
            Poses [x, y, z, alpha, beta, gamma] (m, rad).
        cable : {"catenary", "line"}
            Cable model.
        lengths : array_like, (m,) or (n, m), optional
            Unstrained lengths (m); default: the IK of ``poses`` (so the poses
            are equilibria).
        basis : {"euler", "twist"}
            The pose coordinates K differentiates by. ``"euler"``: q =
            [x, y, z, alpha, beta, gamma], K = -dW/dq (not symmetric away from
            zero angles: the angle rates are not a rotation vector).
            ``"twist"``: a displacement of O' and a small rotation vector
            (inertial frame), K = -dW/d(dx, dtheta), equal to K_euler
            blockdiag(I, E^-1) with dtheta = E d(alpha, beta, gamma) but
            computed along the twist itself, so defined at beta = +-pi/2
            too; at an equilibrium it is the Hessian of the potential
            energy, symmetric.
        on_error : {"raise", "mask"}
            Raise for the first failed row (``.row`` says which), or give
            failed rows NaN (with the default lengths, as :meth:`ik` does).
        tolerance : float
            Relative tolerance of the cable equations.
        """
        tol, _ = check_options(tolerance, 60)
        if basis not in ("euler", "twist"):
            raise invalid("basis", basis, 'must be "euler" or "twist"')
        if on_error == "raise":
            pose = as_row(poses, "poses", 6)
            if pose is not None:
                if lengths is None:
                    row: Float | None = self.ik(pose, cable, tolerance=tol).lengths
                else:
                    row = as_row(lengths, "lengths", self.n_cables)
                if row is not None:
                    return self._core.stiffness_pose(
                        pose, row, check_cable(cable), tolerance=tol, twist=basis == "twist"
                    )
        q, single = as_rows6(poses, "poses")
        if lengths is None:
            ik = self.ik(q, cable, on_error=on_error, tolerance=tol)
            lengths_2d = np.atleast_2d(ik.lengths)
        else:
            lengths_2d, _ = as_rows(lengths, "lengths", self.n_cables)
        k = self._core.stiffness(
            q,
            np.require(lengths_2d, requirements=["C", "A"]),
            check_cable(cable),
            tolerance=tol,
            raise_errors=raise_errors(on_error),
            twist=basis == "twist",
        )["stiffness"]
        return _out(k, single)

    def parameter_jacobian(
        self,
        poses: npt.ArrayLike,
        lengths: npt.ArrayLike,
        cable: CableName = "catenary",
        *,
        on_error: OnError = "raise",
        tolerance: float = 1e-12,
    ) -> ParameterJacobian:
        """How the equilibrium ``poses`` of ``lengths`` move with every parameter of the model.

        Parameters
        ----------
        poses : array_like, (6,) or (n, 6)
            Equilibrium poses (m, rad): :meth:`fk`'s answers for ``lengths``.
            At other poses the rates are those of the pose FK's Newton
            would move to, not of an answer.
        lengths : array_like, (m,) or (n, m)
            Unstrained lengths (m).
        cable : {"catenary", "line"}
            Cable model.
        on_error : {"raise", "mask"}
            Raise for the first failed row (``.row`` says which), or give
            failed rows NaN.
        tolerance : float
            Relative tolerance of the cable equations.

        Returns
        -------
        ParameterJacobian
        """
        q, single = as_rows6(poses, "poses")
        lengths_2d, _ = as_rows(lengths, "lengths", self.n_cables)
        tol, _ = check_options(tolerance, 60)
        jac = self._core.parameter_jacobian(
            q,
            lengths_2d,
            check_cable(cable),
            tolerance=tol,
            raise_errors=raise_errors(on_error),
        )
        return ParameterJacobian.from_matrix(jac["matrix"], single)

    def modes(
        self,
        poses: npt.ArrayLike,
        cable: ModeCable = "lumped",
        *,
        lengths: npt.ArrayLike | None = None,
        segments: int | None = None,
        n: int = 12,
        on_error: OnError = "raise",
        tolerance: float = 1e-12,
    ) -> Modes:
        """The undamped modes of the platform on its cables about a static equilibrium.

        See :func:`fastcable.dynamics.modes` (this method calls it).
        """
        return robot_modes(
            self,
            poses,
            cable,
            lengths=lengths,
            segments=segments,
            n=n,
            on_error=on_error,
            tolerance=tolerance,
        )

    def simulate(
        self,
        t: npt.ArrayLike,
        lengths: npt.ArrayLike | Controller,
        cable: ModeCable = "lumped",
        *,
        initial: npt.ArrayLike | None = None,
        wrench: npt.ArrayLike | None = None,
        segments: int | None = None,
        rtol: float | None = None,
        atol: float | None = None,
        max_step: float | None = None,
        payout: Literal["uniform", "end"] = "uniform",
        guess: npt.ArrayLike | None = None,
        integrator: Integrator = "implicit",
    ) -> Simulation:
        """The platform's motion in time, with winches and a wrench.

        See :func:`fastcable.dynamics.simulate` (this method calls it).
        """
        return robot_simulate(
            self,
            t,
            lengths,
            cable,
            initial=initial,
            wrench=wrench,
            segments=segments,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            payout=payout,
            guess=guess,
            integrator=integrator,
        )

    def wrench(
        self,
        poses: npt.ArrayLike,
        lengths: npt.ArrayLike,
        cable: CableName = "catenary",
        *,
        on_error: OnError = "raise",
        tolerance: float = 1e-12,
    ) -> Float:
        """Net wrench (N, N m about O') of cables of ``lengths`` plus weight at ``poses``: (6,) or (n, 6).

        Zero at an equilibrium. ``cable``, ``on_error`` and ``tolerance`` as
        for :meth:`stiffness`.
        """
        q, single = as_rows6(poses, "poses")
        lengths_2d, _ = as_rows(lengths, "lengths", self.n_cables)
        tol, _ = check_options(tolerance, 60)
        w = self._core.stiffness(
            q,
            lengths_2d,
            check_cable(cable),
            wrench=True,
            tolerance=tol,
            raise_errors=raise_errors(on_error),
        )["wrench"]
        return _out(w, single)

    def loaded_lengths(
        self,
        poses: npt.ArrayLike,
        wrenches: npt.ArrayLike,
        cable: CableName = "catenary",
        *,
        tolerance: float = 1e-12,
    ) -> Float:
        """Unstrained lengths that hold ``poses`` with ``wrenches`` applied besides the weight.

        IK of a loaded platform: a known payload, a steady wind, or the
        inertial wrench ``-(m a, I alpha + omega x I omega)`` of a planned
        motion (a feed-forward). Zero wrenches give :meth:`ik`'s lengths.

        Parameters
        ----------
        poses : array_like, (6,) or (n, 6)
            [x, y, z, alpha, beta, gamma] (m, rad).
        wrenches : array_like, (6,) or (n, 6)
            Force (N) and moment about the platform's origin (N m), in the
            inertial frame, one per pose.
        cable : {"catenary", "line"}
        tolerance : float
            Relative tolerance of the cable equations.

        Returns
        -------
        ndarray, (m,) or (n, m)
            Unstrained lengths (m).

        Raises
        ------
        ValueError, SlackCableError, SingularConfigurationError, ConvergenceError
            As :meth:`ik` with ``on_error="raise"``; ``.row`` names the pose.
        """
        q, single = as_rows6(poses, "poses")
        w, _ = as_rows6(wrenches, "wrenches")
        if w.shape != q.shape:
            raise invalid("wrenches", w.shape, f"must be one (6,) row per pose: {q.shape}")
        tol, _ = check_options(tolerance, 60)
        out = self._core.ik_loaded(q, w, check_cable(cable), tolerance=tol)
        return _out(out, single)


def _rebuild(config: dict[str, Any], source: str) -> Manipulator:
    """A pickled :class:`Manipulator` from its configuration."""
    return Manipulator(config, source=source)


def euler_rates_to_rotation(poses: npt.ArrayLike) -> Float:
    """E (n, 3, 3): the small rotation vector (inertial frame) of Euler-angle
    steps, dtheta = E d(alpha, beta, gamma), for R = Rz(gamma) Ry(beta) Rx(alpha).

    Its columns are the axes the three angles turn about: R_z(gamma) R_y(beta)
    e_x, R_z(gamma) e_y and e_z. Singular at beta = +-pi/2.
    """
    q = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    beta, gamma = q[:, 4], q[:, 5]
    cb, sb, cg, sg = np.cos(beta), np.sin(beta), np.cos(gamma), np.sin(gamma)
    e = np.zeros((len(q), 3, 3))
    e[:, :, 0] = np.stack([cg * cb, sg * cb, -sb], axis=-1)
    e[:, :, 1] = np.stack([-sg, cg, np.zeros_like(cg)], axis=-1)
    e[:, 2, 2] = 1.0
    return e


def fast_model(**overrides: Any) -> Manipulator:
    """The FAST 40 m similarity model (the paper's Table 1), with keyword overrides.

    Overrides (SI units): ``mass``, ``platform_radius``, ``tower_radius``,
    ``tower_height``, ``cable_diameter``, ``cable_density``,
    ``youngs_modulus``, ``gravity``, ``ground`` (None: no ground), ``tension_min``,
    ``tension_max``, ``pulley_radius`` (a pulley at every tower top, the
    tower point its entry point), ``home``; or an explicit geometry with all
    of ``towers`` (m, 3), ``platform_points`` (k, 3) and ``attachment`` (m,).

    Examples
    --------
    >>> import fastcable as fc
    >>> robot = fc.fast_model(mass=250.0)
    >>> with_pulleys = fc.fast_model(pulley_radius=0.15)
    """
    return Manipulator(with_overrides(fast_config(), overrides), source="fast_model")


def models() -> list[str]:
    """The names of the shipped models, for :func:`load_model`.

    Examples
    --------
    >>> import fastcable as fc
    >>> fc.models()[0]
    'fast-40m'
    """
    return model_names()


def load_model(name: str) -> Manipulator:
    """A shipped model by name (see :func:`models`); ``"fast-40m"`` is :func:`fast_model`.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the shipped ones).
    """
    config, source = model_config(name)
    return Manipulator(config, source=source)

"""Batches on Dask: IK, FK, wrench feasibility and modes of many rows, block by block.

Each function takes a Dask array of rows, chunked along the rows, and
returns a result of Dask arrays with the fields, shapes and dtypes of the
in-process batch (:class:`IkResult`, :class:`FkResult`,
:class:`WrenchFeasibility`, :class:`Modes`). Nothing is
solved until it is computed; then every block of rows is one task on a
worker, which calls the robot's own batch method on it (the robot travels
as its configuration, :meth:`Manipulator.__reduce__`),
and the result's fields are split from that one solve. Rows are independent
and a batch's answer does not depend on how it is split, so the computed
fields are bit for bit those of the in-process batch.

This module needs the ``distributed`` extra (``pip install
"fastcable[distributed]"``); ``import fastcable`` does not import it.

>>> import dask.array as da
>>> import numpy as np
>>> import fastcable as fc
>>> import fastcable.distributed as fcd
>>> robot = fc.fast_model()
>>> poses = da.from_array(np.tile(robot.home, (1000, 1)), chunks=(250, 6))
>>> lengths = fcd.ik(robot, poses).lengths.compute()
"""

from __future__ import annotations

import importlib
import operator
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar, Final, Generic, TypeVar

import numpy as np
import numpy.typing as npt

from fastcable._arrays import CableName, as_float_array, invalid
from fastcable._extras import require
from fastcable.dynamics import ModeCable, Modes
from fastcable.manipulator import FkResult, IkResult, Manipulator, WrenchFeasibility

require("fastcable.distributed", "dask", "dask.array", extra="distributed")

# Dask's annotations are incomplete: at this boundary it is ``Any``.
dask: Any = importlib.import_module("dask")
da: Any = importlib.import_module("dask.array")

__all__ = [
    "BLOCK_ROWS",
    "DaskFkResult",
    "DaskIkResult",
    "DaskModes",
    "DaskWrenchFeasibility",
    "fk",
    "ik",
    "modes",
    "wrench_feasible",
]

#: Rows per block when a numpy array (or anything array-like but not a Dask
#: array) is given: it is wrapped with ``da.from_array(x, chunks=(BLOCK_ROWS, -1))``.
BLOCK_ROWS: Final[int] = 10_000

#: A ``dask.array.Array`` (typed ``Any``, as the module binds dask).
DaskArray = Any


_T = TypeVar("_T")


class _DaskResult(Generic[_T]):
    """The fields of an in-process result ``_T`` as Dask arrays, and their computation."""

    #: The in-process result class whose fields these are.
    result: ClassVar[type[Any]]

    def _compute(self, **kwargs: Any) -> _T:
        names = [f.name for f in fields(self)]  # type: ignore[arg-type]
        values = dask.compute(*(getattr(self, name) for name in names), **kwargs)
        answer: _T = self.result(**dict(zip(names, values, strict=True)))
        return answer


@dataclass(frozen=True)
class DaskIkResult(_DaskResult[IkResult]):
    """:class:`IkResult` of n poses as Dask arrays (n rows, chunked as the poses).

    Attributes
    ----------
    lengths, H, V_A, span, height, chord, active, wrap_angles : dask.array.Array, (n, m)
        As :class:`IkResult` (m, N, m, m, m, -, rad).
    exit_points : dask.array.Array, (n, m, 3)
        Where each cable leaves its anchor towards the platform (m).
    iterations : dask.array.Array of uint32, (n,)
        Newton iterations.
    residual : dask.array.Array, (n,)
        Final scaled residual.
    status : dask.array.Array of int8, (n,)
        0 where solved, else a code of ``fastcable.STATUS`` (``on_error="mask"``).
    """

    result: ClassVar[type[Any]] = IkResult

    lengths: DaskArray
    H: DaskArray
    V_A: DaskArray
    span: DaskArray
    height: DaskArray
    chord: DaskArray
    active: DaskArray
    exit_points: DaskArray
    wrap_angles: DaskArray
    iterations: DaskArray
    residual: DaskArray
    status: DaskArray

    def compute(self, **kwargs: Any) -> IkResult:
        """Every field computed in one ``dask.compute`` call: the in-process :class:`IkResult`.

        Each block of rows is solved once for all the fields. ``kwargs`` go to
        ``dask.compute`` (e.g. ``scheduler=``); with a ``distributed.Client``
        active, its cluster computes them.

        Raises
        ------
        ValueError, SlackCableError, SingularConfigurationError, ConvergenceError
            With ``on_error="raise"``, the error of a failed row, its ``.row``
            (and the message's row) counted over the whole array; where several
            rows fail, the one reported is that of the first block to fail,
            not necessarily the first failing row.
        """
        return self._compute(**kwargs)

    @property
    def tension(self) -> DaskArray:
        """Tension at the platform end (N), (n, m): sqrt(H^2 + V_A^2)."""
        return np.hypot(self.H, self.V_A)

    @property
    def ok(self) -> DaskArray:
        """True where the pose was solved, (n,)."""
        return self.status == 0


@dataclass(frozen=True)
class DaskFkResult(_DaskResult[FkResult]):
    """:class:`FkResult` of n length sets as Dask arrays.

    Attributes
    ----------
    poses : dask.array.Array, (n, 6)
        Equilibrium poses (m, rad); NaN where failed.
    H, V_A, wrap_angles : dask.array.Array, (n, m)
        End forces at the platform (N) and wrap angles (rad).
    exit_points : dask.array.Array, (n, m, 3)
        Where each cable leaves its anchor towards the platform (m).
    iterations : dask.array.Array of uint32, (n,)
        Newton iterations, every stage included.
    residual : dask.array.Array, (n,)
        Final scaled statics residual.
    status : dask.array.Array of int8, (n,)
        0 where solved, else a code of ``fastcable.STATUS``.
    """

    result: ClassVar[type[Any]] = FkResult

    poses: DaskArray
    H: DaskArray
    V_A: DaskArray
    exit_points: DaskArray
    wrap_angles: DaskArray
    iterations: DaskArray
    residual: DaskArray
    status: DaskArray

    def compute(self, **kwargs: Any) -> FkResult:
        """Every field in one ``dask.compute`` call: the in-process :class:`FkResult`
        (as :meth:`DaskIkResult.compute`)."""
        return self._compute(**kwargs)

    @property
    def converged(self) -> DaskArray:
        """True where FK converged, (n,)."""
        return self.status == 0

    ok = converged


@dataclass(frozen=True)
class DaskWrenchFeasibility(_DaskResult[WrenchFeasibility]):
    """:class:`WrenchFeasibility` of n poses as Dask arrays, each (n,).

    Attributes
    ----------
    feasible : dask.array.Array of bool
        ``margin >= 0``.
    margin : dask.array.Array
        The wrench-feasibility margin (N); ``-inf`` where no catenary holds
        the pose, NaN in failed rows.
    status : dask.array.Array of int8
        0 where determined, else a code of ``fastcable.STATUS``.
    worst : dask.array.Array of int
        Under a set of wrenches, the index of the one that sets the margin.
    """

    result: ClassVar[type[Any]] = WrenchFeasibility

    feasible: DaskArray
    margin: DaskArray
    status: DaskArray
    worst: DaskArray

    def compute(self, **kwargs: Any) -> WrenchFeasibility:
        """Every field in one ``dask.compute`` call: the in-process :class:`WrenchFeasibility`
        (as :meth:`DaskIkResult.compute`)."""
        return self._compute(**kwargs)


@dataclass(frozen=True)
class DaskModes(_DaskResult[Modes]):
    """:class:`Modes` at n poses as Dask arrays (k modes per pose).

    The batch's fields: a batch has no ``nodes`` or ``node_shapes`` (the
    computed :class:`Modes` has them ``None``).

    Attributes
    ----------
    frequency_hz, platform_energy : dask.array.Array, (n, k)
        Natural frequencies (Hz), ascending, and the platform's share of
        each mode's kinetic energy.
    platform_shape : dask.array.Array, (n, k, 6)
        Each mode's platform part (m, rad) at unit modal mass.
    cable_energy, out_of_plane : dask.array.Array, (n, k, m)
        Each cable's share, and the part of it out of the cable's plane.
    cable : dask.array.Array of int, (n, k)
        The cable holding the largest share of each mode (0-based).
    pose : dask.array.Array, (n, 6)
        The equilibrium the modes are about.
    segments : dask.array.Array, (n,)
        Segments per cable of the lumped model (0 for the quasi-static).
    status : dask.array.Array of int8, (n,)
        0 where solved (see ``on_error="mask"``).
    """

    result: ClassVar[type[Any]] = Modes

    frequency_hz: DaskArray
    platform_shape: DaskArray
    platform_energy: DaskArray
    cable_energy: DaskArray
    out_of_plane: DaskArray
    cable: DaskArray
    pose: DaskArray
    segments: DaskArray
    status: DaskArray

    def compute(self, **kwargs: Any) -> Modes:
        """Every field in one ``dask.compute`` call: the in-process :class:`Modes`
        (as :meth:`DaskIkResult.compute`)."""
        return self._compute(**kwargs)


def ik(
    robot: Manipulator,
    poses: npt.ArrayLike | DaskArray,
    cable: CableName = "catenary",
    **options: Any,
) -> DaskIkResult:
    """Inverse kinematics of n poses on Dask: :meth:`Manipulator.ik` per block.

    Parameters
    ----------
    robot : Manipulator
        The robot; each worker rebuilds it from its configuration once.
    poses : dask.array.Array, (n, 6)
        [x, y, z, alpha, beta, gamma] (m, rad), chunked along the rows (the
        columns are made one chunk). A numpy array (or anything array-like)
        is wrapped in blocks of :data:`BLOCK_ROWS` rows.
    cable : {"catenary", "line"}
        Cable model.
    **options
        ``on_error``, ``tolerance``, ``max_iterations``, ``distribution``: as
        for :meth:`Manipulator.ik`, checked here.
        With ``on_error="raise"`` (the default) a failed row raises when the
        result is computed (see :meth:`DaskIkResult.compute`); with
        ``"mask"`` failed rows get NaN and their ``status``.

    Returns
    -------
    DaskIkResult
        Lazy; ``.compute()`` gives the :class:`IkResult` that
        ``robot.ik`` gives for the same poses, bit for bit.

    Raises
    ------
    ValueError
        Naming the argument: poses not (n, 6), unknown chunk sizes, or an
        option the in-process method refuses.
    """
    return _map(robot, "ik", DaskIkResult, ("poses", poses, 6), {}, (cable,), options)


def fk(
    robot: Manipulator,
    lengths: npt.ArrayLike | DaskArray,
    cable: CableName = "catenary",
    guess: npt.ArrayLike | DaskArray | None = None,
    **options: Any,
) -> DaskFkResult:
    """Forward kinematics of n length sets on Dask: :meth:`Manipulator.fk` per block.

    Parameters
    ----------
    robot : Manipulator
        The robot.
    lengths : dask.array.Array, (n, m)
        Unstrained lengths l0 (m), chunked along the rows; array-like input
        is wrapped as for :func:`ik`.
    cable : {"catenary", "line"}
        Cable model.
    guess : array_like or dask.array.Array, (6,) or (n, 6), optional
        Starting poses: one for every row, or one per row (split as
        ``lengths`` is). Default: as for :meth:`Manipulator.fk`.
    **options
        ``on_error``, ``tolerance``, ``max_iterations``: as for
        :meth:`Manipulator.fk`. ``sequence=True``
        (each row from the previous row's answer) is serial across the rows
        and is refused.

    Returns
    -------
    DaskFkResult
        Lazy; ``.compute()`` gives ``robot.fk``'s :class:`FkResult`, bit for bit.

    Raises
    ------
    ValueError
        Naming the argument: lengths not (n, m), guess not (6,) or (n, 6),
        ``sequence=True``, or an option the in-process method refuses.
    """
    if options.get("sequence", False):
        raise invalid(
            "sequence",
            options["sequence"],
            "a sequence starts each row from the previous one's answer: it does not split "
            "into blocks; use Manipulator.fk",
        )
    aligned = {"guess": (guess, 6, True)} if guess is not None else {}
    return _map(
        robot,
        "fk",
        DaskFkResult,
        ("lengths", lengths, robot.n_cables),
        aligned,
        (cable,),
        options,
    )


def wrench_feasible(
    robot: Manipulator,
    poses: npt.ArrayLike | DaskArray,
    cable: CableName = "catenary",
    **options: Any,
) -> DaskWrenchFeasibility:
    """Wrench feasibility of n poses on Dask: :meth:`Manipulator.wrench_feasible` per block.

    Parameters
    ----------
    robot : Manipulator
        The robot.
    poses : dask.array.Array, (n, 6)
        Poses (m, rad), chunked along the rows; array-like input is wrapped
        as for :func:`ik`.
    cable : {"catenary", "line"}
        Cable model.
    **options
        ``wrench`` ((6,) or (k, 6), every pose holds each of them),
        ``on_error``, ``tolerance``, ``max_iterations``: as for
        :meth:`Manipulator.wrench_feasible`.

    Returns
    -------
    DaskWrenchFeasibility
        Lazy; ``.compute()`` gives ``robot.wrench_feasible``'s
        :class:`WrenchFeasibility`, bit for bit.

    Raises
    ------
    ValueError
        Naming the argument: poses not (n, 6), or an option the in-process
        method refuses.
    """
    return _map(
        robot,
        "wrench_feasible",
        DaskWrenchFeasibility,
        ("poses", poses, 6),
        {},
        (cable,),
        options,
    )


def modes(
    robot: Manipulator,
    poses: npt.ArrayLike | DaskArray,
    cable: ModeCable = "lumped",
    *,
    lengths: npt.ArrayLike | DaskArray | None = None,
    **options: Any,
) -> DaskModes:
    """Undamped modes at n poses on Dask: :meth:`Manipulator.modes` per block.

    Parameters
    ----------
    robot : Manipulator
        A model with a platform inertia.
    poses : dask.array.Array, (n, 6)
        Poses (m, rad), chunked along the rows; array-like input is wrapped
        as for :func:`ik`. A lumped model's row costs milliseconds, a
        thousand times an IK row: choose smaller blocks.
    cable : {"lumped", "catenary", "line"}
        The cables' model.
    lengths : array_like or dask.array.Array, (n, m), optional
        Unstrained lengths (m), one row per pose (split as ``poses`` is).
        Default: IK's at ``poses``.
    **options
        ``segments``, ``n``, ``on_error``, ``tolerance``: as for
        :func:`fastcable.dynamics.modes`.

    Returns
    -------
    DaskModes
        Lazy; ``.compute()`` gives ``robot.modes``'s :class:`Modes`, bit for bit.

    Raises
    ------
    ValueError
        Naming the argument: poses not (n, 6), lengths not (n, m), a model
        without inertia, or an option the in-process method refuses.
    """
    aligned = {"lengths": (lengths, robot.n_cables, False)} if lengths is not None else {}
    return _map(robot, "modes", DaskModes, ("poses", poses, 6), aligned, (cable,), options)


def _as_rows(x: Any, name: str, width: int) -> DaskArray:
    """``x`` as an (n, width) Dask array whose columns are one chunk and whose
    row chunks are known."""
    if not isinstance(x, da.Array):
        a = as_float_array(x, name)
        if a.ndim != 2 or a.shape[1] != width:
            raise invalid(name, a.shape, f"must have shape (n, {width})")
        return da.from_array(a, chunks=(BLOCK_ROWS, -1))
    if x.ndim != 2 or x.shape[1] != width:
        raise invalid(name, x.shape, f"must have shape (n, {width})")
    if any(np.isnan(c) for c in x.chunks[0]):
        raise invalid(
            name, x.shape, "has unknown chunk sizes: call .compute_chunk_sizes() on it first"
        )
    return x.rechunk({1: -1})


def _like(x: Any, name: str, width: int, rows: DaskArray, broadcast: bool) -> Any:
    """A per-row argument split as ``rows`` is, or (``broadcast``, one row)
    the numpy row that every block receives whole."""
    if not isinstance(x, da.Array):
        a = as_float_array(x, name)
        if broadcast and a.shape in ((width,), (1, width)):
            return a
        x = a
    shape = f"(n, {width}) with n = {rows.shape[0]}"
    if x.ndim != 2 or x.shape[0] != rows.shape[0] or x.shape[1] != width:
        raise invalid(
            name, x.shape, f"must have shape ({width},) or {shape}" if broadcast else shape
        )
    if isinstance(x, da.Array):
        return x.rechunk((rows.chunks[0], -1))
    return da.from_array(x, chunks=(rows.chunks[0], -1))


def _solve_block(
    block: npt.NDArray[np.float64],
    *row_args: npt.NDArray[np.float64],
    robot: Manipulator,
    method: str,
    args: tuple[Any, ...],
    options: Mapping[str, Any],
    row_names: tuple[str, ...],
    names: tuple[str, ...],
    block_info: Mapping[Any, Any] | None = None,
) -> tuple[npt.NDArray[Any], ...]:
    """One block's solve on a worker: the robot's batch method, every field of its result."""
    start = 0 if block_info is None else int(block_info[0]["array-location"][0][0])
    kwargs = {**options, **dict(zip(row_names, row_args, strict=True))}
    try:
        result = getattr(robot, method)(block, *args, **kwargs)
    except Exception as exc:
        _count_from(exc, start)
        raise
    return tuple(getattr(result, name) for name in names)


def _count_from(exc: Exception, start: int) -> None:
    """Make a batch error's row (``.row`` and the message's ``(row i)``) count
    from the whole array's first row instead of the block's."""
    row = getattr(exc, "row", None)
    if start == 0 or not isinstance(row, int | np.integer):
        return
    total = start + int(row)
    exc.row = total  # type: ignore[attr-defined]
    if len(exc.args) == 1 and isinstance(exc.args[0], str):
        exc.args = (exc.args[0].replace(f"(row {row})", f"(row {total})"),)


_K = TypeVar("_K", bound=_DaskResult[Any])


def _map(
    robot: Manipulator,
    method: str,
    kind: type[_K],
    primary: tuple[str, Any, int],
    per_row: Mapping[str, tuple[Any, int, bool]],
    args: tuple[Any, ...],
    options: dict[str, Any],
) -> _K:
    """``robot.<method>`` over the row blocks of ``primary``: one solve task per
    block, and per field a task taking it from that block's solve."""
    if not isinstance(robot, Manipulator):
        raise TypeError(f"robot must be a fastcable.Manipulator, not {type(robot).__name__}")
    name, value, width = primary
    rows = _as_rows(value, name, width)
    split: dict[str, DaskArray] = {}
    whole: dict[str, Any] = {}
    for arg, (x, w, broadcast) in per_row.items():
        y = _like(x, arg, w, rows, broadcast)
        (split if isinstance(y, da.Array) else whole)[arg] = y
    options = {**options, **whole}
    # The in-process method on no rows checks the arguments here, before any
    # task is built, and gives each field's dtype and trailing shape.
    empty = getattr(robot, method)(
        np.zeros((0, width)),
        *args,
        **options,
        **{arg: np.zeros((0, y.shape[1])) for arg, y in split.items()},
    )
    names = tuple(f.name for f in fields(kind))  # type: ignore[arg-type]
    token = dask.base.tokenize(robot.config, method, rows, args, options, split)
    robot_key = dask.delayed(robot, pure=True)
    solved = da.map_blocks(
        _solve_block,
        rows,
        *split.values(),
        robot=robot_key,
        method=method,
        args=args,
        options=options,
        row_names=tuple(split),
        names=names,
        name=f"fastcable-{method}-{token}",
        drop_axis=1,
        chunks=(rows.chunks[0],),
        dtype=object,
        meta=np.empty((0,), dtype=object),
    )
    out: dict[str, DaskArray] = {}
    for i, field in enumerate(names):
        like = np.asarray(getattr(empty, field))
        trailing = like.shape[1:]
        out[field] = solved.map_blocks(
            operator.itemgetter(i),
            name=f"fastcable-{method}-{field}-{token}",
            new_axis=list(range(1, 1 + len(trailing))) or None,
            chunks=(rows.chunks[0], *((s,) for s in trailing)),
            dtype=like.dtype,
            meta=np.empty((0,) * like.ndim, dtype=like.dtype),
        )
    return kind(**out)

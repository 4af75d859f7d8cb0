"""Dynamics of a platform on heavy cables: its modes, and its motion in time.

Three models of the cables (the argument ``cable``):

* ``"lumped"``: each cable's free span is N equal segments whose nodes carry
  its mass (interior nodes w l0 / (N g), the platform end's half riding on
  the platform at its attachment); each segment an axial spring that only
  pulls. The platform's modes and the cables' string modes come out
  together. As N grows the frequencies converge as N^-2 to those of the
  continuous sagging cables, and the lumped model's static equilibrium to
  Irvine's catenary.
* ``"catenary"`` and ``"line"`` (quasi-static): the cables massless in their
  static shape; the modes are the eigenpairs of the sag-aware stiffness
  (:meth:`Manipulator.stiffness`, ``basis="twist"``) with the platform's mass
  matrix ``diag(m I, R J R^T)``.

Mode coordinates: the platform's displacement of its centre of mass and its
small rotation vector (inertial frame), then the cables' node displacements;
each mode is normalised to unit modal mass. Over a pulley the free span
starts at the exit point of the static solution, held fixed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from fastcable import _core
from fastcable._arrays import OnError, as_row, as_rows, as_rows6, check_options, invalid

if TYPE_CHECKING:
    from fastcable.manipulator import Manipulator

__all__ = [
    "SIMULATE_SEGMENTS",
    "CableModes",
    "Controller",
    "ModeCable",
    "Modes",
    "Simulation",
    "TensionViolation",
    "cable_modes",
    "modes",
    "simulate",
    "simulate_batch",
]

Float = npt.NDArray[np.float64]
ModeCable = Literal["lumped", "catenary", "line"]


@dataclass(frozen=True)
class Modes:
    """Undamped modes at one pose (arrays (k, ...)) or at n poses ((n, k, ...)).

    Attributes
    ----------
    frequency_hz : ndarray, (k,) or (n, k)
        Natural frequencies (Hz), ascending.
    platform_shape : ndarray, (k, 6) or (n, k, 6)
        Each mode's platform part (dx in m, rotation vector in rad, inertial
        frame) for the mode normalised to unit modal mass.
    platform_energy : ndarray, (k,) or (n, k)
        The share of each mode's kinetic energy in the platform (with the
        cables' end masses it carries); 1 for the quasi-static models.
    cable_energy : ndarray, (k, m) or (n, k, m)
        The share in each cable's nodes; zero for the quasi-static models.
    out_of_plane : ndarray, (k, m) or (n, k, m)
        Of each cable's share, the part moving out of its vertical plane
        (0: in-plane motion, 1: out-of-plane).
    cable : ndarray of int, (k,) or (n, k)
        The cable holding the largest share of each mode (0-based).
    pose : ndarray, (6,) or (n, 6)
        The equilibrium the modes are about (the lumped model's own).
    segments : int or ndarray
        Segments per cable of the lumped model (0 for the quasi-static).
    status : ndarray of int8, () or (n,)
        0 where solved (see ``on_error="mask"``).
    nodes, node_shapes : ndarray or None
        One pose of the lumped model only: every cable's nodes at rest
        (m, N + 1, 3) from the platform to the fixed end, and each mode's
        displacement of them (k, m, N + 1, 3).
    """

    frequency_hz: Float
    platform_shape: Float
    platform_energy: Float
    cable_energy: Float
    out_of_plane: Float
    cable: npt.NDArray[np.intp]
    pose: Float
    segments: Any
    status: Any
    nodes: Float | None = None
    node_shapes: Float | None = None

    @property
    def direction(self) -> npt.NDArray[np.str_]:
        """Of the cable holding most of each mode, "in-plane" or "out-of-plane"."""
        share = np.take_along_axis(self.out_of_plane, self.cable[..., None], axis=-1)[..., 0]
        return np.where(share > 0.5, "out-of-plane", "in-plane")


@dataclass(frozen=True)
class CableModes:
    """The modes of one cable with both ends fixed.

    Attributes
    ----------
    in_plane_hz, out_of_plane_hz : ndarray, (n,)
        Natural frequencies (Hz), ascending: motions in the cable's vertical
        plane and across it.
    segments : int
        Segments of the converged lumped cable.
    H, V_A : float
        The static horizontal tension and vertical force at A (N).
    """

    in_plane_hz: Float
    out_of_plane_hz: Float
    segments: int
    H: float
    V_A: float


def _check_count(n: object, name: str = "n") -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise invalid(name, n, "must be a positive integer")
    return int(n)


def _check_segments(segments: object) -> int | None:
    if segments is None:
        return None
    if isinstance(segments, bool) or not isinstance(segments, int | np.integer) or segments < 2:
        raise invalid("segments", segments, "must be an integer >= 2 (or None: converged)")
    return int(segments)


def modes(
    robot: Manipulator,
    poses: npt.ArrayLike,
    cable: ModeCable = "lumped",
    *,
    lengths: npt.ArrayLike | None = None,
    segments: int | None = None,
    n: int = 12,
    on_error: OnError = "raise",
    tolerance: float = 1e-12,
) -> Modes:
    """The ``n`` lowest undamped modes of ``robot`` about a static equilibrium.

    Parameters
    ----------
    robot : Manipulator
        A model with a platform inertia (``platform.inertia_kg_m2``).
    poses : array_like, (6,) or (p, 6)
        Poses [x, y, z, alpha, beta, gamma] (m, rad).
    cable : {"lumped", "catenary", "line"}
        The cables' model (see the module's description).
    lengths : array_like, (m,) or (p, m), optional
        Unstrained lengths (m). Default: IK's at ``poses`` (with the
        catenary for ``"lumped"``), so that ``poses`` are the quasi-static
        equilibria; the lumped model finds its own, which tends to them as
        the segments grow. Given lengths are first taken to their
        equilibrium by FK from ``poses``.
    segments : int, optional
        Segments per cable of the lumped model; default: doubled from 8 until
        every frequency reported changes by less than 1e-4 (relative).
    n : int
        How many modes (at most 6 for the quasi-static models).
    on_error : {"raise", "mask"}
        Raise for the first failed row, or give failed rows NaN and a status.
    tolerance : float
        Relative tolerance of the cable equations.

    Returns
    -------
    Modes

    Raises
    ------
    ValueError
        For bad input, or a model without inertia (naming ``inertia_kg_m2``).
    fastcable.ConvergenceError
        Where the equilibrium is not stable or the segments do not converge.
    """
    if robot.inertia is None:
        raise invalid("inertia_kg_m2", None, "the model has no platform inertia: dynamics need it")
    if cable not in ("lumped", "catenary", "line"):
        raise invalid("cable", cable, 'must be "lumped", "catenary" or "line"')
    count = _check_count(n)
    seg = _check_segments(segments)
    tol, _ = check_options(tolerance, 60)
    statics = "catenary" if cable == "lumped" else cable
    # Tension limits are no physics of the motion: six cables have one
    # distribution, so their equilibrium lengths need not respect them.
    if robot.has_limits and robot.n_cables == 6:
        robot_ik = robot.without_limits()
    else:
        robot_ik = robot
    if on_error == "raise" and lengths is None:
        pose = as_row(poses, "poses", 6)
        if pose is not None:
            row = robot_ik.ik(pose, statics, tolerance=tol).lengths
            return _one(robot, pose, row, cable, count, seg, tol)
    q, single = as_rows6(poses, "poses")
    if lengths is None:
        ik = robot_ik.ik(q, statics, on_error=on_error, tolerance=tol)
        rows = np.atleast_2d(ik.lengths)
    else:
        rows, _ = as_rows(lengths, "lengths", robot.n_cables)
        fk = robot.fk(rows, statics, guess=q, on_error=on_error, tolerance=tol)
        q = np.atleast_2d(fk.poses)
        if single and on_error == "raise":
            return _one(robot, q[0], rows[0], cable, count, seg, tol)
    ok = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(rows), axis=1)
    safe_q = np.where(ok[:, None], q, robot.home)
    safe_l = np.where(ok[:, None], rows, 1.0)
    batch = _core.modes(
        robot._core,
        np.ascontiguousarray(safe_q),
        np.ascontiguousarray(safe_l),
        cable,
        count,
        segments=seg,
        tolerance=tol,
        raise_errors=on_error == "raise",
    )
    status = np.where(ok, batch.status, np.int8(1)).astype(np.int8)
    masked = ~ok
    out = {
        "frequency_hz": batch.frequency_hz,
        "platform_shape": batch.platform_shape,
        "platform_energy": batch.platform_energy,
        "cable_energy": batch.cable_energy,
        "out_of_plane": batch.out_of_plane,
        "pose": batch.pose,
        "segments": batch.segments,
    }
    for a in out.values():
        a[masked] = np.nan
    dominant = np.argmax(np.nan_to_num(out["cable_energy"], nan=0.0), axis=-1)

    def pick(a: Any) -> Any:
        return a[0] if single else a

    return Modes(
        frequency_hz=pick(out["frequency_hz"]),
        platform_shape=pick(out["platform_shape"]),
        platform_energy=pick(out["platform_energy"]),
        cable_energy=pick(out["cable_energy"]),
        out_of_plane=pick(out["out_of_plane"]),
        cable=pick(dominant),
        pose=pick(out["pose"]),
        segments=pick(out["segments"]),
        status=pick(status),
    )


def _one(
    robot: Manipulator,
    pose: Float,
    lengths: Float,
    cable: str,
    n: int,
    segments: int | None,
    tol: float,
) -> Modes:
    r = _core.modes_pose(robot._core, pose, lengths, cable, n, segments=segments, tolerance=tol)
    lumped = cable == "lumped"
    cable_energy = r.cable_energy
    return Modes(
        frequency_hz=r.frequency_hz,
        platform_shape=r.platform_shape,
        platform_energy=r.platform_energy,
        cable_energy=cable_energy,
        out_of_plane=r.out_of_plane,
        cable=np.argmax(cable_energy, axis=-1),
        pose=r.pose,
        segments=r.segments,
        status=np.int8(0),
        nodes=r.nodes if lumped else None,
        node_shapes=r.node_shapes if lumped else None,
    )


def cable_modes(
    span: float,
    height: float,
    l0: float,
    ea: float,
    w: float,
    n: int = 6,
    *,
    gravity: float = 9.81,
    segments: int | None = None,
) -> CableModes:
    """The ``n`` lowest in-plane and out-of-plane modes of one elastic catenary, both ends fixed.

    The cable is lumped (its mass w / g per unstrained metre on N equal
    segments), linearised about its own static equilibrium, at any
    inclination; N is doubled until every frequency changes by less than
    1e-4 (relative) unless ``segments`` is given.

    Parameters
    ----------
    span, height : float
        Horizontal distance and height of the upper end over the lower (m).
    l0 : float
        Unstrained length (m).
    ea, w : float
        Axial stiffness EA0 (N) and weight per unstrained metre (N/m).
    n : int
        Modes of each family.
    gravity : float
        g (m/s^2), for the mass per metre w / g.
    segments : int, optional
        A fixed number of segments.

    Examples
    --------
    >>> import fastcable as fc
    >>> m = fc.cable_modes(20.0, 0.0, 20.05, 8.0e6, 5.0, n=3)
    >>> m.out_of_plane_hz.shape
    (3,)
    """
    count = _check_count(n)
    seg = _check_segments(segments)
    r = _core.cable_modes(
        float(span),
        float(height),
        float(l0),
        float(ea),
        float(w),
        float(gravity),
        count,
        segments=seg,
    )
    return CableModes(
        in_plane_hz=r.in_plane_hz,
        out_of_plane_hz=r.out_of_plane_hz,
        segments=r.segments,
        H=r.H,
        V_A=r.V_A,
    )


#: Segments per cable of the lumped model in :func:`simulate` unless given.
SIMULATE_SEGMENTS = 20


@dataclass(frozen=True)
class TensionViolation:
    """The first tension outside its cable's limits during a simulation.

    Attributes
    ----------
    t : float
        When (s), at the end of the integrator's step that found it.
    cable : int
        Which cable (0-based).
    tension : float
        The tension there (N), at the platform or at the fixed end.
    """

    t: float
    cable: int
    tension: float


@dataclass(frozen=True)
class Simulation:
    """The robot in time: the state at each time of ``t``.

    Attributes
    ----------
    t : ndarray, (n_t,)
        Times (s).
    poses : ndarray, (n_t, 6)
        The platform's pose [x, y, z, alpha, beta, gamma] (m, rad).
    velocities : ndarray, (n_t, 6)
        Its velocity (v, omega): the centre of mass's (m/s) and the angular
        velocity (rad/s), both in the inertial frame.
    tension_platform, tension_anchor : ndarray, (n_t, m)
        Each cable's tension at the platform and at its fixed end (N).
    lengths : ndarray, (n_t, m)
        The commanded unstrained lengths at each time (m).
    energy : ndarray, (n_t,)
        Kinetic plus potential energy (J); constant without damping, a
        moving winch or a wrench.
    steps, rejected : int
        The integrator's steps, and the ones it rejected and retook shorter.
    violation : TensionViolation or None
        The first tension outside its limits along the run.
    """

    t: Float
    poses: Float
    velocities: Float
    tension_platform: Float
    tension_anchor: Float
    lengths: Float
    energy: Float
    steps: int
    rejected: int
    violation: TensionViolation | None


Controller = Callable[[float, Float, Float], npt.ArrayLike]
Integrator = Literal["implicit", "trigonometric"]

#: Each integrator's default (rtol, atol, max_step): the trigonometric one's
#: tolerance bounds the error of the force's quadratic in time, and at 1e-2 it
#: follows the FAST 40 m ring-downs to 0.5% of their motion (see the guide).
DEFAULTS = {"implicit": (1e-4, 1e-7, 0.05), "trigonometric": (1e-2, 1e-5, 0.5)}


def _check_integrator(integrator: object, cable: str) -> None:
    if integrator not in DEFAULTS:
        raise invalid("integrator", integrator, 'must be "implicit" or "trigonometric"')
    if integrator == "trigonometric" and cable == "lumped":
        raise invalid(
            "integrator", integrator, 'is for the quasi-static cables ("catenary" or "line")'
        )


def _steps(
    rtol: float | None, atol: float | None, max_step: float | None, integrator: str
) -> dict[str, float]:
    given = (rtol, atol, max_step)
    return {
        name: float(default if v is None else v)
        for name, v, default in zip(
            ("rtol", "atol", "max_step"), given, DEFAULTS[integrator], strict=True
        )
    }


def simulate(
    robot: Manipulator,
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
    tolerance: float = 1e-12,
    integrator: Integrator = "implicit",
) -> Simulation:
    """The platform's motion on its cables over the times ``t``, with winches and a wrench.

    The integrator is implicit and fourth order (a symmetric composition of
    five trapezoidal steps) with error control: each step's local error is
    kept below ``atol + rtol |dx|`` on the platform's coordinates (positions
    in m, rotations times the platform's scale) and on each lumped node's
    motion across its cable. The stiff axial waves of the cables bound
    neither the step nor the energy (the energy of an undamped system stays
    bounded, without drift). The steps need not stop at the times of ``t``:
    the states there come from a quintic through the ends of their step
    (from its own flow for the trigonometric integrator below).
    Axial damping is each cable's ``damping_n_s``.

    For the quasi-static cables, ``integrator="trigonometric"`` is the
    faster choice for runs of seconds to minutes: each step integrates the
    platform's oscillators at the stiffness of its start exactly and the
    rest of the force as a quadratic in time (three evaluations of the
    cables a step), so its steps follow how far the force departs from
    linear, not the platform's periods. Its tolerance bounds the error of
    that quadratic (relative to the larger of the step's displacement and
    its velocity times the step). It is not symmetric: without damping its
    energy drifts with the tolerance (at its default rtol 1e-2, the FAST 40 m
    platform kicked 1 cm keeps 21% of the kick's energy after 600 s, at
    rtol 1e-3 93%, where the implicit integrator keeps 99%). Between steps
    its states are the step's own flow, and the cables' forces there come
    from expansions about both ends of the step.

    Parameters
    ----------
    robot : Manipulator
        A model with a platform inertia.
    t : array_like, (n_t,)
        Increasing times (s); the result holds the state at each.
    lengths : array_like (n_t, m), or callable
        The winches' unstrained lengths at each time of ``t``, linear in
        between; or ``controller(t, pose, velocity) -> (m,)`` called at each
        time of ``t`` and held until the next.
    cable : {"lumped", "catenary", "line"}
        Lumped-mass cables, or massless cables in their static shape.
    initial : array_like, (6,) or (12,), optional
        The start: a pose (at rest) or a pose and its velocity (v, omega);
        the lumped cables start at rest on their static catenaries between
        their ends there, even off the equilibrium (a kick from rest).
        Default: everything at rest where the first lengths hold it, the
        lumped model in its own static equilibrium.
    wrench : array_like, (n_t, 6), optional
        An external wrench on the platform at each time (force at the centre
        of mass, N; moment about it, N m; inertial frame), linear in between.
    segments : int, optional
        Segments per cable of the lumped model (default 20).
    rtol, atol : float, optional
        The local error tolerances (default 1e-4 and 1e-7 for the implicit
        integrator, 1e-2 and 1e-5 for the trigonometric one).
    max_step : float, optional
        The longest step (s): default 0.05, or 0.5 for the trigonometric
        integrator.
    payout : {"uniform", "end"}
        How a winch's pay-out reaches a lumped cable: every segment takes an
        equal share (smooth at any length), or the segment at the anchor
        alone, the masses fixed (as explicit lumped codes do; for
        comparison: it fails once a cable is hauled in past that segment).
    guess : array_like, (6,), optional
        Where FK starts looking for the default start (as :meth:`Manipulator.fk`).
    tolerance : float
        Relative tolerance of the static cable solves.
    integrator : {"implicit", "trigonometric"}
        The implicit composition (every model), or the trigonometric
        integrator (the quasi-static models ``"catenary"`` and ``"line"``).

    Returns
    -------
    Simulation
    """
    if robot.inertia is None:
        raise invalid("inertia_kg_m2", None, "the model has no platform inertia: dynamics need it")
    if cable not in ("lumped", "catenary", "line"):
        raise invalid("cable", cable, 'must be "lumped", "catenary" or "line"')
    _check_integrator(integrator, cable)
    times = np.ascontiguousarray(np.asarray(t, dtype=np.float64))
    if times.ndim != 1 or len(times) < 1 or not np.all(np.isfinite(times)):
        raise invalid("t", t, "must be a 1-D array of finite times")
    if np.any(np.diff(times) < 0):
        raise invalid("t", t, "must not decrease")
    n_t, m = len(times), robot.n_cables
    seg = SIMULATE_SEGMENTS if segments is None else _check_segments(segments)
    assert seg is not None
    wrenches = np.zeros((n_t, 6))
    if wrench is not None:
        wrenches = np.ascontiguousarray(np.asarray(wrench, dtype=np.float64))
        if wrenches.shape != (n_t, 6):
            raise invalid("wrench", wrenches.shape, f"must have shape ({n_t}, 6)")
    controller = lengths if callable(lengths) else None
    table: Float | None = None
    if controller is None:
        table = np.ascontiguousarray(np.asarray(lengths, dtype=np.float64))
        if table.shape != (n_t, m):
            raise invalid("lengths", table.shape, f"must have shape ({n_t}, {m}) or be a callable")
    statics = "catenary" if cable == "lumped" else cable

    def command(ti: float, pose: Float, vel: Float) -> Float:
        assert controller is not None
        out = np.ascontiguousarray(np.asarray(controller(ti, pose, vel), dtype=np.float64))
        if out.shape != (m,):
            raise invalid("lengths", out.shape, f"the controller must return ({m},) lengths")
        return out

    if initial is None:
        first = table[0] if table is not None else command(times[0], robot.home, np.zeros(6))
        held = robot.fk(first, statics, guess=guess, tolerance=tolerance).poses
        start = np.concatenate([held, np.zeros(6)])
    else:
        start = np.asarray(initial, dtype=np.float64).ravel()
        if start.shape == (6,):
            start = np.concatenate([start, np.zeros(6)])
        if start.shape != (12,):
            raise invalid("initial", initial, "must be a pose (6,) or a pose and velocity (12,)")
        first = table[0] if table is not None else command(times[0], start[:6], start[6:])
    sim = _core.Simulator(
        robot._core,
        cable,
        np.ascontiguousarray(start[:6]),
        np.ascontiguousarray(start[6:]),
        np.ascontiguousarray(first),
        segments=seg,
        settle=initial is None,
        **_steps(rtol, atol, max_step, integrator),
        start=float(times[0]),
        payout=payout,
        tolerance=tolerance,
        integrator=integrator,
    )
    # The start: no time passes, the first wrench is set.
    records = [sim.run(times[:1], first[None, :], wrenches[:1])]
    commanded = [first]
    if table is not None:
        if n_t > 1:
            records.append(sim.run(times[1:], table[1:], wrenches[1:]))
        commanded = [table]
    elif n_t > 1:
        # Each time reached under the last command, whose successor the
        # controller gives there (the loop in Rust, the GIL held only while
        # the controller runs).
        controlled = sim.run_controlled(times[1:], wrenches[1:], command)
        records.append(controlled)
        commanded.append(controlled.lengths)
    violation = sim.violation
    return Simulation(
        t=np.concatenate([r.t for r in records]),
        poses=np.concatenate([r.poses for r in records]),
        velocities=np.concatenate([r.velocities for r in records]),
        tension_platform=np.concatenate([r.tension_platform for r in records]),
        tension_anchor=np.concatenate([r.tension_anchor for r in records]),
        lengths=np.vstack(commanded),
        energy=np.concatenate([r.energy for r in records]),
        steps=sim.steps,
        rejected=sim.rejected,
        violation=None if violation is None else TensionViolation(*violation),
    )


def simulate_batch(
    robots: Manipulator | Sequence[Manipulator],
    t: npt.ArrayLike,
    lengths: npt.ArrayLike,
    cable: ModeCable = "lumped",
    *,
    initial: npt.ArrayLike | None = None,
    wrench: npt.ArrayLike | None = None,
    segments: int | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    max_step: float | None = None,
    on_error: OnError = "raise",
    tolerance: float = 1e-12,
    integrator: Integrator = "implicit",
) -> list[Simulation | None]:
    """Independent simulations in parallel: parameter draws, gusts, starts.

    Every run shares the times ``t`` and the commanded ``lengths`` (n_t, m);
    each has its own robot (``robots`` a sequence: e.g. draws of
    :func:`fastcable.uncertainty.draw_changes`), its own start (``initial``
    (k, 6) or (k, 12)) and its own wrench table (``wrench`` (k, n_t, 6)).
    The runs go to Rust together, in parallel with the GIL released; their
    answers do not depend on the number of threads.

    Parameters
    ----------
    robots : Manipulator or sequence of Manipulator
        One robot for every run, or one per run (the same number of cables).
    t, lengths, cable, segments, rtol, atol, max_step, tolerance, integrator
        As for :func:`simulate` (``lengths`` a table).
    initial : array_like, (k, 6) or (k, 12), optional
        Each run's start (default: at rest in the equilibrium of the first
        lengths, as for :func:`simulate`).
    wrench : array_like, (k, n_t, 6), optional
        Each run's external wrench at each time.
    on_error : {"raise", "mask"}
        Raise for the first failed run (``.row`` says which), or give None
        in its place.

    Returns
    -------
    list of Simulation or None
        One per run, in order.
    """
    times = np.ascontiguousarray(np.asarray(t, dtype=np.float64))
    table = np.ascontiguousarray(np.asarray(lengths, dtype=np.float64))
    many = not hasattr(robots, "_core")
    k = None
    if many:
        k = len(robots)  # type: ignore[arg-type]
    for given, name in ((initial, "initial"), (wrench, "wrench")):
        if given is not None:
            count = len(np.asarray(given))
            if k is not None and count != k:
                raise invalid(name, count, f"must have one row per run ({k})")
            k = count
    if k is None or k < 1:
        raise invalid("robots", robots, "give one robot per run, or initial or wrench rows")
    fleet: list[Manipulator] = list(robots) if many else [robots] * k  # type: ignore[arg-type, list-item]
    for r in fleet:
        if r.inertia is None:
            raise invalid(
                "inertia_kg_m2", None, "the model has no platform inertia: dynamics need it"
            )
    if cable not in ("lumped", "catenary", "line"):
        raise invalid("cable", cable, 'must be "lumped", "catenary" or "line"')
    _check_integrator(integrator, cable)
    n_t, m = len(times), fleet[0].n_cables
    if times.ndim != 1 or n_t < 1 or np.any(np.diff(times) < 0) or not np.all(np.isfinite(times)):
        raise invalid("t", t, "must be a 1-D array of finite, non-decreasing times")
    if table.shape != (n_t, m):
        raise invalid("lengths", table.shape, f"must have shape ({n_t}, {m})")
    statics = "catenary" if cable == "lumped" else cable
    if initial is None:
        starts = np.array(
            [np.concatenate([r.fk(table[0], statics).poses, np.zeros(6)]) for r in fleet]
        )
    else:
        starts = np.asarray(initial, dtype=np.float64).reshape(k, -1)
        if starts.shape[1] == 6:
            starts = np.hstack([starts, np.zeros((k, 6))])
        if starts.shape != (k, 12):
            raise invalid("initial", starts.shape, f"must have shape ({k}, 6) or ({k}, 12)")
    loads: Float = np.zeros((0, 6))
    if wrench is not None:
        given = np.asarray(wrench, dtype=np.float64)
        if given.shape != (k, n_t, 6):
            raise invalid("wrench", given.shape, f"must have shape ({k}, {n_t}, 6)")
        loads = given.reshape(k * n_t, 6)
    seg = SIMULATE_SEGMENTS if segments is None else _check_segments(segments)
    assert seg is not None
    records = _core.simulate_batch(
        [r._core for r in fleet],
        cable,
        np.ascontiguousarray(starts),
        initial is None,
        times,
        table,
        np.ascontiguousarray(loads),
        segments=seg,
        **_steps(rtol, atol, max_step, integrator),
        tolerance=tolerance,
        raise_errors=on_error == "raise",
        integrator=integrator,
    )
    out: list[Simulation | None] = []
    for rec in records:
        if rec is None:
            out.append(None)
            continue
        v = rec.violation
        out.append(
            Simulation(
                t=rec.t,
                poses=rec.poses,
                velocities=rec.velocities,
                tension_platform=rec.tension_platform,
                tension_anchor=rec.tension_anchor,
                lengths=table,
                energy=rec.energy,
                steps=rec.steps,
                rejected=rec.rejected,
                violation=None if v is None else TensionViolation(*v),
            )
        )
    return out

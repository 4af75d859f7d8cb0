"""The line model's modeling error and the paper's compensation polynomial (section 3).

The line model's modeling error (eq. 28) is ``eps = FK_catenary(IK_line(q)) - q``.
The paper repairs it with a polynomial (eq. 34) that adds, per cable,

    dl0 = (a1 L^2 - a2 L - b1 h^2 - b2 h) 1e-6 + (-c1 1e-4 H^2 + c2 1e-2 H - d) 1e-6   (m)

to the line model's unstrained length, with the cable's span L (m), height
h (m) and horizontal tension H = T L / l (N) from the line model at the
target pose. Its seven coefficients are fitted by minimising the RMS
position error over workspace samples (eq. 29) subject to every sample's
position error <= eps0 = 1 mm (eq. 30).

Two fits are offered: :func:`fit_ga`, the paper's evolutionary search
(``scipy.optimize.differential_evolution``), and :func:`fit_least_squares`,
Gauss-Newton on the same pose objective. Both search in the same scaled
coordinates (:class:`FitProblem`) and evaluate every candidate through the
exact catenary FK, a whole batch of coefficient sets per Rust call.

Eq. 29 fits position only, which leaves the orientation to whatever that
fit gives it. :func:`fit_least_squares` also fits the full pose (the
position error and the orientation error's rotation vector times a length
per radian, ``objective="pose"``) and a richer correction, the full
quadratic in (L, h, H) (:class:`Quadratic`, ``correction="quadratic"``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from scipy.optimize import (  # type: ignore[import-untyped]
    OptimizeResult,
    differential_evolution,
)
from scipy.spatial.transform import Rotation  # type: ignore[import-untyped]

from fastcable._arrays import as_float_array, invalid
from fastcable.manipulator import Manipulator

__all__ = [
    "COEFFICIENT_NAMES",
    "PAPER",
    "PAPER_RMS_MM",
    "QUADRATIC_TERMS",
    "Fit",
    "FitProblem",
    "Polynomial",
    "Quadratic",
    "commanded_lengths",
    "error_norms",
    "fit_ga",
    "fit_least_squares",
    "orientation_error",
    "polynomial_from_measurements",
    "pose_errors",
]

Float = npt.NDArray[np.float64]
Scaling = Literal["whitened", "diagonal"]

#: The polynomial's coefficient names, in the order of :meth:`Polynomial.as_array`.
COEFFICIENT_NAMES: tuple[str, ...] = ("a1", "a2", "b1", "b2", "c1", "c2", "d")
#: The paper's reported RMS position error of its fit (mm), section 3.1.
PAPER_RMS_MM: float = 0.78841
#: Position error (mm) the FK evaluation assigns to a failed row (slack cable, no convergence).
FAILED_ERROR_MM: float = 1.0e3


@dataclass(frozen=True)
class Polynomial:
    """The compensation polynomial of eq. 34, with its seven coefficients.

    Attributes
    ----------
    a1, a2, b1, b2, c1, c2, d : float
        The coefficients, in the paper's scaling (dimensionless numbers that
        multiply the terms of eq. 34 as printed).

    Examples
    --------
    >>> from fastcable.paper.compensation import PAPER
    >>> dl0 = PAPER(19.5686, 9.6, 709.88)   # one cable, metres
    """

    a1: float = 0.0
    a2: float = 0.0
    b1: float = 0.0
    b2: float = 0.0
    c1: float = 0.0
    c2: float = 0.0
    d: float = 0.0

    @staticmethod
    def features(L: npt.ArrayLike, h: npt.ArrayLike, H: npt.ArrayLike) -> Float:
        """The terms of eq. 34 per unit coefficient, shape ``broadcast(L, h, H).shape + (7,)`` (m).

        ``Polynomial(...)(L, h, H) == features(L, h, H) @ coefficients``: the
        correction is linear in the coefficients.
        """
        Lb, hb, Hb = np.broadcast_arrays(
            np.asarray(L, dtype=np.float64),
            np.asarray(h, dtype=np.float64),
            np.asarray(H, dtype=np.float64),
        )
        f = np.stack(
            [Lb**2, -Lb, -(hb**2), -hb, -1e-4 * Hb**2, 1e-2 * Hb, -np.ones_like(Lb)], axis=-1
        )
        out: Float = f * 1e-6
        return out

    def __call__(self, L: npt.ArrayLike, h: npt.ArrayLike, H: npt.ArrayLike) -> Float:
        """The length correction dl0 (m) of cables with span ``L`` (m), height ``h`` (m), H (N).

        Parameters
        ----------
        L, h, H : array_like
            Broadcast together; from the line model at the target pose.

        Returns
        -------
        ndarray
            dl0 (m), of the broadcast shape.
        """
        a = self
        Lf = np.asarray(L, dtype=np.float64)
        hf = np.asarray(h, dtype=np.float64)
        Hf = np.asarray(H, dtype=np.float64)
        out: Float = (a.a1 * Lf**2 - a.a2 * Lf - a.b1 * hf**2 - a.b2 * hf) * 1e-6 + (
            -a.c1 * 1e-4 * Hf**2 + a.c2 * 1e-2 * Hf - a.d
        ) * 1e-6
        return out

    def as_array(self) -> Float:
        """The coefficients as a (7,) array, in the order of :data:`COEFFICIENT_NAMES`."""
        return np.array([getattr(self, k) for k in COEFFICIENT_NAMES], dtype=np.float64)

    def as_dict(self) -> dict[str, float]:
        """The coefficients by name."""
        return {k: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_array(cls, c: npt.ArrayLike) -> Polynomial:
        """A polynomial from seven coefficients in the order of :data:`COEFFICIENT_NAMES`."""
        a = np.asarray(c, dtype=np.float64).ravel()
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise ValueError(f"coefficients must be 7 finite numbers, got {a.tolist()}")
        return cls(*(float(x) for x in a))


#: The paper's printed coefficients (eq. 35).
PAPER = Polynomial(a1=8.3721, a2=3.5328, b1=9.8747, b2=7.1498, c1=5.0527, c2=0.0894, d=3.2483)

#: The terms of :class:`Quadratic`, in the order of its coefficients.
QUADRATIC_TERMS: tuple[str, ...] = ("1", "L", "h", "H", "L^2", "h^2", "H^2", "L*h", "L*H", "h*H")


@dataclass(frozen=True)
class Quadratic:
    """A richer length correction than eq. 34: the full quadratic in (L, h, H).

    ``dl0 = sum_k c_k t_k(L, h, H)`` over the ten terms of
    :data:`QUADRATIC_TERMS` (1, L, h, H, their squares and their three
    products), L and h in m, H in kN; the paper's polynomial is the same
    without the three products (and with its own scaling).

    Attributes
    ----------
    coefficients : tuple of float
        Ten coefficients (m per unit of their term).
    """

    coefficients: tuple[float, ...] = (0.0,) * 10

    def __post_init__(self) -> None:
        c = self.coefficients
        if len(c) != len(QUADRATIC_TERMS) or not all(math.isfinite(v) for v in c):
            raise ValueError(f"coefficients must be {len(QUADRATIC_TERMS)} finite numbers, got {c}")

    @staticmethod
    def features(L: npt.ArrayLike, h: npt.ArrayLike, H: npt.ArrayLike) -> Float:
        """The ten terms, shape ``broadcast(L, h, H).shape + (10,)``."""
        Lb, hb, Hb = np.broadcast_arrays(
            np.asarray(L, dtype=np.float64),
            np.asarray(h, dtype=np.float64),
            np.asarray(H, dtype=np.float64) * 1e-3,
        )
        out: Float = np.stack(
            [np.ones_like(Lb), Lb, hb, Hb, Lb**2, hb**2, Hb**2, Lb * hb, Lb * Hb, hb * Hb],
            axis=-1,
        )
        return out

    def __call__(self, L: npt.ArrayLike, h: npt.ArrayLike, H: npt.ArrayLike) -> Float:
        """The length correction dl0 (m), of the broadcast shape of L, h, H."""
        out: Float = self.features(L, h, H) @ self.as_array()
        return out

    def as_array(self) -> Float:
        """The coefficients as a (10,) array."""
        return np.array(self.coefficients, dtype=np.float64)

    def as_dict(self) -> dict[str, float]:
        """The coefficients by term."""
        return {t: float(v) for t, v in zip(QUADRATIC_TERMS, self.coefficients, strict=True)}

    @classmethod
    def from_array(cls, c: npt.ArrayLike) -> Quadratic:
        """A correction from its ten coefficients."""
        return cls(tuple(float(v) for v in np.asarray(c, dtype=np.float64).ravel()))


#: A length correction: the paper's polynomial or the richer quadratic.
Correction = Polynomial | Quadratic
CorrectionName = Literal["paper", "quadratic"]
Objective = Literal["position", "pose"]


def commanded_lengths(robot: Manipulator, poses: npt.ArrayLike, poly: Correction | None) -> Float:
    """Unstrained lengths (n, m) (m) the compensated line model commands for ``poses``.

    ``IK_line(poses).lengths + poly(L, h, H)``; ``poly=None`` gives the line model alone.

    Parameters
    ----------
    robot : Manipulator
    poses : array_like, (n, 6) or (6,)
        Target poses (m, rad).
    poly : Polynomial, Quadratic or None
    """
    ik = robot.ik(poses, cable="line")
    if poly is None:
        return ik.lengths
    out: Float = ik.lengths + poly(ik.span, ik.height, ik.H)
    return out


def pose_errors(
    robot: Manipulator,
    poses: npt.ArrayLike,
    lengths: npt.ArrayLike,
    *,
    sequence: bool = False,
) -> Float:
    """Pose errors ``FK_catenary(lengths) - poses`` (eq. 28 / 31), (n, 6) (m, rad).

    FK starts from the target poses (``sequence=False``, rows in parallel) or
    runs along them as a path from the first target (``sequence=True``).
    A row whose FK fails (lengths so far from the exact ones that the
    equilibrium lies beyond Newton's reach, as at full scale) is followed from the exact catenary lengths of its target, where the
    target is the equilibrium, to the given ones in :data:`CONTINUATION_STEPS`
    steps, each FK starting from the last: the equilibrium continuous with
    the target. Rows that fail still are NaN.
    """
    q = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    guess = q[:1] if sequence else q
    fk = robot.fk(lengths, cable="catenary", guess=guess, sequence=sequence, on_error="mask")
    reached = np.array(np.atleast_2d(fk.poses))
    bad = np.flatnonzero(np.atleast_1d(fk.status) != 0)
    if bad.size:
        reached[bad] = _continued(robot, q[bad], np.atleast_2d(lengths)[bad])
    out: Float = reached - q
    return out


#: Steps of the continuation in :func:`pose_errors`.
CONTINUATION_STEPS = 16


def _continued(robot: Manipulator, targets: Float, lengths: Float) -> Float:
    """FK of ``lengths`` (k, m) followed from the exact lengths of ``targets`` (k, 6)."""
    exact = robot.ik(targets, cable="catenary", on_error="mask")
    pose = targets.copy()
    alive = np.atleast_1d(exact.status) == 0
    for t in np.linspace(0.0, 1.0, CONTINUATION_STEPS + 1)[1:]:
        if not alive.any():
            break
        step = exact.lengths[alive] + t * (lengths[alive] - exact.lengths[alive])
        fk = robot.fk(step, cable="catenary", guess=pose[alive], on_error="mask")
        ok = np.atleast_1d(fk.status) == 0
        rows = np.flatnonzero(alive)
        pose[rows[ok]] = np.atleast_2d(fk.poses)[ok]
        alive[rows[~ok]] = False
    pose[~alive] = np.nan
    return pose


def orientation_error(reached: npt.ArrayLike, target: npt.ArrayLike) -> Float:
    """Angle (rad) of the rotation between two sets of poses' orientations, (n,).

    The angle of ``R(target)^T R(reached)``, the frame-independent orientation
    error; poses are (n, 6) with Z-Y-X Euler angles in columns 3-5.
    """
    a = np.atleast_2d(np.asarray(reached, dtype=np.float64))
    b = np.atleast_2d(np.asarray(target, dtype=np.float64))
    out = np.full(len(a), np.nan)
    ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    if np.any(ok):
        ra = Rotation.from_euler("ZYX", a[ok, 5:2:-1])
        rb = Rotation.from_euler("ZYX", b[ok, 5:2:-1])
        out[ok] = (rb.inv() * ra).magnitude()
    return out


def error_norms(errors: npt.ArrayLike, poses: npt.ArrayLike) -> tuple[Float, Float]:
    """Position error (mm) and orientation error (mrad) per row, each (n,).

    Parameters
    ----------
    errors : array_like, (n, 6)
        ``reached - target`` (m, rad), as from :func:`pose_errors`.
    poses : array_like, (n, 6)
        The targets.
    """
    e = np.atleast_2d(np.asarray(errors, dtype=np.float64))
    q = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    pos: Float = np.linalg.norm(e[:, :3], axis=1) * 1e3
    ori: Float = orientation_error(q + e, q) * 1e3
    return pos, ori


class FitProblem:
    """The fit of eqs. 29-30 on a set of workspace poses, in scaled search coordinates.

    The search coordinates ``u`` (k,) are those of the fit set's features
    whitened: with ``A`` the (6n, k) matrix of the correction's terms per
    unit coefficient over the fit set's cables (k = 7 for eq. 34, 10 for
    :class:`Quadratic`) and ``A = U S V^T``, the coefficients are
    ``c = V diag(sqrt(6n) / S) u * 1e-3``, so that ``u`` moves the fit set's
    cable lengths by ``|u|`` mm RMS along orthogonal directions. Only the
    line model's L, h, H enter this scaling (no FK, no error), so it favours
    no answer; it only undoes the near-collinearity of the terms (L^2, L,
    h^2, h, H^2, H and 1 for eq. 34) over the workspace.

    Parameters
    ----------
    robot : Manipulator
    poses : array_like, (n, 6)
        Fit poses (m, rad).
    scaling : {"whitened", "diagonal"}
    correction : {"paper", "quadratic"}
        Eq. 34's seven terms or the full quadratic's ten.

    Attributes
    ----------
    poses : (n, 6) ndarray
    lengths : (n, m) ndarray
        The line model's lengths (m).
    correction : type
        :class:`Polynomial` or :class:`Quadratic`.
    features : (n, m, k) ndarray
        The correction's terms per unit coefficient (m).
    transform : (k, k) ndarray
        ``c = transform @ u``.
    evaluations : int
        Poses evaluated through the catenary FK so far.
    """

    def __init__(
        self,
        robot: Manipulator,
        poses: npt.ArrayLike,
        *,
        scaling: Scaling = "whitened",
        correction: CorrectionName = "paper",
    ) -> None:
        self.robot = robot
        self.scaling = scaling
        self.poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
        if len(self.poses) == 0:
            raise ValueError("poses must hold at least one pose")
        if correction not in ("paper", "quadratic"):
            raise ValueError(f'correction must be "paper" or "quadratic", got {correction!r}')
        self.correction: type[Polynomial] | type[Quadratic] = (
            Polynomial if correction == "paper" else Quadratic
        )
        ik = robot.ik(self.poses, cable="line")
        self.lengths: Float = ik.lengths
        self.features: Float = self.correction.features(ik.span, ik.height, ik.H)
        k = self.features.shape[-1]
        a = self.features.reshape(-1, k)
        if scaling == "whitened":
            _, s, vt = np.linalg.svd(a, full_matrices=False)
            self.transform: Float = vt.T @ np.diag(math.sqrt(a.shape[0]) / s) * 1e-3
        elif scaling == "diagonal":
            self.transform = np.diag(1e-3 / np.sqrt(np.mean(a**2, axis=0)))
        else:
            raise ValueError(f'scaling must be "whitened" or "diagonal", got {scaling!r}')
        self.evaluations = 0

    def coefficients(self, u: npt.ArrayLike) -> Float:
        """Coefficients (..., k) of search coordinates ``u`` (..., k)."""
        out: Float = np.asarray(u, dtype=np.float64) @ self.transform.T
        return out

    def coordinates(self, c: npt.ArrayLike) -> Float:
        """Search coordinates (..., k) of coefficients ``c`` (..., k)."""
        sol = np.linalg.solve(self.transform, np.asarray(c, dtype=np.float64).T)
        out: Float = np.asarray(sol.T, dtype=np.float64)
        return out

    def position_errors(self, coefficients: npt.ArrayLike) -> Float:
        """Position error vectors (S, n, 3) (m) for S coefficient sets (S, k), one FK call.

        Failed FK rows get an error of :data:`FAILED_ERROR_MM` along z.
        """
        return self.pose_residuals(coefficients, None)

    def pose_residuals(
        self, coefficients: npt.ArrayLike, orientation_weight_m: float | None
    ) -> Float:
        """Residuals (S, n, 3) or (S, n, 6) (m) for S coefficient sets (S, k), one FK call.

        The position error and, with ``orientation_weight_m``, the rotation
        vector from target to reached orientation times that weight (m per
        rad). Failed FK rows get a position error of :data:`FAILED_ERROR_MM`
        along z and no orientation error.
        """
        c = np.atleast_2d(np.asarray(coefficients, dtype=np.float64))
        n_sets = len(c)
        dl = np.einsum("nck,sk->snc", self.features, c)
        lengths = (self.lengths[None] + dl).reshape(-1, self.robot.n_cables)
        guess = np.broadcast_to(self.poses, (n_sets, *self.poses.shape)).reshape(-1, 6)
        fk = self.robot.fk(lengths, cable="catenary", guess=guess, on_error="mask")
        self.evaluations += len(lengths)
        reached = np.atleast_2d(fk.poses)
        e = reached[:, :3] - guess[:, :3]
        if orientation_weight_m is not None:
            rot = np.zeros_like(e)
            ok = np.all(np.isfinite(reached), axis=1)
            ra = Rotation.from_euler("ZYX", reached[ok, 5:2:-1])
            rb = Rotation.from_euler("ZYX", guess[ok, 5:2:-1])
            rot[ok] = (rb.inv() * ra).as_rotvec() * orientation_weight_m
            e = np.hstack([e, rot])
        e = e.reshape(n_sets, len(self.poses), -1)
        bad = ~np.all(np.isfinite(e), axis=2)
        e[bad] = 0.0
        e[bad, 2] = FAILED_ERROR_MM * 1e-3
        out: Float = e
        return out

    def rms_max_mm(
        self, coefficients: npt.ArrayLike, orientation_weight_m: float | None = None
    ) -> tuple[Float, Float]:
        """RMS (eq. 29) and max (eq. 30) position error (mm) per coefficient set,
        each (S,); with ``orientation_weight_m``, of the full-pose residuals of
        :meth:`pose_residuals` (mm equivalent)."""
        norms = np.linalg.norm(self.pose_residuals(coefficients, orientation_weight_m), axis=2)
        norms *= 1e3
        rms: Float = np.sqrt(np.mean(norms**2, axis=1))
        mx: Float = norms.max(axis=1)
        return rms, mx


@dataclass(frozen=True)
class Fit:
    """A fitted compensation polynomial and how it was reached.

    Attributes
    ----------
    method : str
        ``"ga"`` or ``"least_squares"``.
    polynomial : Polynomial or Quadratic
        The fitted correction.
    rms_mm, max_mm : float
        RMS and largest position error on the fit set (mm).
    iterations : int
        Generations (ga) or Gauss-Newton steps (least_squares).
    nfev : int
        Poses evaluated through the catenary FK.
    seconds : float
        Wall time of the fit.
    history : tuple of float
        Best fit-set objective (mm) after each iteration.
    settings : dict
        The options, scaling and bounds used, for reports.
    """

    method: str
    polynomial: Correction
    rms_mm: float
    max_mm: float
    iterations: int
    nfev: int
    seconds: float
    history: tuple[float, ...] = ()
    settings: Mapping[str, Any] = field(default_factory=dict)

    @property
    def coefficients(self) -> dict[str, float]:
        """The fitted coefficients by name (a1..d) or term (:class:`Quadratic`)."""
        return self.polynomial.as_dict()

    @property
    def feasible(self) -> bool:
        """Whether every fit sample's position error is within eps0 (eq. 30)."""
        return bool(self.max_mm <= float(self.settings.get("eps0_mm", 1.0)))


Progress = Callable[[int, float], None]


def fit_ga(
    robot: Manipulator,
    poses: npt.ArrayLike,
    *,
    seed: int = 0,
    popsize: int = 10,
    max_iterations: int = 150,
    bound_mm: float = 30.0,
    scaling: Scaling = "whitened",
    eps0_mm: float = 1.0,
    penalty: float = 10.0,
    rtol: float = 1e-3,
    mutation: float | tuple[float, float] = (0.5, 1.0),
    recombination: float = 0.9,
    progress: Progress | None = None,
) -> Fit:
    """The paper's method: an evolutionary global search on eq. 29 under eq. 30.

    ``scipy.optimize.differential_evolution`` searches the whitened
    coordinates of :class:`FitProblem` in the box ``[-bound_mm, bound_mm]^7``
    (each coordinate moves the fit set's cable lengths by 1 mm RMS, and the
    box holds corrections larger than the line model's own error). Its
    initial population is a seeded Latin hypercube over that box (it is not
    seeded with any other fit). Every generation's whole population is one
    batched catenary FK call of ``popsize * 7 * n`` poses. The constraint is
    a penalty: the objective is ``rms + penalty * max(0, max - eps0)`` (mm).

    Parameters
    ----------
    robot : Manipulator
    poses : array_like, (n, 6)
        The fit set (m, rad).
    seed : int
        Seed of the search.
    popsize : int
        Population per coordinate (scipy's ``popsize``): ``7 * popsize`` members.
    max_iterations : int
        Bound on generations (scipy's ``maxiter``).
    bound_mm : float
        Half-width of the search box in each whitened coordinate (mm RMS).
    eps0_mm : float
        The constraint's bound eps0 (mm).
    penalty : float
        Weight of the constraint violation (mm per mm).
    rtol : float
        Relative convergence tolerance on the population's spread (scipy's ``tol``).
    mutation, recombination
        scipy's differential-evolution settings.
    progress : callable, optional
        Called as ``progress(generation, best_objective_mm)`` each generation.

    Returns
    -------
    Fit
    """
    t0 = time.perf_counter()
    problem = FitProblem(robot, poses, scaling=scaling)
    history: list[float] = []

    def objective(u: Float) -> Float:  # u: (7, S), scipy's vectorized layout
        rms, mx = problem.rms_max_mm(problem.coefficients(u.T))
        out: Float = rms + penalty * np.maximum(0.0, mx - eps0_mm)
        return out

    def callback(intermediate_result: OptimizeResult) -> None:
        history.append(float(intermediate_result.fun))
        if progress is not None:
            progress(len(history), float(intermediate_result.fun))

    res = differential_evolution(
        objective,
        [(-bound_mm, bound_mm)] * 7,
        popsize=popsize,
        maxiter=max_iterations,
        seed=seed,
        polish=False,
        vectorized=True,
        updating="deferred",
        tol=rtol,
        atol=0.0,
        mutation=mutation,
        recombination=recombination,
        init="latinhypercube",
        callback=callback,
    )
    c = problem.coefficients(res.x)
    rms, mx = problem.rms_max_mm(c)
    return Fit(
        method="ga",
        polynomial=Polynomial.from_array(c),
        rms_mm=float(rms[0]),
        max_mm=float(mx[0]),
        iterations=int(res.nit),
        nfev=problem.evaluations,
        seconds=time.perf_counter() - t0,
        history=tuple(history),
        settings={
            "library": "scipy.optimize.differential_evolution",
            "search_space": (
                "whitened coordinates u of the fit set's eq. 34 terms "
                "(each moves the cable lengths by 1 mm RMS)"
            ),
            "bounds_mm": [-bound_mm, bound_mm],
            "constraint": f"penalty: rms + {penalty:g} * max(0, max - eps0)",
            "penalty": penalty,
            "eps0_mm": eps0_mm,
            "popsize": popsize,
            "population": int(popsize * 7),
            "maxiter": max_iterations,
            "tol": rtol,
            "mutation": list(mutation) if isinstance(mutation, tuple) else mutation,
            "recombination": recombination,
            "seed": seed,
            "init": "latinhypercube",
            "polish": False,
            "n_samples": len(problem.poses),
            "converged": bool(res.success),
            "message": str(res.message),
        },
    )


def fit_least_squares(
    robot: Manipulator,
    poses: npt.ArrayLike,
    *,
    max_iterations: int = 10,
    rtol: float = 1e-6,
    step_mm: float = 0.1,
    objective: Objective = "position",
    orientation_weight_m: float | None = None,
    correction: CorrectionName = "paper",
    start: Literal["line", "lengths"] = "lengths",
    progress: Progress | None = None,
) -> Fit:
    """Gauss-Newton on the pose objective: least squares of the position errors
    (eq. 29), or of the full pose errors.

    The correction is linear in the coefficients and the pose error nearly
    linear in the correction, so a few steps from the line model (all
    coefficients zero) converge. The Jacobian of the residuals with respect
    to the whitened coordinates of :class:`FitProblem` is taken by central
    differences of step ``step_mm``, the base point and all perturbed sets
    in one batched FK call; a step that does not lower the RMS is halved.

    Parameters
    ----------
    robot : Manipulator
    poses : array_like, (n, 6)
        The fit set (m, rad).
    max_iterations : int
        Bound on Gauss-Newton steps.
    rtol : float
        Stop when a step lowers the RMS by less than this fraction.
    step_mm : float
        Finite-difference step in the whitened coordinates (mm RMS of length).
    objective : {"position", "pose"}
        ``"position"``: eq. 29, the position errors alone (which leaves the
        orientation to whatever the position fit gives it); ``"pose"``: the
        position errors and the orientation errors (rotation vectors) times
        ``orientation_weight_m``.
    orientation_weight_m : float, optional
        Metres of residual per radian of orientation error for ``"pose"``:
        default the platform's largest attachment radius, the displacement
        the rotation gives its cable points.
    correction : {"paper", "quadratic"}
        The paper's seven-coefficient polynomial (eq. 34) or the full
        quadratic in (L, h, H) (:class:`Quadratic`, ten coefficients).
    start : {"line", "lengths"}
        ``"line"``: from all coefficients zero (the line model alone);
        ``"lengths"``: from the correction's least-squares fit to the exact
        one in length space (IK_catenary - IK_line), near the answer (where
        the line model is metres off, as at full scale, FK of its lengths
        fails from the targets and the first steps see little).
    progress : callable, optional
        Called as ``progress(step, rms_mm)`` after each step.

    Returns
    -------
    Fit
        ``rms_mm`` and ``max_mm`` are the position errors on the fit set
        whatever the objective; ``history`` holds the objective's RMS.
    """
    t0 = time.perf_counter()
    if objective not in ("position", "pose"):
        raise ValueError(f'objective must be "position" or "pose", got {objective!r}')
    weight: float | None = None
    if objective == "pose":
        weight = (
            float(np.max(np.linalg.norm(robot.attachments, axis=1)))
            if orientation_weight_m is None
            else float(orientation_weight_m)
        )
        if not (math.isfinite(weight) and weight > 0):
            raise ValueError(f"orientation_weight_m must be finite and > 0, got {weight!r}")
    problem = FitProblem(robot, poses, correction=correction)
    k = problem.features.shape[-1]
    u = np.zeros(k)
    if start == "lengths":
        # the correction's least-squares fit to the exact one in length
        # space (IK_catenary - IK_line): near the answer, where every FK
        # converges from its target
        needed = robot.ik(problem.poses, cable="catenary").lengths - problem.lengths
        a = problem.features.reshape(-1, k) @ problem.transform
        u = np.asarray(np.linalg.lstsq(a, needed.ravel(), rcond=None)[0], dtype=np.float64)
    elif start != "line":
        raise ValueError(f'start must be "line" or "lengths", got {start!r}')
    eye = np.eye(k) * step_mm
    history: list[float] = []
    rms = math.inf
    steps = 0
    for steps in range(1, max_iterations + 1):
        sets = np.vstack([u[None], u + eye, u - eye])
        res = problem.pose_residuals(problem.coefficients(sets), weight)
        dims = res.shape[-1]
        e = res.reshape(2 * k + 1, -1) * 1e3  # mm
        r0 = e[0]
        if steps == 1:
            rms = float(np.sqrt(np.mean(np.sum(r0.reshape(-1, dims) ** 2, axis=1))))
        jac = ((e[1 : k + 1] - e[k + 1 :]) / (2.0 * step_mm)).T  # (dims n, k): mm per mm
        du, *_ = np.linalg.lstsq(jac, -r0, rcond=None)
        scale = 1.0
        while True:
            trial = u + scale * du
            t_rms, _ = problem.rms_max_mm(problem.coefficients(trial), weight)
            if float(t_rms[0]) < rms or scale < 1e-3:
                break
            scale *= 0.5
        improved = rms - float(t_rms[0])
        if improved > 0:
            u = trial
            rms = float(t_rms[0])
        history.append(rms)
        if progress is not None:
            progress(steps, rms)
        if improved <= rtol * rms:
            break
    c = problem.coefficients(u)
    rms_a, mx_a = problem.rms_max_mm(c)
    return Fit(
        method="least_squares",
        polynomial=problem.correction.from_array(c),
        rms_mm=float(rms_a[0]),
        max_mm=float(mx_a[0]),
        iterations=steps,
        nfev=problem.evaluations,
        seconds=time.perf_counter() - t0,
        history=tuple(history),
        settings={
            "method": "Gauss-Newton, central-difference Jacobian through the catenary FK",
            "search_space": "the whitened coordinates of the ga fit",
            "start": "all coefficients zero (the line model alone)"
            if start == "line"
            else "the least-squares fit to the exact correction in length space",
            "step_mm": step_mm,
            "max_iterations": max_iterations,
            "rtol": rtol,
            "eps0_mm": 1.0,
            "n_samples": len(problem.poses),
            "objective": objective,
            "orientation_weight_m": weight,
            "correction": correction,
        },
    )


def polynomial_from_measurements(
    robot: Manipulator, lengths: npt.ArrayLike, measured_poses: npt.ArrayLike
) -> Polynomial:
    """The paper's alternative to calibration: its compensation polynomial (eq. 34)
    fitted to the same measurements, by linear least squares.

    A measured pose p_k was reached with lengths l_k, so a compensation that
    commands ``IK_line(p_k) + dl0(p_k)`` for target p_k should command l_k:
    the seven coefficients minimise ``sum |IK_line(p_k) + dl0(p_k) - l_k|^2``
    over every cable of every measurement, with L, h and H of the nominal
    line model at p_k (positions only: at the nominal FK orientation).

    Parameters
    ----------
    robot : Manipulator
        The nominal model (its line IK is the polynomial's base).
    lengths : array_like, (n, m)
        The commanded lengths (m).
    measured_poses : array_like, (n, 6) or (n, 3)
        Where the platform was measured (m, rad).

    Returns
    -------
    Polynomial
    """
    l0 = as_float_array(lengths, "lengths")
    meas = as_float_array(measured_poses, "measured_poses")
    if meas.ndim != 2 or meas.shape[1] not in (3, 6) or l0.shape != (meas.shape[0], robot.n_cables):
        raise invalid(
            "measured_poses",
            meas.shape,
            f"must be (n, 3 or 6) beside lengths (n, {robot.n_cables})",
        )
    poses = meas
    if meas.shape[1] == 3:
        fk = robot.fk(l0, "catenary", on_error="mask")
        poses = np.hstack([meas, np.nan_to_num(np.atleast_2d(fk.poses)[:, 3:])])
    ik = robot.ik(poses, "line")
    design = Polynomial.features(ik.span, ik.height, ik.H).reshape(-1, 7)
    target = (l0 - ik.lengths).ravel()
    coef, *_ = np.linalg.lstsq(design, target, rcond=None)
    return Polynomial(**dict(zip(COEFFICIENT_NAMES, (float(c) for c in coef), strict=True)))

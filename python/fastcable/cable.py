"""One cable: Irvine's elastic catenary and the straight elastic line.

Notation (docs/spec.md): the cable runs from its lower end A (the platform)
to its upper end B (the tower); ``span`` L >= 0 is the horizontal distance,
``height`` h = z_B - z_A, ``l0`` the unstrained length, ``ea`` the axial
stiffness EA0 (N), ``w`` the weight per unstrained metre (N/m). ``H`` is the
horizontal tension and ``V_A`` the vertical force of the cable on A (N,
positive up); V_B = V_A + w l0.

Every function broadcasts its array arguments like a numpy ufunc, returns
float64, and gives numpy scalars for scalar input.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fastcable import _core
from fastcable._arrays import OnError, as_float_array, check_options, invalid, raise_errors

__all__ = [
    "CatenaryShape",
    "CatenarySolution",
    "EndTensions",
    "catenary_end_tensions",
    "catenary_forces",
    "catenary_profile",
    "catenary_shape",
    "catenary_solve",
    "catenary_stretched_length",
    "line_tension",
    "line_unstrained_length",
]

Float = npt.NDArray[np.float64]


def _broadcast(names: tuple[str, ...], *args: npt.ArrayLike) -> tuple[tuple[int, ...], list[Float]]:
    arrays = [as_float_array(a, n) for a, n in zip(args, names, strict=True)]
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        shapes = ", ".join(f"{n}{a.shape}" for n, a in zip(names, arrays, strict=True))
        raise ValueError(f"arguments do not broadcast together: {shapes}") from None
    flat = [np.require(np.broadcast_to(a, shape).ravel(), requirements=["C", "A"]) for a in arrays]
    return shape, flat


def _shaped(a: npt.NDArray[Any], shape: tuple[int, ...]) -> Any:
    return a.reshape(shape)[()]


@dataclass(frozen=True)
class CatenarySolution:
    """Forces and solver report of :func:`catenary_solve`; arrays of the broadcast shape.

    Attributes
    ----------
    H, V_A : ndarray
        Horizontal tension and vertical force at A (N); NaN in failed rows.
    iterations : ndarray of uint32
        Newton iterations per cable.
    residual : ndarray
        Final geometric residual (m).
    status : ndarray of int8
        0 where solved, else a code of ``fastcable.STATUS``.
    """

    H: Float
    V_A: Float
    iterations: npt.NDArray[np.uint32]
    residual: Float
    status: npt.NDArray[np.int8]

    @property
    def ok(self) -> npt.NDArray[np.bool_]:
        """True where the cable was solved."""
        return np.asarray(self.status == 0)


def catenary_solve(
    span: npt.ArrayLike,
    height: npt.ArrayLike,
    l0: npt.ArrayLike,
    ea: npt.ArrayLike,
    w: npt.ArrayLike,
    *,
    tolerance: float = 1e-12,
    max_iterations: int = 100,
    on_error: OnError = "raise",
) -> CatenarySolution:
    """Solve the elastic catenary's forward problem with its solver report.

    Parameters
    ----------
    span, height, l0, ea, w : array_like
        Broadcast together. m, m, m, N, N/m.
    tolerance : float
        Geometric residual tolerance relative to the chord.
    max_iterations : int
        Bound on Newton iterations per cable.
    on_error : {"raise", "mask"}
        ``"raise"``: the first failed cable raises (with ``.row``, its flat
        index); ``"mask"``: failed cables get NaN and a non-zero ``status``.

    Raises
    ------
    ValueError
        Invalid input (NaN, inf, span < 0, l0, ea or w <= 0, coincident ends).
    ConvergenceError
        Newton did not converge.
    """
    shape, (s, h, ln, e, ww) = _broadcast(
        ("span", "height", "l0", "ea", "w"), span, height, l0, ea, w
    )
    tol, its_max = check_options(tolerance, max_iterations)
    out = _core.catenary_forces(
        s,
        h,
        ln,
        e,
        ww,
        tolerance=tol,
        max_iterations=its_max,
        raise_errors=raise_errors(on_error),
    )
    return CatenarySolution(**{k: v.reshape(shape) for k, v in out.items()})


def catenary_forces(
    span: npt.ArrayLike,
    height: npt.ArrayLike,
    l0: npt.ArrayLike,
    ea: npt.ArrayLike,
    w: npt.ArrayLike,
    *,
    tolerance: float = 1e-12,
    max_iterations: int = 100,
    on_error: OnError = "raise",
) -> tuple[Float, Float]:
    """End forces ``(H, V_A)`` (N) of elastic catenaries with the given geometry.

    Parameters are those of :func:`catenary_solve`; the result has their
    broadcast shape.

    Examples
    --------
    >>> import fastcable as fc
    >>> H, V_A = fc.catenary_forces(19.57, 9.6, 21.8, 8.0425e6, 5.047)
    """
    # One cable of plain floats: the solve without arrays around it.
    if (
        on_error == "raise"
        and type(span) is float
        and type(height) is float
        and type(l0) is float
        and type(ea) is float
        and type(w) is float
    ):
        tol, its_max = check_options(tolerance, max_iterations)
        hh, va = _core.catenary_forces_one(
            span, height, l0, ea, w, tolerance=tol, max_iterations=its_max
        )
        return np.float64(hh), np.float64(va)
    sol = catenary_solve(
        span,
        height,
        l0,
        ea,
        w,
        tolerance=tolerance,
        max_iterations=max_iterations,
        on_error=on_error,
    )
    return sol.H[()], sol.V_A[()]


class CatenaryShape(tuple[Float, Float]):
    """``(span, height)`` (m) of cables, unpacking as a pair, with ``status``.

    Attributes
    ----------
    span, height : ndarray
        Horizontal span L and height h = z_B - z_A (m); NaN in failed cables.
    status : ndarray of int8
        0 where the shape was computed, else a code of ``fastcable.STATUS``
        (``on_error="mask"``).
    """

    status: npt.NDArray[np.int8]

    def __new__(cls, span: Float, height: Float, status: npt.NDArray[np.int8]) -> CatenaryShape:
        obj = super().__new__(cls, (span, height))
        obj.status = status
        return obj

    @property
    def span(self) -> Float:
        """Horizontal span L (m)."""
        return self[0]

    @property
    def height(self) -> Float:
        """Height h = z_B - z_A (m)."""
        return self[1]


def catenary_shape(
    H: npt.ArrayLike,
    V_A: npt.ArrayLike,
    l0: npt.ArrayLike,
    ea: npt.ArrayLike,
    w: npt.ArrayLike,
    *,
    on_error: OnError = "raise",
) -> CatenaryShape:
    """Span and height ``(L, h)`` (m) of cables under end forces ``H``, ``V_A`` (N).

    Returns a pair ``span, height`` of the broadcast shape that also carries
    ``.status`` (non-zero where ``on_error="mask"`` marked a failed cable).
    Raises ``ValueError`` for H < 0, non-finite V_A, or l0, ea, w <= 0.
    """
    shape, (hh, va, ln, e, ww) = _broadcast(("H", "V_A", "l0", "ea", "w"), H, V_A, l0, ea, w)
    out = _core.catenary_shape(hh, va, ln, e, ww, raise_errors=raise_errors(on_error))
    return CatenaryShape(**{k: _shaped(v, shape) for k, v in out.items()})


@dataclass(frozen=True)
class EndTensions:
    """Tensions (N) and tangent angles above the horizontal (rad, direction
    A -> B) at both ends of cables; arrays of the broadcast shape, NaN in
    failed cables, whose ``status`` is non-zero (``on_error="mask"``)."""

    tension_a: Float
    tension_b: Float
    angle_a: Float
    angle_b: Float
    status: npt.NDArray[np.int8]


def _ends(args: tuple[npt.ArrayLike, ...], on_error: OnError) -> dict[str, npt.NDArray[Any]]:
    """The core's ends of the broadcast cables by name, each of their shape."""
    shape, arrays = _broadcast(("H", "V_A", "l0", "ea", "w"), *args)
    out = _core.catenary_ends(*arrays, raise_errors=raise_errors(on_error))
    return {k: _shaped(v, shape) for k, v in out.items()}


def catenary_end_tensions(
    H: npt.ArrayLike,
    V_A: npt.ArrayLike,
    l0: npt.ArrayLike,
    ea: npt.ArrayLike,
    w: npt.ArrayLike,
    *,
    on_error: OnError = "raise",
) -> EndTensions:
    """Tension and tangent angle at both ends of cables under end forces ``H``, ``V_A`` (N).

    Raises ``ValueError`` for invalid input (as :func:`catenary_shape`), or
    marks the cable with ``on_error="mask"``.
    """
    ends = _ends((H, V_A, l0, ea, w), on_error)
    ends.pop("stretched_length")
    return EndTensions(**ends)


def catenary_stretched_length(
    H: npt.ArrayLike,
    V_A: npt.ArrayLike,
    l0: npt.ArrayLike,
    ea: npt.ArrayLike,
    w: npt.ArrayLike,
    *,
    on_error: OnError = "raise",
) -> Float:
    """The strained arc length (m) of cables under end forces ``H``, ``V_A`` (N).

    NaN in cables ``on_error="mask"`` marks; raises as :func:`catenary_end_tensions`.
    """
    out: Float = _ends((H, V_A, l0, ea, w), on_error)["stretched_length"]
    return out


def catenary_profile(H: float, V_A: float, l0: float, ea: float, w: float, n: int = 101) -> Float:
    """``n`` points (x, z) (m) of one cable's strained profile, shape (n, 2).

    From A at (0, 0) to B at (L, h), equally spaced in unstrained arc length,
    x horizontal towards B.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 2 <= n <= 10_000_000:
        raise invalid("n", n, "must be an integer from 2 to 10^7")
    values = [
        as_float_array(x, name)
        for x, name in ((H, "H"), (V_A, "V_A"), (l0, "l0"), (ea, "ea"), (w, "w"))
    ]
    for v, name in zip(values, ("H", "V_A", "l0", "ea", "w"), strict=True):
        if v.shape != ():
            raise invalid(name, v.shape, "must be a scalar")
    hh, va, ln, e, ww = (float(v) for v in values)
    return _core.catenary_profile(hh, va, ln, e, ww, int(n))


def line_tension(chord: npt.ArrayLike, l0: npt.ArrayLike, ea: npt.ArrayLike) -> Float:
    """Tension (N) of a straight massless elastic cable: T = EA (chord - l0) / l0."""
    c, ln, e = (as_float_array(x, n) for x, n in ((chord, "chord"), (l0, "l0"), (ea, "ea")))
    out: Float = (e * (c - ln) / ln)[()]
    return out


def line_unstrained_length(
    chord: npt.ArrayLike, tension: npt.ArrayLike, ea: npt.ArrayLike
) -> Float:
    """Unstrained length (m) carrying ``tension`` over ``chord``: l0 = chord / (1 + T / EA)."""
    c, t, e = (
        as_float_array(x, n) for x, n in ((chord, "chord"), (tension, "tension"), (ea, "ea"))
    )
    out: Float = (c / (1.0 + t / e))[()]
    return out

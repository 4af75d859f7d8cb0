"""Turning what a user passes into the arrays the Rust core reads."""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

OnError = Literal["raise", "mask"]
CableName = Literal["catenary", "line"]
Basis = Literal["euler", "twist"]


def invalid(argument: str, value: object, reason: str) -> ValueError:
    """A ValueError naming the argument, with ``.argument`` and ``.value`` like the core's."""
    err = ValueError(f"invalid input: {argument} = {value!r} ({reason})")
    err.argument = argument  # type: ignore[attr-defined]
    err.value = value  # type: ignore[attr-defined]
    err.row = None  # type: ignore[attr-defined]
    return err


def as_float_array(x: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """``x`` as an aligned, C-contiguous float64 array, naming ``name`` if it cannot be.

    Complex input is refused rather than silently losing an imaginary part.
    """
    try:
        raw = np.asarray(x)
        if np.iscomplexobj(raw):
            if np.any(raw.imag != 0):
                raise ValueError("complex numbers with an imaginary part are not accepted")
            raw = raw.real
        a = np.require(raw.astype(np.float64, copy=False), requirements=["C", "A"])
    except (TypeError, ValueError, OverflowError) as exc:
        raise invalid(name, x, f"must be convertible to float64 numbers: {exc}") from None
    return a


def as_rows(x: npt.ArrayLike, name: str, width: int) -> tuple[npt.NDArray[np.float64], bool]:
    """``x`` as a C-contiguous (n, width) float64 array, and whether it was one row (width,)."""
    a = as_float_array(x, name)
    if a.ndim == 1 and a.shape[0] == width:
        return np.require(a.reshape(1, width), requirements=["C", "A"]), True
    if a.ndim == 2 and a.shape[1] == width:
        return a, False
    raise invalid(name, a.shape, f"must have shape ({width},) or (n, {width})")


def as_rows6(x: npt.ArrayLike, name: str) -> tuple[npt.NDArray[np.float64], bool]:
    """``x`` as a C-contiguous (n, 6) float64 array, and whether it was one row (6,)."""
    return as_rows(x, name, 6)


_FLOAT64 = np.dtype(np.float64)


def as_row(x: npt.ArrayLike, name: str, width: int) -> npt.NDArray[np.float64] | None:
    """``x`` as one C-contiguous (width,) float64 row, or None if it is a batch.

    A C-contiguous, aligned, writeable native float64 array of that shape
    passes through untouched (the control loop's case, checked in a few
    attribute reads); anything else goes through :func:`as_rows`.
    """
    if type(x) is np.ndarray and x.dtype is _FLOAT64 and x.shape == (width,) and x.flags.carray:
        return x
    rows, single = as_rows(x, name, width)
    return rows[0] if single else None


def check_options(tolerance: float, max_iterations: int) -> tuple[float, int]:
    """Validate the solvers' keyword options: 0 < tolerance < 1, 1 <= max_iterations <= 10^6."""
    # Plain floats and ints in range (NaN fails the comparison) need no conversion.
    if (
        type(tolerance) is float
        and 0.0 < tolerance < 1.0
        and type(max_iterations) is int
        and 1 <= max_iterations <= 1_000_000
    ):
        return tolerance, max_iterations
    try:
        tol = float(tolerance)
    except (TypeError, ValueError):
        raise invalid("tolerance", tolerance, "must be a number") from None
    if not (np.isfinite(tol) and 0.0 < tol < 1.0):
        raise invalid("tolerance", tolerance, "must be in (0, 1)")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, int | np.integer):
        raise invalid("max_iterations", max_iterations, "must be an integer")
    if not 1 <= int(max_iterations) <= 1_000_000:
        raise invalid("max_iterations", max_iterations, "must be from 1 to 10^6")
    return tol, int(max_iterations)


def raise_errors(on_error: str) -> bool:
    """Whether batches raise on a failed row (``"raise"``) or mark it (``"mask"``)."""
    if on_error == "raise":
        return True
    if on_error == "mask":
        return False
    raise invalid("on_error", on_error, 'must be "raise" or "mask"')


Distribution = Literal["min_norm", "closest_to_mean"]


def check_distribution(distribution: str) -> str:
    """Validate a tension-distribution rule name."""
    if distribution not in ("min_norm", "closest_to_mean"):
        raise invalid("distribution", distribution, 'must be "min_norm" or "closest_to_mean"')
    return distribution


def check_cable(cable: str) -> str:
    """Validate a cable-model name."""
    if cable not in ("catenary", "line"):
        raise invalid("cable", cable, 'must be "catenary" or "line"')
    return cable

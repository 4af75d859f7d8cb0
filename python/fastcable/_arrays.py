"""Turning what a user passes into the arrays the Rust core reads."""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

OnError = Literal["raise", "mask"]


def as_float_array(x: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """Convert ``x`` to a float64 array, naming ``name`` if it cannot be."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be convertible to float64 numbers: {exc}") from None
    return a


def as_rows6(x: npt.ArrayLike, name: str) -> tuple[npt.NDArray[np.float64], bool]:
    """``x`` as a C-contiguous (n, 6) float64 array, and whether it was one row (6,)."""
    a = as_float_array(x, name)
    if a.ndim == 1 and a.shape[0] == 6:
        return np.ascontiguousarray(a.reshape(1, 6)), True
    if a.ndim == 2 and a.shape[1] == 6:
        return np.ascontiguousarray(a), False
    raise ValueError(f"{name} must have shape (6,) or (n, 6), got {a.shape}")


def raise_errors(on_error: str) -> bool:
    """Whether batches raise on a failed row (``"raise"``) or mark it (``"mask"``)."""
    if on_error == "raise":
        return True
    if on_error == "mask":
        return False
    raise ValueError(f'on_error must be "raise" or "mask", got {on_error!r}')


def check_cable(cable: str) -> str:
    """Validate a cable-model name."""
    if cable not in ("catenary", "line"):
        raise ValueError(f'cable must be "catenary" or "line", got {cable!r}')
    return cable

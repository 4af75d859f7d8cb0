"""Hardening (issue 5): fuzz and property tests of the whole public Python API.

Every public entry point is fed random and adversarial input by hypothesis:
NaN, +-inf, zeros, negatives, 1e300, 1e-300, subnormals, wrong shapes, wrong
dtypes (int, float16/32, long double, big-endian, bool, complex, object,
strings, lists), non-contiguous, Fortran-ordered, unaligned and read-only
arrays, 0-d and empty batches. The contract (docs/spec.md, issue 5):

* a result has finite values, except in ``on_error="mask"`` rows whose status
  is not 0, which are NaN;
* otherwise exactly one documented exception: ``ValueError`` naming the
  argument (``fc.SlackCableError`` and ``fc.SingularConfigurationError`` are
  ValueErrors) or ``fc.ConvergenceError``. ``TypeError`` is allowed only
  for a keyword option of the wrong Python type (``tolerance=None``);
* anything else fails: ``pyo3_runtime.PanicException`` (a BaseException),
  SystemError, OverflowError, AttributeError, a hang (each call is timed, and
  a watchdog kills a run stuck for 60 s), a crash of the interpreter;
* a converted input (float32, int, strided, ...) gives bit-for-bit the result
  of its float64 C-contiguous equivalent;
* in a batch, raise mode raises for the first row mask mode marks, with the
  exception type of its status and ``.row`` its index; solved rows are right
  (the net wrench at an IK or FK answer is zero, a solved catenary closes).

Each hypothesis example is a small batch, so every fuzz test reaches >= 1e4
generated cases (rows; one call for scalar-only entry points); the count is
asserted and printed. Bugs found are kept as failing tests at the end of the
file ("Regressions").
"""

from __future__ import annotations

import copy
import faulthandler
import importlib.util
import json
import math
import os
import subprocess
import sys
import textwrap
import time
import warnings
from collections import Counter
from contextlib import contextmanager
from pathlib import Path

import fastcable as fc
import numpy as np
import pytest
from fastcable.config import fast_config
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROBOT = fc.fast_model()
CENTRE = np.array([0.0, 0.0, 8.4, 0.0, 0.0, 0.0])
L_CENTRE = ROBOT.ik(CENTRE).lengths
EA_FAST = float(ROBOT.ea[0])
W_FAST = float(ROBOT.w[0])

DOCUMENTED = (ValueError, fc.ConvergenceError)
CALL_BOUND_S = 5.0  # wall clock per call
WATCHDOG_S = 60.0  # per hypothesis example: the process dies (with a traceback) past this
MIN_CASES = 10_000
CASES: Counter[str] = Counter()

FMAX = sys.float_info.max
ADVERSARIAL = (
    math.nan,
    math.inf,
    -math.inf,
    0.0,
    -0.0,
    -1.0,
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    5e-324,
    -5e-324,
    sys.float_info.min,
    FMAX,
    -FMAX,
    1e154,
    1e-154,
    1e16,
    -1e16,
)
adversarial_floats = st.one_of(
    st.sampled_from(ADVERSARIAL),
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True),
)

FUZZ = settings(
    deadline=None,  # the per-call bound and the watchdog catch hangs
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    report_multiple_bugs=False,  # shrink one failure, not all: keeps a failing run short
)


def fuzz(max_examples: int) -> settings:
    return settings(FUZZ, max_examples=max_examples)


# ---------------------------------------------------------------------------
# The oracle: what a call may do
# ---------------------------------------------------------------------------
@contextmanager
def watchdog(seconds: float = WATCHDOG_S):
    """Kill the process with a traceback if the block hangs (a hang must fail, not stall CI)."""
    faulthandler.dump_traceback_later(seconds, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


class Outcome:
    """What one call did: ``result`` or a documented exception ``exc``."""

    __slots__ = ("exc", "result")

    def __init__(self, result=None, exc=None):
        self.result = result
        self.exc = exc


def call(f, *args, allow_type_error: bool = False, **kwargs) -> Outcome:
    """Call ``f``; fail on anything but a result or a documented exception, or a slow call."""
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # ComplexWarning, overflow in casts of the inputs
            out = Outcome(result=f(*args, **kwargs))
    except DOCUMENTED as exc:
        out = Outcome(exc=exc)
    except TypeError as exc:
        if not allow_type_error:
            pytest.fail(f"{_name(f)} raised TypeError (not documented here): {exc!r}")
        out = Outcome(exc=exc)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # PanicException is a BaseException
        pytest.fail(
            f"{_name(f)} raised undocumented {type(exc).__module__}.{type(exc).__qualname__}: {exc!r}"
        )
    dt = time.perf_counter() - t0
    assert dt < CALL_BOUND_S, f"{_name(f)} took {dt:.1f} s (bound {CALL_BOUND_S} s)"
    return out


def _name(f) -> str:
    return getattr(f, "__qualname__", repr(f))


def check_exception(exc: BaseException, names: tuple[str, ...], n_rows: int | None) -> None:
    """A documented exception carries what the docs say it carries."""
    msg = str(exc)
    assert msg, f"{type(exc).__name__} without a message"
    if isinstance(exc, fc.SlackCableError):
        assert 0 <= exc.cable < 6, f"SlackCableError.cable = {exc.cable}"
        assert not np.isnan(exc.tension)
    elif isinstance(exc, fc.ConvergenceError):
        assert isinstance(exc, RuntimeError)
        assert exc.iterations >= 0, msg
        assert hasattr(exc, "residual"), msg
    elif isinstance(exc, fc.SingularConfigurationError):
        pass
    elif isinstance(exc, ValueError):
        assert any(n in msg for n in names), f"ValueError does not name one of {names}: {msg!r}"
    row = getattr(exc, "row", None)
    if row is not None and n_rows is not None:
        assert 0 <= row < max(n_rows, 1), f".row = {row} outside the batch of {n_rows}"


def _fields(result) -> dict[str, np.ndarray]:
    if isinstance(result, tuple):
        return {f"out{i}": np.asarray(a) for i, a in enumerate(result)}
    if isinstance(result, np.ndarray):
        return {"out": result}
    return {k: np.asarray(getattr(result, k)) for k in result.__dataclass_fields__}


def same_outcome(a: Outcome, b: Outcome, what: str) -> None:
    """Bit-for-bit the same result (values, dtypes, shapes), or the same exception and row."""
    if a.exc is not None or b.exc is not None:
        assert type(a.exc) is type(b.exc), f"{what}: {a.exc!r} vs {b.exc!r}"
        assert getattr(a.exc, "row", None) == getattr(b.exc, "row", None), what
        return
    fa, fb = _fields(a.result), _fields(b.result)
    assert fa.keys() == fb.keys()
    for k in fa:
        assert fa[k].dtype == fb[k].dtype and fa[k].shape == fb[k].shape, f"{what}: {k}"
        assert np.array_equal(fa[k], fb[k], equal_nan=True), f"{what}: {k} differs"


def all_finite(result, what: str) -> None:
    for k, v in _fields(result).items():
        if v.dtype.kind in "fc":
            assert np.all(np.isfinite(v)), f"{what}: non-finite {k} without an error: {v}"


EXC_OF_STATUS = {
    1: lambda e: type(e) is ValueError,
    2: lambda e: isinstance(e, fc.ConvergenceError),
    3: lambda e: isinstance(e, fc.SlackCableError),
    4: lambda e: isinstance(e, fc.SingularConfigurationError),
    5: lambda e: isinstance(e, DOCUMENTED),
}


def check_masked(result, nan_fields: tuple[str, ...], what: str) -> np.ndarray:
    """A mask-mode result: documented statuses, finite solved rows, NaN failed rows. Returns ok."""
    status = np.asarray(result.status)
    assert status.dtype == np.int8
    assert np.all(np.isin(status, list(fc.STATUS))), f"{what}: undocumented status {status}"
    ok = status == 0
    for k, v in _fields(result).items():
        if v.dtype.kind != "f":
            continue
        assert np.all(np.isfinite(v[ok])), f"{what}: non-finite {k} in a solved row"
        if k in nan_fields:
            assert np.all(np.isnan(v[~ok])), f"{what}: {k} not NaN in a failed row"
    return ok


def check_raise_matches_mask(masked, raised: Outcome, what: str) -> None:
    """Raise mode: the result of mask mode if every row solved, else the first failed row's error."""
    status = np.asarray(masked.status).reshape(-1)
    bad = np.flatnonzero(status != 0)
    if len(bad) == 0:
        assert raised.exc is None, f"{what}: raise mode raised {raised.exc!r}, mask mode solved all"
        same_outcome(Outcome(masked), raised, what)
        return
    exc = raised.exc
    assert exc is not None, f"{what}: mask mode failed rows {bad[:5]}, raise mode returned"
    assert getattr(exc, "row", 0) == bad[0], f"{what}: .row = {exc.row}, first failed row {bad[0]}"
    code = int(status[bad[0]])
    assert EXC_OF_STATUS[code](exc), f"{what}: row status {code} ({fc.STATUS[code]}) but {exc!r}"


def wrench_is_zero(robot, q, lengths, cable, tension) -> np.ndarray:
    """Rows where cables of ``lengths`` and the weight balance at ``q`` (the answer is right)."""
    w = robot.wrench(q, lengths, cable)
    scale = robot.weight + tension.sum(axis=-1)
    f_ok = np.max(np.abs(w[..., :3]), axis=-1) <= 1e-7 * scale
    m_ok = np.max(np.abs(w[..., 3:]), axis=-1) <= 1e-7 * 1.5 * scale
    return f_ok & m_ok


# ---------------------------------------------------------------------------
# Strategies: values, corruptions, dtypes and layouts, shapes
# ---------------------------------------------------------------------------
@st.composite
def scaled_rows(draw, n: int, lo, hi) -> np.ndarray:
    """(n, k) values in [lo, hi] per column: uniform, with the bounds themselves now and then.

    The bulk comes from a numpy generator seeded by hypothesis (drawing every float through
    hypothesis costs ~2 ms an example); the adversarial values are hypothesis's own, in
    :func:`corrupt`, so they shrink well.
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    u = rng.random((n, lo.size))
    if draw(st.booleans()):
        u[rng.random(u.shape) < 0.05] = 0.0
        u[rng.random(u.shape) < 0.05] = 1.0
    return lo + (hi - lo) * u


@st.composite
def corrupt(draw, a: np.ndarray) -> np.ndarray:
    """``a`` with a few entries replaced by adversarial floats (often none)."""
    a = np.array(a, dtype=np.float64, copy=True)
    if a.size == 0:
        return a
    k = draw(st.one_of(st.just(0), st.integers(0, 3), st.integers(0, max(1, a.size // 8))))
    flat = a.reshape(-1)
    for _ in range(k):
        flat[draw(st.integers(0, flat.size - 1))] = draw(adversarial_floats)
    return a


# Converted, not misread: each gives the result of np.asarray(x, float64) (C order).
LAYOUTS = (
    "c",
    "fortran",
    "strided",
    "negative-stride",
    "transposed",
    "list",
    "tuple",
    "readonly",
    # "unaligned": rejected ("must be a C-contiguous float64 array"); test_unaligned_arrays_...
    "big-endian",
    "float32",
    "float16",
    "longdouble",
    "int64",
    "int32",
    "uint8",
    "bool",
    "complex",
    "object",
    "str",
)


def present(a: np.ndarray, how: str):
    """``a`` (float64) as the user might pass it."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        if how == "c":
            return np.ascontiguousarray(a)
        if how == "fortran":
            return np.asfortranarray(a)
        if how == "strided":
            return np.repeat(a, 2, axis=-1)[..., ::2] if a.ndim else a
        if how == "negative-stride":
            return np.ascontiguousarray(a[::-1])[::-1] if a.ndim else a
        if how == "transposed":
            return np.ascontiguousarray(a.T).T
        if how == "list":
            return a.tolist()
        if how == "tuple":
            return (
                tuple(map(tuple, a.tolist())) if a.ndim == 2 else tuple(np.atleast_1d(a).tolist())
            )
        if how == "readonly":
            b = a.copy()
            b.flags.writeable = False
            return b
        if how == "unaligned":
            buf = np.zeros(a.size * 8 + 1, np.uint8)
            u = buf[1:].view(np.float64).reshape(a.shape)
            u[...] = a
            return u
        if how == "big-endian":
            return a.astype(">f8")
        if how == "complex":
            return a.astype(np.complex128)  # zero imaginary part: converts exactly
        if how == "object":
            return a.astype(object)
        if how == "str":
            return a.astype(str)
        return a.astype(how)


def canonical(x) -> np.ndarray:
    """The float64 C-contiguous (aligned, fresh) array the library must read ``x`` as."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.array(x, dtype=np.float64, order="C", copy=True)


# Rows of poses: the workspace, a box far wider, and absurd.
POSE_REGIONS = {
    "workspace": ([-2.5, -2.5, 7.5, -0.12, -0.12, -0.12], [2.5, 2.5, 11.0, 0.12, 0.12, 0.12]),
    "wide": ([-10, -10, 2, -0.53, -0.53, -0.53], [10, 10, 16, 0.53, 0.53, 0.53]),
    "absurd": ([-40, -40, -10, -7, -7, -7], [40, 40, 40, 7, 7, 7]),
}
WRONG_ROW_SHAPES = ("()", "(5,)", "(7,)", "(n,5)", "(n,7)", "(6,1)", "(1,6,1)", "(2,n,6)", "(0,)")


def wrong_shape(a: np.ndarray, kind: str) -> np.ndarray:
    n = max(len(a), 1)
    flat = np.resize(a.reshape(-1), 2 * n * 7 + 7)
    shape = {
        "()": (),
        "(5,)": (5,),
        "(7,)": (7,),
        "(n,5)": (n, 5),
        "(n,7)": (n, 7),
        "(6,1)": (6, 1),
        "(1,6,1)": (1, 6, 1),
        "(2,n,6)": (2, n, 6),
        "(0,)": (0,),
    }[kind]
    return flat[: math.prod(shape)].reshape(shape)


@st.composite
def pose_batches(draw, n_min: int = 14, n_max: int = 30):
    """(poses as passed, row count: 1 for a single (6,) row, None for a wrong shape)."""
    region = draw(st.sampled_from(tuple(POSE_REGIONS)))
    n = draw(st.integers(n_min, n_max))
    q = draw(corrupt(draw(scaled_rows(n, *POSE_REGIONS[region]))))
    form = draw(st.sampled_from(("batch",) * 8 + ("single", "empty", "wrong")))
    if form == "single":
        q = q[0]
    elif form == "empty":
        q = q[:0]
    elif form == "wrong":
        q = wrong_shape(q, draw(st.sampled_from(WRONG_ROW_SHAPES)))
    x = present(q, draw(st.sampled_from(LAYOUTS)))
    rows = {"batch": n, "single": 1, "empty": 0, "wrong": None}[form]
    return x, rows


# ---------------------------------------------------------------------------
# Fuzz: the manipulator
# ---------------------------------------------------------------------------
IK_NAN = ("lengths", "H", "V_A", "span", "height", "chord")
FK_NAN = ("poses", "H", "V_A")


def check_ik(robot, x, rows, cable, oracle: bool = True, what: str = "ik") -> np.ndarray | None:
    """Mask and raise mode IK of ``x``, checked; the solved float64 lengths (or None)."""
    names = ("poses",)
    masked = call(robot.ik, x, cable, on_error="mask")
    if not (isinstance(x, np.ndarray) and x.dtype == np.float64 and x.flags.c_contiguous):
        ref = call(robot.ik, canonical(x), cable, on_error="mask")
        same_outcome(masked, ref, f"{what} converted input")
    if rows is None:  # a wrong shape
        assert masked.exc is not None and type(masked.exc) is ValueError, f"{what}: shape accepted"
        check_exception(masked.exc, names, None)
        return None
    if masked.exc is not None:
        check_exception(masked.exc, names, rows)
        assert rows == 0 and type(masked.exc) is ValueError, (
            f"{what}: mask mode raised {masked.exc!r}"
        )
        return None
    res = masked.result
    q = canonical(x).reshape(-1, 6)
    assert res.lengths.shape == np.shape(canonical(x)), f"{what}: shape {res.lengths.shape}"
    ok = check_masked(res, IK_NAN, what).reshape(-1)
    raised = call(robot.ik, x, cable)
    if raised.exc is not None:
        check_exception(raised.exc, names, rows)
    check_raise_matches_mask(res, raised, what)
    lengths = res.lengths.reshape(-1, 6)
    if oracle and ok.any():
        right = wrench_is_zero(robot, q[ok], lengths[ok], cable, res.tension.reshape(-1, 6)[ok])
        assert right.all(), f"{what}: IK answer is not an equilibrium at {q[ok][~right][:3]}"
    CASES["robot.ik"] += rows
    return lengths[ok]


@st.composite
def length_batches(draw):
    """Lengths near the IK of random poses (so some are feasible), corrupted."""
    n = draw(st.integers(14, 28))
    q = draw(scaled_rows(n, *POSE_REGIONS[draw(st.sampled_from(("workspace", "wide")))]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ik = ROBOT.ik(q, "line", on_error="mask")
    lengths = np.where(np.isfinite(ik.lengths), ik.lengths, 22.0)
    scale = draw(st.sampled_from((0.0, 1e-6, 1e-3, 0.05, 0.5)))
    lengths = lengths * (1.0 + scale * draw(scaled_rows(n, [-1] * 6, [1] * 6)))
    lengths = draw(corrupt(lengths))
    return lengths, q


def _guess(draw, n, q):
    kind = draw(st.sampled_from(("none", "none", "rows", "one", "wrong-rows", "wrong-shape")))
    if kind == "none":
        return None, True
    if kind == "rows":
        g = draw(corrupt(q + draw(scaled_rows(n, [-0.1] * 6, [0.1] * 6))))
    elif kind == "one":
        g = draw(corrupt(q[:1]))[0]
    elif kind == "wrong-rows":
        return q[: max(2, n // 2)], n in (1, max(2, n // 2))
    else:
        return wrong_shape(q, draw(st.sampled_from(WRONG_ROW_SHAPES))), False
    return present(g, draw(st.sampled_from(LAYOUTS))), True


def test_fuzz_ik():
    @fuzz(900)
    @given(batch=pose_batches(), cable=st.sampled_from(("catenary", "line")))
    def run(batch, cable):
        x, rows = batch
        with watchdog():
            check_ik(ROBOT, x, rows, cable)

    run()
    print(f"robot.ik: {CASES['robot.ik']} generated rows")
    assert CASES["robot.ik"] >= MIN_CASES


def test_fuzz_fk():
    @fuzz(850)
    @given(
        batch=length_batches(),
        layout=st.sampled_from(LAYOUTS),
        cable=st.sampled_from(("catenary", "line")),
        sequence=st.booleans(),
        data=st.data(),
    )
    def run(batch, layout, cable, sequence, data):
        lengths, q = batch
        n = len(lengths)
        guess, guess_ok = _guess(data.draw, n, q)
        if sequence and guess_ok and guess is not None and np.ndim(guess) == 2 and len(guess) > 1:
            # a sequence starts from one pose (several are refused: tests/test_api.py)
            guess = guess[0]
        x = present(lengths, layout)
        names = ("lengths", "guess")
        kw = dict(guess=guess, sequence=sequence)
        with watchdog():
            masked = call(ROBOT.fk, x, cable, on_error="mask", **kw)
            if layout != "c":
                ref = call(ROBOT.fk, canonical(x), cable, on_error="mask", **kw)
                same_outcome(masked, ref, "fk converted input")
            if not guess_ok:
                assert masked.exc is not None and type(masked.exc) is ValueError
                check_exception(masked.exc, ("guess",), None)
                CASES["robot.fk"] += 1
                return
            assert masked.exc is None, f"fk mask mode raised {masked.exc!r}"
            res = masked.result
            assert res.poses.shape == (n, 6)
            ok = check_masked(res, FK_NAN, "fk")
            raised = call(ROBOT.fk, x, cable, **kw)
            if raised.exc is not None:
                check_exception(raised.exc, names, n)
            check_raise_matches_mask(res, raised, "fk")
            if ok.any():
                t = np.hypot(res.H, res.V_A)[ok]
                used = canonical(x)  # the lengths as the library read them (float32: rounded)
                right = wrench_is_zero(ROBOT, res.poses[ok], used[ok], cable, t)
                assert right.all(), (
                    f"fk: answer is not an equilibrium for {lengths[ok][~right][:3]}"
                )
            # a single row (6,) answers like its batch row
            one = call(
                ROBOT.fk,
                x[0] if isinstance(x, np.ndarray) else lengths[0],
                cable,
                on_error="mask",
                guess=None if guess is None or sequence else (canonical(guess).reshape(-1, 6)[0]),
            )
            assert one.exc is None and one.result.poses.shape == (6,)
        CASES["robot.fk"] += n

    run()
    print(f"robot.fk: {CASES['robot.fk']} generated rows")
    assert CASES["robot.fk"] >= MIN_CASES


def _peel(f, q, lengths, names, what):
    """Call ``f(q[i:], lengths[i:])`` from each row after the last failed one: every row is run."""
    i, n = 0, len(q)
    while i < n:
        out = call(f, q[i:], lengths[i:])
        if out.exc is None:
            all_finite(out.result, what)
            return out.result
        check_exception(out.exc, names, n - i)
        i += getattr(out.exc, "row", n - i - 1) + 1
    return None


def _stiffness_wrench_fuzz(entry: str):
    if entry == "stiffness":

        def f(q, lengths=None, cable="catenary"):
            return ROBOT.stiffness(q, cable, lengths=lengths)

    elif entry == "parameter_jacobian":

        def f(q, lengths, cable="catenary"):
            return ROBOT.parameter_jacobian(q, lengths, cable).matrix

    else:
        f = ROBOT.wrench

    @fuzz(750)
    @given(
        qb=pose_batches(),
        lb=length_batches(),
        cable=st.sampled_from(("catenary", "line")),
        default_lengths=st.booleans(),
    )
    def run(qb, lb, cable, default_lengths):
        x, rows = qb
        lengths, _ = lb
        names = ("poses", "lengths")
        with watchdog():
            if entry == "stiffness" and default_lengths:
                out = call(f, x, cable=cable)
                ref = call(f, canonical(x), cable=cable)
            else:
                if rows is not None and rows not in (0, 1):
                    lengths = np.resize(lengths, (rows, 6))
                elif rows == 0:
                    lengths = lengths[:0]
                out = call(f, x, lengths, cable=cable)
                ref = call(f, canonical(x), lengths, cable=cable)
            same_outcome(out, ref, f"{entry} converted input")
            if rows is None:
                assert out.exc is not None and type(out.exc) is ValueError
                check_exception(out.exc, names, None)
                CASES[f"robot.{entry}"] += 1
                return
            if out.exc is not None:
                check_exception(out.exc, names, rows)
            else:
                all_finite(out.result, entry)
                want = {"stiffness": (6, 6), "parameter_jacobian": (6, 55)}.get(entry, (6,))
                lead = () if np.ndim(canonical(x)) == 1 else (rows,)
                assert out.result.shape == lead + want
            if rows > 1 and not (entry == "stiffness" and default_lengths):
                q = canonical(x)
                _peel(lambda a, b: f(a, b, cable), q, lengths, names, entry)
        CASES[f"robot.{entry}"] += max(rows, 1)

    run()
    print(f"robot.{entry}: {CASES[f'robot.{entry}']} generated rows")
    assert CASES[f"robot.{entry}"] >= MIN_CASES


def test_fuzz_stiffness():
    _stiffness_wrench_fuzz("stiffness")


def test_fuzz_wrench():
    _stiffness_wrench_fuzz("wrench")


def test_fuzz_parameter_jacobian():
    _stiffness_wrench_fuzz("parameter_jacobian")


# ---------------------------------------------------------------------------
# Fuzz: one cable
# ---------------------------------------------------------------------------
CAT_NAMES = ("span", "height", "l0", "ea", "w")
SHAPE_NAMES = ("H", "V_A", "l0", "ea", "w")


@st.composite
def cable_args(draw, kind: str):
    """Five broadcastable argument arrays (sometimes not), as passed, and their float64 forms."""
    n = draw(st.integers(10, 24))
    u = draw(scaled_rows(n, [0] * 5, [1] * 5)).T
    if kind == "forces":
        span = 50 * u[0] * draw(st.sampled_from((1.0, 1.0, 1e-6, 0.0)))
        height = -30 + 80 * u[1]
        chord = np.hypot(span, height)
        l0 = np.maximum(chord, 1e-3) * 10 ** (-0.5 + u[2])  # 0.3x-3x the chord
        base = [span, height, l0, 10 ** (3 + 7 * u[3]), 10 ** (-2 + 4 * u[4])]
    else:
        H = 10 ** (-2 + 9 * u[0]) * draw(st.sampled_from((1.0, 1.0, 0.0)))
        V_A = (-1 + 2 * u[1]) * 10 ** draw(st.integers(0, 6))
        base = [H, V_A, 10 ** (-1 + 3.5 * u[2]), 10 ** (3 + 7 * u[3]), 10 ** (-2 + 4 * u[4])]
    passed, floats = [], []
    for a in base:
        a = draw(corrupt(a))
        form = draw(st.sampled_from(("n",) * 5 + ("scalar", "1", "column", "bad")))
        if form == "scalar":
            a = a[0]
        elif form == "1":
            a = a[:1]
        elif form == "column":
            a = a.reshape(n, 1)
        elif form == "bad":
            a = a[: max(2, n - 3)]
        a = np.asarray(a)
        floats.append(a)
        passed.append(present(a, draw(st.sampled_from(LAYOUTS))) if a.ndim else a.item())
    try:
        shape = np.broadcast_shapes(*(np.shape(a) for a in floats))
    except ValueError:
        shape = None
    return passed, [canonical(p) for p in passed], shape


def _count(shape) -> int:
    return max(1, math.prod(shape)) if shape is not None else 1


def _check_closure(sol, ok, floats, shape) -> None:
    """A solved cable closes: its shape under (H, V_A) is the given span and height."""
    with np.errstate(all="ignore"):  # an overflowing tolerance is no check, not an error
        b = [np.broadcast_to(a, shape)[ok] for a in floats]
        s_ok, h_ok = fc.catenary_shape(sol.H[ok], sol.V_A[ok], b[2], b[3], b[4], on_error="mask")
        # the scale of the terms that cancel in the closure: chord, l0 and the stretch
        stretch = b[2] * (sol.H[ok] + np.abs(sol.V_A[ok]) + b[4] * b[2]) / b[3]
        size = np.maximum.reduce([np.hypot(b[0], b[1]), b[2], stretch])
        # and the forces' own rounding (subnormal forces when w is subnormal) times the
        # sensitivity of the shape to them, ~ l0 / EA + 2 / w
        h_, v_ = sol.H[ok], np.abs(sol.V_A[ok])
        ulp = np.spacing(h_) + np.spacing(v_) + np.spacing(v_ + b[4] * b[2])
        tol = 1e-6 * size + 4 * ulp * (b[2] / b[3] + 2 / b[4])
        closes = (np.abs(s_ok - b[0]) <= tol) & (np.abs(h_ok - b[1]) <= tol)
        closes |= ~(np.isfinite(s_ok) & np.isfinite(h_ok))  # catenary_shape's own failure
        assert closes.all(), (
            f"catenary_solve: a solved cable does not close: {[a[~closes][:2] for a in b]}"
        )


def test_fuzz_catenary_solve_and_forces():
    @fuzz(420)
    @given(
        args=cable_args("forces"),
        tol=st.sampled_from((1e-12, 1e-12, 1e-6, 1e-15)),
        max_it=st.sampled_from((100, 100, 8, 1)),
    )
    def run(args, tol, max_it):
        passed, floats, shape = args
        kw = dict(tolerance=tol, max_iterations=max_it)
        with watchdog():
            masked = call(fc.catenary_solve, *passed, on_error="mask", **kw)
            same_outcome(
                masked,
                call(fc.catenary_solve, *floats, on_error="mask", **kw),
                "catenary_solve converted input",
            )
            if shape is None:
                assert type(masked.exc) is ValueError and "broadcast" in str(masked.exc)
                CASES["fc.catenary_solve"] += 1
                CASES["fc.catenary_forces"] += 1
                return
            assert masked.exc is None, f"catenary_solve mask mode raised {masked.exc!r}"
            sol = masked.result
            assert sol.H.shape == shape
            ok = check_masked(sol, ("H", "V_A"), "catenary_solve")
            raised = call(fc.catenary_solve, *passed, **kw)
            if raised.exc is not None:
                check_exception(raised.exc, CAT_NAMES, sol.H.size)
            flat = type(sol)(
                *(np.asarray(getattr(sol, k)).reshape(-1) for k in sol.__dataclass_fields__)
            )
            check_raise_matches_mask(flat, _flat_outcome(raised), "catenary_solve")
            # catenary_forces is catenary_solve's (H, V_A)
            forces = call(fc.catenary_forces, *passed, on_error="mask", **kw)
            assert forces.exc is None
            np.testing.assert_array_equal(forces.result[0], sol.H[()])
            np.testing.assert_array_equal(forces.result[1], sol.V_A[()])
            f_raised = call(fc.catenary_forces, *passed, **kw)
            if f_raised.exc is not None:
                check_exception(f_raised.exc, CAT_NAMES, sol.H.size)
            else:
                all_finite(f_raised.result, "catenary_forces")
            # a solved cable closes: its shape under (H, V_A) is the given span and height
            if ok.any():
                _check_closure(sol, ok, floats, shape)
        CASES["fc.catenary_solve"] += _count(shape)
        CASES["fc.catenary_forces"] += _count(shape)

    run()
    for k in ("fc.catenary_solve", "fc.catenary_forces"):
        print(f"{k}: {CASES[k]} generated cables")
        assert CASES[k] >= MIN_CASES


def _flat_outcome(o: Outcome) -> Outcome:
    if o.exc is not None:
        return o
    r = o.result
    return Outcome(
        type(r)(*(np.asarray(getattr(r, k)).reshape(-1) for k in r.__dataclass_fields__))
    )


def test_fuzz_catenary_shape_and_end_tensions():
    @fuzz(350)
    @given(args=cable_args("shape"))
    def run(args):
        passed, floats, shape = args
        with watchdog():
            masked = call(fc.catenary_shape, *passed, on_error="mask")
            same_outcome(
                masked,
                call(fc.catenary_shape, *floats, on_error="mask"),
                "catenary_shape converted input",
            )
            ends = call(fc.catenary_end_tensions, *passed)
            same_outcome(
                ends,
                call(fc.catenary_end_tensions, *floats),
                "catenary_end_tensions converted input",
            )
            if shape is None:
                for o in (masked, ends):
                    assert type(o.exc) is ValueError and "broadcast" in str(o.exc)
                CASES["fc.catenary_shape"] += 1
                CASES["fc.catenary_end_tensions"] += 1
                return
            assert masked.exc is None, f"catenary_shape mask mode raised {masked.exc!r}"
            span, height = (np.asarray(a) for a in masked.result)
            assert span.shape == shape
            failed = np.isnan(span) | np.isnan(height)
            assert np.all(np.isnan(span) == np.isnan(height)), "catenary_shape: half a NaN row"
            assert np.all(np.isfinite(span[~failed]) & np.isfinite(height[~failed])), (
                "catenary_shape: non-finite span or height without a failure"
            )
            assert np.all(span[~failed] >= 0)
            raised = call(fc.catenary_shape, *passed)
            if raised.exc is not None:
                check_exception(raised.exc, SHAPE_NAMES, span.size)
                assert failed.any() and raised.exc.row == np.flatnonzero(failed.reshape(-1))[0]
            else:
                assert not failed.any()
                all_finite(raised.result, "catenary_shape")
            # end tensions: every cable, peeling off the failed ones
            b = [np.broadcast_to(a, shape).reshape(-1) for a in floats]
            i = 0
            while i < b[0].size:
                o = call(fc.catenary_end_tensions, *(a[i:] for a in b))
                if o.exc is None:
                    all_finite(o.result, "catenary_end_tensions")
                    break
                check_exception(o.exc, SHAPE_NAMES, b[0].size - i)
                i += o.exc.row + 1
        CASES["fc.catenary_shape"] += _count(shape)
        CASES["fc.catenary_end_tensions"] += _count(shape)

    run()
    for k in ("fc.catenary_shape", "fc.catenary_end_tensions"):
        print(f"{k}: {CASES[k]} generated cables")
        assert CASES[k] >= MIN_CASES


def _profile_args(rng, pool):
    """One cable's (H, V_A, l0, ea, w): physical draws, some replaced from ``pool``."""
    args = [
        10 ** rng.uniform(-3, 6) if rng.random() < 0.8 else rng.uniform(-1e3, 1e3),
        rng.uniform(-1e3, 1e3) * 10 ** rng.uniform(-3, 3),
        10 ** rng.uniform(-1, 2.5),
        10 ** rng.uniform(3, 10),
        10 ** rng.uniform(-2, 2),
    ]
    for i in range(5):
        if rng.random() < 0.12:
            args[i] = _pick(rng, pool)
    return args


def test_fuzz_catenary_profile():
    @fuzz(560)
    @given(
        seed=st.integers(0, 2**32 - 1),
        pool=st.lists(adversarial_floats, min_size=1, max_size=8),
        # n: counts that fit in memory (an unallocatable n is a regression test below)
        ns=st.lists(
            st.one_of(st.integers(0, 300), st.sampled_from((2, 101))), min_size=1, max_size=4
        ),
        kinds=st.lists(st.sampled_from(("float", "numpy", "int", "0-d")), min_size=1, max_size=4),
        count=st.integers(18, 22),
    )
    def run(seed, pool, ns, kinds, count):
        rng = np.random.default_rng(seed)
        with watchdog():
            for _ in range(count):
                args = _profile_args(rng, pool)
                n, kind = _pick(rng, ns), _pick(rng, kinds)
                if kind == "numpy":
                    args = [np.float64(a) for a in args]
                elif kind == "int" and all(math.isfinite(a) and abs(a) < 1e15 for a in args):
                    args = [round(a) for a in args]
                elif kind == "0-d":
                    args = [np.array(a) for a in args]
                out = call(fc.catenary_profile, *args, n=n)
                if out.exc is not None:
                    check_exception(out.exc, (*SHAPE_NAMES, "n"), None)
                else:
                    p = out.result
                    assert p.shape == (n, 2) and p.dtype == np.float64
                    all_finite(p, f"catenary_profile{tuple(args)}, n={n}")
                    assert p[0, 0] == 0.0 and p[0, 1] == 0.0
                CASES["fc.catenary_profile"] += 1

    run()
    print(f"fc.catenary_profile: {CASES['fc.catenary_profile']} generated calls")
    assert CASES["fc.catenary_profile"] >= MIN_CASES


# ---------------------------------------------------------------------------
# Fuzz: building models (fast_model overrides, from_dict)
# ---------------------------------------------------------------------------
NOMINAL = {
    "mass": 213.0,
    "platform_radius": 0.5,
    "tower_radius": 20.0,
    "tower_height": 18.0,
    "cable_diameter": 0.008,
    "cable_density": 0.5145,
    "youngs_modulus": 1.6e11,
    "gravity": 9.81,
    "ground": 0.0,
}
FIELDS = {
    "mass": "platform.mass_kg",
    "platform_radius": "platform.radius_m",
    "tower_radius": "towers.radius_m",
    "tower_height": "towers.height_m",
    "cable_diameter": "cable.diameter_m",
    "cable_density": "cable.density_kg_per_m",
    "youngs_modulus": "cable.youngs_modulus_pa",
    "gravity": "environment.gravity_m_per_s2",
    "ground": "environment.ground_z_m",
    "home": "solver.home_pose",
}
PROBE = np.array(
    [
        CENTRE,
        [1.5, -0.8, 9.0, 0.03, -0.05, 0.02],
        [-1.9, 0.4, 8.9, -0.06, 0.04, -0.03],
        [0.0, 0.0, 9.4, 0.0, 0.0, 0.0],
        [8.0, 0.0, 12.0, 0.3, 0.0, 0.0],
        [15.0, 0.0, 8.4, 0.0, 0.0, 0.0],
    ]
)

odd_values = st.one_of(
    adversarial_floats,
    st.sampled_from((10**400, -(10**400), True, False, None, "", "213", "heavy", [], [1.0], {})),
    st.integers(-(2**70), 2**70),
    st.text(max_size=4),
    st.lists(st.floats(), max_size=7),
)


GEOMETRY_KINDS = (
    "noisy",
    "coincident towers",
    "collinear towers",
    "flat",
    "point platform",
    "one platform point",
    "huge",
    "corrupt",
    "attachment",
)
OVERRIDE_KINDS = ("physical",) * 3 + ("odd", "home", "geometry", "unknown")
CONFIG_MUTATIONS = ("scale",) * 2 + (
    "odd",
    "delete",
    "unknown key",
    "unknown section",
    "not a table",
    "geometry",
)
HOME_VALUES = st.one_of(
    st.just(CENTRE + 0.5),
    st.lists(st.floats(), min_size=0, max_size=8),
    odd_values,
)


@st.composite
def case_pools(draw):
    """What a batch of model cases is built from: a seed, and hypothesis-drawn odd values.

    Drawing every case through hypothesis costs ~1 ms a case, so an example draws a seed
    and a pool of odd values (which shrink as usual), and numpy expands it to ~20 cases.
    """
    return {
        "seed": draw(st.integers(0, 2**32 - 1)),
        "odd": draw(st.lists(odd_values, min_size=1, max_size=6)),
        "home": draw(st.lists(HOME_VALUES, min_size=1, max_size=3)),
        "adversarial": draw(st.lists(adversarial_floats, min_size=1, max_size=6)),
        "n": draw(st.integers(19, 23)),
    }


def _pick(rng, seq):
    return seq[int(rng.integers(len(seq)))]


def _corrupt_np(rng, a, pool):
    a = np.array(a, dtype=float)
    flat = a.reshape(-1)
    for _ in range(int(rng.integers(1, 4))):
        flat[rng.integers(flat.size)] = _pick(rng, pool)
    return a


def make_geometry(rng, pool) -> dict:
    """Explicit towers, platform points and attachment: FAST-like, degenerate or broken."""
    t = ROBOT.towers.copy()
    k = _pick(rng, (3, 3, 1, 2, 4))
    pp = np.resize(ROBOT.platform_points, (k, 3)).copy()
    att = np.resize(np.array([0, 0, 1, 1, 2, 2]) % k, 6).astype(float)
    kind = _pick(rng, GEOMETRY_KINDS)
    if kind == "noisy":
        t += rng.uniform(-2, 2, t.shape)
        pp += rng.uniform(-0.2, 0.2, pp.shape)
    elif kind == "coincident towers":
        t[rng.integers(1, 6)] = t[0]
    elif kind == "collinear towers":
        t = np.column_stack([np.linspace(-20, 20, 6), np.zeros(6), np.full(6, 18.0)])
    elif kind == "flat":
        t[:, 2] = 0.0
    elif kind == "point platform":
        pp[:] = 0.0
    elif kind == "one platform point":
        pp, att = np.zeros((1, 3)), np.zeros(6)
    elif kind == "huge":
        t *= _pick(rng, (1e150, 1e300, 1e-300))
    elif kind == "corrupt":
        t = _corrupt_np(rng, t, pool["adversarial"])
        pp = _corrupt_np(rng, pp, pool["adversarial"])
    else:
        att[rng.integers(6)] = _pick(rng, (-1, k, 0.5, 1e20, math.nan))
    return {"towers": t, "platform_points": pp, "attachment": att}


def make_overrides(pool) -> dict:
    rng = pool["rng"]
    out = {}
    for _ in range(int(rng.integers(1, 4))):
        kind = _pick(rng, OVERRIDE_KINDS)
        if kind == "physical":
            key = _pick(rng, tuple(NOMINAL))
            out[key] = NOMINAL[key] * 10 ** rng.uniform(-3, 3) * _pick(rng, (1, 1, 1, -1, 0))
        elif kind == "odd":
            out[_pick(rng, tuple(NOMINAL))] = _pick(rng, pool["odd"])
        elif kind == "home":
            if rng.random() < 0.5:
                out["home"] = _pick(rng, pool["home"])
            else:
                out["home"] = _corrupt_np(rng, CENTRE, pool["adversarial"])
        elif kind == "geometry":
            out.update(make_geometry(rng, pool))
        else:
            out[_pick(rng, ("masss", "Mass", "", "towers_radius"))] = 1.0
    return out


def check_model_error(exc: BaseException, keys, source: str) -> None:
    assert type(exc) is ValueError, f"building a model raised {exc!r}"
    msg = str(exc)
    # "ea = " and "w = ": derived EA0 = E pi d^2 / 4 and w = rho g overflowing: the field is
    # not named (test_derived_overflow_names_the_field); tolerated here.
    names = {*keys, *(FIELDS.get(k, k) for k in keys), "geometry", "towers", "override"}
    names |= {"ea = ", "w = "}
    assert any(n in msg for n in names if n), f"model error names none of {sorted(names)}: {msg!r}"


def exercise_model(model: fc.Manipulator, fk_too: bool) -> None:
    """A model that was built answers IK/FK with results or documented errors only."""
    for cable in ("catenary", "line"):
        lengths = check_ik(model, PROBE, len(PROBE), cable, oracle=False, what=f"model ik {cable}")
        if fk_too and lengths is not None and len(lengths):
            out = call(model.fk, lengths, cable, on_error="mask")
            assert out.exc is None, f"fk mask mode raised {out.exc!r}"
            check_masked(out.result, FK_NAN, "model fk")


def test_fuzz_fast_model():
    @fuzz(540)
    @given(pool=case_pools())
    def run(pool):
        pool = dict(pool, rng=np.random.default_rng(pool["seed"]))
        with watchdog():
            exercised = 0
            for _ in range(pool["n"]):
                kw = make_overrides(pool)
                out = call(fc.fast_model, **kw)
                CASES["fc.fast_model"] += 1
                if out.exc is not None:
                    check_model_error(out.exc, kw, "fast_model")
                    continue
                if exercised < 1:  # IK and FK on the first model built
                    exercise_model(out.result, fk_too=True)
                    exercised += 1

    run()
    print(f"fc.fast_model: {CASES['fc.fast_model']} generated override sets")
    assert CASES["fc.fast_model"] >= MIN_CASES


BASE_CONFIG = fast_config()
SECTIONS = {
    "platform": ("mass_kg", "radius_m"),
    "towers": ("radius_m", "height_m"),
    "cable": ("diameter_m", "density_kg_per_m", "youngs_modulus_pa"),
    "environment": ("gravity_m_per_s2", "ground_z_m"),
    "solver": ("home_pose",),
}


def make_config(pool) -> tuple[dict, set]:
    """The FAST configuration with 1-3 mutations; the fields they touch."""
    rng = pool["rng"]
    cfg = copy.deepcopy(BASE_CONFIG)
    touched = set()
    for _ in range(int(rng.integers(1, 4))):
        kind = _pick(rng, CONFIG_MUTATIONS)
        section = _pick(rng, tuple(SECTIONS))
        key = _pick(rng, SECTIONS[section])
        touched |= {section, f"{section}.{key}"}
        body = cfg.get(section)
        if not isinstance(body, dict):
            cfg[section] = body = {}
        if kind == "scale" and key != "home_pose":
            body[key] = float(BASE_CONFIG[section][key]) * 10 ** rng.uniform(-3, 3)
            body[key] *= _pick(rng, (1, 1, -1, 0))
        elif kind in ("scale", "odd"):
            body[key] = _pick(rng, pool["odd"] + pool["home"])
        elif kind == "delete":
            body.pop(key, None)
        elif kind == "unknown key":
            k = _pick(rng, ("colour", key + "s", key.upper(), ""))
            body[k] = 1.0
            touched.add(f"{section}.{k}")
        elif kind == "unknown section":
            s = _pick(rng, ("platfrom", "Platform", "pulleys", ""))
            cfg[s] = {}
            touched.add(s)
        elif kind == "not a table":
            cfg[section] = _pick(rng, pool["odd"])
        else:
            g = make_geometry(rng, pool)
            cfg["geometry"] = {k: v.tolist() for k, v in g.items()}
            if rng.random() < 0.3:
                cfg["geometry"].pop(_pick(rng, tuple(g)))
            touched |= {"geometry", "towers", "platform_points", "attachment"}
    return cfg, touched


def test_fuzz_from_dict():
    @fuzz(560)
    @given(pool=case_pools())
    def run(pool):
        pool = dict(pool, rng=np.random.default_rng(pool["seed"]))
        with watchdog():
            exercised = 0
            for _ in range(pool["n"]):
                cfg, touched = make_config(pool)
                out = call(fc.Manipulator.from_dict, cfg)
                CASES["fc.Manipulator.from_dict"] += 1
                if out.exc is not None:
                    check_model_error(out.exc, touched, "config dict")
                    assert "config dict" in str(out.exc) or "geometry" in str(out.exc)
                    continue
                if exercised < 1:
                    exercise_model(out.result, fk_too=True)
                    exercised += 1

    run()
    n = CASES["fc.Manipulator.from_dict"]
    print(f"fc.Manipulator.from_dict: {n} generated configurations")
    assert n >= MIN_CASES


# ---------------------------------------------------------------------------
# Converted, not misread (deterministic)
# ---------------------------------------------------------------------------
def _workspace(rng, n):
    """n poses in a box inside the workspace (all feasible for both models)."""
    lo = np.array([-1.5, -1.5, 8.4, -0.05, -0.05, -0.05])
    return lo + (-2 * lo * [1, 1, 0, 1, 1, 1] + [0, 0, 1.0, 0, 0, 0]) * rng.random((n, 6))


INT_POSES = np.array(
    [[0, 0, 8, 0, 0, 0], [1, -1, 9, 0, 0, 0], [-2, 1, 10, 0, 0, 0], [0, 2, 9, 0, 0, 0]]
)


@pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")
@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_ik_fk_inputs_are_converted_not_misread(rng, cable):
    """float32, int, Fortran-order, strided, ... inputs: bit-for-bit the float64 C-order result."""
    q = _workspace(rng, 40)
    lengths = ROBOT.ik(q, cable).lengths
    cases = {
        "ik": [q, q.astype(np.float32), INT_POSES, INT_POSES.astype(np.int32)],
        "fk": [lengths, lengths.astype(np.float32), np.round(lengths).astype(np.int64)],
    }
    lossless = [
        h for h in LAYOUTS if h not in ("bool", "uint8", "int32", "int64", "float16", "float32")
    ]
    for entry, inputs in cases.items():
        f = getattr(ROBOT, entry)
        for x in inputs:
            want = _outcome(f, canonical(x), cable)
            same_outcome(_outcome(f, x, cable), want, f"{entry} {x.dtype} as given")
            for how in lossless:
                got = _outcome(f, present(canonical(x), how), cable)
                same_outcome(got, want, f"{entry} {x.dtype} {how}")
            # one row (6,) of a batch, through a strided view
            view = np.repeat(x, 2, axis=1)[:, ::2]
            assert not view.flags.c_contiguous
            same_outcome(
                _outcome(f, view[1], cable),
                _outcome(f, canonical(x)[1], cable),
                f"{entry} {x.dtype} strided row",
            )
            same_outcome(_outcome(f, view, cable), want, f"{entry} {x.dtype} strided batch")
    # a guess is converted the same way
    g = q + 1e-3
    want = _outcome(ROBOT.fk, lengths, cable, guess=g)
    for how in ("fortran", "strided", "big-endian", "list", "negative-stride"):
        same_outcome(_outcome(ROBOT.fk, lengths, cable, guess=present(g, how)), want, how)
    g32 = g.astype(np.float32)
    same_outcome(
        _outcome(ROBOT.fk, lengths, cable, guess=g32),
        _outcome(ROBOT.fk, lengths, cable, guess=canonical(g32)),
        "guess float32",
    )


def test_catenary_inputs_are_converted_not_misread():
    """Beyond test_cable.py's float32/strided/Fortran cases: ints, big-endian, unaligned, ..."""
    span = np.array([19.5, 20.0, 15.0, 3.0, 0.0, 19.0])
    height = np.array([9.6, 10.0, -4.0, 12.0, 9.0, 1.0])
    l0 = np.array([21.8, 23.0, 16.0, 13.0, 8.0, 20.0])
    ints = [
        np.array([20, 20, 15, 3, 1, 19]),
        np.array([10, 10, -4, 12, 9, 1]),
        np.array([23, 23, 16, 13, 8, 20]),
        8040000,
        5,
    ]
    want = fc.catenary_solve(*(canonical(a) for a in ints))
    same_outcome(Outcome(fc.catenary_solve(*ints)), Outcome(want), "int arrays")
    same_outcome(
        Outcome(fc.catenary_solve(*[a.astype(np.int32) if np.ndim(a) else a for a in ints])),
        Outcome(want),
        "int32 arrays",
    )
    args = [span, height, l0, np.full(6, EA_FAST), np.full(6, W_FAST)]
    want = fc.catenary_solve(*args)
    for how in (
        "big-endian",
        "negative-stride",
        "readonly",
        "object",
        "str",
        "list",
        "longdouble",
    ):
        got = fc.catenary_solve(*(present(a, how) for a in args))
        ref = fc.catenary_solve(*(canonical(present(a, how)) for a in args))
        same_outcome(Outcome(got), Outcome(ref), how)
        if how not in ("longdouble",):
            same_outcome(Outcome(got), Outcome(want), how)
    # 0-d arrays and numpy scalars are scalars
    H, V = fc.catenary_forces(np.array(19.5), np.float32(9.6), 21.8, np.int64(8040000), W_FAST)
    H2, V2 = fc.catenary_forces(19.5, float(np.float32(9.6)), 21.8, 8040000.0, W_FAST)
    assert np.shape(H) == () and H == H2 and V == V2


def test_empty_batches_answer_empty():
    """(0, 6) batches and empty cable arrays: empty results of the right shape, both modes."""
    empty = np.zeros((0, 6))
    for cable in ("catenary", "line"):
        for mode in ("raise", "mask"):
            ik = ROBOT.ik(empty, cable, on_error=mode)
            assert ik.lengths.shape == (0, 6) and ik.status.shape == (0,)
            fk = ROBOT.fk(empty, cable, on_error=mode)
            assert fk.poses.shape == (0, 6) and fk.status.shape == (0,)
            fk = ROBOT.fk(empty, cable, guess=CENTRE, on_error=mode)
            assert fk.poses.shape == (0, 6)
        assert ROBOT.stiffness(empty, cable, lengths=empty).shape == (0, 6, 6)
        assert ROBOT.stiffness(empty, cable=cable).shape == (0, 6, 6)
        assert ROBOT.wrench(empty, empty, cable).shape == (0, 6)
        jac = ROBOT.parameter_jacobian(empty, empty, cable)
        assert jac.matrix.shape == (0, 6, 55) and jac.anchors.shape == (0, 6, 6, 3)
    for mode in ("raise", "mask"):
        h, v = fc.catenary_forces([], [], [], EA_FAST, W_FAST, on_error=mode)
        assert h.shape == (0,) and v.shape == (0,) and h.dtype == np.float64
        sol = fc.catenary_solve(np.zeros((0, 3)), 1.0, 2.0, EA_FAST, W_FAST, on_error=mode)
        assert sol.H.shape == (0, 3) and sol.status.shape == (0, 3)
        s, h = fc.catenary_shape([], 0.0, 1.0, EA_FAST, W_FAST, on_error=mode)
        assert s.shape == (0,) and h.shape == (0,)
    et = fc.catenary_end_tensions([], [], 1.0, EA_FAST, W_FAST)
    assert et.tension_a.shape == (0,)
    assert fc.catenary_stretched_length([], [], 1.0, EA_FAST, W_FAST).shape == (0,)


# ---------------------------------------------------------------------------
# on_error="mask" versus raise (deterministic, large batches)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_mask_large_batch_bad_rows_exactly(rng, cable):
    """Scattered bad rows in a 5000-row batch (first and last included): NaN and status
    exactly there, every other row bit-identical to solving it alone; raise mode: the first."""
    n = 5000
    q = _workspace(rng, n)
    bad = {0: "nan", 17: "far", 2500: "inf", 3001: "far", 4999: "nan"}
    for i, kind in bad.items():
        if kind == "nan":
            q[i, 2] = np.nan
        elif kind == "inf":
            q[i, 4] = -np.inf
        else:
            q[i] = [15.0, 0.0, 8.4, 0.0, 0.0, 0.0]
    ik = ROBOT.ik(q, cable, on_error="mask")
    is_bad = np.zeros(n, bool)
    is_bad[list(bad)] = True
    np.testing.assert_array_equal(ik.status != 0, is_bad)
    assert [fc.STATUS[int(s)] for s in ik.status[list(bad)]] == [
        "invalid input",
        "slack cable",
        "invalid input",
        "slack cable",
        "invalid input",
    ]
    for f in IK_NAN:
        assert np.isnan(getattr(ik, f)[is_bad]).all() and np.isfinite(getattr(ik, f)[~is_bad]).all()
    for i in rng.choice(np.flatnonzero(~is_bad), 60, replace=False):
        one = ROBOT.ik(q[i], cable)
        for f in ("lengths", "H", "V_A", "span", "height", "chord", "iterations", "residual"):
            assert np.array_equal(getattr(ik, f)[i], getattr(one, f)), (i, f)
    with pytest.raises(ValueError) as info:
        ROBOT.ik(q, cable)
    assert info.value.row == 0
    with pytest.raises(fc.SlackCableError) as info:
        ROBOT.ik(q[1:], cable)
    assert info.value.row == 16

    # FK: the good rows' lengths with negative, zero, NaN and absurd rows mixed in
    lengths = ik.lengths.copy()
    lengths[list(bad)] = L_CENTRE
    fbad = {3: -1.0, 999: 0.0, 2000: np.nan, 4998: 1e300}
    for i, v in fbad.items():
        lengths[i, i % 6] = v
    fk = ROBOT.fk(lengths, cable, on_error="mask")
    f_is_bad = fk.status != 0
    assert f_is_bad[list(fbad)].all()
    assert [fc.STATUS[int(s)] for s in fk.status[[3, 999, 2000]]] == ["invalid input"] * 3
    assert fk.status[4998] != 0
    assert f_is_bad.sum() == len(fbad), f"good rows failed: {np.flatnonzero(f_is_bad)}"
    assert np.isnan(fk.poses[f_is_bad]).all() and np.isfinite(fk.poses[~f_is_bad]).all()
    for i in [*rng.choice(np.flatnonzero(~f_is_bad), 30, replace=False), 4, 998, 4997]:
        one = ROBOT.fk(lengths[i], cable)
        for f in ("poses", "H", "V_A", "iterations", "residual"):
            assert np.array_equal(getattr(fk, f)[i], getattr(one, f)), (i, f)
    with pytest.raises(ValueError, match="lengths") as info:
        ROBOT.fk(lengths, cable)
    assert info.value.row == 3


def test_catenary_mask_large_batch():
    rng = np.random.default_rng(5)
    n = 20_000
    span = rng.uniform(5, 25, n)
    height = rng.uniform(-5, 15, n)
    l0 = np.hypot(span, height) * rng.uniform(1.0, 1.05, n)
    ea, w = np.full(n, EA_FAST), np.full(n, W_FAST)
    bad = [7, 7919, 15000, 19999]
    span[7], l0[7919], ea[15000], w[19999] = np.nan, -1.0, 0.0, np.inf
    sol = fc.catenary_solve(span, height, l0, ea, w, on_error="mask")
    assert np.flatnonzero(sol.status).tolist() == bad
    assert np.isnan(sol.H[bad]).all() and np.isfinite(sol.H).sum() == n - len(bad)
    for i in (0, 8, 7918, 19998):
        one = fc.catenary_solve(span[i], height[i], l0[i], ea[i], w[i])
        assert sol.H[i] == one.H and sol.V_A[i] == one.V_A and sol.iterations[i] == one.iterations
    for _ in range(5):  # the first bad row, whichever thread meets a bad row first
        with pytest.raises(ValueError) as info:
            fc.catenary_forces(span, height, l0, ea, w)
        assert info.value.row == 7 and info.value.argument == "span"
    with pytest.raises(ValueError) as info:
        fc.catenary_forces(span[8:], height[8:], l0[8:], ea[8:], w[8:])
    assert info.value.row == 7919 - 8 and info.value.argument == "l0"


# ---------------------------------------------------------------------------
# Determinism
# ---------------------------------------------------------------------------
def _adversarial_batches(seed: int = 11, n: int = 3000):
    rng = np.random.default_rng(seed)
    lo, hi = (np.array(v) for v in POSE_REGIONS["wide"])
    q = lo + (hi - lo) * rng.random((n, 6))
    q[rng.random((n, 6)) < 0.01] = np.nan
    lengths = ROBOT.ik(
        np.concatenate([_workspace(rng, n // 2), q[n // 2 :]]), "line", on_error="mask"
    ).lengths
    lengths = np.where(np.isfinite(lengths), lengths, 22.0) * rng.uniform(0.98, 1.02, (n, 6))
    lengths[rng.random((n, 6)) < 0.005] = -1.0
    return q, lengths


def test_repeated_calls_are_identical():
    q, lengths = _adversarial_batches()
    span = np.abs(q[:, 0]) * 2
    height = q[:, 2]
    l0 = np.hypot(span, height) * (1 + np.abs(q[:, 3]))
    runs = []
    for _ in range(3):
        out = {}
        for cable in ("catenary", "line"):
            out[cable + "ik"] = _fields(ROBOT.ik(q, cable, on_error="mask"))
            out[cable + "fk"] = _fields(ROBOT.fk(lengths[:800], cable, on_error="mask"))
            good = ~np.isnan(q[:300]).any(axis=1) & (lengths[:300] > 0).all(axis=1)
            out[cable + "K"] = ROBOT.stiffness(q[:300][good], cable, lengths=lengths[:300][good])
            out[cable + "W"] = ROBOT.wrench(q[:300][good], lengths[:300][good], cable)
        out["cat"] = _fields(fc.catenary_solve(span, height, l0, EA_FAST, W_FAST, on_error="mask"))
        runs.append(out)
    for r in runs[1:]:
        for k, v in runs[0].items():
            if isinstance(v, dict):
                for f in v:
                    assert np.array_equal(v[f], r[k][f], equal_nan=True), (k, f)
            else:
                assert np.array_equal(v, r[k], equal_nan=True), k


_THREADS_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    import fastcable as fc
    rng = np.random.default_rng(3)
    n = 50_000
    span = rng.uniform(0, 40, n); height = rng.uniform(-20, 30, n)
    l0 = np.hypot(span, height) * rng.uniform(0.9, 1.3, n)
    ea = 10 ** rng.uniform(4, 9, n); w = 10 ** rng.uniform(-1, 1.5, n)
    for a in (span, height, l0, ea, w):
        a[rng.random(n) < 0.002] = np.nan
    span[rng.random(n) < 0.002] = 0.0; height[span == 0.0] = 0.0
    out = {}
    sol = fc.catenary_solve(span, height, l0, ea, w, on_error="mask")
    for k in ("H", "V_A", "iterations", "residual", "status"):
        out["solve_" + k] = getattr(sol, k)
    sol8 = fc.catenary_solve(span, height, l0, ea, w, max_iterations=4, on_error="mask")
    out["solve8_status"] = sol8.status
    ok = sol.status == 0
    s, h = fc.catenary_shape(sol.H, sol.V_A, l0, ea, w, on_error="mask")
    out["shape_s"], out["shape_h"] = s, h
    et = fc.catenary_end_tensions(sol.H[ok], sol.V_A[ok], l0[ok], ea[ok], w[ok])
    for k in ("tension_a", "tension_b", "angle_a", "angle_b"):
        out["ends_" + k] = getattr(et, k)
    out["ends_stretched_length"] = fc.catenary_stretched_length(
        sol.H[ok], sol.V_A[ok], l0[ok], ea[ok], w[ok]
    )
    rows = {}
    for name, f in (
        ("forces", lambda: fc.catenary_forces(span, height, l0, ea, w)),
        ("forces_conv", lambda: fc.catenary_forces(span, height, l0, ea, w, max_iterations=4)),
        ("ik", lambda: robot.ik(q)),
        ("fk", lambda: robot.fk(lengths)),
    ):
        robot = fc.fast_model()
        q = np.tile([0.0, 0.0, 8.4, 0.0, 0.0, 0.0], (20_000, 1))
        q[[777, 5000, 19_000], 0] = [np.nan, 15.0, np.inf]
        lengths = np.tile(robot.ik(q[0]).lengths, (20_000, 1))
        lengths[[1234, 9999], 2] = [-1.0, np.nan]
        try:
            f()
            rows[name] = None
        except (ValueError, RuntimeError) as exc:
            rows[name] = [type(exc).__name__, exc.row]
    sys.path.insert(0, sys.argv[3])
    from robots import heavy_ring
    ring = heavy_ring(12, 0.3, 0.1, 480.0, limits=(50.0, 5000.0))
    qr = np.tile([0.0, 0.0, 8.5, 0.0, 0.0, 0.0], (1000, 1))
    qr[:, :3] += rng.uniform(-1.0, 1.0, (1000, 3)) * [1.0, 1.0, 0.5]
    qr[:, 3:] += rng.uniform(-0.03, 0.03, (1000, 3))
    for cable in ("line", "catenary"):
        out["ring_" + cable] = ring.wrench_feasible(qr, cable, on_error="mask").margin
    np.savez(sys.argv[1], **out)
    with open(sys.argv[2], "w") as fh:
        json.dump(rows, fh)
    """
)


def test_catenary_and_error_rows_independent_of_thread_count(tmp_path):
    """test_manipulator.py covers ik/fk/stiffness results; this covers the one-cable
    functions (with bad rows), which row a raising batch reports, and a
    12-cable ring's margins, both cable models."""
    script = tmp_path / "run.py"
    script.write_text(_THREADS_SCRIPT)
    results = {}
    for threads in ("1", "2", "5", None):
        env = dict(os.environ)
        env.pop("RAYON_NUM_THREADS", None)
        if threads is not None:
            env["RAYON_NUM_THREADS"] = threads
        npz, js = tmp_path / f"{threads}.npz", tmp_path / f"{threads}.json"
        subprocess.run(
            [sys.executable, str(script), str(npz), str(js), str(Path(__file__).parent)],
            env=env,
            check=True,
            timeout=120,
        )
        results[threads] = (np.load(npz), json.loads(js.read_text()))
    base, base_rows = results["1"]
    assert base_rows["ik"] == ["ValueError", 777]
    assert base_rows["fk"] == ["ValueError", 1234]
    assert base_rows["forces"][1] == int(np.flatnonzero(base["solve_status"])[0])
    assert base_rows["forces_conv"][1] == int(np.flatnonzero(base["solve8_status"])[0])
    for threads in ("2", "5", None):
        other, rows = results[threads]
        assert rows == base_rows, f"error rows differ with RAYON_NUM_THREADS={threads}"
        for key in base.files:
            assert np.array_equal(base[key], other[key], equal_nan=True), (
                f"{key} differs between RAYON_NUM_THREADS=1 and {threads}"
            )


# ---------------------------------------------------------------------------
# Configuration files (beyond test_manipulator.py's cases)
# ---------------------------------------------------------------------------
FAST_TOML = (Path(fc.__file__).parent / "data" / "models" / "fast-40m.toml").read_text()
GEOMETRY_TOML = """
[geometry]
towers = [[20.0, 0.0, 18.0], [10.0, 17.320508, 18.0], [-10.0, 17.320508, 18.0],
          [-20.0, 0.0, 18.0], [-10.0, -17.320508, 18.0], [10.0, -17.320508, 18.0]]
platform_points = [[0.433013, 0.25, 0.0], [-0.433013, 0.25, 0.0], [0.0, -0.5, 0.0]]
attachment = [0, 0, 1, 1, 2, 2]
"""
TOML_CASES = [
    # (id, old, new, field named)
    ("unknown section", "[solver]", "[pulleys]\nradius_m = 0.1\n\n[solver]", "pulleys"),
    ("bool", "mass_kg = 213.0", "mass_kg = true", "platform.mass_kg"),
    ("nan", "mass_kg = 213.0", "mass_kg = nan", "platform.mass_kg"),
    ("inf", "gravity_m_per_s2 = 9.81", "gravity_m_per_s2 = inf", "environment.gravity_m_per_s2"),
    ("-inf ground", "ground_z_m = 0.0", "ground_z_m = -inf", "environment.ground_z_m"),
    ("array for scalar", "radius_m = 20.0", "radius_m = [20.0]", "towers.radius_m"),
    ("table for scalar", "height_m = 18.0", "height_m = { value = 18.0 }", "towers.height_m"),
    ("string ground", "ground_z_m = 0.0", 'ground_z_m = "floor"', "environment.ground_z_m"),
    ("date", "mass_kg = 213.0", "mass_kg = 1979-05-27", "platform.mass_kg"),
    (
        "zero gravity",
        "gravity_m_per_s2 = 9.81",
        "gravity_m_per_s2 = 0.0",
        "environment.gravity_m_per_s2",
    ),
    (
        "negative density",
        "density_kg_per_m = 0.5145",
        "density_kg_per_m = -0.5",
        "cable.density_kg_per_m",
    ),
    (
        "inf modulus",
        "youngs_modulus_pa = 1.6e11",
        "youngs_modulus_pa = inf",
        "cable.youngs_modulus_pa",
    ),
    ("zero platform", "radius_m = 0.5", "radius_m = 0.0", "platform.radius_m"),
    ("negative tower radius", "radius_m = 20.0", "radius_m = -20.0", "towers.radius_m"),
    (
        "home too short",
        "home_pose = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0]",
        "home_pose = [0.0, 8.9]",
        "solver.home_pose",
    ),
    (
        "home strings",
        "home_pose = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0]",
        'home_pose = ["a", 0.0, 8.9, 0.0, 0.0, 0.0]',
        "solver.home_pose",
    ),
    (
        "home nan",
        "home_pose = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0]",
        "home_pose = [0.0, 0.0, nan, 0.0, 0.0, 0.0]",
        "solver.home_pose",
    ),
    (
        "home nested",
        "home_pose = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0]",
        "home_pose = [[0.0, 0.0, 8.9, 0.0, 0.0, 0.0]]",
        "solver.home_pose",
    ),
    (
        "section is a value",
        "[environment]\n",
        "environment = 3\n[environment_old]\n",
        "environment",
    ),
]
GEOMETRY_CASES = [
    ("towers 5 rows", "[-20.0, 0.0, 18.0], ", "", "geometry.towers"),
    ("towers nan", "[-20.0, 0.0, 18.0]", "[-20.0, nan, 18.0]", "geometry.towers"),
    ("coincident towers", "[-20.0, 0.0, 18.0]", "[20.0, 0.0, 18.0]", "towers"),
    ("platform 2 columns", "[0.0, -0.5, 0.0]]", "[0.0, -0.5]]", "geometry.platform_points"),
    (
        "attachment out of range",
        "attachment = [0, 0, 1, 1, 2, 2]",
        "attachment = [0, 0, 1, 1, 2, 3]",
        "geometry.attachment",
    ),
    (
        "attachment negative",
        "attachment = [0, 0, 1, 1, 2, 2]",
        "attachment = [0, 0, 1, 1, 2, -1]",
        "geometry.attachment",
    ),
    (
        "attachment fraction",
        "attachment = [0, 0, 1, 1, 2, 2]",
        "attachment = [0, 0, 1, 1, 2, 1.5]",
        "geometry.attachment",
    ),
    (
        "attachment short",
        "attachment = [0, 0, 1, 1, 2, 2]",
        "attachment = [0, 0, 1]",
        "geometry.attachment",
    ),
    ("missing attachment", "attachment = [0, 0, 1, 1, 2, 2]", "", "geometry.attachment"),
    (
        "unknown geometry key",
        "attachment = [0, 0, 1, 1, 2, 2]",
        "attachment = [0, 0, 1, 1, 2, 2]\npulleys = [1]",
        "geometry.pulleys",
    ),
]


@pytest.mark.parametrize(
    ("old", "new", "field"), [c[1:] for c in TOML_CASES], ids=[c[0] for c in TOML_CASES]
)
def test_toml_errors_name_field_and_file(tmp_path, old, new, field):
    assert old in FAST_TOML
    path = tmp_path / "my_robot.toml"
    path.write_text(FAST_TOML.replace(old, new, 1))
    with pytest.raises(ValueError) as info:
        fc.Manipulator.from_toml(path)
    msg = str(info.value)
    assert field in msg, msg
    assert str(path) in msg, msg


@pytest.mark.parametrize(
    ("old", "new", "field"), [c[1:] for c in GEOMETRY_CASES], ids=[c[0] for c in GEOMETRY_CASES]
)
def test_toml_geometry_errors_name_field_and_file(tmp_path, old, new, field):
    text = FAST_TOML + GEOMETRY_TOML
    good = tmp_path / "good.toml"
    good.write_text(text)
    fc.Manipulator.from_toml(good)  # the section itself is fine
    assert old in GEOMETRY_TOML
    path = tmp_path / "my_geometry.toml"
    path.write_text(FAST_TOML + GEOMETRY_TOML.replace(old, new, 1))
    with pytest.raises(ValueError) as info:
        fc.Manipulator.from_toml(path)
    msg = str(info.value)
    assert field in msg, msg
    assert str(path) in msg, msg


def test_toml_missing_file_names_the_path(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises((OSError, ValueError)) as info:
        fc.Manipulator.from_toml(path)
    assert "nowhere.toml" in str(info.value)


# ---------------------------------------------------------------------------
# The wide sweep (a smaller benches/sweep.py)
# ---------------------------------------------------------------------------
def _load_sweep():
    path = Path(__file__).resolve().parents[1] / "benches" / "sweep.py"
    spec = importlib.util.spec_from_file_location("fastcable_sweep", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_wide_sweep():
    """~20k poses over |x|, |y| <= 10 m, z 2-16 m, tilts <= 30 deg: every pose is solved
    (and FK brings it back to 1e-9 m / 1e-9 rad) or refused with a documented status."""
    sweep = _load_sweep()
    q = sweep.sample_poses(4, 30.0, n_random=16_000, seed=0)  # the bench's default seed
    assert len(q) == 4**6 + 16_000
    results = []
    with watchdog(300):
        for cable in ("catenary", "line"):
            t0 = time.perf_counter()
            results.append(sweep.sweep(ROBOT, q, cable))
            assert time.perf_counter() - t0 < 60
    print()
    print(sweep.format_table(results))
    for r in results:
        print(sweep.format_details(r, limit=10))
    for r in results:
        assert sum(r.ik_counts.values()) == len(q)
        assert sum(r.fk_counts.values()) == r.ik_counts.get(0, 0)
        assert r.undocumented == 0
        assert r.ik_counts.get(0, 0) > 0 and r.ik_counts.get(3, 0) > 0
        assert r.ik_wrong == 0, f"{r.cable}: IK answers that are not equilibria"
        assert r.fk_elsewhere_equilibrium + r.fk_elsewhere_not_equilibrium == 0, (
            f"{r.cable}: FK converged away from the IK pose (wrong answers): "
            + "; ".join(f"q={a.tolist()} -> {b.tolist()}" for _, a, b in r.wrong[:3])
        )
        assert r.max_pos_err <= sweep.POS_TOL and r.max_ang_err <= sweep.ANG_TOL


# ---------------------------------------------------------------------------
# Regressions: bugs the fuzz found (each fails until the library is fixed)
# ---------------------------------------------------------------------------
def _run_isolated(code: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter: a crash (abort, segfault) must not take pytest down."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )


def test_profile_n_is_validated():
    """catenary_profile(.., n=10**12) aborted the interpreter (Rust 'memory allocation of
    16000000000000 bytes failed'); n=-1 and n=2**70 raised OverflowError; n=2.7 was
    silently truncated to 2 points."""
    proc = _run_isolated(
        """
        import fastcable as fc
        for n in (10**12, 2**40, -1, 2**70, 2.7):
            try:
                fc.catenary_profile(300.0, 100.0, 21.8, 8.04e6, 5.05, n=n)
                print("returned", n)
            except ValueError as exc:
                assert exc.argument == "n", exc
                print("ValueError", n)
            except TypeError:
                print("TypeError", n)
        """
    )
    assert proc.returncode == 0, f"crashed (exit {proc.returncode}): {proc.stderr[-500:]}"
    lines = proc.stdout.split()
    assert "returned" not in lines, proc.stdout


OVERFLOWING_SHAPES = [
    # (H, V_A, l0, ea, w): finite, valid input whose span/height/stretch exceed float range
    (1e300, 0.0, 1e300, 1.0, 1.0),  # L = H l0 / EA = 1e600
    (10.0, 72.5, 0.27, 1e-154, 1e300),
    (263.1192287110816, 5e-324, 5.6221817724658445, 5e-324, 0.05115722306303524),  # EA subnormal
    (1.0, 1.0, 1e300, 1000.0, 1.0),
    (1e300, 1e300, 1.0, 1.0, 1.0),
]


@pytest.mark.parametrize("args", OVERFLOWING_SHAPES)
def test_shape_and_end_tensions_do_not_overflow_silently(args):
    """catenary_shape(1e300, 0, 1e300, 1, 1) returned (inf, inf), catenary_end_tensions(...)
    an inf or NaN stretched length and catenary_profile inf points, all without an error
    (catenary_end_tensions does raise "beyond floating point range" for some such input)."""
    out = call(fc.catenary_shape, *args)
    if out.exc is None:
        all_finite(out.result, f"catenary_shape{args}")
    masked = call(fc.catenary_shape, np.array([args[0]]), *args[1:], on_error="mask")
    s, h = masked.result
    assert (np.isfinite(s).all() and np.isfinite(h).all()) or (
        np.isnan(s).all() and np.isnan(h).all()
    ), (s, h)
    out = call(fc.catenary_end_tensions, *args)
    if out.exc is None:
        all_finite(out.result, f"catenary_end_tensions{args}")
    out = call(fc.catenary_profile, *args, n=3)
    if out.exc is None:
        all_finite(out.result, f"catenary_profile{args}")


@pytest.mark.parametrize(
    ("q", "lengths"),
    [
        (CENTRE, [*L_CENTRE[:4], 5e-324, L_CENTRE[5]]),  # a subnormal length
        ([0.0, 0.0, 1e300, 0.0, 0.0, 0.0], L_CENTRE),  # an absurd pose
        ([-2.5, -2.5, 7.5, -0.12, -0.12, -0.12], [1e-300, *L_CENTRE[1:]]),  # T overflows
    ],
    ids=["subnormal-length", "z=1e300", "length=1e-300"],
)
def test_line_wrench_and_stiffness_are_never_nan(q, lengths):
    """robot.wrench/stiffness(..., cable="line") returned inf/NaN without an error."""
    for entry, f in (
        ("wrench", lambda: ROBOT.wrench(q, lengths, "line")),
        ("stiffness", lambda: ROBOT.stiffness(q, "line", lengths=lengths)),
    ):
        out = call(f)
        if out.exc is None:
            all_finite(out.result, f"{entry}(line)")
        else:
            check_exception(out.exc, ("poses", "lengths"), 1)


def test_overflowing_lengths_error_names_lengths():
    """robot.fk / stiffness / wrench with one length of 1e300 said "invalid input: w = 5.047245
    (the cable's weight w l0 or its stretch w l0^2 / EA overflows)": w is not an argument (and
    5.05 N/m is not the offending value); the offending one is lengths[5] = 1e300."""
    lengths = [*L_CENTRE[:5], 1e300]
    for name, f in (
        ("fk", lambda: ROBOT.fk(lengths)),
        ("stiffness", lambda: ROBOT.stiffness(CENTRE, lengths=lengths)),
        ("wrench", lambda: ROBOT.wrench(CENTRE, lengths)),
    ):
        out = _call_any(f)
        assert isinstance(out, ValueError), f"{name}: {out!r}"
        assert "lengths" in str(out), f"{name}: {out}"


@pytest.mark.parametrize("entry", ["ik", "fk"])
def test_manipulator_options_are_validated(entry):
    """ik/fk accept tolerance NaN, 0 and < 0 (NaN: ConvergenceError, 0: 'solved'); max_iterations
    0 raised ConvergenceError, -1 and 2**32 OverflowError. catenary_solve checks them."""
    f = getattr(ROBOT, entry)
    x = CENTRE if entry == "ik" else L_CENTRE
    for kw, name in (
        ({"tolerance": math.nan}, "tolerance"),
        ({"tolerance": -1e-12}, "tolerance"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": math.inf}, "tolerance"),
        ({"max_iterations": 0}, "max_iterations"),
        ({"max_iterations": -1}, "max_iterations"),
        ({"max_iterations": 2**64}, "max_iterations"),
    ):
        out = _call_any(f, x, **kw)
        assert type(out) is ValueError and name in str(out), f"{entry}({kw}): {out!r}"
    # wrong Python types may raise TypeError (allowed) or ValueError
    for kw in ({"tolerance": None}, {"max_iterations": "many"}, {"max_iterations": 2.5}):
        out = _call_any(f, x, **kw)
        assert isinstance(out, (TypeError, ValueError)), f"{entry}({kw}): {out!r}"


def test_catenary_options_are_validated():
    """catenary_solve's max_iterations of 2**32 or 2**70 raised OverflowError; 2.5 ran 2."""
    args = (19.5, 9.6, 30.0, EA_FAST, W_FAST)
    for kw in ({"max_iterations": 2**32}, {"max_iterations": 2**70}):
        out = _call_any(fc.catenary_solve, *args, **kw)
        ok = out is None or (type(out) is ValueError and "max_iterations" in str(out))
        assert ok, f"catenary_solve({kw}): {out!r}"
    for kw in ({"tolerance": None}, {"max_iterations": None}, {"max_iterations": 2.5}):
        out = _call_any(fc.catenary_solve, *args, **kw)
        assert isinstance(out, (TypeError, ValueError)), f"catenary_solve({kw}): {out!r}"


def _outcome(f, *args, **kwargs) -> Outcome:
    """``f``'s result or documented exception."""
    try:
        return Outcome(result=f(*args, **kwargs))
    except DOCUMENTED as exc:
        return Outcome(exc=exc)


def _call_any(f, *args, **kwargs):
    """The exception ``f`` raised (any type, but not a crash), or None."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            f(*args, **kwargs)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:
        return exc
    return None


def test_fk_respects_max_iterations():
    """Catenary FK with max_iterations=0 or 1 'converged' reporting 5 iterations; without a
    guess, FK raised ConvergenceError 'after 200 iterations' with max_iterations=60."""
    for cable in ("catenary", "line"):
        for m in (1, 2, 3):
            out = call(ROBOT.fk, L_CENTRE * 1.001, cable, max_iterations=m)
            if out.exc is None:
                assert out.result.iterations <= m, f"{cable}: {out.result.iterations} > {m}"
            elif isinstance(out.exc, fc.ConvergenceError):
                assert out.exc.iterations <= m, f"{cable}: {out.exc}"
    q = np.array([-10.0, 10.0, 16.0, np.pi / 6, np.pi / 18, -np.pi / 18])
    out = call(ROBOT.fk, ROBOT.ik(q).lengths)
    if isinstance(out.exc, fc.ConvergenceError):
        assert out.exc.iterations <= 60, str(out.exc)


def test_complex_input_is_not_truncated():
    """Complex arrays were silently cast to their real part (only a ComplexWarning); a Python
    complex scalar is rejected (catenary_forces), so the array case is a misread."""
    for f, x, name in (
        (ROBOT.ik, CENTRE + 0.5j, "poses"),
        (ROBOT.fk, L_CENTRE + 1j, "lengths"),
        (
            lambda s: fc.catenary_forces(s, 9.6, 21.8, EA_FAST, W_FAST),
            np.array([19.5 + 1j]),
            "span",
        ),
    ):
        out = _call_any(f, x)
        assert isinstance(out, (ValueError, TypeError)), f"{name}: complex accepted: {out!r}"


def test_numpy_scalars_are_numbers_in_overrides():
    """fast_model(mass=np.float32(250)) / np.int64(250) / np.array(250.0) raised 'must be a
    number' (np.float64 works because it subclasses float)."""
    want = fc.fast_model(mass=250.0)
    for v in (np.float32(250.0), np.int64(250), np.array(250.0)):
        out = _call_any(fc.fast_model, mass=v)
        assert out is None, f"mass={v!r}: {out!r}"
        assert fc.fast_model(mass=v).mass == want.mass


def test_fast_model_home_error_names_the_field():
    """fast_model(home="abc") raised ValueError("could not convert string to float: 'abc'")."""
    out = _call_any(fc.fast_model, home="abc")
    assert type(out) is ValueError and "home" in str(out), repr(out)


def test_from_dict_rejects_a_non_mapping():
    """Manipulator.from_dict(None) / ([1, 2]) raised AttributeError ('... no attribute items')."""
    for cfg in (None, [1, 2], "platform"):
        out = _call_any(fc.Manipulator.from_dict, cfg)
        assert isinstance(out, (TypeError, ValueError)), f"from_dict({cfg!r}): {out!r}"


def test_config_big_integer_is_a_value_error(tmp_path):
    """mass_kg = 10**400 (dict or TOML) raised OverflowError, naming neither field nor file."""
    cfg = fast_config()
    cfg["platform"]["mass_kg"] = 10**400
    out = _call_any(fc.Manipulator.from_dict, cfg)
    assert type(out) is ValueError and "platform.mass_kg" in str(out), repr(out)
    path = tmp_path / "big.toml"
    path.write_text(FAST_TOML.replace("mass_kg = 213.0", "mass_kg = 1" + "0" * 400))
    out = _call_any(fc.Manipulator.from_toml, path)
    assert type(out) is ValueError and "platform.mass_kg" in str(out) and str(path) in str(out), (
        repr(out)
    )


def test_toml_not_utf8_names_the_file(tmp_path):
    """A file that is not UTF-8 raised UnicodeDecodeError without the file's name."""
    path = tmp_path / "latin1.toml"
    path.write_bytes(FAST_TOML.replace("# The FAST", "# Die FAST \xfc").encode("latin-1"))
    out = _call_any(fc.Manipulator.from_toml, path)
    assert isinstance(out, ValueError) and str(path) in str(out), repr(out)


FK_UNSTABLE = [
    # the IK pose (stable: positive-definite stiffness); FK from the default start converged to
    # an unstable equilibrium turned ~190 deg about z (gamma -3.59 rad)
    [
        2.8354200253873802,
        1.6457363854747786,
        3.1376838646181113,
        0.15927239235139568,
        -0.09114621390179845,
        -0.3379808996611824,
    ],
    [
        -6.240922604174792,
        -2.8716671602844146,
        13.110422523291165,
        -0.17308778776570033,
        0.2277570181181795,
        -0.45315019892785585,
    ],
]


@pytest.mark.parametrize("q", FK_UNSTABLE, ids=["z=3.1", "z=13.1"])
def test_fk_default_start_does_not_return_an_unstable_equilibrium(q):
    """Found by test_wide_sweep: catenary FK (default guess) of IK(q) reported converged at a
    pose ~1.4 m / 4.8 m and 3.2 rad away, where the stiffness has negative eigenvalues."""
    q = np.array(q)
    lengths = ROBOT.ik(q).lengths
    k = ROBOT.stiffness(q, lengths=lengths)
    assert np.linalg.eigvalsh(0.5 * (k + k.T)).min() > 0  # q is a stable equilibrium
    np.testing.assert_allclose(ROBOT.fk(lengths, guess=q).poses, q, atol=1e-9)
    out = call(ROBOT.fk, lengths)
    if out.exc is None:
        p = out.result.poses
        k2 = ROBOT.stiffness(p, lengths=lengths)
        stable = np.linalg.eigvalsh(0.5 * (k2 + k2.T)).min() > 0
        assert stable and np.abs(p - q).max() <= 1e-9, f"FK answered {p.tolist()}"


def test_unaligned_arrays_are_converted():
    """A float64 array that is not aligned (a view at an odd byte offset, as from a packed
    record or a network buffer) raised ValueError("poses must be a C-contiguous float64
    array"): it is C-contiguous float64, and np.asarray(x, float64) does not copy it."""

    def unaligned(a):
        u = present(np.asarray(a, dtype=np.float64), "unaligned")
        assert not u.flags.aligned and u.flags.c_contiguous and u.dtype == np.float64
        return u

    q = np.array([CENTRE, [1.0, -0.5, 9.0, 0.02, 0.0, -0.01]])
    lengths = ROBOT.ik(q).lengths
    h, v = fc.catenary_forces(19.5, 9.6, 21.8, EA_FAST, W_FAST)
    calls = {
        "ik": (lambda: ROBOT.ik(unaligned(q)), lambda: ROBOT.ik(q)),
        "fk": (lambda: ROBOT.fk(unaligned(lengths)), lambda: ROBOT.fk(lengths)),
        "fk guess": (
            lambda: ROBOT.fk(lengths, guess=unaligned(q)),
            lambda: ROBOT.fk(lengths, guess=q),
        ),
        "stiffness": (
            lambda: ROBOT.stiffness(unaligned(q), lengths=unaligned(lengths)),
            lambda: ROBOT.stiffness(q, lengths=lengths),
        ),
        "wrench": (
            lambda: ROBOT.wrench(unaligned(q), unaligned(lengths)),
            lambda: ROBOT.wrench(q, lengths),
        ),
        "catenary_forces": (
            lambda: fc.catenary_forces(unaligned([19.5, 19.0]), 9.6, 21.8, EA_FAST, W_FAST),
            lambda: fc.catenary_forces(np.array([19.5, 19.0]), 9.6, 21.8, EA_FAST, W_FAST),
        ),
        "catenary_shape": (
            lambda: fc.catenary_shape(unaligned([h, h]), v, 21.8, EA_FAST, W_FAST),
            lambda: fc.catenary_shape(np.array([h, h]), v, 21.8, EA_FAST, W_FAST),
        ),
    }
    failed = []
    for name, (got, want) in calls.items():
        out = _call_any(got)
        if isinstance(out, BaseException):
            failed.append(f"{name}: {out!r}")
        else:
            same_outcome(Outcome(got()), Outcome(want()), name)
    assert not failed, failed


def test_convergence_error_carries_iterations_and_residual():
    """FK's 'reached a flipped platform (tilt 3.141 rad); give a better guess' ConvergenceError
    had no .iterations and no .residual (found by test_fuzz_fk)."""
    lengths = np.full((2, 6), 21.3125)
    lengths[0, 0] = 11.0
    guess = [-10.1, -10.1, 1.9, -0.63, -0.63, -0.63]
    for cable in ("catenary", "line"):
        with pytest.raises(fc.ConvergenceError) as info:
            ROBOT.fk(lengths, cable, guess=guess)
        exc = info.value
        assert exc.row == 0
        assert hasattr(exc, "iterations") and hasattr(exc, "residual"), f"{cable}: {exc}"
        assert exc.iterations >= 1 and exc.residual > 0


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ({"cable_density": 1e308}, "cable.density_kg_per_m"),
        ({"gravity": 1e307, "cable_density": 100.0}, "gravity"),
        ({"cable_diameter": 1e300}, "cable.diameter_m"),
        ({"youngs_modulus": 1e-300, "cable_diameter": 1e-300}, "cable."),
    ],
)
def test_derived_overflow_names_the_field(tmp_path, override, field):
    """fast_model(cable_density=1e308) said "fast_model: invalid input: w = inf (must be finite
    and > 0)" and cable_diameter=1e300 "ea = inf": derived w = rho g and EA0 = E pi d^2 / 4,
    not the field the user wrote (nor, from a TOML file, the line to fix)."""
    out = _call_any(fc.fast_model, **override)
    assert type(out) is ValueError, repr(out)
    assert field in str(out) or any(k in str(out) for k in override), str(out)

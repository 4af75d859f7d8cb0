"""Single-pose calls and the tracker: the same answers as the batches, and
the contract of the control-loop API (warm starts, ``out=``, errors, threads).

The single-pose fast paths (``robot.ik(q)``, ``robot.fk(lengths)``,
``fc.catenary_forces`` of floats) must be indistinguishable from a batch of
one row: every field bit for bit, with the same dtypes and shapes, and the
same exceptions.
"""

from __future__ import annotations

import pickle
from concurrent.futures import ThreadPoolExecutor

import fastcable as fc
import numpy as np
import pytest

FAST = fc.fast_model()
COGIRO = fc.load_model("cogiro")
Q_FAST = np.array([1.2, -0.7, 8.9, 0.02, -0.03, 0.01])
Q_COGIRO = np.array([0.5, -0.3, 2.2, 0.02, -0.01, 0.03])
CASES = [(FAST, Q_FAST), (COGIRO, Q_COGIRO)]


def fields(result) -> dict[str, np.ndarray]:
    return {k: getattr(result, k) for k in type(result).__dataclass_fields__}


def assert_same(single, batch_row) -> None:
    a, b = fields(single), fields(batch_row)
    assert a.keys() == b.keys()
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert type(a[k]) is type(b[k]), k
        assert x.dtype == y.dtype and x.shape == y.shape, k
        np.testing.assert_array_equal(x, y, err_msg=k)


def batch_row(result, i: int):
    """Row ``i`` of a batch result, as the batch path returns a single row."""
    return type(result)(*(getattr(result, k)[i] for k in type(result).__dataclass_fields__))


@pytest.mark.parametrize(("robot", "q"), CASES)
@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_single_pose_ik_and_fk_equal_a_batch_row(robot, q, cable: str) -> None:
    batch = robot.ik(np.stack([q, q + 0.01]), cable)
    assert_same(robot.ik(q, cable), batch_row(batch, 0))
    # a list takes the general path, a float64 array the fast one: same answer
    assert_same(robot.ik(list(q), cable), batch_row(batch, 0))
    lengths = batch.lengths
    fk_batch = robot.fk(lengths, cable)
    assert_same(robot.fk(lengths[1], cable), batch_row(fk_batch, 1))
    fk_guess = robot.fk(lengths, cable, guess=q)
    assert_same(robot.fk(lengths[1], cable, guess=q), batch_row(fk_guess, 1))


def test_single_pose_results_read_lazily_behave_as_dataclasses() -> None:
    ik = FAST.ik(Q_FAST)
    again = pickle.loads(pickle.dumps(ik))
    assert_same(again, ik)
    assert "lengths" in repr(ik)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = ik.nope  # type: ignore[attr-defined]
    with pytest.raises(AttributeError):
        ik.lengths = np.zeros(6)  # type: ignore[misc]
    np.testing.assert_array_equal(ik.tension, np.hypot(ik.H, ik.V_A))
    assert bool(ik.ok) and FAST.fk(ik.lengths).converged


def test_single_pose_errors_equal_a_batch_rows() -> None:
    far = np.array([30.0, 0.0, 8.9, 0.0, 0.0, 0.0])
    for call in (lambda: FAST.ik(far), lambda: FAST.ik(far[None, :])):
        with pytest.raises(fc.SlackCableError) as info:
            call()
        assert info.value.row == 0 and 0 <= info.value.cable < 6
    with pytest.raises(ValueError, match="poses"):
        FAST.ik(np.array([np.nan, 0, 8.9, 0, 0, 0]))
    with pytest.raises(ValueError, match="lengths"):
        FAST.fk(np.full(6, -1.0))
    with pytest.raises(ValueError, match="cable"):
        FAST.ik(Q_FAST, "rope")
    with pytest.raises(ValueError, match="tolerance"):
        FAST.ik(Q_FAST, tolerance=float("nan"))
    # mask mode keeps its (n,)-shaped report on one row
    masked = FAST.ik(far, on_error="mask")
    assert masked.status != 0 and np.isnan(masked.lengths).all()


def test_catenary_forces_of_floats_equal_the_array_path() -> None:
    args = (19.57, 9.6, 21.805, 8.0425e6, 0.5145 * 9.81)
    hh, va = fc.catenary_forces(*args)
    h_arr, v_arr = fc.catenary_forces(*(np.array([a]) for a in args))
    assert type(hh) is np.float64 and type(va) is np.float64
    assert hh == h_arr[0] and va == v_arr[0]
    with pytest.raises(ValueError, match="l0"):
        fc.catenary_forces(19.57, 9.6, -1.0, 8.0425e6, 5.0)
    with pytest.raises(ValueError) as info:
        fc.catenary_forces(float("nan"), 9.6, 21.8, 8.0425e6, 5.0)
    assert info.value.row == 0


@pytest.mark.parametrize(("robot", "q"), CASES)
@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_tracker_follows_a_trajectory(robot, q, cable: str) -> None:
    t = np.linspace(0.0, 1.0, 200)[:, None]
    path = q + np.hstack(
        [0.3 * np.sin(3 * t), 0.2 * np.cos(2 * t) - 0.2, 0.1 * t, 0.01 * t, 0 * t, 0 * t]
    )
    trk = robot.tracker(cable)
    ik = robot.ik(path, cable)
    lengths = np.empty(robot.n_cables)
    pose = np.empty(6)
    for k, qk in enumerate(path):
        assert trk.ik(qk, out=lengths) is lengths
        # warm-started (the distribution QP from the last multipliers): the
        # batch's answer to rounding
        np.testing.assert_allclose(lengths, ik.lengths[k], rtol=1e-13, atol=0)
        np.testing.assert_allclose(trk.H, ik.H[k], rtol=1e-12, atol=0)
        assert trk.fk(lengths, out=pose) is pose
        # FK from the previous call's pose lands on the pose IK started from
        np.testing.assert_allclose(pose[:3], qk[:3], atol=1e-9)
        np.testing.assert_allclose(pose[3:], qk[3:], atol=1e-9)
        assert trk.iterations >= 1 and trk.residual < 1e-9
    assert trk.cable == cable


def test_tracker_warm_start_is_the_previous_pose_and_reset_forgets_it() -> None:
    trk = FAST.tracker()
    lengths = FAST.ik(Q_FAST).lengths
    first = trk.fk(lengths)
    cold_its = trk.iterations
    np.testing.assert_allclose(first, Q_FAST, atol=1e-9)
    np.testing.assert_array_equal(trk.fk(lengths), first)
    assert trk.iterations < cold_its  # started at the answer
    trk.reset()
    np.testing.assert_array_equal(trk.fk(lengths), first)
    assert trk.iterations == cold_its
    with pytest.raises(RuntimeError, match="no solve"):
        fc.fast_model().tracker().iterations  # noqa: B018


def test_tracker_refuses_bad_input_and_recovers() -> None:
    trk = FAST.tracker()
    with pytest.raises(ValueError, match="pose"):
        trk.ik(np.zeros(5))
    with pytest.raises(ValueError, match="pose"):
        trk.ik([1.0, 2.0, "x", 0, 0, 0])
    with pytest.raises(ValueError, match="pose"):
        trk.ik(np.array([np.nan, 0, 8.9, 0, 0, 0]))
    with pytest.raises(ValueError, match="out"):
        trk.ik(Q_FAST, out=np.empty(5))
    with pytest.raises(ValueError, match="lengths"):
        trk.fk(np.full(6, -1.0))
    with pytest.raises(fc.SlackCableError):
        trk.ik(np.array([30.0, 0.0, 8.9, 0.0, 0.0, 0.0]))
    with pytest.raises(RuntimeError):
        trk.residual  # noqa: B018  (the last solve failed)
    # a list is converted; the tracker works on after failures
    np.testing.assert_array_equal(trk.ik(list(Q_FAST)), FAST.ik(Q_FAST).lengths)
    with pytest.raises(ValueError, match="cable"):
        FAST.tracker("rope")
    with pytest.raises(ValueError, match="distribution"):
        COGIRO.tracker(distribution="fair")


def test_single_pose_calls_from_threads_get_their_own_answers() -> None:
    rng = np.random.default_rng(3)
    poses = Q_FAST + rng.uniform(-0.5, 0.5, (64, 6)) * [1, 1, 0.5, 0.02, 0.02, 0.02]
    want = FAST.ik(poses).lengths
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda q: FAST.ik(q).lengths, poses))
    np.testing.assert_array_equal(np.array(got), want)


def test_tracker_fk_extrapolates_a_smooth_trajectory() -> None:
    """The start is the last two poses extrapolated: a step of Newton fewer
    than from the previous pose, the same answers; a jump falls back to the
    previous pose."""
    t = np.linspace(0.0, 1.0, 60)[:, None]
    path = Q_FAST + np.hstack(
        [0.4 * np.sin(2 * t), 0.3 * np.cos(2 * t), 0 * t, 0.01 * t, 0 * t, 0 * t]
    )
    lengths = FAST.ik(path).lengths
    trk = FAST.tracker()
    its_tracker, its_previous = [], []
    for k in range(len(path)):
        pose = trk.fk(lengths[k])
        np.testing.assert_allclose(pose, path[k], atol=1e-9)
        its_tracker.append(trk.iterations)
        if k:
            its_previous.append(FAST.fk(lengths[k], guess=path[k - 1]).iterations)
    assert np.median(its_tracker[2:]) < np.median(its_previous[1:])
    # a jump of 30 cm: the extrapolation is not trusted, the answer still right
    far = FAST.ik(path[-1] + [0.3, 0, 0, 0, 0, 0]).lengths
    np.testing.assert_allclose(trk.fk(far), path[-1] + [0.3, 0, 0, 0, 0, 0], atol=1e-9)

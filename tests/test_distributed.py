"""fastcable.distributed: batches on a Dask cluster answer bit for bit as in process."""

from __future__ import annotations

import dataclasses
import logging
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import fastcable as fc
import numpy as np
import pytest

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")
fcd = pytest.importorskip("fastcable.distributed")

N = 23  # rows: blocks of 7, 7, 7 and a ragged 2
CHUNK = 7
MODELS = {"fast": fc.fast_model(), "cogiro": fc.load_model("cogiro")}


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    """Two worker processes of one thread: every block crosses a process boundary."""
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,  # the raising tests' failed tasks are expected
        ) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


def poses_of(robot: fc.Manipulator, n: int = N) -> np.ndarray:
    """``n`` poses about the home pose that IK solves on both cable models."""
    rng = np.random.default_rng(7)
    q = np.tile(robot.home, (n, 1))
    q[:, :3] += rng.uniform(-0.3, 0.3, (n, 3))
    q[:, 3:] += rng.uniform(-0.03, 0.03, (n, 3))
    return q


def rows(a: np.ndarray) -> Any:
    return da.from_array(a, chunks=(CHUNK, a.shape[1]))


def assert_same(lazy: Any, got: Any, ref: Any, block: int = CHUNK) -> None:
    """Every field of ``got`` is ``ref``'s, bit for bit, and ``lazy`` promised its
    shape and dtype, its rows in blocks of ``block``."""
    assert type(got) is type(ref)
    for field in dataclasses.fields(ref):
        want = getattr(ref, field.name)
        if want is None:  # a batch of modes has no nodes
            assert getattr(got, field.name) is None
            continue
        have = getattr(got, field.name)
        promised = getattr(lazy, field.name)
        assert promised.shape == want.shape and promised.dtype == want.dtype, field.name
        full, last = divmod(want.shape[0], block)
        assert promised.chunks[0] == (block,) * full + ((last,) if last else ()), field.name
        assert have.dtype == want.dtype, field.name
        np.testing.assert_array_equal(have, want, err_msg=field.name)


@pytest.mark.parametrize("cable", ["catenary", "line"])
@pytest.mark.parametrize("model", list(MODELS))
def test_ik_fk_and_feasibility_answer_as_in_process(client: Any, model: str, cable: str) -> None:
    robot = MODELS[model]
    q = poses_of(robot)
    ik = robot.ik(q, cable)
    lazy_ik = fcd.ik(robot, rows(q), cable)
    assert_same(lazy_ik, lazy_ik.compute(), ik)
    np.testing.assert_array_equal(lazy_ik.tension.compute(), ik.tension)

    lazy_fk = fcd.fk(robot, rows(ik.lengths), cable)
    assert_same(lazy_fk, lazy_fk.compute(), robot.fk(ik.lengths, cable))

    wrench = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [50.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    lazy_w = fcd.wrench_feasible(robot, rows(q), cable, wrench=wrench)
    assert_same(lazy_w, lazy_w.compute(), robot.wrench_feasible(q, cable, wrench=wrench))


@pytest.mark.parametrize("cable", ["lumped", "catenary", "line"])
@pytest.mark.parametrize("model", list(MODELS))
def test_modes_answer_as_in_process(client: Any, model: str, cable: str) -> None:
    robot = MODELS[model]
    q = poses_of(robot, 9)
    lazy = fcd.modes(robot, rows(q), cable, n=4)
    assert_same(lazy, lazy.compute(), robot.modes(q, cable, n=4))


def test_fk_guesses_and_modes_lengths_are_split_as_the_rows(client: Any) -> None:
    robot = MODELS["cogiro"]
    q = poses_of(robot)
    lengths = robot.ik(q).lengths
    start = q.copy()
    start[:, :3] += 0.01
    # from the home pose, catenary FK does not reach some of these rows: masked alike
    for guess in (start, rows(start), robot.home, robot.home[None]):
        lazy = fcd.fk(robot, rows(lengths), guess=guess, on_error="mask")
        assert_same(lazy, lazy.compute(), robot.fk(lengths, guess=guess, on_error="mask"))
    # the lengths' rows are split as the poses': chunks need not match on input
    lazy = fcd.modes(robot, rows(q[:9]), "catenary", lengths=lengths[:9], n=3)
    assert_same(lazy, lazy.compute(), robot.modes(q[:9], "catenary", lengths=lengths[:9], n=3))


def failing(robot: fc.Manipulator) -> dict[str, tuple[np.ndarray, str]]:
    """Per function, rows with failures past the first block (rows 9 and 22),
    and the status they get."""
    q = poses_of(robot)
    far = q.copy()
    far[[9, 22], 2] += 500.0  # no cable can hold it: slack
    lengths = robot.ik(q).lengths
    lengths[[9, 22]] *= 5.0  # FK does not converge
    away = q.copy()
    away[[9, 22], 2] += 1e6  # outside what the feasibility accepts
    return {"ik": (far, "poses"), "fk": (lengths, "lengths"), "wrench_feasible": (away, "poses")}


@pytest.mark.parametrize("model", list(MODELS))
def test_failed_rows_are_masked_as_in_process(client: Any, model: str) -> None:
    robot = MODELS[model]
    for method, (x, _) in failing(robot).items():
        ref = getattr(robot, method)(x, on_error="mask")
        assert np.all(ref.status[[9, 22]] != 0), method
        lazy = getattr(fcd, method)(robot, rows(x), on_error="mask")
        assert_same(lazy, lazy.compute(), ref)
    far = failing(robot)["ik"][0][:12]
    lazy = fcd.modes(robot, rows(far), "catenary", n=3, on_error="mask")
    assert_same(lazy, lazy.compute(), robot.modes(far, "catenary", n=3, on_error="mask"))


def test_a_failed_row_raises_when_computed_and_is_counted_over_the_whole_array(
    client: Any,
) -> None:
    robot = MODELS["fast"]
    for method, (x, _) in failing(robot).items():
        one = x.copy()
        one[22] = x[0]  # only row 9 fails: the in-process error is that row's
        with pytest.raises(Exception) as expected:
            getattr(robot, method)(one)
        lazy = getattr(fcd, method)(robot, rows(one))  # building it raises nothing
        with pytest.raises(type(expected.value)) as raised:
            lazy.compute()
        assert raised.value.row == expected.value.row == 9, method
        assert str(raised.value) == str(expected.value), method


def test_each_block_is_solved_once_for_all_its_fields() -> None:
    calls: list[int] = []

    class Counting(fc.Manipulator):
        def ik(self, poses: Any, *args: Any, **kwargs: Any) -> fc.IkResult:
            calls.append(len(poses))
            return super().ik(poses, *args, **kwargs)

    robot = Counting(MODELS["fast"].config)
    lazy = fcd.ik(robot, rows(poses_of(robot)))
    calls.clear()  # the argument check's solve of no rows
    lazy.compute(scheduler="sync")
    assert sorted(calls) == [2, 7, 7, 7]


def test_numpy_input_is_wrapped_in_blocks(client: Any) -> None:
    robot = MODELS["fast"]
    q = poses_of(robot)
    lazy = fcd.ik(robot, q)
    assert fcd.BLOCK_ROWS >= N
    assert_same(lazy, lazy.compute(), robot.ik(q), block=N)
    # columns split across chunks are joined: blocks are whole rows
    split = da.from_array(q, chunks=(CHUNK, 4))
    np.testing.assert_array_equal(fcd.ik(robot, split).lengths.compute(), robot.ik(q).lengths)


def test_bad_input_is_refused_before_anything_runs() -> None:
    robot = MODELS["cogiro"]
    q = poses_of(robot)
    lengths = robot.ik(q).lengths
    with pytest.raises(ValueError, match="poses"):
        fcd.ik(robot, rows(q[:, :5]))
    with pytest.raises(ValueError, match="poses"):
        fcd.ik(robot, q[0])  # one pose: in process it is robot.ik
    with pytest.raises(ValueError, match="lengths"):
        fcd.fk(robot, rows(lengths[:, :6]))
    with pytest.raises(ValueError, match="guess"):
        fcd.fk(robot, rows(lengths), guess=q[:5])
    with pytest.raises(ValueError, match="lengths"):
        fcd.modes(robot, rows(q), "catenary", lengths=lengths[0])
    with pytest.raises(ValueError, match="sequence"):
        fcd.fk(robot, rows(lengths), sequence=True)
    with pytest.raises(ValueError, match="tolerance"):
        fcd.ik(robot, rows(q), tolerance=2.0)
    with pytest.raises(ValueError, match="cable"):
        fcd.wrench_feasible(robot, rows(q), "rope")
    config = robot.config
    del config["platform"]["inertia_kg_m2"]
    with pytest.raises(ValueError, match="inertia_kg_m2"):
        fcd.modes(fc.Manipulator.from_dict(config), rows(q))
    unknown = rows(q)[rows(q)[:, 0] > -np.inf]
    with pytest.raises(ValueError, match="compute_chunk_sizes"):
        fcd.ik(robot, unknown)
    with pytest.raises(TypeError, match="Manipulator"):
        fcd.ik(robot.config, rows(q))


def test_dask_stays_optional() -> None:
    code = (
        "import sys\n"
        "import fastcable as fc\n"
        "assert 'dask' not in sys.modules\n"
        "sys.modules['dask'] = None\n"
        "try:\n"
        "    import fastcable.distributed\n"
        "except ImportError as e:\n"
        "    assert 'pip install \"fastcable[distributed]\"' in str(e), e\n"
        "else:\n"
        "    raise SystemExit('imported without dask')\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr

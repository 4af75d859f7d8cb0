"""The public API's contract: one behaviour per item of the API review, each
a test that failed on the behaviour it replaces."""

from __future__ import annotations

import typing
from pathlib import Path

import fastcable as fc
import fastcable.paper
import numpy as np
import pytest

CENTRE = np.array([0.0, 0.0, 8.4, 0.0, 0.0, 0.0])


def test_a_robot_cannot_be_changed_after_it_is_built() -> None:
    robot = fc.fast_model()
    with pytest.raises(AttributeError, match="immutable"):
        robot.mass = 250.0
    with pytest.raises(AttributeError, match="immutable"):
        del robot.ea
    assert robot.mass == 213.0
    # the configuration it reports is a copy: changing it changes no robot
    robot.config["platform"]["mass_kg"] = 1.0
    assert robot.config["platform"]["mass_kg"] == 213.0
    with pytest.raises(ValueError, match="read-only"):
        robot.towers[0, 0] = 0.0


def test_the_ground_can_be_switched_off_through_overrides() -> None:
    assert fc.fast_model().ground == 0.0
    free = fc.fast_model(ground=None)
    assert free.ground == -np.inf
    assert fc.fast_model(ground=-5.0).ground == -5.0
    # the ground decides: above the platform's lowest point no pose holds
    with pytest.raises(fc.SlackCableError):
        fc.fast_model(ground=8.45).ik(CENTRE)
    assert np.all(free.ik(CENTRE).lengths > 0)


def test_fk_sequence_refuses_several_guesses() -> None:
    robot = fc.fast_model()
    poses = CENTRE + np.outer(np.linspace(0, 1, 4), [0.5, 0.2, 0.3, 0, 0, 0])
    lengths = robot.ik(poses).lengths
    with pytest.raises(ValueError, match="guess"):
        robot.fk(lengths, guess=poses, sequence=True)
    # one guess starts the sequence; n guesses are one per row without it
    np.testing.assert_allclose(
        robot.fk(lengths, guess=poses[0], sequence=True).poses, poses, atol=1e-9
    )
    np.testing.assert_allclose(robot.fk(lengths, guess=poses).poses, poses, atol=1e-9)
    with pytest.raises(ValueError, match="guess"):
        robot.fk(lengths, guess=poses[:3])


def test_stiffness_and_wrench_take_on_error_and_tolerance() -> None:
    robot = fc.fast_model()
    q = np.stack([CENTRE, [30.0, 0, 8.4, 0, 0, 0]])  # the second needs a slack cable
    with pytest.raises(fc.SlackCableError) as info:
        robot.stiffness(q)
    assert info.value.row == 1
    k = robot.stiffness(q, on_error="mask")
    assert np.isfinite(k[0]).all() and np.isnan(k[1]).all()
    np.testing.assert_array_equal(k[0], robot.stiffness(CENTRE))
    lengths = robot.ik(CENTRE).lengths
    bad = np.stack([lengths, np.full(6, -1.0)])
    w = robot.wrench(np.stack([CENTRE, CENTRE]), bad, on_error="mask")
    assert np.abs(w[0]).max() < 1e-6 * robot.weight and np.isnan(w[1]).all()
    with pytest.raises(ValueError, match="lengths"):
        robot.wrench(np.stack([CENTRE, CENTRE]), bad)
    with pytest.raises(ValueError, match="tolerance"):
        robot.stiffness(CENTRE, tolerance=2.0)
    with pytest.raises(ValueError, match="on_error"):
        robot.wrench(CENTRE, lengths, on_error="ignore")  # type: ignore[arg-type]
    loose = robot.stiffness(CENTRE, lengths=lengths, tolerance=1e-6)
    np.testing.assert_allclose(
        loose, robot.stiffness(CENTRE, lengths=lengths), rtol=1e-4, atol=1e-3
    )


@pytest.mark.parametrize("method", ["ik", "fk", "stiffness", "wrench", "tracker"])
def test_the_cable_argument_is_typed_as_its_two_names(method: str) -> None:
    hints = typing.get_type_hints(getattr(fc.Manipulator, method))
    assert hints["cable"] == typing.Literal["catenary", "line"]


def test_cables_are_numbered_from_one_and_indexed_from_zero() -> None:
    with pytest.raises(fc.SlackCableError) as info:
        fc.fast_model().ik([30.0, 0, 8.4, 0, 0, 0])
    e = info.value
    assert f"cable {e.cable + 1} (index {e.cable})" in str(e)


def test_catenary_shape_keeps_its_status_in_mask_mode() -> None:
    ea, w = 8.0425e6, 5.047
    shape = fc.catenary_shape([800.0, -1.0], [300.0, 0.0], 21.8, ea, w, on_error="mask")
    span, height = shape  # still a pair
    assert shape.status[0] == 0 and shape.status[1] != 0
    assert np.isfinite(span[0]) and np.isnan(span[1]) and np.isnan(height[1])
    np.testing.assert_array_equal(shape.span, span)
    with pytest.raises(ValueError, match="H"):
        fc.catenary_shape([800.0, -1.0], [300.0, 0.0], 21.8, ea, w)


def test_end_tensions_take_on_error_and_hold_tensions_only() -> None:
    ea, w = 8.0425e6, 5.047
    et = fc.catenary_end_tensions([800.0, -1.0], [300.0, 0.0], 21.8, ea, w, on_error="mask")
    assert list(type(et).__dataclass_fields__) == [
        "tension_a",
        "tension_b",
        "angle_a",
        "angle_b",
        "status",
    ]
    assert et.status[0] == 0 and et.status[1] != 0 and np.isnan(et.tension_a[1])
    np.testing.assert_allclose(et.tension_a[0], np.hypot(800.0, 300.0))
    with pytest.raises(ValueError, match="H"):
        fc.catenary_end_tensions(-1.0, 0.0, 21.8, ea, w)
    length = fc.catenary_stretched_length(800.0, 300.0, 21.8, ea, w)
    assert 21.8 < length < 21.8 * (1 + 1e-3)
    masked = fc.catenary_stretched_length([800.0, -1.0], 300.0, 21.8, ea, w, on_error="mask")
    assert np.isnan(masked[1]) and masked[0] == length


def test_both_fits_name_their_bounds_alike() -> None:
    import inspect

    for fit in (fastcable.paper.fit_ga, fastcable.paper.fit_least_squares):
        params = inspect.signature(fit).parameters
        assert "max_iterations" in params and "rtol" in params, fit.__name__
        assert "maxiter" not in params and "tol" not in params, fit.__name__


@pytest.mark.parametrize("missing", ["matplotlib", "rich"])
def test_the_report_extras_are_optional_and_named_when_missing(
    missing: str, monkeypatch: pytest.MonkeyPatch, tmp_path, capsys: pytest.CaptureFixture[str]
) -> None:
    import sys

    from fastcable import cli

    monkeypatch.setitem(sys.modules, missing, None)  # `import missing` now fails
    rc = cli.main(["reproduce", "--quick", "-o", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 1 and err.count("\n") == 1
    assert missing in err and 'pip install "fastcable[report]"' in err
    assert not (tmp_path / "report.md").exists()
    # the library itself works on without them
    assert fc.fast_model().ik(CENTRE).lengths.shape == (6,)
    if missing == "rich":
        with pytest.raises(ImportError, match="rich"):
            fastcable.paper.run_study(quick=True, progress=True)


def test_the_library_imports_and_solves_without_the_report_extras() -> None:
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['matplotlib'] = None; sys.modules['rich'] = None\n"
        "import fastcable as fc\n"
        "from fastcable import cli\n"
        "assert fc.fast_model().tracker().ik([0, 0, 8.4, 0, 0, 0]).shape == (6,)\n"
        "assert cli.main(['ik', '0', '0', '8.4', '0', '0', '0']) == 0\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr


def test_the_library_does_not_import_the_papers_study() -> None:
    """`import fastcable` and every library module leave `fastcable.paper`
    unloaded: the study stands on the library, never the other way round."""
    import pkgutil
    import subprocess
    import sys

    library = sorted(
        m.name
        for m in pkgutil.iter_modules(fc.__path__, "fastcable.")
        if m.name not in ("fastcable.paper", "fastcable.__main__", "fastcable.cli")
    )
    assert "fastcable.manipulator" in library and "fastcable.uncertainty" in library
    code = (
        "import sys, importlib\n"
        f"for name in {library!r}:\n"
        "    importlib.import_module(name)\n"
        "from fastcable import cli\n"
        "loaded = sorted(m for m in sys.modules if m.startswith('fastcable.paper'))\n"
        "assert not loaded, loaded\n"
        "cli.main(['ik', '0', '0', '8.4', '0', '0', '0'])\n"
        "loaded = sorted(m for m in sys.modules if m.startswith('fastcable.paper'))\n"
        "assert not loaded, loaded\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    # and the study's modules import the library's public modules (besides
    # the package's argument checks and optional-dependency guard), never
    # its core or another module's private helpers
    shared = ("fastcable._arrays", "fastcable._extras")
    for path in (Path(fc.__file__).parent / "paper").glob("*.py"):
        for line in path.read_text(encoding="utf-8").splitlines():
            stripped = line.strip()
            if stripped.startswith(("from fastcable", "import fastcable")):
                module = stripped.split()[1]
                assert module in shared or not any(
                    part.startswith("_") for part in module.split(".")
                ), f"{path.name}: {stripped}"
                assert " _" not in stripped.split(" import ", 1)[-1], f"{path.name}: {stripped}"


def test_a_robot_pickles_as_its_configuration() -> None:
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    robot = fc.load_model("cogiro")
    copy = pickle.loads(pickle.dumps(robot))
    assert copy.config == robot.config
    np.testing.assert_array_equal(copy.inertia, robot.inertia)
    q = np.array([0.5, -0.3, 2.2, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(copy.ik(q).lengths, robot.ik(q).lengths)
    with ProcessPoolExecutor(max_workers=1) as pool:
        lengths = pool.submit(_lengths_of, robot, q).result()
    np.testing.assert_array_equal(lengths, robot.ik(q).lengths)


def _lengths_of(robot: fc.Manipulator, q: object) -> object:
    return robot.ik(q).lengths


def test_anchors_are_named_as_the_schema_names_them() -> None:
    robot = fc.load_model("cogiro")
    assert robot.anchors is robot.towers
    assert robot.anchors.shape == (8, 3) and not robot.anchors.flags.writeable

"""A fresh interpreter's first steps with the installed wheel: what a user
who never had Rust does first. Run by .ci/run in a venv of its own."""

import shutil
import sys

import numpy as np

import fastcable as fc

assert shutil.which("cargo") is None, "cargo is on PATH: the smoke test must run without Rust"
assert "site-packages" in fc.__file__, fc.__file__
core = sys.modules["fastcable._core"].__file__
assert core is not None and ".abi3." in core, core

robot = fc.fast_model()
pose = np.array([0.3, -0.2, 8.6, 0.01, -0.02, 0.0])
ik = robot.ik(pose, cable="catenary")
fk = robot.fk(ik.lengths, cable="catenary")
assert np.max(np.abs(fk.poses - pose)) < 1e-9, fk.poses
batch = robot.ik(np.tile(pose, (100, 1)), cable="catenary")
np.testing.assert_array_equal(batch.lengths[0], ik.lengths)
cogiro = fc.load_model("cogiro")
assert bool(cogiro.wrench_feasible([0.0, 0.0, 2.5, 0.0, 0.0, 0.0], cable="catenary").feasible)
modes = robot.modes(pose, cable="catenary", n=6)
assert 0.0 < modes.frequency_hz[0] < 10.0, modes.frequency_hz
print(f"fastcable {fc.__version__} from {core}: IK, FK, batches, margins and modes work")

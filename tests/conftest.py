"""Shared fixtures for the fastcable test suite."""

import os

# A sibling test uses MoorPy, which leaves breakpoint() calls in its code paths.
os.environ.setdefault("PYTHONBREAKPOINT", "0")

import fastcable as fc
import numpy as np
import pytest
from hypothesis import settings

# The suite is deterministic: hypothesis draws the same examples on every run
# (CI must not turn red at random). HYPOTHESIS_PROFILE=explore fuzzes afresh.
settings.register_profile("deterministic", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))


@pytest.fixture(scope="session")
def robot() -> fc.Manipulator:
    """The embedded FAST similarity model (the paper's Table 1)."""
    return fc.fast_model()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator: every test run draws the same samples."""
    return np.random.default_rng(20240611)

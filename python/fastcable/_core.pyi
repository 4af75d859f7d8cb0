# Hand-written stubs of the Rust extension module (crates/fastcable-py).
# Every array argument is a C-contiguous float64 array; the Python layer
# (fastcable.cable, fastcable.manipulator) normalises and broadcasts inputs.

from collections.abc import Callable
from typing import Any, final

import numpy as np
import numpy.typing as npt

_F = npt.NDArray[np.float64]
_U = npt.NDArray[np.uint32]
_S = npt.NDArray[np.int8]

__version__: str
__all__ = [
    "STATUS",
    "CableModes",
    "ConvergenceError",
    "FkPose",
    "IkPose",
    "Model",
    "ModelFile",
    "ModesBatch",
    "ModesPose",
    "SimRecord",
    "Simulator",
    "SingularConfigurationError",
    "SlackCableError",
    "Tracker",
    "__version__",
    "cable_modes",
    "catenary_ends",
    "catenary_forces",
    "catenary_forces_one",
    "catenary_profile",
    "catenary_shape",
    "modes",
    "modes_pose",
    "read_model",
    "simulate_batch",
]

STATUS: dict[int, str]

class ConvergenceError(RuntimeError): ...
class SlackCableError(ValueError): ...
class SingularConfigurationError(ValueError): ...

def catenary_forces(
    span: _F,
    height: _F,
    l0: _F,
    ea: _F,
    w: _F,
    *,
    tolerance: float,
    max_iterations: int,
    raise_errors: bool,
) -> dict[str, npt.NDArray[Any]]: ...
def catenary_forces_one(
    span: float,
    height: float,
    l0: float,
    ea: float,
    w: float,
    *,
    tolerance: float,
    max_iterations: int,
) -> tuple[float, float]: ...
def catenary_shape(
    horizontal: _F,
    vertical_a: _F,
    l0: _F,
    ea: _F,
    w: _F,
    *,
    raise_errors: bool,
) -> dict[str, npt.NDArray[Any]]: ...
def catenary_ends(
    horizontal: _F, vertical_a: _F, l0: _F, ea: _F, w: _F, *, raise_errors: bool = True
) -> dict[str, npt.NDArray[Any]]: ...
def catenary_profile(
    horizontal: float, vertical_a: float, l0: float, ea: float, w: float, n: int
) -> _F: ...

@final
class Model:
    @staticmethod
    def fast() -> Model: ...
    def ik(
        self,
        poses: _F,
        cable: str,
        *,
        tolerance: float,
        max_iterations: int,
        raise_errors: bool,
        distribution: str = "min_norm",
    ) -> dict[str, npt.NDArray[Any]]: ...
    def ik_pose(
        self,
        pose: _F,
        cable: str,
        *,
        tolerance: float,
        max_iterations: int,
        distribution: str,
    ) -> IkPose: ...
    def fk_pose(
        self,
        lengths: _F,
        cable: str,
        guess: _F | None,
        *,
        tolerance: float,
        max_iterations: int,
    ) -> FkPose: ...
    def fk(
        self,
        lengths: _F,
        cable: str,
        guesses: _F,
        *,
        sequence: bool,
        tolerance: float,
        max_iterations: int,
        raise_errors: bool,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def wrench_margin(
        self,
        poses: _F,
        cable: str,
        wrenches: _F,
        *,
        tolerance: float,
        max_iterations: int,
        raise_errors: bool,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def wrench_margin_pose(
        self,
        pose: _F,
        cable: str,
        wrenches: _F,
        *,
        tolerance: float,
        max_iterations: int,
    ) -> tuple[float, int]: ...
    def stiffness_pose(
        self,
        pose: _F,
        lengths: _F,
        cable: str,
        *,
        tolerance: float,
        twist: bool = False,
    ) -> _F: ...
    def stiffness(
        self,
        poses: _F,
        lengths: _F,
        cable: str,
        *,
        wrench: bool = False,
        tolerance: float = 1e-12,
        raise_errors: bool = True,
        twist: bool = False,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def parameter_jacobian(
        self,
        poses: _F,
        lengths: _F,
        cable: str,
        *,
        tolerance: float = 1e-12,
        raise_errors: bool = True,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def ik_loaded(self, poses: _F, wrenches: _F, cable: str, *, tolerance: float = 1e-12) -> _F: ...
    @property
    def n_cables(self) -> int: ...
    @property
    def anchors(self) -> _F: ...
    @property
    def attachments(self) -> _F: ...

@final
class Tracker:
    """IK and FK of one pose or length set per call, warm-started from the previous call."""

    def __new__(
        cls,
        model: Model,
        cable: str,
        *,
        tolerance: float,
        max_iterations: int,
        distribution: str,
    ) -> Tracker: ...
    def ik(self, pose: _F, out: _F | None = None) -> _F: ...
    def fk(self, lengths: _F, out: _F | None = None) -> _F: ...
    def reset(self) -> None: ...
    @property
    def H(self) -> _F: ...
    @property
    def V_A(self) -> _F: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...
    @property
    def cable(self) -> str: ...

@final
class IkPose:
    """IK at one pose; each field an array made when read."""

    @property
    def lengths(self) -> _F: ...
    @property
    def H(self) -> _F: ...
    @property
    def V_A(self) -> _F: ...
    @property
    def span(self) -> _F: ...
    @property
    def height(self) -> _F: ...
    @property
    def chord(self) -> _F: ...
    @property
    def active(self) -> _F: ...
    @property
    def exit_points(self) -> _F: ...
    @property
    def wrap_angles(self) -> _F: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...

@final
class FkPose:
    """FK of one length set; each field an array made when read."""

    @property
    def poses(self) -> _F: ...
    @property
    def H(self) -> _F: ...
    @property
    def V_A(self) -> _F: ...
    @property
    def exit_points(self) -> _F: ...
    @property
    def wrap_angles(self) -> _F: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...

@final
class ModesPose:
    @property
    def frequency_hz(self) -> _F: ...
    @property
    def platform_shape(self) -> _F: ...
    @property
    def platform_energy(self) -> _F: ...
    @property
    def cable_energy(self) -> _F: ...
    @property
    def out_of_plane(self) -> _F: ...
    @property
    def pose(self) -> _F: ...
    @property
    def segments(self) -> int: ...
    @property
    def change(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def nodes(self) -> _F: ...
    @property
    def node_shapes(self) -> _F: ...

@final
class ModesBatch:
    @property
    def frequency_hz(self) -> _F: ...
    @property
    def platform_shape(self) -> _F: ...
    @property
    def platform_energy(self) -> _F: ...
    @property
    def cable_energy(self) -> _F: ...
    @property
    def out_of_plane(self) -> _F: ...
    @property
    def pose(self) -> _F: ...
    @property
    def segments(self) -> _F: ...
    @property
    def status(self) -> _S: ...

@final
class CableModes:
    @property
    def in_plane_hz(self) -> _F: ...
    @property
    def out_of_plane_hz(self) -> _F: ...
    @property
    def segments(self) -> int: ...
    @property
    def change(self) -> float: ...
    @property
    def H(self) -> float: ...
    @property
    def V_A(self) -> float: ...

def modes_pose(
    model: Model,
    pose: _F,
    lengths: _F,
    cable: str,
    n: int,
    *,
    segments: int | None = None,
    tolerance: float = 1e-12,
) -> ModesPose: ...
def modes(
    model: Model,
    poses: _F,
    lengths: _F,
    cable: str,
    n: int,
    *,
    segments: int | None = None,
    tolerance: float = 1e-12,
    raise_errors: bool = True,
) -> ModesBatch: ...
def cable_modes(
    span: float,
    height: float,
    l0: float,
    ea: float,
    w: float,
    gravity: float,
    n: int,
    *,
    segments: int | None = None,
) -> CableModes: ...

@final
class SimRecord:
    @property
    def t(self) -> _F: ...
    @property
    def poses(self) -> _F: ...
    @property
    def velocities(self) -> _F: ...
    @property
    def tension_platform(self) -> _F: ...
    @property
    def tension_anchor(self) -> _F: ...
    @property
    def energy(self) -> _F: ...
    @property
    def lengths(self) -> _F: ...
    @property
    def steps(self) -> int: ...
    @property
    def rejected(self) -> int: ...
    @property
    def violation(self) -> tuple[float, int, float] | None: ...

@final
class Simulator:
    def __new__(
        cls,
        model: Model,
        cable: str,
        pose: _F,
        velocity: _F,
        lengths: _F,
        *,
        segments: int,
        settle: bool,
        rtol: float,
        atol: float,
        max_step: float,
        start: float = 0.0,
        payout: str = "uniform",
        tolerance: float = 1e-12,
        integrator: str = "implicit",
    ) -> Simulator: ...
    def run(self, times: _F, lengths: _F, wrench: _F) -> SimRecord: ...
    def run_controlled(
        self, times: _F, wrench: _F, controller: Callable[[float, _F, _F], _F]
    ) -> SimRecord: ...
    def sample(self) -> SimRecord: ...
    @property
    def steps(self) -> int: ...
    @property
    def rejected(self) -> int: ...
    @property
    def violation(self) -> tuple[float, int, float] | None: ...

@final
class ModelFile:
    @property
    def model(self) -> Model: ...
    @property
    def platform_points(self) -> _F: ...
    @property
    def attachment(self) -> npt.NDArray[np.int64]: ...
    @property
    def ea(self) -> _F: ...
    @property
    def w(self) -> _F: ...
    @property
    def tension_min(self) -> _F: ...
    @property
    def tension_max(self) -> _F: ...
    @property
    def pulley_radius(self) -> _F: ...
    @property
    def damping(self) -> _F: ...
    @property
    def mass(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def ground(self) -> float: ...
    @property
    def home(self) -> _F: ...
    @property
    def inertia(self) -> _F | None: ...

def read_model(config: dict[str, Any]) -> ModelFile: ...
def simulate_batch(
    models: list[Model],
    cable: str,
    starts: _F,
    settle: bool,
    times: _F,
    lengths: _F,
    wrenches: _F,
    *,
    segments: int,
    rtol: float,
    atol: float,
    max_step: float,
    tolerance: float = 1e-12,
    raise_errors: bool = True,
    integrator: str = "implicit",
) -> list[SimRecord | None]: ...

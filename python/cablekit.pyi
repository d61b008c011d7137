# Type stubs of the cablekit module (python/cablekit_module.cpp; docs/python.md).
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]

class Error(RuntimeError):
    """Error raised by offline calls: the message says what, where and what was expected."""

def robots() -> List[str]:
    """Names of the built-in robots, sorted."""

def exercises() -> List[str]:
    """Names of the built-in exercises, sorted."""

def families() -> List[str]:
    """Names of the built-in design families, sorted."""

def index_names() -> List[str]:
    """Names of the pose indices in their documented order."""

class Robot:
    """An immutable cable robot. Build once, share."""
    def __init__(self, name_or_path: str) -> None: ...
    @staticmethod
    def from_yaml(yaml: str, origin: str = "<string>") -> Robot: ...
    @staticmethod
    def from_dict(robot: Dict[str, Any]) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def motion(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def num_cables(self) -> int: ...
    @property
    def pose_coordinates(self) -> List[str]: ...
    @property
    def cable_names(self) -> List[str]: ...
    @property
    def home(self) -> Array: ...
    @property
    def workspace_min(self) -> Array: ...
    @property
    def workspace_max(self) -> Array: ...
    @property
    def f_min(self) -> Array: ...
    @property
    def f_max(self) -> Array: ...
    def yaml(self) -> str: ...
    def inverse_kinematics(self, pose: ArrayLike) -> Array: ...
    def structure_matrix(self, pose: ArrayLike) -> Array: ...
    def forward_kinematics(
        self, lengths: ArrayLike, start: Optional[ArrayLike] = None, cold_start: bool = False
    ) -> Tuple[Array, str, float]: ...
    def index(
        self,
        name: str,
        pose: ArrayLike,
        wrench: Optional[ArrayLike] = None,
        box: Optional[ArrayLike] = None,
    ) -> float: ...
    def workspace(
        self,
        index: str,
        rect: Optional[Sequence[float]] = None,
        box: Optional[Sequence[float]] = None,
        circle: Optional[Sequence[float]] = None,
        points: Sequence[int] = (101, 101),
        axes: Optional[Sequence[str]] = None,
        base: Optional[ArrayLike] = None,
        sweep: Optional[Dict[str, Tuple[float, float, int]]] = None,
        reduction: str = "worst",
        wrench: Optional[ArrayLike] = None,
        threads: int = 0,
    ) -> WorkspaceMap: ...

class WorkspaceMap:
    """Values of a pose index over a grid, with its axes."""
    @property
    def values(self) -> Array: ...
    @property
    def axes(self) -> List[Array]: ...
    @property
    def axis_names(self) -> List[str]: ...
    @property
    def index(self) -> str: ...
    def area_above(self, threshold: float) -> float: ...

class Kinematics:
    """Scratch and results of inverse kinematics; one per thread (views valid until the next ik)."""
    def __init__(self, robot: Robot) -> None: ...
    def ik(self, pose: ArrayLike) -> Array: ...
    @property
    def lengths(self) -> Array: ...
    @property
    def unit_vectors(self) -> Array: ...
    @property
    def structure_matrix(self) -> Array: ...
    @property
    def jacobian(self) -> Array: ...

class TensionResult:
    """Result of a tension-distribution call."""
    def __init__(self) -> None: ...
    @property
    def status(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def ok(self) -> bool: ...
    @property
    def f(self) -> Array: ...
    @property
    def residual(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def method(self) -> str: ...

def tensions(
    A: ArrayLike,
    w: ArrayLike,
    f_min: ArrayLike,
    f_max: ArrayLike,
    method: str = "minimum_norm",
    f_ref: Optional[ArrayLike] = None,
    out: Optional[TensionResult] = None,
) -> TensionResult: ...
def wrench_closure(A: ArrayLike) -> Tuple[bool, str, int]: ...

class DesignFamily:
    """A design family: a base robot, fixed data, parameters, frame, edges."""
    def __init__(self, name_or_path: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def parameters(self) -> List[str]: ...
    @property
    def lower(self) -> Array: ...
    @property
    def upper(self) -> Array: ...
    @property
    def exercise(self) -> str: ...
    def robot(self, p: ArrayLike, name: str = "") -> Robot: ...
    def evaluate(
        self,
        p: ArrayLike,
        exercise: str = "",
        weights: Optional[Sequence[float]] = None,
        conditions: Sequence[str] = (),
    ) -> Dict[str, Any]: ...

def design_task(
    family: DesignFamily,
    exercise: str = "",
    algorithm: str = "pso",
    population: int = 0,
    generations: int = -1,
    seed: int = 1,
    threads: int = 0,
    weights: Optional[Sequence[float]] = None,
    conditions: Sequence[str] = (),
) -> Dict[str, Any]: ...

class Trajectory:
    """A C2 piecewise-quintic trajectory (immutable, thread-safe evaluation)."""
    def __init__(self, name_or_path: str) -> None: ...
    @staticmethod
    def from_samples(motion: str, times: Sequence[float], poses: ArrayLike) -> Trajectory: ...
    @property
    def name(self) -> str: ...
    @property
    def motion(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def times(self) -> Array: ...
    @property
    def poses(self) -> Array: ...
    def sample(self, times: ArrayLike) -> Tuple[Array, Array, Array]: ...

def simulation_defaults() -> Dict[str, Any]:
    """The keyword arguments of simulate() and their defaults (None: unset, the controller's own
    default)."""

def simulate(
    robot: Robot,
    exercise: Union[str, Trajectory, None] = None,
    *,
    controller: str = "joint",
    physics_rate: float = 10000.0,
    control_rate: float = 1000.0,
    duration: float = 0.0,
    repeat: int = 1,
    tilt: Optional[float] = None,
    cable_damping: Optional[float] = None,
    friction: Optional[float] = None,
    check: bool = True,
    max_error: Optional[float] = None,
    max_angle_error: float = 0.5235987755982988,
    blocks: Sequence[float] = (),
    track_blocks: bool = False,
    hand: str = "",
    hand_start: float = 1.0,
    hand_end: float = 2.0,
    hand_force: float = 5.0,
    hand_stiffness: float = 100000.0,
    hand_damping: float = 300.0,
    feed_forward: str = "dynamic",
    bandwidth: float = 25.0,
    torque_limit: float = 10.0,
    drive: str = "torque",
    supply: float = 12.0,
    bridge_drop: float = 2.0,
    current_limit: float = 2.0,
    pwm_bits: int = 8,
    scaling: str = "scale_about_base",
    gravity_compensation: bool = True,
    stiffness: float = 2000.0,
    damping: Optional[float] = None,
    velocity_filter: float = 50.0,
    tension_lag: Optional[float] = None,
    f_min: Optional[float] = None,
    f_max: Optional[float] = None,
    wall_stiffness: Optional[float] = None,
    tunnel_time: float = 4.0,
    delay1: float = 2.0,
    delay2: float = 1.0,
    radius: float = 0.02,
    start: Optional[Tuple[float, float]] = None,
    target: Optional[Tuple[float, float]] = None,
    wall_angle: float = 2.0943951023931953,
) -> Dict[str, Any]:
    """Follows an exercise (built-in name, file or Trajectory; None: the controller's default)
    with a controller (joint, force, tunnel, wall) on the simulated robot, as `cablekit simulate`
    does (the same library call, simulateExercise); keyword arguments are the fields of
    SimulationOptions in SI units (None: unset, the controller's default).

    Returns the command's JSON document (docs/simulate.md) as a dict, plus t (n,), reference and
    simulated (n, dof), tension (n, cables), extra (n, len(extra_columns)), extra_columns,
    findings and notes (the verdict's), summary (the report's lines)."""

def import_caspr(
    file: str, cables: str = "", cable_set: str = "", name: str = ""
) -> Tuple[Robot, List[str]]: ...
def import_wirex(file: str, name: str = "") -> Tuple[Robot, List[str]]: ...

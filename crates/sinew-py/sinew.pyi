"""Type hints of the extension module `sinew` (src/*.rs); maturin ships them in the wheel."""

from os import PathLike
from pathlib import Path
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathArg = Union[str, PathLike]
MotionArg = Union["Motion", PathArg, Tuple[npt.ArrayLike, npt.ArrayLike, Sequence[str]], Tuple[npt.ArrayLike, npt.ArrayLike, Sequence[str], bool]]
Names = Union[str, Sequence[str]]

class SinewError(Exception):
    """An invalid model, motion, setup or study: the message names the file, line and element."""

class Model:
    @staticmethod
    def load(path: PathArg, muscle_type: Optional[str] = None) -> "Model": ...
    @staticmethod
    def from_xml(text: str, name: str = "<string>", muscle_type: Optional[str] = None) -> "Model": ...
    name: str
    file: Path
    coordinate_names: list[str]
    body_names: list[str]
    joint_names: list[str]
    muscle_names: list[str]
    force_names: list[str]
    def inspect(self) -> dict[str, Any]: ...

class Motion:
    def __init__(self, time: npt.ArrayLike, values: npt.ArrayLike, labels: Sequence[str], in_degrees: bool = False, name: str = "<array>") -> None: ...
    @staticmethod
    def load(path: PathArg) -> "Motion": ...
    time: np.ndarray
    values: np.ndarray
    labels: list[str]
    in_degrees: bool
    file: Path

class MuscleAnalysisResult:
    time: np.ndarray
    names: list[str]
    length: np.ndarray
    speed: np.ndarray
    coordinates: list[str]
    moment_arm: np.ndarray

class TableResult:
    kind: str
    time: np.ndarray
    names: list[str]
    values: np.ndarray
    def column(self, name: str) -> np.ndarray: ...

class StaticOptimizationResult:
    time: np.ndarray
    names: list[str]
    activation: np.ndarray
    force: np.ndarray
    status: list[str]
    failures: list[dict[str, Any]]
    objective: np.ndarray
    effort_integral: float
    failed_frames: int
    bounds: np.ndarray
    exponent: float

def muscle_analysis(model: Model, motion: MotionArg, coordinates: Optional[Sequence[str]] = None, length_derivative: bool = False, ignore_extra_columns: bool = False) -> MuscleAnalysisResult: ...
def inverse_dynamics(model: Model, motion: MotionArg, external_loads: Optional[PathArg] = None, lowpass_hz: Optional[float] = None, start: Optional[float] = None, end: Optional[float] = None, ignore_extra_columns: bool = False) -> TableResult: ...
def static_optimization(model: Model, motion: MotionArg, exponent: float = 2.0, reserves: Union[None, bool, str] = None, reserve_optimal_force: float = 1.0, lowpass_hz: Optional[float] = None, start: Optional[float] = None, end: Optional[float] = None, ignore_extra_columns: bool = False) -> StaticOptimizationResult: ...
def joint_reaction(model: Model, motion: MotionArg, forces: Union[None, PathArg, Motion, StaticOptimizationResult, tuple] = None, joints: Optional[Names] = None, on: Optional[Names] = None, in_frame: Optional[Names] = None, external_loads: Optional[PathArg] = None, lowpass_hz: Optional[float] = None, start: Optional[float] = None, end: Optional[float] = None, ignore_extra_columns: bool = False) -> TableResult: ...

class Study:
    @staticmethod
    def from_toml(source: Union[str, PathLike], base_dir: Optional[PathArg] = None) -> "Study": ...
    name: str
    file: Path
    variable_names: list[str]
    bounds: list[tuple[float, float]]
    steps: list[Optional[int]]
    motion_names: list[str]
    objective: str
    def baseline(self) -> dict[str, dict[str, Any]]: ...
    def evaluate(self, x: Sequence[float]) -> float: ...
    def evaluate_design(self, x: Sequence[float]) -> dict[str, Any]: ...
    def run(self, out: Optional[PathArg] = None) -> dict[str, Any]: ...

# Lab-data tools (src/lab.rs): the calls of `sinew inverse-kinematics`, `scale`, `imu-placer`,
# `imu-ik` and `emg`.
ModelArg = Union[Model, PathArg]
MarkersArg = Union[PathArg, Tuple[npt.ArrayLike, npt.ArrayLike, Sequence[str]]]

class InverseKinematicsResult:
    coordinates: TableResult  # rad or m (SI)
    rotational: list[bool]
    marker_errors: TableResult  # total_squared_error (m^2), marker_error_RMS, marker_error_max (m)
    marker_locations: Optional[TableResult]  # <marker>_tx/_ty/_tz in ground, m
    marker_names: list[str]
    iterations: list[int]
    warnings: list[str]

class ScaleResult:
    model: Model
    scaled_model: Model
    scaled_xml: str
    placed_model: Optional[Model]
    placed_xml: Optional[str]
    scale_factors: Optional[dict[str, tuple[float, float, float]]]
    measurements: Optional[dict[str, float]]
    static_pose: Optional[dict[str, float]]
    marker_squared_errors: Optional[dict[str, float]]
    written: list[Path]
    notes: list[str]

class ImuInverseKinematicsResult:
    coordinates: TableResult  # rad or m (SI), model order
    orientation_errors: TableResult  # rad
    sensor_names: list[str]
    written: list[Path]
    warnings: list[str]

def inverse_kinematics(model: Optional[ModelArg] = None, markers: Optional[MarkersArg] = None, setup: Optional[PathArg] = None, accuracy: Optional[float] = None, report_marker_locations: bool = False) -> InverseKinematicsResult: ...
def scale(setup: PathArg, model: Optional[PathArg] = None, out: Optional[PathArg] = None, write: bool = False, strict: bool = False) -> ScaleResult: ...
def imu_placer(setup: PathArg, model: Optional[PathArg] = None, output_model: Optional[PathArg] = None) -> dict[str, Any]: ...
def imu_inverse_kinematics(setup: PathArg, model: Optional[PathArg] = None, out: Optional[PathArg] = None, accuracy: Optional[float] = None) -> ImuInverseKinematicsResult: ...
def emg(emg: PathArg, channels: Optional[Names] = None, recipe: str = "seed001", band_pass: Optional[Tuple[float, float]] = None, band_pass_order: int = 2, no_band_pass: bool = False, low_pass: Optional[float] = None, low_pass_order: int = 2, remove_mean: bool = False, delay: float = 0.0, mvc: Optional[PathArg] = None, normalize: str = "peak", motion: Optional[PathArg] = None, map: Optional[PathArg] = None, model: Optional[PathArg] = None) -> TableResult: ...
def emg_comparison(envelopes: TableResult, activations: MotionArg, map: Optional[PathArg] = None, onset_threshold: float = 0.25) -> dict[str, Any]: ...

# Simulations (src/simulation.rs): the calls of `sinew forward`, `metabolics` and `hybrid`.
class HybridResult:
    states: TableResult  # <coord>/value, <coord>/speed
    activation: TableResult
    straps: TableResult  # <strap>_fx.._fz (N), _dx.._dz (m)
    controller_torques: TableResult  # N m
    status: list[str]
    steps: int
    evaluations: int

def forward(model: ModelArg, t_final: float, controls: Optional[PathArg] = None, initial_states: Optional[MotionArg] = None, t_initial: float = 0.0, accuracy: float = 1e-5, min_step: Optional[float] = None, accept_inaccurate_steps: bool = False, max_step: float = 1.0, max_steps: int = 20000, equilibrate: bool = True) -> TableResult: ...
def metabolics(model: ModelArg, states: MotionArg, controls: Optional[MotionArg] = None) -> TableResult: ...
def hybrid(model: ModelArg, motion: MotionArg, t_final: float, free: Sequence[str] = (), exo: Optional[PathArg] = None, t_initial: Optional[float] = None, accuracy: float = 1e-6, fixed_step: Optional[float] = None, exponent: float = 2.0, residual_weight: Optional[float] = None, reserves: Optional[str] = None, reserve_optimal_force: float = 1.0, external_loads: Optional[PathArg] = None, actuators: Sequence[PathArg] = (), ignore_extra_columns: bool = False, exo_bodies: Optional[PathArg] = None, muscle_type: Optional[str] = None) -> HybridResult: ...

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

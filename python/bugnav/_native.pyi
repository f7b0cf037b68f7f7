"""Type stubs of bugnav's native module (Rust, built by maturin). The public API is
``bugnav`` itself (``bugnav/__init__.py``, typed inline); these are what it calls."""

from os import PathLike
from pathlib import Path
from typing import Dict, List, Optional, Tuple, Union

import numpy

__version__: str
NOISE_AXES: List[str]
"""The noise axes of studies and of run()'s noise dict, in column order."""

class BugnavError(ValueError):
    """A bad input (a map, an algorithm name, a parameter, a study) or a failed run, with
    the one-line message the command would print."""

class Map:
    """A map: walls, start and target."""

    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str:
        """The file it was read from, or ``generated:SEED``."""
    @property
    def start(self) -> Tuple[float, float]: ...
    @property
    def target(self) -> Tuple[float, float]: ...
    @property
    def walls(self) -> int:
        """Number of walls (boxes and segments)."""
    def to_svg(self) -> str:
        """The map as an SVG picture."""
    def _repr_svg_(self) -> str: ...
    def to_toml(self) -> str:
        """The map in bugnav's TOML format."""
    def save(self, path: Union[str, PathLike[str]], resolution: float = 0.1) -> List[Path]:
        """Writes the map in the format its extension names; returns the files written."""

class Observation:
    """What a Python controller sees in one tick (SI units, radians). Rewritten every
    tick: copy what you keep."""

    tick: int
    ranges: numpy.ndarray
    """Range readings, m; ``inf`` where nothing is in range (24 rays, or the ring's N)."""
    ray_angles: numpy.ndarray
    """Each ray's direction in the robot's frame, rad."""
    target_range: float
    target_bearing: float
    target_dx: float
    target_dy: float
    x: float
    y: float
    heading: float
    beacon_intensity: float
    beacon_bearing: float

def load_map(path: str, flags: List[str]) -> Map: ...
def generate_map(seed: int, flags: List[str]) -> Map: ...
def run(
    map: Map,
    algorithm: str,
    seed: int,
    noise_json: str,
    time_limit: float,
    goal_radius: float,
    tick_rate: float,
    sensor: Optional[str],
    fn_model: str,
) -> Tuple[str, Dict[str, Union[bytes, List[str]]], str]: ...
def sweep(
    path: Optional[str],
    toml_text: Optional[str],
    base: str,
    out: str,
    jobs: Optional[int],
    trajectories: bool,
    force: bool,
) -> Tuple[int, int]: ...
def study_toml(json: str) -> str: ...
def report(dir: str, resamples: Optional[int], trajectories: bool) -> Path: ...
def algorithms() -> List[Tuple[str, str, str, Optional[int]]]: ...
def cli(argv: List[str]) -> int: ...

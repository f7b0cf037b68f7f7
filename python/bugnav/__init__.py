"""bugnav from Python: bug algorithms for robot navigation, simulated, seeded and swept
under noise, with the same simulator, noise models, studies and reports as the ``bugnav``
command (docs/python.md).

>>> import bugnav
>>> ep = bugnav.run(bugnav.load_map("examples/maps/one_wall.toml"), "bug2")
>>> ep.summary["outcome"]
'reached_goal'

Controllers can be written in Python: a class with ``step(self, obs) -> (v, omega)``
(metres per second and radians per second), passed to :func:`run` or :func:`sweep`, or
named ``py:module.path:ClassName`` in a study file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Union

from . import _controllers, _native
from ._native import BugnavError, Map, Observation, __version__

__all__ = [
    "BugnavError",
    "Episode",
    "Map",
    "Observation",
    "__version__",
    "algorithms",
    "controller_name",
    "generate_map",
    "load_map",
    "read_results",
    "report",
    "run",
    "sweep",
]

PathLike = Union[str, "os.PathLike[str]"]

#: load_map's options: `bugnav run`'s map-reading flags.
MAP_OPTIONS = (
    "resolution",
    "origin",
    "axes",
    "walls",
    "authors",
    "start",
    "target",
    "wall_thickness",
)

#: generate_map's options: `bugnav env generate`'s generator flags.
GENERATOR_OPTIONS = (
    "p_straight",
    "corridor_density",
    "door_probability",
    "room_split",
    "wall_thickness",
)

#: The keys of run()'s noise dict: the study file's noise axes (docs/study-file.md).
NOISE_KEYS: "tuple[str, ...]" = tuple(_native.NOISE_AXES)


def _flags(what: str, options: Mapping[str, Any], allowed: "tuple[str, ...]") -> List[str]:
    """Keyword options as the command's flags: ``wall_thickness=0.2`` is
    ``--wall-thickness 0.2``, ``origin=(1, 2)`` is ``--origin 1,2``, ``authors=True`` is
    ``--authors``."""
    flags: List[str] = []
    for key, value in options.items():
        if key not in allowed:
            raise BugnavError(
                f"{what}: unknown option '{key}'; the options are {', '.join(allowed)}"
            )
        flag = "--" + key.replace("_", "-")
        if isinstance(value, bool):
            if value:
                flags.append(flag)
        elif isinstance(value, (tuple, list)):
            flags.append(f"{flag}={','.join(str(v) for v in value)}")
        else:
            flags.append(f"{flag}={value}")
    return flags


def load_map(path: PathLike, **options: Any) -> Map:
    """Reads a map: bugnav TOML, ROS map_server YAML, PNG or PGM.

    ``options`` are the command's map-reading flags (``bugnav run --help``, "Reading
    maps"): ``resolution`` (m per pixel), ``origin`` ((x, y) of the lower-left corner),
    ``axes`` ("ros" or "rows-are-x"), ``walls`` ("black" or "white"), ``authors`` (the
    authors' map PNGs), ``start`` ((x, y) or (x, y, heading)), ``target`` ((x, y)) and
    ``wall_thickness`` (m).

    >>> m = load_map("examples/maps/one_wall.toml")
    >>> m.walls >= 1
    True
    """
    return _native.load_map(os.fspath(path), _flags("load_map", options, MAP_OPTIONS))


def generate_map(seed: int = 0, **options: Any) -> Map:
    """A procedural indoor environment of the paper's generator (the study's maps):
    the same seed gives the same map on any machine.

    ``options``: ``p_straight``, ``corridor_density``, ``door_probability``,
    ``room_split``, ``wall_thickness`` (``bugnav env generate --help``).

    >>> generate_map(3).name
    'generated environment, seed 3'
    """
    return _native.generate_map(seed, _flags("generate_map", options, GENERATOR_OPTIONS))


def controller_name(cls: type) -> str:
    """The name results give a Python controller class: ``py:module:ClassName`` (the
    ``algorithm`` column of runs.csv; a study file can name it so when the module is
    importable)."""
    return _controllers.name_of(cls)


def _algorithm_name(algorithm: Any) -> str:
    if isinstance(algorithm, str):
        return algorithm
    return _controllers.register(algorithm)


def _frame(columns: Dict[str, Any]) -> Any:
    try:
        import pandas
    except ImportError:
        return columns
    return pandas.DataFrame(columns)


class Episode:
    """One simulated run: :attr:`summary` (the fields of ``bugnav run``'s summary.json) and
    :attr:`trajectory` (one row a control tick, the columns of trajectory.csv, the rays
    ``ray_0``... included, NaN where nothing was read: a pandas DataFrame, or a dict of
    numpy arrays without pandas)."""

    def __init__(self, summary: Dict[str, Any], trajectory: Any, map: Map, svg: str) -> None:
        self.summary = summary
        self.trajectory = trajectory
        self.map = map
        self._svg = svg

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"Episode({s['algorithm']} in {s['map_name']}: {s['outcome']} after "
            f"{s['time_s']:.1f} s, path {s['path_length_m']:.2f} m)"
        )

    def to_svg(self) -> str:
        """The picture ``bugnav run`` writes as run.svg: the map, the true and estimated
        trajectories, and the hit, leave and reversal points."""
        return self._svg

    def _repr_svg_(self) -> str:
        return self.to_svg()


def run(
    map: Union[Map, PathLike],
    algorithm: Any,
    seed: int = 0,
    noise: Optional[Mapping[str, float]] = None,
    time_limit: float = 300.0,
    goal_radius: float = 1.0,
    tick_rate: float = 10.0,
    sensor: Optional[str] = None,
    fn_model: str = "per-segment",
) -> Episode:
    """Simulates one episode, exactly as ``bugnav run`` does for the same seed.

    ``algorithm`` is a name (``bugnav.algorithms()`` lists them, or ``py:module:Class``)
    or a controller class. ``noise`` takes the study file's noise keys
    (``odometry_sigma``, ``velocity_sigma``, ``heading_rate_sigma``, ``false_positive``,
    ``false_negative``, ``distance_sigma``, ``range_sigma``, ``range_dropout``).
    ``sensor`` is "wedge", "omni" or "omni:N" (default: the algorithm's own robot).

    >>> ep = run("examples/maps/one_wall.toml", "com", seed=1, noise={"odometry_sigma": 0.05})
    >>> ep.summary["seed"]
    1
    """
    import numpy

    if not isinstance(map, Map):
        map = load_map(map)
    summary_json, cols, svg = _native.run(
        map,
        _algorithm_name(algorithm),
        int(seed),
        json.dumps(dict(noise or {})),
        float(time_limit),
        float(goal_radius),
        float(tick_rate),
        sensor,
        fn_model,
    )
    columns: Dict[str, Any] = {}
    for name, col in cols.items():
        if isinstance(col, bytes):
            dtype = "<i8" if name in ("tick", "blocked") else "<f8"
            columns[name] = numpy.frombuffer(col, dtype=dtype).astype(dtype[1:], copy=True)
        else:
            columns[name] = numpy.array(col, dtype=object)
    return Episode(json.loads(summary_json), _frame(columns), map, svg)


def _study_names(study: Mapping[str, Any]) -> Dict[str, Any]:
    """The study dict with controller classes replaced by their names."""
    out = dict(study)
    experiments = []
    for e in out.get("experiment", []):
        e = dict(e)
        if "algorithms" in e:
            e["algorithms"] = [_algorithm_name(a) for a in e["algorithms"]]
        experiments.append(e)
    if "experiment" in out:
        out["experiment"] = experiments
    return out


def read_results(out: PathLike, frame: str = "pandas") -> Any:
    """The runs of a results folder as a DataFrame: runs.parquet read with pandas (and
    pyarrow) or polars, so the columns and types are the file's (docs/results.md)."""
    path = Path(out) / "runs.parquet"
    if frame == "pandas":
        try:
            import pandas
        except ImportError as e:
            raise ImportError(
                "bugnav.sweep returns a pandas DataFrame: pip install pandas pyarrow "
                "(or pass frame='polars')"
            ) from e
        return pandas.read_parquet(path)
    if frame == "polars":
        import polars

        return polars.read_parquet(path)
    raise BugnavError(f"frame: '{frame}' is not pandas or polars")


def sweep(
    study: Union[PathLike, Mapping[str, Any]],
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    trajectories: bool = False,
    force: bool = False,
    frame: str = "pandas",
) -> Any:
    """Runs a study and returns its runs as a DataFrame (the columns and types of
    runs.parquet, docs/results.md).

    ``study`` is a study file or a dict of the same schema (docs/study-file.md), whose
    ``algorithms`` lists may hold controller classes. ``out`` is the results folder
    (default: a new temporary folder, in the frame's ``attrs["out"]`` with pandas).
    ``jobs`` worker threads (default: all cores); results do not depend on it. A folder
    holding this study's complete results is refused unless ``force``; an interrupted one
    is resumed.
    """
    if frame not in ("pandas", "polars"):
        raise BugnavError(f"frame: '{frame}' is not pandas or polars")
    # The frame's library is needed at the end: better to know before the sweep runs.
    __import__(frame)
    if out is None:
        out = tempfile.mkdtemp(prefix="bugnav-sweep-")
    if isinstance(study, Mapping):
        text = _native.study_toml(json.dumps(_study_names(study)))
        _native.sweep(None, text, os.getcwd(), os.fspath(out), jobs, trajectories, force)
    else:
        _native.sweep(os.fspath(study), None, "", os.fspath(out), jobs, trajectories, force)
    df = read_results(out, frame)
    if frame == "pandas":
        df.attrs["out"] = os.fspath(out)
    return df


def report(dir: PathLike, resamples: Optional[int] = None, trajectories: bool = True) -> Path:
    """Writes ``dir/report/index.html``, the statistics and figures of a results folder
    (as ``bugnav report``), and returns its path. ``resamples``: bootstrap resamples per
    test (default: the command's); ``trajectories``: draw the trajectory figures (they
    re-run a few episodes)."""
    return Path(_native.report(os.fspath(dir), resamples, bool(trajectories)))


def algorithms() -> List[Dict[str, Any]]:
    """The built-in behaviours: name, summary, default sensor and state size (bytes).

    >>> "alg2" in [a["name"] for a in algorithms()]
    True
    """
    return [
        {"name": n, "summary": s, "sensor": sensor, "state_bytes": b}
        for n, s, sensor, b in _native.algorithms()
    ]

"""pytest fixtures: the repository's paths, and the test controllers' folder on sys.path
(study files name them as ``py:controllers:ClassName``)."""

import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def maps(repo: Path) -> Path:
    return repo / "examples" / "maps"


@pytest.fixture
def env_with_controllers():
    """The environment for a `python -m bugnav` subprocess that imports the test
    controllers."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env.get("PYTHONPATH", "")])
    return env

"""Python controllers: the classes bugnav runs by name (docs/python.md).

A controller is a class with ``step(self, obs) -> (v, omega)``. bugnav names it
``py:module.path:ClassName``; a class object handed to :func:`bugnav.run` or
:func:`bugnav.sweep` is registered under that name, and a name found in a study file is
imported. The native module calls :func:`describe` once per name and
:func:`instantiate` once per episode.
"""

from __future__ import annotations

import importlib
from typing import Any, Dict

PREFIX = "py:"
ROBOTS = ("any", "wedge", "omni")

_registry: Dict[str, type] = {}


def name_of(cls: type) -> str:
    """The name bugnav gives a controller class: ``py:module:QualifiedName``."""
    return f"{PREFIX}{cls.__module__}:{cls.__qualname__}"


def register(cls: type) -> str:
    """Registers a controller class under :func:`name_of` and returns the name."""
    if not isinstance(cls, type):
        raise TypeError(f"a controller must be a class, not {type(cls).__name__}")
    if not callable(getattr(cls, "step", None)):
        raise TypeError(f"{cls.__qualname__} has no step(self, obs) method")
    name = name_of(cls)
    _registry[name] = cls
    return name


def _load(name: str) -> type:
    cls = _registry.get(name)
    if cls is not None:
        return cls
    spec = name[len(PREFIX):] if name.startswith(PREFIX) else name
    module_name, sep, qualname = spec.partition(":")
    if not sep or not module_name or not qualname:
        raise ValueError(
            f"'{name}' is not a Python controller name: write py:module.path:ClassName"
        )
    module = importlib.import_module(module_name)
    obj: Any = module
    for part in qualname.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            raise ValueError(f"'{name}': module {module_name} has no {qualname}")
    register(obj)
    _registry[name] = obj
    return obj


def describe(name: str) -> "tuple[str, str]":
    """(summary, robot) of the controller ``name``: the first line of its docstring, and
    its ``robot`` attribute (``"any"``, the default; ``"wedge"`` or ``"omni"``)."""
    cls = _load(name)
    doc = (cls.__doc__ or "").strip().splitlines()
    summary = doc[0] if doc else f"Python controller {cls.__qualname__}"
    robot = getattr(cls, "robot", "any")
    if robot not in ROBOTS:
        raise ValueError(f"{name}: robot = {robot!r}; use one of {', '.join(ROBOTS)}")
    return summary, robot


def instantiate(name: str, seed: int) -> Any:
    """A fresh controller for one episode, given ``rng`` (a numpy Generator) and ``seed``
    from the episode's controller seed."""
    import numpy

    obj = _load(name)()
    obj.seed = seed
    obj.rng = numpy.random.default_rng(seed)
    return obj

"""The interface between the runtime and a simulator (see docs/backend.md).

A backend owns one simulated world. The runtime resets it, asks it for observables while
evaluating condition checks, and asks it to run primitives when action nodes tick. Nothing
else crosses this boundary, so adding a simulator means writing one class.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Protocol, runtime_checkable

import numpy as np


class BackendConfigError(ValueError):
    """The tree's env/objects section asks for something this backend does not have.

    `key` names the offending setting (e.g. "env.name", "env.lift_heigth", "objects.cube"),
    or `node` the id of the offending tree node, so the caller can point at it.
    """

    def __init__(self, message: str, key: str | None = None, node: str | None = None):
        super().__init__(message)
        self.key = key
        self.node = node


@dataclass
class PrimitiveResult:
    """What one primitive call did."""

    steps: int
    rewards: list[float] = field(default_factory=list)
    completed: bool = False
    target: np.ndarray | None = None
    fault: str | None = None
    preempted: bool = False  # ended early because `stop()` held after a step


@runtime_checkable
class Backend(Protocol):
    name: str
    observables: Mapping[str, int]
    primitives: Mapping[str, tuple[str, ...]]

    def reset(self, seed: int) -> None: ...

    def observe(self, name: str, *args): ...

    def run_primitive(self, name: str, inputs: dict, max_steps: int,
                      stop: Callable[[], bool] | None = None) -> PrimitiveResult:
        """Run one primitive call of at most `max_steps` atomic steps. After each step the
        call ends early (`preempted`) when `stop()` holds."""
        ...

    def primitive_done(self, name: str, inputs: dict, calls: int) -> bool: ...

    def success(self) -> bool: ...

    def close(self) -> None: ...


def check_config(name: str, env: dict, objects: dict) -> None:
    """Validate a tree's env and objects blocks for the backend `name` without starting it
    (what `bebop compile` and `bebop check` do). Raises BackendConfigError. A backend this
    package does not know is left alone (the runtime reports it when it binds the tree)."""
    if name == "robosuite":
        from bebop_dsl.runtime.backends.robosuite.config import check_config as check_robosuite

        check_robosuite(env, objects)
    elif name == "toy":
        from bebop_dsl.runtime.backends.toy import ToyBackend

        ToyBackend(env, objects)  # pure numpy: constructing it is the check


def backend_class(name: str) -> type:
    """The class of the backend a tree names, imported lazily (robosuite is slow to import).
    Its `name`, `observables` and `primitives` are class attributes: enough to check a tree
    without starting the backend."""
    if name == "robosuite":
        from bebop_dsl.runtime.backends.robosuite import RobosuiteBackend

        return RobosuiteBackend
    if name == "toy":
        from bebop_dsl.runtime.backends.toy import ToyBackend

        return ToyBackend
    raise BackendConfigError(f"unknown backend {name!r} (known: robosuite, toy)", "backend")


def make_backend(name: str, env: dict, objects: dict, render: bool = False) -> Backend:
    """Create the backend a tree names.

    `render=True` asks for offscreen rendering (videos); backends that cannot render refuse it.
    """
    cls = backend_class(name)
    if not render:
        return cls(env, objects)
    if name != "robosuite":
        raise BackendConfigError(f"the {name} backend cannot render videos", "backend")
    return cls(env, objects, render=True)

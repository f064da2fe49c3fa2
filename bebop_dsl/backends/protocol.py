"""The contract between the runtime and a simulator (docs/backend.md).

A backend owns one simulated world. The runtime resets it, asks it for observables while it
evaluates condition checks, and asks it to run primitives when action nodes tick. Nothing
else crosses this boundary, so adding a simulator means writing one class and registering
it (:mod:`bebop_dsl.backends.registry`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, ClassVar, Mapping, Protocol, runtime_checkable

from bebop_dsl.motion.result import PrimitiveResult


class BackendConfigError(ValueError):
    """A tree asks for something its backend does not have.

    Attributes
    ----------
    key : str or None
        The offending setting, e.g. ``"env.name"``, ``"env.lift_heigth"``, ``"objects.cube"``
        or ``"backend"``, so that the caller can point at its line.
    node : str or None
        The id of the offending tree node, when the problem is a node's.
    """

    def __init__(self, message: str, key: str | None = None, node: str | None = None):
        super().__init__(message)
        self.key = key
        self.node = node


@runtime_checkable
class Backend(Protocol):
    """What the runtime needs of a simulator.

    ``name``, ``observables`` (name -> number of arguments) and ``primitives`` (name -> input
    names) are class attributes, so a tree can be checked against a backend class without
    starting it.
    """

    name: ClassVar[str]
    observables: ClassVar[Mapping[str, int]]
    primitives: ClassVar[Mapping[str, tuple[str, ...]]]

    def reset(self, seed: int) -> None:
        """Start an episode that is a pure function of ``seed`` and the calls that follow."""
        ...

    def observe(self, name: str, *args):
        """The value of an observable (a vec3 as a numpy array, a float or a bool)."""
        ...

    def run_primitive(self, name: str, inputs: dict, max_steps: int,
                      stop: Callable[[], bool] | None = None) -> PrimitiveResult:
        """Run one primitive call of at most ``max_steps`` atomic steps. After each step the
        call ends early (``preempted``) when ``stop()`` holds."""
        ...

    def primitive_done(self, name: str, inputs: dict, calls: int) -> bool:
        """Whether the primitive's own end condition holds now, after ``calls`` calls."""
        ...

    def success(self) -> bool:
        """The environment's own success test of its built-in task."""
        ...

    def close(self) -> None:
        """Release the simulator."""
        ...


@dataclass(frozen=True)
class BackendSpec:
    """How to check settings for, and load, one backend.

    Parameters
    ----------
    name : str
        What a domain's ``backend NAME`` line (and a tree's ``backend`` key) says.
    check_config : callable
        ``check_config(env, objects)`` raises :class:`BackendConfigError` for an env setting or
        object binding the backend does not have. It must not start a simulator.
    load : callable
        ``load()`` returns the backend class; ``cls(env, objects)`` starts one world.
    can_render : bool
        Whether ``cls(env, objects, render=True)`` records offscreen frames (videos).
    workspace : callable or None
        ``workspace(env)``: the ((lo x, y, z), (hi x, y, z)) box reach targets are clipped into,
        for the compiler's reachability warnings; None when the backend has no such box.
    scene_facts : callable or None
        ``scene_facts(env, objects)``: what the backend knows of the scene before any episode,
        as plain data, for the compiler's feasibility warnings: ``{"reach": box or None,
        "observables": [{"call": NAME, "args": [object, ...], "low": x, "high": x, "what":
        TEXT}, ...]}``, the box the hand can be moved in and the values some observables of
        the task's objects can take (``low``/``high`` numbers, or vec3 lists), ``what`` saying
        where each comes from. None: the backend knows nothing of the kind.
    """

    name: str
    check_config: Callable[[dict, dict], None]
    load: Callable[[], type]
    can_render: bool = False
    workspace: Callable[[dict], tuple] | None = None
    scene_facts: Callable[[dict, dict], dict] | None = None


@dataclass(frozen=True)
class EntityInfo:
    """One entity as `bebop inspect` lists it (every backend's scene description)."""
    name: str
    kind: str          # object, part, fixture, marker, site (discovered) or entity/fixture (an adapter's)
    tags: tuple[str, ...]
    symmetry: int
    note: str

"""What this installation can run on robosuite, and what one scene holds (``bebop envs``, ``bebop inspect``).

Plain data for the command line: the environments (with their own adapter or the generic
one), the robots and their grippers, and for one scene its entities with their tags and
symmetries, its table and workspace boxes, its default settings and a goal-file skeleton.
Only :func:`describe` loads the simulator.
"""
from __future__ import annotations

from dataclasses import dataclass

from bebop_dsl.backends.protocol import BackendConfigError, EntityInfo
from bebop_dsl.backends.robosuite.adapters import known_adapters
from bebop_dsl.backends.robosuite.config import find_adapter, generic_env_names, parse_env
from bebop_dsl.backends.robosuite.constants import ROBOTS

SYMMETRY_WORDS = {0: "round", 1: "none", 2: "half turn", 4: "quarter turn"}


def environments() -> list[tuple[str, str]]:
    """(name, how it runs) for every environment: ``adapter`` (its own file) or ``generic``.

    A generic name is listed when this robosuite registers it.
    """
    listed = [(name, "adapter") for name in known_adapters()]
    try:
        from robosuite.environments.base import REGISTERED_ENVS
    except ImportError:  # no robosuite: only the adapters are known, none can run
        return listed
    return listed + [(name, "generic") for name in generic_env_names() if name in REGISTERED_ENVS]


def robots() -> list[tuple[str, str, tuple[str, ...]]]:
    """(robot, its default gripper, the grippers it may be given)."""
    return [(name, r.default_gripper, r.grippers) for name, r in ROBOTS.items()]


@dataclass(frozen=True)
class SceneInfo:
    name: str
    robot: str
    gripper: str
    generic: bool
    entities: list
    table: tuple
    workspace: tuple
    settings: dict     # the default env settings a goal file may override


def _round(values, digits=3):
    return tuple(round(float(v), digits) + 0.0 for v in values)


def describe(name: str, robot: str = "Panda") -> SceneInfo:
    """Load the scene with `robot` and describe it.

    Raises
    ------
    BackendConfigError
        For an unknown environment or robot (the message has a did-you-mean and the list).
    """
    from bebop_dsl.backends.robosuite.adapters.generic import GenericAdapter, discover
    from bebop_dsl.backends.robosuite.make import make_env

    find_adapter(name, robot)  # the unknown-name errors before anything is loaded
    settings = parse_env({"name": name, "robot": robot})
    adapter_cls = settings.adapter
    generic = issubclass(adapter_cls, GenericAdapter)
    holdable = set()
    if generic:
        scene = adapter_cls.scene
    else:
        adapter = adapter_cls(settings)
        env = make_env(adapter)
        try:
            env.reset()
            scene = discover(env, name, robot)
            holdable = {key for key, refs in adapter.locate(env).items() if refs.geoms is not None}
        finally:
            env.close()
    entities = []
    for key, entity in adapter_cls.entities.items():
        if generic:
            item = scene.entities[key]
            entities.append(EntityInfo(key, item.kind, item.tags, entity.symmetry, item.note))
        else:
            kind = "fixture" if entity.fixture else "entity"
            graspable = key in holdable and (entity.hooked or not entity.fixture)
            tags = ("graspable",) if graspable else ()
            entities.append(EntityInfo(key, kind, tags, entity.symmetry, "from the adapter"))
    d = settings
    defaults = {
        "origin": _round(d.origin), "bounds": (_round(d.bounds[0]), _round(d.bounds[1])),
        "grasp_bounds": (_round(d.grasp_bounds[0]), _round(d.grasp_bounds[1])),
        "push_bounds": (_round(d.push_bounds[0]), _round(d.push_bounds[1])),
        "lift_height": round(float(d.lift_height), 3), "controller": d.controller, "horizon": d.horizon,
    }
    gripper = ROBOTS[robot].default_gripper if d.gripper.robosuite_name else "the environment's own"
    return SceneInfo(name=name, robot=robot, gripper=gripper, generic=generic, entities=entities,
                     table=(_round(scene.table[0]), _round(scene.table[1])),
                     workspace=(_round(scene.workspace[0]), _round(scene.workspace[1])), settings=defaults)


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def skeleton(info: SceneInfo) -> str:
    """A goal file to start from: the env block, an object per graspable entity, the others as
    comments, and a goal that compiles (lift the first object 10 cm)."""
    task = "".join("_" + c.lower() if c.isupper() else c for c in info.name).strip("_")
    robot = "" if info.robot == "Panda" else f', robot: "{info.robot}"'
    lines = [f"# A start for a task on robosuite's {info.name} (bebop inspect {info.name}).",
             f"task {task}", "domain manipulation", "",
             f"env {info.name} {{ horizon: {info.settings['horizon']}, origin: {_vec(info.settings['origin'])}{robot} }}",
             ""]
    graspable = [e for e in info.entities if "graspable" in e.tags and e.kind in ("object", "entity")]
    for e in info.entities:
        declared = f"object {e.name} = {e.name}" + "".join(" " + t for t in e.tags)
        lines.append(declared if e in graspable else "# " + declared)
    lines.append("")
    if graspable:
        lines.append(f"goal at({graspable[0].name}, none, (0, 0, 0.1))")
    else:
        lines.append("# goal ...   (no graspable object: see docs/language.md for the conditions)")
    return "\n".join(lines) + "\n"


__all__ = ["BackendConfigError", "EntityInfo", "SceneInfo", "describe", "environments", "robots", "skeleton"]

"""What this installation can run on the gymnasium backend, and what one task's scene holds
(``bebop envs``, ``bebop inspect``): plain data for the command line. Only :func:`describe`
makes an environment."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bebop_dsl.backends.gymnasium import suites
from bebop_dsl.backends.gymnasium.config import parse_env, presets_or_error
from bebop_dsl.backends.gymnasium.scenes import load_scene, workspace
from bebop_dsl.backends.protocol import EntityInfo


@dataclass(frozen=True)
class SuiteInfo:
    name: str
    doc: str
    tasks: tuple[str, ...]   # empty when the suite's package is not installed
    missing: str | None      # why the tasks are not listed (the install command)


@dataclass(frozen=True)
class TaskInfo:
    suite: str
    task: str
    entities: list
    table_top: float
    hand_start: tuple
    settings: dict  # the defaults an env block may override


def suite_list() -> list[SuiteInfo]:
    """Every suite with a preset, and its tasks when its package is installed."""
    found = []
    for name, preset in sorted(presets_or_error().items()):
        try:
            tasks, missing = tuple(suites.task_names(preset)), None
        except suites.SuiteUnavailable as exc:
            tasks, missing = (), str(exc)
        found.append(SuiteInfo(name, preset.get("doc", ""), tasks, missing))
    return found


def _round(values, digits=3):
    return tuple(round(float(v), digits) + 0.0 for v in values)


def describe(suite: str, task: str) -> TaskInfo:
    """Load one task's scene and describe it (BackendConfigError for an unknown suite or task)."""
    settings = parse_env({"name": suite, "task": task})
    scene = load_scene(settings)
    lines = []
    for name, found in scene.entities.items():
        tags = found.tags
        if found.joint is not None and "jointed" not in tags and not found.read == "goal":
            tags = (*tags, "jointed")
        if found.kind == "object" and "graspable" not in tags:
            tags = (*tags, "graspable")
        if not scene.has_fingers and "graspable" in tags:  # nothing can be held: it can be pushed
            tags = tuple("pushable" if t == "graspable" else t for t in tags)
        lines.append(EntityInfo(name, found.kind, tags, found.entity.symmetry, found.note))
    space = workspace(settings, scene)
    settings_out = {"horizon": settings.horizon, "origin": _round(space.origin),
                    "bounds": (_round(space.bounds[0]), _round(space.bounds[1])),
                    "lift_height": round(space.lift_height, 3), "control_freq": settings["control_freq"]}
    return TaskInfo(suite, task, lines, round(scene.table_top, 3), _round(scene.hand_start), settings_out)


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def skeleton(info: TaskInfo) -> str:
    """A goal file to start from: the env block, the objects, and a goal that compiles (the
    first graspable object, or else the task point on its joint, at the suite's goal)."""
    ident = "".join(c if c.isalnum() else "_" for c in f"{info.suite}_{info.task}".lower())
    lines = [f"# A start for a task on {info.suite}'s {info.task} (bebop inspect {info.suite} --task {info.task}).",
             f"task {ident}", "domain manipulation", "backend gymnasium", "",
             f"env {info.suite} {{ task: \"{info.task}\", horizon: {info.settings['horizon']}, "
             f"origin: {_vec(info.settings['origin'])} }}", ""]
    movers = [e for e in info.entities if {"graspable", "jointed", "pushable"} & set(e.tags)]
    first = next((e for e in info.entities if e.name == "object_point" and e.tags), None) or (movers[0] if movers else None)
    for e in info.entities:
        name = "target" if e.name == "goal" else e.name  # `goal` starts a goal line
        line = f"object {name} = {e.name}" + "".join(" " + t for t in e.tags)
        lines.append(line if e is first or e.name == "goal" else "# " + line)
    lines.append("")
    if first is not None and any(e.name == "goal" for e in info.entities):
        lines.append(f"goal at({first.name}, target, (0, 0, 0))")
    else:
        lines.append("# goal ...   (see docs/language.md for the conditions)")
    lines.append("success env")
    return "\n".join(lines) + "\n"

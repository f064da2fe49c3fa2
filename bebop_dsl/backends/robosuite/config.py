"""Per-environment settings for the robosuite backend, and validation of a tree's `env` block.

Every number here is MAPLE's (see /work/shared/MAPLE-ENVS.md §0), translated to robosuite
1.5.2 where the table moved: robosuite 1.5's Lift and Stack hard-code the table top centre at
world (0, 0, 0.8), whereas MAPLE's fork put it at x = -0.075, so their MAPLE boxes are shifted
by +0.075 in x. Door and PickPlaceCan keep MAPLE's world numbers (their scene does not depend
on `table_offset`), and NutAssemblyRound, Wipe, Cleanup and PegInHole are built with MAPLE's
`table_offset` so the numbers apply unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bebop_dsl.backends.protocol import BackendConfigError

ENV_KEYS = (
    "name", "horizon", "control_freq", "origin", "bounds", "grasp_bounds", "push_bounds",
    "lift_height", "carry_height", "controller", "reward_scale", "table_offset",
)
CONTROLLERS = ("OSC_POSITION_YAW", "OSC_POSITION")

# MAPLE's default boxes, in MAPLE world coordinates (table at x = -0.075).
_MAPLE_BOUNDS = ((-0.30, -0.30, 0.80), (0.15, 0.30, 0.95))
_MAPLE_GRASP_BOUNDS = ((-0.30, -0.30, 0.80), (0.15, 0.30, 0.85))
_MAPLE_POSITION_LIMITS = ((-0.30, -0.30, 0.75), (0.15, 0.30, 1.15))
_MAPLE_TABLE_OFFSET = (-0.075, 0.0, 0.8)


@dataclass(frozen=True)
class EnvDefaults:
    """What a task gets when its tree leaves a setting out."""

    robosuite_name: str
    controller: str
    origin: tuple
    bounds: tuple
    grasp_bounds: tuple
    push_bounds: tuple
    position_limits: tuple  # the controller goal is clipped to this box (MAPLE position_limits)
    lift_height: float
    horizon: int = 150
    table_offset: tuple | None = None  # None: the env takes no table_offset argument
    extra_kwargs: dict = field(default_factory=dict)
    entities: tuple = ()
    # MAPLE's Door uses reach_osc instead of reach: straight to the goal, no lift/hover stages
    # (a gripper holding the handle cannot rise to lift height first).
    direct_reach: bool = False


def _shift(box, dx):
    return tuple(tuple(v + d for v, d in zip(corner, (dx, 0.0, 0.0))) for corner in box)


ENV_DEFAULTS: dict[str, EnvDefaults] = {
    "Lift": EnvDefaults(
        "Lift", "OSC_POSITION_YAW", (0.0, 0.0, 0.8), _shift(_MAPLE_BOUNDS, 0.075),
        _shift(_MAPLE_GRASP_BOUNDS, 0.075), _shift(_MAPLE_GRASP_BOUNDS, 0.075),
        _shift(_MAPLE_POSITION_LIMITS, 0.075), 0.95, entities=("cube",)),
    "Door": EnvDefaults(
        "Door", "OSC_POSITION", (-0.075, 0.0, 0.8),
        ((-0.25, -0.25, 0.90), (0.05, 0.05, 1.20)), ((-0.25, -0.25, 0.90), (0.05, 0.05, 1.20)),
        ((-0.25, -0.25, 0.90), (0.05, 0.05, 1.20)), ((-0.25, -0.25, 0.90), (0.05, 0.05, 1.20)),
        1.15, entities=("door", "handle"), direct_reach=True),
    "PickPlaceCan": EnvDefaults(
        "MaplePickPlaceCan", "OSC_POSITION_YAW", (-0.075, 0.0, 0.8),
        ((-0.15, -0.50, 0.82), (0.15, 0.50, 1.02)), ((-0.15, -0.50, 0.82), (0.15, 0.50, 0.88)),
        ((-0.15, -0.50, 0.82), (0.15, 0.50, 0.88)), ((-0.15, -0.50, 0.75), (0.15, 0.50, 1.15)),
        1.0, extra_kwargs={"bin1_pos": (0.0, -0.25, 0.8), "bin2_pos": (0.0, 0.28, 0.8)},
        entities=("can",)),
    "Wipe": EnvDefaults(
        "MapleWipe", "OSC_POSITION", (0.05, 0.0, 0.8),
        ((-0.10, -0.30, 0.75), (0.20, 0.30, 1.00)), ((-0.10, -0.30, 0.80), (0.20, 0.30, 0.85)),
        ((-0.10, -0.30, 0.80), (0.20, 0.30, 0.85)), ((-0.10, -0.30, 0.75), (0.20, 0.30, 1.00)),
        0.95, horizon=300, table_offset=(0.05, 0.0, 0.8), entities=("centroid",)),
    "Stack": EnvDefaults(
        "MapleStack", "OSC_POSITION_YAW", (0.0, 0.0, 0.8), _shift(_MAPLE_BOUNDS, 0.075),
        _shift(_MAPLE_GRASP_BOUNDS, 0.075), _shift(_MAPLE_GRASP_BOUNDS, 0.075),
        _shift(_MAPLE_POSITION_LIMITS, 0.075), 0.95, entities=("cubeA", "cubeB")),
    "NutAssemblyRound": EnvDefaults(
        "NutAssemblyRound", "OSC_POSITION_YAW", _MAPLE_TABLE_OFFSET, _MAPLE_BOUNDS,
        _MAPLE_GRASP_BOUNDS, _MAPLE_GRASP_BOUNDS, _MAPLE_POSITION_LIMITS, 0.95,
        table_offset=_MAPLE_TABLE_OFFSET, entities=("round_nut", "round_peg")),
    "Cleanup": EnvDefaults(
        "Cleanup", "OSC_POSITION_YAW", _MAPLE_TABLE_OFFSET, _MAPLE_BOUNDS,
        _MAPLE_GRASP_BOUNDS, _MAPLE_GRASP_BOUNDS, _MAPLE_POSITION_LIMITS, 0.95,
        table_offset=_MAPLE_TABLE_OFFSET, entities=("spam", "jello", "bin")),
    "PegInHole": EnvDefaults(
        "PegInHole", "OSC_POSITION_YAW", (-0.075, -0.15, 0.8), _MAPLE_BOUNDS,
        _MAPLE_GRASP_BOUNDS, _MAPLE_GRASP_BOUNDS, ((-0.30, -0.30, 0.75), (0.15, 0.30, 1.00)),
        0.95, table_offset=_MAPLE_TABLE_OFFSET, entities=("peg", "peg_tip", "hole")),
}


@dataclass(frozen=True)
class BackendSettings:
    """A validated `env` block with every default filled in (numpy arrays, world metres)."""

    name: str
    horizon: int
    control_freq: float
    origin: np.ndarray
    bounds: np.ndarray        # (2, 3): reach (and atomic) targets are clipped into it
    grasp_bounds: np.ndarray  # (2, 3): grasp targets
    push_bounds: np.ndarray   # (2, 3): push / push_to start and end points
    position_limits: np.ndarray  # (2, 3): controller goal clip
    lift_height: float
    carry_height: float  # a reach moves a held object's centre at this height (lift_height unless set)
    controller: str
    reward_scale: float
    table_offset: np.ndarray | None
    defaults: EnvDefaults


def _vec3(value, key):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise BackendConfigError(f"{key} must be a vec3 of numbers, got {value!r}", key) from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise BackendConfigError(f"{key} must be a finite vec3, got {value!r}", key)
    return arr


def _box(value, key):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise BackendConfigError(f"{key} must be [[lo x,y,z],[hi x,y,z]], got {value!r}", key) from None
    if arr.shape != (2, 3) or not np.all(np.isfinite(arr)) or np.any(arr[0] > arr[1]):
        raise BackendConfigError(f"{key} must be [[lo x,y,z],[hi x,y,z]] with lo <= hi, got {value!r}", key)
    return arr


def _positive(value, key, kind=float):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise BackendConfigError(f"{key} must be a positive number, got {value!r}", key)
    if kind is int and int(value) != value:
        raise BackendConfigError(f"{key} must be an integer, got {value!r}", key)
    return kind(value)


def _number(value, key):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BackendConfigError(f"{key} must be a number, got {value!r}", key)
    return float(value)


def parse_env(env: dict) -> BackendSettings:
    """Validate a tree's `env` block and fill in MAPLE defaults.

    Raises BackendConfigError(message, "env.<key>") for an unknown key, an unknown env name or a
    malformed value, so the caller can point at the offending line of the task file.
    """
    if not isinstance(env, dict):
        raise BackendConfigError("env must be a mapping", "env")
    for key in env:
        if key not in ENV_KEYS:
            raise BackendConfigError(
                f"unknown robosuite env setting {key!r} (known: {', '.join(ENV_KEYS)})", f"env.{key}")
    name = env.get("name")
    if name not in ENV_DEFAULTS:
        raise BackendConfigError(
            f"unknown robosuite environment {name!r} (known: {', '.join(ENV_DEFAULTS)})", "env.name")
    d = ENV_DEFAULTS[name]
    controller = env.get("controller", d.controller)
    if controller not in CONTROLLERS:
        raise BackendConfigError(
            f"env.controller must be one of {CONTROLLERS}, got {controller!r}", "env.controller")
    if "table_offset" in env and d.table_offset is None:
        raise BackendConfigError(
            f"{name} on robosuite 1.5.2 takes no table_offset (its table is fixed)", "env.table_offset")
    bounds = _box(env.get("bounds", d.bounds), "env.bounds")
    lift_height = _number(env.get("lift_height", d.lift_height), "env.lift_height")
    carry_height = _number(env.get("carry_height", lift_height), "env.carry_height")
    return BackendSettings(
        name=name,
        horizon=_positive(env.get("horizon", d.horizon), "env.horizon", int),
        control_freq=_positive(env.get("control_freq", 10), "env.control_freq"),
        origin=_vec3(env.get("origin", d.origin), "env.origin"),
        bounds=bounds,
        grasp_bounds=_box(env["grasp_bounds"], "env.grasp_bounds") if "grasp_bounds" in env
        else (bounds if "bounds" in env else np.asarray(d.grasp_bounds, float)),
        push_bounds=_box(env["push_bounds"], "env.push_bounds") if "push_bounds" in env
        else (bounds if "bounds" in env else np.asarray(d.push_bounds, float)),
        position_limits=np.asarray(d.position_limits, float),
        lift_height=lift_height,
        carry_height=carry_height,
        controller=controller,
        reward_scale=_positive(env.get("reward_scale", 5.0), "env.reward_scale"),
        table_offset=(_vec3(env["table_offset"], "env.table_offset") if "table_offset" in env
                      else (None if d.table_offset is None else np.asarray(d.table_offset, float))),
        defaults=d,
    )


def parse_objects(objects: dict, settings: BackendSettings) -> dict[str, str]:
    """Validate a tree's `objects` block: task object name -> the environment entity it binds.

    Raises BackendConfigError(message, "objects.<name>") for a binding the environment lacks.
    """
    if not isinstance(objects, dict):
        raise BackendConfigError("objects must be a mapping", "objects")
    known = settings.defaults.entities
    bindings = {}
    for task_name, spec in objects.items():
        key = f"objects.{task_name}"
        if task_name == "none":
            raise BackendConfigError("'none' is the task origin and cannot be bound", key)
        binding = spec.get("binding") if isinstance(spec, dict) else None
        if binding not in known:
            raise BackendConfigError(
                f"{settings.name} has no entity {binding!r} for object {task_name!r} "
                f"(entities: {', '.join(known)})", key)
        bindings[task_name] = binding
    return bindings


def check_config(env: dict, objects: dict) -> None:
    """Validate a tree's env and objects blocks without creating the simulation (no MuJoCo)."""
    parse_objects(objects, parse_env(env))

"""RobosuiteBackend: MAPLE-style primitives on robosuite 1.5.2 (docs/backend.md, docs/backend-notes.md).

One backend owns one robosuite environment for its whole life (made once, soft resets). A
primitive call is a closed loop of atomic controller steps at `control_freq`: every step it
reads the simulation, picks the stage of MAPLE's state machine it is in, and sends the OSC an
absolute world goal for that stage (controller.py). What is specific to an environment comes
from its adapter (adapters/), each primitive's loop and end test from its class (primitives/);
this module holds what they share: the task's objects, stepping, and faults.
"""
from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from bebop_dsl.backends.protocol import BackendConfigError, PrimitiveResult
from bebop_dsl.backends.robosuite.adapters import known_adapters
from bebop_dsl.backends.robosuite.config import BackendSettings, entity_properties, parse_env, parse_objects
from bebop_dsl.backends.robosuite.constants import PrimitiveConstants
from bebop_dsl.backends.robosuite.controller import YAW_TOLERANCE, ArmCommander, nearest_heading
from bebop_dsl.backends.robosuite.primitives import PRIMITIVES
from bebop_dsl.backends.robosuite.world import Entities, make_env

REST_SPEED = 0.01  # m/s: a task object slower than this is at rest (the judge's settling)
# Observables every environment has, by number of arguments; adapters add their own.
CORE_OBSERVABLES = {"pos": 1, "holding": 1, "hand_empty": 0, "angle": 1, "angle_max": 1, "swing": 2,
                    "yaw": 1, "axis": 1, "eef": 0, "grasp_point": 1}

_INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS,
)


class SimulationFault(RuntimeError):
    """The simulation became unusable during a primitive call (ends the episode)."""


class _Preempted(Exception):
    """The caller's stop() held after a step: the primitive call ends there."""


def _rz(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class RobosuiteBackend:
    """The robosuite backend (see docs/backend.md for the contract and the primitive table).

    Parameters
    ----------
    env : dict
        The tree's env block (validated by :func:`.config.parse_env`).
    objects : dict
        The tree's objects block: task object name -> the entity it binds.
    render : bool
        Give the environment an offscreen renderer, for `render_frame`.

    Attributes
    ----------
    settings : BackendSettings
        The validated env block.
    constants : PrimitiveConstants
        The primitives' distances and turns.
    gripper : GripperSettings
        The gripper's step counts (its model and speed were applied when the env was made).
    on_step : callable or None
        Called after every atomic step (e.g. to record a video frame).
    """

    name = "robosuite"
    observables = {**CORE_OBSERVABLES,
                   **{name: 1 for adapter in known_adapters().values() for name in adapter.observables}}
    primitives = {name: primitive.inputs for name, primitive in PRIMITIVES.items()}
    step_limits = {name: primitive.step_limit for name, primitive in PRIMITIVES.items()}

    def __init__(self, env: dict, objects: dict, render: bool = False):
        self.settings: BackendSettings = parse_env(env)
        self.bindings = parse_objects(objects, self.settings)
        self.adapter = self.settings.adapter(self.settings)
        declared = {entity: entity_properties(objects[obj], self.adapter.entities[entity], f"objects.{obj}")
                    for obj, entity in self.bindings.items()}
        if any(declared[e] is not self.adapter.entities[e] for e in declared):
            # what a goal file declares of an entity (its symmetry, its grasp point) overrides the adapter's
            self.adapter.entities = {**self.adapter.entities, **declared}
        self.constants = PrimitiveConstants()
        self.gripper = self.settings.gripper
        self.env = make_env(self.adapter, offscreen=render)
        self._place_declared_bodies()
        self.env.reset()
        self.entities = Entities(self.env, self.adapter)
        self.commander = ArmCommander(self.env, self.settings)
        self._primitives = {name: PRIMITIVES[name](self) for name in self.primitives}
        self._faulted: str | None = None
        self.last_aims: dict[str, tuple] = {}  # primitive -> (its call's aim key, the goal that call aimed at)
        self.on_step = None
        self._stop = None  # the running call's stop(), see run_primitive

    def _place_declared_bodies(self) -> None:
        """Put each body a goal file gives a `position` there (once: soft resets keep the model).

        Only a body of the scene that nothing moves can be placed (a peg, a bin: no joint, a
        child of the world); an object a reset puts down has its place drawn by the scene.
        """
        placed = {e: entity.position for e, entity in self.adapter.entities.items() if entity.position is not None}
        if not placed:
            return
        refs, model = self.adapter.locate(self.env), self.env.sim.model._model
        for entity, position in placed.items():
            body = refs[entity].body
            if body is None or int(model.body_jntnum[body]) or int(model.body_parentid[body]) != 0:
                obj = next(o for o, e in self.bindings.items() if e == entity)
                raise BackendConfigError(
                    f"{entity} cannot be given a position: only a body of the scene that does not move "
                    "(a peg, a bin) can be placed", f"objects.{obj}.properties.position")
            model.body_pos[body] = position
        self.env.sim.forward()

    def render_frame(self, width: int = 480, height: int = 360, camera: str = "frontview"):
        """An RGB image of the scene now (needs render=True: an offscreen OpenGL context)."""
        image = self.env.sim.render(width=width, height=height, camera_name=camera)
        return np.ascontiguousarray(image[::-1])  # MuJoCo's rows run bottom-up

    # ------------------------------------------------------------------ episodes
    def reset(self, seed: int) -> None:
        """Start an episode that is a pure function of (seed, primitive calls).

        robosuite 1.5 draws every random choice of an episode (object placement, the robot's
        initial joint noise, Wipe's markers) from `env.rng`, a numpy Generator that the
        placement samplers hold a reference to. Re-seeding it in place (not replacing it)
        makes them all follow `seed`; `hard_reset=False` keeps the compiled model, and
        MuJoCo's mj_resetData clears warm starts, warnings and contacts.
        """
        self.env.rng.bit_generator.state = np.random.default_rng(int(seed)).bit_generator.state
        self.env.reset()
        self.entities.refresh()
        self._faulted = None
        self.last_aims = {}

    def close(self) -> None:
        """Close the environment."""
        self.env.close()

    def success(self) -> bool:
        """The environment's own success test."""
        return bool(self.env._check_success())

    # ------------------------------------------------------------------ the task's objects
    def entity(self, obj: str) -> str:
        """The entity a task object is bound to (KeyError for an unknown object, and for none)."""
        try:
            return self.bindings[obj]
        except KeyError:
            raise KeyError(f"unknown object {obj!r} (task objects: {', '.join(self.bindings)}, none)") from None

    def pos(self, obj: str) -> np.ndarray:
        """A task object's position (`none`: the task origin)."""
        if obj == "none":
            return self.settings.origin.copy()
        return self.entities.pos(self.entity(obj))

    def yaw(self, obj: str) -> float:
        """A task object's heading modulo its symmetry (`none`: 0)."""
        return 0.0 if obj == "none" else self.entities.yaw(self.entity(obj))

    def in_frame_of(self, obj: str, offset) -> np.ndarray:
        """A point given in an object's frame: its position plus the offset turned by its heading."""
        return self.pos(obj) + _rz(self.yaw(obj)) @ np.asarray(offset, float)

    def swing(self, jointed: str, point: str) -> np.ndarray:
        """The unit direction in which `point` moves as `jointed`'s joint position grows, in
        `point`'s frame (so that a reach relative to `point` can aim along it)."""
        direction = self.entities.swing(self.entity(jointed), self.pos(point))
        return _rz(self.yaw(point)).T @ direction

    def from_origin(self, offset) -> np.ndarray:
        """A point given relative to the task origin (push_to's goal and via, atomic's offset)."""
        return self.settings.origin + np.asarray(offset, float)

    def held_entity(self) -> str | None:
        """The entity the fingers pinch, if any."""
        for entity in self.entities.names:
            if self.entities.graspable(entity) and self.entities.holding(entity):
                return entity
        return None

    def carried_entity(self) -> str | None:
        """The held entity a reach brings to its target (None: the hand itself goes there)."""
        held = self.held_entity()
        return None if held is not None and self.entities.is_fixture(held) else held

    def grasp_period(self, obj: str) -> float | None:
        """Turn after which a grasp of `obj` is the same grasp: the gripper's half turn, or the
        object's own symmetry if that is shorter (a cube's quarter turn). None: round, any
        heading makes the same grasp."""
        if obj == "none":
            return np.pi
        obj_period = self.entities.yaw_period(self.entity(obj))
        return None if obj_period is None else min(np.pi, obj_period)

    def yaw_ok(self, goal_yaw: float, obj: str | None = None) -> bool:
        """Gripper heading within YAW_TOLERANCE of `goal_yaw`, up to the gripper's half-turn
        symmetry and, if `obj` is given, the object's own (a cube's reported heading may jump
        by pi/2 near ±pi/4, yet the grasp is the same)."""
        if not self.commander.uses_yaw:
            return True
        period = np.pi if obj is None else self.grasp_period(obj)
        if period is None:
            return True
        heading = self.commander.eef_yaw()
        return abs(nearest_heading(goal_yaw, heading, period) - heading) <= YAW_TOLERANCE

    def observe(self, name: str, *args):
        """The value of an observable (see docs/backend.md)."""
        if name not in self.observables:
            raise KeyError(f"unknown observable {name!r} (known: {', '.join(self.observables)})")
        if len(args) != self.observables[name]:
            raise TypeError(f"{name} takes {self.observables[name]} argument(s), got {len(args)}")
        if name == "pos":
            return self.pos(args[0])
        if name == "eef":
            return self.commander.eef_pos()
        if name == "yaw":
            return self.yaw(args[0])
        if name == "axis":
            return _rz(self.yaw(args[0])) @ np.array([1.0, 0.0, 0.0])
        if name == "holding":
            return args[0] != "none" and self.entities.holding(self.entity(args[0]))
        if name == "hand_empty":
            return self.held_entity() is None
        if name == "angle":
            return self.entities.angle(self.entity(args[0]))
        if name == "angle_max":
            return self.entities.angle_max(self.entity(args[0]))
        if name == "swing":
            return self.swing(args[0], args[1])
        if name == "grasp_point":
            return np.asarray(self.adapter.entities[self.entity(args[0])].grasp_point, dtype=float)
        return self._environment_observable(name, args[0])

    def _environment_observable(self, name: str, obj: str):
        """An observable only some environments have, each for one entity (PegInHole's align_cos of the peg)."""
        own = self.adapter.observables
        if name not in own or self.entity(obj) != own[name]:
            owners = [f"{adapter.name}'s {adapter.observables[name]}"
                      for adapter in known_adapters().values() if name in adapter.observables]
            raise KeyError(f"{name} is defined for {' and '.join(owners)} only")
        return self.adapter.observe(self.env, name)

    # ------------------------------------------------------------------ stepping
    def build_action(self, goal_pos, yaw: float, gripper: float) -> np.ndarray:
        """The raw robosuite action for an absolute goal (exposed for raw-loop benchmarks)."""
        return self.commander.action(goal_pos, yaw, gripper)

    def _check_sim(self):
        data = self.env.sim.data._data
        for w in _INSTABILITY_WARNINGS:
            if data.warning[w].number > 0:
                raise SimulationFault(f"MuJoCo instability: {mujoco.mjtWarning(w).name} "
                                      f"at time {data.time:.3f}")
        if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
            raise SimulationFault("non-finite simulation state (NaN/inf in qpos or qvel)")

    def step(self, result: PrimitiveResult, goal_pos, yaw: float, gripper: float) -> None:
        """One atomic step toward an absolute goal, recorded in `result`.

        Parameters
        ----------
        result : PrimitiveResult
            The running call's result: its steps and rewards grow by one.
        goal_pos : array_like
            The world goal of the hand.
        yaw : float
            The gripper heading goal (ignored by OSC_POSITION).
        gripper : float
            The gripper command: +1 close, -1 open, 0 hold.

        Raises
        ------
        SimulationFault
            When the simulation became unusable (instability, NaN, an exception in robosuite).
        """
        action = self.commander.action(goal_pos, yaw, gripper)
        if not np.all(np.isfinite(action)):
            raise SimulationFault("non-finite controller goal (the state it was computed from is corrupt)")
        if self.settings.hand.posture_follows:  # the nullspace only damps (HandSettings.posture_follows)
            arm = self.env.robots[0].composite_controller.part_controllers["right"]  # remade by every reset
            arm.initial_joint = np.array(self.env.sim.data.qpos[arm.qpos_index])
        try:
            _, reward, _, _ = self.env.step(action)
        except Exception as exc:  # robosuite/MuJoCo raising mid-step: the episode is over
            raise SimulationFault(f"exception in env.step: {type(exc).__name__}: {exc}") from exc
        result.steps += 1
        if self.on_step is not None:
            self.on_step()
        try:
            self._check_sim()
            if not math.isfinite(reward):
                raise SimulationFault(f"non-finite reward {reward!r}")
        except SimulationFault:
            result.rewards.append(0.0)  # keep len(rewards) == steps; the episode is failed anyway
            raise
        result.rewards.append(float(reward))
        if self._stop is not None and self._stop():
            raise _Preempted

    def inject_fault(self, kind: str = "nan_qvel") -> None:
        """Test hook: corrupt the live simulation so the next step faults.

        "nan_qvel" writes NaN into every joint velocity (MuJoCo flags mjWARN_BADQVEL on the next
        step); "explode" sets a huge joint velocity (divergence). Only the next reset() repairs it.
        """
        data = self.env.sim.data._data
        if kind == "nan_qvel":
            data.qvel[:] = np.nan
        elif kind == "explode":
            data.qvel[:] = 1e12
        else:
            raise ValueError(f"unknown fault kind {kind!r}")

    # ------------------------------------------------------------------ primitives
    def run_primitive(self, name: str, inputs: dict, max_steps: int, stop=None) -> PrimitiveResult:
        """Run one primitive call (see the Backend protocol); never raises for simulation trouble."""
        if name not in self.primitives:
            raise KeyError(f"unknown primitive {name!r} (known: {', '.join(self.primitives)})")
        missing = [k for k in self.primitives[name] if k not in inputs]
        if missing:
            raise KeyError(f"{name} needs inputs {missing}")
        limit = max(0, min(int(max_steps), self.step_limits[name]))
        if hasattr(self.env, "start_primitive") and not self._faulted:  # per-call statistics (MapleWipe's force terms)
            self.env.start_primitive()
        primitive = self._primitives[name]
        return self._guarded(lambda result: primitive.run(inputs, limit, result), stop if primitive.preemptible else None)

    def settle(self, max_steps: int, after_step=None) -> PrimitiveResult:
        """Hold the hand still until every task object is at rest (slower than REST_SPEED), at
        most `max_steps` atomic steps: what the judge of an episode waits for."""
        movers = [obj for obj, entity in self.bindings.items() if not self.adapter.entities[entity].fixture]
        rest = REST_SPEED / self.settings.control_freq  # metres per step

        def hold_still(result):
            hold, yaw = self.commander.eef_pos(), self.commander.eef_yaw()
            before = [self.pos(obj) for obj in movers]
            while result.steps < max_steps:
                self.step(result, hold, yaw, 0.0)
                now = [self.pos(obj) for obj in movers]
                if all(np.linalg.norm(a - b) < rest for a, b in zip(now, before)):
                    return
                before = now

        return self._guarded(hold_still, after_step)

    def _guarded(self, play, stop) -> PrimitiveResult:
        """Run `play(result)` with `stop` checked after each step, turning simulation trouble
        into a faulted result (and the backend into faulted until the next reset)."""
        result = PrimitiveResult(steps=0)
        if self._faulted:
            result.fault = f"backend is faulted since an earlier call ({self._faulted}); reset() first"
            return result
        self._stop = stop
        try:
            play(result)
        except _Preempted:
            result.preempted = True
        except SimulationFault as fault:
            result.fault = str(fault)
            result.completed = False
            self._faulted = result.fault
        except (FloatingPointError, ValueError, mujoco.FatalError) as exc:
            result.fault = f"{type(exc).__name__}: {exc}"
            result.completed = False
            self._faulted = result.fault
        finally:
            self._stop = None
        return result

    def primitive_done(self, name: str, inputs: dict, calls: int) -> bool:
        """Whether the primitive's own end condition holds now, after `calls` calls."""
        if name not in self._primitives:
            raise KeyError(f"unknown primitive {name!r}")
        return self._primitives[name].done(inputs, calls)


def raw_step_rate(env_cfg: dict, n_steps: int = 200, objects: dict | None = None, seed: int = 0) -> dict:
    """Baseline for bench/runtime_overhead.py: a bare env.step loop, same env, controller, settings.

    Holds the gripper at its reset pose (the cheapest meaningful action) and times `n_steps`
    env.step calls after one warm-up step (numba JIT).

    Returns
    -------
    dict
        ``steps``, ``seconds``, ``steps_per_s`` and ``ms_per_step``.
    """
    backend = RobosuiteBackend(env_cfg, objects or {})
    try:
        backend.reset(seed)
        action = backend.build_action(backend.commander.eef_pos(), backend.commander.eef_yaw(), 0.0)
        backend.env.step(action)
        t0 = time.perf_counter()
        for _ in range(n_steps):
            backend.env.step(action)
        elapsed = time.perf_counter() - t0
    finally:
        backend.close()
    return {"steps": n_steps, "seconds": elapsed, "steps_per_s": n_steps / elapsed,
            "ms_per_step": 1000 * elapsed / n_steps}

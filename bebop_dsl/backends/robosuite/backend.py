"""RobosuiteBackend: MAPLE-style primitives on robosuite 1.5.2 (docs/backend.md).

One backend owns one robosuite environment for its whole life (made once, soft resets). A
primitive call is a closed loop of atomic controller steps at `control_freq`: every step it
reads the simulation, picks the stage of MAPLE's state machine it is in (lift, move over,
descend, ...), and sends the OSC an absolute world goal for that stage (controller.py).
"""
from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from bebop_dsl.backends.protocol import PrimitiveResult
from bebop_dsl.backends.robosuite.config import BackendSettings, parse_env, parse_objects
from bebop_dsl.backends.robosuite.controller import (
    YAW_TOLERANCE, ArmCommander, binarise_gripper, nearest_heading, wrap_angle, wrap_half_turn, yaw_error,
)
from bebop_dsl.backends.robosuite.world import Entities, make_env

REACH_THRESHOLD = 0.02  # m: MAPLE's reach_threshold, used by every "arrived" test
# m: "arrived" for an object carried in the fingers. A payload sways and the loaded arm sags by a
# few centimetres, so the gripper's 2 cm ball is stricter than the carry itself can be; the task's
# own success test (and the planner's goal threshold, 5-8 cm) judges the placement.
CARRY_THRESHOLD = 0.05
# Parts of fixtures (a door's handle) rather than free objects: the hand meets the door panel
# before both finger pads can close on the lever, and turning or pulling it needs the fingers
# hooked on it, not a pinch. A grasp of one is done when the gripper closed at its pose (the
# paper's reference code tests exactly that for every grasp).
FIXTURE_PARTS = {"handle"}
# Entities fixed to the world by a joint (a door and its lever). The hand can hold them, but a
# reach does not carry them: it moves the hand to its target. (Treated as a carried payload, a
# pull "carried" the door body's origin, 14 cm from the handle, to the handle's target, and
# sent the hand 10 cm below the lever.)
FIXTURES = FIXTURE_PARTS | {"door"}
LIFT_HYSTERESIS = 0.06  # m: how far below lift height a call that was LIFTED stays LIFTED
PUSH_DELTA_SCALE = np.array([0.25, 0.25, 0.05])  # MAPLE push delta_xyz_scale (delta input in [-1, 1])
PUSH_PRESS_DEPTH = 0.02  # m: the push stroke runs this much below its start height
# m: a push's descent to its start beside the object keeps going while within this of it in xy
# (the arm overshoots after a long crossing; climbing back cost Cleanup's push its 20 steps).
PUSH_DESCENT_HYSTERESIS = 0.05
# m: push_to heads for its via point while the object is this much further from the goal than
# the via point is (a stroke overshoots its aim by a few cm, which must not count as short)
VIA_MARGIN = 0.05
ATOMIC_MAX_MOVE = 0.05  # m per atomic step (the OSC output_max)
ATOMIC_MAX_TURN = 0.5  # rad per atomic step
# Measured on robosuite 1.5.2 at 10 Hz with MaplePandaGripper (0.5 per step, world.py;
# bench/grasp_steps.py). With robosuite 1.5's own PandaGripper (0.2 per step) the pads touch
# only on the 6th closing step, and a 4-step open no longer releases a firmly held object.
GRASP_SETTLE_STEPS = 0  # steps at the grasp pose with the gripper still open
GRASP_CLOSE_STEPS = 4  # closing steps: the pads touch the Lift cube on the 3rd (bench/grasp_steps.py), +1 to squeeze
GRASP_SQUEEZE_STEPS = 2  # closing steps with both pads on the object before a grasp is done
GRASP_MAX_CLOSE_STEPS = 8  # closing steps after which a grasp ends, held or not
OPEN_STEPS = 4

STEP_LIMITS = {"reach": 15, "grasp": 20, "push": 20, "push_to": 20, "open": 4, "atomic": 1}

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


def approach_stage(current, goal, lift_height, yaw_ok, was_lifted=False, descend_band=REACH_THRESHOLD):
    """MAPLE's reach state machine for one step: returns (stage, waypoint).

    REACHED: within REACH_THRESHOLD of the goal (and heading ok) -> hold the goal.
    HOVERING: above/below the goal in xy -> descend straight onto it.
    LIFTED: at lift height -> move over the goal at lift height.
    INIT: otherwise -> rise vertically to lift height first (clears objects on the table).

    `was_lifted` (the call has been LIFTED before) widens the LIFTED band to LIFT_HYSTERESIS:
    on robosuite 1.5 the arm sags a few cm while it swings a payload sideways, and MAPLE's
    memoryless test would then drop back to INIT, which freezes the xy motion until the arm
    climbs again; that alone made PickPlaceCan's long reach miss its 15-step limit.
    """
    current, goal = np.asarray(current, float), np.asarray(goal, float)
    if np.linalg.norm(goal - current) < REACH_THRESHOLD and yaw_ok:
        return "REACHED", goal
    if np.linalg.norm(goal[:2] - current[:2]) < descend_band and yaw_ok:
        return "HOVERING", goal
    band = LIFT_HYSTERESIS if was_lifted else REACH_THRESHOLD
    if current[2] >= lift_height - band:
        return "LIFTED", np.array([goal[0], goal[1], lift_height])
    return "INIT", np.array([current[0], current[1], lift_height])


class Approach:
    """approach_stage with the one bit of memory a call keeps (whether it has been LIFTED)."""

    def __init__(self, goal, lift_height, direct=False, descent_hysteresis=REACH_THRESHOLD):
        self.goal, self.lift_height, self.was_lifted = np.asarray(goal, float), lift_height, False
        self.direct = direct
        # A call that has started descending keeps descending (correcting xy on the way) while
        # it stays this close in xy; wider than REACH_THRESHOLD, it does not climb back to lift
        # height when the arm overshoots the hover point.
        self.descent_hysteresis = descent_hysteresis
        self.descending = False

    def __call__(self, current, yaw_ok=True):
        if self.direct:  # MAPLE's reach_osc: the goal every step
            near = np.linalg.norm(self.goal - np.asarray(current, float)) < REACH_THRESHOLD
            return ("REACHED" if near and yaw_ok else "DIRECT"), self.goal
        band = self.descent_hysteresis if self.descending else REACH_THRESHOLD
        stage, waypoint = approach_stage(current, self.goal, self.lift_height, yaw_ok, self.was_lifted, band)
        self.was_lifted |= stage == "LIFTED"
        self.descending = stage == "HOVERING"
        return stage, waypoint


class RobosuiteBackend:
    """The robosuite backend (see docs/backend.md for the contract and the primitive table)."""

    name = "robosuite"
    observables = {
        "pos": 1, "holding": 1, "hand_empty": 0, "angle": 1, "align_cos": 1, "align_dist": 1,
        "yaw": 1, "eef": 0,
    }
    primitives = {
        "reach": ("frame", "offset"),
        "grasp": ("object", "offset", "yaw"),
        "push": ("object", "offset", "yaw", "delta"),
        "push_to": ("object", "goal", "via", "distance"),
        "open": (),
        "atomic": ("object", "offset", "yaw", "gripper"),
    }
    step_limits = STEP_LIMITS

    def __init__(self, env: dict, objects: dict, render: bool = False):
        self.settings: BackendSettings = parse_env(env)
        self.bindings = parse_objects(objects, self.settings)
        self.env = make_env(self.settings, offscreen=render)
        self.env.reset()
        self.entities = Entities(self.env, self.settings)
        self.commander = ArmCommander(self.env, self.settings)
        self._faulted: str | None = None
        self._episode_steps = 0
        self._last_aims: dict[str, tuple] = {}
        # Called after every atomic step (e.g. to record a video frame); None: nothing.
        self.on_step = None
        self._stop = None  # the running call's stop(), see run_primitive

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
        self.entities.refresh_ids()
        self._faulted = None
        self._last_aims = {}  # primitive -> (its call's inputs key, the goal that call aimed at)
        self._episode_steps = 0

    def close(self) -> None:
        self.env.close()

    def success(self) -> bool:
        return bool(self.env._check_success())

    # ------------------------------------------------------------------ observables
    def _is_fixture(self, obj: str) -> bool:
        return self._entity(obj) in FIXTURE_PARTS

    def _aim_of_last_call(self, name: str, inputs: dict, calls: int):
        """The goal the latest `name` call with these inputs aimed at, once the action has
        called its primitive (`calls` >= 1); None before that or when nothing was recorded."""
        last = self._last_aims.get(name)
        if calls >= 1 and last is not None and last[0] == _call_key(name, inputs):
            return last[1]
        return None

    def _entity(self, obj: str) -> str:
        try:
            return self.bindings[obj]
        except KeyError:
            raise KeyError(f"unknown object {obj!r} (task objects: {', '.join(self.bindings)}, none)") from None

    def _pos(self, obj: str) -> np.ndarray:
        if obj == "none":
            return self.settings.origin.copy()
        return self.entities.pos(self._entity(obj))

    def _yaw(self, obj: str) -> float:
        return 0.0 if obj == "none" else self.entities.yaw(self._entity(obj))

    def _held_entity(self) -> str | None:
        for entity in self.entities.names:
            if self.entities.graspable(entity) and self.entities.holding(entity):
                return entity
        return None

    def _carried_entity(self) -> str | None:
        """The held entity a reach brings to its target (None: the hand itself goes there)."""
        held = self._held_entity()
        return None if held in FIXTURES else held

    def observe(self, name: str, *args):
        if name not in self.observables:
            raise KeyError(f"unknown observable {name!r} (known: {', '.join(self.observables)})")
        if len(args) != self.observables[name]:
            raise TypeError(f"{name} takes {self.observables[name]} argument(s), got {len(args)}")
        if name == "pos":
            return self._pos(args[0])
        if name == "eef":
            return self.commander.eef_pos()
        if name == "yaw":
            return self._yaw(args[0])
        if name == "holding":
            return args[0] != "none" and self.entities.holding(self._entity(args[0]))
        if name == "hand_empty":
            return self._held_entity() is None
        if name == "angle":
            return self.entities.angle(self._entity(args[0]))
        if self.settings.name != "PegInHole" or self._entity(args[0]) != "peg":
            raise KeyError(f"{name} is defined for PegInHole's peg only")
        cos, dist, _ = self.entities.alignment()
        return cos if name == "align_cos" else dist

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

    def _step(self, result: PrimitiveResult, goal_pos, yaw: float, gripper: float):
        action = self.commander.action(goal_pos, yaw, gripper)
        if not np.all(np.isfinite(action)):
            raise SimulationFault("non-finite controller goal (the state it was computed from is corrupt)")
        try:
            _, reward, _, _ = self.env.step(action)
        except Exception as exc:  # robosuite/MuJoCo raising mid-step: the episode is over
            raise SimulationFault(f"exception in env.step: {type(exc).__name__}: {exc}") from exc
        result.steps += 1
        self._episode_steps += 1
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
        if name not in self.primitives:
            raise KeyError(f"unknown primitive {name!r} (known: {', '.join(self.primitives)})")
        missing = [k for k in self.primitives[name] if k not in inputs]
        if missing:
            raise KeyError(f"{name} needs inputs {missing}")
        limit = max(0, min(int(max_steps), STEP_LIMITS[name]))
        result = PrimitiveResult(steps=0)
        if self._faulted:
            result.fault = f"backend is faulted since an earlier call ({self._faulted}); reset() first"
            return result
        if hasattr(self.env, "start_primitive"):  # per-call statistics (MapleWipe's force terms)
            self.env.start_primitive()
        self._stop = stop
        try:
            getattr(self, f"_run_{name}")(inputs, limit, result)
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

    def _reach_target(self, frame: str, offset) -> np.ndarray:
        target = self._pos(frame) + _rz(self._yaw(frame)) @ np.asarray(offset, float)
        lo, hi = self.settings.bounds
        return np.clip(target, lo, hi)

    def _grasp_pose(self, obj: str, offset, yaw: float, clip: bool = True):
        """Where a grasp of `obj` puts the gripper, and the gripper heading.

        The call clips the aim into grasp_bounds (the afforded region, MAPLE); the completion
        test does not (`clip=False`), since once lifted the object is legitimately above it.
        """
        # The offset is in the object's frame (its heading), as reach offsets are in their
        # frame's: "this side of the nut, where its handle is" holds whatever the nut's yaw.
        target = self._pos(obj) + _rz(self._yaw(obj)) @ np.asarray(offset, float)
        if clip:
            target = np.clip(target, *self.settings.grasp_bounds)
        if not self.commander.uses_yaw:
            return target, 0.0
        goal_yaw = self._yaw(obj) + float(yaw)
        period = self._grasp_period(obj)
        if period is not None and period < np.pi:
            # The object looks the same after less than the gripper's half turn (a cube after
            # a quarter turn): turn to the nearest heading that makes the same grasp, at most
            # an eighth of a turn away instead of a quarter. A long turn drags the fingers
            # sideways as they descend. (At a half turn the goal is already the nearest.)
            goal_yaw = nearest_heading(goal_yaw, self.commander.eef_yaw(), period)
        return target, wrap_half_turn(goal_yaw)

    def _grasp_period(self, obj: str) -> float | None:
        """Turn after which a grasp of `obj` is the same grasp: the gripper's half turn, or the
        object's own symmetry if that is shorter (a cube's quarter turn). None: round, any
        heading makes the same grasp."""
        if obj == "none":
            return np.pi
        obj_period = self.entities.yaw_period(self._entity(obj))
        return None if obj_period is None else min(np.pi, obj_period)

    def _yaw_ok(self, goal_yaw: float, obj: str | None = None) -> bool:
        """Gripper heading within YAW_TOLERANCE of `goal_yaw`, up to the gripper's half-turn
        symmetry and, if `obj` is given, the object's own (a cube's quarter turn: its reported
        heading may jump by pi/2 when it sits near ±pi/4, yet the grasp is the same)."""
        if not self.commander.uses_yaw:
            return True
        period = np.pi if obj is None else self._grasp_period(obj)
        if period is None:
            return True
        heading = self.commander.eef_yaw()
        return abs(nearest_heading(goal_yaw, heading, period) - heading) <= YAW_TOLERANCE

    def _run_reach(self, inputs, limit, result):
        """Lift, move over, descend. A held object (not the gripper) is brought to the target."""
        target = self._reach_target(inputs["frame"], inputs["offset"])
        result.target = target
        aim_key = _call_key("reach", inputs)
        self._last_aims["reach"] = (aim_key, target)
        held = self._carried_entity()
        # Carry vector from the object to the gripper, frozen at the start of the call so the
        # goal does not chase the object's sway in the fingers.
        carry = self.commander.eef_pos() - self.entities.pos(held) if held else np.zeros(3)
        yaw = self.commander.eef_yaw()  # MAPLE's reach keeps the heading it starts with
        gripper = 0.0  # hold the gripper command: squeezing harder would delay the release in open
        # A held object travels with its centre at carry_height: one that hangs below its
        # centre (a ring held by its rim) would otherwise drag across anything as tall as
        # lift_height (NutAssembly's peg top is exactly there).
        lift = self.settings.carry_height if held else self.settings.lift_height
        approach = Approach(target, lift, direct=self.settings.defaults.direct_reach)
        # A reach framed on a fixture (the door's lever) re-aims at the frame every step: the
        # frame moves because the hand moves it (a lever pressed down, a door pulled along its
        # arc), and an aim fixed when the call starts lies off that path, so the hand slid off
        # the lever and "arrived" with the door shut. Anything else keeps MAPLE's fixed aim.
        follow = inputs["frame"] != "none" and self._entity(inputs["frame"]) in FIXTURES
        while result.steps < limit:
            if follow:
                target = approach.goal = self._reach_target(inputs["frame"], inputs["offset"])
                self._last_aims["reach"] = (aim_key, target)
            current = self.entities.pos(held) if held else self.commander.eef_pos()
            _, waypoint = approach(current)
            self._step(result, waypoint + carry, yaw, gripper)
            # Arrival is tested after the step, on the fresh state, exactly as primitive_done
            # tests it. (MAPLE tests the stage from before the step, so a swinging payload can
            # "arrive" and be out of the 2 cm ball again when the call returns.)
            current = self.entities.pos(held) if held else self.commander.eef_pos()
            if np.linalg.norm(current - target) < REACH_THRESHOLD:
                result.completed = True
                return
        # out of steps: a carried object close enough still counts as delivered (CARRY_THRESHOLD)
        result.completed = held is not None and bool(np.linalg.norm(self.entities.pos(held) - target) < CARRY_THRESHOLD)

    def _run_grasp(self, inputs, limit, result):
        """Approach open, settle, close. Heading relative to the object's heading."""
        target, goal_yaw = self._grasp_pose(inputs["object"], inputs["offset"], inputs["yaw"])
        result.target = target
        approach = Approach(target, self.settings.lift_height)
        arrived, descending, settled, closed, held_for = False, False, 0, 0, 0
        # A fixture part (the door's lever) is hooked, not pinched: nothing will ever be held,
        # so its grasp ends after the plain close instead of waiting for a pinch.
        fixture = self._is_fixture(inputs["object"])
        while result.steps < limit:
            if not arrived:
                if not descending:
                    # Follow the object until the descent: objects placed by a reset are still
                    # dropping onto the table (the round nut by 6 cm). From then on the aim is
                    # fixed: the fingers touching a door handle turn it, and chasing it would
                    # push it down.
                    target, goal_yaw = self._grasp_pose(inputs["object"], inputs["offset"], inputs["yaw"])
                    approach.goal = target
                # The heading turns during the whole approach (the OSC decouples it from
                # position), so it is normally right by the time the gripper descends.
                stage, waypoint = approach(self.commander.eef_pos(), self._yaw_ok(goal_yaw))
                descending = stage in ("HOVERING", "REACHED", "DIRECT")
                arrived = stage == "REACHED"
                if not arrived:
                    self._step(result, waypoint, goal_yaw, -1.0)
                    continue
            if settled < GRASP_SETTLE_STEPS:  # let the arm stop before the fingers move
                settled += 1
                self._step(result, target, goal_yaw, -1.0)
                continue
            closed += 1
            self._step(result, target, goal_yaw, 1.0)
            held_for = held_for + 1 if self.observe("holding", inputs["object"]) else 0
            # A thin part (the nut's 2 cm rim) is touched later than a cube and is not yet
            # pinched when the pads first touch it: keep closing until it has been held for
            # GRASP_SQUEEZE_STEPS. (The Lift cube is touched on the 3rd closing step, so its
            # grasp still ends after GRASP_CLOSE_STEPS.)
            if closed >= GRASP_CLOSE_STEPS and (fixture or held_for >= GRASP_SQUEEZE_STEPS or closed >= GRASP_MAX_CLOSE_STEPS):
                result.completed = True
                if fixture:
                    self._last_aims["grasp"] = (_call_key("grasp", inputs), target)
                return

    def _push_stroke(self, result, limit, start, end, goal_yaw):
        """Approach `start` with the gripper closed, then stroke to `end` (MAPLE push)."""
        approach = Approach(start, self.settings.lift_height, descent_hysteresis=PUSH_DESCENT_HYSTERESIS)
        pushing = False
        while result.steps < limit:
            eef = self.commander.eef_pos()
            if not pushing:
                stage, waypoint = approach(eef, self._yaw_ok(goal_yaw))
                pushing = stage == "REACHED"
            if pushing:
                done = np.linalg.norm(eef[:2] - end[:2]) < REACH_THRESHOLD
                self._step(result, end, goal_yaw, 1.0)
                if done:
                    result.completed = True
                    return
            else:
                self._step(result, waypoint, goal_yaw, 1.0)

    def _run_push(self, inputs, limit, result):
        lo, hi = self.settings.push_bounds
        obj = inputs["object"]
        start = np.clip(self._pos(obj) + np.asarray(inputs["offset"], float), lo, hi)
        delta = np.clip(np.asarray(inputs["delta"], float), -1.0, 1.0) * PUSH_DELTA_SCALE
        end = np.clip(start + delta, lo, hi) - np.array([0.0, 0.0, PUSH_PRESS_DEPTH])
        goal_yaw = wrap_half_turn(self._yaw(obj) + float(inputs["yaw"])) if self.commander.uses_yaw else 0.0
        result.target = start
        self._push_stroke(result, limit, start, end, goal_yaw)

    def _from_origin(self, offset) -> np.ndarray:
        """A point given relative to the task origin (push_to's goal and via, atomic's offset)."""
        return self.settings.origin + np.asarray(offset, float)

    def _push_to_goal(self, inputs) -> np.ndarray:
        """Where push_to sends its object: origin + goal."""
        return self._from_origin(inputs["goal"])

    def _push_to_aim(self, inputs, obj_pos) -> np.ndarray:
        """Where this push_to stroke sends its object: to origin + via while the object is
        further from the goal than the via point is (by VIA_MARGIN), else to the goal.

        A straight push from where the object starts can run into an obstacle (Cleanup's bin
        corner lies on the line from half of the spawn area to the target); a two-leg path
        around it needs no memory this way, so a re-push after a stroke that fell short picks
        the right leg by itself. via = goal is the plain straight push."""
        goal = self._push_to_goal(inputs)
        via = self._from_origin(inputs["via"])
        far = np.linalg.norm(obj_pos[:2] - goal[:2]) > np.linalg.norm(via[:2] - goal[:2]) + VIA_MARGIN
        return via if far else goal

    def _run_push_to(self, inputs, limit, result):
        """Push `object` toward origin + goal (by way of origin + via): start distance/2 behind
        it, stroke through to the aim."""
        lo, hi = self.settings.push_bounds
        obj_pos = self._pos(inputs["object"])
        aim = self._push_to_aim(inputs, obj_pos)
        distance = max(0.0, float(inputs["distance"]))
        to_aim = aim[:2] - obj_pos[:2]
        gap = float(np.linalg.norm(to_aim))
        if gap < 1e-6 or distance == 0.0:
            result.target = obj_pos
            result.completed = True
            return
        direction = np.append(to_aim / gap, 0.0)
        start = np.clip(obj_pos - direction * distance / 2, lo, hi)
        end = np.clip(np.append(aim[:2], start[2]), lo, hi)
        result.target = start
        # Keep the heading the gripper has: turning the wrist costs steps, and a closed
        # gripper pushes a box with either face.
        goal_yaw = wrap_half_turn(self.commander.eef_yaw()) if self.commander.uses_yaw else 0.0
        self._push_stroke(result, limit, start, end, goal_yaw)

    def _run_open(self, inputs, limit, result):
        hold, yaw = self.commander.eef_pos(), self.commander.eef_yaw()
        result.target = hold
        while result.steps < min(limit, OPEN_STEPS):
            self._step(result, hold, yaw, -1.0)
        result.completed = result.steps >= OPEN_STEPS

    def _atomic_goal(self, inputs):
        lo, hi = self.settings.bounds
        target = np.clip(self._from_origin(inputs["offset"]), lo, hi)
        thing = self._pos(inputs["object"])
        return target, thing, float(inputs["yaw"])

    def _atomic_yaw_error(self, obj: str, goal_yaw: float) -> float:
        """The turn an atomic step closes. For an object with a full heading (a peg: which end
        is which matters) `yaw` is where the object should point: how the grasp turned it in
        the hand differs from episode to episode (the grasp aims modulo the gripper's half
        turn), so a gripper heading would point the peg backwards in half of them. For
        anything else (round, symmetric, the origin) it is the gripper's heading."""
        if obj != "none" and self.entities.yaw_period(self._entity(obj)) == 2 * np.pi:
            return wrap_angle(goal_yaw - self._yaw(obj))
        return yaw_error(goal_yaw, self.commander.eef_yaw())

    def _run_atomic(self, inputs, limit, result):
        """One step moving the object toward origin + offset; yaw is the gripper heading goal."""
        target, thing, goal_yaw = self._atomic_goal(inputs)
        result.target = target
        if limit < 1:
            return
        eef, eef_yaw = self.commander.eef_pos(), self.commander.eef_yaw()
        move = np.clip(target - thing, -ATOMIC_MAX_MOVE, ATOMIC_MAX_MOVE)
        turn = np.clip(self._atomic_yaw_error(inputs["object"], goal_yaw), -ATOMIC_MAX_TURN, ATOMIC_MAX_TURN)
        self._step(result, eef + move, eef_yaw + turn, binarise_gripper(inputs["gripper"]))
        result.completed = True

    # ------------------------------------------------------------------ completion tests
    def primitive_done(self, name: str, inputs: dict, calls: int) -> bool:
        if name == "push":
            return calls >= 1
        if name == "push_to":
            gap = self._pos(inputs["object"])[:2] - self._push_to_goal(inputs)[:2]
            return bool(np.linalg.norm(gap) < CARRY_THRESHOLD)
        if name == "open":
            # Open = the fingers are being driven apart (integrated command below neutral) and
            # hold nothing. "Fully open" would take 10 steps from closed, more than open's 4.
            if self.commander.gripper_dof == 0:
                return True
            return self.commander.gripper_command_state() < 0.0 and self._held_entity() is None
        if name == "reach":
            # After a call, judge arrival at the goal that call aimed at last: a frame the
            # reach itself moves (turning a door handle) must not move the goalpost afterwards.
            target = self._aim_of_last_call("reach", inputs, calls)
            if target is None:
                target = self._reach_target(inputs["frame"], inputs["offset"])
            held = self._carried_entity()
            current = self.entities.pos(held) if held else self.commander.eef_pos()
            # The carry's 5 cm slack is for a payload the call has carried (it sways and the
            # arm sags). Before any call it would let a reach be skipped because the object
            # was just picked up near its target: the tree then opened and re-grasped in a
            # loop for the rest of the episode (Stack), never placing, never penalized.
            carried = held is not None and calls >= 1
            return bool(np.linalg.norm(current - target) < (CARRY_THRESHOLD if carried else REACH_THRESHOLD))
        if name == "grasp":
            target, goal_yaw = self._grasp_pose(inputs["object"], inputs["offset"], inputs["yaw"], clip=False)
            # Hooking a lever presses it down as the fingers close: after a call, judge the
            # pose against the aim that call fixed, as for a reach (the part moved, not the aim).
            aim = self._aim_of_last_call("grasp", inputs, calls)
            if aim is not None:
                target = aim
            holding = self.observe("holding", inputs["object"])
            # A held object is pulled into the fingers as they close (a ring pinched at its
            # rim tilts and slides by a few cm): held, the pose test is the carry's 5 cm ball.
            tolerance = CARRY_THRESHOLD if holding else REACH_THRESHOLD
            return bool(
                np.linalg.norm(self.commander.eef_pos() - target) < tolerance
                and self._yaw_ok(goal_yaw, inputs["object"])
                and self.commander.gripper_command_state() > 0.0
                and (holding or self._is_fixture(inputs["object"])))
        if name == "atomic":
            target, thing, goal_yaw = self._atomic_goal(inputs)
            return bool(np.linalg.norm(thing - target) < REACH_THRESHOLD
                        and abs(self._atomic_yaw_error(inputs["object"], goal_yaw)) <= YAW_TOLERANCE)
        raise KeyError(f"unknown primitive {name!r}")


def _call_key(name: str, inputs: dict) -> tuple:
    """What identifies a call's aim: the inputs that decide it, as hashable values."""
    if name == "reach":
        return (inputs["frame"], tuple(np.asarray(inputs["offset"], float)))
    return (inputs["object"], tuple(np.asarray(inputs["offset"], float)), float(inputs["yaw"]))


def raw_step_rate(env_cfg: dict, n_steps: int = 200, objects: dict | None = None, seed: int = 0) -> dict:
    """Baseline for bench/runtime_overhead.py: a bare env.step loop, same env, controller, settings.

    Holds the gripper at its reset pose (the cheapest meaningful action) and times `n_steps`
    env.step calls after one warm-up step (numba JIT). Returns steps/s and ms/step.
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

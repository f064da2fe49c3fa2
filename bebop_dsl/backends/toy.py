"""`toy`: a kinematic point-gripper world in pure numpy, the smallest complete backend.

It exists for two reasons: it shows in ~100 lines everything a backend must provide
(docs/backend.md), and it runs thousands of episodes per second, so tuner logic
(journal, resume, budgets, cascades) can be exercised quickly. It is not a physics
simulator: the gripper moves at most 5 cm per step toward its target and carries what
it holds. Objects start at seeded random spots within ±5 cm of their home.

env: {"name": "Toy", "horizon": int, "origin": vec3, "goal": vec3 (where success is)}
objects: any names; each may give "home": vec3 (default: the origin).
"""
from __future__ import annotations

import numpy as np

from bebop_dsl.backends.protocol import BackendConfigError, PrimitiveResult

STEP = 0.05
THRESHOLD = 0.02
GRIP_TOLERANCE = 0.015
LIMITS = {"reach": 15, "grasp": 20, "open": 4}


class ToyBackend:
    name = "toy"
    observables = {"pos": 1, "holding": 1, "hand_empty": 0, "yaw": 1, "eef": 0}
    primitives = {"reach": ("frame", "offset"), "grasp": ("object", "offset", "yaw"), "open": ()}

    def __init__(self, env: dict, objects: dict):
        unknown = set(env) - {"name", "horizon", "origin", "goal", "control_freq"}
        if unknown:
            key = sorted(unknown)[0]
            raise BackendConfigError(f"the toy backend has no setting {key!r}", f"env.{key}")
        self.origin = np.asarray(env.get("origin", (0.0, 0.0, 0.8)), dtype=float)
        self.goal = np.asarray(env.get("goal", self.origin + (0.0, 0.0, 0.1)), dtype=float)
        self.homes = {name: np.asarray(o.get("home", self.origin), dtype=float) for name, o in objects.items()}
        self.reset(0)

    def reset(self, seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.eef = self.origin + np.array([0.0, 0.0, 0.2])
        self.objects = {n: h + np.append(rng.uniform(-0.05, 0.05, 2), 0.0) for n, h in self.homes.items()}
        self.held: str | None = None

    def observe(self, name: str, *args):
        if name == "pos":
            return self.origin.copy() if args[0] == "none" else self.objects[args[0]].copy()
        if name == "holding":
            return self.held == args[0]
        if name == "hand_empty":
            return self.held is None
        if name == "yaw":
            return 0.0
        if name == "eef":
            return self.eef.copy()
        raise KeyError(name)

    def _target(self, name: str, inputs: dict) -> np.ndarray | None:
        if name == "reach":
            target = self.observe("pos", inputs["frame"]) + inputs["offset"]
            if self.held is not None:  # the held object, not the gripper, reaches the target
                target = target + (self.eef - self.objects[self.held])
            return target
        if name == "grasp":
            return self.objects[inputs["object"]] + inputs["offset"]
        return None

    def _reward(self) -> float:
        if not self.objects:
            return 0.0
        cube = next(iter(self.objects.values()))
        return float(1.0 - np.tanh(10.0 * np.linalg.norm(cube - self.goal))) + (0.25 if self.held else 0.0)

    def run_primitive(self, name: str, inputs: dict, max_steps: int, stop=None) -> PrimitiveResult:
        target = self._target(name, inputs)
        rewards: list[float] = []
        preempted = False
        for _ in range(min(max_steps, LIMITS[name])):
            if name == "open":
                self.held = None
            else:
                delta = target - self.eef
                distance = float(np.linalg.norm(delta))
                move = delta if distance <= STEP else delta * (STEP / distance)
                self.eef = self.eef + move
                if self.held is not None:
                    self.objects[self.held] = self.objects[self.held] + move
            rewards.append(self._reward())
            if stop is not None and stop():
                preempted = True
                break
            if name != "open" and np.linalg.norm(target - self.eef) < THRESHOLD:
                break
        if name == "grasp" and np.linalg.norm(inputs["offset"]) < GRIP_TOLERANCE and np.linalg.norm(target - self.eef) < THRESHOLD:
            self.held = inputs["object"]
        return PrimitiveResult(len(rewards), rewards, self.primitive_done(name, inputs, 1), target, preempted=preempted)

    def primitive_done(self, name: str, inputs: dict, calls: int) -> bool:
        if name == "open":
            return calls > 0 and self.held is None
        target = self._target(name, inputs)
        at_target = bool(np.linalg.norm(target - self.eef) < THRESHOLD)
        return at_target and (name != "grasp" or self.held == inputs["object"])

    def success(self) -> bool:
        return bool(self.objects) and bool(next(iter(self.objects.values()))[2] > self.origin[2] + 0.04)

    def close(self) -> None:
        pass


def check_config(env: dict, objects: dict) -> None:
    """The toy world is pure numpy: constructing one is the check."""
    ToyBackend(env, objects)

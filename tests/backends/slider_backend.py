"""A backend written outside bebop_dsl/: a hand on a rail that pushes a puck along one axis.

It is what docs/backend.md walks through: a class with ``name``, ``observables`` and
``primitives`` as class attributes, the five methods of the protocol, and a ``SPEC`` that
registers it (directly with ``register(SPEC)``, or through the ``bebop.backends`` entry point).
"""
from __future__ import annotations

import numpy as np

from bebop_dsl.backends import BackendConfigError, BackendSpec, PrimitiveResult

SETTINGS = {"name", "horizon", "origin", "goal"}
STEP = 0.05  # m the hand moves per atomic step


class SliderBackend:
    name = "slider"
    observables = {"pos": 1}
    primitives = {"push": ("object", "distance")}

    def __init__(self, env: dict, objects: dict):
        check_config(env, objects)
        self.origin = np.asarray(env.get("origin", (0.0, 0.0, 0.0)), dtype=float)
        self.goal = float(env.get("goal", 0.3))
        self.puck = self.hand = 0.0

    def reset(self, seed: int) -> None:
        self.puck = float(np.random.default_rng(seed).uniform(0.0, 0.1))
        self.hand = -0.05

    def observe(self, name: str, *args):
        if args[0] == "none":
            return self.origin.copy()
        return self.origin + np.array([self.puck, 0.0, 0.0])

    def run_primitive(self, name, inputs, max_steps, stop=None) -> PrimitiveResult:
        target = self.puck + float(inputs["distance"])
        rewards = []
        while len(rewards) < min(max_steps, 10) and self.hand < target:
            self.hand = min(self.hand + STEP, target)
            self.puck = max(self.puck, self.hand)  # the hand pushes the puck ahead of it
            rewards.append(-abs(self.puck - self.goal))
            if stop is not None and stop():
                return PrimitiveResult(len(rewards), rewards, False, None, preempted=True)
        return PrimitiveResult(len(rewards), rewards, True, None)

    def primitive_done(self, name, inputs, calls) -> bool:
        return calls > 0

    def success(self) -> bool:
        return abs(self.puck - self.goal) < 0.02

    def close(self) -> None:
        pass


def check_config(env: dict, objects: dict) -> None:
    for key in env:
        if key not in SETTINGS:
            raise BackendConfigError(f"the slider backend has no setting {key!r}", f"env.{key}")
    for name, spec in objects.items():
        if spec.get("binding") != "puck":
            raise BackendConfigError(f"the slider has one entity, puck, not {spec.get('binding')!r}", f"objects.{name}")


SPEC = BackendSpec("slider", check_config, lambda: SliderBackend)

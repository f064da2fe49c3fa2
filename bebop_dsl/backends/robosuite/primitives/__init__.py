"""The robosuite backend's primitives, one module each; importing this package registers them.

They are imported in the order of docs/backend.md's primitive table, the order
``RobosuiteBackend.primitives`` lists them in.
"""
import importlib

from bebop_dsl.backends.robosuite.primitives.base import PRIMITIVES, Approach, Primitive, approach_stage

for _module in ("reach", "fit", "grasp", "push", "push_to", "open", "atomic", "wipe"):
    importlib.import_module(f"{__name__}.{_module}")

__all__ = ["PRIMITIVES", "Approach", "Primitive", "approach_stage"]

"""The robosuite backend: MAPLE-style primitives and environments on robosuite 1.5.2."""
from bebop_dsl.runtime.backends.robosuite.backend import (
    STEP_LIMITS, RobosuiteBackend, SimulationFault, raw_step_rate,
)

__all__ = ["RobosuiteBackend", "SimulationFault", "STEP_LIMITS", "raw_step_rate"]

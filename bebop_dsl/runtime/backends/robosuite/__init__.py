"""The robosuite backend: MAPLE-style primitives and environments on robosuite 1.5.2.

The simulator is imported on first use of a name below, so `...robosuite.config` (what the
compiler uses to check a task's env block) stays free of MuJoCo.
"""
__all__ = ["RobosuiteBackend", "SimulationFault", "STEP_LIMITS", "raw_step_rate"]


def __getattr__(name):
    if name in __all__:
        from bebop_dsl.runtime.backends.robosuite import backend

        return getattr(backend, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

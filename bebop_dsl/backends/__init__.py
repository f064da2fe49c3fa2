"""Simulator backends: the protocol the runtime talks to, and the registry of backends.

    from bebop_dsl.backends import make_backend
    backend = make_backend(tree["backend"], tree["env"], tree["objects"])

Built in: ``robosuite`` (MuJoCo, MAPLE's primitives) and ``toy`` (a pure-numpy world for
fast tests). Other packages add backends through the ``bebop.backends`` entry point.
"""
from bebop_dsl.backends.protocol import Backend, BackendConfigError, BackendSpec, PrimitiveResult
from bebop_dsl.backends.registry import (
    backend_class, check_config, config_problems, make_backend, names, register, spec,
)

__all__ = [
    "Backend", "BackendConfigError", "PrimitiveResult", "BackendSpec", "backend_class", "check_config",
    "config_problems", "make_backend", "names", "register", "spec",
]

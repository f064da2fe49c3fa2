"""One adapter per robosuite environment the backend offers; importing this package registers them.

Every module of this package is imported here, so adding an environment is adding one module
that defines an :class:`EnvAdapter` subclass (a subclass defined anywhere else registers itself
just the same). None of them imports robosuite at module level.
"""
import importlib
import pkgutil

from bebop_dsl.backends.robosuite.adapters.base import EnvAdapter, EnvDefaults, Entity, EntityRefs, known_adapters

for _module in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_module.name}")

__all__ = ["EnvAdapter", "EnvDefaults", "Entity", "EntityRefs", "known_adapters"]

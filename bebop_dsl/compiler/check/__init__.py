"""Semantic checks on a parsed domain and task.

The checker walks the whole model, collects every problem it finds as a
:class:`~bebop_dsl.errors.Diagnostic` and raises one :class:`~bebop_dsl.errors.BebopError`
carrying all of them, so a user fixes a file in one pass instead of one error at a time.
Later stages (planner, emitter) may then assume the model is well formed.

- :mod:`.checker`: the expression type system and the pieces both file kinds share;
- :mod:`.domain`: :func:`check_domain`;
- :mod:`.task`: :func:`check_task` (and :data:`EnvCheck`, the backend's check it may be given).
"""
from bebop_dsl.compiler.check.domain import check_domain
from bebop_dsl.compiler.check.task import EnvCheck, check_task

__all__ = ["EnvCheck", "check_domain", "check_task"]

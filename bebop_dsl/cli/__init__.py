"""The ``bebop`` command line: one module per command group, registered on :data:`cli`.

- :mod:`.compile`: ``compile``, ``check``
- :mod:`.show`: ``show``
- :mod:`.run`: ``run`` (episodes, videos, Groot2)
- :mod:`.tune`: ``tune``
- :mod:`.report`: ``report``
- :mod:`.interop`: ``export``, ``import``
"""
from bebop_dsl.cli import compile, interop, report, run, show, tune
from bebop_dsl.cli.app import cli, main

for _module in (compile, show, run, tune, report, interop):
    for _command in _module.COMMANDS:
        cli.add_command(_command)

__all__ = ["cli", "main"]

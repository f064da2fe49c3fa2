"""``bebop compile`` and ``bebop check``: domain and goal files to a planned tree."""
from __future__ import annotations

import click

from bebop_dsl.cli.common import nodes, write_output


@click.command("compile")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("task", type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write tree.json here (default: standard output).")
def compile_command(domain: str, task: str, output: str | None) -> None:
    """Compile DOMAIN (.bdl) and TASK (.goal) into a behavior tree (tree.json).

    The planner builds the tree from the goals and the behaviors' pre- and
    post-conditions; the result lists every learnable parameter with its bounds.

    \b
    Example:
      bebop compile domains/robosuite.bdl tasks/lift.goal -o lift.json
    """
    from bebop_dsl import compiler
    from bebop_dsl.backends.registry import config_problems

    text = compiler.compile_to_text(domain, task, config_problems)
    if output is None:
        click.echo(text, nl=False)
    else:
        write_output(output, text)


@click.command("check")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("task", type=click.Path(dir_okay=False), required=False)
def check_command(domain: str, task: str | None) -> None:
    """Check DOMAIN (and TASK) for mistakes without writing a tree.

    With a TASK the planner runs too, so an unreachable goal is reported.

    \b
    Examples:
      bebop check domains/robosuite.bdl
      bebop check domains/robosuite.bdl tasks/door.goal
    """
    from bebop_dsl.backends.registry import config_problems
    from bebop_dsl.compiler import compile_texts, load, read_sources

    sources = read_sources(domain, task)
    if task is None:
        d, _ = load(sources)
        click.echo(f"ok: domain {d.name}: {len(d.conditions)} conditions, {len(d.behaviors)} behaviors, "
                   f"{len(d.primitives)} primitives")
        return
    doc = compile_texts(sources, config_problems)
    learnable = sum(1 for p in doc["parameters"] if p["learnable"])
    click.echo(f"ok: task {doc['task']}: {sum(1 for _ in nodes(doc['root']))} nodes, {learnable} learnable parameters")


COMMANDS = [compile_command, check_command]

"""``bebop envs`` and ``bebop inspect``: what this installation can run, and what one scene holds."""
from __future__ import annotations

import click

from bebop_dsl.errors import BebopError, Diagnostic


def _robosuite():
    """The robosuite backend through the registry (which quiets robosuite's start-up advice)."""
    from bebop_dsl.backends.registry import spec

    spec("robosuite")


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


@click.command("envs")
def envs_command() -> None:
    """List the robosuite environments and robots this installation can run.

    \b
    Environments with their own adapter (bebop_dsl/backends/robosuite/adapters/) come first;
    the others run through the generic adapter, which finds their entities in the loaded
    model (see `bebop inspect ENV`).

    \b
    Example:
      bebop envs
    """
    _robosuite()
    from bebop_dsl.backends.robosuite.scenes import environments, robots

    click.echo("environments (env NAME { ... } in a goal file):")
    for name, how in environments():
        click.echo(f"  {name:<20} {'own adapter' if how == 'adapter' else 'generic adapter (entities discovered)'}")
    click.echo("robots (env setting robot: \"NAME\"; gripper: \"NAME\" for another gripper):")
    for name, default, grippers in robots():
        others = [g for g in grippers if g != default]
        click.echo(f"  {name:<10} gripper {default}" + (f"; also {', '.join(others)}" if others else ""))


@click.command("inspect")
@click.argument("env")
@click.option("--robot", default="Panda", show_default=True, help="The arm the scene is built with.")
def inspect_command(env: str, robot: str) -> None:
    """List ENV's entities with their tags, its table and workspace boxes, and print a goal-file skeleton.

    \b
    Examples:
      bebop inspect PickPlaceMilk
      bebop inspect NutAssemblySquare --robot UR5e > tasks/my_nut.goal
    """
    from bebop_dsl.backends.protocol import BackendConfigError

    _robosuite()
    from bebop_dsl.backends.robosuite.scenes import SYMMETRY_WORDS, describe, skeleton

    try:
        info = describe(env, robot)
    except BackendConfigError as exc:
        raise BebopError([Diagnostic("bebop inspect", None, None, str(exc))]) from None
    how = "generic adapter: entities discovered from the loaded model" if info.generic else "its own adapter"
    out = [f"# {info.name} on {info.robot} (gripper {info.gripper}), {how}", "#", "# entities:"]
    width = max([len(e.name) for e in info.entities] + [6])
    for e in info.entities:
        tags = " ".join(e.tags) or "-"
        sym = SYMMETRY_WORDS.get(e.symmetry, f"{e.symmetry}-fold")
        out.append(f"#   {e.name:<{width}}  {e.kind:<8} tags: {tags:<10} symmetry: {sym:<12} {e.note}")
    s = info.settings
    out += ["#", f"# table top:  {_fmt(info.table[0])} .. {_fmt(info.table[1])}",
            f"# workspace:  {_fmt(info.workspace[0])} .. {_fmt(info.workspace[1])}  (the table top within the arm's reach)",
            "#", "# defaults (an env block may set each):"]
    for key in ("bounds", "grasp_bounds", "push_bounds"):
        out.append(f"#   {key:<13} {_fmt(s[key][0])} .. {_fmt(s[key][1])}")
    out += [f"#   {'lift_height':<13} {s['lift_height']:g}", f"#   {'origin':<13} {_fmt(s['origin'])}",
            f"#   {'controller':<13} {s['controller']}", "#", ""]
    click.echo("\n".join(out) + skeleton(info), nl=False)


COMMANDS = (envs_command, inspect_command)

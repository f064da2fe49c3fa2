"""The ``bebop`` command line.

Exit status: 0 success, 2 user error (a bad file or argument: the message says
``file:line:col: error: ...``), 1 internal error (a bug: one line asking for a report;
the traceback only with ``bebop --debug ...``). All commands get this handling from
:class:`BebopGroup`, so commands added later (``run``, ``tune``) need nothing extra.
"""
from __future__ import annotations

import sys
import traceback

import click

from bebop_dsl import __version__
from bebop_dsl.errors import BebopError

USER_ERROR = 2
INTERNAL_ERROR = 1
REPORT_URL = "https://github.com/bebop-dsl/bebop/issues"


class BebopGroup(click.Group):
    """A click group that turns exceptions into the exit codes above, in one place."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
            raise
        except BebopError as err:
            click.echo(err.render(), err=True)
            ctx.exit(USER_ERROR)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            ctx.exit(130)
        except Exception as err:  # noqa: BLE001 - this is the last line of defence
            if ctx.obj and ctx.obj.get("debug"):
                traceback.print_exc()
            click.echo(f"bebop: internal error ({type(err).__name__}: {err}); this is a bug, please report it "
                       f"at {REPORT_URL} (rerun with `bebop --debug ...` for the traceback)", err=True)
            ctx.exit(INTERNAL_ERROR)


@click.group(cls=BebopGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--debug", is_flag=True, help="Print a traceback on internal errors.")
@click.version_option(__version__, prog_name="bebop")
@click.pass_context
def cli(ctx: click.Context, debug: bool) -> None:
    """Turn a robot task description into a behavior-tree policy (BeBOP).

    \b
    Typical use:
      bebop check domains/robosuite.bdl tasks/lift.goal
      bebop compile domains/robosuite.bdl tasks/lift.goal -o lift.json
      bebop show lift.json
      bebop tune lift.json --out runs/lift-0
      bebop run runs/lift-0/tuned.json --episodes 20
    """
    ctx.ensure_object(dict)
    ctx.obj["debug"] = debug


@cli.command("compile")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("task", type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=click.Path(dir_okay=False, writable=True),
              help="Write tree.json here (default: standard output).")
def compile_command(domain: str, task: str, output: str | None) -> None:
    """Compile DOMAIN (.bdl) and TASK (.goal) into a behavior tree (tree.json).

    The planner builds the tree from the goals and the behaviors' pre- and
    post-conditions; the result lists every learnable parameter with its bounds.

    \b
    Example:
      bebop compile domains/robosuite.bdl tasks/lift.goal -o lift.json
    """
    from bebop_dsl.compiler import compile_to_text

    text = compile_to_text(domain, task)
    if output is None:
        click.echo(text, nl=False)
        return
    try:
        with open(output, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    except OSError as err:
        raise BebopError.at(output, None, None, f"cannot write: {err.strerror}") from None


@cli.command("check")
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
    from bebop_dsl.compiler import compile_texts, load, read_sources

    sources = read_sources(domain, task)
    if task is None:
        d, _ = load(sources)
        click.echo(f"ok: domain {d.name}: {len(d.conditions)} conditions, {len(d.behaviors)} behaviors, "
                   f"{len(d.primitives)} primitives")
        return
    doc = compile_texts(sources)
    learnable = sum(1 for p in doc["parameters"] if p["learnable"])
    nodes = _count(doc["root"])
    click.echo(f"ok: task {doc['task']}: {nodes} nodes, {learnable} learnable parameters")


def _count(node) -> int:
    return 1 + sum(_count(c) for c in node.get("children", []))


@cli.command("show")
@click.argument("tree", type=click.Path(dir_okay=False))
@click.option("--format", "fmt", type=click.Choice(["text", "json", "dot", "svg", "png"]), default="text", show_default=True,
              help="text: a unicode tree with parameters and bounds; json: the validated file; dot: Graphviz source; "
                   "svg/png: a picture (needs Graphviz's `dot`).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write to FILE instead of stdout (needed for png).")
@click.option("--params", "params_file", type=click.Path(dir_okay=False), help="Show these parameter values (e.g. a run's best.json).")
@click.option("--highlight", multiple=True, metavar="NODE_ID", help="Draw this node red (e.g. the node that failed in a run).")
def show_command(tree: str, fmt: str, output: str | None, params_file: str | None, highlight: tuple[str, ...]) -> None:
    """Show a compiled TREE (tree.json or tuned.json).

    \b
    Examples:
      bebop show lift.json
      bebop show lift.json --format svg -o lift.svg
      bebop show lift.json --format png -o lift.png --params runs/lift-0/best.json --highlight n3
    """
    from bebop_dsl.compiler.emit import dumps
    from bebop_dsl.render import RenderError, render_dot, tree_to_dot
    from bebop_dsl.show import render_text
    from bebop_dsl.treefile import load_tree

    doc = load_tree(tree)
    values = None
    if params_file:
        from bebop_dsl.runtime.params import ParameterValues, load_params_file

        parameter_values = ParameterValues(doc["parameters"])
        load_params_file(params_file, parameter_values)
        values = parameter_values.values
    known = {n["id"] for n in _nodes(doc["root"])}
    for node_id in highlight:
        if node_id not in known:
            raise click.BadParameter(f"no node {node_id!r} in {tree} (ids: {', '.join(sorted(known))})", param_hint="--highlight")
    if fmt in ("text", "json"):
        data: str | bytes = render_text(doc) if fmt == "text" else dumps(doc)
    else:
        dot = tree_to_dot(doc, values=values, highlight=list(highlight) or None)
        if fmt == "dot":
            data = dot
        else:
            if fmt == "png" and not output:
                raise click.UsageError("a PNG goes to a file: add -o FILE.png")
            try:
                data = render_dot(dot, fmt)
            except RenderError as err:
                raise click.ClickException(str(err))
    if output:
        with open(output, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode("utf-8"))
    elif isinstance(data, bytes):
        click.echo(data.decode("utf-8"), nl=False)
    else:
        click.echo(data, nl=False)


def _nodes(node: dict):
    yield node
    for child in node.get("children", []):
        yield from _nodes(child)


@cli.command("report")
@click.argument("run_dir", type=click.Path(file_okay=False, exists=True))
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="HTML file to write [RUN_DIR/report.html].")
def report_command(run_dir: str, output: str | None) -> None:
    """Write one self-contained HTML report of a tuning run.

    It shows the learning curve, the tree with the best parameters, the parameters against
    their bounds, per-seed validation outcomes, the configuration, wall time and steps.

    \b
    Example:
      bebop report runs/lift-0 -o report.html
    """
    from bebop_dsl.report import write_report

    path = write_report(run_dir, output or f"{run_dir}/report.html")
    click.echo(f"wrote {path}")


@cli.command("export")
@click.argument("tree", type=click.Path(dir_okay=False))
@click.option("--format", "fmt", type=click.Choice(["btcpp"]), default="btcpp", show_default=True,
              help="btcpp: BehaviorTree.CPP v4 XML (opens in Groot2).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write to FILE instead of stdout.")
@click.option("--params", "params_file", type=click.Path(dir_okay=False), help="Parameter values to write as port values.")
def export_command(tree: str, fmt: str, output: str | None, params_file: str | None) -> None:
    """Export a compiled TREE for another behavior-tree engine.

    \b
    Examples:
      bebop export lift.json --format btcpp -o lift.xml
      bebop export lift.json --params runs/lift-0/best.json -o lift-tuned.xml
    """
    from bebop_dsl.interop.btcpp import export_btcpp
    from bebop_dsl.treefile import load_tree

    doc = load_tree(tree)
    values = None
    if params_file:
        from bebop_dsl.runtime.params import ParameterValues, load_params_file

        values = ParameterValues(doc["parameters"])
        load_params_file(params_file, values)
    xml = export_btcpp(doc, values)
    if output:
        with open(output, "w", encoding="utf-8") as f:
            f.write(xml)
    else:
        click.echo(xml, nl=False)


@cli.command("import")
@click.argument("xml_file", metavar="XML", type=click.Path(dir_okay=False, exists=True))
@click.option("--tree", "tree_file", type=click.Path(dir_okay=False),
              help="The tree.json it was exported from: expressions, bounds and sources come from it.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write tree.json to FILE instead of stdout.")
def import_command(xml_file: str, tree_file: str | None, output: str | None) -> None:
    """Read a BehaviorTree.CPP v4 XML exported by bebop back into tree.json.

    Structure, max_calls and parameter values come from the XML (so edits made in Groot2 are
    kept); with --tree, everything the XML does not carry comes from the original tree.

    \b
    Example:
      bebop import lift.xml --tree lift.json -o lift-edited.json
    """
    from bebop_dsl.compiler.emit import dumps
    from bebop_dsl.errors import BebopError, Diagnostic
    from bebop_dsl.interop.btcpp import BTCPPFormatError, import_btcpp
    from bebop_dsl.treefile import load_tree, validate_tree

    original = load_tree(tree_file) if tree_file else None
    with open(xml_file, encoding="utf-8") as f:
        text = f.read()
    try:
        doc = import_btcpp(text, original)
    except BTCPPFormatError as err:
        raise BebopError([Diagnostic(xml_file, None, None, str(err))]) from None
    if original is not None:
        validate_tree(doc, xml_file)
    data = dumps(doc)
    if output:
        with open(output, "w", encoding="utf-8") as f:
            f.write(data)
    else:
        click.echo(data, nl=False)


def _register_runtime_commands() -> None:
    from bebop_dsl.cli_runtime import run_command, tune_command

    cli.add_command(run_command)
    cli.add_command(tune_command)


_register_runtime_commands()


def main(argv: list[str] | None = None) -> None:
    """Console entry point (``bebop``)."""
    cli.main(args=argv, prog_name="bebop")


if __name__ == "__main__":  # pragma: no cover
    main(sys.argv[1:])

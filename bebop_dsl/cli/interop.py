"""``bebop export`` and ``bebop import``: BehaviorTree.CPP v4 XML (Groot2) and back."""
from __future__ import annotations

import click

from bebop_dsl.cli.common import echo_or_write, load_tree, parameter_values
from bebop_dsl.errors import BebopError, Diagnostic, read_bytes, read_text


@click.command("export")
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
    from bebop_dsl.interop.btcpp import BTCPPFormatError, export_btcpp
    from bebop_dsl.treefile import node_position

    doc = load_tree(tree)
    values = parameter_values(doc, params_file) if params_file else None
    try:
        xml = export_btcpp(doc, values)
    except BTCPPFormatError as err:  # a valid tree BT.CPP cannot express (a port name it reserves, ...)
        text = read_text(tree)
        line, col = (node_position(text, err.node) if err.node else None) or (None, None)
        raise BebopError([Diagnostic(tree, line, col, str(err))], {tree: text}) from None
    echo_or_write(output, xml)


@click.command("import")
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
    from bebop_dsl.interop.btcpp import BTCPPFormatError, import_btcpp, node_positions
    from bebop_dsl.treefile import dumps, node_at, validate_tree

    original = load_tree(tree_file) if tree_file else None
    data = read_bytes(xml_file)  # bytes: the XML declaration says how they are encoded
    text = data.decode("utf-8", errors="replace")  # for quoting lines in messages
    try:
        doc = import_btcpp(data, original)
    except BTCPPFormatError as err:
        line, col = err.position or (None, None)
        raise BebopError([Diagnostic(xml_file, line, col, str(err))], {xml_file: text}) from None
    if original is not None:  # a skeleton (no --tree) is for reading, not running
        where = node_positions(data)
        validate_tree(doc, xml_file, text, locate=lambda path: where.get(node_at(doc, path)))
    echo_or_write(output, dumps(doc))


COMMANDS = [export_command, import_command]

"""Read, validate and write tree.json files (docs/tree-format.md).

:func:`load_tree` is the one way the runtime and ``bebop show`` read a compiled tree, and
:func:`dumps` / :func:`dump_tree` the one way every command writes one. :func:`load_tree`
refuses anything that is not a valid format-1 tree with a :class:`BebopError` saying
where the problem is (the JSON path inside the file), so a hand-edited or truncated tree
never reaches the simulator.
"""
from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

import jsonschema

from bebop_dsl.errors import BebopError, Diagnostic, read_text

SCHEMA_PATH = Path(__file__).resolve().parent / "schema" / "tree.schema.json"


@lru_cache(maxsize=1)
def _validator():
    schema = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    return jsonschema.Draft202012Validator(schema)


def _where(error) -> str:
    parts = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path)
    return parts[1:] if parts.startswith(".") else parts or "(top level)"


def validate_tree(doc, path: str = "<tree>") -> dict:
    """Validate a parsed tree document; raise BebopError listing the problems."""
    if isinstance(doc, dict) and doc.get("format") == "bebop-tree" and doc.get("version") not in (None, 1):
        raise BebopError([Diagnostic(path, None, None,
                                     f"tree format version {doc.get('version')!r} is not supported "
                                     "(this bebop reads version 1); recompile with `bebop compile`")])
    errors = sorted(_validator().iter_errors(doc), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        diagnostics = []
        for e in errors[:10]:
            best = jsonschema.exceptions.best_match([e])
            diagnostics.append(Diagnostic(path, None, None, f"invalid tree at {_where(best)}: {best.message}"))
        raise BebopError(diagnostics)
    ids = set()
    stack = [doc["root"]]
    while stack:
        node = stack.pop()
        if node["id"] in ids:
            raise BebopError([Diagnostic(path, None, None, f"invalid tree: duplicate node id {node['id']}")])
        ids.add(node["id"])
        stack.extend(node.get("children", []))
    for p in doc["parameters"]:
        if p["node"] not in ids:
            raise BebopError([Diagnostic(path, None, None,
                                         f"invalid tree: parameter {p['name']} names unknown node {p['node']}")])
    return doc


def key_position(text: str, dotted: str) -> tuple[int, int] | None:
    """(line, col) of the member a dotted key names ("env.lift_height": the "lift_height" key
    inside the top-level "env" object) in a tree.json text, None when it is not there. A plain
    text scan (the first match after the enclosing key), enough for the compiler's layout."""
    at = 0
    for part in dotted.split("."):
        found = re.compile(r'"%s"\s*:' % re.escape(part)).search(text, at)
        if found is None:
            return None
        at = found.start()
    return _line_col(text, at)


def node_position(text: str, node_id: str) -> tuple[int, int] | None:
    """(line, col) of the `"id": "<node_id>"` member of a tree node in a tree.json text."""
    found = re.compile(r'"id"\s*:\s*%s' % re.escape(json.dumps(node_id))).search(text)
    return _line_col(text, found.start()) if found else None


def _line_col(text: str, at: int) -> tuple[int, int]:
    return text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1


def load_tree(path) -> dict:
    """Read, parse and validate a tree.json file; BebopError on any problem."""
    shown = str(path)
    text = read_text(shown)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as err:
        raise BebopError([Diagnostic(shown, err.lineno, err.colno, f"not valid JSON: {err.msg}")],
                         {shown: text}) from None
    return validate_tree(doc, shown)


def dumps(doc: dict) -> str:
    """The canonical text of a tree.json document: sorted keys, two-space indent, UTF-8 kept
    as is, a trailing newline. Compiling the same files twice gives the same bytes."""
    return json.dumps(doc, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def dump_tree(doc: dict, path) -> None:
    """Write a tree.json document atomically (a crash never leaves half a file)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(dumps(doc), encoding="utf-8", newline="\n")
    tmp.replace(path)

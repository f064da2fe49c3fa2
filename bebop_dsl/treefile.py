"""TEMPORARY stand-in (runtime branch) for the compiler branch's treefile module; replaced at merge."""
import json

from bebop_dsl.errors import BebopError, Diagnostic


def load_tree(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as exc:
        raise BebopError([Diagnostic(str(path), None, None, f"cannot read: {exc.strerror}")]) from None
    except json.JSONDecodeError as exc:
        raise BebopError([Diagnostic(str(path), exc.lineno, exc.colno, f"invalid JSON: {exc.msg}")]) from None

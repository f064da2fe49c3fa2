"""The run history: one JSON line per finished evaluation, on disk before the next starts.

The journal is the tuner's only memory. Each record is written with a single ``write`` of a
complete line, flushed and fsynced, so a crash or ``kill -9`` loses at most the evaluation that
was in progress: its line is then *torn* (the last line, without its newline). ``--resume``
rebuilds the tuner by replaying the records; nothing is pickled.

Reading never loses a finished evaluation:

- :meth:`Journal.read` is read-only (what ``bebop report`` and the bench scripts use): it
  returns every record and says whether the last line was torn;
- a damaged line anywhere else (not JSON, not an object, a header that is not the first line,
  a number that is not finite, a record without the fields replaying and the report need or
  with one of the wrong type, an evaluation index out of sequence) makes
  :meth:`Journal.read` raise a :class:`BebopError` naming its line, and nothing is changed: such
  a journal was edited or corrupted, and resuming from part of it would silently re-run and
  overwrite later evaluations;
- :meth:`Journal.repair_torn_tail` (what ``--resume`` calls) moves a torn last line to
  ``journal.jsonl.torn`` beside the journal before the run appends again, so even the bytes of
  an unfinished record are kept.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bebop_dsl.errors import BebopError, Diagnostic
from bebop_dsl.limits import MAX_LINE_BYTES



@dataclass(frozen=True)
class JournalContents:
    """What a journal file holds: its records in order, and a torn last line if any."""

    records: list[dict[str, Any]]
    torn: bytes = b""  # the unfinished last line (no newline), empty when the file ends cleanly

    @property
    def header(self) -> dict[str, Any] | None:
        return self.records[0] if self.records and self.records[0].get("kind") == "header" else None

    @property
    def evaluations(self) -> list[dict[str, Any]]:
        return [r for r in self.records if r.get("kind") == "evaluation"]


class Journal:
    """Appends records to, and reads, one ``journal.jsonl``."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def exists(self) -> bool:
        return self.path.exists() and self.path.stat().st_size > 0

    def append(self, record: dict[str, Any]) -> None:
        """Write one record as one line, flushed and fsynced before returning."""
        line = json.dumps(record, sort_keys=True, separators=(",", ":"), allow_nan=False) + "\n"
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())

    def read(self) -> JournalContents:
        """Every record, read-only. Raises BebopError at the first damaged complete line."""
        if not self.path.exists():
            return JournalContents([])
        data = self.path.read_bytes()
        records: list[dict[str, Any]] = []
        start, number = 0, 0
        while start < len(data):
            number += 1
            end = data.find(b"\n", start)
            if end < 0:  # no newline: a write that did not finish, unless all but the newline landed
                tail = data[start:]
                record = _parse(tail)
                if record is not None and _problem(record, records) is None:
                    return JournalContents(records + [record], b"")
                return JournalContents(records, tail)
            record = _parse(data[start:end])
            problem = "it is not JSON (finite numbers only) of an object with a kind" if record is None else _problem(record, records)
            if problem:
                self._damaged(number, problem)
            records.append(record)
            start = end + 1
        return JournalContents(records)

    def _damaged(self, number: int, problem: str) -> None:
        hint = ("; the journal was edited or corrupted, so the run cannot be resumed from it safely: restore the "
                "line, or remove it and every line after it to resume from the evaluations before it")
        raise BebopError([Diagnostic(str(self.path), number, 1, f"line {number} is damaged: {problem}{hint}")])

    def repair_torn_tail(self) -> int:
        """Move a torn last line aside (to ``journal.jsonl.torn``) so appending can go on, and
        end a complete last record that lacks only its newline. Returns the number of bytes
        moved aside (0 when there was no torn line)."""
        contents = self.read()
        if not contents.torn:
            if self.exists() and not self.path.read_bytes().endswith(b"\n"):
                with open(self.path, "ab") as f:
                    f.write(b"\n")
            return 0
        aside = self.path.with_name(self.path.name + ".torn")
        with open(aside, "ab") as f:
            f.write(contents.torn + b"\n")
            f.flush()
            os.fsync(f.fileno())
        with open(self.path, "r+b") as f:
            f.truncate(self.path.stat().st_size - len(contents.torn))
            f.flush()
            os.fsync(f.fileno())
        return len(contents.torn)


def _parse(line: bytes) -> dict[str, Any] | None:
    """A JSON object with a ``kind``, or None."""
    if len(line) > MAX_LINE_BYTES:
        return None
    try:
        record = json.loads(line, parse_constant=_not_finite, parse_float=_finite)
    except (ValueError, RecursionError):  # not JSON, not UTF-8, not finite, an integer past 4300 digits, too deep
        return None
    return record if isinstance(record, dict) and isinstance(record.get("kind"), str) else None


def _not_finite(text: str) -> float:
    raise ValueError(f"{text} is not a finite number")


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):  # 1e400
        raise ValueError(f"{text} is not a finite number")
    return value


# What replaying a run and writing its report read from each record (other fields may be there
# too), checked by hand: a JSON schema took 15-20 ms a record, minutes for a long run's journal.
_NUMBER = (int, float)
_HEADER = {"format": str, "tree_sha256": str, "config": dict, "parameters": list}
_EVALUATION = {"index": int, "stage": int, "params": dict, "value": _NUMBER, "steps": int, "cum_steps": int,
               "elapsed": _NUMBER, "episodes": list}
_VALIDATION = {"episodes": int, "success_rate": _NUMBER, "mean_dense_reward": _NUMBER, "seeds": list}
_OUTCOME = {"seed": int, "steps": int, "reward": _NUMBER, "success": bool, "status": str}  # an episode, a seed
_BATCH = {"first": int, "stage": int, "params": list}  # --parallel-evals: the sets proposed together
_RESULT = {"first": int, "slot": int, "episodes": list}  # one set's episodes, in before its turn


def _problem(record: dict[str, Any], before: list[dict[str, Any]]) -> str | None:
    """Why ``record`` cannot follow the records ``before`` it, or None."""
    if not before:
        if record["kind"] != "header" or record.get("format") != "bebop-journal":
            return "the first line of a journal is its header (kind 'header', format 'bebop-journal')"
        return _missing(record, _HEADER, "")
    if record["kind"] == "batch":
        problem = _missing(record, _BATCH, "")
        if problem is None and not all(isinstance(p, dict) for p in record["params"]):
            problem = "params of a batch is not a list of objects"
        if problem is None and record.get("best") is not None and not isinstance(record["best"], _NUMBER):
            problem = "best is not a number"
        return problem
    if record["kind"] == "result":
        return _missing(record, _RESULT, "") or next(filter(None, (
            _missing(e, _OUTCOME, f"episodes[{i}].") for i, e in enumerate(record["episodes"]))), None)
    if record["kind"] != "evaluation":
        return f"kind {record['kind']!r} where an evaluation record was expected"
    validation = record.get("validation")
    problem = (_missing(record, _EVALUATION, "")
               or next(filter(None, (_missing(e, _OUTCOME, f"episodes[{i}].")
                                     for i, e in enumerate(record["episodes"]))), None)
               or (None if validation is None else _missing(validation, _VALIDATION, "validation."))
               or (None if validation is None else next(filter(None, (
                   _missing(s, _OUTCOME, f"validation.seeds[{i}].") for i, s in enumerate(validation["seeds"]))), None)))
    if problem:
        return problem
    for name, value in record["params"].items():
        if not isinstance(value, (int, float, str)):
            return f"params.{name} is {value!r}, not a number or a string"
    expected = sum(1 for r in before if r["kind"] == "evaluation")
    if record["index"] != expected:
        return f"evaluation index {record['index']} where {expected} was expected (a repeated or missing line)"
    return None


def _missing(obj: Any, fields: dict[str, Any], prefix: str) -> str | None:
    """The first field of ``fields`` that ``obj`` lacks or has of another type, as a problem."""
    if not isinstance(obj, dict):
        return f"{prefix.rstrip('.') or 'the record'} is not an object"
    for name, kind in fields.items():
        value = obj.get(name)
        if (kind is bool) != isinstance(value, bool) or not isinstance(value, kind):
            kinds = kind if isinstance(kind, tuple) else (kind,)
            return f"{prefix}{name} is missing or not {' or '.join(_KIND_NAMES[k] for k in kinds)}"
    return None


_KIND_NAMES = {str: "a string", dict: "an object", list: "a list", int: "an integer", float: "a number",
               bool: "true or false"}

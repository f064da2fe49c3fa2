"""The run history: one JSON line per finished evaluation, on disk before the next starts.

The journal is the tuner's only memory. Each record is written with a single `write` of a
complete line, flushed and fsynced, so a crash or `kill -9` loses at most the evaluation
that was in progress. Reading tolerates (and cuts off) a torn last line. `--resume`
rebuilds the whole tuner state by replaying these records; nothing is pickled.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterator


class Journal:
    def __init__(self, path: str | Path):
        self.path = Path(path)

    def exists(self) -> bool:
        return self.path.exists() and self.path.stat().st_size > 0

    def append(self, record: dict[str, Any]) -> None:
        line = json.dumps(record, sort_keys=True, separators=(",", ":"), allow_nan=False) + "\n"
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())

    def records(self) -> list[dict[str, Any]]:
        """All complete records; a torn last line (from a crash mid-write) is removed."""
        if not self.path.exists():
            return []
        data = self.path.read_bytes()
        records, good_end = [], 0
        for raw in _lines(data):
            try:
                records.append(json.loads(raw))
            except json.JSONDecodeError:
                break
            good_end += len(raw) + 1
        if good_end < len(data):
            with open(self.path, "r+b") as f:
                f.truncate(good_end)
        return records


def _lines(data: bytes) -> Iterator[bytes]:
    start = 0
    while True:
        end = data.find(b"\n", start)
        if end < 0:
            return  # no newline: an incomplete line is never a record
        yield data[start:end]
        start = end + 1

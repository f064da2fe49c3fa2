"""The run folder: the one place that knows its files, writes them and reads them back.

    runs/lift-0/
      tree.json      the tree being tuned (the input)
      config.yaml    the effective settings
      journal.jsonl  every finished evaluation (the ground truth; :mod:`.journal`)
      tuned.json     the tree with the best parameters as defaults (``bebop run`` it)
      best.json      the best parameters alone (``bebop run tree.json --params best.json``)
      curve.csv      cumulative training steps vs the best tree's validation success and reward
      curve.png      the same, drawn
      summary.json   steps to 95 % validation success, best validation, totals, why it stopped

Everything but the journal and config.yaml is a convenience rewritten as the run goes, and
each is written atomically (a crash never leaves half a file). :func:`curve_rows` is the one
definition of the learning curve, used by the tuner as it runs and by ``bebop report`` on a
folder whose curve.csv is missing.
"""
from __future__ import annotations

import copy
import csv
import json
import math
from pathlib import Path
from typing import Any, Iterable

from bebop_dsl.errors import read_text
from bebop_dsl.jsonfile import parse_json
from bebop_dsl.treefile import dump_tree
from bebop_dsl.tuning.journal import Journal

SOLVED = 0.95  # validation success that counts as solved (the paper's steps-to-95 %)
CURVE_COLUMNS = ["evaluation", "stage", "cum_steps", "value", "best_value", "validation_success",
                 "validation_reward", "elapsed"]


def tuned_tree(tree: dict, values: dict[str, Any]) -> dict:
    """The tree with ``values`` as the defaults of its parameters."""
    result = copy.deepcopy(tree)
    for spec in result["parameters"]:
        if spec["name"] in values:
            spec["default"] = values[spec["name"]]
    return result


class CurveBuilder:
    """The learning curve, one row per evaluation, fed records in journal order.

    The best training value counts evaluations of the final stage only (earlier cascade stages
    score subtrees, not the whole tree); validation figures are those of the latest validated
    record, which is always of a new best tree.
    """

    def __init__(self, final_stage: int = 0):
        self.final_stage = final_stage
        self.rows: list[dict[str, Any]] = []
        self.best_value: float | None = None
        self.validation: dict[str, Any] | None = None

    def add(self, record: dict[str, Any]) -> dict[str, Any]:
        stage = record.get("stage", 0)
        if stage >= self.final_stage and (self.best_value is None or record["value"] > self.best_value):
            self.best_value = record["value"]
        self.validation = record.get("validation") or self.validation
        row = {"evaluation": len(self.rows) + 1, "stage": stage, "cum_steps": record["cum_steps"],
               "value": record["value"], "best_value": self.best_value,
               "validation_success": (self.validation or {}).get("success_rate"),
               "validation_reward": (self.validation or {}).get("mean_dense_reward"),
               "elapsed": round(record.get("elapsed") or 0.0, 3)}
        self.rows.append(row)
        return row


def curve_rows(records: Iterable[dict[str, Any]], final_stage: int = 0) -> list[dict[str, Any]]:
    """The curve of a run from its evaluation records."""
    builder = CurveBuilder(final_stage)
    for record in records:
        builder.add(record)
    return builder.rows


def steps_to_solved(records: Iterable[dict[str, Any]]) -> tuple[int, int] | None:
    """(cumulative training steps, 1-based evaluation) of the first validation ≥ 95 %."""
    for number, record in enumerate(records, start=1):
        validation = record.get("validation") or {}
        if validation.get("success_rate", 0.0) >= SOLVED:
            return record["cum_steps"], number
    return None


class RunFolder:
    """The files of one run folder (see the module docstring)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.journal = Journal(self.path / "journal.jsonl")

    def file(self, name: str) -> Path:
        return self.path / name

    # --- writing --------------------------------------------------------------------------
    def write_tree(self, tree: dict) -> None:
        dump_tree(tree, self.file("tree.json"))

    def write_best(self, tree: dict, values: dict[str, Any]) -> None:
        """best.json and tuned.json for the best values so far."""
        write_json(self.file("best.json"), {"params": values})
        dump_tree(tuned_tree(tree, values), self.file("tuned.json"))

    def write_curve(self, rows: list[dict[str, Any]]) -> None:
        path = self.file("curve.csv")
        tmp = path.with_name(path.name + ".tmp")
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=CURVE_COLUMNS)
            writer.writeheader()
            writer.writerows(rows)
        tmp.replace(path)

    def write_curve_plot(self, rows: list[dict[str, Any]], title: str = "") -> None:
        plot_curve(rows, self.file("curve.png"), title)

    def write_summary(self, summary: dict[str, Any]) -> None:
        write_json(self.file("summary.json"), summary)

    # --- reading --------------------------------------------------------------------------
    def read_json(self, name: str) -> Any | None:
        """A JSON file of the folder, None when it is not there."""
        path = self.file(name)
        if not path.exists():
            return None
        return parse_json(read_text(str(path)), str(path))

    def read_curve(self) -> list[dict[str, Any]]:
        """curve.csv as rows of numbers (empty cells: None); [] when missing or unreadable."""
        path = self.file("curve.csv")
        if not path.exists():
            return []
        try:
            with open(path, newline="", encoding="utf-8") as f:
                rows = [{k: _number(v) for k, v in row.items() if k in CURVE_COLUMNS} for row in csv.DictReader(f)]
        except (OSError, UnicodeDecodeError, ValueError, csv.Error):
            return []  # a convenience file: the journal rebuilds it
        return rows if all(r.get("cum_steps") is not None for r in rows) else []


def _number(text: str | None) -> float | int | None:
    if text is None or text == "":
        return None
    value = float(text)
    return int(value) if value.is_integer() and "." not in text and "e" not in text.lower() else value


def write_json(path: Path, data: Any) -> None:
    """Write JSON atomically: a crash never leaves half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    tmp.replace(path)


def plot_curve(curve: list[dict[str, Any]], path: Path, title: str = "") -> None:
    """Validation success and reward of the best tree vs cumulative training steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [row["cum_steps"] for row in curve]
    success = [row["validation_success"] if row["validation_success"] is not None else math.nan for row in curve]
    reward = [row["validation_reward"] if row["validation_reward"] is not None else math.nan for row in curve]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    ax.step(steps, success, where="post", color="tab:blue", label="validation success")
    ax.set_xlabel("training steps")
    ax.set_ylabel("validation success", color="tab:blue")
    ax.set_ylim(-0.02, 1.02)
    ax.axhline(SOLVED, color="tab:blue", linestyle=":", linewidth=0.8)
    twin = ax.twinx()
    twin.step(steps, reward, where="post", color="tab:orange", label="validation reward")
    twin.set_ylabel("validation reward", color="tab:orange")
    ax.set_title(f"bebop tune {title}".strip())
    fig.tight_layout()
    tmp = path.with_name(path.stem + ".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(path)

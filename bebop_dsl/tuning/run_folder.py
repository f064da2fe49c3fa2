"""The run folder: the one place that knows its files, writes them and reads them back.

    runs/lift-0/
      tree.json      the tree being tuned (the input)
      config.yaml    the effective settings
      journal.jsonl  every finished evaluation (the ground truth; :mod:`.journal`)
      tuned.json     the tree with the best parameters as defaults (``bebop run`` it)
      best.json      the best parameters alone (``bebop run tree.json --params best.json``)
      curve.csv      cumulative training steps vs the best tree's validation success and reward
      curve.png      the same, drawn
      summary.json   steps to 95 % validation success and to a confirmed 95 %, the candidates'
                     validation and confirmation figures, the held-out figure, totals, why it stopped
      heldout.json   the final tree on the held-out seeds: its episodes and success with its Wilson bounds

and, while a run goes or after one crashed, ``.lock`` (held by the tuner that owns the folder),
``journal.jsonl.torn`` (the bytes of a record a crash cut short) and ``peer/`` (the working
files of an optimizer that keeps some, such as SMAC3).

What each line of the journal and summary.json is, is :mod:`.records` (re-exported here):
:class:`Header`, :class:`Evaluation` with its :class:`Validation`, :class:`Batch`,
:class:`BatchResult`, :class:`Summary` with its :class:`Candidate` and :class:`SuccessRate`
figures, and :class:`HeldOut`. The tuner, ``bebop report``, ``bebop tune`` and the
bench scripts read and write a run only through :class:`RunFolder`.

Everything but the journal and config.yaml is a convenience rewritten as the run goes, and
each is written atomically (a crash never leaves half a file). :func:`curve_rows` is the one
definition of the learning curve, used by the tuner as it runs and by ``bebop report`` on a
folder whose curve.csv is missing.
"""
from __future__ import annotations

import copy
import csv
import io
import json
import math
import os
import stat
from pathlib import Path
from typing import IO, Any, Iterable

from bebop_dsl.bounds import wilson
from bebop_dsl.errors import BebopError, Diagnostic, read_text
from bebop_dsl.files import write_file
from bebop_dsl.jsonfile import parse_json
from bebop_dsl.limits import MAX_CONFIG_BYTES
from bebop_dsl.treefile import dump_tree, load_tree
from bebop_dsl.tuning.cascade import cascade
from bebop_dsl.tuning.config import TuneConfig, load_config, save_config
from bebop_dsl.tuning.journal import Journal, JournalContents
from bebop_dsl.tuning.records import (Batch, BatchResult, Candidate, Evaluation, Header, HeldOut, Record,
                                      RecordError, SeedOutcome, SuccessRate, Summary, Timing, Validation)
from bebop_dsl.yamlfile import parse_settings

__all__ = ["RunFolder", "CurveBuilder", "curve_rows", "steps_to_solved", "best_evaluation", "final_rank", "tuned_tree",
           "plot_curve", "write_json", "SOLVED", "CURVE_COLUMNS", "JournalContents", "Record", "RecordError",
           "Header", "Evaluation", "Validation", "SeedOutcome", "Timing", "Batch", "BatchResult", "Summary",
           "Candidate", "SuccessRate", "HeldOut"]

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
        self.validation: Validation | None = None

    def add(self, record: Evaluation) -> dict[str, Any]:
        if record.stage >= self.final_stage and (self.best_value is None or record.value > self.best_value):
            self.best_value = record.value
        self.validation = record.validation or self.validation
        row = {"evaluation": len(self.rows) + 1, "stage": record.stage, "cum_steps": record.cum_steps,
               "value": record.value, "best_value": self.best_value,
               "validation_success": self.validation.success_rate if self.validation else None,
               "validation_reward": self.validation.mean_dense_reward if self.validation else None,
               "elapsed": round(record.elapsed or 0.0, 3)}
        self.rows.append(row)
        return row


def curve_rows(records: Iterable[Evaluation], final_stage: int = 0) -> list[dict[str, Any]]:
    """The curve of a run from its evaluation records."""
    builder = CurveBuilder(final_stage)
    for record in records:
        builder.add(record)
    return builder.rows


def steps_to_solved(records: Iterable[Evaluation]) -> tuple[int, int] | None:
    """(cumulative training steps, 1-based evaluation) of the first validation ≥ 95 %."""
    for number, record in enumerate(records, start=1):
        if record.validation is not None and record.validation.success_rate >= SOLVED:
            return record.cum_steps, number
    return None


def final_rank(record: Evaluation) -> float:
    """How a validated record ranks for the final tree: the 95 % Wilson lower bound of its
    validation and confirmation episodes pooled. A tree's training reward, from a few training
    episodes, picks which trees are validated; it does not pick the final one, since a later,
    luckier reward would replace a tree that held on 120 seeds by one that holds on fewer. The
    bound rather than the rate, so 20 of 20 does not outrank 111 of 120."""
    successes, episodes = record.validation.successes, record.validation.episodes
    if record.confirmation is not None:
        successes += record.confirmation.successes
        episodes += record.confirmation.episodes
    return wilson(successes, episodes)[0]


def best_evaluation(records: list[Evaluation]) -> Evaluation | None:
    """The record of the final tree: the validated one of the highest :func:`final_rank` (the
    later one on a tie), else the best-scoring one (a run not validated yet), else None."""
    best = None
    for record in records:
        if record.validation is not None and (best is None or final_rank(record) >= final_rank(best)):
            best = record
    if best is not None:
        return best
    return max(records, key=lambda r: r.value) if records else None


class RunFolder:
    """The files of one run folder (see the module docstring)."""

    # The files' names, for finding run folders (``runs.glob(f"*/{RunFolder.SUMMARY}")``); a
    # folder's own paths are the properties below.
    TREE = "tree.json"
    CONFIG = "config.yaml"
    JOURNAL = "journal.jsonl"
    TORN = "journal.jsonl.torn"
    TUNED = "tuned.json"
    BEST = "best.json"
    CURVE = "curve.csv"
    CURVE_PLOT = "curve.png"
    SUMMARY = "summary.json"
    HELDOUT = "heldout.json"
    LOCK = ".lock"
    OPTIMIZER_DIR = "peer"

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.journal = Journal(self.journal_file, self.torn_file)

    # --- where everything is ------------------------------------------------------------------
    @property
    def tree_file(self) -> Path:
        return self.path / self.TREE

    @property
    def config_file(self) -> Path:
        return self.path / self.CONFIG

    @property
    def journal_file(self) -> Path:
        return self.path / self.JOURNAL

    @property
    def torn_file(self) -> Path:
        return self.path / self.TORN

    @property
    def tuned_file(self) -> Path:
        return self.path / self.TUNED

    @property
    def best_file(self) -> Path:
        return self.path / self.BEST

    @property
    def curve_file(self) -> Path:
        return self.path / self.CURVE

    @property
    def curve_plot_file(self) -> Path:
        return self.path / self.CURVE_PLOT

    @property
    def summary_file(self) -> Path:
        return self.path / self.SUMMARY

    @property
    def heldout_file(self) -> Path:
        return self.path / self.HELDOUT

    @property
    def lock_file(self) -> Path:
        return self.path / self.LOCK

    @property
    def optimizer_dir(self) -> Path:
        """Working files of an optimizer that keeps some (SMAC3); what the run needs is in the journal."""
        return self.path / self.OPTIMIZER_DIR

    # --- owning the folder --------------------------------------------------------------------
    def lock(self) -> IO:
        """Create the folder and hold it for this process (the returned file; closing it lets
        go): two tuners appending to one journal would interleave their records. The lock goes
        with the process, even after kill -9."""
        import fcntl

        self.path.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.lock_file, os.O_WRONLY | os.O_CREAT | os.O_NONBLOCK, 0o666)  # a FIFO there: no wait
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            os.close(fd)
            raise BebopError([Diagnostic(str(self.lock_file), None, None, "is not a regular file; remove it")])
        handle = os.fdopen(fd, "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            raise BebopError([Diagnostic(str(self.path), None, None,
                                         "another bebop tune is running in this run folder")]) from None
        return handle

    # --- writing ------------------------------------------------------------------------------
    def append(self, record: Record) -> None:
        """Journal one record (on disk when this returns)."""
        self.journal.append(record)

    def repair_torn_tail(self) -> int:
        """Before a resumed run appends: a torn last line of the journal goes to torn_file
        (see :meth:`.journal.Journal.repair_torn_tail`); the number of bytes moved."""
        return self.journal.repair_torn_tail()

    def write_tree(self, tree: dict) -> None:
        dump_tree(tree, self.tree_file)

    def write_config(self, config: TuneConfig) -> None:
        save_config(config, self.config_file)

    def write_best(self, tree: dict, values: dict[str, Any]) -> None:
        """best.json and tuned.json for the best values so far."""
        write_json(self.best_file, {"params": values})
        dump_tree(tuned_tree(tree, values), self.tuned_file)

    def write_curve(self, rows: list[dict[str, Any]]) -> None:
        text = io.StringIO(newline="")
        writer = csv.DictWriter(text, fieldnames=CURVE_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
        write_file(self.curve_file, text.getvalue())

    def write_curve_plot(self, rows: list[dict[str, Any]], title: str = "") -> None:
        plot_curve(rows, self.curve_plot_file, title)

    def write_summary(self, summary: Summary) -> None:
        write_json(self.summary_file, summary.to_json())

    def write_heldout(self, heldout: HeldOut) -> None:
        write_json(self.heldout_file, heldout.to_json())

    # --- reading ------------------------------------------------------------------------------
    def has_journal(self) -> bool:
        """Whether a journal with at least one byte is there (a run was started here)."""
        return self.journal.exists()

    def read_journal(self) -> JournalContents:
        """Every record of the journal, read-only (BebopError at a damaged line; see :mod:`.journal`)."""
        return self.journal.read()

    def read_header(self) -> Header | None:
        """The journal's header alone (cheap on a long journal); None without a journal."""
        return self.journal.read_header()

    def read_tree(self, validate: bool = True) -> dict:
        """tree.json, checked as every tree is (``validate=False``: the JSON as it is, for a
        run of older code); BebopError when the folder has none: it is not a run folder."""
        if not self.tree_file.exists():
            raise BebopError([Diagnostic(str(self.path), None, None,
                                         "not a tuning run folder: it has no tree.json (make one with `bebop tune`)")])
        return load_tree(self.tree_file) if validate else self._read_json(self.tree_file)

    def read_config(self, changes: dict[str, Any] | None = None) -> TuneConfig | None:
        """config.yaml as the settings to resume with (checked like --config), with ``changes``
        (flags) applied; None without one."""
        return load_config(self.config_file, changes) if os.path.lexists(self.config_file) else None

    def read_config_file(self) -> dict[str, Any] | None:
        """config.yaml as it was written, unchecked (a run of older code may have other
        settings); None when it is missing or not a mapping."""
        if not os.path.lexists(self.config_file):
            return None
        path = str(self.config_file)
        data, _ = parse_settings(read_text(path, MAX_CONFIG_BYTES, "a settings file"), path)
        return data if isinstance(data, dict) else None

    def recorded_config(self, header: Header | None) -> tuple[dict[str, Any], str]:
        """The run's settings and where they come from: config.yaml (the effective settings),
        else the journal header's (what the run started with), else none."""
        data = self.read_config_file()
        if data is not None:
            return data, self.CONFIG
        if header is not None:
            return header.config, "journal header"
        return {}, "none"

    def read_summary(self) -> Summary | None:
        """summary.json; None while the run has none (it is written when a run stops).
        BebopError when it is not JSON or not a run summary."""
        if not self.summary_file.exists():
            return None
        data = self._read_json(self.summary_file)
        try:
            return Summary.from_json(data)
        except RecordError as err:
            raise BebopError([Diagnostic(str(self.summary_file), 1, 1, f"not a run summary: {err}")]) from None

    def read_heldout(self) -> HeldOut | None:
        """heldout.json; None when the run has none (it is written when a run ends, and by
        ``bebop evaluate``). BebopError when it is not JSON or not a held-out record."""
        if not self.heldout_file.exists():
            return None
        data = self._read_json(self.heldout_file)
        try:
            return HeldOut.from_json(data)
        except RecordError as err:
            raise BebopError([Diagnostic(str(self.heldout_file), 1, 1, f"not a held-out record: {err}")]) from None

    def read_best(self) -> dict[str, Any] | None:
        """The parameters of best.json; None when it is missing or holds none."""
        if not self.best_file.exists():
            return None
        data = self._read_json(self.best_file)
        return data["params"] if isinstance(data, dict) and isinstance(data.get("params"), dict) else None

    def best_values(self, tree: dict, best: Evaluation | None) -> tuple[dict[str, Any], str]:
        """Every parameter's best value so far and where it comes from: best.json, else the
        best journal record (:func:`best_evaluation`), else the tree's defaults."""
        defaults = {p["name"]: p.get("default") for p in tree.get("parameters", [])}
        written = self.read_best()
        if written is not None:
            return dict(defaults, **written), self.BEST
        if best is not None:
            return dict(defaults, **best.params), f"evaluation {best.index + 1} in {self.JOURNAL}"
        return defaults, "the tree's defaults (no evaluation yet)"

    def read_curve(self) -> list[dict[str, Any]]:
        """curve.csv as rows of numbers (empty cells: None); [] when missing, unreadable or
        not a curve bebop writes (a fraction above 1, as a curve in percent has, a negative
        step count, a number that is not finite): the journal rebuilds it."""
        path = self.curve_file
        if not os.path.lexists(path):
            return []
        try:
            text = read_text(str(path))
            rows = [{k: _number(v) for k, v in row.items() if k in CURVE_COLUMNS}
                    for row in csv.DictReader(io.StringIO(text, newline=""))]
        except (BebopError, ValueError, csv.Error):
            return []  # a convenience file: the journal rebuilds it
        return rows if all(_curve_row(r) for r in rows) else []

    def learning_curve(self, tree: dict, config: dict[str, Any],
                       records: list[Evaluation]) -> tuple[list[dict[str, Any]], str]:
        """The curve and where it comes from: curve.csv, else rebuilt from the journal's
        ``records`` (``tree`` and ``config`` say which stage is the whole tree)."""
        rows = self.read_curve()
        if rows or not records:
            return rows, self.CURVE
        final_stage = len(cascade(tree)) - 1 if config.get("cascaded") else 0
        return curve_rows(records, final_stage), self.JOURNAL

    def _read_json(self, path: Path) -> Any:
        return parse_json(read_text(str(path)), str(path))


def _number(text: str | None) -> float | int | None:
    if text is None or text == "":
        return None
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text} is not a finite number")
    return int(value) if value.is_integer() and "." not in text and "e" not in text.lower() else value


def _curve_row(row: dict[str, Any]) -> bool:
    """Whether a row read from curve.csv is one bebop could have written."""
    def whole(key, low):
        return isinstance(row.get(key), int) and row[key] >= low

    success = row.get("validation_success")
    return ((row.get("evaluation") is None or whole("evaluation", 1)) and (row.get("stage") is None or whole("stage", 0))
            and whole("cum_steps", 0)
            and (success is None or 0 <= success <= 1) and (row.get("elapsed") is None or row["elapsed"] >= 0))


def write_json(path: Path, data: Any) -> None:
    """Write JSON atomically: a crash never leaves half a file."""
    write_file(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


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
    picture = io.BytesIO()
    fig.savefig(picture, format="png")
    plt.close(fig)
    write_file(path, picture.getvalue())

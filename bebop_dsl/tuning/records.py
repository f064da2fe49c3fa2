"""What a run folder's records are: one frozen dataclass per kind, each with ``to_json()`` and
``from_json()``.

The journal (``journal.jsonl``, :mod:`.journal`) is a sequence of these, one JSON object a
line, told apart by their ``kind``:

- :class:`Header` (``header``): the first line; the tree's digest, the configuration and the
  parameter names the run was started with;
- :class:`Evaluation` (``evaluation``): one finished parameter set: its training episodes, its
  value, the cumulative steps and, for a new best tree, its :class:`Validation` (and, for one
  that passed validation under the confirmed protocol, its confirmation, a Validation on the
  confirmation seeds);
- :class:`Batch` (``batch``): with ``--parallel-evals``, the parameter sets proposed together
  and the best value they are judged against;
- :class:`BatchResult` (``result``): one set's episodes, in before its turn in the batch.

:class:`Summary` is what ``summary.json`` holds, with a :class:`Candidate` for each new best
played on the confirmation seeds and the final tree's :class:`HeldOut` figure; ``heldout.json``
holds the :class:`HeldOut` record with its episodes. Every success figure a run reports is a
:class:`SuccessRate`: successes of episodes with the Wilson 95 % interval. Run folders are read through
:class:`~.run_folder.RunFolder`, which knows where each record is kept.

``from_json`` checks the fields that replaying a run and writing its report read (other
fields may be there too, and are ignored) and raises :class:`RecordError` with the problem,
which the reader reports at the record's file and line. Values are kept exactly as JSON gave
them (an integer stays an integer, a float the same float), so ``to_json()`` of a record read
back is the object that was written, and a resumed run replays the very values an
uninterrupted one observed. Training episodes are kept as the JSON objects
:meth:`~bebop_dsl.runtime.policy.EpisodeResult.to_json` made (checked for the fields the
tuner and the report read); everything else is typed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping, Union

from bebop_dsl.bounds import wilson

JOURNAL_FORMAT = "bebop-journal"
JOURNAL_VERSION = 1


class RecordError(ValueError):
    """A JSON object that is not a record of its kind; the message is the problem."""


# --- checking fields -----------------------------------------------------------------------

_NUMBER = (int, float)
_KIND_NAMES = {str: "a string", dict: "an object", list: "a list", int: "an integer", float: "a number",
               bool: "true or false"}
# What an episode or a validation seed must have (a training episode has more, all kept).
_OUTCOME = {"seed": int, "steps": int, "reward": _NUMBER, "success": bool, "status": str}


def _missing(obj: Any, fields: Mapping[str, Any], prefix: str) -> str | None:
    """The first field of ``fields`` that ``obj`` lacks or has of another type, as a problem."""
    if not isinstance(obj, dict):
        return f"{prefix.rstrip('.') or 'the record'} is not an object"
    for name, kind in fields.items():
        value = obj.get(name)
        if (kind is bool) != isinstance(value, bool) or not isinstance(value, kind):
            kinds = kind if isinstance(kind, tuple) else (kind,)
            return f"{prefix}{name} is missing or not {' or '.join(_KIND_NAMES[k] for k in kinds)}"
    return None


def _require(obj: Any, fields: Mapping[str, Any], prefix: str = "") -> None:
    problem = _missing(obj, fields, prefix)
    if problem:
        raise RecordError(problem)


def _optional_number(obj: dict, name: str, prefix: str, integer: bool = False) -> int | float | None:
    """``obj[name]`` when it is a number (an integer with ``integer``), None when absent or null."""
    value = obj.get(name)
    kind = int if integer else _NUMBER
    if value is not None and (isinstance(value, bool) or not isinstance(value, kind)):
        raise RecordError(f"{prefix}{name} is not {'an integer' if integer else 'a number'}")
    return value


def _episodes(items: list, prefix: str) -> tuple[dict, ...]:
    for i, episode in enumerate(items):
        _require(episode, _OUTCOME, f"{prefix}[{i}].")
    return tuple(items)


def _drop_none(data: dict[str, Any], *names: str) -> dict[str, Any]:
    """``data`` without the named keys whose value is None (fields older records lack)."""
    return {k: v for k, v in data.items() if not (k in names and v is None)}


# --- validation ----------------------------------------------------------------------------

@dataclass(frozen=True)
class SeedOutcome:
    """One held-out validation episode of the best tree."""

    seed: int
    success: bool
    reward: float  # the environment's dense reward, without the training penalties
    steps: int
    status: str
    fault: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"seed": self.seed, "success": self.success, "reward": self.reward, "steps": self.steps,
                "status": self.status, "fault": self.fault}

    @classmethod
    def from_json(cls, data: Any, prefix: str = "") -> "SeedOutcome":
        _require(data, _OUTCOME, prefix)
        fault = data.get("fault")
        if fault is not None and not isinstance(fault, str):
            raise RecordError(f"{prefix}fault is not a string")
        return cls(data["seed"], data["success"], data["reward"], data["steps"], data["status"], fault)


@dataclass(frozen=True)
class SuccessRate:
    """``successes`` of ``episodes`` and the Wilson score 95 % interval (``low``, ``high``) of
    the success rate; ``first_seed`` names the seeds (``first_seed`` … ``first_seed +
    episodes − 1``) when the figure is of one consecutive set."""

    successes: int
    episodes: int
    low: float
    high: float
    first_seed: int | None = None

    @classmethod
    def of(cls, successes: int, episodes: int, first_seed: int | None = None) -> "SuccessRate":
        low, high = wilson(successes, episodes)
        return cls(successes, episodes, low, high, first_seed)

    @property
    def rate(self) -> float:
        return self.successes / self.episodes if self.episodes else 0.0

    def to_json(self) -> dict[str, Any]:
        return _drop_none({"successes": self.successes, "episodes": self.episodes, "success_rate": self.rate,
                           "low": self.low, "high": self.high, "first_seed": self.first_seed}, "first_seed")

    @classmethod
    def from_json(cls, data: Any, prefix: str = "") -> "SuccessRate":
        _require(data, {"successes": int, "episodes": int, "low": _NUMBER, "high": _NUMBER}, prefix)
        if not 0 <= data["successes"] <= data["episodes"]:
            raise RecordError(f"{prefix}successes is not between 0 and episodes")
        return cls(data["successes"], data["episodes"], data["low"], data["high"],
                   _optional_number(data, "first_seed", prefix, integer=True))


# The figures of a validation besides the required ones; older records may lack some, and the
# goal and environment rates are there only when every episode was judged that way.
_VALIDATION_FIGURES = ("mean_reward", "mean_steps", "total_steps", "faults", "goal_success_rate",
                       "env_success_rate")


@dataclass(frozen=True)
class Validation:
    """The best tree so far played on the held-out seeds (what
    :func:`~bebop_dsl.runtime.policy.summarize` says of them, and each seed)."""

    episodes: int
    success_rate: float
    mean_dense_reward: float
    seeds: tuple[SeedOutcome, ...]
    mean_reward: float | None = None
    mean_steps: float | None = None
    total_steps: int | None = None
    faults: int | None = None
    goal_success_rate: float | None = None
    env_success_rate: float | None = None

    def to_json(self) -> dict[str, Any]:
        data = {"episodes": self.episodes, "success_rate": self.success_rate,
                "mean_dense_reward": self.mean_dense_reward, "seeds": [s.to_json() for s in self.seeds],
                **{name: getattr(self, name) for name in _VALIDATION_FIGURES}}
        return _drop_none(data, *_VALIDATION_FIGURES)

    @property
    def successes(self) -> int:
        """How many episodes succeeded (from the seeds; the rate's, in a record without them)."""
        return sum(s.success for s in self.seeds) if self.seeds else round(self.success_rate * self.episodes)

    def rate(self) -> SuccessRate:
        """The success figure with its Wilson bounds."""
        return SuccessRate.of(self.successes, self.episodes, self.seeds[0].seed if self.seeds else None)

    @classmethod
    def from_json(cls, data: Any, prefix: str = "validation.") -> "Validation":
        _require(data, {"episodes": int, "success_rate": _NUMBER, "mean_dense_reward": _NUMBER, "seeds": list},
                 prefix)
        seeds = tuple(SeedOutcome.from_json(s, f"{prefix}seeds[{i}].") for i, s in enumerate(data["seeds"]))
        if data["episodes"] < 1 or (seeds and len(seeds) != data["episodes"]):
            raise RecordError(f"{prefix}episodes is not the number of its seeds (at least 1)")
        if not 0 <= data["success_rate"] <= 1:
            raise RecordError(f"{prefix}success_rate is not between 0 and 1")
        figures = {name: _optional_number(data, name, prefix, integer=name in ("total_steps", "faults"))
                   for name in _VALIDATION_FIGURES}
        return cls(data["episodes"], data["success_rate"], data["mean_dense_reward"], seeds, **figures)


# --- journal records -----------------------------------------------------------------------

@dataclass(frozen=True)
class Header:
    """The journal's first line: what the run was started with, so a resume can check it."""

    kind: ClassVar[str] = "header"

    tree_sha256: str
    config: dict[str, Any]  # every setting by name (TuneConfig.to_dict())
    parameters: tuple[str, ...]  # the learnable parameters' names
    version: int = JOURNAL_VERSION

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "format": JOURNAL_FORMAT, "version": self.version,
                "tree_sha256": self.tree_sha256, "config": self.config, "parameters": list(self.parameters)}

    @classmethod
    def from_json(cls, data: Any) -> "Header":
        if not isinstance(data, dict) or data.get("kind") != "header" or data.get("format") != JOURNAL_FORMAT:
            raise RecordError("the first line of a journal is its header (kind 'header', format 'bebop-journal')")
        _require(data, {"format": str, "tree_sha256": str, "config": dict, "parameters": list})
        version = data.get("version", JOURNAL_VERSION)
        return cls(data["tree_sha256"], data["config"], tuple(data["parameters"]), version)


@dataclass(frozen=True)
class Timing:
    """Where an evaluation's wall time went besides its episodes (seconds, rounded)."""

    suggest: float
    validation: float
    confirmation: float | None = None  # there when the evaluation was played on the confirmation seeds

    def to_json(self) -> dict[str, Any]:
        return _drop_none({"suggest": self.suggest, "validation": self.validation,
                           "confirmation": self.confirmation}, "confirmation")

    @classmethod
    def from_json(cls, data: Any) -> "Timing":
        _require(data, {"suggest": _NUMBER, "validation": _NUMBER}, "seconds.")
        return cls(data["suggest"], data["validation"], _optional_number(data, "confirmation", "seconds."))


@dataclass(frozen=True)
class Evaluation:
    """One finished parameter set: the journal's unit of progress.

    ``index`` counts evaluations from 0 across stages; ``params`` are the stage's own
    parameters (the rest take defaults or earlier stages' best); ``value`` is the mean training
    reward the optimizer observed; ``validation`` is there when the set was a new best tree,
    ``confirmation`` when it was also played on the confirmation seeds (protocol confirmed; those
    episodes are not training steps). ``batch`` and ``slot`` place it in its ``--parallel-evals`` batch (None otherwise);
    ``seconds`` is None in journals written before it was recorded.
    """

    kind: ClassVar[str] = "evaluation"

    index: int
    stage: int
    params: dict[str, int | float | str]
    value: float
    steps: int
    cum_steps: int
    elapsed: float  # wall seconds since the run started (across resumes)
    episodes: tuple[dict[str, Any], ...]  # the training episodes, as EpisodeResult.to_json wrote them
    validation: Validation | None = None
    seconds: Timing | None = None
    batch: int | None = None  # the index of its batch's first evaluation
    slot: int | None = None  # its place in that batch
    confirmation: Validation | None = None

    def to_json(self) -> dict[str, Any]:
        data = {"kind": self.kind, "index": self.index, "stage": self.stage, "params": self.params,
                "value": self.value, "steps": self.steps, "cum_steps": self.cum_steps,
                "validation": self.validation.to_json() if self.validation is not None else None,
                "episodes": list(self.episodes), "elapsed": self.elapsed,
                "seconds": self.seconds.to_json() if self.seconds is not None else None,
                "batch": self.batch, "slot": self.slot,
                "confirmation": self.confirmation.to_json() if self.confirmation is not None else None}
        return _drop_none(data, "seconds", "batch", "slot", "confirmation")

    @classmethod
    def from_json(cls, data: Any) -> "Evaluation":
        _require(data, {"index": int, "stage": int, "params": dict, "value": _NUMBER, "steps": int,
                        "cum_steps": int, "elapsed": _NUMBER, "episodes": list})
        episodes = _episodes(data["episodes"], "episodes")
        validation = Validation.from_json(data["validation"]) if data.get("validation") is not None else None
        for name, value in data["params"].items():
            if isinstance(value, bool) or not isinstance(value, (int, float, str)):  # JSON's true is Python's 1
                raise RecordError(f"params.{name} is {value!r}, not a number or a string")
        seconds = Timing.from_json(data["seconds"]) if data.get("seconds") is not None else None
        batch = _optional_number(data, "batch", "", integer=True)
        slot = _optional_number(data, "slot", "", integer=True)
        confirmation = data.get("confirmation")
        if confirmation is not None:
            if validation is None:
                raise RecordError("confirmation without a validation")
            confirmation = Validation.from_json(confirmation, "confirmation.")
        return cls(data["index"], data["stage"], data["params"], data["value"], data["steps"], data["cum_steps"],
                   data["elapsed"], episodes, validation, seconds, batch, slot, confirmation)


@dataclass(frozen=True)
class Batch:
    """``--parallel-evals``: the parameter sets proposed together, journaled before any is
    played, and the best value (from before the batch) their episodes are judged against."""

    kind: ClassVar[str] = "batch"

    first: int  # the index the batch's first evaluation gets
    stage: int
    params: tuple[dict[str, Any], ...]
    best: float | None

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "first": self.first, "stage": self.stage, "params": list(self.params),
                "best": self.best}

    @classmethod
    def from_json(cls, data: Any) -> "Batch":
        _require(data, {"first": int, "stage": int, "params": list})
        if not all(isinstance(p, dict) for p in data["params"]):
            raise RecordError("params of a batch is not a list of objects")
        for k, params in enumerate(data["params"]):
            for name, value in params.items():
                if isinstance(value, bool) or not isinstance(value, (int, float, str)):
                    raise RecordError(f"params[{k}].{name} is {value!r}, not a number or a string")
        best = data.get("best")
        if best is not None and not isinstance(best, _NUMBER):
            raise RecordError("best is not a number")
        return cls(data["first"], data["stage"], tuple(data["params"]), best)


@dataclass(frozen=True)
class BatchResult:
    """One set of a batch whose episodes were in before its turn: kept until it is observed."""

    kind: ClassVar[str] = "result"

    first: int  # its batch's first evaluation
    slot: int
    episodes: tuple[dict[str, Any], ...]

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "first": self.first, "slot": self.slot, "episodes": list(self.episodes)}

    @classmethod
    def from_json(cls, data: Any) -> "BatchResult":
        _require(data, {"first": int, "slot": int, "episodes": list})
        return cls(data["first"], data["slot"], _episodes(data["episodes"], "episodes"))


Record = Union[Header, Evaluation, Batch, BatchResult]
_AFTER_HEADER = {cls.kind: cls for cls in (Evaluation, Batch, BatchResult)}


def record_from_json(data: dict[str, Any]) -> Record:
    """A record that follows the header, by its ``kind``; RecordError when it is none."""
    cls = _AFTER_HEADER.get(data["kind"])
    if cls is None:
        raise RecordError(f"kind {data['kind']!r} where an evaluation record was expected")
    return cls.from_json(data)


# --- held-out and summary.json -------------------------------------------------------------

@dataclass(frozen=True)
class Candidate:
    """A new best that passed validation and was played on the confirmation seeds: where
    (``evaluation``, 0-based, and the cumulative training ``steps``), and both figures."""

    evaluation: int
    steps: int
    validation: SuccessRate
    confirmation: SuccessRate

    def to_json(self) -> dict[str, Any]:
        return {"evaluation": self.evaluation, "steps": self.steps, "validation": self.validation.to_json(),
                "confirmation": self.confirmation.to_json()}

    @classmethod
    def from_json(cls, data: Any, prefix: str = "") -> "Candidate":
        _require(data, {"evaluation": int, "steps": int, "validation": dict, "confirmation": dict}, prefix)
        return cls(data["evaluation"], data["steps"], SuccessRate.from_json(data["validation"], f"{prefix}validation."),
                   SuccessRate.from_json(data["confirmation"], f"{prefix}confirmation."))


@dataclass(frozen=True)
class HeldOut:
    """The final tree played on the held-out seeds (``heldout.json``): the values it was played
    with (every learnable parameter), after how many of the journal's evaluations, and its
    episodes. ``rate()`` is its success with the Wilson bounds."""

    kind: ClassVar[str] = "heldout"

    evaluations: int
    params: dict[str, Any]
    result: Validation

    def rate(self) -> SuccessRate:
        return self.result.rate()

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "evaluations": self.evaluations, "params": self.params,
                "result": self.result.to_json(), "success": self.rate().to_json()}

    @classmethod
    def from_json(cls, data: Any) -> "HeldOut":
        _require(data, {"evaluations": int, "params": dict, "result": dict})
        if data.get("kind") != cls.kind:
            raise RecordError("kind is not 'heldout'")
        return cls(data["evaluations"], data["params"], Validation.from_json(data["result"], "result."))


PROTOCOLS = ("confirmed", "paper")


@dataclass(frozen=True)
class Summary:
    """What ``summary.json`` holds: why the run stopped, its totals, the best parameters, and
    its success figures: steps to 95 % validation success by the paper's rule (``steps_to_95``),
    the candidates played on the confirmation seeds and the first of them confirmed at 95 %
    (``confirmed``, at ``steps_to_confirmed``), and the final tree on the held-out seeds.
    ``protocol`` says which rule ``solved`` follows (None: a summary from before protocols,
    the paper's)."""

    stopped: str | None
    evaluations: int
    training_steps: int
    wall_seconds: float
    best_training_reward: float | None
    best_validation: Validation | None
    steps_to_95: int | None
    best_params: dict[str, Any]
    protocol: str | None = None
    steps_to_confirmed: int | None = None
    confirmed: Candidate | None = None
    candidates: tuple[Candidate, ...] = ()
    heldout: SuccessRate | None = None

    @property
    def solved(self) -> bool:
        if self.protocol == "confirmed":
            return self.steps_to_confirmed is not None
        return self.steps_to_95 is not None

    @property
    def steps_to_solved(self) -> int | None:
        """The steps at which the run counts as solved by its protocol."""
        return self.steps_to_confirmed if self.protocol == "confirmed" else self.steps_to_95

    def to_json(self) -> dict[str, Any]:
        data = {"stopped": self.stopped, "evaluations": self.evaluations, "training_steps": self.training_steps,
                "wall_seconds": self.wall_seconds, "best_training_reward": self.best_training_reward,
                "best_validation": self.best_validation.to_json() if self.best_validation is not None else None,
                "steps_to_95": self.steps_to_95, "solved": self.solved, "best_params": self.best_params,
                "protocol": self.protocol, "steps_to_confirmed": self.steps_to_confirmed,
                "confirmed": self.confirmed.to_json() if self.confirmed is not None else None,
                "candidates": [c.to_json() for c in self.candidates],
                "heldout": self.heldout.to_json() if self.heldout is not None else None}
        if self.protocol is None:  # as written before protocols
            for name in ("protocol", "steps_to_confirmed", "confirmed", "candidates", "heldout"):
                if not data[name]:
                    del data[name]
        return data

    @classmethod
    def from_json(cls, data: Any) -> "Summary":
        _require(data, {"evaluations": int, "training_steps": int, "wall_seconds": _NUMBER, "best_params": dict})
        stopped = data.get("stopped")
        if stopped is not None and not isinstance(stopped, str):
            raise RecordError("stopped is not a string")
        protocol = data.get("protocol")
        if protocol is not None and protocol not in PROTOCOLS:
            raise RecordError(f"protocol is not one of {', '.join(PROTOCOLS)}")
        validation = data.get("best_validation")
        candidates = data.get("candidates") or []
        if not isinstance(candidates, list):
            raise RecordError("candidates is not a list")
        confirmed, heldout = data.get("confirmed"), data.get("heldout")
        return cls(stopped, data["evaluations"], data["training_steps"], data["wall_seconds"],
                   _optional_number(data, "best_training_reward", ""),
                   Validation.from_json(validation, "best_validation.") if validation is not None else None,
                   _optional_number(data, "steps_to_95", "", integer=True), data["best_params"], protocol,
                   _optional_number(data, "steps_to_confirmed", "", integer=True),
                   Candidate.from_json(confirmed, "confirmed.") if confirmed is not None else None,
                   tuple(Candidate.from_json(c, f"candidates[{i}].") for i, c in enumerate(candidates)),
                   SuccessRate.from_json(heldout, "heldout.") if heldout is not None else None)

"""Tuning settings: one frozen :class:`TuneConfig`, from defaults, a YAML file and flags.

Each setting is declared once, below, with its type, range, choices and help text; the YAML
reader (``--config tune.yaml``), the ``bebop tune`` flags and the report all derive from that
declaration, so a value the flags refuse is refused in a file too. The file is read with
:func:`bebop_dsl.yamlfile.parse_settings` (no tags, anchors, aliases or merge keys) and checked
before anything is written: an unknown key, a duplicated key, a wrong type or a value out of
range is an error at the key's line and column. The effective
configuration is saved in the run folder, so a run can be explained and resumed from it.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, Sequence, Union

import yaml

from bebop_dsl.errors import BebopError, Diagnostic, did_you_mean, read_text
from bebop_dsl.files import write_file
from bebop_dsl.limits import MAX_CONFIG_BYTES, MAX_PROCESSES, PROCESSES_PER_CPU
from bebop_dsl.optimizer import registry as optimizers
from bebop_dsl.yamlfile import parse_settings


@dataclass(frozen=True)
class Setting:
    """How one TuneConfig field is checked and offered as a flag.

    ``kind`` is int, float, str or bool; ``nullable`` admits None (no limit). ``low``/``high``
    bound numbers (``low_open``: strictly above ``low``); ``choices`` lists the allowed strings,
    or is a function listing them when asked (a registry, which packages may add to).
    ``flag`` is the ``bebop tune`` option (None: file only); ``metavar`` names its value;
    ``check`` returns a problem with a value the rest cannot express.
    """

    help: str
    kind: type
    nullable: bool = False
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: Union[tuple[str, ...], Callable[[], Sequence[str]]] = ()
    flag: str | None = None
    metavar: str | None = None
    check: Callable[[Any], str | None] | None = None

    def allowed(self) -> tuple[str, ...]:
        """The allowed strings (none: any)."""
        return tuple(self.choices() if callable(self.choices) else self.choices)

    def problem(self, name: str, value: Any) -> str | None:
        """Why ``value`` is not acceptable for setting ``name``, or None."""
        if value is None:
            return None if self.nullable else f"{name} needs a value"
        kinds = (int, float) if self.kind is float else (self.kind,)
        if isinstance(value, bool) != (self.kind is bool) or not isinstance(value, kinds):
            return f"{name} takes {self.kind.__name__}, not {value!r}"
        if self.kind is float and not math.isfinite(value):
            return f"{name} must be a finite number, not {value!r}"
        allowed = self.allowed()
        if allowed and value not in allowed:
            return f"{name} must be one of {', '.join(allowed)}, not {value!r}"
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            above = "above" if self.low_open else "at least"
            return f"{name} must be {above} {self.low:g}, not {value!r}"
        if self.high is not None and value > self.high:
            return f"{name} must be at most {self.high:g}, not {value!r}"
        return self.check(value) if self.check is not None else None


def _evaluation_problem(value: str) -> str | None:
    from bebop_dsl.tuning.evaluation import EvaluationStrategy

    try:
        EvaluationStrategy.named(value)
    except ValueError as exc:
        return str(exc)
    return None


def _setting(default, help: str, kind: type, **options):
    return field(default=default, metadata={"setting": Setting(help, kind, **options)})


@dataclass(frozen=True)
class TuneConfig:
    """Every setting of a tuning run (see each field's help, or ``bebop tune --help``)."""

    budget_steps: int | None = _setting(100_000, "Stop after this many training atomic steps.", int,
                                        nullable=True, low=1, flag="--budget-steps")
    budget_evals: int | None = _setting(None, "Stop after this many parameter sets.", int,
                                        nullable=True, low=1, flag="--budget-evals")
    budget_seconds: float | None = _setting(None, "Stop after this much wall time (seconds).", float,
                                            nullable=True, low=0, low_open=True, flag="--budget-seconds")
    stop_success: float | None = _setting(1.0, "Stop once validation success reaches this (protocol confirmed: and "
                                          "the confirmation's on fresh seeds).", float,
                                          nullable=True, low=0, high=1, flag="--stop-success")
    protocol: str = _setting("confirmed", "What solved means: confirmed (a new best that passes validation is "
                             "played on the confirmation seeds; the run is solved, and stops, only if it passes "
                             "there too) or paper (the validation seeds alone, the paper's criterion).", str,
                             choices=("confirmed", "paper"), flag="--protocol")
    seed: int = _setting(0, "Optimizer seed.", int, low=0, flag="--seed")
    search: str = _setting("bo", f"The optimizer: {optimizers.describe()}.", str, choices=optimizers.names,
                           flag="--search")
    uncertainty: str = _setting("distance", "Surrogate uncertainty: across-tree variance plus the distance "
                                "term (the paper's), or the trees alone.", str,
                                choices=("distance", "trees"), flag="--uncertainty")
    evaluation: str = _setting("adaptive", "Episodes per parameter set: adaptive (3..20), adaptive-paired (3..20, compared with the best set "
                               "seed by seed), adaptive-race (adaptive, and a set stops once it failed more "
                               "episodes than one at --stop-success may of 20), fixed-1, fixed-20 or "
                               "fixed-N.", str, flag="--evaluation", metavar="STRATEGY", check=_evaluation_problem)
    reward: str | None = _setting(None, "Train on this reward instead of the tree's own (goal or env): an "
                                  "ablation; the goal file says which reward a task uses.", str, nullable=True,
                                  choices=("goal", "env"), flag="--reward")
    affordances: bool = _setting(True, "Include the affordance penalty in the training reward (--no-affordances leaves it out).", bool, flag="--no-affordances")
    randomize: str | None = _setting(None, "Train and validate under a perturbation file's variation: every "
                                     "episode plays one level of each of its perturbations, drawn from the "
                                     "episode's seed (docs/robustness.md).", str, nullable=True,
                                     flag="--randomize", metavar="FILE")
    cascaded: bool = _setting(False, "Learn subtree by subtree, each seeding the next with priors.", bool,
                              flag="--cascaded")
    cascade_batch: int = _setting(50, "Evaluations per cascade batch.", int, low=1)
    n_initial: int | None = _setting(None, "Initial design size (null: 10 per dimension, the paper's).", int,
                                     nullable=True, low=1, flag="--n-initial")
    design: str = _setting("coordinate", "Initial design: coordinate (the defaults, then one parameter at a time "
                           "across its range: 4 per dimension), mixed (the same with a uniform point between each two) or "
                           "random (the paper's: uniform, 10 per dimension).",
                           str, choices=("coordinate", "mixed", "random"), flag="--design")
    prior: str = _setting("none", "A πBO prior for the search: none, or defaults (Gaussians around the tree's "
                          "defaults with the parameters' std; also shapes the initial design).", str,
                          choices=("none", "defaults"), flag="--prior")
    design_start: str = _setting("defaults", "First point of the initial design: the tree's default values, or "
                                 "random like the rest.", str, choices=("defaults", "random"), flag="--design-start")
    prior_beta: float = _setting(10.0, "Strength of cascade priors (piBO's beta).", float, low=0)
    train_seed: int | None = _setting(None, "Seed of the first training episode (null: the repetition's own, "
                                      "100000·(seed+1); 100 is the paper's, the same in every run).", int,
                                      nullable=True, low=0, flag="--train-seed")
    validation_seed: int = _setting(1337, "Seed of the first validation episode.", int, low=0)
    validation_episodes: int = _setting(20, "Validation episodes of each new best.", int, low=1)
    confirmation_seed: int = _setting(20_000, "Seed of the first confirmation episode.", int, low=0)
    confirmation_episodes: int = _setting(100, "Confirmation episodes of a new best that passes validation "
                                          "(protocol confirmed).", int, low=1, flag="--confirmation-episodes")
    heldout_seed: int = _setting(50_000, "Seed of the first held-out episode.", int, low=0)
    heldout_episodes: int = _setting(100, "Episodes of the final tree on the held-out seeds when the run ends "
                                     "(0: none).", int, low=0, flag="--heldout-episodes")
    workers: int = _setting(1, "Simulator processes playing episodes in parallel.", int, low=1, high=MAX_PROCESSES,
                            flag="--workers")
    parallel_evals: int = _setting(1, "Parameter sets evaluated at once (a batch of proposals, each with its "
                                   "adaptive episodes; at least this many simulator processes).", int, low=1,
                                   high=MAX_PROCESSES, flag="--parallel-evals")
    allow_oversubscribe: bool = _setting(False, f"Start more than {PROCESSES_PER_CPU} simulator processes per CPU "
                                         f"(workers, parallel_evals; at most {MAX_PROCESSES}), e.g. for a Ray "
                                         "cluster larger than this machine.", bool, flag="--allow-oversubscribe")
    executor: str = _setting("local", "Where episodes run: local processes, or Ray actors "
                             "(pip install \"bebop-dsl[ray]\").", str, choices=("local", "ray"), flag="--executor")
    address: str | None = _setting(None, "Ray cluster address for executor ray, e.g. auto or ray://head:10001.",
                                   str, nullable=True, flag="--address")

    def __post_init__(self):
        problems = [p for f in fields(self) if (p := setting(f.name).problem(f.name, getattr(self, f.name)))]
        if not problems and (crowded := oversubscription(self.to_dict())):
            problems.append(crowded[1])
        if problems:
            raise ValueError("; ".join(problems))

    def replace(self, **changes) -> "TuneConfig":
        """A copy with the given settings changed; None values leave a setting as it is."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})

    def to_dict(self) -> dict[str, Any]:
        """Every setting by name (what config.yaml and the journal header hold)."""
        return dataclasses.asdict(self)


def process_cap() -> int:
    """Simulator processes a run may start without allow_oversubscribe: PROCESSES_PER_CPU per CPU."""
    return PROCESSES_PER_CPU * (os.cpu_count() or 1)


def oversubscription(values: dict[str, Any]) -> tuple[str, str] | None:
    """(the setting to blame, the problem) when ``values`` would start more simulator
    processes than :func:`process_cap` without allowing it; None otherwise. Checked before
    anything starts: a million workers would start processes until the system refuses."""
    if values.get("allow_oversubscribe"):
        return None
    counts = {name: values.get(name, 1) for name in ("workers", "parallel_evals")}
    if not all(isinstance(v, int) for v in counts.values()):
        return None
    name = max(counts, key=lambda n: counts[n])
    cap = process_cap()
    if counts[name] <= cap:
        return None
    return name, (f"{name} {counts[name]} would start {counts[name]} simulator processes, more than {cap} "
                  f"({PROCESSES_PER_CPU} for each of this machine's {os.cpu_count() or 1} CPUs); use at most "
                  f"{cap}, or allow it with --allow-oversubscribe (allow_oversubscribe: true in a config file)")


def setting(name: str) -> Setting:
    """The declaration of one TuneConfig field."""
    return _FIELDS[name].metadata["setting"]


def settings() -> dict[str, Setting]:
    """Every setting's declaration, in field order."""
    return {name: f.metadata["setting"] for name, f in _FIELDS.items()}


def defaults() -> dict[str, Any]:
    """Every setting's default value."""
    return {name: f.default for name, f in _FIELDS.items()}


_FIELDS = {f.name: f for f in fields(TuneConfig)}


def validate(data: dict[str, Any], source: str, positions: dict[str, tuple[int, int]] | None = None,
             changes: dict[str, Any] | None = None) -> TuneConfig:
    """Build a TuneConfig from a mapping (read from ``source``), then ``changes`` (flags,
    checked already), reporting every bad key at once."""
    positions = positions or {}
    changes = changes or {}
    diagnostics, values = [], {}
    for key, value in data.items():
        line, col = positions.get(key, (None, None))
        if key not in _FIELDS:
            hint = did_you_mean(key, _FIELDS) or f" (known: {', '.join(_FIELDS)})"
            diagnostics.append(Diagnostic(source, line, col, f"unknown setting {key!r}{hint}"))
            continue
        problem = setting(key).problem(key, value)
        if problem:
            diagnostics.append(Diagnostic(source, line, col, problem))
            continue
        values[key] = value
    values.update(changes)
    crowded = oversubscription(values) if not diagnostics else None
    if crowded:
        name, problem = crowded
        if name in changes:  # the flag's value
            diagnostics.append(Diagnostic(setting(name).flag or name, None, None, problem))
        else:
            diagnostics.append(Diagnostic(source, *positions.get(name, (None, None)), problem))
    if diagnostics:
        raise BebopError(diagnostics)
    return TuneConfig(**values)


def load_config(path: str | Path, changes: dict[str, Any] | None = None) -> TuneConfig:
    """Read and check a tune.yaml, with ``changes`` (flags) applied; BebopError (with
    positions) on any problem."""
    path = str(path)
    text = read_text(path, MAX_CONFIG_BYTES, "a settings file")
    data, positions = parse_settings(text, path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise BebopError([Diagnostic(path, 1, 1, "a tuning config is a mapping of settings, e.g. 'budget_steps: 50000'")],
                         {path: text})
    return validate(data, path, positions, changes)


def save_config(config: TuneConfig, path: str | Path) -> None:
    """Write the effective configuration (config.yaml of a run folder)."""
    write_file(path, yaml.safe_dump(config.to_dict(), sort_keys=True))

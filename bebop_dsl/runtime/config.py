"""Tuning configuration: defaults, a YAML file (`--config tune.yaml`), CLI overrides.

The YAML file is read with `yaml.safe_load` and validated: unknown keys and wrong types
are errors pointing at the key's line and column. The effective configuration is written
into the run folder, so a run can always be explained (and resumed) from its folder alone.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from bebop_dsl.errors import BebopError, Diagnostic, did_you_mean, read_text


@dataclass(frozen=True)
class TuneConfig:
    budget_steps: int | None = 100_000  # training atomic steps
    budget_evals: int | None = None  # parameter sets evaluated
    budget_seconds: float | None = None  # wall time
    stop_success: float | None = 1.0  # stop once validation success >= this
    seed: int = 0
    search: str = "bo"  # bo | random
    uncertainty: str = "distance"  # distance | trees
    evaluation: str = "adaptive"  # adaptive | fixed-1 | fixed-20 | fixed-N
    affordances: bool = True  # affordance penalty in the training reward
    cascaded: bool = False
    cascade_batch: int = 50
    n_initial: int | None = None  # None: 10·D
    design_start: str = "defaults"  # defaults | random: point 0 of the initial design
    prior_beta: float = 10.0
    train_seed: int = 100
    validation_seed: int = 1337
    validation_episodes: int = 20
    workers: int = 1
    executor: str = "local"  # local | ray
    address: str | None = None  # Ray cluster address ("auto" joins this machine's cluster)

    def replace(self, **changes) -> "TuneConfig":
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


_CHOICES = {"search": ("bo", "random"), "uncertainty": ("distance", "trees"), "executor": ("local", "ray"),
            "design_start": ("defaults", "random")}


def _types(field: dataclasses.Field) -> tuple[type, ...]:
    text = str(field.type)
    kinds: list[type] = []
    for name, kind in (("int", int), ("float", float), ("str", str), ("bool", bool)):
        if name in text.replace("None", ""):
            kinds.append(kind)
    if float in kinds:
        kinds.append(int)
    return tuple(kinds)


def validate(data: dict[str, Any], source: str, positions: dict[str, tuple[int, int]] | None = None) -> TuneConfig:
    """Build a TuneConfig from a mapping, reporting every bad key at once."""
    positions = positions or {}
    by_name = {f.name: f for f in fields(TuneConfig)}
    diagnostics, values = [], {}
    for key, value in data.items():
        line, col = positions.get(key, (None, None))
        field = by_name.get(key)
        if field is None:
            hint = did_you_mean(key, by_name) or f" (known: {', '.join(by_name)})"
            diagnostics.append(Diagnostic(source, line, col, f"unknown setting {key!r}{hint}"))
            continue
        allowed = _types(field)
        nullable = "None" in str(field.type)
        if value is None and nullable:
            values[key] = None
            continue
        if isinstance(value, bool) and bool not in allowed or not isinstance(value, allowed):
            names = " or ".join(t.__name__ for t in allowed)
            diagnostics.append(Diagnostic(source, line, col, f"{key} takes {names}, not {value!r}"))
            continue
        if key in _CHOICES and value not in _CHOICES[key]:
            diagnostics.append(Diagnostic(source, line, col, f"{key} must be one of {', '.join(_CHOICES[key])}, not {value!r}"))
            continue
        if key == "evaluation":
            from bebop_dsl.runtime.evaluation import EvaluationStrategy

            try:
                EvaluationStrategy.named(value)
            except ValueError as exc:
                diagnostics.append(Diagnostic(source, line, col, str(exc)))
                continue
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value < 0:
            diagnostics.append(Diagnostic(source, line, col, f"{key} cannot be negative"))
            continue
        values[key] = value
    if diagnostics:
        raise BebopError(diagnostics)
    return TuneConfig(**values)


def load_config(path: str | Path) -> TuneConfig:
    path = str(path)
    text = read_text(path)
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line, col = (mark.line + 1, mark.column + 1) if mark else (None, None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise BebopError([Diagnostic(path, line, col, f"invalid YAML: {problem}")]) from None
    if data is None:
        return TuneConfig()
    if not isinstance(data, dict):
        raise BebopError([Diagnostic(path, 1, 1, "a tuning config is a mapping of settings, e.g. 'budget_steps: 50000'")])
    positions = {}
    if isinstance(node, yaml.MappingNode):
        for key_node, _ in node.value:
            positions[key_node.value] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
    return validate(data, path, positions)


def save_config(config: TuneConfig, path: str | Path) -> None:
    Path(path).write_text(yaml.safe_dump(config.to_dict(), sort_keys=True), encoding="utf-8")

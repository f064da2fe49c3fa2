"""Build a tuning run folder from real toy-backend episodes, for report tests and screenshots.

This writes, through :class:`~bebop_dsl.tuning.run_folder.RunFolder`, the files the tuner
writes — tree.json, config.yaml, journal.jsonl (header + one evaluation record per parameter
set), curve.csv, curve.png, best.json, tuned.json, summary.json — using the runtime's own
pieces (Policy on the toy backend, the adaptive evaluation rule, `summarize`), with a crude
search in place of the tuner's optimizer: a few random draws, then Gaussian steps around the
best so far. The records are therefore real episodes, only the proposals differ, and a test
can shape the run (no validation, no summary.json) in ways a real run cannot be asked to.

    python -m tests.support.toy_run OUT_DIR [--evaluations 40] [--no-validation] [--task NAME]

:func:`make_figures_run` writes a run folder with chosen figures and no episodes at all, for
tests of what reads the figures (the benchmark tables).
"""
from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path

import numpy as np

from bebop_dsl.tuning.config import TuneConfig
from bebop_dsl.tuning.evaluation import evaluate_training, score
from bebop_dsl.tuning.executor import SerialExecutor
from bebop_dsl.runtime.policy import summarize
from bebop_dsl.tuning.run_folder import (SOLVED, Candidate, CurveBuilder, Evaluation, Header, RunFolder, SeedOutcome,
                                         SuccessRate, Summary, Validation)
from bebop_dsl.tuning.tuner import evaluation_strategy, tree_digest
from tests.support.paths import FIXTURES

FIXTURE = FIXTURES / "toy_lift.json"


def _propose(rng: np.random.Generator, specs: list[dict], best: dict | None, index: int) -> dict:
    """Random in the bounds for the first 3, then Gaussian steps (the spec's std) around the best."""
    params = {}
    for spec in specs:
        low, high = spec["low"], spec["high"]
        if best is None or index < 3:
            value = rng.uniform(low, high)
        else:
            value = best[spec["name"]] + rng.normal(0.0, spec.get("std", (high - low) / 6))
        params[spec["name"]] = float(np.clip(value, low, high))
    return params


def make_toy_run(out_dir: str | Path, evaluations: int = 30, *, seed: int = 0, validate: bool = True,
                 tree: dict | None = None, write_summary: bool = True) -> Path:
    """Write a run folder of `evaluations` records in `out_dir`; returns its path.

    `validate=False` leaves every record's validation null (like a cascaded run still in its
    first stage): no best validation, no steps to 95 %. `write_summary=False` leaves out
    summary.json, as for a run that is still going.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tree = copy.deepcopy(tree) if tree is not None else json.loads(FIXTURE.read_text(encoding="utf-8"))
    config = TuneConfig(budget_evals=evaluations, budget_steps=None, search="random", seed=seed)
    strategy = evaluation_strategy(config)
    specs = [p for p in tree["parameters"] if p.get("learnable", True)]
    defaults = {p["name"]: p["default"] for p in specs}
    executor = SerialExecutor([tree])
    rng = np.random.default_rng(seed)

    folder = RunFolder(out)
    folder.write_tree(tree)
    folder.write_config(config)
    if folder.journal_file.exists():
        folder.journal_file.unlink()
    folder.append(Header(tree_digest(tree), config.to_dict(), tuple(p["name"] for p in specs)))

    started = time.monotonic()
    best_value = best_params = best_validation = steps_to_solved = None
    cum_steps, curve = 0, CurveBuilder()
    for index in range(evaluations):
        params = _propose(rng, specs, best_params, index)
        values = dict(defaults, **params)
        episodes = evaluate_training(lambda seeds: executor.play(0, values, seeds), strategy, best_value)
        value = score(episodes)
        validation = None
        if best_value is None or value > best_value:
            best_value, best_params = value, params
            if validate:
                played = executor.play(0, values, strategy.validation_seeds())
                validation = Validation.from_json(dict(summarize(played), seeds=[
                    SeedOutcome(e.seed, e.success, e.dense_reward, e.steps, e.status, e.fault).to_json()
                    for e in played]))
                best_validation = validation
        steps = sum(e.steps for e in episodes)
        cum_steps += steps
        if validation and steps_to_solved is None and validation.success_rate >= SOLVED:
            steps_to_solved = cum_steps
        record = Evaluation(index=index, stage=0, params=params, value=value, steps=steps, cum_steps=cum_steps,
                            elapsed=time.monotonic() - started, episodes=tuple(e.to_json() for e in episodes),
                            validation=validation)
        folder.append(record)
        curve.add(record)
    executor.close()

    folder.write_curve(curve.rows)
    folder.write_curve_plot(curve.rows, title=tree.get("task", ""))
    best_values = dict(defaults, **(best_params or {}))
    folder.write_best(tree, best_values)
    if write_summary:
        folder.write_summary(Summary(
            stopped=f"evaluation budget reached ({evaluations})", evaluations=evaluations, training_steps=cum_steps,
            wall_seconds=curve.rows[-1]["elapsed"] if curve.rows else 0.0, best_training_reward=best_value,
            best_validation=best_validation, steps_to_95=steps_to_solved, best_params=best_values))
    return out


def make_figures_run(out_dir: str | Path, *, seed: int = 0, budget: int = 1000, solved_at: int | None = None,
                     paper_solved_at: int | None = None, training_steps: int | None = None,
                     heldout: tuple[int, int] | None = None, protocol: str = "confirmed", stopped: str | None = None,
                     train_seed: int | None = None, validation_steps: list[int] | None = None,
                     confirmation: tuple[int, int] | None = None) -> Path:
    """A run folder with chosen figures and no episodes, for the benchmark table's tests: the
    toy tree, config.yaml and the journal's header (repetition ``seed``), a two-point curve and
    summary.json saying it was solved at ``solved_at`` steps (None: not, and it used
    ``training_steps``), with ``heldout`` (successes, episodes) on the held-out seeds and, given
    ``validation_steps``, a best validation of one successful episode of each length; given
    ``confirmation`` (successes, episodes), the solved tree's confirmation figure;
    ``stopped="interrupted"`` makes it a stopped run."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tree = json.loads(FIXTURE.read_text(encoding="utf-8"))
    config = TuneConfig(seed=seed, budget_steps=budget, protocol=protocol, train_seed=train_seed)
    folder = RunFolder(out)
    folder.write_tree(tree)
    folder.write_config(config)
    names = tuple(p["name"] for p in tree["parameters"] if p.get("learnable", True))
    folder.append(Header(tree_digest(tree), config.to_dict(), names))
    steps = training_steps if training_steps is not None else (solved_at if solved_at is not None else budget + 3)
    final = 1.0 if solved_at is not None else 0.5
    folder.write_curve([
        {"evaluation": 1, "stage": 0, "cum_steps": max(steps // 2, 1), "value": 0.0, "best_value": 0.0,
         "validation_success": 0.0, "validation_reward": 0.0, "elapsed": 1.0},
        {"evaluation": 2, "stage": 0, "cum_steps": steps, "value": 1.0, "best_value": 1.0,
         "validation_success": final, "validation_reward": 1.0, "elapsed": 2.0}])
    paper = paper_solved_at if paper_solved_at is not None else solved_at
    confirmed = solved_at if protocol == "confirmed" else None
    reason = stopped or (f"validation success 100% ≥ 95%" if solved_at is not None else
                         f"step budget reached ({steps} ≥ {budget})")
    folder.write_summary(Summary(
        stopped=reason, evaluations=2, training_steps=steps, wall_seconds=2.0, best_training_reward=1.0,
        best_validation=None if validation_steps is None else Validation(
            episodes=len(validation_steps), success_rate=1.0, mean_dense_reward=1.0,
            seeds=tuple(SeedOutcome(1337 + i, True, 1.0, n, "success") for i, n in enumerate(validation_steps))),
        steps_to_95=paper, best_params={}, protocol=protocol, steps_to_confirmed=confirmed,
        confirmed=None if confirmation is None or confirmed is None else Candidate(
            1, confirmed, SuccessRate.of(20, 20, 1337), SuccessRate.of(confirmation[0], confirmation[1], 20_000)),
        heldout=SuccessRate.of(heldout[0], heldout[1], 50_000) if heldout else None))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir")
    parser.add_argument("--evaluations", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-validation", action="store_true")
    args = parser.parse_args()
    path = make_toy_run(args.out_dir, args.evaluations, seed=args.seed, validate=not args.no_validation)
    print(path)


if __name__ == "__main__":
    main()

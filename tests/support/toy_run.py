"""Build a tuning run folder from real toy-backend episodes, for report tests and screenshots.

The real tuner (`bebop_dsl.tuning.tuner.Tuner`) needs the optimizer, which lives on another
branch until it is merged. This module writes the same files the tuner documents — tree.json,
config.yaml, journal.jsonl (header + one evaluation record per parameter set), curve.csv,
curve.png, best.json, tuned.json, summary.json — using the runtime's own pieces (Policy on
the toy backend, the adaptive evaluation rule, `summarize`, `tuned_tree`, `plot_curve`), with
a crude search in place of Bayesian optimization: a few random draws, then Gaussian steps
around the best so far. The records are therefore real episodes, only the proposals differ.

    python -m tests.support.toy_run OUT_DIR [--evaluations 40] [--no-validation] [--task NAME]
"""
from __future__ import annotations

import argparse
import copy
import csv
import json
import time
from pathlib import Path

import numpy as np

from bebop_dsl.tuning.config import TuneConfig, save_config
from bebop_dsl.tuning.evaluation import EvaluationStrategy, evaluate_training, score
from bebop_dsl.tuning.executor import SerialExecutor
from bebop_dsl.tuning.journal import Journal
from bebop_dsl.runtime.policy import summarize
from bebop_dsl.tuning.run_folder import SOLVED, plot_curve, tuned_tree
from bebop_dsl.tuning.tuner import tree_digest
from tests.support.paths import FIXTURES

FIXTURE = FIXTURES / "toy_lift.json"
CURVE_COLUMNS = ["evaluation", "stage", "cum_steps", "value", "best_value",
                 "validation_success", "validation_reward", "elapsed"]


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
    strategy = EvaluationStrategy.named(config.evaluation, train_seed=config.train_seed,
                                        validation_seed=config.validation_seed,
                                        validation_episodes=config.validation_episodes)
    specs = [p for p in tree["parameters"] if p.get("learnable", True)]
    defaults = {p["name"]: p["default"] for p in specs}
    executor = SerialExecutor([tree])
    rng = np.random.default_rng(seed)

    (out / "tree.json").write_text(json.dumps(tree, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    save_config(config, out / "config.yaml")
    journal = Journal(out / "journal.jsonl")
    if journal.path.exists():
        journal.path.unlink()
    journal.append({"kind": "header", "format": "bebop-journal", "version": 1, "tree_sha256": tree_digest(tree),
                    "config": config.to_dict(), "parameters": [p["name"] for p in specs]})

    started = time.monotonic()
    best_value = best_params = best_validation = steps_to_solved = None
    cum_steps, curve = 0, []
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
                validation = dict(summarize(played), seeds=[
                    {"seed": e.seed, "success": e.success, "reward": e.dense_reward, "steps": e.steps,
                     "status": e.status, "fault": e.fault} for e in played])
                best_validation = validation
        steps = sum(e.steps for e in episodes)
        cum_steps += steps
        if validation and steps_to_solved is None and validation["success_rate"] >= SOLVED:
            steps_to_solved = cum_steps
        record = {"kind": "evaluation", "index": index, "stage": 0, "params": params, "value": value,
                  "steps": steps, "cum_steps": cum_steps, "validation": validation,
                  "episodes": [e.to_json() for e in episodes], "elapsed": time.monotonic() - started}
        journal.append(record)
        shown = best_validation or {}
        curve.append({"evaluation": index + 1, "stage": 0, "cum_steps": cum_steps, "value": value,
                      "best_value": best_value, "validation_success": shown.get("success_rate"),
                      "validation_reward": shown.get("mean_dense_reward"), "elapsed": round(record["elapsed"], 3)})
    executor.close()

    with open(out / "curve.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=CURVE_COLUMNS)
        writer.writeheader()
        writer.writerows(curve)
    plot_curve(curve, out / "curve.png", title=tree.get("task", ""))
    best_values = dict(defaults, **(best_params or {}))
    (out / "best.json").write_text(json.dumps({"params": best_values}, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    (out / "tuned.json").write_text(json.dumps(tuned_tree(tree, best_values), indent=2, sort_keys=True) + "\n",
                                    encoding="utf-8")
    if write_summary:
        summary = {"stopped": f"evaluation budget reached ({evaluations})", "evaluations": evaluations,
                   "training_steps": cum_steps, "wall_seconds": round(curve[-1]["elapsed"], 3) if curve else 0.0,
                   "best_training_reward": best_value, "best_validation": best_validation,
                   "steps_to_95": steps_to_solved, "solved": steps_to_solved is not None, "best_params": best_values}
        (out / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n", encoding="utf-8")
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

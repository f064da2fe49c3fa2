"""How one parameter set is scored: adaptive training episodes, and the seed sets a run plays.

This is the paper's intensifier (docs/method.md). Every parameter set of a run is played on
the same training seeds so their rewards compare fairly. After the first three episodes it
keeps going only while it could still beat the best so far: it stops once its mean is below
the best and z²·σ² < (best − mean)²·n, i.e. the best lies outside its 95 % confidence
interval (z = 1.96); at most 20 episodes. `fixed` modes are the ablations. `adaptive-race`
also stops a set once it has failed more of its training episodes than a set at the run's
success target may fail of 20: it is no solution, and a few episodes rank it.

A run plays four sets of seeds, each a range of consecutive seeds, pairwise disjoint:

- training: ``train_seed`` …; a repetition's own unless a configuration fixes it (the
  paper's protocol used 100 … in every run): :func:`training_seed` derives it from the run's
  seed, ``TRAIN_SEED_STRIDE · (seed + 1)``, so repetition r trains on 100 000·(r + 1) …;
- validation: ``validation_seed`` … (1337 …, 20 seeds), the best tree so far after each
  new best, without the affordance or failure penalty;
- confirmation: ``confirmation_seed`` … (20 000 …, 100 seeds), a new best that passed
  validation, before a run may say it is solved;
- held-out: ``heldout_seed`` … (50 000 …, 100 seeds), the final tree once, at the end.

Validation, confirmation and held-out seeds lie below ``TRAIN_SEED_STRIDE``, so they are
disjoint from the training seeds of every repetition; :meth:`EvaluationStrategy.seed_problems`
says when a configuration breaks that.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable, Sequence

import numpy as np

from bebop_dsl.runtime.policy import EpisodeResult, summarize
from bebop_dsl.tuning.records import SeedOutcome, Validation


TRAIN_SEED_STRIDE = 100_000  # repetition r's training seeds start at TRAIN_SEED_STRIDE · (r + 1)
PAPER_TRAIN_SEED = 100  # the paper's protocol: every run trains on 100, 101, ...
VALIDATION_SEED = 1337
CONFIRMATION_SEED = 20_000
HELDOUT_SEED = 50_000
MAX_SEED = 2 ** 31 - 1  # every simulator takes a seed this large


def training_seed(train_seed: int | None, seed: int) -> int:
    """The first training seed of a run: ``train_seed`` when the configuration fixes it,
    else its repetition's own, derived from the run's (optimizer) ``seed``."""
    return train_seed if train_seed is not None else TRAIN_SEED_STRIDE * (seed + 1)


@dataclass(frozen=True)
class EvaluationStrategy:
    mode: str = "adaptive"  # "adaptive" | "fixed"
    min_episodes: int = 3
    max_episodes: int = 20
    z: float = 1.96
    train_seed: int = PAPER_TRAIN_SEED
    validation_seed: int = VALIDATION_SEED
    validation_episodes: int = 20
    confirmation_seed: int = CONFIRMATION_SEED
    confirmation_episodes: int = 100
    heldout_seed: int = HELDOUT_SEED
    heldout_episodes: int = 100
    paired: bool = False  # compare with the best set episode by episode, on the same seeds
    race_failures: int | None = None  # stop a set once more of its training episodes failed than this

    @staticmethod
    def tolerated_failures(success_target: float | None, episodes: int = 20) -> int:
        """The failures a set at ``success_target`` (0.95 when None) may have of ``episodes``:
        1 of 20 at 0.95, none at 1.0."""
        target = 0.95 if success_target is None else success_target
        return episodes - math.ceil(round(target * episodes, 9))

    @classmethod
    def named(cls, name: str, **overrides) -> "EvaluationStrategy":
        """'adaptive' (the paper), 'adaptive-paired' (the same, the comparison with the best set
        made seed by seed), 'adaptive-race' (adaptive, and a set stops once it failed more
        episodes than ``race_failures``, 1 unless given), 'fixed-1' or 'fixed-20' (the paper's
        ablations), 'fixed-N'. ``race_failures`` is ignored by the other strategies."""
        race = overrides.pop("race_failures", None)
        if name == "adaptive":
            return cls(**overrides)
        if name == "adaptive-paired":
            return cls(paired=True, **overrides)
        if name == "adaptive-race":
            return cls(race_failures=1 if race is None else race, **overrides)
        if name.startswith("fixed-") and name[6:].isdigit() and int(name[6:]) > 0:
            n = int(name[6:])
            return cls(mode="fixed", min_episodes=n, max_episodes=n, **overrides)
        raise ValueError(f"unknown evaluation strategy {name!r} (adaptive, adaptive-paired, adaptive-race, fixed-1, fixed-20, fixed-N)")

    def training_seeds(self) -> list[int]:
        return [self.train_seed + k for k in range(self.max_episodes)]

    def validation_seeds(self) -> list[int]:
        return [self.validation_seed + k for k in range(self.validation_episodes)]

    def confirmation_seeds(self) -> list[int]:
        return [self.confirmation_seed + k for k in range(self.confirmation_episodes)]

    def heldout_seeds(self, episodes: int | None = None, first: int | None = None) -> list[int]:
        """The held-out set (``episodes`` and ``first`` override the strategy's)."""
        first = self.heldout_seed if first is None else first
        return [first + k for k in range(self.heldout_episodes if episodes is None else episodes)]

    def seed_ranges(self) -> dict[str, tuple[int, int]]:
        """Each seed set as (first, last + 1), by name."""
        return {"training": (self.train_seed, self.train_seed + self.max_episodes),
                "validation": (self.validation_seed, self.validation_seed + self.validation_episodes),
                "confirmation": (self.confirmation_seed, self.confirmation_seed + self.confirmation_episodes),
                "held-out": (self.heldout_seed, self.heldout_seed + self.heldout_episodes)}

    def seed_problems(self, per_repetition: bool) -> list[str]:
        """Why these seed sets do not keep the protocol, if they do not: two sets that share a
        seed, a seed past MAX_SEED, and with ``per_repetition`` (training seeds derived from the
        repetition) a set that reaches another repetition's training seeds."""
        ranges = {name: r for name, r in self.seed_ranges().items() if r[1] > r[0]}
        problems = []
        names = list(ranges)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                (a0, a1), (b0, b1) = ranges[a], ranges[b]
                if a0 < b1 and b0 < a1:
                    problems.append(f"the {a} seeds {_span(ranges[a])} and the {b} seeds {_span(ranges[b])} overlap")
        for name, (first, end) in ranges.items():
            if end - 1 > MAX_SEED:
                problems.append(f"the {name} seeds {_span((first, end))} go past {MAX_SEED}")
        if per_repetition:
            for name, (first, end) in ranges.items():
                if name != "training" and end > TRAIN_SEED_STRIDE:
                    problems.append(f"the {name} seeds {_span((first, end))} reach {TRAIN_SEED_STRIDE}, where the "
                                    "training seeds of the repetitions start")
            if self.max_episodes > TRAIN_SEED_STRIDE:
                problems.append(f"{self.max_episodes} training episodes reach the next repetition's training seeds")
        return problems

    def should_stop(self, rewards: Sequence[float], best: float | None,
                    best_rewards: Sequence[float] | None = None, failures: int = 0) -> bool:
        """After len(rewards) episodes, is this parameter set's score settled?

        Adaptive: once its mean is below the best set's mean by more than z standard errors.
        Paired (with ``best_rewards``, the best set's episodes on the same training seeds, in
        seed order): once the episode-by-episode differences from the best set are at most zero
        by z standard errors, so a set that plays its first episodes exactly as the best one did
        (a parameter these episodes do not depend on) stops there rather than replaying all of
        them; without the best set's episodes, as adaptive. Racing (``race_failures``): also
        once ``failures`` (of these episodes) exceed it, after the first three, with or without
        a best set.
        """
        n = len(rewards)
        if n >= self.max_episodes:
            return True
        if self.mode == "fixed" or n < self.min_episodes:
            return False
        if self.race_failures is not None and failures > self.race_failures:
            return True
        if best is None:
            return False
        if self.paired and best_rewards is not None and len(best_rewards) >= n:
            differences = np.asarray(rewards, float) - np.asarray(best_rewards[:n], float)
            mean = float(np.mean(differences))
            variance = float(np.var(differences, ddof=1)) if n > 1 else 0.0
            return mean <= 0.0 and self.z ** 2 * variance <= mean ** 2 * n
        mean = float(np.mean(rewards))
        variance = float(np.var(rewards, ddof=1)) if n > 1 else 0.0
        return mean < best and self.z ** 2 * variance < (best - mean) ** 2 * n


def _span(seeds: tuple[int, int]) -> str:
    first, end = seeds
    return f"{first}–{end - 1}" if end - first > 1 else str(first)


def evaluate_training(
    play: Callable[[list[int]], list[EpisodeResult]],
    strategy: EvaluationStrategy,
    best: float | None,
    batch: int = 1,
    best_rewards: Sequence[float] | None = None,
) -> list[EpisodeResult]:
    """Play training episodes until the strategy says the score is settled.

    `play(seeds)` returns one episode per seed. With `batch` > 1 (parallel workers) seeds
    are played `batch` at a time; the rule is still applied after each episode in seed
    order and anything played past its stopping point is dropped, so the outcome is the
    same as one at a time. ``best_rewards``: the best set's training rewards in seed order,
    for a paired strategy.
    """
    results: list[EpisodeResult] = []
    failures = 0
    seeds = strategy.training_seeds()
    for start in range(0, len(seeds), batch):
        for result in play(seeds[start:start + batch]):
            results.append(result)
            failures += not result.success
            if strategy.should_stop([r.reward for r in results], best, best_rewards, failures):
                return results
    return results


def score(results: Sequence[EpisodeResult]) -> float:
    """The value the optimizer maximizes: the mean training reward."""
    return score_rewards([r.reward for r in results])


def score_rewards(rewards: Sequence[float]) -> float:
    """:func:`score` of the episodes' training rewards (as a journal records them)."""
    return float(np.mean(rewards))


def outcome_record(played: Sequence[EpisodeResult]) -> Validation:
    """The record of a tree's episodes on validation, confirmation or held-out seeds: what
    :func:`~bebop_dsl.runtime.policy.summarize` says of them, and each seed's outcome."""
    seeds = [SeedOutcome(e.seed, e.success, e.dense_reward, e.steps, e.status, e.fault).to_json() for e in played]
    return Validation.from_json(dict(summarize(played), seeds=seeds))

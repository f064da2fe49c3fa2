"""How one parameter set is scored: adaptive training episodes and held-out validation.

This is the paper's intensifier (docs/method.md). Every parameter set is played on the same
training seeds (100, 101, ...) so their rewards compare fairly. After the first three
episodes it keeps going only while it could still beat the best so far: it stops once its
mean is below the best and z²·σ² < (best − mean)²·n, i.e. the best lies outside its 95 %
confidence interval (z = 1.96); at most 20 episodes. `fixed` modes are the ablations.
Validation plays 20 other seeds (1337, ...) and reports the environment's own reward and
success, without the affordance or failure penalty.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from bebop_dsl.runtime.policy import EpisodeResult


@dataclass(frozen=True)
class EvaluationStrategy:
    mode: str = "adaptive"  # "adaptive" | "fixed"
    min_episodes: int = 3
    max_episodes: int = 20
    z: float = 1.96
    train_seed: int = 100
    validation_seed: int = 1337
    validation_episodes: int = 20

    @classmethod
    def named(cls, name: str, **overrides) -> "EvaluationStrategy":
        """'adaptive' (the paper), 'fixed-1' or 'fixed-20' (its ablations), 'fixed-N'."""
        if name == "adaptive":
            return cls(**overrides)
        if name.startswith("fixed-") and name[6:].isdigit() and int(name[6:]) > 0:
            n = int(name[6:])
            return cls(mode="fixed", min_episodes=n, max_episodes=n, **overrides)
        raise ValueError(f"unknown evaluation strategy {name!r} (adaptive, fixed-1, fixed-20, fixed-N)")

    def training_seeds(self) -> list[int]:
        return [self.train_seed + k for k in range(self.max_episodes)]

    def validation_seeds(self) -> list[int]:
        return [self.validation_seed + k for k in range(self.validation_episodes)]

    def should_stop(self, rewards: Sequence[float], best: float | None) -> bool:
        """After len(rewards) episodes, is this parameter set's score settled?"""
        n = len(rewards)
        if n >= self.max_episodes:
            return True
        if self.mode == "fixed" or n < self.min_episodes or best is None:
            return False
        mean = float(np.mean(rewards))
        variance = float(np.var(rewards, ddof=1)) if n > 1 else 0.0
        return mean < best and self.z ** 2 * variance < (best - mean) ** 2 * n


def evaluate_training(
    play: Callable[[list[int]], list[EpisodeResult]],
    strategy: EvaluationStrategy,
    best: float | None,
    batch: int = 1,
) -> list[EpisodeResult]:
    """Play training episodes until the strategy says the score is settled.

    `play(seeds)` returns one episode per seed. With `batch` > 1 (parallel workers) seeds
    are played `batch` at a time; the rule is still applied after each episode in seed
    order and anything played past its stopping point is dropped, so the outcome is the
    same as one at a time.
    """
    results: list[EpisodeResult] = []
    seeds = strategy.training_seeds()
    for start in range(0, len(seeds), batch):
        for result in play(seeds[start:start + batch]):
            results.append(result)
            if strategy.should_stop([r.reward for r in results], best):
                return results
    return results


def score(results: Sequence[EpisodeResult]) -> float:
    """The value the optimizer maximizes: the mean training reward."""
    return score_rewards([r.reward for r in results])


def score_rewards(rewards: Sequence[float]) -> float:
    """:func:`score` of the episodes' training rewards (as a journal records them)."""
    return float(np.mean(rewards))

"""Maximizing the acquisition function: random sampling + batched local search (SMAC-style).

The acquisition is cheap compared with an episode but not free (a forest predict per call), and
its surface is piecewise constant in the tree part, so gradients are useless. We therefore:

1. score ``n_random`` uniformly random points and the ``n_best_observed`` best observed points;
2. start a hill climb from each of the ``n_starts`` highest-scoring ones;
3. at every step, build the one-axis neighbourhood of **all** active climbers at once and score
   it with a **single** acquisition call (this batching is what keeps ``suggest()`` fast);
4. move each climber to its best neighbour if that improves its score, else retire it.

Neighbourhoods (one axis changed at a time, in unit coordinates):

- real: ``n_neighbours`` Gaussian steps of standard deviation ``step`` (a fraction of the range),
  clipped to the bounds;
- integer: the same, rounded to the grid; a step that rounds back to the current value becomes
  ±1 so it is never wasted;
- ordinal: the previous and the next member;
- categorical: ``n_neighbours`` other choices drawn at random (all of them if fewer).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .space import Integer, Ordinal, Real, SearchSpace

__all__ = ["LocalSearch"]


class LocalSearch:
    """Find high-acquisition points of a search space.

    Parameters follow the module docs; ``min_improvement`` is the gain in (log) acquisition a
    move must bring, ``max_steps`` caps the climb.
    """

    def __init__(self, space: SearchSpace, n_random: int = 1000, n_best_observed: int = 10,
                 n_starts: int = 10, step: float = 0.1, n_neighbours: int = 4,
                 max_steps: int = 30, min_improvement: float = 1e-3):
        self.space = space
        self.n_random = n_random
        self.n_best_observed = n_best_observed
        self.n_starts = n_starts
        self.step = step
        self.n_neighbours = n_neighbours
        self.max_steps = max_steps
        self.min_improvement = min_improvement

    # -- neighbourhood ---------------------------------------------------------------------------
    def neighbours(self, P: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """One-axis neighbours of each row of ``P``: shape ``(len(P), K, D)``."""
        s = len(P)
        blocks = []
        for j, dim in enumerate(self.space.dims):
            col = P[:, j]
            if isinstance(dim, (Real, Integer)):
                new = col[:, None] + self.step * rng.standard_normal((s, self.n_neighbours))
                new = dim.quantize(new)
                if isinstance(dim, Integer) and dim.size > 1:
                    idx, cur = dim.index_column(new), dim.index_column(col)[:, None]
                    sign = np.where(rng.random(new.shape) < 0.5, -1, 1)
                    nudged = cur + sign
                    nudged = np.where((nudged < 0) | (nudged >= dim.size), cur - sign, nudged)
                    new = dim.index_to_unit(np.where(idx == cur, nudged, idx))
            elif isinstance(dim, Ordinal):
                cur = dim.index_column(col)[:, None]
                new = dim.index_to_unit(np.clip(cur + np.array([-1, 1]), 0, dim.size - 1))
            else:  # categorical: other members, by a random nonzero shift of the index
                m = dim.size
                if m == 1:
                    continue
                k = min(self.n_neighbours, m - 1)
                shift = rng.permuted(np.tile(np.arange(1, m), (s, 1)), axis=1)[:, :k]
                new = dim.index_to_unit((dim.index_column(col)[:, None] + shift) % m)
            block = np.repeat(P[:, None, :], new.shape[1], axis=1)
            block[:, :, j] = new
            blocks.append(block)
        if not blocks:
            return P[:, None, :].copy()
        return np.concatenate(blocks, axis=1)

    # -- search ----------------------------------------------------------------------------------
    def maximize(self, acquisition: Callable[[np.ndarray], np.ndarray], X_observed: np.ndarray,
                 y_observed: np.ndarray, rng: np.random.Generator
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Candidate points sorted by decreasing acquisition score, without duplicate rows.

        Returns ``(X, scores)``; ``X[0]`` is the best point found. The caller picks the first
        candidate it has not evaluated yet.
        """
        X_random = self.space.sample_unit(rng, self.n_random)
        order = np.argsort(-np.asarray(y_observed), kind="stable")[: self.n_best_observed]
        pool = np.vstack([X_random, np.asarray(X_observed)[order]])
        pool_scores = acquisition(pool)

        starts = np.argsort(-pool_scores, kind="stable")[: self.n_starts]
        current, current_scores = pool[starts].copy(), pool_scores[starts].copy()
        active = np.ones(len(current), dtype=bool)
        for _ in range(self.max_steps):
            if not active.any():
                break
            idx = np.flatnonzero(active)
            N = self.neighbours(current[idx], rng)
            scores = acquisition(N.reshape(-1, N.shape[2])).reshape(N.shape[:2])
            best = scores.argmax(axis=1)
            best_scores = scores[np.arange(len(idx)), best]
            # Scores are log-acquisitions: demanding a minimum gain stops climbers creeping up
            # the smooth distance term by negligible amounts for max_steps steps.
            improved = best_scores > current_scores[idx] + self.min_improvement
            moved = idx[improved]
            current[moved] = N[improved, best[improved]]
            current_scores[moved] = best_scores[improved]
            active[idx[~improved]] = False

        X = np.vstack([current, pool])
        scores = np.concatenate([current_scores, pool_scores])
        order = np.argsort(-scores, kind="stable")
        X, scores = X[order], scores[order]
        _, first = np.unique(X, axis=0, return_index=True)
        keep = np.sort(first)
        return X[keep], scores[keep]

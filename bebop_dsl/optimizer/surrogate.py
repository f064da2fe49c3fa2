"""Extra-trees surrogate with a distance-aware uncertainty (paper §III-C).

A random forest predicts well on the rough, discontinuous reward surfaces of robot tasks, but
its usual uncertainty — the spread of the trees' predictions (Hutter et al. 2011) — does not grow
away from the data: far from every observation all trees fall in the same boundary leaves and
agree. BO then stops exploring. BeBOP fixes that by adding a term that grows with the distance
``d`` from ``x`` to the nearest observed point::

    var(x) = var_over_trees(x) + (2 d)^2          (in units of the standardized targets)

``uncertainty="trees"`` drops the distance term (the ablation of the paper).

Inputs are points of the unit cube ``[0, 1]^D`` (see :mod:`bebop_dsl.optimizer.space`); targets are
standardized before fitting so that the distance term has the same meaning whatever the reward
scale. ``predict`` returns mean and standard deviation in the original target units.
"""

from __future__ import annotations

import numpy as np
from sklearn.ensemble import ExtraTreesRegressor

__all__ = ["ExtraTreesSurrogate", "nearest_distance"]

# Query rows handled per block in nearest_distance; bounds the (block x n_obs) scratch matrix.
_DISTANCE_BLOCK = 4096


def nearest_distance(X: np.ndarray, data: np.ndarray, categorical: np.ndarray | None = None
                     ) -> np.ndarray:
    """Distance from each row of ``X`` to its nearest row of ``data``.

    Euclidean over the ordered axes; a categorical axis adds 1 to the squared distance when the
    members differ and 0 otherwise (its unit coordinate is only a label, so "choice 0 vs
    choice 2" is no farther than "choice 0 vs choice 1").
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    data = np.atleast_2d(np.asarray(data, dtype=float))
    if categorical is None or not np.any(categorical):
        categorical = np.zeros(X.shape[1], dtype=bool)
    ordered = ~categorical
    A, B = X[:, ordered], data[:, ordered]
    b2 = np.einsum("ij,ij->i", B, B)
    out = np.empty(len(X))
    for start in range(0, len(X), _DISTANCE_BLOCK):
        a = A[start:start + _DISTANCE_BLOCK]
        # |a - b|^2 = |a|^2 + |b|^2 - 2 a.b : one matrix product instead of a (q, n, D) tensor.
        sq = np.einsum("ij,ij->i", a, a)[:, None] + b2[None, :] - 2.0 * a @ B.T
        for j in np.flatnonzero(categorical):
            sq += X[start:start + _DISTANCE_BLOCK, j, None] != data[None, :, j]
        out[start:start + len(a)] = np.sqrt(np.maximum(sq.min(axis=1), 0.0))
    return out


class ExtraTreesSurrogate:
    """Regression model ``x -> (mean, std)`` used by BO.

    Parameters
    ----------
    n_trees:
        Number of randomized-split trees (paper: 100).
    uncertainty:
        ``"distance"`` (BeBOP: across-tree variance + ``(distance_scale * d)^2``) or ``"trees"``
        (across-tree variance only).
    distance_scale:
        Factor on the nearest-observation distance ``d`` (paper: 2).
    categorical:
        Boolean mask of categorical axes, for the distance (see :func:`nearest_distance`).
    random_state:
        Seed of the trees' randomness; the optimizer derives it from its own seed so fits are
        reproducible.
    """

    def __init__(self, n_trees: int = 100, uncertainty: str = "distance",
                 distance_scale: float = 2.0, categorical: np.ndarray | None = None,
                 random_state: int | None = None):
        if uncertainty not in ("distance", "trees"):
            raise ValueError(f"uncertainty must be 'distance' or 'trees', got {uncertainty!r}")
        self.n_trees = n_trees
        self.uncertainty = uncertainty
        self.distance_scale = distance_scale
        self.categorical = categorical
        self.random_state = random_state

    def fit(self, X: np.ndarray, y: np.ndarray) -> "ExtraTreesSurrogate":
        X = np.atleast_2d(np.asarray(X, dtype=float))
        y = np.asarray(y, dtype=float)
        self.y_mean_ = float(y.mean())
        std = float(y.std())
        # A constant target (e.g. every episode failed) has no scale; keep the units as they are.
        self.y_std_ = std if std > 0 else 1.0
        self.forest_ = ExtraTreesRegressor(
            n_estimators=self.n_trees, bootstrap=True, max_features=1.0, min_samples_split=2,
            n_jobs=1, random_state=self.random_state,
        ).fit(X, (y - self.y_mean_) / self.y_std_)
        self.X_ = X
        return self

    def predict(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Predicted mean and standard deviation at each row of ``X`` (original target units)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        # The trees were grown on float32 copies of X. Converting once and calling each fitted
        # tree's low-level predictor skips sklearn's per-tree validation, which otherwise costs
        # more than the tree traversal itself for the small batches of the local search.
        X32 = np.ascontiguousarray(X, dtype=np.float32)
        per_tree = np.stack([t.tree_.predict(X32)[:, 0] for t in self.forest_.estimators_])
        mean = per_tree.mean(axis=0)
        var = per_tree.var(axis=0)
        if self.uncertainty == "distance":
            d = nearest_distance(X, self.X_, self.categorical)
            var = var + (self.distance_scale * d) ** 2
        return self.y_mean_ + self.y_std_ * mean, self.y_std_ * np.sqrt(var)

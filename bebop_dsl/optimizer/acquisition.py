"""Acquisition functions: expected improvement (maximization) and πBO prior weighting.

Everything here works in **log space**. Far from promising regions EI underflows to exactly 0
for many candidates at once, and a maximizer comparing zeros is blind; ``log EI`` keeps ranking
them, and the πBO weighting ``EI(x) * prior(x)^(β/n)`` becomes a sum
``log EI(x) + (β/n) log prior(x)``. The maximizer only compares scores, so ``log`` (monotone)
does not change the argmax.

Example::

    model = ExtraTreesSurrogate(random_state=0).fit(X, y)
    acq = ExpectedImprovement(model, best=y.max())
    scores = acq(X_candidates)               # log EI, shape (n,)
    prior = GaussianPrior(space, {"yaw": 0.3})
    acq = PriorWeighted(acq, prior, beta=10.0, n=len(y))
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from scipy.special import erfcx, ndtr
from scipy.stats import truncnorm

from .space import SearchSpace

__all__ = ["log_expected_improvement", "ExpectedImprovement", "GaussianPrior", "PriorWeighted",
           "CATEGORICAL_PRIOR_MASS"]

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)
# Below this z, z*Phi(z) + phi(z) is computed from its asymptotic series (the direct formula
# cancels catastrophically).
_Z_ASYMPTOTIC = -25.0

#: Prior probability of the prior's choice on a categorical axis; the rest is shared equally.
CATEGORICAL_PRIOR_MASS = 0.7


def _log_h(z: np.ndarray) -> np.ndarray:
    """``log(z * Phi(z) + phi(z))``, the log of EI per unit of sigma, stable for all ``z``."""
    z = np.asarray(z, dtype=float)
    out = np.empty_like(z)
    # z >= 0: both terms are positive, the direct formula is exact enough.
    pos = z >= 0
    zp = z[pos]
    out[pos] = np.log(zp * ndtr(zp) + np.exp(-0.5 * zp * zp) / math.sqrt(2.0 * math.pi))
    # -25 <= z < 0: phi(z) + z Phi(z) = exp(-z^2/2) * (1/sqrt(2 pi) + z/2 * erfcx(-z/sqrt 2)).
    # erfcx keeps the bracket O(1) (no exp(-z^2/2) underflow), and is bounded for these z.
    mid = (z < 0) & (z >= _Z_ASYMPTOTIC)
    zm = z[mid]
    out[mid] = -0.5 * zm * zm + np.log(np.maximum(
        1.0 / math.sqrt(2.0 * math.pi) + 0.5 * zm * erfcx(-zm / math.sqrt(2.0)), 1e-300))
    # z < -25: the bracket cancels catastrophically; use the Mills-ratio expansion
    # h(z) ~ phi(z) / z^2 * (1 - 3/z^2 + 15/z^4).
    low = z < _Z_ASYMPTOTIC
    zs = z[low]
    out[low] = (-0.5 * zs * zs - _LOG_SQRT_2PI - 2.0 * np.log(-zs)
                + np.log1p(-3.0 / zs**2 + 15.0 / zs**4))
    return out


def log_expected_improvement(mean: np.ndarray, std: np.ndarray, best: float, xi: float = 0.0
                             ) -> np.ndarray:
    """``log E[max(f(x) - best - xi, 0)]`` for ``f(x) ~ N(mean, std^2)`` (maximization).

    Where ``std == 0`` the improvement is certain: ``log max(mean - best - xi, 0)``.
    """
    mean = np.asarray(mean, dtype=float)
    std = np.asarray(std, dtype=float)
    gain = mean - best - xi
    out = np.full(mean.shape, -np.inf)
    pos = std > 0
    z = gain[pos] / std[pos]
    out[pos] = np.log(std[pos]) + _log_h(z)
    certain = ~pos & (gain > 0)
    out[certain] = np.log(gain[certain])
    return out


class ExpectedImprovement:
    """``log EI`` of a fitted surrogate over the best observed value (maximization)."""

    def __init__(self, model, best: float, xi: float = 0.0):
        self.model = model
        self.best = float(best)
        self.xi = float(xi)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        mean, std = self.model.predict(X)
        return log_expected_improvement(mean, std, self.best, self.xi)


class GaussianPrior:
    """A belief about where the optimum is: independent Gaussians around given means.

    Each named dimension gets a Gaussian in value space with the dimension's ``std`` (a fraction
    of its range when unset), truncated to its bounds; dimensions without a mean are uniform.
    A categorical dimension puts :data:`CATEGORICAL_PRIOR_MASS` on the given choice and shares
    the rest equally. Normalizing constants are dropped: only ratios of ``prior(x)`` between
    candidates matter to the acquisition.
    """

    def __init__(self, space: SearchSpace, means: Mapping[str, Any]):
        unknown = set(means) - set(space.names)
        if unknown:
            raise KeyError(f"priors for parameters not in the space: {sorted(unknown)}")
        self.space = space
        self.means = dict(means)
        self._terms = []  # (axis, dimension, prior mean's unit coordinate)
        for j, dim in enumerate(space.dims):
            if dim.name in self.means:
                self._terms.append((j, dim, dim.to_unit(self.means[dim.name])))

    def log_pdf(self, X: np.ndarray) -> np.ndarray:
        """Unnormalized log prior density of each row of unit points ``X``."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        out = np.zeros(len(X))
        for j, dim, mu_unit in self._terms:
            if dim.categorical:
                same = dim.index_column(X[:, j]) == dim.index_column(np.array([mu_unit]))[0]
                other = (1.0 - CATEGORICAL_PRIOR_MASS) / max(dim.size - 1, 1)
                out += np.where(same, math.log(CATEGORICAL_PRIOR_MASS), math.log(other))
            else:
                z = (dim.numeric_column(X[:, j]) - float(self.means[dim.name])) / dim.prior_std
                out += -0.5 * z * z
        return out

    def sample_unit(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` representable unit points drawn from the prior (uniform on axes without one).

        Used for the initial design when priors are given (as πBO does).
        """
        X = self.space.sample_unit(rng, n)
        for j, dim, mu_unit in self._terms:
            if dim.categorical:
                # The prior's choice with CATEGORICAL_PRIOR_MASS, else one of the others,
                # matching log_pdf (a random nonzero shift of the index picks "another").
                mu = int(dim.index_column(np.array([mu_unit]))[0])
                shift = rng.integers(1, max(dim.size, 2), size=n) * (rng.random(n)
                                                                     >= CATEGORICAL_PRIOR_MASS)
                X[:, j] = dim.index_to_unit((mu + shift) % dim.size)
            elif dim.discrete:
                # Discrete ordered axes: weight every member by the Gaussian and draw one.
                grid = dim.index_to_unit(np.arange(dim.size))
                z = (dim.numeric_column(grid) - float(self.means[dim.name])) / dim.prior_std
                p = np.exp(-0.5 * z * z)
                X[:, j] = grid[rng.choice(dim.size, size=n, p=p / p.sum())]
            elif dim.width > 0:  # a flat axis has its one value already
                # Truncated Gaussian by inverse CDF: exact, no rejection loop.
                lo = (dim.low - float(self.means[dim.name])) / dim.prior_std
                hi = (dim.high - float(self.means[dim.name])) / dim.prior_std
                v = truncnorm.rvs(lo, hi, loc=float(self.means[dim.name]), scale=dim.prior_std,
                                  size=n, random_state=rng)
                X[:, j] = [dim.to_unit(float(np.clip(t, dim.low, dim.high))) for t in v]
        return self.space.quantize(X)


class PriorWeighted:
    """πBO (Hvarfner et al. 2022): ``acq(x) * prior(x)^(β/n)``, computed as a sum of logs.

    The prior dominates while data are few and fades as ``n`` (observations so far) grows, so a
    wrong prior costs only a bounded number of evaluations.
    """

    def __init__(self, acquisition, prior: GaussianPrior, beta: float, n: int):
        self.acquisition = acquisition
        self.prior = prior
        self.weight = float(beta) / max(int(n), 1)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return self.acquisition(X) + self.weight * self.prior.log_pdf(X)

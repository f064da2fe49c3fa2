"""BeBOP's optimizer: ask/tell Bayesian optimization of a reward over a :class:`SearchSpace`.

:class:`BayesianOptimizer` is the facade over the pieces of this package, and the ``bo``
optimizer of ``bebop tune --search`` (:class:`RandomSearch`, its uniform baseline, is
``random``); both implement :class:`~.protocol.Optimizer`. Usage (maximization)::

    space = SearchSpace.from_parameters(tree["parameters"])
    opt = BayesianOptimizer(space, seed=0)
    for _ in range(30 * len(space)):
        params = opt.suggest()                 # ask
        opt.observe(params, run_episodes(params))   # tell
    params, reward = opt.best()

One suggestion is:

- until ``n_initial`` (default ``10 * D``) points have been suggested (or observed): a point of
  the initial design (:mod:`.initial_design`; point 0 is the space's defaults unless
  ``design_start="random"``);
- after a coordinate design: its follow-up pairs, the best moves of the screen two at a time
  (:meth:`~.initial_design.CoordinateDesign.pairs`), each unless evaluated already;
- afterwards: fit the extra-trees surrogate (:mod:`.surrogate`) on all observations, build the
  expected improvement over the best observed reward (:mod:`.acquisition`), weighted by the prior
  when priors are given, maximize it by local search (:mod:`.maximizer`) and return the best
  candidate that has not been evaluated yet.

``search="random"`` returns uniformly random points throughout (the baseline; its point 0 is the
defaults too, unless ``design_start="random"``).

Determinism and resume
----------------------
Suggestion number ``k`` draws all of its randomness — design point, forest seed, random
candidates, neighbourhoods — from ``np.random.default_rng([seed, k])``. The output is therefore a
pure function of ``seed``, ``k`` (the number of suggestions made so far), the ordered list of
observations made so far and the ``pending`` points passed to that suggestion. To resume a run
from a journal, rebuild the optimizer and replay::

    opt = BayesianOptimizer.from_state_dict(saved_state, observations=[(params, value), ...])

and the next ``suggest()`` returns exactly what the uninterrupted run would have returned.
``state_dict()`` is plain JSON (settings and counters, no observations: those are the journal's).
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

import numpy as np

from .space import SearchSpace
from .acquisition import ExpectedImprovement, GaussianPrior, PriorWeighted
from .initial_design import DESIGNS, CoordinateDesign, RandomDesign, default_n_initial
from .maximizer import LocalSearch
from .protocol import Optimizer, OptimizerSettings
from .surrogate import ExtraTreesSurrogate

__all__ = ["BayesianOptimizer", "RandomSearch"]

STATE_FORMAT = "bebop-optimizer-state"
STATE_VERSION = 1


class BayesianOptimizer(Optimizer):
    """Ask/tell optimizer maximizing a (noisy, possibly discontinuous) reward.

    Parameters
    ----------
    space:
        The search space.
    seed:
        Seed of every random choice (see *Determinism and resume* in the module docs).
    search:
        ``"bo"`` (BeBOP) or ``"random"`` (uniform random search baseline).
    uncertainty:
        ``"distance"`` (BeBOP's across-tree variance + distance term) or ``"trees"`` (ablation).
    n_initial:
        Size of the initial design; ``None`` means ``10 * D``.
    design_start:
        ``"defaults"`` (point 0 is the space's defaults, as HyperMapper's design does) or
        ``"random"`` (every design point uniform).
    design:
        ``"random"`` (the paper's: uniform points, or prior-shaped ones with priors) or
        ``"coordinate"`` (the defaults, then one dimension at a time across its range, or with
        priors to ±1 and ±2 prior stds around their means:
        :class:`~.initial_design.CoordinateDesign`; ``n_initial`` then defaults to its size; with
        ``design_start="random"`` there are no defaults to start from, and the design is uniform)
        or ``"mixed"`` (the coordinate screen with a uniform point between each two of its points).
    priors:
        ``{name: mean}`` — Gaussian beliefs about the optimum (stds from the space), applied
        πBO-style: ``EI(x) * prior(x)^(prior_beta / n)``; also shapes the initial design.
    prior_beta:
        The πBO ``β``: how many observations' worth the prior counts for.
    n_trees:
        Trees in the surrogate forest.
    xi:
        Exploration margin of expected improvement, in reward units.
    lie:
        Constant-liar value used by :meth:`suggest_batch` for the points being evaluated:
        ``"min"`` (pessimistic, spreads the batch — the default), ``"mean"`` or ``"max"``.
    """

    takes_priors = True
    makes_batches = True

    def __init__(self, space: SearchSpace, seed: int = 0, search: str = "bo",
                 uncertainty: str = "distance", n_initial: int | None = None,
                 priors: Mapping[str, Any] | None = None, prior_beta: float = 10.0,
                 n_trees: int = 100, xi: float = 0.0, lie: str = "min", design_start: str = "defaults",
                 design: str = "random"):
        if search not in ("bo", "random"):
            raise ValueError(f"search must be 'bo' or 'random', got {search!r}")
        if uncertainty not in ("distance", "trees"):
            raise ValueError(f"uncertainty must be 'distance' or 'trees', got {uncertainty!r}")
        if lie not in ("min", "mean", "max"):
            raise ValueError(f"lie must be 'min', 'mean' or 'max', got {lie!r}")
        if len(space) == 0:
            raise ValueError("the search space has no dimensions")
        if design not in DESIGNS:
            raise ValueError(f"design must be one of {DESIGNS}, got {design!r}")
        self.space = space
        self.seed = int(seed)
        self.search = search
        self.uncertainty = uncertainty
        self.design = design
        self.priors = dict(priors) if priors else None
        self._prior = GaussianPrior(space, self.priors) if self.priors else None
        # a coordinate design is built around the defaults: without them (design_start random) the design is uniform
        coordinate = (CoordinateDesign(space, self._prior, interleaved=design == "mixed")
                      if design in ("coordinate", "mixed") and design_start == "defaults" else None)
        if n_initial is not None:
            self.n_initial = int(n_initial)
        else:
            self.n_initial = len(coordinate) if coordinate is not None else default_n_initial(space)
        self.prior_beta = float(prior_beta)
        self.n_trees = int(n_trees)
        self.xi = float(xi)
        self.lie = lie
        self.design_start = design_start

        self._design = coordinate or RandomDesign(space, self._prior, start=design_start)
        # Random search: the uniform design, never ending (its point 0 as the design's).
        self._random = RandomDesign(space, None, start=design_start)
        self._maximizer = LocalSearch(space)
        self._params: list[dict] = []
        self._X: list[np.ndarray] = []
        self._y: list[float] = []
        self._n_suggested = 0
        # Constant-liar placeholders (unit x, value) for the points of suggest(pending=...).
        self._pending: list[tuple[np.ndarray, float]] = []

    @classmethod
    def create(cls, space: SearchSpace, seed: int, settings: OptimizerSettings) -> "BayesianOptimizer":
        """The optimizer ``bebop tune`` runs, from its settings."""
        return cls(space, seed=seed, uncertainty=settings.uncertainty, n_initial=settings.n_initial,
                   design_start=settings.design_start, design=settings.design, priors=settings.priors,
                   prior_beta=settings.prior_beta)

    # -- ask / tell ------------------------------------------------------------------------------
    @property
    def n_observed(self) -> int:
        """How many observations the optimizer has."""
        return len(self._y)

    @property
    def n_suggested(self) -> int:
        """How many suggestions it has made (the index of the next one)."""
        return self._n_suggested

    def suggest(self, pending: Iterable[Mapping[str, Any]] = ()) -> dict:
        """The next parameter dict to evaluate.

        ``pending``: points suggested earlier whose results are not back yet (asynchronous
        parallel workers). They enter the model as constant lies (see ``lie``) so the new point
        goes elsewhere; they are not recorded. For resume, replay the same ``pending`` lists.
        """
        k = self._n_suggested
        rng = np.random.default_rng([self.seed, k])
        lie = self._lie_value()
        self._pending = [(self.space.to_unit(p), lie) for p in pending]
        try:
            params = self._propose(k, rng)
        finally:
            self._pending = []
        self._n_suggested += 1
        return params

    def observe(self, params: Mapping[str, Any], value: float) -> None:
        """Record that ``params`` (a complete dict of the space) earned reward ``value``."""
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"the observed value must be finite, got {value}")
        self._X.append(self.space.to_unit(params))
        self._params.append(dict(params))
        self._y.append(value)

    def suggest_batch(self, n: int) -> list[dict]:
        """``n`` points to evaluate in parallel (constant liar).

        Each point is chosen with the previous ones of the batch as ``pending`` (provisionally
        "observed" with the lie value), so the batch spreads out. Nothing is recorded; observe the
        real values as they come in. Counts as ``n`` suggestions, so resume works unchanged.
        """
        if n < 0:
            raise ValueError("n must be non-negative")
        out: list[dict] = []
        for _ in range(n):
            out.append(self.suggest(pending=out))
        return out

    def _lie_value(self) -> float:
        """The constant-liar value: the ``lie`` statistic of the real observations."""
        if not self._y:
            return 0.0
        return float({"min": np.min, "mean": np.mean, "max": np.max}[self.lie](self._y))

    def best(self) -> tuple[dict, float]:
        """The best observed ``(params, value)`` (the first one on ties)."""
        if not self._y:
            raise ValueError("nothing observed yet")
        i = int(np.argmax(self._y))
        return dict(self._params[i]), self._y[i]

    def observations(self) -> list[tuple[dict, float]]:
        """All ``(params, value)`` pairs in observation order (what a journal replays)."""
        return [(dict(p), v) for p, v in zip(self._params, self._y)]

    # -- the proposal ----------------------------------------------------------------------------
    def _propose(self, k: int, rng: np.random.Generator) -> dict:
        if self.search == "random":
            return self._random.params(k, rng)
        n = self.n_observed
        # Phase by suggestions (a batch of initial points can be out before any result is back),
        # but no more design once enough data exist, and never fit a model on fewer than 2 points.
        if (k < self.n_initial and n < self.n_initial) or n < 2:
            return self._design.params(k, rng)
        follow_up = self._next_pair()
        if follow_up is not None:
            return follow_up

        X = np.array(self._X + [x for x, _ in self._pending])
        y = np.array(self._y + [v for _, v in self._pending])
        model = ExtraTreesSurrogate(
            n_trees=self.n_trees, uncertainty=self.uncertainty,
            categorical=self.space.categorical_mask,
            random_state=int(rng.integers(2**31 - 1)),
        ).fit(X, y)
        acquisition = ExpectedImprovement(model, best=float(np.max(self._y)), xi=self.xi)
        if self._prior is not None:
            acquisition = PriorWeighted(acquisition, self._prior, self.prior_beta, n)
        candidates, _ = self._maximizer.maximize(acquisition, X, y, rng)

        # Re-evaluating a point teaches a deterministic objective nothing; take the best new one.
        # Candidates are compared as they will come back through observe() (from_unit, then
        # to_unit), so a real coordinate one rounding step away still counts as the same point.
        seen = {x.tobytes() for x in X}
        for x in candidates:
            if self.space.to_unit(self.space.from_unit(x)).tobytes() not in seen:
                return self.space.from_unit(x)
        return self.space.from_unit(self.space.sample_unit(rng, 1)[0])

    def _next_pair(self) -> dict | None:
        """The first of a coordinate screen's pairs (:meth:`CoordinateDesign.pairs`) that is
        neither observed nor pending; None when there is none (then BO goes on)."""
        if not isinstance(self._design, CoordinateDesign):
            return None
        X = np.array(self._X)
        taken = np.array(self._X + [x for x, _ in self._pending])

        def matches(points, params):  # the journal keeps 13 digits: compare with a tolerance
            return np.flatnonzero(np.all(np.abs(points - self.space.to_unit(params)) < 1e-9, axis=1))

        def value_of(params):
            hits = matches(X, params)
            return self._y[hits[0]] if hits.size else None

        for point in self._design.pairs(value_of):
            if not matches(taken, point).size:
                return dict(point)
        return None

    # -- persistence -----------------------------------------------------------------------------
    def state_dict(self) -> dict:
        """Settings and counters as plain JSON (observations live in the run's journal)."""
        return {
            "format": STATE_FORMAT,
            "version": STATE_VERSION,
            "space": self.space.to_dict(),
            "seed": self.seed,
            "search": self.search,
            "uncertainty": self.uncertainty,
            "n_initial": self.n_initial,
            "priors": self.priors,
            "prior_beta": self.prior_beta,
            "n_trees": self.n_trees,
            "xi": self.xi,
            "lie": self.lie,
            "design_start": self.design_start,
            "design": self.design,
            "n_suggested": self._n_suggested,
            "n_observed": self.n_observed,
        }

    def count_suggestions(self, n: int) -> None:
        """Count ``n`` suggestions made but not observed yet (a resumed run's unfinished batch:
        :meth:`suggest_batch` proposed them, their values come later through :meth:`observe`)."""
        self._n_suggested += int(n)

    def replay(self, params: Mapping[str, Any], value: float) -> None:
        """Re-enter one journaled evaluation: count its suggestion and observe its value.

        Replaying a run's records in order leaves the optimizer exactly where the run was."""
        self._n_suggested += 1
        self.observe(params, value)

    def restore(self, observations: Iterable[tuple[Mapping[str, Any], float]],
                n_suggested: int) -> "BayesianOptimizer":
        """Replay recorded observations (in order) and set the suggestion counter.

        Only on a fresh optimizer. Afterwards it behaves exactly like the run that recorded them.
        """
        if self._y or self._n_suggested:
            raise RuntimeError("restore() needs a fresh optimizer")
        for params, value in observations:
            self.observe(params, value)
        self._n_suggested = int(n_suggested)
        return self

    @classmethod
    def from_state_dict(cls, state: Mapping[str, Any],
                        observations: Iterable[tuple[Mapping[str, Any], float]] = (),
                        space: SearchSpace | None = None) -> "BayesianOptimizer":
        """Rebuild an optimizer from :meth:`state_dict` output and the journal's observations.

        ``space`` defaults to the one stored in the state; passing one checks that it matches.
        """
        if state.get("format") != STATE_FORMAT or state.get("version") != STATE_VERSION:
            raise ValueError("not a bebop optimizer state (or an unsupported version)")
        stored = SearchSpace.from_dict(state["space"])
        if space is not None and space != stored:
            raise ValueError("the given space differs from the one in the saved state")
        opt = BayesianOptimizer(space or stored, seed=state["seed"], search=state["search"],
                  uncertainty=state["uncertainty"], n_initial=state["n_initial"],
                  priors=state["priors"], prior_beta=state["prior_beta"],
                  n_trees=state["n_trees"], xi=state["xi"], lie=state["lie"],
                  # States saved before defaults joined the design had uniform designs.
                  design_start=state.get("design_start", "random"), design=state.get("design", "random"))
        return opt.restore(observations, state["n_suggested"])


class RandomSearch(BayesianOptimizer):
    """Uniform random search, the baseline (``search="random"`` of :class:`BayesianOptimizer`:
    the same point 0, batches and resume)."""

    def __init__(self, space: SearchSpace, seed: int = 0, **options):
        super().__init__(space, seed, search="random", **options)

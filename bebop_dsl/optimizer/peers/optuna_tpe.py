"""Optuna's TPE sampler with its own defaults (10 random start-up trials)."""
from __future__ import annotations

from ..space import Categorical, Integer, Ordinal, Real
from .base import PeerOptimizer, require


class OptunaTPE(PeerOptimizer):
    """Optuna's ``TPESampler(seed=...)``; the defaults are enqueued as the first trial."""

    library = "optuna"

    def __init__(self, space, seed=0, design_start="defaults"):
        super().__init__(space, seed, design_start)
        optuna = require("optuna")
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self._optuna = optuna
        self._study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=self.seed))
        self._distributions = {d.name: _distribution(optuna, d) for d in space.dims}
        if design_start == "defaults":
            self._study.enqueue_trial(self.space.defaults())
        self._trial = None

    def _ask(self):
        self._trial = self._study.ask(self._distributions)
        return dict(self._trial.params)

    def _tell(self, params, value):
        self._study.tell(self._trial, value)
        self._trial = None


def _distribution(optuna, dim):
    d = optuna.distributions
    if isinstance(dim, Real):
        return d.FloatDistribution(dim.low, dim.high)
    if isinstance(dim, Integer):
        return d.IntDistribution(dim.low, dim.high)
    if isinstance(dim, (Ordinal, Categorical)):
        return d.CategoricalDistribution(list(dim.values if isinstance(dim, Ordinal) else dim.choices))
    raise TypeError(f"{dim.name}: no optuna distribution for {type(dim).__name__}")

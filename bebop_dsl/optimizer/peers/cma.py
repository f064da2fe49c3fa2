"""CMA-ES (the ``cmaes`` package) in the unit cube, started at the defaults."""
from __future__ import annotations

import numpy as np

from .base import PeerOptimizer, require

SIGMA = 0.3  # initial step size in unit coordinates: a third of every range


class CMAES(PeerOptimizer):
    """``cmaes.CMA`` on the unit cube of the space (discrete axes rounded when mapped back),
    told a generation at a time; mean at the defaults (or the centre)."""

    library = "cmaes"

    def __init__(self, space, seed=0, design_start="defaults"):
        super().__init__(space, seed, design_start)
        cmaes = require("cmaes")
        dims = len(space)
        mean = space.to_unit(space.defaults()) if design_start == "defaults" else np.full(dims, 0.5)
        self._cma = cmaes.CMA(mean=np.clip(mean, 0.0, 1.0), sigma=SIGMA, bounds=np.array([[0.0, 1.0]] * dims),
                              seed=self.seed)
        self._x = None
        self._generation: list[tuple[np.ndarray, float]] = []
        self._first = design_start == "defaults"

    def _ask(self):
        if self._first:  # the mean itself, as bebop's point 0, then the library's samples
            self._x = self.space.to_unit(self.space.defaults())
            return self.space.defaults()
        self._x = self._cma.ask()
        return self.space.from_unit(self._x)

    def _tell(self, params, value):
        if self._first:
            self._first = False
            return
        self._generation.append((self._x, -value))  # cmaes minimizes
        if len(self._generation) == self._cma.population_size:
            self._cma.tell(self._generation)
            self._generation = []

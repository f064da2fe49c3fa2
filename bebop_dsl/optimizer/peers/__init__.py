"""Other libraries' optimizers behind bebop's ask/tell interface, so ``bebop tune --search``
can run them through the same tuner: the same evaluation (adaptive episodes on the same
seeds), budgets, journal and exact resume.

- ``optuna-tpe``: Optuna's tree-structured Parzen estimator (:mod:`.optuna_tpe`);
- ``smac``: SMAC3's random-forest BO with its default facade (:mod:`.smac_forest`);
- ``cmaes``: CMA-ES from the ``cmaes`` package, the BeBOP code's own baseline (:mod:`.cma`).

They are optional extras: ``pip install "bebop-dsl[peers]"``. Each starts from the space's
defaults (``design_start="defaults"``: the first suggestion is the defaults), as bebop does.
"""
from __future__ import annotations

from .base import PeerOptimizer, PeerReplayError, PeerUnavailable, require

PEERS = ("optuna-tpe", "smac", "cmaes")


def make_peer(name: str, space, seed: int = 0, design_start: str = "defaults", workdir=None) -> PeerOptimizer:
    """The peer optimizer ``name`` (one of :data:`PEERS`) over ``space``."""
    if name == "optuna-tpe":
        from .optuna_tpe import OptunaTPE

        return OptunaTPE(space, seed, design_start)
    if name == "smac":
        from .smac_forest import SMACForest

        return SMACForest(space, seed, design_start, workdir)
    if name == "cmaes":
        from .cma import CMAES

        return CMAES(space, seed, design_start)
    raise ValueError(f"unknown peer optimizer {name!r} (known: {', '.join(PEERS)})")


__all__ = ["PEERS", "PeerOptimizer", "PeerReplayError", "PeerUnavailable", "make_peer", "require"]

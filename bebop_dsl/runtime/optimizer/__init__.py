"""BeBOP's Bayesian optimizer: extra-trees surrogate with distance-aware uncertainty.

The pieces follow SMAC3's layout — :mod:`.initial_design`, :mod:`.surrogate`,
:mod:`.acquisition`, :mod:`.maximizer` — and :class:`Optimizer` (:mod:`.optimizer`) ties them
into an ask/tell interface (``suggest()`` / ``observe()``) that maximizes a reward.
"""

from .acquisition import ExpectedImprovement, GaussianPrior, PriorWeighted, log_expected_improvement
from .initial_design import RandomDesign, default_n_initial
from .maximizer import LocalSearch
from .optimizer import Optimizer
from .surrogate import ExtraTreesSurrogate, nearest_distance

__all__ = [
    "Optimizer",
    "ExtraTreesSurrogate",
    "nearest_distance",
    "ExpectedImprovement",
    "GaussianPrior",
    "PriorWeighted",
    "log_expected_improvement",
    "LocalSearch",
    "RandomDesign",
    "default_n_initial",
]

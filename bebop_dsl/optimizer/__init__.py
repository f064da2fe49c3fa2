"""BeBOP's Bayesian optimizer: extra-trees surrogate with distance-aware uncertainty.

It optimizes any objective over a :class:`SearchSpace` (:mod:`.space`) and knows nothing of
trees or simulators. The pieces follow SMAC3's layout — :mod:`.initial_design`,
:mod:`.surrogate`, :mod:`.acquisition`, :mod:`.maximizer` — and :class:`Optimizer`
(:mod:`.optimizer`) ties them into an ask/tell interface (``suggest()`` / ``observe()``) that
maximizes a reward.
"""

from .acquisition import ExpectedImprovement, GaussianPrior, PriorWeighted, log_expected_improvement
from .initial_design import RandomDesign, default_n_initial
from .maximizer import LocalSearch
from .optimizer import Optimizer
from .space import Categorical, Dimension, Integer, Ordinal, Real, SearchSpace
from .surrogate import ExtraTreesSurrogate, nearest_distance

__all__ = [
    "Optimizer",
    "SearchSpace",
    "Dimension",
    "Real",
    "Integer",
    "Ordinal",
    "Categorical",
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

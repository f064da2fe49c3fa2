"""The initial design: points evaluated before the surrogate has data to learn from.

BeBOP uses ``10 * D`` uniformly random points (paper §III-B). Its optimizer, HyperMapper, puts
the default configuration into that design (the paper's code passes each node's parameter values
as the defaults), so by default (``start="defaults"``) point 0 is the space's defaults — the
values the domain and task files give — and the rest are uniform. ``start="random"`` makes every
point uniform (the design of runs made before defaults were included).

When priors are given (cascaded learning: the previous subtree's best values), the design follows
πBO and draws from the prior instead, and its very first point is the prior mean itself
(dimensions without a prior at their defaults), so the solution carried over from the previous
subtree is always evaluated.

Every point is drawn from the RNG the optimizer derives for that suggestion, so point ``k`` of the
design does not depend on how many other points were drawn before it.
"""

from __future__ import annotations

import numpy as np

from .space import SearchSpace
from .acquisition import GaussianPrior

__all__ = ["RandomDesign", "CoordinateDesign", "default_n_initial", "DESIGN_STARTS", "DESIGNS"]

DESIGN_STARTS = ("defaults", "random")
DESIGNS = ("random", "coordinate", "mixed")


def default_n_initial(space: SearchSpace) -> int:
    """``10 * D`` (at least 2, so that the first surrogate has something to fit)."""
    return max(10 * len(space), 2)


class RandomDesign:
    """Uniform (or prior-shaped) random points of ``space``, one per call."""

    def __init__(self, space: SearchSpace, prior: GaussianPrior | None = None, start: str = "defaults"):
        if start not in DESIGN_STARTS:
            raise ValueError(f"start must be one of {DESIGN_STARTS}, got {start!r}")
        self.space = space
        self.prior = prior
        self.start = start

    def params(self, k: int, rng: np.random.Generator) -> dict:
        """Design point number ``k`` (0-based) as a parameter dict. The starting point is the
        given values exactly: through unit coordinates and back, 0.02 comes out as
        0.020000000000000004, and that alone changed a chaotic Door episode's outcome."""
        start = self._start(k)
        return dict(start) if start is not None else self.space.from_unit(self._sample(rng))

    def point(self, k: int, rng: np.random.Generator) -> np.ndarray:
        """Unit coordinates of design point number ``k`` (0-based)."""
        start = self._start(k)
        return self.space.to_unit(start) if start is not None else self._sample(rng)

    def _sample(self, rng: np.random.Generator) -> np.ndarray:
        source = self.space if self.prior is None else self.prior
        return source.sample_unit(rng, 1)[0]

    def _start(self, k: int) -> dict | None:
        """The design's fixed first point (defaults, or the prior means over them), if ``k`` is it."""
        if k != 0:
            return None
        if self.prior is not None:
            return {**self.space.defaults(), **self.prior.means}
        return self.space.defaults() if self.start == "defaults" else None


class CoordinateDesign:
    """The defaults, then one dimension at a time moved across its range, the others kept at
    their defaults (a one-factor-at-a-time screen around the starting point).

    Point 0 is the defaults; then, for each of the fractions 0, 1, 1/4, 3/4 of the range in
    turn, every dimension at that fraction (a discrete dimension at its nearest member), skipping
    points equal to one already listed. When the defaults are nearly right — bebop's domain
    defaults aim at the planned target — the few parameters that are not are found along their
    own axis in 4·D + 1 evaluations, where a uniform design of 10·D rarely puts the other
    parameters near their defaults at the same time. Past its end it draws uniform points.

    With a ``prior`` (values ``bebop compile --reuse`` carried from a tuned tree) the screen is
    local: point 0 is the prior means, and a numeric dimension with a prior moves to its mean
    −1, +1, −2 and +2 prior stds (clipped to its range) instead of across the range. A carried
    solution is nearly right for the changed task; sweeping its values to the ends of their
    boxes spends the design on points its neighbourhood already rules out.

    A screen sees each parameter alone; where two must move together (Nut's grasp and its
    release height) it shows two partial gains. :meth:`pairs` follows it up with the pairwise
    combinations of the best moves.

    ``interleaved`` (the ``mixed`` design) puts a uniform point between each two of the screen's:
    a hedge for tasks on which many uniform points solve (the defaults nearly right in every
    parameter at once) and no single move does.
    """

    FRACTIONS = (0.0, 1.0, 0.25, 0.75)
    PRIOR_STEPS = (-1.0, 1.0, -2.0, 2.0)  # in prior stds, one round per entry as FRACTIONS
    PAIRED = 4  # the dimensions whose best moves are combined in pairs: 6 points at most

    def __init__(self, space: SearchSpace, prior: GaussianPrior | None = None, interleaved: bool = False):
        self.space = space
        self.interleaved = interleaved
        means = prior.means if prior is not None else {}
        self.points = [{**space.defaults(), **means}]
        self.moved: list[int | None] = [None]  # the dimension each point moves (None: point 0)
        start = space.to_unit(self.points[0])
        seen = {start.tobytes()}
        for fraction, step in zip(self.FRACTIONS, self.PRIOR_STEPS):
            for j, dim in enumerate(space.dims):
                u = start.copy()
                if dim.name in means and not dim.categorical and dim.width > 0:
                    value = float(means[dim.name]) + step * dim.prior_std
                    u[j] = dim.to_unit(float(np.clip(value, dim.low, dim.high)))
                else:
                    u[j] = fraction
                u = np.array([d.quantize(np.array([v]))[0] for d, v in zip(space.dims, u)])
                if u.tobytes() not in seen:
                    seen.add(u.tobytes())
                    self.points.append(space.from_unit(u))
                    self.moved.append(j)

    def __len__(self) -> int:
        return 2 * len(self.points) - 1 if self.interleaved else len(self.points)

    def pairs(self, value_of) -> list[dict]:
        """The follow-up of the screen: point 0 with two dimensions at once at their best moves.

        ``value_of(params)`` is the observed value of a design point (None if not observed).
        A dimension's best move is its point with the highest value above point 0's; the
        :attr:`PAIRED` dimensions with the best such moves are combined two by two, the pairs
        with the highest summed values first. Empty until point 0 is observed.
        """
        base = value_of(self.points[0])
        if base is None:
            return []
        best: dict[int, tuple[float, dict]] = {}
        for point, j in zip(self.points[1:], self.moved[1:]):
            value = value_of(point)
            if value is not None and value > base and (j not in best or value > best[j][0]):
                best[j] = (value, point)
        top = sorted(best, key=lambda j: (-best[j][0], j))[:self.PAIRED]
        combos = sorted(((a, b) for i, a in enumerate(top) for b in top[i + 1:]),
                        key=lambda ab: (-(best[ab[0]][0] + best[ab[1]][0]), ab))
        names = [d.name for d in self.space.dims]
        out = []
        for a, b in combos:
            point = dict(self.points[0])
            for j in (a, b):
                point[names[j]] = best[j][1][names[j]]
            out.append(point)
        return out

    def params(self, k: int, rng: np.random.Generator) -> dict:
        """Design point number ``k`` (0-based) as a parameter dict."""
        if self.interleaved and k % 2 == 1:
            screen = len(self.points)  # between two screen points: a uniform one
        else:
            screen = k // 2 if self.interleaved else k
        if screen < len(self.points):
            return dict(self.points[screen])
        return self.space.from_unit(self.space.sample_unit(rng, 1)[0])

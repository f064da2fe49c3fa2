"""A search space of named parameters: reals, integers, ordinals and categoricals.

A :class:`SearchSpace` is an ordered list of named dimensions. Every dimension maps its values
to one coordinate of the unit cube, so the optimizer works on ``x in [0, 1]^D`` whatever the
parameter types are:

- ``Real``: a float in ``[low, high]`` -> ``(v - low) / (high - low)``;
- ``Integer``: an int in ``[low, high]`` -> ``(v - low) / (high - low)`` (a grid of points);
- ``Ordinal``: one of the ordered ``values`` -> ``index / (m - 1)`` (a grid of points);
- ``Categorical``: one of the unordered ``choices`` -> ``index / (m - 1)``; the surrogate's
  distance treats two different choices as 1 apart whatever their indices.

Discrete dimensions therefore occupy a grid of ``m`` points in ``[0, 1]``;
:meth:`SearchSpace.from_unit` rounds any coordinate to the nearest grid point, so
``from_unit(to_unit(v)) == v`` exactly for integer, ordinal and categorical values, and up to floating-point rounding of the
affine map for reals (which are clipped so the bounds themselves map back exactly).

A space can be built from a list of parameter descriptions (dicts with ``name``, ``type`` and
its bounds, as tree.json's ``parameters`` list has them) with
:meth:`SearchSpace.from_parameters`; entries marked ``"learnable": false`` are left out.

Example::

    space = SearchSpace([Real("yaw", -1.57, 1.57, default=0.0, std=0.785),
                         Integer("n", 1, 5), Categorical("side", ["left", "right"])])
    x = space.to_unit({"yaw": 0.3, "n": 2, "side": "right"})   # array of shape (3,)
    space.from_unit(x)                                          # back to the dict
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

__all__ = [
    "Dimension",
    "Real",
    "Integer",
    "Ordinal",
    "Categorical",
    "SearchSpace",
]

# When a dimension has no ``std`` (used for Gaussian priors), this fraction of its range is used.
DEFAULT_STD_FRACTION = 0.25


@dataclass(frozen=True)
class Dimension:
    """One named coordinate of the search space (abstract; use a subclass)."""

    name: str

    #: True for dimensions whose unit coordinate is a grid of points (integer/ordinal/categorical).
    discrete = False
    #: True when distances along this axis are 0 (same member) or 1 (different member).
    categorical = False

    # --- per-dimension, vectorized mapping between values and the unit interval -------------
    def to_unit(self, value: Any) -> float:
        """The unit coordinate of one value; raises ``ValueError`` if it is not in the domain."""
        raise NotImplementedError

    def from_unit_column(self, u: np.ndarray) -> list:
        """Values (Python scalars) of an array of unit coordinates."""
        raise NotImplementedError

    def quantize(self, u: np.ndarray) -> np.ndarray:
        """Snap unit coordinates to the nearest representable point (clipping to [0, 1])."""
        return np.clip(u, 0.0, 1.0)

    def numeric_column(self, u: np.ndarray) -> np.ndarray:
        """Numeric values (as floats) of unit coordinates, for priors. Not for categoricals."""
        raise NotImplementedError

    def default_value(self) -> Any:
        raise NotImplementedError

    def to_dict(self) -> dict:
        """A JSON description from which :func:`dimension_from_dict` rebuilds the dimension."""
        raise NotImplementedError


@dataclass(frozen=True)
class Real(Dimension):
    """A real parameter in ``[low, high]``; ``std`` is the width of a Gaussian prior on it."""

    low: float = 0.0
    high: float = 1.0
    default: float | None = None
    std: float | None = None

    def __post_init__(self):
        if not (math.isfinite(self.low) and math.isfinite(self.high)) or self.low > self.high:
            raise ValueError(f"{self.name}: bad bounds [{self.low}, {self.high}]")
        if self.default is not None and not self.low <= self.default <= self.high:
            raise ValueError(f"{self.name}: default {self.default} outside "
                             f"[{self.low}, {self.high}]")
        if self.std is not None and not self.std > 0:
            raise ValueError(f"{self.name}: std must be positive, got {self.std}")

    @property
    def width(self) -> float:
        return float(self.high) - float(self.low)

    @property
    def prior_std(self) -> float:
        return self.std if self.std is not None else DEFAULT_STD_FRACTION * max(self.width, 1e-12)

    def to_unit(self, value):
        v = float(value)
        if not self.low <= v <= self.high:
            raise ValueError(f"{self.name}: {value!r} outside [{self.low}, {self.high}]")
        return 0.0 if self.width == 0 else (v - self.low) / self.width

    def numeric_column(self, u):
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        # low*(1-u) + high*u (rather than low + u*width) hits both bounds exactly at u = 0 and 1.
        return np.clip(self.low * (1.0 - u) + self.high * u, self.low, self.high)

    def from_unit_column(self, u):
        return [float(v) for v in self.numeric_column(u)]

    def default_value(self):
        return float(self.default) if self.default is not None else 0.5 * (self.low + self.high)

    def to_dict(self):
        return {"type": "real", "name": self.name, "low": self.low, "high": self.high,
                "default": self.default, "std": self.std}


@dataclass(frozen=True)
class _Grid(Dimension):
    """Shared machinery of dimensions with ``m`` members placed at ``index / (m - 1)``."""

    discrete = True

    @property
    def size(self) -> int:
        raise NotImplementedError

    def index_column(self, u: np.ndarray) -> np.ndarray:
        """Member indices (nearest grid point) of unit coordinates."""
        m = self.size
        if m == 1:
            return np.zeros(np.shape(u), dtype=int)
        return np.rint(np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * (m - 1)).astype(int)

    def index_to_unit(self, index: np.ndarray) -> np.ndarray:
        m = self.size
        return np.zeros(np.shape(index)) if m == 1 else np.asarray(index, dtype=float) / (m - 1)

    def quantize(self, u):
        return self.index_to_unit(self.index_column(u))


@dataclass(frozen=True)
class Integer(_Grid):
    """An integer parameter in ``[low, high]`` (both inclusive)."""

    low: int = 0
    high: int = 1
    default: int | None = None
    std: float | None = None

    def __post_init__(self):
        if int(self.low) != self.low or int(self.high) != self.high or self.low > self.high:
            raise ValueError(f"{self.name}: bad integer bounds [{self.low}, {self.high}]")
        if self.default is not None and not (self.low <= self.default <= self.high
                                             and int(self.default) == self.default):
            raise ValueError(f"{self.name}: bad default {self.default}")
        if self.std is not None and not self.std > 0:
            raise ValueError(f"{self.name}: std must be positive, got {self.std}")

    @property
    def size(self):
        return int(self.high) - int(self.low) + 1

    @property
    def prior_std(self) -> float:
        return self.std if self.std is not None else DEFAULT_STD_FRACTION * max(self.size - 1, 1)

    def to_unit(self, value):
        if isinstance(value, bool) or not float(value).is_integer():
            raise ValueError(f"{self.name}: {value!r} is not an integer")
        v = int(value)
        if not self.low <= v <= self.high:
            raise ValueError(f"{self.name}: {value!r} outside [{self.low}, {self.high}]")
        return float(self.index_to_unit(v - int(self.low)))

    def numeric_column(self, u):
        return (self.index_column(u) + int(self.low)).astype(float)

    def from_unit_column(self, u):
        return [int(i) + int(self.low) for i in self.index_column(u)]

    def default_value(self):
        if self.default is not None:
            return int(self.default)
        return (int(self.low) + int(self.high)) // 2

    def to_dict(self):
        return {"type": "integer", "name": self.name, "low": self.low, "high": self.high,
                "default": self.default, "std": self.std}


@dataclass(frozen=True)
class Ordinal(_Grid):
    """One of an ordered list of numbers; neighbours in the list are neighbours in the space."""

    values: tuple = ()
    default: Any = None
    std: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "values", tuple(self.values))
        if not self.values:
            raise ValueError(f"{self.name}: an ordinal needs at least one value")
        if any(b <= a for a, b in zip(self.values, self.values[1:])):
            raise ValueError(f"{self.name}: ordinal values must be strictly increasing")
        if self.default is not None:
            self._index(self.default)

    @property
    def size(self):
        return len(self.values)

    @property
    def prior_std(self) -> float:
        spread = float(self.values[-1]) - float(self.values[0])
        return self.std if self.std is not None else DEFAULT_STD_FRACTION * max(spread, 1e-12)

    def _index(self, value) -> int:
        try:
            return self.values.index(value)
        except ValueError:
            raise ValueError(f"{self.name}: {value!r} is not one of {list(self.values)}") from None

    def to_unit(self, value):
        return float(self.index_to_unit(self._index(value)))

    def numeric_column(self, u):
        return np.asarray(self.values, dtype=float)[self.index_column(u)]

    def from_unit_column(self, u):
        return [self.values[i] for i in self.index_column(u)]

    def default_value(self):
        if self.default is not None:
            return self.default
        return self.values[(len(self.values) - 1) // 2]

    def to_dict(self):
        return {"type": "ordinal", "name": self.name, "values": list(self.values),
                "default": self.default, "std": self.std}


@dataclass(frozen=True)
class Categorical(_Grid):
    """One of an unordered list of choices (strings, or any JSON scalars)."""

    choices: tuple = ()
    default: Any = None

    categorical = True

    def __post_init__(self):
        object.__setattr__(self, "choices", tuple(self.choices))
        if not self.choices:
            raise ValueError(f"{self.name}: a categorical needs at least one choice")
        if len(set(self.choices)) != len(self.choices):
            raise ValueError(f"{self.name}: duplicate choices")
        if self.default is not None:
            self._index(self.default)

    @property
    def size(self):
        return len(self.choices)

    def _index(self, value) -> int:
        try:
            return self.choices.index(value)
        except ValueError:
            raise ValueError(f"{self.name}: {value!r} is not one of {list(self.choices)}") from None

    def to_unit(self, value):
        return float(self.index_to_unit(self._index(value)))

    def from_unit_column(self, u):
        return [self.choices[i] for i in self.index_column(u)]

    def default_value(self):
        return self.default if self.default is not None else self.choices[0]

    def to_dict(self):
        return {"type": "categorical", "name": self.name, "choices": list(self.choices),
                "default": self.default}


def dimension_from_dict(d: Mapping[str, Any]) -> Dimension:
    """Build a dimension from a ``tree.json`` parameter entry or a :meth:`Dimension.to_dict`."""
    kind, name = d["type"], d["name"]
    if kind == "real":
        return Real(name, float(d["low"]), float(d["high"]), d.get("default"), d.get("std"))
    if kind == "integer":
        return Integer(name, int(d["low"]), int(d["high"]), d.get("default"), d.get("std"))
    if kind == "ordinal":
        return Ordinal(name, tuple(d["values"]), d.get("default"), d.get("std"))
    if kind == "categorical":
        return Categorical(name, tuple(d["choices"]), d.get("default"))
    raise ValueError(f"{name}: unknown parameter type {kind!r}")


class SearchSpace:
    """An ordered collection of named dimensions, mapped to the unit cube ``[0, 1]^D``."""

    def __init__(self, dims: Iterable[Dimension]):
        self.dims: tuple[Dimension, ...] = tuple(dims)
        names = [d.name for d in self.dims]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate dimension names in {names}")

    def __eq__(self, other):
        return isinstance(other, SearchSpace) and self.dims == other.dims

    def __repr__(self):
        return f"SearchSpace({list(self.dims)!r})"

    # --- construction ----------------------------------------------------------------------
    @classmethod
    def from_parameters(cls, parameters: Iterable[Mapping[str, Any]]) -> "SearchSpace":
        """The space of the learnable entries of a parameter list, in its order."""
        return cls(dimension_from_dict(p) for p in parameters if p.get("learnable", True))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SearchSpace":
        """The space :meth:`to_dict` described."""
        return cls(dimension_from_dict(x) for x in d["dims"])

    def to_dict(self) -> dict:
        """A JSON-serializable description (inverse of :meth:`from_dict`)."""
        return {"dims": [d.to_dict() for d in self.dims]}

    def subspace(self, names: Iterable[str]) -> "SearchSpace":
        """The space of the named dimensions only (kept in this space's order).

        Used by cascaded learning: subtree ``n`` tunes only the parameters it contains.
        """
        wanted = set(names)
        unknown = wanted - set(self.names)
        if unknown:
            raise KeyError(f"not in the space: {sorted(unknown)}")
        return SearchSpace(d for d in self.dims if d.name in wanted)

    # --- basic properties --------------------------------------------------------------------
    @property
    def names(self) -> list[str]:
        """The dimensions' names, in order."""
        return [d.name for d in self.dims]

    def __len__(self) -> int:
        return len(self.dims)

    def __iter__(self):
        return iter(self.dims)

    def __getitem__(self, name: str) -> Dimension:
        for d in self.dims:
            if d.name == name:
                return d
        raise KeyError(name)

    @property
    def categorical_mask(self) -> np.ndarray:
        """Boolean mask of the categorical axes (distances along them are 0/1)."""
        return np.array([d.categorical for d in self.dims], dtype=bool)

    # --- mapping ------------------------------------------------------------------------------
    def to_unit(self, values: Mapping[str, Any]) -> np.ndarray:
        """The point of ``[0, 1]^D`` of a complete parameter dict (extra keys are an error)."""
        extra = set(values) - set(self.names)
        missing = set(self.names) - set(values)
        if extra or missing:
            raise ValueError(f"parameters do not match the space: missing {sorted(missing)}, "
                             f"unknown {sorted(extra)}")
        return np.array([d.to_unit(values[d.name]) for d in self.dims], dtype=float)

    def from_unit(self, x: Sequence[float]) -> dict:
        """The parameter dict of one point (coordinates are clipped and rounded to members)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self),):
            raise ValueError(f"expected a point of shape ({len(self)},), got {x.shape}")
        return {d.name: d.from_unit_column(x[j:j + 1])[0] for j, d in enumerate(self.dims)}

    def from_unit_batch(self, X: np.ndarray) -> list[dict]:
        """:meth:`from_unit` of each row of ``X``."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        columns = [d.from_unit_column(X[:, j]) for j, d in enumerate(self.dims)]
        return [{d.name: columns[j][i] for j, d in enumerate(self.dims)} for i in range(len(X))]

    def quantize(self, X: np.ndarray) -> np.ndarray:
        """Snap unit points (rows) to representable ones: ``to_unit(from_unit(x))``, vectorized."""
        X = np.array(X, dtype=float, ndmin=2)
        for j, d in enumerate(self.dims):
            X[:, j] = d.quantize(X[:, j])
        return X

    # --- convenience ---------------------------------------------------------------------------
    def defaults(self) -> dict:
        """Each dimension's default (midpoint / middle member / first choice when unset)."""
        return {d.name: d.default_value() for d in self.dims}

    def sample_unit(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` uniformly random representable points, as unit coordinates (shape ``(n, D)``).

        Discrete dimensions are sampled uniformly over their members.
        """
        X = rng.random((n, len(self)))
        for j, d in enumerate(self.dims):
            if d.discrete:
                X[:, j] = d.index_to_unit(rng.integers(0, d.size, size=n))
        return X

    def sample(self, rng: np.random.Generator, n: int) -> list[dict]:
        """``n`` uniformly random parameter dicts."""
        return self.from_unit_batch(self.sample_unit(rng, n)) if n else []

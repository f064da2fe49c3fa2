"""Expected improvement in log space, the Gaussian prior, πBO weighting and the local search."""

import math

import numpy as np
import pytest
from scipy.stats import norm

from bebop_dsl.optimizer import (GaussianPrior, LocalSearch, PriorWeighted,
                                         log_expected_improvement)
from bebop_dsl.optimizer.space import Categorical, Integer, Ordinal, Real, SearchSpace


def test_log_ei_matches_the_closed_form():
    mean = np.array([0.0, 1.0, -2.0, 3.0, 0.5, -5.0, -9.0])
    std = np.array([1.0, 0.5, 2.0, 0.1, 3.0, 1.0, 1.0])
    best = 0.7
    z = (mean - best) / std
    direct = (mean - best) * norm.cdf(z) + std * norm.pdf(z)
    np.testing.assert_allclose(np.exp(log_expected_improvement(mean, std, best)), direct,
                               rtol=1e-10)


def test_log_ei_stays_finite_and_ordered_where_ei_underflows():
    # EI itself is exactly 0.0 in float64 for these; log EI must still rank them.
    mean = -np.array([30.0, 40.0, 60.0, 200.0, 1e4])
    out = log_expected_improvement(mean, np.ones(5), best=0.0)
    assert np.all(np.isfinite(out)) and np.all(np.diff(out) < 0)
    # Continuous across the switch to the asymptotic series at z = -25.
    a, b = log_expected_improvement(np.array([-25.0 + 1e-9, -25.0 - 1e-9]), np.ones(2), 0.0)
    assert a == pytest.approx(b, abs=1e-6)


def test_log_ei_is_the_gain_when_improvement_is_certain():
    gain = np.array([40.0, 1e3, 1e8])
    np.testing.assert_allclose(log_expected_improvement(gain, np.ones(3), best=0.0),
                               np.log(gain), rtol=1e-12)


def test_log_ei_with_zero_std():
    out = log_expected_improvement(np.array([2.0, 0.5]), np.zeros(2), best=1.0)
    assert out[0] == pytest.approx(math.log(1.0)) and out[1] == -np.inf


SPACE = SearchSpace([Real("r", 0.0, 10.0, std=1.0), Integer("i", 0, 4, std=1.0),
                     Ordinal("o", [1, 2, 4, 8], std=2.0), Categorical("c", ["a", "b", "c"])])


def test_gaussian_prior_peaks_at_its_mean():
    prior = GaussianPrior(SPACE, {"r": 7.0, "i": 1, "c": "b"})  # "o" has no prior: uniform
    at_mean = SPACE.to_unit({"r": 7.0, "i": 1, "o": 2, "c": "b"})
    X = SPACE.sample_unit(np.random.default_rng(0), 200)
    assert np.all(prior.log_pdf(X) <= prior.log_pdf(at_mean)[0] + 1e-12)
    # One std away on r costs exactly 1/2 in log density.
    one_std = SPACE.to_unit({"r": 8.0, "i": 1, "o": 8, "c": "b"})
    assert prior.log_pdf(one_std)[0] == pytest.approx(prior.log_pdf(at_mean)[0] - 0.5)
    with pytest.raises(KeyError):
        GaussianPrior(SPACE, {"nope": 1.0})


def test_prior_samples_concentrate_around_the_mean():
    prior = GaussianPrior(SPACE, {"r": 7.0, "c": "b"})
    pts = SPACE.from_unit_batch(prior.sample_unit(np.random.default_rng(0), 2000))
    r = np.array([p["r"] for p in pts])
    assert abs(np.median(r) - 7.0) < 0.1 and np.all((0 <= r) & (r <= 10))
    assert abs(np.mean([p["c"] == "b" for p in pts]) - 0.7) < 0.05


def test_pi_bo_weight_is_beta_over_n():
    prior = GaussianPrior(SPACE, {"r": 5.0})
    X = SPACE.sample_unit(np.random.default_rng(1), 10)
    zero = lambda X: np.zeros(len(X))  # noqa: E731 - a flat acquisition
    np.testing.assert_allclose(PriorWeighted(zero, prior, beta=10.0, n=20)(X),
                               0.5 * prior.log_pdf(X))


def test_neighbours_change_one_axis_and_stay_on_the_grid():
    search = LocalSearch(SPACE)
    P = SPACE.sample_unit(np.random.default_rng(2), 6)
    N = search.neighbours(P, np.random.default_rng(3))
    changed = (N != P[:, None, :]).sum(axis=2)
    assert np.all(changed <= 1)
    flat = N.reshape(-1, len(SPACE))
    np.testing.assert_array_equal(SPACE.quantize(flat), flat)
    # Integer neighbours always move (a Gaussian step rounding back is turned into ±1).
    i_block = N[:, 4:8, 1]
    assert np.all(i_block != P[:, None, 1])


def test_local_search_climbs_to_the_maximum_of_a_known_acquisition():
    space = SearchSpace([Real(f"x{j}", 0.0, 1.0) for j in range(4)]
                        + [Ordinal("o", [1, 2, 3, 4, 5]), Categorical("c", ["a", "b", "c", "d"])])
    target = np.array([0.31, 0.77, 0.05, 0.5, 0.75, 2 / 3])

    def acq(X):
        return -((X[:, :5] - target[:5]) ** 2).sum(axis=1) - (X[:, 5] != target[5])

    X_obs = space.sample_unit(np.random.default_rng(0), 5)
    X, scores = LocalSearch(space, n_random=100).maximize(acq, X_obs, np.zeros(5),
                                                          np.random.default_rng(0))
    assert np.all(np.diff(scores) <= 0) and len(np.unique(X, axis=0)) == len(X)
    np.testing.assert_allclose(X[0], target, atol=0.05)


def test_prior_samples_on_a_flat_axis_keep_its_one_value():
    """A vec3 with a pinned axis (low = high) under a cascade prior: truncnorm refused the empty
    interval; the axis keeps its value."""
    space = SearchSpace([Real("x", 0.0, 1.0, default=0.5, std=0.1), Real("z", 0.2, 0.2, default=0.2, std=0.05)])
    points = space.from_unit_batch(GaussianPrior(space, {"x": 0.5, "z": 0.2}).sample_unit(np.random.default_rng(0), 50))
    assert {p["z"] for p in points} == {0.2} and len({p["x"] for p in points}) > 1

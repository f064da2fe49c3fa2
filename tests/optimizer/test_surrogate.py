"""The extra-trees surrogate and its distance-aware uncertainty."""

import numpy as np
import pytest

from bebop_dsl.optimizer import ExtraTreesSurrogate, nearest_distance


def _data(n=40, D=2, seed=0):
    rng = np.random.default_rng(seed)
    # Data only in the lower-left quarter of the cube, so the upper-right corner is "far".
    X = 0.4 * rng.random((n, D))
    y = np.sin(6 * X.sum(axis=1)) + 10.0  # offset: checks the standardization round trip
    return X, y


def test_nearest_distance_matches_brute_force_and_treats_categoricals_as_labels():
    rng = np.random.default_rng(1)
    data, Q = rng.random((30, 3)), rng.random((7, 3))
    brute = np.sqrt(((Q[:, None, :] - data[None]) ** 2).sum(-1)).min(1)
    np.testing.assert_allclose(nearest_distance(Q, data), brute, atol=1e-12)

    cat = np.array([False, True])
    data = np.array([[0.0, 0.0]])
    # Choice 0 vs choice 1 (unit 0.5) and vs choice 2 (unit 1.0): both are just "different".
    np.testing.assert_allclose(nearest_distance([[0.0, 0.5], [0.0, 1.0], [0.3, 0.0]], data, cat),
                               [1.0, 1.0, 0.3])


def test_mean_matches_the_forest_and_is_in_original_units():
    X, y = _data()
    model = ExtraTreesSurrogate(random_state=0).fit(X, y)
    Q = np.random.default_rng(2).random((5, 2))
    mean, _ = model.predict(Q)
    np.testing.assert_allclose(mean, model.y_mean_ + model.y_std_ * model.forest_.predict(Q))
    assert np.all((mean > 8.5) & (mean < 11.5))
    # Interpolates training data closely (min_samples_split=2 grows the trees out).
    fit_mean, _ = model.predict(X)
    assert np.abs(fit_mean - y).max() < 0.3


def test_distance_term_grows_uncertainty_away_from_data():
    X, y = _data()
    near, far = X[:1] + 0.01, np.array([[1.0, 1.0]])
    dist = ExtraTreesSurrogate(uncertainty="distance", random_state=0).fit(X, y)
    trees = ExtraTreesSurrogate(uncertainty="trees", random_state=0).fit(X, y)
    _, s_near = dist.predict(near)
    _, s_far = dist.predict(far)
    _, t_far = trees.predict(far)
    assert s_far[0] > 3 * s_near[0]
    assert s_far[0] > 3 * t_far[0]
    # Exactly the formula: var_trees + (2 d)^2 in standardized units.
    d = nearest_distance(far, X)[0]
    expected = trees.y_std_ * np.sqrt((t_far[0] / trees.y_std_) ** 2 + (2 * d) ** 2)
    assert s_far[0] == pytest.approx(expected)


def test_across_tree_variance_alone_does_not_grow_far_away():
    # The weakness the paper fixes: far from the data all trees end in the same boundary
    # leaves, so their spread there is no larger than inside the data.
    X, y = _data()
    trees = ExtraTreesSurrogate(uncertainty="trees", random_state=0).fit(X, y)
    _, s_far = trees.predict(np.array([[1.0, 1.0], [0.9, 1.0]]))
    _, s_data = trees.predict(X + 0.005)
    assert s_far.max() <= 2 * np.median(s_data) + 1e-12


def test_same_random_state_same_model_and_constant_targets_are_fine():
    X, y = _data()
    Q = np.random.default_rng(3).random((4, 2))
    a = ExtraTreesSurrogate(random_state=5).fit(X, y).predict(Q)
    b = ExtraTreesSurrogate(random_state=5).fit(X, y).predict(Q)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    mean, std = ExtraTreesSurrogate(random_state=0).fit(X, np.full(len(X), -500.0)).predict(Q)
    np.testing.assert_allclose(mean, -500.0)
    assert np.all(np.isfinite(std))


def test_bad_uncertainty_name():
    with pytest.raises(ValueError):
        ExtraTreesSurrogate(uncertainty="gp")

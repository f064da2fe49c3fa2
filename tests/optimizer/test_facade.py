"""The ask/tell facade: determinism and resume, priors, batches, validation."""

import json
import math

import numpy as np
import pytest

from bebop_dsl.optimizer import BayesianOptimizer
from bebop_dsl.optimizer.space import Categorical, Integer, Ordinal, Real, SearchSpace

SPACE = SearchSpace([Real("a", -1.0, 1.0, std=0.2), Integer("n", 0, 5),
                     Ordinal("o", [0.1, 0.2, 0.5, 1.0]), Categorical("c", ["x", "y", "z"])])


def objective(p):
    return (-(p["a"] - 0.3) ** 2 - 0.1 * abs(p["n"] - 2) + (p["c"] == "y") + math.log(p["o"]))


def _run(opt, steps, journal):
    """Suggest/observe ``steps`` times, recording observations as a JSON journal would."""
    for _ in range(steps):
        p = opt.suggest()
        v = objective(p)
        opt.observe(p, v)
        journal.append(json.loads(json.dumps([p, v])))


def test_replay_from_journal_proposes_exactly_the_same_points():
    opt = BayesianOptimizer(SPACE, seed=7, n_initial=6, n_trees=20)
    journal = []
    _run(opt, 10, journal)
    # A parallel batch, observed in a different order than suggested.
    batch = opt.suggest_batch(3)
    for p in reversed(batch):
        opt.observe(p, objective(p))
        journal.append(json.loads(json.dumps([p, objective(p)])))
    # The run "crashes" right after one more suggestion whose result never arrived.
    opt.suggest()
    state = json.loads(json.dumps(opt.state_dict()))  # plain JSON, no pickle

    resumed = BayesianOptimizer.from_state_dict(state, observations=[tuple(e) for e in journal])
    assert resumed.n_observed == opt.n_observed and resumed.n_suggested == opt.n_suggested
    for _ in range(4):
        expected, got = opt.suggest(), resumed.suggest()
        assert got == expected
        opt.observe(expected, objective(expected))
        resumed.observe(got, objective(got))
    assert resumed.suggest_batch(2) == opt.suggest_batch(2)


def test_restore_with_explicit_counter_matches_and_needs_a_fresh_optimizer():
    opt = BayesianOptimizer(SPACE, seed=1, n_initial=5, n_trees=20)
    _run(opt, 8, [])
    fresh = BayesianOptimizer(SPACE, seed=1, n_initial=5, n_trees=20)
    fresh.restore(opt.observations(), n_suggested=opt.n_suggested)
    assert fresh.suggest() == opt.suggest()
    with pytest.raises(RuntimeError):
        fresh.restore([], 0)


def test_output_depends_on_seed_observations_and_suggestion_counter():
    def next_point(seed, extra_suggestions=0, steps=5):
        opt = BayesianOptimizer(SPACE, seed=seed, n_initial=5, n_trees=20)
        _run(opt, steps, [])
        for _ in range(extra_suggestions):
            opt.suggest()
        return opt.suggest()

    assert next_point(0) == next_point(0)
    assert next_point(0) != next_point(1)
    # In the initial design each point has its own RNG, so skipping one changes the next.
    assert next_point(0, steps=2) != next_point(0, extra_suggestions=1, steps=2)
    assert next_point(0, steps=2) != next_point(0, steps=3)


def test_state_dict_round_trip_and_validation():
    opt = BayesianOptimizer(SPACE, seed=3, search="random", priors={"a": 0.5}, prior_beta=5.0)
    state = opt.state_dict()
    assert json.loads(json.dumps(state)) == state
    again = BayesianOptimizer.from_state_dict(state)
    assert again.state_dict() == state
    with pytest.raises(ValueError):
        BayesianOptimizer.from_state_dict({**state, "format": "other"})
    with pytest.raises(ValueError):
        BayesianOptimizer.from_state_dict(state, space=SPACE.subspace(["a", "n"]))


def test_default_initial_design_is_ten_per_dimension():
    assert BayesianOptimizer(SPACE).n_initial == 40


def test_the_initial_design_starts_at_the_defaults_and_is_otherwise_unchanged():
    # HyperMapper (the paper's optimizer) puts the default configuration into its design.
    for search in ("bo", "random"):
        first = BayesianOptimizer(SPACE, seed=4, search=search)
        uniform = BayesianOptimizer(SPACE, seed=4, search=search, design_start="random")
        a = [first.suggest() for _ in range(5)]
        b = [uniform.suggest() for _ in range(5)]
        assert a[0] == SPACE.defaults() and b[0] != SPACE.defaults()
        assert a[1:] == b[1:]  # only point 0 is replaced: point k draws from its own RNG


def test_the_first_design_point_is_the_given_values_bit_for_bit():
    """Not their round trip through unit coordinates (0.02 in -0.05..0.05 comes back as
    0.020000000000000004): `bebop run` with the defaults must replay design point 0 exactly,
    and in a chaotic episode that last digit changed the outcome (Door, seed 1353)."""
    space = SearchSpace([Real("x", -0.05, 0.05, default=0.02), Real("y", -0.1, 0.1, default=0.03)])
    assert space.from_unit(space.to_unit(space.defaults())) != space.defaults()  # the trap is real
    for search in ("bo", "random"):
        assert BayesianOptimizer(space, seed=1, search=search).suggest() == {"x": 0.02, "y": 0.03}
    assert BayesianOptimizer(space, seed=1, priors={"x": -0.01}).suggest() == {"x": -0.01, "y": 0.03}


def test_a_state_saved_before_design_start_existed_restores_a_uniform_design():
    state = BayesianOptimizer(SPACE, seed=4, design_start="random").state_dict()
    del state["design_start"]
    assert BayesianOptimizer.from_state_dict(state).suggest() != SPACE.defaults()
    assert BayesianOptimizer.from_state_dict({**state, "design_start": "defaults"}).suggest() == SPACE.defaults()


@pytest.mark.slow
def test_priors_pull_suggestions_toward_the_prior_mean():
    space = SearchSpace([Real(f"x{i}", 0.0, 1.0, std=0.05) for i in range(3)])
    mean = {"x0": 0.8, "x1": 0.2, "x2": 0.5}
    centre = np.array([0.8, 0.2, 0.5])
    noise = np.random.default_rng(0)

    def distances(priors):
        opt = BayesianOptimizer(space, seed=0, n_initial=5, priors=priors, n_trees=20)
        out = []
        for k in range(20):
            p = opt.suggest()
            if k >= 5:  # the BO phase only: the prior acts through the acquisition
                out.append(np.linalg.norm(space.to_unit(p) - centre))
            opt.observe(p, float(noise.normal()))  # uninformative objective
        return np.median(out), opt

    with_prior, opt = distances(mean)
    without, _ = distances(None)
    assert with_prior < 0.5 * without, (with_prior, without)
    # The initial design starts at the prior mean (the previous subtree's best).
    assert opt.observations()[0][0] == mean


@pytest.mark.slow
def test_prior_fades_as_observations_accumulate():
    """πBO's exponent β/n: with much data the acquisition, not the prior, decides."""
    # A wrong prior 5 stds from the optimum: it costs evaluations but is overcome.
    space = SearchSpace([Real("x", 0.0, 1.0, std=0.15)])
    opt = BayesianOptimizer(space, seed=0, n_initial=3, priors={"x": 0.1}, prior_beta=10.0, n_trees=20)
    for k in range(40):
        p = opt.suggest()
        opt.observe(p, -abs(p["x"] - 0.9))  # the optimum is far from the (wrong) prior
    assert opt.best()[0]["x"] > 0.8


def test_suggest_batch_gives_distinct_points_and_discards_the_lies():
    opt = BayesianOptimizer(SPACE, seed=0, n_initial=4, n_trees=20)
    _run(opt, 6, [])
    twin = BayesianOptimizer(SPACE, seed=0, n_initial=4, n_trees=20).restore(opt.observations(), 6)
    batch = opt.suggest_batch(4)
    assert len({json.dumps(p, sort_keys=True) for p in batch}) == 4
    assert opt.n_observed == 6 and opt.n_suggested == 10
    # A batch is exactly asynchronous suggestions with the earlier points pending.
    asynchronous = []
    for _ in range(4):
        asynchronous.append(twin.suggest(pending=asynchronous))
    assert asynchronous == batch and twin.n_observed == 6
    # An initial-design batch can be requested before any result is back.
    early = BayesianOptimizer(SPACE, seed=0).suggest_batch(5)
    assert len(early) == 5


def test_suggestions_are_never_already_evaluated_points():
    space = SearchSpace([Categorical("c", ["a", "b", "c"]), Integer("n", 0, 2)])  # 9 points
    opt = BayesianOptimizer(space, seed=0, n_initial=3, n_trees=20)
    seen = []
    for _ in range(9):
        p = opt.suggest()
        seen.append((p["c"], p["n"]))
        opt.observe(p, float(p["n"]))
    assert len(set(seen[3:])) == len(seen[3:])  # BO-phase points are all new


def test_observe_validation_and_best():
    opt = BayesianOptimizer(SPACE, seed=0)
    with pytest.raises(ValueError):
        opt.best()
    p = SPACE.defaults()
    with pytest.raises(ValueError):
        opt.observe(p, float("nan"))
    with pytest.raises(ValueError):
        opt.observe({**p, "a": 3.0}, 1.0)
    opt.observe(p, 1.0)
    opt.observe({**p, "c": "z"}, 2.0)
    opt.observe({**p, "c": "y"}, 2.0)
    assert opt.best() == ({**p, "c": "z"}, 2.0)
    for bad in [dict(search="grid"), dict(uncertainty="gp"), dict(lie="median"), dict(design_start="mean")]:
        with pytest.raises(ValueError):
            BayesianOptimizer(SPACE, **bad)


def test_random_search_ignores_the_model():
    opt = BayesianOptimizer(SPACE, seed=0, search="random", n_initial=2)
    _run(opt, 5, [])
    assert all(SPACE.to_unit(p) is not None for p, _ in opt.observations())


def test_trees_only_ablation_and_a_space_from_tree_json():
    tree = {"parameters": [
        {"name": "grasp[0].yaw", "group": "grasp[0].yaw", "node": "n3", "behavior": "grasp",
         "type": "real", "low": -1.57, "high": 1.57, "default": 0.0, "std": 0.785,
         "learnable": True},
        {"name": "lift[0].threshold", "group": "lift[0].threshold", "node": "n1",
         "behavior": "lift", "type": "real", "default": 0.06, "learnable": False},
        {"name": "reach[0].side", "group": "reach[0].side", "node": "n4", "behavior": "reach",
         "type": "categorical", "choices": ["left", "right"], "learnable": True},
    ]}
    space = SearchSpace.from_parameters(tree["parameters"])
    opt = BayesianOptimizer(space, seed=0, uncertainty="trees", n_initial=3, n_trees=10)
    for _ in range(5):
        p = opt.suggest()
        assert set(p) == set(space.names)  # the fixed threshold is never proposed
        opt.observe(p, p["grasp[0].yaw"])
    assert opt.state_dict()["uncertainty"] == "trees"


def test_the_coordinate_design_moves_one_parameter_at_a_time_from_the_defaults():
    from bebop_dsl.optimizer import BayesianOptimizer, Integer, Real, SearchSpace

    space = SearchSpace([Real("x", -1, 1, default=0.0), Real("y", 0, 2, default=0.5), Integer("n", 1, 5, default=2)])
    opt = BayesianOptimizer(space, seed=0, design="coordinate")
    points = [opt.suggest() for _ in range(opt.n_initial)]
    assert points[0] == space.defaults() and len(points) == len({tuple(p.values()) for p in points})
    defaults = space.defaults()
    for p in points[1:]:
        assert sum(p[k] != defaults[k] for k in p) == 1  # one parameter moved
    assert {p["x"] for p in points} == {-1.0, -0.5, 0.0, 0.5, 1.0} and {p["n"] for p in points} == {1, 2, 4, 5}
    assert opt.n_initial == len(points) == 11  # y's and n's quarter points are their defaults: listed once


def test_the_mixed_design_puts_a_uniform_point_between_each_two_of_the_screen():
    from bebop_dsl.optimizer import BayesianOptimizer, Integer, Real, SearchSpace

    space = SearchSpace([Real("x", -1, 1, default=0.0), Real("y", 0, 2, default=0.5), Integer("n", 1, 5, default=2)])
    screen = BayesianOptimizer(space, seed=0, design="coordinate")
    screen_points = [screen.suggest() for _ in range(screen.n_initial)]
    mixed = BayesianOptimizer(space, seed=0, design="mixed")
    points = [mixed.suggest() for _ in range(mixed.n_initial)]
    assert mixed.n_initial == 2 * screen.n_initial - 1
    assert points[0::2] == screen_points  # the screen, in its order
    defaults = space.defaults()
    assert all(sum(p[k] != defaults[k] for k in p) > 1 for p in points[1::2])  # uniform: not one move
    resumed = BayesianOptimizer(space, seed=0, design="mixed")
    for p in points[:5]:
        resumed.replay(p, 0.0)
    assert resumed.suggest() == points[5]


def test_after_the_coordinate_screen_the_best_moves_are_tried_two_at_a_time():
    """Nut is solved when the grasp and the release height both move: the screen sees two
    partial gains, each alone short of success. The pairs of the best moves come right after
    the screen, best summed values first, then BO; a resumed run proposes the same."""
    from bebop_dsl.optimizer import BayesianOptimizer, Real, SearchSpace

    space = SearchSpace([Real(name, -1, 1, default=0.0) for name in ("a", "b", "c", "d", "e")])

    def reward(p):  # a and b must both be near 1; c helps a little; d and e do nothing
        return (p["a"] > 0.6) + (p["b"] > 0.6) + 3 * (p["a"] > 0.6 and p["b"] > 0.6) + 0.2 * (p["c"] > 0.6)

    opt = BayesianOptimizer(space, seed=0, design="coordinate")
    seen = []
    for _ in range(opt.n_initial + 3):
        p = opt.suggest()
        opt.observe(p, reward(p))
        seen.append(p)
    after = seen[opt.n_initial:]
    # the best move of each of a, b, c is 1.0 (its end, the first listed); a + b first
    assert after[0] == {"a": 1.0, "b": 1.0, "c": 0.0, "d": 0.0, "e": 0.0} and reward(after[0]) == 5
    assert [sorted(k for k in p if p[k] != 0.0) for p in after[1:3]] == [["a", "c"], ["b", "c"]]
    resumed = BayesianOptimizer(space, seed=0, design="coordinate")
    for p in seen[:opt.n_initial + 1]:
        resumed.replay(p, reward(p))
    assert resumed.suggest() == seen[opt.n_initial + 1]
    # no dimension better than point 0 alone: no pairs, BO straight away
    flat = BayesianOptimizer(space, seed=0, design="coordinate")
    for _ in range(flat.n_initial):
        flat.observe(flat.suggest(), 0.0)
    assert flat._next_pair() is None


def test_with_priors_the_coordinate_design_screens_around_the_prior_means():
    """Values carried by `compile --reuse` are nearly right for the changed task: the design
    moves each one by ±1 and ±2 prior stds (clipped to its range), not to the ends of its box;
    a dimension without a prior still crosses its range."""
    from bebop_dsl.optimizer import BayesianOptimizer, Real, SearchSpace

    space = SearchSpace([Real("x", -1, 1, default=0.5, std=0.1), Real("y", 0, 2, default=0.5)])
    opt = BayesianOptimizer(space, seed=0, design="coordinate", priors={"x": 0.5})
    points = [opt.suggest() for _ in range(opt.n_initial)]
    assert points[0] == {"x": 0.5, "y": 0.5}
    assert sorted(round(p["x"], 9) for p in points if p["y"] == 0.5) == [0.3, 0.4, 0.5, 0.6, 0.7]
    assert {p["y"] for p in points if p["x"] == 0.5} == {0.0, 0.5, 1.5, 2.0}
    assert opt.n_initial == len(points) == 8  # y's quarter point is its default: listed once
    clipped = BayesianOptimizer(space, seed=0, design="coordinate", priors={"x": 0.95})
    assert max(clipped.suggest()["x"] for _ in range(clipped.n_initial)) == 1.0

"""The adaptive evaluation rule (the paper's intensifier) and its fixed ablations."""
import pytest

from bebop_dsl.tuning.evaluation import EvaluationStrategy


def test_adaptive_rule_stops_hopeless_parameter_sets_early():
    rule = EvaluationStrategy.named("adaptive")
    assert not rule.should_stop([1.0, 1.1], best=100.0)  # fewer than 3 episodes
    assert rule.should_stop([1.0, 1.1, 0.9], best=100.0)  # clearly worse than the best
    assert not rule.should_stop([90.0, 110.0, 100.0], best=100.5)  # could still be the best
    assert not rule.should_stop([200.0, 210.0, 190.0], best=100.0)  # better: keep confirming
    assert rule.should_stop([200.0] * 20, best=100.0)  # at most 20
    assert not rule.should_stop([1.0, 1.0, 1.0], best=None)
    fixed = EvaluationStrategy.named("fixed-20")
    assert not fixed.should_stop([1.0] * 3, best=100.0) and fixed.should_stop([1.0] * 20, best=100.0)
    assert EvaluationStrategy.named("fixed-1").should_stop([1.0], best=None)
    with pytest.raises(ValueError):
        EvaluationStrategy.named("sometimes")


def test_the_paired_rule_compares_with_the_best_set_seed_by_seed():
    """Meta-World dial-turn: of the 30 sets bebop tried after the defaults, 17 played every
    training episode exactly as the defaults did (coordinates those episodes do not depend on),
    and the unpaired rule, whose mean was then not below the best's, played 13 of them in full:
    65,280 of the 10⁵ training steps. Paired with the best set's episodes on the same seeds,
    such a set stops after the first three."""
    paired, unpaired = EvaluationStrategy.named("adaptive-paired"), EvaluationStrategy.named("adaptive")
    best = [1600.0, 1500.0, 1700.0, 1590.0, 1580.0]
    value = sum(best) / len(best)
    assert paired.should_stop(best[:3], value, best)  # the same episodes: no better, settled
    assert not unpaired.should_stop(best[:3], value)
    assert not paired.should_stop(best[:2], value, best)  # fewer than 3 episodes
    assert paired.should_stop([b - 50.0 for b in best[:3]], value, best)  # worse on every seed
    assert not paired.should_stop([b + 50.0 for b in best[:3]], value, best)  # better on every seed
    assert not paired.should_stop([1700.0, 1400.0, 1700.0], value, best)  # better and worse: not settled
    # without the best set's episodes (the first evaluation of a stage), as adaptive
    assert paired.should_stop([1.0, 1.1, 0.9], 100.0) == unpaired.should_stop([1.0, 1.1, 0.9], 100.0)
    assert paired.should_stop([1.0] * 20, 100.0, best)  # at most 20


def test_the_race_stops_a_set_that_has_failed_more_than_a_solution_may():
    """Meta-World peg-insert-side: the defaults and the first screen point succeeded on 3 of 20
    training episodes, each played in full (about 9,000 steps) because its mean was above the
    best's; a set at a 95 % target may fail one of 20, so the race stops it at its second
    failure, whatever its mean. (Playing a set that would be the new best on to ten episodes,
    by its mean or seed by seed, solved dial-turn later or not at all: every set there fails
    the same early seeds, and stopping each at them compares them on the same ones.)"""
    race = EvaluationStrategy.named("adaptive-race", race_failures=EvaluationStrategy.tolerated_failures(0.95))
    assert race.race_failures == 1
    assert race.should_stop([900.0, 100.0, 120.0], best=None, failures=2)  # no best needed
    assert race.should_stop([900.0, 100.0, 120.0], best=50.0, failures=2)  # above the best: still no solution
    assert race.should_stop([100.0, 120.0, 900.0], best=500.0, failures=2)
    assert not race.should_stop([900.0, 100.0], best=None, failures=2)  # fewer than 3 episodes
    assert not race.should_stop([900.0, 880.0, 120.0], best=500.0, failures=1)  # one failure is tolerated
    assert race.should_stop([900.0] * 20, best=500.0, failures=0)  # at most 20
    adaptive = EvaluationStrategy.named("adaptive", race_failures=1)  # only the race strategy races
    assert adaptive.race_failures is None and not adaptive.should_stop([900.0, 100.0, 120.0], best=50.0, failures=2)
    assert EvaluationStrategy.tolerated_failures(1.0) == 0
    assert EvaluationStrategy.tolerated_failures(0.9) == 2
    assert EvaluationStrategy.tolerated_failures(None) == 1

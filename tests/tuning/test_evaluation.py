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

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

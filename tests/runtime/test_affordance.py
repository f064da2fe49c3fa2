"""MAPLE's dense affordance of a primitive call."""
import numpy as np
import pytest

from bebop_dsl.runtime.policy import affordance


def test_affordance_is_one_inside_and_decays_outside():
    region = [(np.array([0.0, 0.0, 0.8]), np.array([0.03, 0.03, 0.03]))]
    assert affordance(region, np.array([0.02, 0.0, 0.8])) == 1.0
    outside = affordance(region, np.array([0.13, 0.0, 0.8]))
    assert outside == pytest.approx(1 - np.tanh(10 * 0.1))
    assert affordance(None, np.zeros(3)) == 1.0 and affordance([], np.zeros(3)) == 0.0

"""The policy's tick semantics and episode accounting, on the pure-numpy toy backend."""
import json
from pathlib import Path

import pytest

from bebop_dsl.runtime.policy import FAILURE_PENALTY, Policy

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture
def policy():
    return Policy(json.loads((FIXTURES / "toy_lift.json").read_text()))


def test_a_good_tree_succeeds_and_extrapolates_its_last_reward(policy):
    policy.values.assign("grasp[0].offset", (0.0, 0.0, 0.0))
    policy.values.assign("reach[0].offset", (0.0, 0.0, 0.1))
    result = policy.run_episode(3)
    assert result.status == "success" and result.success
    assert [c.primitive for c in result.calls] == ["grasp", "reach"]
    assert result.steps < policy.horizon
    # the tree stopped early: the rest of the horizon is paid at the last step's reward
    steps_rewards = policy.episode.rewards
    assert result.dense_reward == pytest.approx(sum(steps_rewards) + steps_rewards[-1] * (policy.horizon - result.steps))


def test_a_failed_grasp_fails_the_tree_and_costs_the_failure_penalty(policy):
    policy.values.assign("grasp[0].offset", (0.05, 0.05, 0.05))  # too far from the cube to hold it
    result = policy.run_episode(3)
    assert result.status == "failure" and not result.success
    assert result.failed_node == "n3"
    assert result.reward == pytest.approx(result.dense_reward - result.affordance_penalty - FAILURE_PENALTY)
    assert result.affordance_penalty > 0  # the grasp aimed outside the cube's 3 cm region


def test_episodes_are_a_pure_function_of_parameters_and_seed(policy):
    first = [policy.run_episode(s).to_json() for s in (5, 6, 5)]
    assert first[0] == first[2] and first[0] != first[1]


def test_affordance_switch_changes_only_the_training_reward(policy):
    policy.values.assign("grasp[0].offset", (0.05, 0.05, 0.05))
    with_penalty = policy.run_episode(1)
    policy.use_affordances = False
    without = policy.run_episode(1)
    assert without.dense_reward == with_penalty.dense_reward
    assert without.reward == pytest.approx(with_penalty.reward + with_penalty.affordance_penalty)


def test_a_tree_asking_for_what_the_backend_lacks_is_refused_when_bound():
    from bebop_dsl.runtime.backend import BackendConfigError

    tree = json.loads((FIXTURES / "toy_lift.json").read_text())
    tree["root"]["children"][0]["check"] = {"call": "temperature", "args": [{"obj": "cube"}]}
    tree["root"]["children"][1]["children"][1]["primitive"] = "teleport"
    with pytest.raises(BackendConfigError) as err:
        Policy(tree)
    assert "node n1 (cube at none (0, 0, 0.1)) uses the observable 'temperature'" in str(err.value)
    assert "runs the primitive 'teleport', which the toy backend does not have" in str(err.value)

"""An episode is judged and rewarded on the goal file's own terms (success goal, reward goal),
goes on while its goals are false, and follows goal stages in order; `success env` keeps the
paper's protocol. Played on the toy backend, whose own success test is "the cube is lifted"."""
import pytest

from bebop_dsl.runtime.policy import GOAL_REWARD_SCALE, Policy
from tests.support.toy import toy_tree

OFF_CENTRE = "goal at(cube, none, (0.1, 0, 0.1))"


def play(tree, seed=0, **values):
    policy = Policy(tree)
    policy.values.values.update(values)
    return policy.run_episode(seed)


def test_success_is_the_goals_not_the_environments_test():
    tree = toy_tree(OFF_CENTRE)
    assert tree["success"] == "goal" and tree["goals"][0]["label"].startswith("at cube none (0.1, 0, 0.1)")
    # lifted at the centre, 10 cm short of the goal: the environment says lifted, the goal does not
    missed = play(tree, **{"reach[0].adjust.x": -0.1})
    assert missed.env_success and missed.goal_success is False and missed.success is False
    reached = play(tree)
    assert reached.goal_success and reached.success
    # the paper's protocol judges by the environment's test
    env_judged = play(toy_tree(OFF_CENTRE, "success env"), **{"reach[0].adjust.x": -0.1})
    assert env_judged.success and env_judged.goal_success is False


def test_a_success_with_the_goal_false_is_ticked_again_until_a_pass_changes_nothing():
    # The reach "arrives" 8 cm beside the goal: the tree returns Success with the goal false.
    # The paper's rule ends the episode there; the goal rule ticks again, and stops because the
    # second pass changes no condition (the grasp and the reach are already done): no steps are
    # spent redoing them, and the episode is not a success.
    values = {"reach[0].adjust.y": 0.08}
    paper = play(toy_tree(OFF_CENTRE, "success env\nreward env"), **values)
    goal = play(toy_tree(OFF_CENTRE, "reward env"), **values)
    assert paper.status == goal.status == "success"
    assert goal.steps == paper.steps and not goal.success
    assert [c.primitive for c in goal.calls] == ["grasp", "reach"]


def test_goal_reward_is_full_once_the_goals_hold_and_lower_when_they_do_not():
    tree = toy_tree(OFF_CENTRE)
    assert tree["reward"] == "goal"
    reached, missed = play(tree), play(tree, **{"reach[0].adjust.x": -0.1})
    # from the step the goals hold on, every step (and the extrapolated rest) earns the full scale
    assert reached.dense_reward == pytest.approx(GOAL_REWARD_SCALE * 60, rel=0.25)
    assert reached.dense_reward <= GOAL_REWARD_SCALE * (60 + 10)
    assert 0 < missed.dense_reward < reached.dense_reward
    # nearer misses earn more: the reward says how nearly the goals hold
    nearer = play(tree, **{"reach[0].adjust.x": -0.05})
    assert missed.dense_reward < nearer.dense_reward < reached.dense_reward


def test_stages_are_reached_in_order():
    two_stages = "goal at(cube, none, (0, 0, 0.1))\nthen goal at(cube, none, (0.1, 0, 0.1))"
    tree = toy_tree(two_stages)
    assert tree["root"]["type"] == "sequence_memory" and [g["stage"] for g in tree["goals"]] == [0, 1]
    assert play(tree).success
    # a tree that goes straight to the second place never met the first stage: not a success,
    # though the last stage's goal holds (judged with its own goals alone, it succeeds)
    straight = toy_tree("goal at(cube, none, (0.1, 0, 0.1))")
    assert play(straight).success
    result = play(dict(straight, goals=tree["goals"]))
    assert result.env_success and result.goal_success is False


def test_trees_compiled_before_goals_judged_episodes_keep_the_papers_protocol():
    tree = toy_tree(OFF_CENTRE)
    for key in ("goals", "success", "reward"):
        del tree[key]
    result = play(tree, **{"reach[0].adjust.x": -0.1})
    assert result.success and result.goal_success is None


def test_the_goal_reward_reads_conditions_with_declared_values_not_the_candidates():
    from bebop_dsl.compiler import Sources, compile_texts
    from tests.support.toy import TOY_DOMAIN, toy_task

    domain = TOY_DOMAIN.replace("    param threshold: float = 0.03\n    exclusive rel, offset",
                                "    learn threshold: real in 0 .. 0.5 default 0.03\n    exclusive rel, offset")
    tree = compile_texts(Sources("toy.bdl", domain, "t.goal", toy_task(OFF_CENTRE)))
    assert any(p["name"] == "at[0].threshold" and p["learnable"] for p in tree["parameters"])
    policy = Policy(tree)
    policy.start_episode(0)
    honest = policy.goal_reward()
    policy.values.values["at[0].threshold"] = 0.5  # a candidate that would call the cube "there" already
    assert policy.check_condition({"check": tree["root"]["children"][0]["check"]})  # the tree's own node does
    assert policy.goal_reward() == honest < GOAL_REWARD_SCALE  # the reward does not

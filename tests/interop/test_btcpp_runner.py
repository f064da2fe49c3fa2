"""The BehaviorTree.CPP runner plays the same episodes as the py_trees Policy.

For each tree, parameter setting and seed, both engines start from the same backend state and
must produce the same EpisodeResult, field for field (status, steps, rewards, penalties,
success, fault, failed node and the list of primitive calls with their affordances).
"""
import copy
import json
import xml.etree.ElementTree as ET

import pytest

bt = pytest.importorskip("behaviortreepy")

from bebop_dsl.interop.btcpp import export_btcpp, import_btcpp  # noqa: E402
from bebop_dsl.interop.btcpp_runner import BTCPPPolicy, loadable_xml, run_episode_btcpp  # noqa: E402
from bebop_dsl.backends.protocol import PrimitiveResult  # noqa: E402
from bebop_dsl.backends.toy import ToyBackend  # noqa: E402
from bebop_dsl.runtime.policy import FAILURE_PENALTY, Policy  # noqa: E402
from tests.support.paths import FIXTURES

SEEDS = range(6)

GOOD_LIFT = {"grasp[0].offset": (0.0, 0.0, 0.0), "reach[0].offset": (0.0, 0.0, 0.1)}
GOOD_TWO = {**GOOD_LIFT, "grasp[1].offset": (0.0, 0.0, 0.0), "reach[1].offset": (0.1, 0.0, 0.1)}

SETTINGS = {
    "toy_lift.json": {
        "defaults (grasp too high: fails)": {},
        "good": GOOD_LIFT,
        "grasp outside the affordance": {"grasp[0].offset": (0.05, 0.05, 0.05)},
        "reach misses the goal": {"grasp[0].offset": (0.0, 0.0, 0.0), "reach[0].offset": (0.15, -0.15, 0.0)},
    },
    "toy_two_goals.json": {
        "defaults (first grasp fails)": {},
        "good": GOOD_TWO,
        "second grasp off by 2 cm (max_calls 2, then failure)": {**GOOD_TWO, "grasp[1].offset": (0.02, 0.0, 0.0)},
        "second reach off its affordance": {**GOOD_TWO, "reach[1].offset": (0.1, 0.0, 0.0)},
        "first reach off: the reactive root keeps returning to goal one": {**GOOD_TWO, "reach[0].offset": (0.0, 0.0, 0.03)},
    },
}
CASES = [(f, name) for f, settings in SETTINGS.items() for name in settings]


def load(name):
    return json.loads((FIXTURES / name).read_text())


def py_trees_results(tree, setting, seeds=SEEDS, backend=None):
    policy = Policy(tree, backend)
    for name, value in setting.items():
        assert not policy.values.assign(name, value)
    return [policy.run_episode(s).to_json() for s in seeds], policy.values


@pytest.mark.parametrize("fixture, setting", CASES)
def test_btcpp_episodes_equal_py_trees_episodes(fixture, setting):
    tree = load(fixture)
    expected, values = py_trees_results(tree, SETTINGS[fixture][setting])
    # the values travel in the XML's ports only: the runner reads them back from there
    policy = BTCPPPolicy(tree, export_btcpp(tree, values), ToyBackend(tree["env"], tree["objects"]))
    got = [policy.run_episode(s).to_json() for s in SEEDS]
    assert got == expected


def test_the_cases_cover_success_failure_and_penalties():
    outcomes = set()
    for fixture, setting in CASES:
        results, _ = py_trees_results(load(fixture), SETTINGS[fixture][setting], seeds=range(2))
        for r in results:
            outcomes.add(r["status"])
            if r["affordance_penalty"] > 0:
                outcomes.add("penalty")
            if len({c[0] for c in r["calls"]}) < len(r["calls"]):
                outcomes.add("a node called twice")
            if r["success"]:
                outcomes.add("env success")
    assert outcomes >= {"success", "failure", "penalty", "a node called twice", "env success"}


def test_values_argument_overrides_the_xml():
    tree = load("toy_lift.json")
    expected, _ = py_trees_results(tree, GOOD_LIFT)
    xml = export_btcpp(tree)  # defaults: this tree fails
    got = [run_episode_btcpp(tree, xml, None, dict(_flat(GOOD_LIFT)), s).to_json() for s in SEEDS]
    assert got == expected and all(r["status"] == "success" for r in got)


def test_horizon_runs_out_with_the_tree_still_running():
    tree = load("toy_two_goals.json")
    tree["env"]["horizon"] = 9  # enough for the first grasp and part of the reach
    expected, values = py_trees_results(tree, GOOD_TWO)
    assert {r["status"] for r in expected} == {"running"}
    got = [BTCPPPolicy(tree, export_btcpp(tree, values)).run_episode(s).to_json() for s in SEEDS]
    assert got == expected


def test_the_runner_executes_the_xml_structure():
    tree = load("toy_two_goals.json")
    doc = ET.fromstring(export_btcpp(tree, dict(_flat(GOOD_TWO))))
    memory = next(doc.iter("Sequence"))
    memory.remove(memory[0])  # no release: grasping the can drags the held cube off goal one
    edited_xml = ET.tostring(doc, encoding="unicode")
    expected, _ = py_trees_results(import_btcpp(edited_xml, tree), {})
    got = [BTCPPPolicy(tree, edited_xml).run_episode(s).to_json() for s in SEEDS]
    assert got == expected
    assert all("open" not in [c[1] for c in r["calls"]] for r in got)
    original, _ = py_trees_results(tree, GOOD_TWO)
    assert got != original


class FaultyToy(ToyBackend):
    """The toy world whose simulation 'faults' on the third primitive call of an episode."""

    def reset(self, seed):
        super().reset(seed)
        self.n_calls = 0

    def run_primitive(self, name, inputs, max_steps, stop=None):
        result = super().run_primitive(name, inputs, max_steps, stop)
        self.n_calls += 1
        if self.n_calls == 3:
            return PrimitiveResult(result.steps, result.rewards, False, result.target, fault="unstable contact")
        return result


def test_simulation_faults_are_scored_the_same():
    tree = load("toy_two_goals.json")
    expected, values = py_trees_results(tree, GOOD_TWO, backend=FaultyToy(tree["env"], tree["objects"]))
    assert all(r["fault"] == "unstable contact" and r["status"] == "failure" for r in expected)
    policy = BTCPPPolicy(tree, export_btcpp(tree, values), FaultyToy(tree["env"], tree["objects"]))
    got = [policy.run_episode(s).to_json() for s in SEEDS]
    assert got == expected
    assert all(r["reward"] == pytest.approx(r["dense_reward"] - r["affordance_penalty"] - FAILURE_PENALTY) for r in got)


def test_an_error_inside_a_node_is_raised_not_turned_into_failure():
    tree = load("toy_lift.json")

    class Broken(ToyBackend):
        broken = True

        def observe(self, name, *args):
            if self.broken:
                raise KeyError(f"no observable {name}")
            return super().observe(name, *args)

    policy = BTCPPPolicy(tree, backend=Broken(tree["env"], tree["objects"]))
    with pytest.raises(KeyError, match="no observable pos"):
        policy.run_episode(0)
    # the policy is still usable afterwards, and plays as py_trees does
    policy.backend.broken = False
    expected, _ = py_trees_results(tree, {}, seeds=[0])
    assert [policy.run_episode(0).to_json()] == expected


def test_behaviortreepy_needs_the_port_free_document():
    """Why `loadable_xml` exists: behaviortreepy's Python node types declare no ports, and
    BT.CPP refuses undeclared port attributes. If a later behaviortreepy lifts this, this test
    says so and the stripping can go."""
    tree = load("toy_lift.json")
    factory = bt.BehaviorTreeFactory()
    factory.register_simple_condition("At", lambda node: bt.NodeStatus.SUCCESS)
    for tag in ("Grasp", "Reach"):
        factory.register_simple_stateful_action(tag, lambda n: bt.NodeStatus.SUCCESS, lambda n: bt.NodeStatus.SUCCESS, None)
    with pytest.raises(RuntimeError, match="providedPorts"):
        factory.create_tree_from_text(export_btcpp(tree))
    stripped = loadable_xml(export_btcpp(tree))
    assert factory.create_tree_from_text(stripped).tick_exactly_once() == bt.NodeStatus.SUCCESS
    # the structure and the names survive the stripping
    original, loaded = ET.fromstring(export_btcpp(tree)), ET.fromstring(stripped)
    assert [(e.tag, e.get("name")) for e in original.find("BehaviorTree").iter()] == \
           [(e.tag, e.get("name")) for e in loaded.find("BehaviorTree").iter()]


def _flat(groups):
    for group, vec in groups.items():
        for c, v in zip("xyz", vec):
            yield f"{group}.{c}", v


def test_episodes_are_independent_of_the_previous_one():
    tree = load("toy_two_goals.json")
    xml = export_btcpp(tree, dict(_flat(GOOD_TWO)))
    policy = BTCPPPolicy(tree, xml)
    short = copy.deepcopy(tree)
    short["env"]["horizon"] = 9  # stop mid-episode with nodes RUNNING ...
    cut = BTCPPPolicy(short, export_btcpp(short, dict(_flat(GOOD_TWO))), policy.backend)
    cut.run_episode(1)
    fresh = BTCPPPolicy(tree, xml).run_episode(4).to_json()
    policy.run_episode(1)  # ... and after a full one: the next episode starts clean either way
    assert policy.run_episode(4).to_json() == fresh


def reactive_tree():
    """fallback(near: the gripper within 3 cm of the cube, grasp cube with 2 calls allowed).

    With a grasp offset just over the toy's grip tolerance, the first grasp call brings the
    gripper near the cube without holding it: the action stays RUNNING (not done, a call left)
    while the condition before it turns true. A reactive fallback re-checks the condition on
    the next tick and succeeds; a non-reactive one would call the grasp again and then fail.
    This is what tells ReactiveFallback from Fallback apart."""
    tree = load("toy_lift.json")
    near = {"op": "<", "args": [{"call": "dist", "args": [{"call": "eef", "args": []},
                                                            {"call": "pos", "args": [{"obj": "cube"}]}]},
                                 {"num": 0.03}]}
    grasp = copy.deepcopy(tree["root"]["children"][1]["children"][0])
    grasp.update(id="n2", max_calls=2)
    tree["root"]["children"] = [
        {"id": "n1", "type": "condition", "name": "near", "label": "gripper near cube", "args": {"o": "cube"},
         "source": {"file": "t", "line": 1, "col": 1}, "check": near},
        grasp,
    ]
    tree["parameters"] = [dict(p, node="n2") for p in tree["parameters"] if p["behavior"] == "grasp"]
    return tree


@pytest.mark.parametrize("offset", [(0.02, 0.0, 0.0), (0.0, 0.0, 0.0), (0.05, 0.05, 0.05)])
def test_reactive_fallback_rechecks_its_condition_while_an_action_runs(offset):
    tree = reactive_tree()
    expected, values = py_trees_results(tree, {"grasp[0].offset": offset})
    got = [BTCPPPolicy(tree, export_btcpp(tree, values)).run_episode(s).to_json() for s in SEEDS]
    assert got == expected
    if offset == (0.02, 0.0, 0.0):  # the interesting case: success after a single grasp call
        assert all(r["status"] == "success" and len(r["calls"]) == 1 for r in got)

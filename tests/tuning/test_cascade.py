"""Cascade subtrees (cascaded learning)."""
import json

from bebop_dsl.tuning.cascade import cascade, free_actions
from tests.support.paths import FIXTURES


def toy_tree():
    return json.loads((FIXTURES / "toy_lift.json").read_text())


def test_cascade_subtrees_grow_action_by_action():
    tree = toy_tree()
    assert free_actions(tree) == ["n3", "n4"]
    first, whole = cascade(tree)
    assert whole is tree
    # subtree 1: the goal fallback with the grasp alone (the single-child sequence collapsed)
    assert [c["id"] for c in first["root"]["children"]] == ["n1", "n3"]
    assert {p["node"] for p in first["parameters"]} == {"n1", "n3"}

"""The shipped tasks compile to the paper's reference trees (docs/method.md)."""
import json

import pytest

from bebop_dsl.compiler import compile_files, compile_to_text
from bebop_dsl.treefile import validate_tree

from tests.support.compiler import TASKS
from tests.support.paths import ROOT

pytestmark = pytest.mark.usefixtures("in_repo_root")


def leaf(node):
    """(type, name/primitive, key args) of a leaf, for structural comparison."""
    if node["type"] == "condition":
        return ("condition", node["name"], node["args"])
    assert node["name"] == node["primitive"]   # the robosuite domain names actions after primitives
    return ("action", node["primitive"], node["args"].get("o"), node["args"].get("rel"))


def structure(node):
    if node["type"] in ("sequence", "fallback", "sequence_memory"):
        return (node["type"], [structure(c) for c in node["children"]])
    return leaf(node)


def F(*c):
    return ("fallback", list(c))


def S(*c):
    return ("sequence", list(c))


def SM(*c):
    return ("sequence_memory", list(c))


def at(o, rel, offset, free=False):
    return ("condition", "at", {"o": o, "rel": rel, "offset": list(offset), "free": free})


def act(primitive, o=None, rel=None):
    return ("action", primitive, o, rel)


REFERENCE = {
    "lift": F(at("cube", "none", (0.0, 0.0, 0.1)), S(act("grasp", "cube"), act("reach", "cube", "none"))),
    "door": F(("condition", "angle_above", {"o": "door"}),
              S(F(("condition", "angle_above", {"o": "handle"}),
                  S(act("grasp", "handle"), act("reach", "handle", "handle"))),
                act("reach", "handle", "handle"))),
    "pnp": F(at("can", "none", (0.0, 0.15, 0.0), True),
             S(act("grasp", "can"), act("reach", "can", "none"), act("open"))),
    "wipe": SM(*[act("push", "centroid")] * 4),
    "stack": F(at("red", "green", (0.0, 0.0, 0.02), True),
               S(act("grasp", "red"), act("reach", "red", "green"), act("open"))),
    "nut": F(at("nut", "none", (0.125, -0.1, 0.0), True),
             S(act("grasp", "nut"), act("reach", "nut", "none"), act("open"))),
    "cleanup": S(F(at("spam", "none", (-0.15, -0.15, 0.0), True),
                   S(act("grasp", "spam"), act("reach", "spam", "none"), act("open"))),
                 F(at("jello", "none", (-0.15, 0.15, 0.0)), act("push_to", "jello"))),
    "peg": F(at("peg", "none", (0.0, -0.15, 0.1)),
             S(F(("condition", "aligned", {"o": "peg"}), S(act("grasp", "peg"), act("atomic", "peg"))),
               act("atomic", "peg"))),
}

GOAL_THRESHOLDS = {"lift": 0.06, "pnp": 0.07, "cleanup": 0.08, "door": 0.3}


@pytest.mark.parametrize("name", TASKS)
def test_reference_tree(name):
    doc = compile_files("domains/robosuite-paper.bdl", f"tasks/paper/{name}.goal")
    assert structure(doc["root"]) == REFERENCE[name]


@pytest.mark.parametrize("name", sorted(GOAL_THRESHOLDS))
def test_goal_threshold_is_fixed(name):
    doc = compile_files("domains/robosuite-paper.bdl", f"tasks/paper/{name}.goal")
    goal_nodes = [doc["root"]["children"][0]] if doc["root"]["type"] == "fallback" else \
        [c["children"][0] for c in doc["root"]["children"]]
    for node in goal_nodes:
        params = [p for p in doc["parameters"] if p["node"] == node["id"]]
        assert [(p["default"], p["learnable"]) for p in params] == [(GOAL_THRESHOLDS[name], False)]


def test_door_handle_threshold_is_learnable_and_reaches_are_distinct():
    doc = compile_files("domains/robosuite-paper.bdl", "tasks/paper/door.goal")
    by_name = {p["name"]: p for p in doc["parameters"]}
    handle = by_name["angle_above[1].threshold"]
    assert handle["learnable"] and (handle["low"], handle["high"]) == (0.0, 1.0)
    assert by_name["reach[0].offset.y"]["high"] == 0.1
    assert by_name["reach[1].offset.y"]["high"] == 0.15


@pytest.mark.parametrize("name", TASKS)
def test_golden_bytes(name):
    golden = (ROOT / "tests" / "golden" / f"{name}.json").read_text()
    assert compile_to_text("domains/robosuite-paper.bdl", f"tasks/paper/{name}.goal") == golden


@pytest.mark.parametrize("name", TASKS)
def test_deterministic_and_valid(name):
    first = compile_to_text("domains/robosuite-paper.bdl", f"tasks/paper/{name}.goal")
    second = compile_to_text("domains/robosuite-paper.bdl", f"tasks/paper/{name}.goal")
    assert first == second
    doc = validate_tree(json.loads(first))
    names = [p["name"] for p in doc["parameters"]]
    assert len(names) == len(set(names))
    ids = []

    def walk(n):
        ids.append(n["id"])
        for c in n.get("children", []):
            walk(c)
    walk(doc["root"])
    assert ids == [f"n{i}" for i in range(len(ids))]
    for p in doc["parameters"]:
        assert p["node"] in ids
        if p["learnable"] and p["type"] == "real":
            assert p["low"] <= p["default"] <= p["high"]


def test_param_refs_resolve():
    doc = compile_files("domains/robosuite-paper.bdl", "tasks/paper/peg.goal")
    groups = {p["group"] for p in doc["parameters"]}

    def refs(e):
        if isinstance(e, dict):
            if "param" in e:
                yield e["param"]
            for v in e.values():
                yield from refs(v)
        elif isinstance(e, list):
            for v in e:
                yield from refs(v)
    found = set(refs(doc["root"]))
    assert found and found <= groups
    assert "atomic[1].offset" in found
    assert {n: p["default"] for n, p in ((p["name"], p) for p in doc["parameters"])}["atomic[1].offset.y"] == -0.15


def test_a_task_overrides_a_condition_parameter_but_not_one_its_goal_fixes():
    """door.goal overrides the handle threshold (`override angle_above.threshold ...`); the
    goal's own `with threshold = 0.3` on the door stays fixed."""
    doc = json.loads(compile_to_text("domains/robosuite-paper.bdl", "tasks/paper/door.goal"))
    th = {p["name"]: p for p in doc["parameters"] if p["name"].startswith("angle_above")}
    assert th["angle_above[0].threshold"]["learnable"] is False and th["angle_above[0].threshold"]["default"] == 0.3
    assert th["angle_above[1].threshold"]["learnable"] is True and th["angle_above[1].threshold"]["default"] == 0.95

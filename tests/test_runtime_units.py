"""Unit tests of the runtime's pure pieces: expressions, parameters, evaluation rule, journal, subtrees."""
import json
from pathlib import Path

import numpy as np
import pytest

from bebop_dsl.errors import BebopError
from bebop_dsl.tuning.evaluation import EvaluationStrategy
from bebop_dsl.runtime.expr import Evaluator, ExpressionError
from bebop_dsl.tuning.journal import Journal
from bebop_dsl.runtime.params import ParameterValues, apply_assignments, load_params_file, parse_literal
from bebop_dsl.runtime.policy import affordance
from bebop_dsl.tuning.cascade import cascade, free_actions

FIXTURES = Path(__file__).parent / "fixtures"


def toy_tree():
    return json.loads((FIXTURES / "toy_lift.json").read_text())


def num(x):
    return {"num": x}


def vec(*xs):
    return {"vec": [num(x) for x in xs]}


def test_expressions_compute_vectors_comparisons_and_observables():
    positions = {"cube": np.array([0.1, 0.0, 0.8]), "none": np.array([0.0, 0.0, 0.8])}
    ev = Evaluator(lambda name, *a: positions[a[0]] if name == "pos" else False, lambda n: 0.2)
    pos = lambda o: {"call": "pos", "args": [{"obj": o}]}
    assert ev.value({"call": "dist", "args": [pos("cube"), pos("none")]}) == pytest.approx(0.1)
    total = ev.value({"op": "+", "args": [pos("none"), vec(0, 0, 0.1)]})
    assert np.allclose(total, [0, 0, 0.9])
    lifted = {"op": "+", "args": [pos("none"), vec(0, 0, 0.1)]}
    assert ev.value({"attr": "z", "of": lifted}) == pytest.approx(0.9)
    check = {"op": "and", "args": [
        {"op": "<", "args": [{"call": "dist", "args": [pos("cube"), pos("none")]}, {"param": "t"}]},
        {"op": "not", "args": [{"call": "holding", "args": [{"obj": "cube"}]}]}]}
    assert ev.truth(check) is True
    assert ev.value({"op": "neg", "args": [num(2)]}) == -2.0


def test_expression_type_errors_are_reported_not_crashing():
    ev = Evaluator(lambda *a: None, lambda n: 0.0)
    with pytest.raises(ExpressionError):
        ev.value({"op": "<", "args": [vec(0, 0, 0), num(1)]})
    with pytest.raises(ExpressionError):
        ev.truth(num(1))
    with pytest.raises(ExpressionError):
        ev.value({"bogus": 1})


def test_parameter_groups_bounds_and_set_assignments():
    values = ParameterValues(toy_tree()["parameters"])
    assert np.allclose(values["grasp[0].offset"], [0, 0, 0.025])
    apply_assignments(["grasp[0].offset=(0.01, -0.02, 0.03)", "reach[0].offset.z=0.1"], values)
    assert np.allclose(values["grasp[0].offset"], [0.01, -0.02, 0.03])
    assert values["reach[0].offset.z"] == 0.1
    with pytest.raises(BebopError) as err:
        apply_assignments(["grasp[0].yaw=9", "reach[9].offset=1", "grasp[0].offset=(1,2", "nonsense"], values)
    text = err.value.render()
    assert "outside its bounds -1.57 .. 1.57" in text
    assert "unknown parameter 'reach[9].offset'" in text
    assert "cannot read this value" in text
    assert "expected NAME=VALUE" in text
    assert values["grasp[0].yaw"] == 0.0  # nothing bad was applied


def test_parse_literal():
    assert parse_literal("(0, 0, 0.01)") == ((0, 0, 0.01), None)
    assert parse_literal("-1.5e-2") == (-0.015, None)
    assert parse_literal("true") == (True, None)
    assert parse_literal("(1,,2)")[1] is not None
    assert parse_literal("1 2")[1] == 3


def test_params_file_errors_point_at_the_key(tmp_path):
    values = ParameterValues(toy_tree()["parameters"])
    path = tmp_path / "best.json"
    path.write_text('{\n  "params": {\n    "grasp[0].yaw": 0.5,\n    "grasp[0].offset.z": 2\n  }\n}\n')
    with pytest.raises(BebopError) as err:
        load_params_file(path, values)
    assert f"{path}:4:5: error: grasp[0].offset.z = 2 is outside its bounds" in err.value.render()
    path.write_text('{"grasp[0].yaw": }')
    with pytest.raises(BebopError) as err:
        load_params_file(path, values)
    assert f"{path}:1:18: error: invalid JSON" in err.value.render()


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


def test_affordance_is_one_inside_and_decays_outside():
    region = [(np.array([0.0, 0.0, 0.8]), np.array([0.03, 0.03, 0.03]))]
    assert affordance(region, np.array([0.02, 0.0, 0.8])) == 1.0
    outside = affordance(region, np.array([0.13, 0.0, 0.8]))
    assert outside == pytest.approx(1 - np.tanh(10 * 0.1))
    assert affordance(None, np.zeros(3)) == 1.0 and affordance([], np.zeros(3)) == 0.0


def test_journal_survives_a_torn_last_line(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    journal.append({"kind": "header"})
    journal.append({"kind": "evaluation", "index": 0})
    with open(journal.path, "a") as f:
        f.write('{"kind": "evaluation", "ind')  # a crash in the middle of a write
    contents = journal.read()
    assert [r["kind"] for r in contents.records] == ["header", "evaluation"]
    assert contents.torn == b'{"kind": "evaluation", "ind'
    journal.repair_torn_tail()  # what --resume does before it appends again
    journal.append({"kind": "evaluation", "index": 1})
    assert [r.get("index") for r in journal.read().records] == [None, 0, 1]
    assert (tmp_path / "journal.jsonl.torn").read_bytes() == b'{"kind": "evaluation", "ind\n'  # kept aside


def test_cascade_subtrees_grow_action_by_action():
    tree = toy_tree()
    assert free_actions(tree) == ["n3", "n4"]
    first, whole = cascade(tree)
    assert whole is tree
    # subtree 1: the goal fallback with the grasp alone (the single-child sequence collapsed)
    assert [c["id"] for c in first["root"]["children"]] == ["n1", "n3"]
    assert {p["node"] for p in first["parameters"]} == {"n1", "n3"}

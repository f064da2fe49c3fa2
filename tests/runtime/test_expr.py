"""The expression interpreter (never eval): values, truth and the errors of a bad tree."""
import numpy as np
import pytest

from bebop_dsl.runtime.expr import Evaluator, ExpressionError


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

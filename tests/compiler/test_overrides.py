"""`override` addresses every node of a behavior, or one planned node by index or label."""
import json

import pytest

from bebop_dsl.errors import BebopError
from tests.support.toy import TOY_DOMAIN
from bebop_dsl.compiler import Sources, compile_texts

TWO_REACHES = """\
goal at(cube, none, (0, 0, 0.1))
then goal at(cube, none, (0.1, 0, 0.1))
"""


def compile_with(overrides: str) -> dict:
    task = (f"task t\ndomain toy\nenv Toy {{ horizon: 60, origin: (0, 0, 0.8) }}\nobject cube = cube\n"
            f"{TWO_REACHES}{overrides}\n")
    return compile_texts(Sources("toy.bdl", TOY_DOMAIN, "t.goal", task))


def bounds(tree, name):
    spec = next(p for p in tree["parameters"] if p["name"] == name)
    return spec["low"], spec["high"], spec["default"]


def test_a_behavior_override_narrows_every_node_and_an_indexed_one_only_its_node():
    tree = compile_with("override reach.adjust in (-0.02, -0.02, -0.02) .. (0.02, 0.02, 0.02)\n"
                        "override reach[1].adjust in (-0.08, -0.08, -0.08) .. (0.08, 0.08, 0.08) default (0.01, 0, 0)")
    assert bounds(tree, "reach[0].adjust.x") == (-0.02, 0.02, 0.0)
    assert bounds(tree, "reach[1].adjust.x") == (-0.08, 0.08, 0.01)  # the single-node override wins
    assert bounds(tree, "reach[1].adjust.y") == (-0.08, 0.08, 0.0)


def test_a_node_can_be_named_by_its_label():
    tree = compile_with('override reach["reach cube none (0.1, 0, 0.1)"].adjust = (0, 0, 0.02)')
    fixed = [p for p in tree["parameters"] if p["name"].startswith("reach") and not p["learnable"]]
    assert {p["name"] for p in fixed} == {"reach[1].adjust.x", "reach[1].adjust.y", "reach[1].adjust.z"}


def test_an_override_of_a_node_that_does_not_exist_is_an_error_at_its_line():
    with pytest.raises(BebopError) as err:
        compile_with("override reach[2].adjust in (-0.02, -0.02, -0.02) .. (0.02, 0.02, 0.02)")
    text = err.value.render()
    assert "t.goal:7:10: error: `reach[2]` matches no planned node: the tree has 2 `reach` nodes, numbered from 0" in text
    with pytest.raises(BebopError, match="no `reach` node is labelled \"reach green\""):
        compile_with('override reach["reach green"].adjust = (0, 0, 0)')
    with pytest.raises(BebopError, match="a node index is a whole number"):
        compile_with("override reach[1.5].adjust = (0, 0, 0)")


def test_the_formatter_writes_single_node_overrides_back():
    from bebop_dsl.compiler.format import format_task
    from bebop_dsl.compiler.parse import parse_task

    text = ("task t\nenv Toy { horizon: 60, origin: (0, 0, 0.8) }\nobject cube = cube\n" + TWO_REACHES +
            'override reach[1].adjust = (0, 0, 0.02)\noverride reach["reach none"].adjust = (0, 0, 0)\nsuccess env\n')
    model = parse_task(text)
    assert parse_task(format_task(model)) == model
    assert 'override reach[1].adjust = (0, 0, 0.02)' in format_task(model)
    assert json.dumps(model.judge("success")) == '"env"' and model.judge("reward") == "goal"

"""`object NAME = ENTITY tag* with key = value, ...`: entity properties a goal file declares."""
from bebop_dsl.compiler.parse import parse_task
from bebop_dsl.compiler.format import format_task
from tests.support.compiler import compile_small, errors_of, task


def test_properties_reach_tree_json_and_only_when_declared():
    tree = compile_small(task("goal grasped(a)", objects="object a = a graspable with symmetry = 4, "
                                                          "grasp_point = (0, 0, 0.02), fixture = false\\n"
                                                          "object b = b graspable"))
    assert tree["objects"]["a"] == {"binding": "a", "tags": ["graspable"],
                                    "properties": {"symmetry": 4, "grasp_point": [0, 0, 0.02], "fixture": False}}
    assert tree["objects"]["b"] == {"binding": "b", "tags": ["graspable"]}


def test_a_property_must_be_a_literal_and_given_once():
    diags = errors_of(task("goal grasped(a)", objects='object a = a graspable with symmetry = "four", '
                                                      'symmetry = 4'))
    messages = [(d.line, d.col, d.message) for d in diags]
    assert (3, 40, "property `symmetry` of `a` must be a number, bool or vec3 literal") in messages
    assert (3, 48, "property `symmetry` of `a` is given twice (first on line 3)") in messages


def test_formatting_keeps_the_properties():
    text = task("goal grasped(a)", objects="object a = a graspable with grasp_yaw = 1.57, grasp_point = (0, 0, 0.04)")
    model = parse_task(text)
    formatted = format_task(model)
    assert "object a = a graspable with grasp_yaw = 1.57, grasp_point = (0, 0, 0.04)" in formatted
    again = parse_task(formatted)
    assert [(s.name, s.value) for s in again.objects[0].properties] == \
        [(s.name, s.value) for s in model.objects[0].properties]

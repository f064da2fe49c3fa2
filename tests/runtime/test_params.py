"""Parameter values: groups, bounds, params files and --set assignments."""
import json

import numpy as np
import pytest

from bebop_dsl.errors import BebopError
from bebop_dsl.runtime.params import ParameterValues, apply_assignments, load_params_file, parse_literal
from tests.support.paths import FIXTURES


def toy_tree():
    return json.loads((FIXTURES / "toy_lift.json").read_text())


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
    assert f"{path}:1:18: error: not valid JSON" in err.value.render()

"""tree.json -> BT.CPP v4 XML -> tree.json: the mapping, the TreeNodesModel, what round-trips."""
import copy
import json
import xml.etree.ElementTree as ET

import pytest

from bebop_dsl.interop.btcpp import (
    BTCPPFormatError, decode, encode, export_btcpp, import_btcpp, node_type, read_btcpp_values,
)
from tests.support.paths import FIXTURES



def load(name):
    return json.loads((FIXTURES / name).read_text())


@pytest.fixture(params=["toy_lift.json", "toy_two_goals.json"])
def tree(request):
    return load(request.param)


def walk(spec):
    yield spec
    for child in spec.get("children", ()):
        yield from walk(child)


def elements(xml):
    doc = ET.fromstring(xml)
    return {e.get("name").split(" ", 1)[0]: e for e in doc.find("BehaviorTree").iter() if e.get("name")}


def test_document_header_and_composite_mapping():
    tree = load("toy_two_goals.json")
    xml = export_btcpp(tree)
    doc = ET.fromstring(xml)
    assert doc.tag == "root" and doc.get("BTCPP_format") == "4"
    assert doc.get("main_tree_to_execute") == "two_goals"
    assert [t.get("ID") for t in doc.findall("BehaviorTree")] == ["two_goals"]
    nodes = elements(xml)
    # reactive sequence, memory sequence (BT.CPP `Sequence`, not SequenceWithMemory), reactive fallback
    assert nodes["n0"].tag == "ReactiveSequence"
    assert nodes["n1"].tag == "ReactiveFallback"
    assert nodes["n8"].tag == "Sequence"
    assert [c.get("name").split()[0] for c in nodes["n8"]] == ["n9", "n10", "n11"]
    assert (nodes["n2"].tag, nodes["n4"].tag, nodes["n5"].tag, nodes["n9"].tag) == ("At", "Grasp", "Reach", "Release")
    assert nodes["n4"].get("name") == "n4 grasp cube"


def test_leaf_ports_carry_arguments_and_parameter_values():
    tree = load("toy_lift.json")
    xml = export_btcpp(tree, {"grasp[0].offset.x": 0.1 + 0.2 - 0.3, "grasp[0].yaw": -1.25, "reach[0].offset": (0.0, 0.01, 0.1)})
    nodes = elements(xml)
    at, grasp, reach = nodes["n1"].attrib, nodes["n3"].attrib, nodes["n4"].attrib
    assert at == {"name": "n1 cube at none (0, 0, 0.1)", "o": "cube", "rel": "none", "offset": "0.0;0.0;0.1",
                  "free": "false", "threshold": "0.06"}
    assert grasp["o"] == "cube" and grasp["yaw"] == "-1.25"
    assert grasp["offset"] == f"{0.1 + 0.2 - 0.3!r};0.0;0.025"  # repr: bit-exact floats
    assert (grasp["primitive"], grasp["max_calls"]) == ("grasp", "1")
    assert reach["offset"] == "0.0;0.01;0.1" and reach["rel"] == "none"


def test_tree_nodes_model_declares_every_leaf_type_and_port(tree):
    xml = export_btcpp(tree)
    doc = ET.fromstring(xml)
    models = {m.get("ID"): m for m in doc.find("TreeNodesModel")}
    for element in doc.find("BehaviorTree").iter():
        if element.tag in ("ReactiveSequence", "Sequence", "ReactiveFallback", "BehaviorTree"):
            continue
        model = models[element.tag]
        declared = {p.get("name"): p for p in model.findall("input_port")}
        assert set(element.attrib) - {"name"} <= set(declared), element.tag
    for spec in walk(tree["root"]):
        if spec["type"] in ("action", "condition"):
            model = models[node_type(spec["name"])]
            assert model.tag == {"action": "Action", "condition": "Condition"}[spec["type"]]
            assert model.get("bebop_behavior") == spec["name"]
    for model in models.values():
        for port in model.findall("input_port"):
            assert port.text and port.get("type") and port.get("bebop") in (
                "argument", "parameter", "fixed", "primitive", "max_calls")
    assert models["Grasp"].find("input_port[@name='offset']").get("type") == "std::vector<double>"
    assert models["Grasp"].find("input_port[@name='max_calls']").get("type") == "int"


def test_export_is_deterministic_and_does_not_touch_the_tree(tree):
    before = copy.deepcopy(tree)
    first = export_btcpp(tree, {"grasp[0].yaw": 0.5})
    assert export_btcpp(copy.deepcopy(tree), {"grasp[0].yaw": 0.5}) == first
    assert tree == before
    assert first.endswith("</root>\n")


def test_round_trip_is_exact(tree):
    assert import_btcpp(export_btcpp(tree), tree) == tree


def test_values_round_trip_exactly_and_become_the_defaults(tree):
    values = {"grasp[0].offset.x": 0.1 + 0.2 - 0.3, "grasp[0].offset.z": 1 / 3 * 0.1, "grasp[0].yaw": -1.5,
              "reach[0].offset.y": -0.123456789012345678, "at[0].threshold": 0.05}
    xml = export_btcpp(tree, values)
    back = import_btcpp(xml, tree)
    carried = read_btcpp_values(xml, tree)
    for name, value in values.items():
        assert carried[name] == value and type(carried[name]) is type(value)
    expected = copy.deepcopy(tree)
    for spec in expected["parameters"]:
        spec["default"] = values.get(spec["name"], spec["default"])
    assert back == expected


def test_out_of_bounds_values_are_refused():
    tree = load("toy_lift.json")
    with pytest.raises(BTCPPFormatError, match="outside its bounds"):
        export_btcpp(tree, {"grasp[0].yaw": 9.0})
    with pytest.raises(BTCPPFormatError, match="unknown parameter"):
        export_btcpp(tree, {"grasp[7].yaw": 0.0})


def test_import_without_original_rebuilds_structure_args_and_values(tree):
    skeleton = import_btcpp(export_btcpp(tree))
    ours, theirs = list(walk(skeleton["root"])), list(walk(tree["root"]))
    assert [(s["id"], s["type"], s["name"], s["label"]) for s in ours] == \
           [(s["id"], s["type"], s["name"], s["label"]) for s in theirs]
    assert [s.get("args") for s in ours] == [s.get("args") for s in theirs]
    assert [s.get("max_calls") for s in ours] == [s.get("max_calls") for s in theirs]
    assert [s.get("primitive") for s in ours] == [s.get("primitive") for s in theirs]
    assert [(p["name"], p["group"], p["node"], p["default"], p["learnable"]) for p in skeleton["parameters"]] == \
           [(p["name"], p["group"], p["node"], p["default"], p.get("learnable", True)) for p in tree["parameters"]]


def test_structure_edits_in_the_xml_are_kept():
    tree = load("toy_two_goals.json")
    doc = ET.fromstring(export_btcpp(tree))
    memory = next(e for e in doc.iter("Sequence"))
    release = memory[0]
    memory.remove(release)  # delete the release action
    memory.tag = "ReactiveSequence"  # and make the second goal's sequence reactive
    memory.find("Reach").set("max_calls", "3")
    back = import_btcpp(ET.tostring(doc, encoding="unicode"), tree)
    n8 = next(s for s in walk(back["root"]) if s["id"] == "n8")
    assert n8["type"] == "sequence" and [c["id"] for c in n8["children"]] == ["n10", "n11"]
    assert n8["children"][1]["max_calls"] == 3
    assert "n9" not in {s["id"] for s in walk(back["root"])}
    # the check and input expressions still come from the original, by id
    assert n8["children"][0]["inputs"] == next(s for s in walk(tree["root"]) if s["id"] == "n10")["inputs"]


@pytest.mark.parametrize("edit, message", [
    (lambda doc: doc.find(".//Grasp").set("o", "can"), "argument 'o'"),
    (lambda doc: doc.find(".//Grasp").set("primitive", "push"), "primitive"),
    (lambda doc: doc.find(".//Grasp").set("name", "grasp cube"), "no bebop node id"),
    (lambda doc: doc.find(".//Grasp").set("name", "n99 grasp cube"), "not in the original"),
    (lambda doc: doc.find(".//Reach").attrib.pop("offset"), "no port 'offset'"),
    (lambda doc: doc.find(".//Grasp").set("offset", "0.0;0.0"), "expected 3 values"),
])
def test_edits_bebop_cannot_take_back_are_reported(edit, message):
    tree = load("toy_lift.json")
    doc = ET.fromstring(export_btcpp(tree))
    edit(doc)
    with pytest.raises(BTCPPFormatError, match=message):
        import_btcpp(ET.tostring(doc, encoding="unicode"), tree)


def test_not_a_btcpp_v4_document_is_refused():
    with pytest.raises(BTCPPFormatError, match="BT.CPP v4"):
        import_btcpp('<root BTCPP_format="3"><BehaviorTree ID="x"><Sequence name="n0"/></BehaviorTree></root>')
    with pytest.raises(BTCPPFormatError, match="invalid XML"):
        import_btcpp("<root")


def test_names_and_value_text():
    assert node_type("grasp") == "Grasp" and node_type("push_to") == "PushTo"
    assert node_type("delay") == "BebopDelay" and node_type("sequence") == "BebopSequence"  # BT.CPP built-ins
    assert encode([0.1, -2, True]) == "0.1;-2;true" and encode(False) == "false"
    assert decode("0.1;-2;true") == [0.1, -2, True]
    assert decode("1", like="1") == "1" and decode("0") == 0 and decode("0.0") == 0.0
    assert decode("cube") == "cube"

"""The Groot2 live view: a Groot2Publisher on the BT.CPP tree answers a ZMQ client.

`Groot2Client` speaks the publisher's protocol (ZMQ REQ/REP, see groot2_client.py) over plain
TCP, so these tests ask what Groot2 would ask and check what it would display.
"""
import json
import socket
import xml.etree.ElementTree as ET

import pytest

bt = pytest.importorskip("behaviortreepy")
if not bt.GROOT2_AVAILABLE:
    pytest.skip("behaviortreepy built without Groot2 (ZMQ) support", allow_module_level=True)

from bebop_dsl.interop.btcpp_runner import publish_groot2, run_with_groot  # noqa: E402
from bebop_dsl.interop.groot2_client import FAILURE, IDLE, Groot2Client  # noqa: E402
from bebop_dsl.runtime.policy import Policy  # noqa: E402
from tests.support.paths import FIXTURES



def free_port_pair() -> int:
    """A port P with P and P+1 free (the publisher binds both)."""
    for _ in range(50):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        try:
            with socket.socket() as s:
                s.bind(("127.0.0.1", port + 1))
            return port
        except OSError:
            continue
    raise RuntimeError("no free port pair")


def load(name):
    return json.loads((FIXTURES / name).read_text())


def test_groot2_client_gets_the_tree_and_the_statuses_of_an_episode():
    tree = load("toy_lift.json")
    port = free_port_pair()
    with publish_groot2(tree, port) as session:
        with Groot2Client(port) as client:
            doc = ET.fromstring(client.tree_xml())
            names = {e.get("name"): (e.tag, int(e.get("_uid"))) for e in doc.find("BehaviorTree").iter() if e.get("_uid")}
            assert set(names) == {"n0 fallback", "n1 cube at none (0, 0, 0.1)", "n2 sequence", "n3 grasp cube", "n4 reach none"}
            assert names["n0 fallback"][0] == "ReactiveFallback" and names["n3 grasp cube"][0] == "Grasp"
            uid = {name.split()[0]: u for name, (_, u) in names.items()}

            assert set(client.statuses().values()) == {IDLE}

            result = session.run_episode(3)  # defaults: the grasp fails, the reach never runs
            assert result.status == "failure" and result.failed_node == "n3"
            seen = client.statuses()
            assert seen[uid["n3"]] == FAILURE and seen[uid["n1"]] == FAILURE and seen[uid["n0"]] == FAILURE
            assert seen[uid["n4"]] == IDLE
    # closing released both ports: a second publisher can take the same one
    with publish_groot2(tree, port):
        pass


def test_run_with_groot_plays_the_same_episodes_as_py_trees():
    tree = load("toy_lift.json")
    good = {"grasp[0].offset.x": 0.0, "grasp[0].offset.y": 0.0, "grasp[0].offset.z": 0.0, "reach[0].offset.z": 0.1}
    policy = Policy(tree)
    for name, value in good.items():
        policy.values.assign(name, value)
    expected = [policy.run_episode(s).to_json() for s in (0, 1, 2)]
    seen = []
    results = run_with_groot(tree, [0, 1, 2], free_port_pair(), values=good, tick_delay=0.001,
                             on_episode=seen.append)
    assert [r.to_json() for r in results] == expected and seen == results
    assert all(r.success for r in results)

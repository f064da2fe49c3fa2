"""Play bebop episodes on the real BehaviorTree.CPP v4 engine (via `behaviortreepy`), and
publish them live to Groot2.

    policy = BTCPPPolicy(tree, xml)               # xml from export_btcpp(tree, values)
    result = policy.run_episode(seed)             # an EpisodeResult, as Policy.run_episode
    run_episode_btcpp(tree, xml, backend, values, seed)   # the same, one shot
    run_with_groot(tree, seeds, port=1667)        # episodes with a Groot2Publisher attached

How it works. BT.CPP ticks the composites (ReactiveSequence, Sequence, ReactiveFallback) in
C++; the leaves call back into Python. Each bebop node type of the XML (`Grasp`, `At`, ...)
is registered with the factory: conditions as simple conditions, actions as stateful actions
whose `onStart` (the node leaves IDLE: py_trees' `initialise`) zeroes the node's call count and
then ticks, and whose `onRunning` ticks. A tick is `BoundTree.tick_action` /
`BoundTree.check_condition` from bebop_dsl/runtime/policy.py, and the episode's start and
scoring are `BoundTree.start_episode` / `finish_episode`: the very code the py_trees `Policy`
runs, so the two engines can only differ in how the composites schedule the leaves — and the
tests check that they do not (same EpisodeResult for the same parameters and seeds).

One callback serves every node of a type; it finds its tree.json node by the node's `name`,
which `export_btcpp` writes as `"<id> <label>"`.

Ports. behaviortreepy 0.1.4 registers Python node types with an empty `providedPorts()`, and
BT.CPP rejects an XML attribute that is not a declared port. So the runner loads the exported
document with the leaves' port attributes removed (`loadable_xml`); the values those ports
carry are not lost: they are read from the XML first (`import_btcpp`) and become the
parameter values the leaves evaluate (unless `values` overrides them). The structure BT.CPP
executes is exactly the XML's.
"""
from __future__ import annotations

import time
import xml.etree.ElementTree as ET
from typing import Any, Callable, Iterable, Mapping

try:
    import behaviortreepy as bt
except ImportError as exc:  # an optional dependency: say how to get it
    raise ImportError("running trees on BehaviorTree.CPP and Groot2 need the 'behaviortreepy' package: "
                      "pip install 'bebop-dsl[btcpp]' (or pip install behaviortreepy)") from exc

from bebop_dsl.interop.groot2_client import Groot2Client, wait_until_serving
from bebop_dsl.interop.btcpp import COMPOSITES, BTCPPFormatError, export_btcpp, import_btcpp, node_id_of, node_type
from bebop_dsl.backends.protocol import Backend
from bebop_dsl.runtime.params import ParameterValues
from bebop_dsl.runtime.policy import BoundTree, EpisodeResult

_STATUS = {"success": bt.NodeStatus.SUCCESS, "failure": bt.NodeStatus.FAILURE, "running": bt.NodeStatus.RUNNING}
_OUTCOME = {bt.NodeStatus.SUCCESS: "success", bt.NodeStatus.FAILURE: "failure"}


def loadable_xml(xml: str) -> str:
    """The document with every attribute but `name` removed from the leaf elements (see the
    module docstring: the Python-registered node types declare no ports)."""
    doc = ET.fromstring(xml)
    composites = set(COMPOSITES.values())
    for tree in doc.iter("BehaviorTree"):
        for element in tree.iter():
            if element is not tree and element.tag not in composites:
                for key in [k for k in element.attrib if k != "name"]:
                    del element.attrib[key]
    return ET.tostring(doc, encoding="unicode")


def _walk(spec: dict):
    yield spec
    for child in spec.get("children", ()):
        yield from _walk(child)


class BTCPPPolicy(BoundTree):
    """A tree bound to a backend, ticked by BehaviorTree.CPP instead of py_trees.

    `xml` is the BT.CPP document to execute (default: `export_btcpp(tree)`); its structure is
    what runs, its nodes are matched to `tree`'s by id. Parameter values: those the XML's ports
    carry, overridden by `values` (a ParameterValues, or a {name: value} mapping).
    """

    def __init__(self, tree: dict, xml: str | None = None, backend: Backend | None = None,
                 values: ParameterValues | Mapping[str, Any] | None = None):
        self.xml = xml if xml is not None else export_btcpp(tree, values)
        executed = import_btcpp(self.xml, tree)  # the XML's structure and values, tree's expressions
        params = ParameterValues(executed["parameters"])  # defaults = the values in the XML
        if isinstance(values, ParameterValues):
            params = values
        elif values:
            problems = [p for name, value in values.items() for p in params.assign(name, value)]
            if problems:
                raise BTCPPFormatError("; ".join(problems))
        super().__init__(executed, backend, params)
        self.specs = {spec["id"]: spec for spec in _walk(executed["root"])}
        self.calls: dict[str, int] = {}  # node id -> primitive calls since the node (re)started
        self._error: BaseException | None = None
        self.factory = bt.BehaviorTreeFactory()
        registered = set()
        for spec in self.specs.values():
            if spec["type"] in ("action", "condition") and node_type(spec["name"]) not in registered:
                self._register(node_type(spec["name"]), spec["type"])
                registered.add(node_type(spec["name"]))
        self.bt_tree = self.factory.create_tree_from_text(loadable_xml(self.xml))
        self.after_tick: Callable[[bt.NodeStatus], None] | None = None  # e.g. a delay for Groot2

    # --- callbacks --------------------------------------------------------------------------
    # behaviortreepy turns a Python exception inside a callback into FAILURE plus a line on
    # stderr; a bug would then look like a failing tree. The callbacks keep the exception
    # instead and `run_episode` raises it after the tick.

    def _guard(self, fn: Callable[[Any], bt.NodeStatus]) -> Callable[[Any], bt.NodeStatus]:
        def wrapped(node):
            try:
                return fn(node)
            except BaseException as exc:  # noqa: BLE001 - re-raised by run_episode
                if self._error is None:
                    self._error = exc
                return bt.NodeStatus.FAILURE
        return wrapped

    def _spec(self, node) -> dict:
        return self.specs[node_id_of(node.name())]

    def _register(self, tag: str, kind: str) -> None:
        if kind == "condition":
            def condition(node):
                return bt.NodeStatus.SUCCESS if self.check_condition(self._spec(node)) else bt.NodeStatus.FAILURE
            self.factory.register_simple_condition(tag, self._guard(condition))
            return

        def tick(node):
            spec = self._spec(node)
            outcome, self.calls[spec["id"]] = self.tick_action(spec, self.calls.get(spec["id"], 0))
            return _STATUS[outcome]

        def on_start(node):  # the node left IDLE: a fresh start, as py_trees' initialise()
            self.calls[self._spec(node)["id"]] = 0
            return tick(node)

        def on_halted(node):  # nothing to undo: the next start zeroes the count
            return None

        self.factory.register_simple_stateful_action(tag, self._guard(on_start), self._guard(tick), on_halted)

    # --- episodes ---------------------------------------------------------------------------

    def run_episode(self, seed: int) -> EpisodeResult:
        """Play one episode from `backend.reset(seed)` until the tree ends or the horizon:
        the loop of `Policy.run_episode`, one `tick_exactly_once` per py_trees tick."""
        self.start_episode(seed)
        self.bt_tree.halt_tree()  # forget running nodes of the last episode
        self.calls.clear()
        status = "running"
        for _ in range(self.max_ticks):
            result = self.bt_tree.tick_exactly_once()
            if self._error is not None:
                error, self._error = self._error, None
                self.bt_tree.halt_tree()
                raise error
            status = _OUTCOME.get(result, "running")
            if self.after_tick is not None:
                self.after_tick(result)
            if self.episode_over(status):
                break
        return self.finish_episode(seed, status)


def run_episode_btcpp(tree: dict, xml: str | None, backend: Backend | None,
                      values: ParameterValues | Mapping[str, Any] | None, seed: int) -> EpisodeResult:
    """One episode of `tree` executed by BehaviorTree.CPP from `xml` (see BTCPPPolicy)."""
    return BTCPPPolicy(tree, xml, backend, values).run_episode(seed)


# --- Groot2 -------------------------------------------------------------------------------

DEFAULT_GROOT_PORT = 1667  # Groot2's default; the publisher also binds PORT+1


class GrootSession:
    """A BTCPPPolicy with a Groot2Publisher attached: connect Groot2 to localhost:PORT (its
    'Monitor' mode) to watch node statuses while episodes play. Close it (or use `with`) to
    release the two ZMQ ports (PORT for requests, PORT+1 for status pushes)."""

    def __init__(self, policy: BTCPPPolicy, port: int = DEFAULT_GROOT_PORT):
        if not bt.GROOT2_AVAILABLE:
            raise RuntimeError("this behaviortreepy build has no Groot2 support (built without ZMQ)")
        self.policy = policy
        self.port = port
        self.publisher = bt.Groot2Publisher(policy.bt_tree, port)
        # Wait for the publisher's server thread to answer once. Besides checking that it
        # serves, this avoids a BT.CPP race: the thread raises its "active" flag when it
        # starts, so a publisher destroyed before that point would wait for it forever.
        try:
            wait_until_serving(port)
        except BaseException:
            self.close()
            raise

    def run_episode(self, seed: int) -> EpisodeResult:
        return self.policy.run_episode(seed)

    def client(self) -> Groot2Client:
        """A monitor connection to this session's publisher (what Groot2 opens)."""
        return Groot2Client(self.port)

    def close(self) -> None:
        # the publisher's threads read the tree: drop the publisher before the tree
        self.publisher = None

    def __enter__(self) -> "GrootSession":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def publish_groot2(tree: dict, port: int = DEFAULT_GROOT_PORT, *, xml: str | None = None,
                   backend: Backend | None = None,
                   values: ParameterValues | Mapping[str, Any] | None = None) -> GrootSession:
    """Build the BT.CPP tree for `tree` and start publishing it to Groot2 on `port`."""
    return GrootSession(BTCPPPolicy(tree, xml, backend, values), port)


def run_with_groot(tree: dict, seeds: Iterable[int], port: int = DEFAULT_GROOT_PORT, *,
                   xml: str | None = None, backend: Backend | None = None,
                   values: ParameterValues | Mapping[str, Any] | None = None,
                   tick_delay: float = 0.0,
                   on_episode: Callable[[EpisodeResult], None] | None = None) -> list[EpisodeResult]:
    """What `bebop run --groot [PORT]` does: play one episode per seed on BehaviorTree.CPP
    with Groot2 watching. `tick_delay` seconds of pause after each tick let a human follow
    (the simulation itself does not wait); `on_episode` sees each result as it comes."""
    results = []
    with publish_groot2(tree, port, xml=xml, backend=backend, values=values) as session:
        if tick_delay > 0:
            session.policy.after_tick = lambda status: time.sleep(tick_delay)
        for seed in seeds:
            result = session.run_episode(seed)
            results.append(result)
            if on_episode is not None:
                on_episode(result)
    return results

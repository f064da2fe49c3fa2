"""Replanning that keeps what was learnt: carry a tuned tree's values onto a new plan.

When a task changes (the goal moves, a goal is added, an object is swapped for a similar one)
the new tree is planned from scratch, but most of its nodes are the old ones: the same
behavior on the same objects. :func:`reuse` matches each node of the new tree to one of the
tuned tree's, and gives each parameter they share the learnt value as its default and as the
mean of a prior (``"prior": true``; the tuner centres a πBO prior there, of the parameter's
``std``, or of ``width`` when given).

Matching, in depth-first order: first nodes of the same type and name whose object arguments
are the same (``grasp cube`` ↔ ``grasp cube``), then the rest by name and order (``grasp
cube`` ↔ ``grasp can`` when the cube was swapped for a can). A value is copied only into a
parameter of the same suffix (``.adjust.x``) and type, clipped into the new bounds. A
parameter that *is* an action's aim (``run reach(offset = offset)``, the paper's absolute
offsets) moves with the node's bound ``target`` when that changed; one added to the target
(``offset = target + adjust``) is relative already and is copied as it is.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass

AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Match:
    """One node of the new tree and the tuned node its values came from."""

    new_id: str
    old_id: str
    label: str
    parameters: tuple[str, ...]  # the new tree's parameter names that received a value

    def __str__(self) -> str:
        names = ", ".join(self.parameters) if self.parameters else "no parameter in common"
        return f"{self.new_id} {self.label} <- {self.old_id}: {names}"


def _leaves(node: dict):
    if node["type"] in ("action", "condition"):
        yield node
    for child in node.get("children", []):
        yield from _leaves(child)


def _objects(node: dict) -> tuple:
    return tuple(sorted((k, v) for k, v in node.get("args", {}).items() if isinstance(v, str)))


def match_nodes(new: dict, old: dict) -> list[tuple[dict, dict]]:
    """Pairs (new node, old node): same name and objects first, then same name in order."""
    olds = list(_leaves(old["root"]))
    news = list(_leaves(new["root"]))
    taken: set[str] = set()
    pairs: dict[str, dict] = {}
    for exact in (True, False):
        for node in news:
            if node["id"] in pairs:
                continue
            for candidate in olds:
                if candidate["id"] in taken or candidate["type"] != node["type"] or candidate["name"] != node["name"]:
                    continue
                if exact and _objects(candidate) != _objects(node):
                    continue
                pairs[node["id"]] = candidate
                taken.add(candidate["id"])
                break
    return [(node, pairs[node["id"]]) for node in news if node["id"] in pairs]


def _suffix(spec: dict) -> str:
    """``.adjust.x`` of ``reach[1].adjust.x``: a parameter's name within its node."""
    name = spec["name"]
    return name[name.index("]") + 1:] if "]" in name else name


def _target_shift(new_node: dict, old_node: dict, group: str) -> list[float] | None:
    """How far a parameter that is the node's aim moves with its bound target (None: it does not)."""
    if {"param": group} not in new_node.get("inputs", {}).values():
        return None
    new_target, old_target = new_node.get("args", {}).get("target"), old_node.get("args", {}).get("target")
    if not (isinstance(new_target, list) and isinstance(old_target, list)):
        return None
    return [a - b for a, b in zip(new_target, old_target)]


def reuse(new: dict, old: dict, width: float | None = None) -> tuple[dict, list[Match]]:
    """The new tree with the tuned tree ``old``'s values as defaults and priors on matching
    nodes, and what matched. Neither input is changed."""
    out = copy.deepcopy(new)
    old_params = {p["name"]: p for p in old["parameters"]}
    by_node: dict[str, list[dict]] = {}
    for spec in out["parameters"]:
        by_node.setdefault(spec["node"], []).append(spec)
    matches = []
    for new_node, old_node in match_nodes(out, old):
        learnt = {_suffix(p): p for p in old_params.values() if p["node"] == old_node["id"]}
        given = []
        for spec in by_node.get(new_node["id"], []):
            source = learnt.get(_suffix(spec))
            if source is None or not spec.get("learnable", True) or source["type"] != spec["type"]:
                continue
            value = source["default"]
            if spec["type"] in ("real", "integer"):
                shift = _target_shift(new_node, old_node, spec["group"])
                axis = spec["name"].rsplit(".", 1)[-1]
                if shift is not None and axis in AXES:
                    value = value + shift[AXES[axis]]
                value = min(max(value, spec["low"]), spec["high"])
                value = int(round(value)) if spec["type"] == "integer" else float(value)
                if width is not None:
                    spec["std"] = float(width)
            elif spec["type"] == "ordinal" and value not in spec["values"]:
                continue
            elif spec["type"] == "categorical" and value not in spec["choices"]:
                continue
            spec["default"] = value
            spec["prior"] = True
            given.append(spec["name"])
        matches.append(Match(new_node["id"], old_node["id"], new_node.get("label", new_node["name"]), tuple(given)))
    return out, matches

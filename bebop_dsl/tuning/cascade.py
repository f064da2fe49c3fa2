"""Subtrees for cascaded learning (paper §III-D).

Walk the tree depth first, left to right, counting the action nodes that have free
(learnable) parameters. Subtree n keeps every node met before the (n+1)-th such action;
the last subtree is the whole tree. Control nodes left with one child collapse into it,
as the planner's trimming does. Learning subtree n first and seeding subtree n+1 with its
best values as priors lets BO solve small problems before large ones.
"""
from __future__ import annotations

import copy


def _preorder(node: dict):
    yield node
    for child in node.get("children", []):
        yield from _preorder(child)


def free_actions(tree: dict) -> list[str]:
    """Ids of the action nodes with learnable parameters, in depth-first order."""
    owners = {p["node"] for p in tree["parameters"] if p.get("learnable", True)}
    return [n["id"] for n in _preorder(tree["root"]) if n["type"] == "action" and n["id"] in owners]


def _prune(node: dict, keep: set[str]) -> dict | None:
    if node["id"] not in keep:
        return None
    if "children" not in node:
        return node
    children = [c for c in (_prune(child, keep) for child in node["children"]) if c is not None]
    if not children:
        return None
    if len(children) == 1:
        return children[0]
    pruned = dict(node)
    pruned["children"] = children
    return pruned


def subtree(tree: dict, n: int) -> dict:
    """The n-th cascade subtree (1-based) as a tree dict of its own."""
    actions = free_actions(tree)
    if not 1 <= n <= max(len(actions), 1):
        raise ValueError(f"subtree {n} does not exist: the tree has {len(actions)} actions with free parameters")
    if n >= len(actions):
        return tree
    stop = actions[n]
    keep = set()
    for node in _preorder(tree["root"]):
        if node["id"] == stop:
            break
        keep.add(node["id"])
    result = copy.copy(tree)
    result["root"] = _prune(tree["root"], keep)
    nodes = {node["id"] for node in _preorder(result["root"])}
    result["parameters"] = [p for p in tree["parameters"] if p["node"] in nodes]
    return result


def cascade(tree: dict) -> list[dict]:
    """All cascade subtrees, smallest first; the last one is the whole tree."""
    return [subtree(tree, n) for n in range(1, max(len(free_actions(tree)), 1) + 1)]

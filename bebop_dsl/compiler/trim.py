"""Trimming the planned tree (BeBOP paper §III-A).

(a) A control node with a single child is replaced by that child.
(b) In a fallback, a condition placed directly before a behavior that achieves it is
    removed when that behavior checks its post-conditions itself (``no_post_check``
    behaviors keep the check): ``Fallback(grasped(cube), grasp(cube))`` becomes ``grasp(cube)``.

Both rules are applied bottom-up, so a trimmed child may enable a trim of its parent.
"""
from __future__ import annotations

from bebop_dsl.compiler import model as m
from bebop_dsl.compiler.plan import PlanNode


def achieves_and_checks(condition: PlanNode, action: PlanNode, domain: m.Domain) -> bool:
    return (action.kind == "action" and action.behavior.decl.post_check
            and condition.fact in action.behavior.posts(domain))


def trim(node: PlanNode, domain: m.Domain) -> PlanNode:
    """Return the trimmed tree (nodes are reused)."""
    if node.kind in ("condition", "action"):
        return node
    children = [trim(child, domain) for child in node.children]
    if node.kind == "fallback":
        kept = []
        for k, child in enumerate(children):
            after = children[k + 1] if k + 1 < len(children) else None
            if child.kind == "condition" and after is not None and achieves_and_checks(child, after, domain):
                continue  # rule (b)
            kept.append(child)
        children = kept
    node.children = children
    if len(children) == 1:  # rule (a)
        return children[0]
    return node

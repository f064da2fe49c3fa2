"""Goals that can never hold, from what the backend knows of the scene before any episode.

A goal is judged by its check with the goal's settings (else its condition's declared
parameter values). Some observables have values the backend knows at compile time
(:class:`~bebop_dsl.backends.protocol.BackendSpec` ``scene_facts``): a jointed entity's
``angle`` lies within its joint's range, an entity nothing moves has a known ``pos``, and
``pos(none)`` is the task origin. With these as intervals, a comparison in the check that no
values of them can satisfy (``angle(door) > 0.7`` where the door's hinge stops at 0.4) makes
the goal impossible, and that is a warning at the goal with the numbers. Anything the analysis
cannot bound (an object that moves, an observable the backend says nothing of) is left alone.
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np

from bebop_dsl.compiler import model as m
from bebop_dsl.compiler.format import expr as text_of
from bebop_dsl.compiler.ground import Fact, make_fact
from bebop_dsl.compiler.implies import bound_check, substitute
from bebop_dsl.errors import Diagnostic

Interval = tuple[np.ndarray, np.ndarray]
_TOLERANCE = 1e-9


class _Known:
    """The intervals of observables the backend knows, by (name, arguments)."""

    def __init__(self, known: Iterable[dict], origin):
        self.values: dict[tuple, tuple[Interval, str]] = {}
        at = np.asarray(origin, dtype=float)
        self.values[("pos", (m.NONE_FRAME,))] = ((at, at), "the task origin")
        for k in known:
            lo, hi = np.asarray(k["low"], dtype=float), np.asarray(k["high"], dtype=float)
            self.values[(k["call"], tuple(k["args"]))] = ((lo, hi), k.get("what", "what the backend knows"))

    def lookup(self, e: m.Call) -> tuple[Interval, str] | None:
        if not all(isinstance(a, m.Name) for a in e.args):
            return None
        return self.values.get((e.fn, tuple(a.id for a in e.args)))


class _Analysis:
    """Interval values of a bound check's parts, remembering the known observables each used."""

    def __init__(self, known: _Known):
        self.known = known

    def of(self, e: m.Expr, used: list) -> Interval | None:
        if isinstance(e, m.Num):
            v = np.asarray(float(e.value))
            return v, v
        if isinstance(e, m.Vec):
            parts = [self.of(i, used) for i in e.items]
            if any(p is None or p[0].shape != () for p in parts):
                return None
            return np.array([p[0] for p in parts]), np.array([p[1] for p in parts])
        if isinstance(e, m.Attr):
            inner = self.of(e.of, used)
            if inner is None or inner[0].shape != (3,):
                return None
            axis = "xyz".index(e.name)
            return inner[0][axis], inner[1][axis]
        if isinstance(e, m.Call):
            found = self.known.lookup(e)
            if found is not None:
                used.append((e, found))
                return found[0]
            return self.builtin(e, used)
        if isinstance(e, m.Op):
            return self.arithmetic(e, used)
        return None

    def builtin(self, e: m.Call, used: list) -> Interval | None:
        args = [self.of(a, used) for a in e.args]
        if any(a is None for a in args):
            return None
        if e.fn in ("dist", "dist_xy") and len(args) == 2:
            (alo, ahi), (blo, bhi) = args
            if alo.shape != (3,) or blo.shape != (3,):
                return None
            keep = slice(0, 2) if e.fn == "dist_xy" else slice(0, 3)
            gap = np.maximum(0.0, np.maximum(alo - bhi, blo - ahi))[keep]
            far = np.maximum(np.abs(ahi - blo), np.abs(bhi - alo))[keep]
            return np.asarray(float(np.linalg.norm(gap))), np.asarray(float(np.linalg.norm(far)))
        if e.fn == "abs" and len(args) == 1 and args[0][0].shape == ():
            lo, hi = args[0]
            low = 0.0 if lo <= 0 <= hi else min(abs(lo), abs(hi))
            return np.asarray(float(low)), np.asarray(float(max(abs(lo), abs(hi))))
        if e.fn in ("min", "max") and len(args) == 2 and all(a[0].shape == () for a in args):
            pick = np.minimum if e.fn == "min" else np.maximum
            return pick(args[0][0], args[1][0]), pick(args[0][1], args[1][1])
        return None

    def arithmetic(self, e: m.Op, used: list) -> Interval | None:
        if e.op == "neg":
            inner = self.of(e.args[0], used)
            return None if inner is None else (-inner[1], -inner[0])
        if e.op not in ("+", "-", "*", "/") or len(e.args) != 2:
            return None
        a, b = (self.of(x, used) for x in e.args)
        if a is None or b is None:
            return None
        if e.op == "+":
            return a[0] + b[0], a[1] + b[1]
        if e.op == "-":
            return a[0] - b[1], a[1] - b[0]
        if e.op == "/":
            if np.any((b[0] <= 0) & (b[1] >= 0)):
                return None
            b = (1.0 / b[1], 1.0 / b[0])
        corners = [a[i] * b[j] for i in (0, 1) for j in (0, 1)]
        return np.minimum.reduce(corners), np.maximum.reduce(corners)

    def impossible(self, e: m.Expr) -> str | None:
        """Why ``e`` can never hold, or None (it may, or the analysis cannot tell)."""
        if isinstance(e, m.Op) and e.op == "and":
            return next(filter(None, (self.impossible(a) for a in e.args)), None)
        if isinstance(e, m.Op) and e.op == "or":
            reasons = [self.impossible(a) for a in e.args]
            return "; and ".join(reasons) if all(reasons) else None
        if isinstance(e, m.Op) and e.op in ("<", "<=", ">", ">=") and len(e.args) == 2:
            used: list = []
            left, right = (self.of(x, used) for x in e.args)
            if left is None or right is None or left[0].shape != () or right[0].shape != () or not used:
                return None
            (llo, lhi), (rlo, rhi) = left, right
            never = {"<": llo >= rhi - _TOLERANCE, "<=": llo > rhi + _TOLERANCE,
                     ">": lhi <= rlo + _TOLERANCE, ">=": lhi < rlo - _TOLERANCE}[e.op]
            if not never:
                return None
            sides = [f"{text_of(x)} {_range_text(v)}" for x, v in zip(e.args, (left, right))
                     if not isinstance(x, m.Num)]
            sources = "; ".join(dict.fromkeys(what for _, (_, what) in used))
            return f"it asks for `{text_of(e)}`, and {' while '.join(sides)} ({sources})"
        return None


def _range_text(interval: Interval) -> str:
    lo, hi = float(interval[0]), float(interval[1])
    if math.isclose(lo, hi, rel_tol=0, abs_tol=1e-9):
        return f"is {lo:.4g}"
    return f"only takes {lo:.4g} .. {hi:.4g}"


def goal_check(domain: m.Domain, goal: m.GoalDecl) -> m.Expr | None:
    """A goal's check as it is judged: its arguments put in, and its condition's parameters at
    the goal's settings, else at their declared defaults."""
    fact: Fact = make_fact(domain, goal.term, {})
    check = bound_check(fact)
    if check is None:
        return None
    settings = {s.name: s.value for s in goal.settings}
    values = {p.name: settings.get(p.name, p.default) for p in fact.cond.params}
    return substitute(check, {k: v for k, v in values.items() if v is not None})


def feasibility_warnings(domain: m.Domain, task: m.Task, origin, scene: dict | None) -> list[Diagnostic]:
    """A warning at each goal that no values of the observables the backend knows (``scene``,
    its ``scene_facts``) let hold; empty without scene facts."""
    if scene is None:
        return []
    analysis = _Analysis(_Known(scene.get("observables", []), origin))
    out = []
    for goal in task.goals:
        check = goal_check(domain, goal)
        why = analysis.impossible(check) if check is not None else None
        if why:
            out.append(Diagnostic(task.path, goal.pos.line, goal.pos.col,
                                  f"the goal can never hold: {why}", severity="warning"))
    return out

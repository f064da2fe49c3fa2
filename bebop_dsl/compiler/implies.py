"""What a fact's check says about other conditions: the conditions it contains as a conjunct.

The planner reasons with facts and the exclusions a domain declares; the runtime judges a fact
by its check expression. Where a check is, with the fact's values put in, ``A and C'`` with
``C'`` another condition's check, the fact holds only while that condition holds: with the
shipped domain, ``at(o, rel, target, free = true)`` checks ``dist(...) < threshold and (not
free or hand_empty())``, which for ``free = true`` is ``... and hand_empty()``, the check of
``hand_free()``. A goal that lets go of its object therefore stops holding while a later goal
of its stage holds something else, although no fact of the planner's says so.

:func:`implied` finds these conditions syntactically (after folding the literal ``true`` and
``false`` the values put in), so what it reports is exactly what the checks say.
"""
from __future__ import annotations

from bebop_dsl.compiler import model as m
from bebop_dsl.compiler.ground import Fact, normalize


def _number(v) -> m.Num:
    """A number as users write it: 0 for 0.0 (messages show these expressions)."""
    v = float(v)
    return m.Num(int(v) if v.is_integer() else v)


def _literal(value, kind: str) -> m.Expr:
    """A fact's value as the expression it stands for in a check."""
    if kind in ("object", "frame", "enum"):
        return m.Name(value)
    if kind == "vec3":
        return m.Vec(tuple(_number(v) for v in value))
    if kind == "bool":
        return m.Bool(bool(value))
    return _number(value)


def substitute(e: m.Expr, values: dict[str, m.Expr], fold=lambda op: op) -> m.Expr:
    """``e`` with each name in ``values`` replaced by its expression; every operation rebuilt
    is passed through ``fold`` (e.g. to compute what is constant)."""
    if isinstance(e, m.Name):
        return values.get(e.id, e)
    if isinstance(e, m.Vec):
        return m.Vec(tuple(substitute(i, values, fold) for i in e.items))
    if isinstance(e, m.Call):
        return m.Call(e.fn, tuple(substitute(a, values, fold) for a in e.args))
    if isinstance(e, m.Attr):
        return m.Attr(e.name, substitute(e.of, values, fold))
    if isinstance(e, m.Op):
        return fold(m.Op(e.op, tuple(substitute(a, values, fold) for a in e.args)))
    return e


def _substitute(e: m.Expr, values: dict[str, m.Expr]) -> m.Expr:
    return substitute(e, values, _fold)


def _fold(e: m.Op) -> m.Expr:
    """``not true`` is false, ``false or x`` is x, ``true and x`` is x (and the other way round)."""
    args = e.args
    if e.op == "not" and isinstance(args[0], m.Bool):
        return m.Bool(not args[0].value)
    if e.op in ("and", "or"):
        absorbing, neutral = (False, True) if e.op == "and" else (True, False)
        if any(isinstance(a, m.Bool) and a.value is absorbing for a in args):
            return m.Bool(absorbing)
        kept = [a for a in args if not (isinstance(a, m.Bool) and a.value is neutral)]
        if not kept:
            return m.Bool(neutral)
        if len(kept) == 1:
            return kept[0]
        return m.Op(e.op, tuple(kept))
    return e


def conjuncts(e: m.Expr) -> list[m.Expr]:
    """The parts of a check that must all hold: the operands of its top-level ``and``s."""
    if isinstance(e, m.Op) and e.op == "and":
        return [part for a in e.args for part in conjuncts(a)]
    return [e]


def bound_check(fact: Fact) -> m.Expr | None:
    """The fact's check with its argument values put in and literal logic folded."""
    cond = fact.cond
    if cond.check is None:
        return None
    values = {a.name: _literal(v, a.type.kind) for a, v in zip(cond.args, fact.values)}
    return _substitute(cond.check, values)


def _unify(pattern: m.Expr, e: m.Expr, variables: set[str], binding: dict[str, m.Expr]) -> bool:
    """Whether ``e`` is ``pattern`` with its ``variables`` replaced by sub-expressions (recorded in
    ``binding``, the same one for each use). Positions do not take part."""
    if isinstance(pattern, m.Name) and pattern.id in variables:
        if pattern.id in binding:
            return binding[pattern.id] == e
        binding[pattern.id] = e
        return True
    if type(pattern) is not type(e):
        return False
    if isinstance(pattern, m.Vec):
        return all(_unify(p, x, variables, binding) for p, x in zip(pattern.items, e.items))
    if isinstance(pattern, m.Call):
        return (pattern.fn == e.fn and len(pattern.args) == len(e.args)
                and all(_unify(p, x, variables, binding) for p, x in zip(pattern.args, e.args)))
    if isinstance(pattern, m.Op):
        return (pattern.op == e.op and len(pattern.args) == len(e.args)
                and all(_unify(p, x, variables, binding) for p, x in zip(pattern.args, e.args)))
    if isinstance(pattern, m.Attr):
        return pattern.name == e.name and _unify(pattern.of, e.of, variables, binding)
    return pattern == e


def _value(e: m.Expr, kind: str):
    if isinstance(e, m.Name):
        return e.id
    return normalize(m.literal_value(e), kind)


def implied(domain: m.Domain, fact: Fact) -> list[Fact]:
    """The facts of other conditions whose check is a conjunct of ``fact``'s bound check.

    A condition whose check reads one of its own parameters (a threshold the goal may set) is
    not matched: the two thresholds need not agree.
    """
    check = bound_check(fact)
    if check is None:
        return []
    found: list[Fact] = []
    own_params = {p.name for p in fact.cond.params}
    for part in conjuncts(check):
        for other in domain.conditions:
            if other is fact.cond or other.check is None:
                continue
            params = {p.name for p in other.params}
            variables = {a.name for a in other.args}
            binding: dict[str, m.Expr] = {}
            if not _unify(other.check, part, variables, binding):
                continue
            if _reads(other.check, params - variables) or _reads(part, own_params):
                continue
            values = []
            for a in other.args:
                e = binding.get(a.name, a.default)
                value = None if e is None else _value(e, a.type.kind)
                if value is None:
                    break
                values.append(value)
            else:
                new = Fact(other, other.name, tuple(values))
                if new not in found:
                    found.append(new)
    return found


def _reads(e: m.Expr, names: set[str]) -> bool:
    """Whether an expression uses any of ``names`` as a bare name."""
    if not names:
        return False
    if isinstance(e, m.Name):
        return e.id in names
    if isinstance(e, m.Vec):
        return any(_reads(i, names) for i in e.items)
    if isinstance(e, (m.Call, m.Op)):
        return any(_reads(a, names) for a in e.args)
    if isinstance(e, m.Attr):
        return _reads(e.of, names)
    return False

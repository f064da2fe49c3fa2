"""Semantic checks on a parsed domain and task.

The checker walks the whole model, collects every problem it finds as a
:class:`~bebop_dsl.errors.Diagnostic` and raises one :class:`~bebop_dsl.errors.BebopError`
carrying all of them, so a user fixes a file in one pass instead of one error at a time.
Later stages (planner, emitter) may then assume the model is well formed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable, Optional

from bebop_dsl.errors import BebopError, Diagnostic
from bebop_dsl.compiler import model as m

ARG_TYPES = ("object", "frame", "vec3", "float", "int", "bool", "enum")
LEARN_KINDS = ("real", "int", "vec3", "ordinal", "categorical")
FIXED_KINDS = ("float", "int", "vec3")

# Pure functions every expression may call: name -> (argument types, result type).
BUILTINS: dict[str, tuple[tuple[str, ...], str]] = {
    "dist": (("vec3", "vec3"), "float"),
    "dist_xy": (("vec3", "vec3"), "float"),
    "norm": (("vec3",), "float"),
    "abs": (("float",), "float"),
    "min": (("float", "float"), "float"),
    "max": (("float", "float"), "float"),
}


def type_name(t: m.TypeRef) -> str:
    return t.kind


def param_type(p: m.ParamDecl) -> str:
    """The expression type a parameter has inside checks and inputs."""
    if p.kind in ("vec3",):
        return "vec3"
    if p.kind == "bool":
        return "bool"
    if p.kind == "categorical":
        return "str"
    return "float"


def assignable(actual: str | None, expected: str) -> bool:
    """Can a value of type ``actual`` be passed where ``expected`` is declared?"""
    if actual is None:  # already reported
        return True
    if actual == expected:
        return True
    if expected in ("float", "int") and actual in ("float", "int"):
        return True
    if expected == "frame" and actual == "object":
        return True
    if expected.startswith("enum") and actual in ("str", "enum"):
        return True
    return False


def describe(t: str) -> str:
    return {"float": "a number", "int": "an integer", "vec3": "a vec3", "bool": "a bool",
            "object": "an object", "frame": "a frame", "str": "a string"}.get(t, t)


@dataclass
class Checker:
    """Collects diagnostics for one file. ``report`` adds one; ``raise_if_any`` ends."""

    path: str
    source: str
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def report(self, pos: m.Pos | None, message: str) -> None:
        if pos is None or pos.line == 0:
            self.diagnostics.append(Diagnostic(self.path, None, None, message))
        else:
            self.diagnostics.append(Diagnostic(self.path, pos.line, pos.col, message))

    # ---------------------------------------------------------------- expressions
    def expr_type(self, e: m.Expr, scope: dict[str, str], domain: m.Domain | None) -> str | None:
        """Type of an expression, reporting what is wrong with it. None when unknown."""
        if isinstance(e, m.Num):
            return "int" if isinstance(e.value, int) else "float"
        if isinstance(e, m.Bool):
            return "bool"
        if isinstance(e, m.Str):
            return "str"
        if isinstance(e, m.Name):
            if e.id in scope:
                return scope[e.id]
            self.report(e.pos, f"unknown name `{e.id}`" + _known(scope))
            return None
        if isinstance(e, m.Vec):
            for item in e.items:
                t = self.expr_type(item, scope, domain)
                if t is not None and t not in ("float", "int"):
                    self.report(_pos_of(item), f"a vec3 component must be a number, not {describe(t)}")
            return "vec3"
        if isinstance(e, m.Attr):
            t = self.expr_type(e.of, scope, domain)
            if e.name not in ("x", "y", "z"):
                self.report(e.pos, f"unknown component `.{e.name}` (a vec3 has .x, .y, .z)")
            elif t is not None and t != "vec3":
                self.report(e.pos, f"`.{e.name}` needs a vec3, got {describe(t)}")
            return "float"
        if isinstance(e, m.Call):
            return self.call_type(e, scope, domain)
        if isinstance(e, m.Op):
            return self.op_type(e, scope, domain)
        raise AssertionError(e)  # pragma: no cover

    def call_type(self, e: m.Call, scope, domain) -> str | None:
        if e.fn in BUILTINS:
            params, result = BUILTINS[e.fn]
        elif domain is not None and domain.observable(e.fn) is not None:
            obs = domain.observable(e.fn)
            params, result = tuple(type_name(a.type) for a in obs.args), obs.returns
        else:
            self.report(e.pos, f"unknown function or observable `{e.fn}`")
            for a in e.args:
                self.expr_type(a, scope, domain)
            return None
        if len(e.args) != len(params):
            self.report(e.pos, f"`{e.fn}` takes {len(params)} argument{'s' * (len(params) != 1)}, "
                               f"got {len(e.args)}")
        for arg, expected in zip(e.args, params):
            t = self.expr_type(arg, scope, domain)
            if not assignable(t, expected):
                self.report(_pos_of(arg), f"`{e.fn}` expects {describe(expected)} here, got {describe(t)}")
        return result

    def op_type(self, e: m.Op, scope, domain) -> str | None:
        types = [self.expr_type(a, scope, domain) for a in e.args]
        if any(t is None for t in types):
            return "bool" if e.op in ("<", "<=", ">", ">=", "==", "!=", "and", "or", "not") else None
        if e.op in ("and", "or", "not"):
            for a, t in zip(e.args, types):
                if t != "bool":
                    self.report(_pos_of(a), f"`{e.op}` needs a bool, got {describe(t)}")
            return "bool"
        if e.op in ("<", "<=", ">", ">="):
            for a, t in zip(e.args, types):
                if t not in ("float", "int"):
                    self.report(_pos_of(a), f"`{e.op}` compares numbers, got {describe(t)}")
            return "bool"
        if e.op in ("==", "!="):
            return "bool"
        # arithmetic: numbers and vec3, elementwise with broadcast
        for a, t in zip(e.args, types):
            if t not in ("float", "int", "vec3"):
                self.report(_pos_of(a), f"`{e.op if e.op != 'neg' else '-'}` needs numbers or vec3, "
                                        f"got {describe(t)}")
                return None
        return "vec3" if "vec3" in types else "float"

    # ---------------------------------------------------------------- shared pieces
    def check_unique(self, items, what: str) -> None:
        seen: dict[str, m.Pos] = {}
        for item in items:
            if item.name in seen:
                self.report(item.pos, f"duplicate {what} `{item.name}` (first declared on line "
                                      f"{seen[item.name].line})")
            else:
                seen[item.name] = item.pos

    def check_args(self, args: tuple[m.ArgDecl, ...], domain) -> dict[str, str]:
        """Check argument declarations; return the scope they define (name -> type)."""
        self.check_unique(args, "argument")
        scope = {}
        for a in args:
            kind = a.type.kind
            if kind not in ARG_TYPES:
                self.report(a.type.pos, f"unknown type `{kind}` (known: {', '.join(ARG_TYPES)})")
                continue
            if kind == "enum" and not a.type.members:
                self.report(a.type.pos, "an enum needs its members: enum {a, b}")
            if a.type.members and kind != "enum":
                self.report(a.type.pos, f"only enum types list members, `{kind}` does not")
            if a.tags and kind not in ("object", "frame"):
                self.report(a.pos, f"tags only apply to object and frame arguments, `{a.name}` is {kind}")
            t = "enum" if kind == "enum" else kind
            if a.default is not None:
                if kind == "enum":
                    if not (isinstance(a.default, m.Name) and a.default.id in a.type.members):
                        self.report(_pos_of(a.default), f"default of `{a.name}` must be one of "
                                                        f"{', '.join(a.type.members)}")
                else:
                    dt = self.expr_type(a.default, {}, None)
                    if not assignable(dt, t):
                        self.report(_pos_of(a.default), f"default of `{a.name}` must be {describe(t)}, "
                                                        f"got {describe(dt)}")
            scope[a.name] = t
        return scope

    def check_params(self, params: tuple[m.ParamDecl, ...], scope: dict[str, str]) -> dict[str, str]:
        self.check_unique(params, "parameter")
        out = {}
        for p in params:
            if p.name in scope:
                self.report(p.pos, f"parameter `{p.name}` has the same name as an argument")
            self.check_param(p)
            out[p.name] = param_type(p)
        return out

    def check_param(self, p: m.ParamDecl) -> None:
        if not p.learnable:
            if p.kind not in FIXED_KINDS:
                self.report(p.pos, f"unknown parameter type `{p.kind}` (known: {', '.join(FIXED_KINDS)})")
                return
            t = self.expr_type(p.default, {}, None)
            if not assignable(t, p.kind):
                self.report(_pos_of(p.default), f"value of `{p.name}` must be {describe(p.kind)}, got {describe(t)}")
            return
        if p.kind not in LEARN_KINDS:
            self.report(p.pos, f"unknown learnable type `{p.kind}` (known: {', '.join(LEARN_KINDS)})")
            return
        if p.kind in ("ordinal", "categorical"):
            if p.low is not None:
                self.report(p.pos, f"a {p.kind} lists its values: learn {p.name}: {p.kind} [a, b, ...]")
                return
            self.check_choices(p)
            return
        if p.low is None:
            self.report(p.pos, f"a {p.kind} parameter needs a range: in low .. high")
            return
        self.check_range(p.name, p.kind, p.low, p.high, p.default, p.std)

    def check_choices(self, p: m.ParamDecl) -> None:
        if p.kind == "ordinal":
            nums = []
            for v in p.values:
                if not isinstance(v, m.Num):
                    self.report(_pos_of(v), "ordinal values must be numbers")
                    return
                nums.append(v.value)
            if nums != sorted(nums) or len(set(nums)) != len(nums):
                self.report(p.pos, f"ordinal values of `{p.name}` must increase")
            if p.default is not None and (not isinstance(p.default, m.Num) or p.default.value not in nums):
                self.report(_pos_of(p.default), f"default of `{p.name}` must be one of its values")
        else:
            names = []
            for v in p.values:
                if not isinstance(v, (m.Name, m.Str)):
                    self.report(_pos_of(v), "categorical choices must be names or strings")
                    return
                names.append(v.id if isinstance(v, m.Name) else v.value)
            if len(set(names)) != len(names):
                self.report(p.pos, f"duplicate choice in `{p.name}`")
            if p.default is not None:
                d = p.default.id if isinstance(p.default, m.Name) else getattr(p.default, "value", None)
                if d not in names:
                    self.report(_pos_of(p.default), f"default of `{p.name}` must be one of its choices")
        if p.std is not None and p.kind == "categorical":
            self.report(_pos_of(p.std), "a categorical parameter has no std")

    def check_range(self, name, kind, low, high, default, std, what: str = "default") -> None:
        """Bounds of a real/int/vec3 parameter: types, low <= high, default and std."""
        want = "vec3" if kind == "vec3" else "float"
        lo, hi = m.literal_value(low), m.literal_value(high)
        for e, v in ((low, lo), (high, hi)):
            if v is None or (want == "vec3") != isinstance(v, tuple):
                self.report(_pos_of(e), f"bound of `{name}` must be a {'vec3 literal' if want == 'vec3' else 'number'}")
                return
        for axis, (a, b) in _components(lo, hi):
            if a > b:
                self.report(_pos_of(low), f"min > max for `{name}{axis}`: {a:g} > {b:g}")
                return
        if default is not None:
            d = m.literal_value(default)
            if d is None or (want == "vec3") != isinstance(d, tuple):
                self.report(_pos_of(default), f"{what} of `{name}` must be a {'vec3 literal' if want == 'vec3' else 'number'}")
            else:
                for axis, (a, b), v in _components3(lo, hi, d):
                    if not a <= v <= b:
                        self.report(_pos_of(default), f"{what} of `{name}{axis}` is {v:g}, outside its bounds {a:g} .. {b:g}")
                        break
        if std is not None:
            s = m.literal_value(std)
            if not isinstance(s, (int, float)) or isinstance(s, bool):
                self.report(_pos_of(std), f"std of `{name}` must be a number")
            elif s <= 0:
                self.report(_pos_of(std), f"std of `{name}` must be positive, got {s:g}")

    def check_term(self, term: m.Term, domain: m.Domain, scope: dict[str, str],
                   literal_only: str = "") -> None:
        """A condition use: the condition exists, arity, names and types of its arguments."""
        cond = domain.condition(term.name)
        if cond is None:
            self.report(term.pos, f"unknown condition `{term.name}`" + _known_names(domain.conditions))
            for a in term.args:
                self.expr_type(a.value, scope, domain)
            return
        bound = m.bind_term_args(term, cond, self.report)
        if bound is None:
            return
        for decl in cond.args:
            value = bound.get(decl.name)
            if value is None:
                continue
            if decl.type.kind == "enum":
                if not (isinstance(value, m.Name) and value.id in decl.type.members):
                    self.report(_pos_of(value), f"`{decl.name}` of `{term.name}` must be one of "
                                                f"{', '.join(decl.type.members)}")
                continue
            if literal_only and isinstance(value, m.Name) and value.id not in scope:
                self.report(value.pos, f"{literal_only} over an unknown object `{value.id}`" + _known(scope))
                continue
            if literal_only and not isinstance(value, m.Name) and m.literal_value(value) is None:
                self.report(_pos_of(value), f"`{decl.name}` of `{term.name}` must be a literal value or a name")
                continue
            t = self.expr_type(value, scope, domain)
            if not assignable(t, decl.type.kind):
                self.report(_pos_of(value), f"type mismatch: `{decl.name}` of `{term.name}` is "
                                            f"{describe(decl.type.kind)}, got {describe(t)}")

    def raise_if_any(self, extra_sources: dict[str, str] | None = None) -> None:
        if self.diagnostics:
            sources = {self.path: self.source}
            sources.update(extra_sources or {})
            raise BebopError(self.diagnostics, sources)


def _components(lo, hi):
    if isinstance(lo, tuple):
        return [(f".{axis}", (a, b)) for axis, a, b in zip("xyz", lo, hi)]
    return [("", (lo, hi))]


def _components3(lo, hi, d):
    if isinstance(lo, tuple):
        return [(f".{axis}", (a, b), v) for axis, a, b, v in zip("xyz", lo, hi, d)]
    return [("", (lo, hi), d)]


def _pos_of(e) -> m.Pos:
    return getattr(e, "pos", m.NOPOS)


def _known(scope: dict[str, str]) -> str:
    names = sorted(scope)
    return f" (known here: {', '.join(names)})" if names and len(names) <= 12 else ""


def _known_names(decls) -> str:
    names = [d.name for d in decls]
    return f" (known: {', '.join(names)})" if names else ""


# ==================================================================== domain
def check_domain(domain: m.Domain, source: str) -> None:
    """Raise BebopError listing every problem in the domain."""
    c = Checker(domain.path, source)
    c.check_unique(domain.primitives, "primitive")
    c.check_unique(domain.observables, "observable")
    c.check_unique(domain.conditions, "condition")
    c.check_unique(domain.behaviors, "behavior")
    for name in BUILTINS:
        obs = domain.observable(name)
        if obs is not None:
            c.report(obs.pos, f"`{name}` is a built-in function and cannot be an observable")
    for prim in domain.primitives:
        c.check_args(prim.inputs, domain)
    for obs in domain.observables:
        c.check_args(obs.args, domain)
        if obs.returns not in ("float", "bool", "vec3"):
            c.report(obs.pos, f"observable `{obs.name}` must return float, bool or vec3, not `{obs.returns}`")
    for cond in domain.conditions:
        scope = c.check_args(cond.args, domain)
        scope.update(c.check_params(cond.params, scope))
        scope.setdefault(m.NONE_FRAME, "frame")
        if cond.check is None:
            c.report(cond.pos, f"condition `{cond.name}` needs a `check` expression")
        else:
            t = c.expr_type(cond.check, scope, domain)
            if t is not None and t != "bool":
                c.report(_pos_of(cond.check), f"the check of `{cond.name}` must be a bool, got {describe(t)}")
        arg_names = [a.name for a in cond.args]
        for name in cond.exclusive:
            if name not in arg_names:
                c.report(cond.pos, f"`exclusive {name}`: `{cond.name}` has no argument `{name}`")
        for term in cond.conflicts:
            other = domain.condition(term.name)
            if other is None:
                c.report(term.pos, f"unknown condition `{term.name}`" + _known_names(domain.conditions))
            else:
                c.check_term(term, domain, dict(scope))
        check_label(c, cond.label, cond.pos, [a.name for a in cond.args] + [p.name for p in cond.params])
    for b in domain.behaviors:
        check_behavior(c, b, domain)
    check_cycles(c, domain)
    c.raise_if_any()


def check_label(c: Checker, label: str | None, pos: m.Pos, names: list[str]) -> None:
    if label is None:
        return
    import re
    for field_name in re.findall(r"\{([^}]*)\}", label):
        if field_name not in names:
            c.report(pos, f"label uses `{{{field_name}}}`, which is not an argument or parameter")


def check_behavior(c: Checker, b: m.BehaviorDecl, domain: m.Domain) -> None:
    scope = c.check_args(b.args, domain)
    scope[m.NONE_FRAME] = "frame"
    for term in b.pre + b.post:
        c.check_term(term, domain, scope)
    if b.cost < 0:
        c.report(b.pos, f"cost of `{b.name}` must not be negative")
    if b.max_calls is not None and (not isinstance(b.max_calls, int) or b.max_calls < 1):
        c.report(b.pos, f"max_calls of `{b.name}` must be a positive integer")
    check_label(c, b.label, b.pos, [a.name for a in b.args] + [p.name for p in b.params])
    if b.kind == "action":
        if b.body is not None:
            c.report(b.pos, f"action `{b.name}` cannot `expand`; declare it as a composite")
        pscope = c.check_params(b.params, scope)
        if b.run is None:
            c.report(b.pos, f"action `{b.name}` needs `run PRIMITIVE(...)`")
            return
        check_run(c, b, domain, {**scope, **pscope})
    elif b.kind == "composite":
        if b.run is not None:
            c.report(b.run.pos, f"composite `{b.name}` does not `run` a primitive; it `expand`s")
        if b.params:
            c.report(b.params[0].pos, f"composite `{b.name}` has no parameters of its own "
                                      "(its members do; override them in the task)")
        if b.body is None:
            c.report(b.pos, f"composite `{b.name}` needs `expand sequence {{ ... }}`")
            return
        check_body(c, b.body, domain, scope)
    else:  # alias
        if b.run is not None or b.body is not None:
            c.report(b.pos, f"alias `{b.name}` runs its target; it has no `run` or `expand`")
        target = domain.behavior(b.target.name)
        if target is None:
            c.report(b.target.pos, f"unknown action `{b.target.name}`" + _known_names(domain.behaviors))
            return
        if target.kind != "action":
            c.report(b.target.pos, f"an alias must name an action, `{target.name}` is a {target.kind}")
            return
        check_call(c, b.target, domain, scope)
        target_params = {p.name: p for p in target.params}
        c.check_unique(b.params, "parameter")
        for p in b.params:
            if p.name not in target_params:
                c.report(p.pos, f"`{target.name}` has no parameter `{p.name}` to override")
            elif target_params[p.name].kind != p.kind:
                c.report(p.pos, f"`{p.name}` of `{target.name}` is {target_params[p.name].kind}, not {p.kind}")
            else:
                c.check_param(p)


def check_run(c: Checker, b: m.BehaviorDecl, domain: m.Domain, scope: dict[str, str]) -> None:
    prim = domain.primitive(b.run.primitive)
    if prim is None:
        c.report(b.run.pos, f"unknown primitive `{b.run.primitive}`" + _known_names(domain.primitives))
        return
    declared = {a.name: a for a in prim.inputs}
    given = set()
    for inp in b.run.inputs:
        if inp.name not in declared:
            c.report(inp.pos, f"unknown primitive input `{inp.name}` for `{prim.name}` "
                              f"(inputs: {', '.join(declared) or 'none'})")
            c.expr_type(inp.value, scope, domain)
            continue
        if inp.name in given:
            c.report(inp.pos, f"input `{inp.name}` given twice")
        given.add(inp.name)
        t = c.expr_type(inp.value, scope, domain)
        expected = declared[inp.name].type.kind
        if not assignable(t, expected):
            c.report(_pos_of(inp.value), f"type mismatch: input `{inp.name}` of `{prim.name}` is "
                                         f"{describe(expected)}, got {describe(t)}")
    missing = [n for n in declared if n not in given]
    if missing:
        c.report(b.run.pos, f"`{prim.name}` needs input{'s' * (len(missing) > 1)} {', '.join(missing)}")


def check_call(c: Checker, call: m.BodyCall, domain: m.Domain, scope: dict[str, str]) -> None:
    """A behavior called from a composite body or an alias: exists, arity, argument types."""
    target = domain.behavior(call.name)
    if target is None:
        c.report(call.pos, f"unknown action `{call.name}`" + _known_names(domain.behaviors))
        return
    required = [a for a in target.args if a.default is None]
    if not len(required) <= len(call.args) <= len(target.args):
        c.report(call.pos, f"wrong arity: `{call.name}` takes {len(target.args)} argument"
                           f"{'s' * (len(target.args) != 1)}, got {len(call.args)}")
        return
    for decl, arg in zip(target.args, call.args):
        t = c.expr_type(arg, scope, domain)
        if not assignable(t, decl.type.kind if decl.type.kind != "enum" else "enum"):
            c.report(_pos_of(arg), f"type mismatch: `{decl.name}` of `{call.name}` is "
                                   f"{describe(decl.type.kind)}, got {describe(t)}")


def check_body(c: Checker, body: m.BodyItem, domain: m.Domain, scope) -> None:
    if isinstance(body, m.BodyCall):
        check_call(c, body, domain, scope)
        return
    if isinstance(body, m.BodyRepeat) and (not isinstance(body.count, int) or body.count < 1):
        c.report(body.pos, "repeat needs a positive integer count")
    for item in body.items:
        check_body(c, item, domain, scope)


def body_calls(body) -> list[m.BodyCall]:
    if isinstance(body, m.BodyCall):
        return [body]
    out = []
    for item in body.items:
        out.extend(body_calls(item))
    return out


def check_cycles(c: Checker, domain: m.Domain) -> None:
    """Composites (and aliases) must not expand into themselves, directly or not."""
    def callees(b: m.BehaviorDecl) -> list[m.BodyCall]:
        if b.kind == "composite" and b.body is not None:
            return body_calls(b.body)
        if b.kind == "alias" and b.target is not None:
            return [b.target]
        return []

    reported = set()
    for start in domain.behaviors:
        stack = [(start, [start.name])]
        while stack:
            node, path = stack.pop()
            for call in callees(node):
                if call.name == start.name:
                    cycle = tuple(sorted(path))
                    if cycle not in reported:
                        reported.add(cycle)
                        c.report(start.pos, f"cyclic composite: {' -> '.join(path + [start.name])}")
                    continue
                nxt = domain.behavior(call.name)
                if nxt is not None and call.name not in path:
                    stack.append((nxt, path + [call.name]))


# ==================================================================== task
def domain_tags(domain: m.Domain) -> set[str]:
    tags = set()
    for b in domain.behaviors:
        for a in b.args:
            tags.update(a.tags)
    return tags


def resolve_param(domain: m.Domain, behavior: m.BehaviorDecl, name: str) -> m.ParamDecl | None:
    """The parameter ``name`` of a behavior as it runs (an alias's own, else its target's)."""
    own = next((p for p in behavior.params if p.name == name), None)
    if own is not None or behavior.kind != "alias":
        return own
    target = domain.behavior(behavior.target.name)
    return next((p for p in target.params if p.name == name), None) if target else None


def check_task(task: m.Task, source: str, domain: m.Domain, check_env: EnvCheck | None = None) -> None:
    """Raise BebopError listing every problem in the task (the domain is already checked).

    With ``check_env`` the backend's view of the env block and bindings is asked too."""
    c = Checker(task.path, source)
    if task.domain is not None and task.domain != domain.name:
        c.report(task.pos, f"task is written for domain `{task.domain}`, but the domain file is `{domain.name}`")
    if task.env is None:
        c.report(task.pos, "the task needs an `env NAME { ... }` block")
    else:
        check_env_block(c, task.env)
    c.check_unique(task.objects, "object")
    known_tags = domain_tags(domain)
    scope = {m.NONE_FRAME: "frame"}
    for obj in task.objects:
        if obj.name == m.NONE_FRAME:
            c.report(obj.pos, "`none` is the built-in task origin frame and cannot be an object name")
            continue
        for tag in obj.tags:
            if tag not in known_tags:
                c.report(obj.pos, f"unknown tag `{tag}` on `{obj.name}` (the domain uses: "
                                  f"{', '.join(sorted(known_tags)) or 'no tags'})")
        scope[obj.name] = "object"
    if not task.goals:
        c.report(task.pos, "the task needs at least one `goal`")
    for g in task.goals:
        check_goal(c, g, domain, scope)
    for term in task.initially:
        check_term_in_task(c, term, domain, scope, "initial fact")
    for aff in task.affordances:
        if domain.primitive(aff.primitive) is None:
            c.report(aff.pos, f"unknown primitive `{aff.primitive}`" + _known_names(domain.primitives))
        if aff.center is not None:
            t = c.expr_type(aff.center, scope, domain)
            if t is not None and t != "vec3":
                c.report(_pos_of(aff.center), f"an affordance centre must be a vec3, got {describe(t)}")
            th = m.literal_value(aff.threshold)
            if th is None or isinstance(th, (bool, str)):
                c.report(_pos_of(aff.threshold), "an affordance threshold must be a number or a vec3 literal")
            elif min(th if isinstance(th, tuple) else (th,)) < 0:
                c.report(_pos_of(aff.threshold), "an affordance threshold must not be negative")
    never = {a.primitive: a for a in task.affordances if a.center is None}
    for a in task.affordances:
        if a.center is not None and a.primitive in never:
            c.report(never[a.primitive].pos, f"`affordance {a.primitive} none` conflicts with the region "
                                             f"on line {a.pos.line}")
    for ov in task.overrides:
        b = domain.behavior(ov.behavior)
        cond = domain.condition(ov.behavior) if b is None else None
        if b is None and cond is None:
            c.report(ov.pos, f"unknown action or condition `{ov.behavior}`"
                     + _known_names(list(domain.behaviors) + list(domain.conditions)))
            continue
        if cond is not None:  # a condition's learnable parameter (Door's handle threshold)
            p = next((q for q in cond.params if q.name == ov.param), None)
        else:
            p = resolve_param(domain, b, ov.param)
        if p is None:
            c.report(ov.pos, f"`{ov.behavior}` has no parameter `{ov.param}`")
            continue
        if not p.learnable or p.kind not in ("real", "int", "vec3"):
            c.report(ov.pos, f"`{ov.behavior}.{ov.param}` is not a learnable range; only real, int and "
                             "vec3 parameters can be overridden")
            continue
        if ov.fixed is not None:
            # a fixed value must lie in the declared range, like a default
            c.check_range(f"{ov.behavior}.{ov.param}", p.kind, p.low, p.high, ov.fixed, None, "fixed value")
            continue
        c.check_range(f"{ov.behavior}.{ov.param}", p.kind, ov.low, ov.high, ov.default, ov.std)
    if task.env is not None and check_env is not None and not c.diagnostics:
        check_backend_config(c, task, domain, check_env)
    c.raise_if_any()


EnvCheck = Callable[[str, dict, dict], Iterable[tuple[Optional[str], str]]]
"""``check_env(backend, env, objects)`` returns the problems a backend finds with a task's env
settings and object bindings, as (key, message) pairs: key ``"env.<setting>"``,
``"objects.<name>"``, ``"backend"`` or None. The compiler knows no backend; the caller (the
command line, :func:`bebop_dsl.compile_files`) passes the registry's check."""


def check_backend_config(c: Checker, task: m.Task, domain: m.Domain, check_env: EnvCheck) -> None:
    """Ask the backend whether it has the env settings and object bindings the task names, so
    a misspelt key or a value of the wrong kind is reported at its line, not when a run starts."""
    for key, message in check_env(domain.backend or domain.name, m.env_settings(task), m.object_bindings(task)):
        section, _, name = (key or "").partition(".")
        pos = task.env.pos
        if section == "env":
            pos = next((e.pos for e in task.env.entries if e.key == name), task.env.pos)
        elif section == "objects":
            pos = next((o.pos for o in task.objects if o.name == name), task.pos)
        c.report(pos, message)


def check_env_block(c: Checker, env: m.EnvDecl) -> None:
    seen = {}
    for e in env.entries:
        if e.key in seen:
            c.report(e.pos, f"duplicate env key `{e.key}` (first on line {seen[e.key].line})")
        seen[e.key] = e.pos
        if e.key == "name":
            c.report(e.pos, "the env name is given after `env`, not as a key")
        for v in (e.value, e.high):
            if v is not None and m.literal_value(v) is None:
                c.report(_pos_of(v), f"env value of `{e.key}` must be a number, string, bool or vec3 literal")
        if e.high is not None:
            lo, hi = m.literal_value(e.value), m.literal_value(e.high)
            if isinstance(lo, tuple) and isinstance(hi, tuple):
                for axis, (a, b) in _components(lo, hi):
                    if a > b:
                        c.report(e.pos, f"min > max in env `{e.key}{axis}`: {a:g} > {b:g}")
                        break
    for required in ("horizon", "origin"):
        if required not in seen:
            c.report(env.pos, f"env `{env.name}` needs `{required}`")
    horizon = next((e for e in env.entries if e.key == "horizon"), None)
    if horizon is not None:
        h = m.literal_value(horizon.value)
        if isinstance(h, bool) or not isinstance(h, int) or h < 1 or horizon.high is not None:
            c.report(_pos_of(horizon.value), "env `horizon` must be a positive whole number of atomic steps")
    origin = next((e for e in env.entries if e.key == "origin"), None)
    if origin is not None and not isinstance(m.literal_value(origin.value), tuple):
        c.report(origin.pos, "env `origin` must be a vec3 (world position of the frame `none`)")


def check_term_in_task(c: Checker, term: m.Term, domain: m.Domain, scope, what: str = "goal") -> None:
    """Goal and initial facts: arguments must be task objects, `none` or literals."""
    c.check_term(term, domain, scope, literal_only=what)


def check_goal(c: Checker, goal: m.GoalDecl, domain: m.Domain, scope) -> None:
    check_term_in_task(c, goal.term, domain, scope)
    cond = domain.condition(goal.term.name)
    if cond is None:
        return
    params = {p.name: p for p in cond.params}
    seen = set()
    for s in goal.settings:
        if s.name in seen:
            c.report(s.pos, f"setting `{s.name}` given twice")
        seen.add(s.name)
        p = params.get(s.name)
        if p is None:
            c.report(s.pos, f"`{cond.name}` has no parameter `{s.name}`" +
                     (f" (parameters: {', '.join(params)})" if params else ""))
            continue
        v = m.literal_value(s.value)
        t = c.expr_type(s.value, {}, None) if v is not None else None
        if v is None:
            c.report(_pos_of(s.value), f"setting `{s.name}` must be a literal value")
        elif not assignable(t, param_type(p) if p.kind not in ("real", "int") else "float"):
            c.report(_pos_of(s.value), f"type mismatch: `{s.name}` is {describe(param_type(p))}, got {describe(t)}")
        elif p.learnable and p.low is not None and isinstance(v, (int, float)):
            lo, hi = m.literal_value(p.low), m.literal_value(p.high)
            if isinstance(lo, (int, float)) and not lo <= v <= hi:
                c.report(_pos_of(s.value), f"`{s.name}` = {v:g} is outside its bounds {lo:g} .. {hi:g}")

"""The checker's shared machinery: the expression type system and the checks every file
kind uses (arguments, parameters, ranges, condition uses), collecting diagnostics."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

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
            if not math.isfinite(b - a):
                self.report(_pos_of(low), f"the range of `{name}{axis}` is too wide ({a:g} .. {b:g})")
                return
            if kind == "int" and not (float(a).is_integer() and float(b).is_integer()):
                self.report(_pos_of(low), f"bounds of the int `{name}` must be whole numbers, not {a:g} .. {b:g}")
                return
        if default is not None:
            d = m.literal_value(default)
            if d is None or (want == "vec3") != isinstance(d, tuple):
                self.report(_pos_of(default), f"{what} of `{name}` must be a {'vec3 literal' if want == 'vec3' else 'number'}")
            elif kind == "int" and not float(d).is_integer():
                self.report(_pos_of(default), f"{what} of the int `{name}` must be a whole number, not {d:g}")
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



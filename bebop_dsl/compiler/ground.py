"""Ground (variable-free) facts and behaviors, shared by planner, trimmer and expander.

A *fact* is a condition applied to concrete values (``grasped(cube)``); a *ground
behavior* is a behavior declaration with its arguments bound. Values are plain Python:
object and frame names as ``str``, vec3 as a tuple of three floats, numbers as float,
bools as bool and enum members as ``str``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from bebop_dsl.compiler import model as m
from bebop_dsl.compiler.model import bind_term_args, literal_value



def fmt_value(v) -> str:
    """A value as users write it: ``(0, 0, 0.1)``, ``0.06``, ``cube``, ``true``."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple):
        return "(" + ", ".join(fmt_value(x) for x in v) + ")"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def normalize(v, kind: str):
    """Coerce a literal to the canonical Python value of a declared type."""
    if kind in ("float",) and isinstance(v, (int, float)) and not isinstance(v, bool):
        return float(v)
    if kind == "int" and isinstance(v, (int, float)) and not isinstance(v, bool):
        return int(v)
    return v


def eval_value(e: m.Expr, binding: dict):
    """Value of a term argument: a bound argument name, an object/frame/enum name or a literal."""
    if isinstance(e, m.Name):
        return binding.get(e.id, e.id)
    return literal_value(e)


@dataclass(frozen=True)
class Fact:
    """A condition over concrete values. Identity is (condition name, values)."""

    cond: m.ConditionDecl = field(compare=False, hash=False)
    name: str = ""
    values: tuple = ()

    @property
    def binding(self) -> dict:
        return {a.name: v for a, v in zip(self.cond.args, self.values)}

    def __str__(self) -> str:
        shown = []
        for a, v in zip(self.cond.args, self.values):
            if a.default is not None and literal_value(a.default) == v and not isinstance(a.default, m.Name):
                continue  # leave out arguments at their default, as users write them
            if isinstance(a.default, m.Name) and a.default.id == v:
                continue
            shown.append(fmt_value(v))
        return f"{self.name}({', '.join(shown)})"


def make_fact(domain: m.Domain, term: m.Term, binding: dict) -> Fact:
    cond = domain.condition(term.name)
    bound = bind_term_args(term, cond)
    values = tuple(normalize(eval_value(bound[a.name], binding), a.type.kind) for a in cond.args)
    return Fact(cond, cond.name, values)


@dataclass
class GroundBehavior:
    """A behavior with bound arguments (``binding``: argument name -> value)."""

    decl: m.BehaviorDecl
    binding: dict

    def posts(self, domain: m.Domain) -> list[Fact]:
        return [make_fact(domain, t, self.binding) for t in self.decl.post]

    def pres(self, domain: m.Domain) -> list[Fact]:
        return [make_fact(domain, t, self.binding) for t in self.decl.pre]

    def __str__(self) -> str:
        return f"{self.decl.name}({', '.join(fmt_value(self.binding[a.name]) for a in self.decl.args)})"


def bind_call(domain: m.Domain, call: m.BodyCall, binding: dict) -> GroundBehavior:
    """Ground a call ``name(args)`` from a composite body or alias in the caller's binding."""
    target = domain.behavior(call.name)
    values = {}
    for decl, arg in zip(target.args, call.args):
        values[decl.name] = normalize(eval_value(arg, binding), decl.type.kind)
    for decl in target.args[len(call.args):]:
        values[decl.name] = normalize(eval_value(decl.default, {}), decl.type.kind)
    return GroundBehavior(target, values)


def format_label(template: str | None, name: str, values: dict) -> str:
    """Fill ``{arg}`` fields of a label template; without one: ``name arg1 arg2``."""
    if template is None:
        return " ".join([name] + [fmt_value(v) for v in values.values()])
    out = template
    for key, v in values.items():
        out = out.replace("{" + key + "}", fmt_value(v))
    return out

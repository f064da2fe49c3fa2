"""Small test domains and helpers shared by the compiler tests."""
from bebop_dsl.compiler import Sources, compile_texts
from bebop_dsl.errors import BebopError

TASKS = ["lift", "door", "pnp", "wipe", "stack", "nut", "cleanup", "peg"]

SMALL_DOMAIN = """\
domain small
primitive move(frame: frame, offset: vec3)
primitive close_hand(object: object)
primitive release()
observable pos(o: frame) -> vec3
observable holding(o: object) -> bool
observable hand_empty() -> bool

condition grasped(o: object)
    check holding(o)
    exclusive o
    conflicts hand_free()

condition hand_free()
    check hand_empty()

condition at(o: object, rel: frame, offset: vec3)
    check dist(pos(o), pos(rel) + offset) < threshold
    param threshold: float = 0.05

action grasp(o: object graspable)
    post grasped(o)
    run close_hand(object = o)

action reach(o: object graspable, rel: frame, target: vec3)
    pre grasped(o)
    post at(o, rel, target)
    run move(frame = rel, offset = offset)
    learn offset: vec3 in (-0.1, -0.1, 0) .. (0.1, 0.1, 0.1)
"""


def task(body: str, objects: str = "object a = a graspable\\nobject b = b graspable") -> str:
    objects = objects.replace("\\n", "\n")
    return f"task t\nenv E {{ horizon: 10, origin: (0, 0, 0) }}\n{objects}\n{body}\n"


def compile_small(task_text: str, domain_text: str = SMALL_DOMAIN) -> dict:
    return compile_texts(Sources("d.bdl", domain_text, "t.goal", task_text))


def errors_of(task_text: str, domain_text: str = SMALL_DOMAIN) -> list:
    try:
        compile_small(task_text, domain_text)
    except BebopError as err:
        return err.diagnostics
    raise AssertionError("expected a BebopError")


def shape(node) -> str:
    """The tree in the paper's notation: f( ... ), s( ... ), sm( ... ), leaves by label."""
    kinds = {"sequence": "s", "fallback": "f", "sequence_memory": "sm"}
    if node["type"] in kinds:
        return kinds[node["type"]] + "(" + ", ".join(shape(c) for c in node["children"]) + ")"
    return node["label"]

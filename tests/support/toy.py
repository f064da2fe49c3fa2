"""A domain for the toy backend (a point gripper in numpy), and goal files compiled with it:
fast trees for the runtime's rules (success from goals, re-ticks, stages, the goal reward)."""
from bebop_dsl.compiler import Sources, compile_texts

TOY_DOMAIN = """\
domain toy
backend toy

primitive reach(frame: frame, offset: vec3)
primitive grasp(object: object, offset: vec3, yaw: float)
primitive open()
observable pos(o: frame) -> vec3
observable holding(o: object) -> bool
observable hand_empty() -> bool

condition grasped(o: object)
    check holding(o)
    exclusive o
    conflicts hand_free()

condition hand_free()
    check hand_empty()

condition at(o: object, rel: frame, offset: vec3, free: bool = false)
    check dist(pos(o), pos(rel) + offset) < threshold and (not free or hand_empty())
    param threshold: float = 0.03
    exclusive rel, offset

action grasp(o: object)
    post grasped(o)
    run grasp(object = o, offset = offset, yaw = 0)
    learn offset: vec3 in (-0.05, -0.05, -0.05) .. (0.05, 0.05, 0.05) default (0, 0, 0)

action reach(o: object, rel: frame, target: vec3)
    pre grasped(o)
    post at(o, rel, target)
    run reach(frame = rel, offset = target + adjust)
    learn adjust: vec3 in (-0.1, -0.1, -0.1) .. (0.1, 0.1, 0.1) default (0, 0, 0)

action open()
    post hand_free()
    run open()

composite place(o: object, rel: frame, target: vec3)
    pre grasped(o)
    post at(o, rel, target, free = true)
    cost 2
    expand sequence { reach(o, rel, target); open() }
"""


def toy_task(goals: str, judge: str = "") -> str:
    return (f"task t\ndomain toy\nenv Toy {{ horizon: 60, origin: (0, 0, 0.8) }}\nobject cube = cube\n"
            f"{goals}\n{judge}\n")


def toy_tree(goals: str, judge: str = "") -> dict:
    """The tree the toy domain plans for these goal lines (and success/reward lines)."""
    return compile_texts(Sources("toy.bdl", TOY_DOMAIN, "t.goal", toy_task(goals, judge)))

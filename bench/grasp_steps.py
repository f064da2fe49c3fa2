"""Measure how many closing steps the Panda gripper needs for a firm grasp on robosuite 1.5.2.

For each seed: approach the Lift cube with the gripper open and close it, recording when both
finger pads touch the cube (`holding`) and whether a following lift keeps it. Prints, per
closing-step count, the fraction of seeds where the cube stays in the hand after being lifted
10 cm. Each count is tried on the same backend through a variant of its gripper settings
(`dataclasses.replace(backend.gripper, close_steps=n)`).

    python bench/grasp_steps.py
"""
from dataclasses import replace

import numpy as np

from bebop_dsl.backends.protocol import PrimitiveResult
from bebop_dsl.backends.robosuite.backend import RobosuiteBackend

ZERO = np.zeros(3)


def main(seeds=range(1337, 1343), counts=(2, 3, 4, 5)):
    b = RobosuiteBackend({"name": "Lift", "horizon": 150, "origin": [0, 0, 0.8]},
                         {"cube": {"binding": "cube", "tags": ["graspable"]}})
    measured = b.gripper
    first_contact = []
    kept = {n: 0 for n in counts}
    for n in counts:
        b.gripper = replace(measured, close_steps=n)
        for seed in seeds:
            b.reset(seed)
            r = b.run_primitive("grasp", {"object": "cube", "offset": ZERO, "yaw": 0.0}, 150)
            z0 = b.observe("pos", "cube")[2]
            b.run_primitive("reach", {"frame": "none", "offset": np.array([0, 0, 0.12])}, 150)
            lifted = b.observe("pos", "cube")[2] - z0 > 0.08 and b.observe("holding", "cube")
            kept[n] += bool(lifted and r.completed)
    # when do the pads first touch? close one step at a time
    b.gripper = replace(measured, close_steps=1)
    for seed in seeds:
        b.reset(seed)
        b.run_primitive("grasp", {"object": "cube", "offset": ZERO, "yaw": 0.0}, 150)
        target = b.observe("eef")
        yaw = b.commander.eef_yaw()
        res = PrimitiveResult(steps=0)
        k = 1
        while not b.observe("holding", "cube") and k < 15:
            b.step(res, target, yaw, 1.0)
            k += 1
        first_contact.append(k)
    print("closing steps until both pads touch:", first_contact)
    for n in counts:
        print(f"close {n} steps (settle {measured.settle_steps}): lifted and held {kept[n]}/{len(seeds)}")
    b.close()


if __name__ == "__main__":
    main()

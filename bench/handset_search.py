"""Hand-set primitive parameters for Lift, PickPlaceCan and Stack, and their success rates.

Runs the trees the planner produces for these tasks (tests/golden/{lift,pnp,stack}.json) with
a minimal re-ticking interpreter that mimics the runtime: every tick first checks the goal
(here: the environment's own success test), then ticks a reactive
Sequence(grasp, reach[, open]) whose action nodes run one primitive call per tick (max_calls 1)
and afterwards report Success iff `primitive_done` holds. The episode ends on success, on a
Failure of the sequence, or at the horizon (150 atomic steps).

    python bench/handset_search.py            # evaluate the hand-set values
    python bench/handset_search.py --search   # small random search first

Seeds 1337..1356 (the validation seeds). The search uses training seeds 100.. so the reported
rate is measured on seeds it did not tune on.

Measured (robosuite 1.5.2, MaplePandaGripper closing 4 steps), HANDSET below:
  lift  100 % (20/20), mean 18.5 atomic steps
  pnp    90 % (18/20), mean 29.1 steps (fails 1348: the can slips while swung; 1353: the
         longest carry, reach runs out of its 15 steps)
  stack 100 % (20/20), mean 27.4 steps
PickPlaceCan's drop point (0.045, 0.33, 1.0) is inside the success quadrant robosuite 1.5's
PickPlace tests for the can (bin2 x in (0, 0.195), y in (0.28, 0.525), z below 0.9 after the
fall), at lift height so the reach needs no descent; the can is grasped 2 cm above its centre.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from bebop_dsl.backends.robosuite.backend import RobosuiteBackend

VALIDATION_SEEDS = range(1337, 1357)

TASKS = {
    "lift": {
        "env": {"name": "Lift", "horizon": 150, "origin": [0.0, 0.0, 0.8]},
        "objects": {"cube": {"binding": "cube", "tags": ["graspable"]}},
        "object": "cube", "frame": "none", "open": False,
    },
    "pnp": {
        "env": {"name": "PickPlaceCan", "horizon": 150, "origin": [-0.075, 0.0, 0.8]},
        "objects": {"can": {"binding": "can", "tags": ["graspable"]}},
        "object": "can", "frame": "none", "open": True,
    },
    "stack": {
        "env": {"name": "Stack", "horizon": 150, "origin": [0.0, 0.0, 0.8]},
        "objects": {"red": {"binding": "cubeA", "tags": ["graspable"]},
                    "green": {"binding": "cubeB", "tags": []}},
        "object": "red", "frame": "green", "open": True,
    },
}

# The hand-set values: grasp offset (m, world), grasp yaw (rad, relative to the object's
# heading), reach offset (m, in the frame's heading; the held object is what reaches it).
HANDSET = {
    "lift": {"grasp_offset": [0.0, 0.0, 0.0], "grasp_yaw": 0.0, "reach_offset": [0.0, 0.0, 0.10]},
    "pnp": {"grasp_offset": [0.0, 0.0, 0.02], "grasp_yaw": 0.0, "reach_offset": [0.12, 0.33, 0.2]},
    "stack": {"grasp_offset": [0.0, 0.0, 0.0], "grasp_yaw": 0.0, "reach_offset": [0.0, 0.0, 0.045]},
}


def run_episode(backend: RobosuiteBackend, task: dict, params: dict, seed: int,
                verbose: bool = False) -> tuple[bool, int]:
    """One episode of the reference tree; returns (success, atomic steps used)."""
    backend.reset(seed)
    horizon = task["env"]["horizon"]
    nodes = [("grasp", {"object": task["object"], "offset": np.array(params["grasp_offset"], float),
                        "yaw": float(params["grasp_yaw"])}),
             ("reach", {"frame": task["frame"], "offset": np.array(params["reach_offset"], float)})]
    if task["open"]:
        nodes.append(("open", {}))
    calls = [0] * len(nodes)
    steps = 0
    while steps < horizon:
        if backend.success():
            return True, steps
        for i, (prim, inputs) in enumerate(nodes):  # reactive sequence: from the first child
            if calls[i] >= 1 and backend.primitive_done(prim, inputs, calls[i]):
                continue  # child Success: tick the next one
            if calls[i] >= 1:  # max_calls 1 spent and not done: Failure
                if verbose:
                    print(f"  {prim} not done after its call: tree Failure at step {steps}")
                return backend.success(), steps
            result = backend.run_primitive(prim, inputs, horizon - steps)
            calls[i] += 1
            steps += result.steps
            if verbose:
                print(f"  {prim}: {result.steps} steps, completed {result.completed}, "
                      f"done {backend.primitive_done(prim, inputs, calls[i])}, success {backend.success()}")
            if result.fault:
                return False, steps
            break  # the action node returned Running: end of this tick
        else:
            # every child succeeded yet the goal is not met: the tree returns Success anyway;
            # the environment test decides the episode
            if verbose:
                print(f"  sequence Success at step {steps}, env success {backend.success()}")
            return backend.success(), steps
    return backend.success(), steps


def success_rate(backend, task, params, seeds) -> float:
    wins = sum(run_episode(backend, task, params, s)[0] for s in seeds)
    return wins / len(seeds)


def random_search(backend, task, base: dict, n: int, seeds, rng) -> dict:
    """Perturb the hand-set values; keep the best on the training seeds."""
    best, best_rate = base, success_rate(backend, task, base, seeds)
    print(f"  start {best_rate:.2f} {base}")
    for _ in range(n):
        cand = {
            "grasp_offset": list(np.round(np.array(best["grasp_offset"]) + rng.normal(0, 0.01, 3) * [1, 1, 0.5], 3)),
            "grasp_yaw": round(float(best["grasp_yaw"] + rng.normal(0, 0.2)), 3),
            "reach_offset": list(np.round(np.array(best["reach_offset"]) + rng.normal(0, 0.015, 3), 3)),
        }
        cand["grasp_offset"][2] = max(cand["grasp_offset"][2], 0.0)
        rate = success_rate(backend, task, cand, seeds)
        if rate > best_rate:
            best, best_rate = cand, rate
            print(f"  better {rate:.2f} {cand}")
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tasks", nargs="*", default=list(TASKS))
    ap.add_argument("--search", type=int, default=0, help="random-search candidates per task")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    for name in args.tasks:
        task = TASKS[name]
        backend = RobosuiteBackend(task["env"], task["objects"])
        params = HANDSET[name]
        if args.search:
            params = random_search(backend, task, params, args.search, range(100, 110), rng)
        t0 = time.perf_counter()
        results = [run_episode(backend, task, params, s) for s in VALIDATION_SEEDS]
        wins = [s for s, (ok, _) in zip(VALIDATION_SEEDS, results) if ok]
        rate = len(wins) / len(results)
        mean_steps = np.mean([st for _, st in results])
        print(f"{name}: success {rate:.0%} ({len(wins)}/{len(results)}) on seeds 1337-1356, "
              f"mean steps {mean_steps:.1f}, {time.perf_counter() - t0:.1f}s; params {params}")
        failed = [s for s in VALIDATION_SEEDS if s not in wins]
        if failed:
            print(f"  failed seeds: {failed}")
        backend.close()


if __name__ == "__main__":
    main()

"""What the behavior tree, the primitives and the bookkeeping cost on top of the simulator.

Plays the hand-set Lift tree with `Policy.run_episode` (what `bebop run` does), then the
same number of atomic steps and resets as a bare loop of `env.step` on the very same
robosuite env with the same controller and settings, alternating the two in rounds, all in
one process. Prints atomic steps per second for both and their ratio (target ≥ 0.9).

Two baselines:
- `raw`: env.step with a constant action — the simulator alone;
- `raw+osc`: env.step with the action recomputed each step toward a goal by the same
  world-frame commander the primitives use (the simulator plus the controller maths).

    python bench/runtime_overhead.py [--rounds 5] [--episodes 10]
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from bebop_dsl.compiler import compile_files
from bebop_dsl.runtime.params import apply_assignments
from bebop_dsl.runtime.policy import Policy

ROOT = Path(__file__).resolve().parent.parent
HAND_SET = ["grasp[0].offset=(0, 0, 0)", "grasp[0].yaw=0", "reach[0].offset=(0, 0, 0.1)"]


def bebop_round(policy: Policy, seeds: list[int]) -> tuple[int, float, list[int]]:
    start = time.perf_counter()
    lengths = [policy.run_episode(seed).steps for seed in seeds]
    return sum(lengths), time.perf_counter() - start, lengths


def raw_round(policy: Policy, seeds: list[int], lengths: list[int], recompute: bool) -> tuple[int, float]:
    backend = policy.backend
    env = backend.env
    start = time.perf_counter()
    for seed, length in zip(seeds, lengths):
        backend.reset(seed)
        goal = backend.commander.eef_pos() + (0.0, 0.0, 0.05)
        action = backend.build_action(goal, 0.0, -1.0)
        for _ in range(length):
            if recompute:
                action = backend.build_action(goal, 0.0, -1.0)
            env.step(action)
    return sum(lengths), time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=10, help="episodes per round")
    args = parser.parse_args()
    tree = compile_files(str(ROOT / "domains/robosuite-paper.bdl"), str(ROOT / "tasks/paper/lift.goal"))
    policy = Policy(tree)
    apply_assignments(HAND_SET, policy.values)
    seeds = list(range(1337, 1337 + args.episodes))
    policy.run_episode(seeds[0])  # warm-up: first-step JIT, caches
    rates = {"bebop": [], "raw": [], "raw+osc": []}
    for _ in range(args.rounds):
        steps, seconds, lengths = bebop_round(policy, seeds)
        rates["bebop"].append(steps / seconds)
        for name, recompute in (("raw", False), ("raw+osc", True)):
            steps, seconds = raw_round(policy, seeds, lengths, recompute)
            rates[name].append(steps / seconds)
    policy.close()
    medians = {k: statistics.median(v) for k, v in rates.items()}
    ratios_raw = [b / r for b, r in zip(rates["bebop"], rates["raw"])]
    ratios_osc = [b / r for b, r in zip(rates["bebop"], rates["raw+osc"])]
    print(f"Lift, hand-set tree, {args.rounds} rounds × {args.episodes} episodes ({sum(lengths)} atomic steps per round)")
    for name, value in medians.items():
        print(f"  {name:<8} {value:8.1f} atomic steps/s (median)")
    print(f"  ratio bebop / raw      {statistics.median(ratios_raw):.3f} (median of per-round ratios; target ≥ 0.9)")
    print(f"  ratio bebop / raw+osc  {statistics.median(ratios_osc):.3f}")


if __name__ == "__main__":
    main()

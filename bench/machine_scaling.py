"""How well this machine runs two simulators at once: the ceiling for any parallel speedup.

Times a bare robosuite Lift `env.step` loop in one process, then in two processes at the same
time, and prints the throughput ratio. If the cores are shared (hyperthreads, a busy host),
no executor can beat this figure.

    python bench/machine_scaling.py [--steps 400]
"""
from __future__ import annotations

import argparse
import multiprocessing


def steps_per_second(n_steps: int) -> float:
    from bebop_dsl.backends.robosuite.backend import raw_step_rate

    return raw_step_rate({"name": "Lift", "horizon": 150, "origin": [0.0, 0.0, 0.8]}, n_steps)["steps_per_s"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=400)
    args = parser.parse_args()
    context = multiprocessing.get_context("spawn")
    with context.Pool(2) as pool:
        pool.map(steps_per_second, [20, 20])  # warm up both processes (imports, JIT cache)
        single = pool.map(steps_per_second, [args.steps])[0]
        both = pool.map(steps_per_second, [args.steps, args.steps])
    print(f"one simulator: {single:.1f} steps/s; two at once: {both[0]:.1f} + {both[1]:.1f} steps/s")
    print(f"machine scaling 2 ÷ 1 = {sum(both) / single:.2f}")


if __name__ == "__main__":
    main()

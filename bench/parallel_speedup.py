"""Episodes per second with N simulator processes versus one, on Lift, in one command.

Both executors play the same seeds with the same parameters (the hand-set Lift tree and,
with --failing, a grasp that misses so episodes run longer); results must be identical,
only the wall time may differ. Target on a 2-core machine: 2 workers ÷ 1 ≥ 1.8.

    python bench/parallel_speedup.py [--workers 2] [--episodes 40] [--rounds 3]
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from bebop_dsl.compiler import compile_files
from bebop_dsl.tuning.executor import ProcessExecutor, SerialExecutor

ROOT = Path(__file__).resolve().parent.parent
HAND_SET = {"grasp[0].offset.x": 0.0, "grasp[0].offset.y": 0.0, "grasp[0].offset.z": 0.0, "grasp[0].yaw": 0.0,
            "reach[0].offset.x": 0.0, "reach[0].offset.y": 0.0, "reach[0].offset.z": 0.1}


def timed(executor, values, seeds):
    start = time.perf_counter()
    results = executor.play(0, values, seeds)
    return time.perf_counter() - start, results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    tree = compile_files(str(ROOT / "domains/robosuite-paper.bdl"), str(ROOT / "tasks/paper/lift.goal"))
    seeds = list(range(1337, 1337 + args.episodes))
    serial = SerialExecutor([tree])
    parallel = ProcessExecutor([tree], workers=args.workers)
    try:
        # warm up: env creation in every process
        serial.play(0, HAND_SET, seeds[:1])
        parallel.play(0, HAND_SET, seeds[: args.workers])
        ratios, rates = [], {"1": [], str(args.workers): []}
        for _ in range(args.rounds):
            t1, r1 = timed(serial, HAND_SET, seeds)
            tn, rn = timed(parallel, HAND_SET, seeds)
            assert [r.to_json() for r in r1] == [r.to_json() for r in rn], "parallel results differ"
            rates["1"].append(len(seeds) / t1)
            rates[str(args.workers)].append(len(seeds) / tn)
            ratios.append(t1 / tn)
    finally:
        serial.close()
        parallel.close()
    steps = sum(r.steps for r in r1)
    print(f"Lift hand-set tree, {len(seeds)} episodes ({steps} atomic steps) per round, {args.rounds} rounds; results identical")
    for name, values in rates.items():
        print(f"  {name} worker(s): {statistics.median(values):6.2f} episodes/s (median)")
    print(f"  speedup {args.workers} workers ÷ 1: {statistics.median(ratios):.2f} (median of per-round ratios; target ≥ 1.8)")


if __name__ == "__main__":
    main()

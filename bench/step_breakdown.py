"""Where a tuning run's training steps went, read from its journal.

For each run folder, the shares of its training steps (they add up to 100 %): the random
initial design (the first 10·D evaluations), then the BO phase split into evaluations that
played all 20 training episodes and became the new best (a new best is never cut short),
those that played all 20 and did not (candidates whose mean stayed too close to the
incumbent's for the adaptive rule to stop them), and those the rule cut short. Nothing is
rerun; it only reads `journal.jsonl`.

    python bench/step_breakdown.py [--runs runs/bench] [RUN ...]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def breakdown(run_dir: Path) -> dict:
    lines = (run_dir / "journal.jsonl").read_text(encoding="utf-8").splitlines()
    header, records = json.loads(lines[0]), [json.loads(line) for line in lines[1:] if line.strip()]
    n_initial = header["config"].get("n_initial") or 10 * len(header["parameters"])
    total = sum(r["steps"] for r in records)
    initial = sum(r["steps"] for r in records[:n_initial])
    full_best = full_other = n_full_best = n_full_other = 0
    best = None
    for k, r in enumerate(records):
        new_best = best is None or r["value"] > best
        if k >= n_initial and len(r["episodes"]) >= 20:
            if new_best:
                full_best += r["steps"]
                n_full_best += 1
            else:
                full_other += r["steps"]
                n_full_other += 1
        if new_best:
            best = r["value"]
    return {"run": run_dir, "evaluations": len(records), "steps": total, "initial": initial,
            "full_best": full_best, "full_other": full_other,
            "cut_short": total - initial - full_best - full_other,
            "n_full_best": n_full_best, "n_full_other": n_full_other}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=ROOT / "runs" / "bench")
    parser.add_argument("run", nargs="*", type=Path, help="run folders (default: every RUNS/<task>/<method>/rep<k>)")
    args = parser.parse_args()
    folders = args.run or sorted(p.parent for p in args.runs.glob("*/*/rep*/journal.jsonl"))
    print("| run | evaluations | training steps | initial design | BO: new bests (all 20) | BO: others, all 20 | BO: cut short |")
    print("|---|---|---|---|---|---|---|")
    for folder in folders:
        b = breakdown(folder)
        if not b["steps"]:
            continue
        name = folder.relative_to(args.runs) if folder.is_relative_to(args.runs) else folder
        share = lambda part: f"{part / b['steps']:.0%}"
        print(f"| {name} | {b['evaluations']} | {b['steps']:,} | {share(b['initial'])} | "
              f"{share(b['full_best'])} ({b['n_full_best']}) | {share(b['full_other'])} ({b['n_full_other']}) | "
              f"{share(b['cut_short'])} |")


if __name__ == "__main__":
    main()

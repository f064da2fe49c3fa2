"""Summarize the benchmark run folders into bench/RESULTS.md and bench/learning_curves.png.

Reads RUNS/<task>/<method>/rep<k>/{summary.json, curve.csv}. The table goes between the
`<!-- reproduce:begin -->` / `<!-- reproduce:end -->` markers of RESULTS.md, so the other
figures recorded there are kept.

    python bench/summarize.py [--runs runs/bench]
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- reproduce:begin -->", "<!-- reproduce:end -->"
TASK_ORDER = ["lift", "pnp", "stack", "nut", "door", "cleanup", "peg", "wipe"]


def load_runs(runs: Path) -> dict[tuple[str, str], list[dict]]:
    table: dict[tuple[str, str], list[dict]] = {}
    for summary_path in sorted(runs.glob("*/*/rep*/summary.json")):
        run_dir = summary_path.parent
        task, method = run_dir.parent.parent.name, run_dir.parent.name
        summary = json.loads(summary_path.read_text())
        with open(run_dir / "curve.csv", newline="") as f:
            curve = [row for row in csv.DictReader(f)]
        config_path = run_dir / "config.yaml"
        config = yaml.safe_load(config_path.read_text()) if config_path.exists() else {}
        table.setdefault((task, method), []).append(
            {"rep": run_dir.name, "summary": summary, "curve": curve, "budget": (config or {}).get("budget_steps")})
    return table


def _fmt_steps(value) -> str:
    return f"{value:,.0f}" if value is not None else "—"


def table_markdown(table: dict[tuple[str, str], list[dict]]) -> str:
    lines = [
        "| task | method | reps | solved | steps to 95 % (mean ± std, solved runs) | mean, unsolved at their budget (lower bound) | per run | final validation success | step budget | wall time per run |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    keys = sorted(table, key=lambda k: (TASK_ORDER.index(k[0]) if k[0] in TASK_ORDER else 99, k[1]))
    for task, method in keys:
        runs = table[(task, method)]
        steps = [r["summary"]["steps_to_95"] for r in runs]
        solved = [s for s in steps if s is not None]
        mean = statistics.mean(solved) if solved else None
        std = statistics.stdev(solved) if len(solved) > 1 else 0.0
        per_run = ", ".join(_fmt_steps(s) if s is not None else f">{r['summary']['training_steps']:,}" for s, r in zip(steps, runs))
        finals = [((r["summary"].get("best_validation") or {}).get("success_rate")) for r in runs]
        final = ", ".join(f"{f:.0%}" if f is not None else "—" for f in finals)
        wall = statistics.mean(r["summary"]["wall_seconds"] for r in runs)
        budgets = ", ".join(f"{r['budget']:,}" if r["budget"] else "—" for r in runs)
        summary = f"{_fmt_steps(mean)} ± {_fmt_steps(std)}" if mean is not None else "not solved"
        bounded = statistics.mean(s if s is not None else r["summary"]["training_steps"] for s, r in zip(steps, runs))
        bound = f"{'≥ ' if len(solved) < len(runs) else ''}{bounded:,.0f}"
        lines.append(f"| {task} | {method} | {len(runs)} | {len(solved)}/{len(runs)} | {summary} | {bound} | {per_run} | {final} | {budgets} | {wall / 60:.1f} min |")
    return "\n".join(lines)


def plot_curves(table: dict[tuple[str, str], list[dict]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    tasks = sorted({t for t, _ in table}, key=lambda t: TASK_ORDER.index(t) if t in TASK_ORDER else 99)
    if not tasks:
        return
    columns = min(4, len(tasks))
    rows = math.ceil(len(tasks) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4 * columns, 3 * rows), squeeze=False, dpi=100)
    for ax, task in zip(axes.flat, tasks):
        methods = sorted(m for t, m in table if t == task)
        end = max(int(r["curve"][-1]["cum_steps"]) for m in methods for r in table[(task, m)] if r["curve"])
        grid = np.linspace(0, end, 200)
        for method in methods:
            curves = []
            for run in table[(task, method)]:
                steps = np.array([float(row["cum_steps"]) for row in run["curve"]])
                success = np.array([float(row["validation_success"] or 0.0) for row in run["curve"]])
                index = np.searchsorted(steps, grid, side="right") - 1
                # after a run stops (solved or out of budget) its last value holds
                curves.append(np.where(index >= 0, success[np.clip(index, 0, None)], 0.0))
            curves = np.array(curves)
            mean, std = curves.mean(axis=0), curves.std(axis=0)
            ax.plot(grid, mean, label=f"{method} (n={len(curves)})")
            ax.fill_between(grid, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), alpha=0.2)
        ax.axhline(0.95, color="grey", linestyle=":", linewidth=0.8)
        ax.set_title(task)
        ax.set_xlabel("training steps")
        ax.set_ylabel("validation success")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=7, loc="lower right")
    for ax in list(axes.flat)[len(tasks):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", default=str(ROOT / "runs/bench"))
    parser.add_argument("--results", default=str(ROOT / "bench/RESULTS.md"))
    parser.add_argument("--plot", default=str(ROOT / "bench/learning_curves.png"))
    args = parser.parse_args()
    table = load_runs(Path(args.runs))
    section = f"{BEGIN}\n{table_markdown(table)}\n\n![learning curves](learning_curves.png)\n{END}"
    results = Path(args.results)
    text = results.read_text() if results.exists() else "# Results\n\n"
    if BEGIN in text and END in text:
        text = text[: text.index(BEGIN)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip() + "\n\n## Learning results (bench/reproduce.py)\n\n" + section + "\n"
    results.write_text(text)
    plot_curves(table, Path(args.plot))
    print(table_markdown(table))


if __name__ == "__main__":
    main()

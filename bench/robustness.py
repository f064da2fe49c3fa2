"""Robustness sweeps of tuned trees, as data: run them and tabulate them into RESULTS.md.

    python bench/robustness.py run bench/robustness/sweeps.yaml --runs-root RUNS --out RUNS/robustness
    python bench/robustness.py table bench/robustness/sweeps.yaml --out RUNS/robustness

The sweeps file names, per sweep, the run folder whose final tree is swept (relative to
``--runs-root``: a benchmark suite's run, e.g. ``seven/lift/bebop-scratch/rep0``), the
perturbation file (docs/robustness.md) and whether the open loop is played beside:

    episodes: 100                      # held-out seeds from 50000, the same for every level
    sweeps:
      - {name: lift-knockout, run: seven/lift/bebop-scratch/rep0, perturb: bench/robustness/knockout-lift.yaml,
         open_loop: true}

``run`` calls ``bebop robustness RUN/tuned.json --perturb FILE --episodes N -o OUT/<name>`` for
each sweep that has no robustness.json yet (a sweep is the unit that is resumed: one stopped
half-way is played again).

A sweep with ``randomize: FILE`` compares the run's tree with one tuned under that variation:
``bebop tune RUN/tree.json --config RUN/config.yaml --randomize FILE --out OUT/<name>/tuned``
(the run's own settings and seeds; resumed with ``--resume`` when stopped), then both final trees
are swept, the randomized one into OUT/<name>/randomized, and tabulated side by side:

      - {name: lift-mass, run: seven/lift/bebop-scratch/rep0, perturb: bench/robustness/lift-mass.yaml,
         randomize: bench/robustness/lift-mass-hardest.yaml}

``table`` writes the section between ``<!-- robustness -->`` and
``<!-- /robustness -->`` of bench/RESULTS.md: per sweep, one line per level and loop with the
successes, the Wilson 95 % interval, the mean steps, how many episodes a disturbance happened
in, and the failures by reason; and copies each sweep's plot beside RESULTS.md
(robustness-<name>.png). A sweep not run yet is listed as such.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

from bebop_dsl.errors import BebopError, read_text
from bebop_dsl.tuning.run_folder import RunFolder
from bebop_dsl.yamlfile import parse_settings

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
from reproduce import CHILDREN, finished  # noqa: E402  (the bench scripts are not a package)
from suite import replace_between  # noqa: E402

RESULTS = ROOT / "bench" / "RESULTS.md"
BEGIN, END = "<!-- robustness -->", "<!-- /robustness -->"
REASONS = ("fault", "livelock", "violated", "lost", "horizon", "tree failure", "unsolved")
DISTURBANCES = {"displace", "pull", "move_target", "push_arm"}


def load_sweeps(path: Path) -> dict:
    """The sweeps file, checked: a list of sweeps with a unique name, a run and a perturbation
    file. SystemExit with ``file:line:col: error: ...`` at the first problem."""
    text = read_text(str(path))
    try:
        data, keys = parse_settings(text, str(path))
    except BebopError as err:
        raise SystemExit(err.render()) from None
    root = yaml.compose(text, Loader=yaml.SafeLoader)  # checked above: no aliases, not too deep

    def fail(where: tuple[int, int], message: str):
        raise SystemExit(f"{path}:{where[0]}:{where[1]}: error: {message}")

    def at(node) -> tuple[int, int]:
        return node.start_mark.line + 1, node.start_mark.column + 1

    if not isinstance(data, dict) or not isinstance(data.get("sweeps"), list) or not data["sweeps"]:
        fail(keys.get("sweeps", (1, 1)), "expected a mapping with a non-empty list `sweeps`")
    episodes = data.get("episodes", 100)
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        fail(keys["episodes"], "`episodes` is a whole number ≥ 1")
    items = next(value for key, value in root.value if key.value == "sweeps").value
    names = set()
    for i, (sweep, node) in enumerate(zip(data["sweeps"], items)):
        where = at(node)
        if not isinstance(sweep, dict) or not {"name", "run", "perturb"} <= set(sweep):
            fail(where, f"sweep {i + 1} needs `name`, `run` and `perturb`")
        unknown = set(sweep) - {"name", "run", "perturb", "open_loop", "title", "randomize"}
        if unknown:
            fail(where, f"sweep {sweep['name']!r}: unknown key(s) {', '.join(sorted(map(str, unknown)))}")
        if sweep["name"] in names:
            fail(where, f"sweep name {sweep['name']!r} is used twice")
        names.add(sweep["name"])
        values = {key.value: value for key, value in node.value}
        for key in ("name", "run", "perturb", "title", "randomize"):
            if key in sweep and not isinstance(sweep[key], str):
                fail(at(values[key]), f"`{key}` is a text (a name or a path)")
        if "open_loop" in sweep and not isinstance(sweep["open_loop"], bool):
            fail(at(values["open_loop"]), "`open_loop` is true or false")
        if "randomize" in sweep and not (ROOT / sweep["randomize"]).is_file():
            fail(at(values["randomize"]), f"no perturbation file {sweep['randomize']!r} (paths are relative "
                                          "to the repository)")
    return {"episodes": episodes, "sweeps": data["sweeps"]}


def _play(command: list[str], log_path: Path) -> int:
    """Run one bebop command into its log; the status 130 (stopped) once the script is terminated."""
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w", encoding="utf-8") as log:
        code = CHILDREN.run(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    return 130 if code is None else code


def _sweep_command(sweeps: dict, sweep: dict, tree: Path, folder: Path) -> list[str]:
    command = [sys.executable, "-m", "bebop_dsl", "robustness", str(tree), "--perturb", str(ROOT / sweep["perturb"]),
               "--episodes", str(sweeps["episodes"]), "-o", str(folder)]
    if sweep.get("open_loop"):
        command.append("--open-loop")
    return command


def _randomized_tree(sweep: dict, run_folder: Path, folder: Path) -> tuple[Path | None, str]:
    """The final tree of the run tuned under the sweep's `randomize` file (tuned, or resumed,
    here first when it is not finished), or None and why not."""
    tuned = folder / "tuned"
    if finished(tuned, 0):  # any end but an interrupt is final; an interrupted run is resumed
        return tuned / "tuned.json", "tuned before"
    if (tuned / "journal.jsonl").exists():
        command = [sys.executable, "-m", "bebop_dsl", "tune", "--resume", str(tuned), "--quiet"]
    else:
        command = [sys.executable, "-m", "bebop_dsl", "tune", str(run_folder / "tree.json"),
                   "--config", str(run_folder / "config.yaml"), "--randomize", str(ROOT / sweep["randomize"]),
                   "--out", str(tuned), "--quiet"]
    code = _play(command, folder / "tune.log")
    if code != 0 or not (tuned / "tuned.json").exists():
        return None, f"tuning under {sweep['randomize']} exit {code}, see {folder / 'tune.log'}"
    return tuned / "tuned.json", "tuned"


def run(sweeps: dict, runs_root: Path, out: Path) -> int:
    failures = 0
    for sweep in sweeps["sweeps"]:
        if CHILDREN.stopping.is_set():
            print("stopped: finished sweeps and tuning evaluations are kept; run the same command to go on", flush=True)
            return 130
        folder = out / sweep["name"]
        randomized = folder / "randomized"
        done = (folder / "robustness.json").exists() and (
            "randomize" not in sweep or (randomized / "robustness.json").exists())
        if done:
            print(f"{sweep['name']:<28} skipped (done)", flush=True)
            continue
        run_folder = runs_root / sweep["run"]
        tree = run_folder / "tuned.json"
        if not tree.exists():
            print(f"{sweep['name']:<28} not run: {tree} does not exist (run its suite first)", flush=True)
            failures += 1
            continue
        if not (folder / "robustness.json").exists():
            code = _play(_sweep_command(sweeps, sweep, tree, folder), folder / "sweep.log")
            print(f"{sweep['name']:<28} exit {code}", flush=True)
            failures += code != 0
        if "randomize" in sweep and not (randomized / "robustness.json").exists():
            tuned, how = _randomized_tree(sweep, run_folder, folder)
            if tuned is None:
                print(f"{sweep['name']:<28} {how}", flush=True)
                failures += 1
                continue
            code = _play(_sweep_command(sweeps, sweep, tuned, randomized), randomized / "sweep.log")
            print(f"{sweep['name']:<28} randomized tree ({how}): exit {code}", flush=True)
            failures += code != 0
    return 1 if failures else 0


def _level(value: float) -> str:
    return f"{value:g}"


def sweep_table(document: dict, randomized: dict | None = None) -> list[str]:
    """One markdown line per level and loop of a robustness.json; with `randomized` (the sweep of
    the tree tuned under variation) a `tuned` column and its line under each nominal one."""
    trees = [("nominal", document)] + ([("randomized", randomized)] if randomized is not None else [])
    tuned = " tuned |" if randomized is not None else ""
    lines = ["| perturbation | level | loop |" + tuned + " success | 95 % interval | mean steps | disturbed | "
             + " | ".join(REASONS) + " |",
             "|---|---|---|" + ("---|" if tuned else "") + "---|---|---|---|" + "---|" * len(REASONS)]
    indexed = []
    for label, doc in trees:
        by_row: dict[tuple, list[dict]] = {}
        for episode in doc["episodes"]:
            by_row.setdefault((episode["perturbation"], episode["level"], episode["mode"]), []).append(episode)
        rows = {(row["perturbation"], row["level"], row["mode"]): row for row in doc["rows"]}
        indexed.append((label, rows, by_row))
    for first in document["rows"]:
        key = (first["perturbation"], first["level"], first["mode"])
        for label, rows, by_row in indexed:
            row = rows.get(key)
            if row is None:
                continue
            episodes = by_row.get(key, [])
            disturbed = (f"{sum(1 for e in episodes if e.get('disturbances'))}"
                         if row["kind"] in DISTURBANCES and not row["nominal"] else "")
            level = _level(row["level"]) + (" (nominal)" if row["nominal"] else "")
            lines.append(f"| {row['perturbation']} | {level} | {row['mode']} |" + (f" {label} |" if tuned else "")
                         + f" {row['successes']}/{row['episodes']} "
                         f"({row['success_rate']:.0%}) | {row['wilson_low']:.2f}–{row['wilson_high']:.2f} | "
                         f"{row['mean_steps']:.1f} | {disturbed} | "
                         + " | ".join(str(row["reasons"][r]) for r in REASONS) + " |")
    return lines


def _tuned_line(tuned: Path, randomize: str) -> str:
    """What the randomized tuning run came to, from its summary.json."""
    summary = RunFolder(tuned).read_summary()
    solved = "solved" if summary.solved else "not solved"
    return (f"Beside it, the same tree tuned from scratch under `{randomize}` (`bebop tune --randomize`, "
            f"the run's own settings and seeds): {solved} after {summary.training_steps:,} training steps.")


def table(sweeps: dict, out: Path, results: Path = RESULTS) -> str:
    """The robustness section of RESULTS.md, written between its markers; returned too."""
    results.parent.mkdir(parents=True, exist_ok=True)
    parts = []
    for sweep in sweeps["sweeps"]:
        path = out / sweep["name"] / "robustness.json"
        randomized_path = out / sweep["name"] / "randomized" / "robustness.json"
        title = sweep.get("title", sweep["name"])
        if not path.exists() or ("randomize" in sweep and not randomized_path.exists()):
            what = f"`{sweep['run']}`, `{sweep['perturb']}`" + (f", `{sweep['randomize']}`" if "randomize" in sweep else "")
            parts += [f"### {title}", "", f"Not run yet ({what}).", ""]
            continue
        document = json.loads(path.read_text(encoding="utf-8"))
        randomized = json.loads(randomized_path.read_text(encoding="utf-8")) if "randomize" in sweep else None
        seeds = document["seeds"]
        parts += [f"### {title}", "",
                  f"The final tree of `{sweep['run']}` (task `{document['task']}`, backend {document['backend']}), "
                  f"`{sweep['perturb']}`, {seeds['episodes']} seeds from {seeds['first']} per level"
                  + (", the open loop beside" if document["open_loop"] else "") + "."]
        if randomized is not None:
            parts.append(_tuned_line(out / sweep["name"] / "tuned", sweep["randomize"]))
        parts.append("")
        parts += sweep_table(document, randomized)
        plot = out / sweep["name"] / "robustness.png"
        if plot.exists():
            name = f"robustness-{sweep['name']}.png"
            shutil.copyfile(plot, results.parent / name)
            parts += ["", f"![{title}]({name})"]
        parts.append("")
    section = "\n".join(parts).rstrip()
    text = results.read_text(encoding="utf-8") if results.exists() else "# Results\n"
    results.write_text(replace_between(text, BEGIN, END, section), encoding="utf-8")
    return section


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    run_parser = commands.add_parser("run", help="play every sweep not played yet")
    run_parser.add_argument("sweeps", type=Path)
    run_parser.add_argument("--runs-root", type=Path, required=True, help="the folder of the suites' run folders")
    run_parser.add_argument("--out", type=Path, required=True, help="the folder of the sweeps' outputs")
    table_parser = commands.add_parser("table", help="write the robustness section of RESULTS.md")
    table_parser.add_argument("sweeps", type=Path)
    table_parser.add_argument("--out", type=Path, required=True)
    table_parser.add_argument("--results", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    try:
        sweeps = load_sweeps(args.sweeps)
    except SystemExit as err:
        print(err, file=sys.stderr)
        return 2
    if args.command == "run":
        with CHILDREN.stopped_on_sigterm():
            return run(sweeps, args.runs_root, args.out)
    print(table(sweeps, args.out, args.results))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Learning results: tasks × methods × repetitions of `bebop tune`.

Each repetition is an ordinary run folder, RUNS/<task>/<method>/rep<k>. Rerunning the same
command skips finished runs and resumes unfinished ones (`bebop tune --resume`), so the
benchmark survives crashes, Ctrl-C and machine restarts; a rerun with a larger --budget-steps
extends the runs that used up a smaller one. `--jobs N` runs N repetitions at
once (one simulator process each; use at most the number of cores).

    python bench/reproduce.py --tasks lift,pnp --methods bebop,trees-std --reps 3 --jobs 2
    python bench/summarize.py          # writes bench/RESULTS.md and bench/learning_curves.png

Each run gets `--seed <rep>`: under the tuner's defaults a repetition trains on its own seeds
(100000·(rep+1) ...), a solved claim is confirmed on fresh seeds, and the final tree is played on
the held-out seeds (docs/method.md). Run folders journaled before keep their own settings when
resumed. bench/suite.py runs whole suites from bench/suites/*.yaml the same way.

Tasks: the shipped goal files (tasks/<task>.goal on domains/manipulation.bdl: bounds only, success
and reward from the goals) and the paper's (`paper-<task>`: tasks/paper/<task>.goal on
domains/robosuite-paper.bdl, hand-found defaults, the environment's success test and reward).
The shipped ones: the eight benchmark scenes, four new kinds, five task changes for --reuse, and
other arms and scenes without an adapter (lift_ur5e, nut_square, pnp_milk, ...).

Methods: bebop (the paper's settings: design point 0 is the tree's defaults, then a 10·D uniform
design), bebop-scratch (bebop tune's own settings on a goal file that sets no default or prior:
the search starts from the domain's generic defaults only; refused for a goal file that sets one),
bebop-scratch-paired (bebop-scratch with --evaluation adaptive-paired: a set compared with the
best set seed by seed), bebop-scratch-race (bebop-scratch with --evaluation adaptive-race: a set
stops once it failed more training episodes than a solution may), bebop-mixed-race (that, with a
uniform point between each two of the coordinate screen's), bebop-random-design (bebop-scratch with the paper's uniform design: the ablation of the
coordinate design), bebop-uniform (an all-uniform initial design), bebop-cascaded, trees-std (plain across-tree uncertainty), random (random search with
the same evaluation strategy), and the reward ablation uniform-env-reward / uniform-goal-reward
(a uniform design, trained on the environment's reward or the goal reward); the search variants
bebop-prior (a πBO prior at the tree's defaults), bebop-small (a 10-point initial design),
bebop-prior-small (both) and bebop-coordinate (a one-parameter-at-a-time design around the
defaults); and the peers optuna-tpe, smac and cmaes (`pip install -e ".[peers]"`), and random search and
the peers with bebop-scratch-race's evaluation (optuna-tpe-race, smac-race, cmaes-race, random-race),
each through the same tuner, evaluation, seeds and budget; parallel evaluation
bebop-scratch-pe2/-pe4 (--parallel-evals N), bebop-scratch-w2/-w4 (N episode workers) and
bebop-scratch-ray-pe2/-pe4 (parallel evaluation on Ray actors), and the same six on a task file with
defaults (the paper's tasks) as bebop-coordinate-pe2, ..., -ray-pe4.
"""
from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

from bebop_dsl.tuning.run_folder import RunFolder

ROOT = Path(__file__).resolve().parent.parent
METHODS = {
    "bebop": ["--design", "random"],  # the paper's settings: a 10·D uniform design after the defaults
    "bebop-scratch": [],  # bebop tune's own settings (a coordinate design), on a goal file without priors
    "bebop-scratch-paired": ["--evaluation", "adaptive-paired"],  # the same, sets compared with the best seed by seed
    "bebop-scratch-race": ["--evaluation", "adaptive-race"],  # the same, a set stops once it cannot be a solution
    "bebop-mixed-race": ["--design", "mixed", "--evaluation", "adaptive-race"],  # and a uniform point between screen points
    "bebop-random-design": ["--design", "random"],  # bebop-scratch with the paper's design: the ablation
    "bebop-cascaded": ["--cascaded", "--design", "random"],
    "trees-std": ["--uncertainty", "trees", "--design", "random"],
    "random": ["--search", "random"],
    # bebop with an all-uniform initial design (the design before the defaults joined it):
    # what the search finds without the task file's defaults.
    "bebop-uniform": ["--design-start", "random", "--design", "random"],
    # the search variants (each an ablation of bebop-scratch on the same seeds)
    "bebop-prior": ["--prior", "defaults", "--design", "random"],
    "bebop-prior-small": ["--prior", "defaults", "--n-initial", "10", "--design", "random"],
    "bebop-small": ["--n-initial", "10", "--design", "random"],
    "bebop-coordinate": ["--design", "coordinate"],
    "bebop-reuse": [],  # bebop-scratch on a tree compiled with --reuse (see --reuse)
    # parallel evaluation: N parameter sets at once vs N episode workers, with bebop-scratch's search
    # and with bebop-coordinate's (the same search on a task file with defaults, e.g. the paper's)
    **{f"{base}-{kind}{n}": [*flags, *extra, str(n)]
       for base, flags in (("bebop-scratch", []), ("bebop-coordinate", ["--design", "coordinate"]))
       for kind, extra in (("pe", ["--parallel-evals"]), ("w", ["--workers"]),
                           ("ray-pe", ["--executor", "ray", "--parallel-evals"]))
       for n in (2, 4)},
    # peers through the same tuner (pip install -e ".[peers]")
    "optuna-tpe": ["--search", "optuna-tpe"],
    "smac": ["--search", "smac"],
    "cmaes": ["--search", "cmaes"],
    # the peers with the race evaluation (bebop-scratch-race's rule): what the rule gives any search
    **{f"{search}-race": ["--search", search, "--evaluation", "adaptive-race"]
       for search in ("optuna-tpe", "smac", "cmaes", "random")},
    "uniform-env-reward": ["--design-start", "random", "--design", "random", "--reward", "env"],
    "uniform-goal-reward": ["--design-start", "random", "--design", "random", "--reward", "goal"],
}
BENCHMARK = ["lift", "pnp", "stack", "nut", "door", "cleanup", "peg", "wipe"]
NEW_KINDS = ["lift_off_centre", "place_elsewhere", "stack_reversed", "lift_then_place"]
CHANGED = ["door_wide", "cleanup_moved", "nut_table_left", "nut_table_far", "nut_table_high"]  # task changes for --reuse
# other arms and scenes without an adapter of their own (the generic adapter)
SCENES = ["lift_ur5e", "lift_iiwa", "lift_kinova3", "lift_sawyer", "nut_square", "nut_ur5e", "nut_iiwa", "nut_kinova3", "pnp_milk", "pnp_bread",
          "pnp_cereal", "pnp_four"]
TASKS = BENCHMARK + NEW_KINDS + CHANGED + SCENES + [f"paper-{task}" for task in BENCHMARK]


def sources(task: str) -> tuple[Path, Path]:
    """The domain and goal file of a task name."""
    if task.startswith("paper-"):
        return ROOT / "domains/robosuite-paper.bdl", ROOT / "tasks/paper" / f"{task[6:]}.goal"
    return ROOT / "domains/manipulation.bdl", ROOT / "tasks" / f"{task}.goal"


def sets_priors(goal: Path) -> list[str]:
    """The overrides of a goal file that set a default, a std or a fixed value: prior knowledge."""
    from bebop_dsl.compiler.parse import parse_task

    task = parse_task(goal.read_text(encoding="utf-8"), str(goal))
    return [f"{goal}:{o.pos.line}: override {o.target}.{o.param}" for o in task.overrides
            if o.default is not None or o.std is not None or o.fixed is not None]


def bebop(*args: str) -> list[str]:
    return [sys.executable, "-m", "bebop_dsl", *args]


def compile_tree(task: str, trees_dir: Path, reuse: str | None = None) -> Path:
    """The task's tree; with `reuse`, carrying that tuned tree's values (bebop compile --reuse)."""
    out = trees_dir / (f"{task}-reuse.json" if reuse else f"{task}.json")
    trees_dir.mkdir(parents=True, exist_ok=True)
    domain, goal = sources(task)
    extra = ["--reuse", str(reuse)] if reuse else []
    subprocess.run(bebop("compile", str(domain), str(goal), "-o", str(out), *extra), check=True, cwd=ROOT)
    return out


def finished(run_dir: Path, budget_steps: int) -> bool:
    """Done, unless interrupted or stopped by a smaller step budget than this command's (a
    rerun with a larger --budget-steps extends such runs: `bebop tune --resume`)."""
    summary = RunFolder(run_dir).read_summary()
    if summary is None:
        return False
    stopped = summary.stopped or ""
    if stopped == "interrupted":
        return False
    if stopped.startswith("step budget"):
        return summary.training_steps >= budget_steps
    return True


INTERRUPTED = 130  # bebop tune's exit status after Ctrl-C


class Children:
    """The bebop processes a bench script runs, stopped with it.

    SIGTERM to the script (``kill PID``) is passed on to each running child, on which bebop tune
    stops as on Ctrl-C, its finished evaluations kept; killed alone, the script would leave its
    children going on, holding their run folders' locks against the next run of the script.
    Ctrl-C needs none of this: the terminal sends it to every process of the job.
    """

    def __init__(self):
        self.stopping = threading.Event()
        self._running: set[subprocess.Popen] = set()
        self._lock = threading.Lock()

    def run(self, command: list[str], **popen) -> int | None:
        """Run ``command`` to its end and return its exit status; None when stopping already."""
        with self._lock:
            if self.stopping.is_set():
                return None
            child = subprocess.Popen(command, **popen)
            self._running.add(child)
        try:
            return child.wait()
        finally:
            with self._lock:
                self._running.discard(child)

    def stop(self) -> None:
        """Start nothing more (a child was interrupted, or Ctrl-C): the running ones go on."""
        self.stopping.set()

    def terminate(self) -> None:
        """Start nothing more, and send SIGTERM to every running child."""
        self.stop()
        with self._lock:
            for child in self._running:
                if child.poll() is None:
                    child.terminate()

    @contextmanager
    def stopped_on_sigterm(self):
        """Within the block, SIGTERM to this process calls `terminate` (main thread only)."""
        previous = signal.signal(signal.SIGTERM, lambda *_: self.terminate())
        try:
            yield self
        finally:
            signal.signal(signal.SIGTERM, previous)


CHILDREN = Children()


def run_one(task: str, method: str, rep: int, tree: Path, args) -> tuple[str, int, float]:
    run_dir = Path(args.runs) / task / method / f"rep{rep}"
    name = f"{task}/{method}/rep{rep}"
    if finished(run_dir, args.budget_steps):
        return name, 0, 0.0
    log = run_dir.parent / f"rep{rep}.log"
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    budget = ["--budget-steps", str(args.budget_steps), "--stop-success", str(args.stop_success)]
    if RunFolder(run_dir).has_journal():
        command = bebop("tune", "--resume", str(run_dir), *budget, "--quiet")
    else:
        command = bebop("tune", str(tree), "--out", str(run_dir), "--seed", str(rep), *budget, *METHODS[method], "--quiet")
    if CHILDREN.stopping.is_set():  # an earlier run was interrupted: start no more
        return name, INTERRUPTED, 0.0
    start = time.monotonic()
    with open(log, "a", encoding="utf-8") as f:
        code = CHILDREN.run(command, cwd=ROOT, stdout=f, stderr=subprocess.STDOUT)
    if code is None:
        return name, INTERRUPTED, 0.0
    if code == INTERRUPTED:
        CHILDREN.stop()
    return name, code, time.monotonic() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", default="lift,pnp,stack,nut,door", help="comma-separated, in run order")
    parser.add_argument("--methods", default="bebop,trees-std", help=f"comma-separated from {', '.join(METHODS)}")
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--budget-steps", type=int, default=100_000)
    parser.add_argument("--stop-success", type=float, default=0.95,
                        help="stop a run once solved (the paper's figure is steps to 95 %%)")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--runs", default=str(ROOT / "runs/bench"))
    parser.add_argument("--reuse", metavar="TUNED_JSON",
                        help="compile the tasks with bebop compile --reuse TUNED_JSON; the runs go to method bebop-reuse")
    args = parser.parse_args()
    tasks = [t for t in args.tasks.split(",") if t]
    methods = [m for m in args.methods.split(",") if m]
    for item in tasks:
        if item not in TASKS:
            parser.error(f"unknown task {item!r} (known: {', '.join(TASKS)})")
    for item in methods:
        if item not in METHODS:
            parser.error(f"unknown method {item!r} (known: {', '.join(METHODS)})")
    if any(m.startswith("bebop-scratch") for m in methods):
        for task in tasks:
            priors = sets_priors(sources(task)[1])
            if task.startswith("paper-") or priors:
                parser.error(f"bebop-scratch reads no task-file default or prior, but {task} has: "
                             + ("; ".join(priors) or "the paper's hand-found defaults"))
    if args.reuse:
        methods = ["bebop-reuse"]
    trees = {task: compile_tree(task, Path(args.runs) / "trees", args.reuse) for task in tasks}
    # repetition-major order: every method gets its first repetition before any gets a third
    work = [(task, method, rep) for task in tasks for rep in range(args.reps) for method in methods]
    failures, interrupted = 0, False
    try:
        with CHILDREN.stopped_on_sigterm(), ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
            for name, code, seconds in pool.map(lambda w: run_one(*w, trees[w[0]], args), work):
                if seconds == 0.0:
                    status = "skipped (finished)" if code == 0 else "not started"
                else:
                    status = "ok" if code == 0 else f"exit {code}, see {Path(args.runs) / name}.log"
                failures += code != 0
                interrupted |= code == INTERRUPTED
                print(f"{name:<32} {status:<20} {seconds:8.0f} s", flush=True)
    except KeyboardInterrupt:
        interrupted = True
    if interrupted:  # the tuners saved their journals; the same command resumes them
        print("interrupted: finished evaluations are kept; run the same command again to resume", flush=True)
        return INTERRUPTED
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark suites as data: one YAML file per suite in bench/suites/, run and tabulated.

    python bench/suite.py check bench/suites/*.yaml
    python bench/suite.py run bench/suites/seven.yaml --runs runs/seven --jobs 2
    python bench/suite.py table bench/suites/seven.yaml --runs runs/seven
    python bench/suite.py headline bench/suites/seven.yaml bench/suites/metaworld.yaml --runs-root runs

A suite names its tasks (bench/reproduce.py's task names, goal files, or compiled trees), its
methods (bench/reproduce.py's), the repetitions, the step budget, the protocol and the seeds
scheme (docs/method.md, "Seeds, validation, confirmation and held-out"):

    name: seven                        # the table goes between <!-- suite:seven --> and <!-- /suite:seven -->
    title: The seven robosuite benchmark scenes from scratch
    tasks: [lift, pnp, tasks/metaworld/reach.goal, {goal: my.goal, domain: my.bdl, name: mine}, {tree: t.json, name: t}]
    methods: [bebop-scratch, optuna-tpe]
    repetitions: 3
    budget_steps: 100000
    stop_success: 0.95
    protocol: confirmed                # confirmed | paper
    seeds: per-repetition              # per-repetition (repetition r: optimizer seed r, training seeds
                                       # 100000·(r+1) ...) | paper (training seeds 100 ... in every repetition)
    confirmation_episodes: 100
    heldout_episodes: 100
    jobs: 2                            # runs side by side (one simulator each); --jobs overrides

The file is read with yaml.safe_load's loader and checked before anything runs: every problem
is reported as file:line:col.

``run`` runs each repetition into RUNS/<task>/<method>/rep<r>, an ordinary run folder, in
repetition-major order. Rerunning the same command skips finished runs (playing the held-out
set of one that lacks it) and resumes unfinished ones (``bebop tune --resume``); Ctrl-C stops
them cleanly and the same command goes on. The commit each run was started or resumed on is
appended to RUNS/<task>/<method>/rep<r>.commits.

``table`` reads the run folders and writes the suite's section of bench/RESULTS.md between its
markers (replacing what was there: running it twice changes nothing), with the commits the
runs ran on, and two figures beside RESULTS.md: suite-NAME-curves.png (validation success of
the best tree against training steps, per task) and suite-NAME-profiles.png (performance
profiles). Per row: the protocol, the repetitions and their training seeds, steps to 95 % (to a
confirmed 95 % under the confirmed protocol; an unsolved run counted at its budget, so the mean
is a lower bound, marked ≥), per run, and the held-out success of each run's final tree with
its Wilson 95 % lower bound. A run with a journal and no finished summary is shown as stopped
and left out of the figures. Across tasks, per method: the interquartile mean (IQM) of the
steps and of the held-out success over every finished run, with a 95 % confidence interval
from a stratified bootstrap (runs resampled within each task, BOOTSTRAP_SAMPLES times, seeded).
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml
from scipy.stats import trim_mean

from bebop_dsl.errors import BebopError, Diagnostic, read_text
from bebop_dsl.bounds import wilson
from bebop_dsl.tuning.evaluation import PAPER_TRAIN_SEED, training_seed
from bebop_dsl.tuning.run_folder import RunFolder, SuccessRate

ROOT = Path(__file__).resolve().parent.parent
SUITES = ROOT / "bench" / "suites"
BOOTSTRAP_SAMPLES = 2000
BOOTSTRAP_SEED = 0
INTERRUPTED = 130  # bebop tune's exit status after Ctrl-C


def _reproduce():
    spec = importlib.util.spec_from_file_location("reproduce", ROOT / "bench" / "reproduce.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


reproduce = _reproduce()


# --- the suite file ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Task:
    """One task of a suite: its name (the run folders' directory) and what to tune, a goal file
    on a domain or a compiled tree."""

    name: str
    goal: Path | None = None
    domain: Path | None = None
    tree: Path | None = None


@dataclass(frozen=True)
class Suite:
    name: str
    tasks: tuple[Task, ...]
    methods: tuple[str, ...]
    path: Path
    title: str = ""
    note: str = ""
    repetitions: int = 3
    budget_steps: int = 100_000
    stop_success: float = 0.95
    protocol: str = "confirmed"
    seeds: str = "per-repetition"
    confirmation_episodes: int = 100
    heldout_episodes: int = 100
    jobs: int = 1
    reference: str = ""  # a JSON file of the suite's own controllers or published figures, per task


_SCALARS = {  # key: (type, check, what it must be)
    "name": (str, lambda v: re.fullmatch(r"[a-z0-9][a-z0-9_-]*", v), "a name of lowercase letters, digits, - and _"),
    "title": (str, None, "a string"),
    "note": (str, None, "a string"),
    "repetitions": (int, lambda v: v >= 1, "an integer ≥ 1"),
    "budget_steps": (int, lambda v: v >= 1, "an integer ≥ 1"),
    "stop_success": (float, lambda v: 0 <= v <= 1, "a number from 0 to 1"),
    "protocol": (str, lambda v: v in ("confirmed", "paper"), "confirmed or paper"),
    "seeds": (str, lambda v: v in ("per-repetition", "paper"), "per-repetition or paper"),
    "confirmation_episodes": (int, lambda v: v >= 1, "an integer ≥ 1"),
    "heldout_episodes": (int, lambda v: v >= 1, "an integer ≥ 1"),
    "jobs": (int, lambda v: v >= 1, "an integer ≥ 1"),
    "reference": (str, None, "the path of a reference JSON file (bench/experts.py writes one)"),
}
_LISTS = ("tasks", "methods")
_TASK_KEYS = ("goal", "domain", "tree", "name")
DEFAULT_DOMAIN = "domains/manipulation.bdl"


class _Problems:
    def __init__(self, path: str):
        self.path, self.found = path, []

    def add(self, node: yaml.Node | None, message: str) -> None:
        mark = node.start_mark if node is not None else None
        self.found.append(Diagnostic(self.path, mark.line + 1 if mark else None, mark.column + 1 if mark else None,
                                     message))


def _construct(node: yaml.Node) -> Any:
    """A node's value as yaml.safe_load gives it."""
    loader = yaml.SafeLoader("")
    try:
        return loader.construct_object(node, deep=True)
    finally:
        loader.dispose()


def _mapping(node: yaml.Node, problems: _Problems, what: str) -> dict[str, tuple[yaml.Node, yaml.Node]] | None:
    """A mapping node's entries by key (key node, value node); duplicates and non-string keys are problems."""
    if not isinstance(node, yaml.MappingNode):
        problems.add(node, f"{what} is a mapping of keys to values")
        return None
    entries: dict[str, tuple[yaml.Node, yaml.Node]] = {}
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode) or not isinstance(_construct(key), str):
            problems.add(key, f"a key of {what} is not a name")
        elif key.value in entries:
            problems.add(key, f"{key.value} is set twice (first on line {entries[key.value][0].start_mark.line + 1})")
        else:
            entries[key.value] = (key, value)
    return entries


def _is(value: Any, kind: type) -> bool:
    if isinstance(value, bool):
        return kind is bool
    return isinstance(value, (int, float)) if kind is float else isinstance(value, kind)


def _relative(path: Path) -> Path:
    try:
        return path.resolve().relative_to(ROOT)
    except ValueError:
        return path


def _task(node: yaml.Node, problems: _Problems) -> Task | None:
    """One entry of ``tasks``: a bench/reproduce.py task name, a goal file, or a mapping."""
    if isinstance(node, yaml.ScalarNode) and isinstance(_construct(node), str):
        text = _construct(node)
        if text.endswith(".goal") or "/" in text:
            entries = {"goal": (node, node)}
        elif text in reproduce.TASKS:
            domain, goal = reproduce.sources(text)
            return Task(text, goal=goal, domain=domain)
        else:
            problems.add(node, f"unknown task {text!r}: a task name of bench/reproduce.py "
                               f"({', '.join(reproduce.TASKS)}), a goal file or a mapping")
            return None
    else:
        entries = _mapping(node, problems, "a task")
        if entries is None:
            return None
    values: dict[str, tuple[yaml.Node, str]] = {}
    before = len(problems.found)
    for key, (key_node, value_node) in entries.items():
        value = _construct(value_node) if isinstance(value_node, yaml.ScalarNode) else None
        if key not in _TASK_KEYS:
            problems.add(key_node, f"unknown key {key!r} of a task (known: {', '.join(_TASK_KEYS)})")
        elif not isinstance(value, str) or not value:
            problems.add(value_node, f"a task's {key} is a string")
        else:
            values[key] = (value_node, value)
    if len(problems.found) > before:
        return None
    if ("goal" in values) == ("tree" in values):
        problems.add(node, "a task names a goal file (goal:) or a compiled tree (tree:), one of them")
        return None
    paths: dict[str, Path] = {}
    for key in ("goal", "domain", "tree"):
        if key in values:
            where, text = values[key]
            path = Path(text) if Path(text).is_absolute() else ROOT / text
            if not path.is_file():
                problems.add(where, f"no such file: {text}")
                return None
            paths[key] = path
    if "goal" in paths:
        paths.setdefault("domain", ROOT / DEFAULT_DOMAIN)
    source = paths.get("goal") or paths["tree"]
    name = values["name"][1] if "name" in values else _task_name(source)
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        problems.add(values.get("name", (node,))[0], f"task name {name!r} is not a folder name (letters, digits, . - _)")
        return None
    return Task(name, goal=paths.get("goal"), domain=paths.get("domain"), tree=paths.get("tree"))


def _task_name(path: Path) -> str:
    """tasks/lift.goal → lift; tasks/metaworld/reach.goal → metaworld-reach."""
    parent = path.parent.name
    return path.stem if parent in ("tasks", "") else f"{parent}-{path.stem}"


def _carries_priors(tree: Path) -> bool:
    """Whether a compiled tree has parameters with priors (values ``compile --reuse`` carried)."""
    import json

    try:
        data = json.loads(tree.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False  # bebop tune reports a tree it cannot read, at its place
    parameters = data.get("parameters") if isinstance(data, dict) else None
    return any(isinstance(p, dict) and p.get("prior") for p in parameters or [])


def load_suite(path: str | Path) -> Suite:
    """Read and check a suite file; BebopError with every problem at its line and column."""
    path = Path(path)
    text = read_text(str(path))
    problems = _Problems(str(path))
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise BebopError([Diagnostic(str(path), mark.line + 1 if mark else None, mark.column + 1 if mark else None,
                                     f"invalid YAML: {getattr(exc, 'problem', None) or exc}")]) from None
    if root is None:
        raise BebopError([Diagnostic(str(path), 1, 1, "an empty suite: it needs name, tasks and methods")])
    entries = _mapping(root, problems, "a suite")
    if entries is None:
        raise BebopError(problems.found)
    values: dict[str, Any] = {}
    for key, (key_node, value_node) in entries.items():
        if key in _SCALARS:
            kind, check, what = _SCALARS[key]
            value = _construct(value_node) if isinstance(value_node, yaml.ScalarNode) else None
            if not _is(value, kind) or (check is not None and not check(value)):
                problems.add(value_node, f"{key} is {what}")
            else:
                values[key] = float(value) if kind is float else value
        elif key in _LISTS:
            if not isinstance(value_node, yaml.SequenceNode) or not value_node.value:
                problems.add(value_node, f"{key} is a list with at least one entry")
            else:
                values[key] = value_node
        else:
            known = ", ".join([*_SCALARS, *_LISTS])
            problems.add(key_node, f"unknown key {key!r} (known: {known})")
    for required in ("name", "tasks", "methods"):
        if required not in entries:
            problems.add(root, f"a suite needs {required}")
    tasks, methods = [], []
    if "tasks" in values:
        seen: dict[str, yaml.Node] = {}
        for item in values["tasks"].value:
            task = _task(item, problems)
            if task is None:
                continue
            if task.name in seen:
                problems.add(item, f"task {task.name} is listed twice (first on line {seen[task.name].start_mark.line + 1})")
                continue
            seen[task.name] = item
            tasks.append((task, item))
    if "methods" in values:
        for item in values["methods"].value:
            method = _construct(item) if isinstance(item, yaml.ScalarNode) else None
            if not isinstance(method, str) or method not in reproduce.METHODS:
                problems.add(item, f"unknown method {method!r} (known: {', '.join(reproduce.METHODS)})")
            elif method in methods:
                problems.add(item, f"method {method} is listed twice")
            else:
                methods.append(method)
    if any(m.startswith("bebop-scratch") for m in methods):
        for task, item in tasks:  # bebop-scratch reads no task-file default or prior (bench/reproduce.py)
            if task.goal is not None:
                priors = reproduce.sets_priors(task.goal)
                if priors or "/paper/" in str(task.goal):
                    problems.add(item, f"bebop-scratch reads no task-file default or prior, but {task.name} has: "
                                       + ("; ".join(priors) or "the paper's hand-found defaults"))
            elif _carries_priors(task.tree):
                problems.add(item, f"bebop-scratch reads no prior, but {task.name}'s tree carries some "
                                   "(compile --reuse): use method bebop-reuse")
    if problems.found:
        raise BebopError(sorted(problems.found, key=lambda d: (d.line or 0, d.col or 0)))
    settings = {k: v for k, v in values.items() if k in _SCALARS}
    return Suite(tasks=tuple(t for t, _ in tasks), methods=tuple(methods), path=path, **settings)


# --- running ---------------------------------------------------------------------------------------

def run_dir(runs: Path, task: str, method: str, rep: int) -> Path:
    return runs / task / method / f"rep{rep}"


def code_commit() -> str:
    """The commit the code here is at, marked when the package, domains or tasks differ from it."""
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                check=True).stdout.strip()
        changed = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", "bebop_dsl", "domains", "tasks"],
                                 cwd=ROOT).returncode != 0
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+changes" if changed else "")


def tune_settings(suite: Suite, rep: int) -> list[str]:
    """The bebop tune flags of a new run of repetition ``rep``."""
    flags = ["--seed", str(rep), "--budget-steps", str(suite.budget_steps), "--stop-success", str(suite.stop_success),
             "--protocol", suite.protocol, "--confirmation-episodes", str(suite.confirmation_episodes),
             "--heldout-episodes", str(suite.heldout_episodes)]
    if suite.seeds == "paper":
        flags += ["--train-seed", str(PAPER_TRAIN_SEED)]
    return flags


def finished(folder: Path, suite: Suite) -> bool:
    return reproduce.finished(folder, suite.budget_steps)


class _Runner:
    def __init__(self, suite: Suite, runs: Path, commit: str):
        self.suite, self.runs, self.commit = suite, runs, commit
        self.trees: dict[str, Path] = {}
        self.children = reproduce.Children()  # its stopping is the runner's: no new run starts

    def tree(self, task: Task) -> Path | None:
        """The task's tree (compiled into RUNS/trees/); None when it does not compile (the
        compiler's messages are printed)."""
        if task.tree is not None:
            return task.tree
        out = self.runs / "trees" / f"{task.name}.json"
        out.parent.mkdir(parents=True, exist_ok=True)
        done = subprocess.run(reproduce.bebop("compile", str(task.domain), str(task.goal), "-o", str(out)), cwd=ROOT)
        return out if done.returncode == 0 else None

    def one(self, task: Task, method: str, rep: int) -> tuple[str, str]:
        folder = run_dir(self.runs, task.name, method, rep)
        name = f"{task.name}/{method}/rep{rep}"
        run = RunFolder(folder)
        if finished(folder, self.suite):
            if run.heldout_file.exists() or self.children.stopping.is_set():
                return name, "skipped (finished)"
            command = reproduce.bebop("evaluate", str(folder), "--episodes", str(self.suite.heldout_episodes))
            status = "finished; held-out set played"
        elif run.has_journal():
            command = reproduce.bebop("tune", "--resume", str(folder), "--budget-steps", str(self.suite.budget_steps),
                                      "--stop-success", str(self.suite.stop_success), "--quiet")
            status = "resumed"
        elif self.trees[task.name] is None:
            return name, f"exit 2, not started: {task.name} did not compile"
        else:
            command = reproduce.bebop("tune", str(self.trees[task.name]), "--out", str(folder),
                                      *tune_settings(self.suite, rep), *reproduce.METHODS[method], "--quiet")
            status = "started"
        if self.children.stopping.is_set():  # an earlier run was interrupted: start no more
            return name, "not started"
        folder.parent.mkdir(parents=True, exist_ok=True)
        with open(folder.parent / f"rep{rep}.commits", "a", encoding="utf-8") as f:
            f.write(f"{self.commit}\n")
        start = time.monotonic()
        with open(folder.parent / f"rep{rep}.log", "a", encoding="utf-8") as log:
            code = self.children.run(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
        if code is None:  # the runner was terminated meanwhile
            return name, "not started"
        seconds = time.monotonic() - start
        if code == INTERRUPTED:
            self.children.stop()
            return name, f"stopped after {seconds:.0f} s; run the same command to resume it"
        if code != 0:
            return name, f"exit {code}, see {folder.parent / f'rep{rep}.log'}"
        return name, f"{status}, {seconds:.0f} s"


def run_suite(suite: Suite, runs: Path, jobs: int | None = None) -> int:
    """Run (or go on with) every run of the suite; 0 when all finished, 130 when stopped."""
    runner = _Runner(suite, runs, code_commit())
    runner.trees = {task.name: runner.tree(task) for task in suite.tasks}
    work = [(task, method, rep) for task in suite.tasks for rep in range(suite.repetitions) for method in suite.methods]
    failures = 0
    try:
        with runner.children.stopped_on_sigterm(), ThreadPoolExecutor(max_workers=max(jobs or suite.jobs, 1)) as pool:
            for name, status in pool.map(lambda w: runner.one(*w), work):
                failures += status.startswith("exit")
                print(f"{name:<40} {status}", flush=True)
    except KeyboardInterrupt:
        runner.children.stop()
    if runner.children.stopping.is_set():
        print("stopped: finished evaluations are kept; run the same command again to resume", flush=True)
        return INTERRUPTED
    return 1 if failures else 0


# --- reading the runs ------------------------------------------------------------------------------

@dataclass
class RunResult:
    """What the table reads of one repetition's run folder."""

    rep: int
    state: str  # "finished" | "stopped" | "missing"
    train_seed: int | None = None
    protocol: str | None = None
    budget: int | None = None
    steps: int | None = None  # training steps used
    solved_at: int | None = None  # steps to 95 % by the run's protocol
    paper_solved_at: int | None = None  # by the paper's rule (the 20 validation seeds)
    heldout: SuccessRate | None = None
    curve: list[dict[str, Any]] = field(default_factory=list)
    commits: tuple[str, ...] = ()
    validation_success: float | None = None  # the final tree on the validation seeds
    validation_steps: float | None = None    # its mean episode length there
    wall_seconds: float | None = None        # the run's wall time, its held-out episodes left out
    confirmed: SuccessRate | None = None     # the solved tree on the confirmation seeds

    @property
    def steps_score(self) -> float | None:
        """Steps to 95 %, an unsolved finished run counted at its budget (a lower bound)."""
        if self.state != "finished":
            return None
        if self.solved_at is not None:
            return float(self.solved_at)
        return float(self.budget if self.budget is not None else self.steps)


def read_run(folder: Path, rep: int) -> RunResult:
    run = RunFolder(folder)
    header = run.read_header() if run.has_journal() else None
    if header is None:
        return RunResult(rep, "missing")
    config = run.read_config_file() or header.config
    settings = dict(header.config)
    protocol = settings.get("protocol", "paper")
    train = training_seed(settings["train_seed"] if "train_seed" in settings else PAPER_TRAIN_SEED,
                          int(settings.get("seed", 0)))
    commits_file = folder.parent / f"{folder.name}.commits"
    commits = tuple(dict.fromkeys(commits_file.read_text(encoding="utf-8").split())) if commits_file.exists() else ()
    summary = run.read_summary()
    state = "finished" if summary is not None and summary.stopped not in (None, "interrupted") else "stopped"
    heldout = summary.heldout if summary is not None else None
    if heldout is None and run.heldout_file.exists():
        heldout = run.read_heldout().rate()
    if summary is None:
        steps = run.read_journal().evaluations[-1].cum_steps if run.read_journal().evaluations else 0
        return RunResult(rep, state, train, protocol, config.get("budget_steps"), steps, commits=commits,
                         curve=run.read_curve())
    solved_at = summary.steps_to_confirmed if protocol == "confirmed" else summary.steps_to_95
    best = summary.best_validation
    steps = None if best is None or not best.seeds else float(np.mean([s.steps for s in best.seeds]))
    return RunResult(rep, state, train, protocol, config.get("budget_steps"), summary.training_steps, solved_at,
                     summary.steps_to_95, heldout, run.read_curve(), commits,
                     None if best is None else best.success_rate, steps, summary.wall_seconds,
                     summary.confirmed.confirmation if summary.confirmed is not None else None)


def read_suite_runs(suite: Suite, runs: Path) -> dict[tuple[str, str], list[RunResult]]:
    return {(task.name, method): [read_run(run_dir(runs, task.name, method, rep), rep)
                                  for rep in range(suite.repetitions)]
            for task in suite.tasks for method in suite.methods}


# --- statistics ------------------------------------------------------------------------------------

def iqm(scores: Sequence[float] | np.ndarray, axis: int | None = None) -> float | np.ndarray:
    """The interquartile mean: the mean of the middle half (25 % trimmed from each end, as
    scipy.stats.trim_mean and rliable count it); along ``axis`` of an array of resamples."""
    result = trim_mean(np.asarray(scores, dtype=float), 0.25, axis=axis)
    return float(result) if axis is None else result


def stratified_bootstrap(by_task: Sequence[Sequence[float]], statistic=iqm, samples: int = BOOTSTRAP_SAMPLES,
                         seed: int = BOOTSTRAP_SEED) -> np.ndarray:
    """The statistic of ``samples`` resamples of the runs, each drawing as many runs as a task
    has, with replacement, from that task's runs alone (so every resample keeps each task's
    weight). ``statistic(array, axis=1)`` gives one value per row of resamples."""
    rng = np.random.default_rng(seed)
    tasks = [np.asarray(t, dtype=float) for t in by_task if len(t)]
    drawn = np.concatenate([t[rng.integers(0, len(t), (samples, len(t)))] for t in tasks], axis=1)
    return np.asarray(statistic(drawn, axis=1), dtype=float)


def interval(by_task: Sequence[Sequence[float]], statistic=iqm, confidence: float = 0.95,
             samples: int = BOOTSTRAP_SAMPLES, seed: int = BOOTSTRAP_SEED) -> tuple[float, float, float]:
    """(point, low, high): the statistic of all runs and its percentile bootstrap interval."""
    pooled = np.concatenate([np.asarray(t, dtype=float) for t in by_task if len(t)])
    replicates = stratified_bootstrap(by_task, statistic, samples, seed)
    tail = (1.0 - confidence) / 2.0 * 100.0
    low, high = np.percentile(replicates, [tail, 100.0 - tail])
    return statistic(pooled), float(low), float(high)


def profile(by_task: Sequence[Sequence[float]], taus: Sequence[float]) -> np.ndarray:
    """The performance profile: for each τ, the fraction of runs with a score ≥ τ (each task
    weighted alike: the mean over tasks of the fraction of its runs)."""
    taus = np.asarray(taus, dtype=float)
    tasks = [np.asarray(t, dtype=float) for t in by_task if len(t)]
    return np.mean([(t[None, :] >= taus[:, None]).mean(axis=1) for t in tasks], axis=0)


# --- the table -------------------------------------------------------------------------------------

def _percent(x: float) -> str:
    return f"{x * 100:.0f} %"


def _bound(rate: SuccessRate) -> str:
    return f"{_percent(rate.rate)} (≥ {math.floor(rate.low * 100 + 1e-9):.0f} %)"


def _steps(value: float | None) -> str:
    return "—" if value is None else f"{value:,.0f}"


def _per_run(result: RunResult) -> str:
    if result.state == "missing":
        return "—"
    if result.state == "stopped":
        return f"stopped at {result.steps:,}"
    if result.solved_at is not None:
        return f"{result.solved_at:,}"
    return f"≥ {result.steps_score:,.0f}"


def _seeds(results: list[RunResult]) -> str:
    seeds = [r.train_seed for r in results if r.train_seed is not None]
    if not seeds:
        return "—"
    text = ", ".join(f"{s:,}" for s in seeds)
    return text if len(set(seeds)) == len(seeds) else f"{text} (**not distinct**)"


def _heldout_pooled(results: list[RunResult]) -> str:
    rates = [r.heldout for r in results if r.state == "finished" and r.heldout is not None]
    if not rates:
        return "—"
    successes, episodes = sum(r.successes for r in rates), sum(r.episodes for r in rates)
    return f"{_bound(SuccessRate.of(successes, episodes))} of {episodes}"


def row_markdown(task: str, method: str, results: list[RunResult]) -> str:
    done = [r for r in results if r.state == "finished"]
    protocols = sorted({r.protocol for r in results if r.protocol})
    scores = [r.steps_score for r in done]
    unsolved = sum(r.solved_at is None for r in done)
    mean = f"{'≥ ' if unsolved else ''}{np.mean(scores):,.0f}" if scores else "—"
    paper = [r for r in done if r.protocol == "confirmed" and r.paper_solved_at is not None]
    runs = f"{len(done)}/{len(results)}" + (f", {sum(r.state == 'stopped' for r in results)} stopped"
                                             if any(r.state == "stopped" for r in results) else "")
    heldout = ", ".join(_bound(r.heldout) if r.heldout is not None and r.state == "finished" else "—" for r in results)
    paper_text = ", ".join(_steps(r.paper_solved_at) for r in paper) if paper else "—"
    wall = ", ".join("—" if r.wall_seconds is None else f"{r.wall_seconds:,.0f}" for r in done) or "—"
    confirmed = ", ".join(_confirmed(r) for r in done) or "—"
    return (f"| {task} | {method} | {', '.join(protocols) or '—'} | {runs} | {_seeds(results)} | "
            f"{len(done) - unsolved}/{len(done)} | {mean} | {', '.join(_per_run(r) for r in results)} | "
            f"{paper_text} | {confirmed} | {heldout} | {_heldout_pooled(results)} | {wall} |")


def _confirmed(result: RunResult) -> str:
    """The solved tree's confirmation figure with its Wilson interval, and where the final tree's
    held-out success lies: inside it (✓), above it (↑: the claim understated the tree) or below
    it (✗: the claim overstated it); — for a run not confirmed."""
    rate = result.confirmed
    if rate is None:
        return "—"
    # the bounds rounded inward to 0.1 %: a whole-percent held-out figure then lies inside the
    # printed interval exactly when it lies inside the interval
    low, high = math.ceil(rate.low * 1000 - 1e-9) / 10, math.floor(rate.high * 1000 + 1e-9) / 10
    text = f"{_percent(rate.rate)} [{low:.1f}, {high:.1f}]"
    if result.heldout is not None:
        heldout = result.heldout.rate
        text += " ✗" if heldout < rate.low - 1e-9 else " ↑" if heldout > rate.high + 1e-9 else " ✓"
    return text


def compared_tasks(suite: Suite, table: dict[tuple[str, str], list[RunResult]]) -> list:
    """The tasks the across-task figures are over: with one method, all of them; with several,
    those every method has a finished run of, so that no method's aggregate takes in tasks
    another's leaves out (a peer not run yet on the hard tasks would look better than it is)."""
    if len(suite.methods) == 1:
        return list(suite.tasks)
    return [t for t in suite.tasks
            if all(any(r.state == "finished" for r in table[(t.name, m)]) for m in suite.methods)]


def aggregate_markdown(suite: Suite, table: dict[tuple[str, str], list[RunResult]]) -> str:
    tasks = compared_tasks(suite, table)
    left_out = [t.name for t in suite.tasks if t not in tasks]
    lines = []
    if left_out:
        lines += [f"Over the {len(tasks)} tasks every method has finished runs of (left out: {', '.join(left_out)}):", ""]
    lines += ["| method | finished runs | solved | steps to 95 %, IQM [95 % CI] | held-out success, IQM [95 % CI] |",
              "|---|---|---|---|---|"]
    for method in suite.methods:
        done = [[r for r in table[(t.name, method)] if r.state == "finished"] for t in tasks]
        steps = [[r.steps_score for r in runs] for runs in done]
        heldout = [[r.heldout.rate for r in runs if r.heldout is not None] for runs in done]
        n = sum(len(runs) for runs in done)
        solved = sum(r.solved_at is not None for runs in done for r in runs)
        if n == 0:
            lines.append(f"| {method} | 0 | — | — | — |")
            continue
        point, low, high = interval(steps)
        mark = "≥ " if solved < n else ""
        steps_text = f"{mark}{point:,.0f} [{mark}{low:,.0f}, {mark}{high:,.0f}]"
        if any(heldout):
            h, hl, hh = interval(heldout)
            heldout_text = f"{_percent(h)} [{_percent(hl)}, {_percent(hh)}]"
        else:
            heldout_text = "—"
        lines.append(f"| {method} | {n} | {solved}/{n} | {steps_text} | {heldout_text} |")
    return "\n".join(lines)


LEGEND = (
    "*steps to 95 %*: training steps until the run was solved by its protocol (*confirmed*: a new best at ≥ 95 % "
    "on the validation seeds and again on the confirmation seeds; *paper*: ≥ 95 % on the validation seeds); an "
    "unsolved run counts at its budget, so a mean or IQM over one is a lower bound (≥). *paper's rule*: the same "
    "runs' steps to 95 % on the validation seeds alone. *confirmed*: the solved tree on the 100 confirmation seeds "
    "with its Wilson 95 % interval; ✓ when the final tree's held-out success lies inside it, ↑ above it (the "
    "claim understated the tree), ✗ below it (the claim overstated it). *held-out*: the final tree of each run on the held-out "
    "seeds, disjoint from every training, validation and confirmation seed, with the Wilson 95 % lower bound "
    "(rounded down); pooled: all repetitions' episodes together. A *stopped* run (interrupted, not finished) is "
    "shown but left out of every figure. Across tasks: the interquartile mean over every finished run (with several "
    "methods, of the tasks every method has finished runs of), and a "
    f"percentile 95 % interval from {BOOTSTRAP_SAMPLES} stratified bootstrap resamples (runs resampled within each "
    "task). Training seeds: each repetition's first; docs/method.md says how they are chosen. *Wall time*: the "
    "run's tuning, validation and confirmation, on this machine under its load, the held-out episodes left out.")


def _commits(table: dict[tuple[str, str], list[RunResult]], fallback: str | None) -> str:
    commits = list(dict.fromkeys(c for results in table.values() for r in results for c in r.commits))
    unrecorded = any(r.state != "missing" and not r.commits for results in table.values() for r in results)
    if unrecorded:
        commits.append(fallback or "commit not recorded")
    return ", ".join(commits) or "—"


def load_reference(suite: Suite) -> dict[str, Any] | None:
    """The suite's reference file: {"label", "source", "tasks": {task: {success_rate, mean_steps, episodes}}}."""
    if not suite.reference:
        return None
    path = Path(suite.reference)
    path = path if path.is_absolute() else ROOT / path
    return json.loads(read_text(str(path)))


def reference_markdown(suite: Suite, table: dict[tuple[str, str], list[RunResult]], reference: dict[str, Any]) -> str:
    """Beside each task: the tuned trees on the validation seeds (success, mean episode length, per
    repetition) and the reference's figure (the suite's own controller on the same seeds, or a
    published one with its source)."""
    label = reference.get("label", "reference")
    lines = [f"Beside the {label} ({reference.get('source', '')}):", "",
             f"| task | tuned trees: validation success, per run | mean episode steps, per run | {label}: success | "
             f"{label}: mean episode steps | note |", "|---|---|---|---|---|---|"]
    for task in suite.tasks:
        for method in suite.methods:
            results = [r for r in table[(task.name, method)] if r.state == "finished"]
            success = ", ".join("—" if r.validation_success is None else _percent(r.validation_success) for r in results)
            steps = ", ".join("—" if r.validation_steps is None else f"{r.validation_steps:.0f}" for r in results)
            ref = reference.get("tasks", {}).get(task.name, {})
            ref_success = "—" if ref.get("success_rate") is None else _percent(ref["success_rate"])
            ref_steps = "—" if ref.get("mean_steps") is None else f"{ref['mean_steps']:.0f}"
            lines.append(f"| {task.name} | {success or '—'} | {steps or '—'} | {ref_success} | {ref_steps} | "
                         f"{ref.get('note', '')} |")
    return "\n".join(lines)


def section_markdown(suite: Suite, table: dict[tuple[str, str], list[RunResult]], commit: str | None,
                     curves: str, profiles: str) -> str:
    rows = [row_markdown(task.name, method, table[(task.name, method)])
            for task in suite.tasks for method in suite.methods]
    source = _relative(suite.path)
    header = [f"### Suite {suite.name}" + (f": {suite.title}" if suite.title else ""), "",
              f"Suite file `{source}`; {suite.repetitions} repetitions of each task and method, "
              f"{suite.budget_steps:,} training steps each, stop at {_percent(suite.stop_success)}, protocol "
              f"{suite.protocol}, seeds {suite.seeds}. Runs on code {_commits(table, commit)}. "
              f"Made with `python bench/suite.py table {source}`."]
    if suite.note:
        header += ["", suite.note]
    return "\n".join([
        *header, "",
        "| task | method | protocol | finished runs | training seeds | solved | steps to 95 % (mean) | per run | "
        "paper's rule, per run | confirmed [95 % CI], per run | held-out success per run | held-out, pooled | "
        "wall time per run [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *rows, "",
        "Across tasks:", "",
        aggregate_markdown(suite, table), "",
        *([reference_markdown(suite, table, load_reference(suite)), ""] if suite.reference else []),
        LEGEND, "",
        f"![learning curves]({curves})", "",
        f"![performance profiles]({profiles})",
    ])


def markers(name: str) -> tuple[str, str]:
    return f"<!-- suite:{name} -->", f"<!-- /suite:{name} -->"


def replace_section(text: str, name: str, section: str) -> str:
    """``text`` with the suite's section between its markers (added at the end the first time)."""
    return replace_between(text, *markers(name), section)


def replace_between(text: str, begin: str, end: str, section: str) -> str:
    """``text`` with ``section`` between the markers ``begin`` and ``end`` (added at the end the
    first time)."""
    block = f"{begin}\n{section}\n{end}"
    if begin in text and end in text and text.index(begin) < text.index(end):
        return text[: text.index(begin)] + block + text[text.index(end) + len(end):]
    return text.rstrip() + "\n\n" + block + "\n"


# --- figures ---------------------------------------------------------------------------------------

def plot_curves(suite: Suite, table: dict[tuple[str, str], list[RunResult]], path: Path) -> None:
    """Per task, the mean over finished runs of the best tree's validation success against
    training steps (a run's last value held after it stopped), one line per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = min(4, len(suite.tasks))
    rows = math.ceil(len(suite.tasks) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4 * columns, 3 * rows), squeeze=False, dpi=100)
    for ax, task in zip(axes.flat, suite.tasks):
        grid = np.linspace(0, suite.budget_steps, 200)
        for method in suite.methods:
            curves = []
            for result in table[(task.name, method)]:
                if result.state != "finished" or not result.curve:
                    continue
                steps = np.array([float(row["cum_steps"]) for row in result.curve])
                success = np.array([float(row["validation_success"] or 0.0) for row in result.curve])
                index = np.searchsorted(steps, grid, side="right") - 1
                curves.append(np.where(index >= 0, success[np.clip(index, 0, None)], 0.0))
            if curves:
                curves = np.array(curves)
                mean = curves.mean(axis=0)
                ax.plot(grid, mean, label=f"{method} (n={len(curves)})")
                ax.fill_between(grid, curves.min(axis=0), curves.max(axis=0), alpha=0.15)
        ax.axhline(0.95, color="grey", linestyle=":", linewidth=0.8)
        ax.set_title(task.name)
        ax.set_xlim(0, suite.budget_steps)
        ax.set_xlabel("training steps")
        ax.set_ylabel("validation success")
        ax.set_ylim(-0.02, 1.02)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="lower right")
    for ax in list(axes.flat)[len(suite.tasks):]:
        ax.axis("off")
    fig.suptitle(f"suite {suite.name}: validation success of the best tree (mean; band: min–max over runs)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_profiles(suite: Suite, table: dict[tuple[str, str], list[RunResult]], path: Path) -> None:
    """Performance profiles across tasks, per method: the fraction of finished runs whose
    held-out success is ≥ τ, and the fraction solved within τ training steps, each with a
    stratified bootstrap 95 % band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.6), dpi=100)
    success_taus = np.linspace(0.0, 1.0, 101)
    step_taus = np.linspace(0.0, suite.budget_steps, 101)
    tasks = compared_tasks(suite, table)
    for method in suite.methods:
        done = [[r for r in table[(t.name, method)] if r.state == "finished"] for t in tasks]
        heldout = [[r.heldout.rate for r in runs if r.heldout is not None] for runs in done]
        solved = [[float(r.solved_at) if r.solved_at is not None else math.inf for r in runs] for runs in done]
        for ax, scores, taus, flip in ((left, heldout, success_taus, False), (right, solved, step_taus, True)):
            if not any(scores):
                continue
            # solved within τ steps = a score of −steps ≥ −τ
            by_task = [[-s for s in t] for t in scores] if flip else scores
            points = -taus if flip else taus
            curve = profile(by_task, points)
            band = np.array([profile(_resample(by_task, seed), points) for seed in range(200)])
            line, = ax.plot(taus, curve, label=method)
            ax.fill_between(taus, np.percentile(band, 2.5, axis=0), np.percentile(band, 97.5, axis=0),
                            color=line.get_color(), alpha=0.15)
    left.set_xlabel("held-out success τ")
    left.set_ylabel("fraction of runs with success ≥ τ")
    right.set_xlabel("training steps τ")
    right.set_ylabel("fraction of runs solved within τ")
    for ax in (left, right):
        ax.set_ylim(-0.02, 1.02)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle(f"suite {suite.name}: performance profiles (band: stratified bootstrap 95 %)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _resample(by_task: Sequence[Sequence[float]], seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [np.asarray(t)[rng.integers(0, len(t), len(t))] for t in by_task if len(t)]


def write_table(suite: Suite, runs: Path, results: Path, commit: str | None = None) -> str:
    """The suite's section of ``results`` and its two figures beside it; returns the section."""
    table = read_suite_runs(suite, runs)
    curves, profiles = f"suite-{suite.name}-curves.png", f"suite-{suite.name}-profiles.png"
    section = section_markdown(suite, table, commit, curves, profiles)
    text = results.read_text(encoding="utf-8") if results.exists() else "# Results\n"
    results.parent.mkdir(parents=True, exist_ok=True)
    results.write_text(replace_section(text, suite.name, section), encoding="utf-8")
    plot_curves(suite, table, results.parent / curves)
    plot_profiles(suite, table, results.parent / profiles)
    return section


def headline_markdown(entries: list[tuple[Suite, dict[tuple[str, str], list[RunResult]]]]) -> str:
    """One row per suite and method: its tasks, how many were solved in every repetition, and the
    across-task IQMs of steps to 95 % and held-out success with their bootstrap intervals."""
    lines = ["| suite | method | tasks | solved in every repetition | runs solved | steps to 95 %, IQM [95 % CI] | "
             "held-out success, IQM [95 % CI] | runs on code |", "|---|---|---|---|---|---|---|---|"]
    for suite, table in entries:
        for method in suite.methods:
            done = [[r for r in table[(t.name, method)] if r.state == "finished"] for t in suite.tasks]
            n = sum(len(runs) for runs in done)
            solved = sum(r.solved_at is not None for runs in done for r in runs)
            every = sum(1 for runs in done if len(runs) == suite.repetitions and all(r.solved_at is not None for r in runs))
            if n == 0:
                lines.append(f"| {suite.title or suite.name} | {method} | {len(suite.tasks)} | — | 0 runs | — | — | — |")
                continue
            point, low, high = interval([[r.steps_score for r in runs] for runs in done])
            mark = "≥ " if solved < n else ""
            heldout = [[r.heldout.rate for r in runs if r.heldout is not None] for runs in done]
            h_text = "—"
            if any(heldout):
                h, hl, hh = interval(heldout)
                h_text = f"{_percent(h)} [{_percent(hl)}, {_percent(hh)}]"
            lines.append(f"| {suite.title or suite.name} | {method} | {len(suite.tasks)} | {every} | {solved}/{n} | "
                         f"{mark}{point:,.0f} [{mark}{low:,.0f}, {mark}{high:,.0f}] | {h_text} | "
                         f"{_commits({k: v for k, v in table.items() if k[1] == method}, None)} |")
    return "\n".join(lines)


def write_headline(suites: list[Suite], runs_root: Path, results: Path) -> str:
    """The headline table between ``<!-- suite:headline -->`` markers of ``results``: each suite's
    runs are in ``runs_root/<suite name>``."""
    entries = [(suite, read_suite_runs(suite, runs_root / suite.name)) for suite in suites]
    section = headline_markdown(entries)
    text = results.read_text(encoding="utf-8") if results.exists() else "# Results\n"
    results.write_text(replace_section(text, "headline", section), encoding="utf-8")
    return section


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    check = commands.add_parser("check", help="check suite files")
    check.add_argument("suites", nargs="+")
    run = commands.add_parser("run", help="run a suite (resumable)")
    run.add_argument("suite")
    run.add_argument("--runs", required=True, help="the folder of the run folders")
    run.add_argument("--jobs", type=int, help="runs side by side [the suite's jobs]")
    table = commands.add_parser("table", help="write the suite's section of RESULTS.md and its figures")
    table.add_argument("suite")
    table.add_argument("--runs", required=True)
    table.add_argument("--results", default=str(ROOT / "bench" / "RESULTS.md"))
    table.add_argument("--commit", help="the code of runs that recorded no commit")
    headline = commands.add_parser("headline", help="write RESULTS.md's headline table: a row per suite")
    headline.add_argument("suites", nargs="+")
    headline.add_argument("--runs-root", required=True, help="the folder holding each suite's runs, by suite name")
    headline.add_argument("--results", default=str(ROOT / "bench" / "RESULTS.md"))
    args = parser.parse_args(argv)
    try:
        if args.command == "check":
            for path in args.suites:
                suite = load_suite(path)
                print(f"{path}: {len(suite.tasks)} tasks × {len(suite.methods)} methods × {suite.repetitions} "
                      "repetitions")
            return 0
        if args.command == "headline":
            print(write_headline([load_suite(p) for p in args.suites], Path(args.runs_root), Path(args.results)))
            return 0
        suite = load_suite(args.suite)
        if args.command == "run":
            if args.jobs is not None and args.jobs < 1:
                parser.error("--jobs must be at least 1")
            return run_suite(suite, Path(args.runs), args.jobs)
        print(write_table(suite, Path(args.runs), Path(args.results), args.commit))
        return 0
    except BebopError as exc:
        print(exc.render(), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

"""`bebop tune`: Bayesian optimization of a tree's parameters on real episodes.

The loop (one iteration = one parameter set):

    suggest → fill into the tree → training episodes (adaptive 3..20) → observe the mean
    → if its training reward is the best so far: validation on the 20 validation seeds
    → if that passes (protocol confirmed): the confirmation seeds → journal the record

The final tree is the validated one that did best on its validation (and confirmation) seeds
(:func:`~.run_folder.final_rank`); when the run ends, it is played on the held-out seeds
(``heldout.json``). Which seeds each set is, is :mod:`.evaluation`'s; what "solved" means,
docs/method.md.

Everything the loop knows is in the journal (`journal.jsonl`), so `--resume` rebuilds the
optimizer by replaying the finished evaluations and proposes exactly what an uninterrupted
run would have. The run folder's files are described in :mod:`.run_folder`.

With ``parallel_evals`` N > 1 the optimizer proposes N parameter sets at once (constant liar)
and they are evaluated side by side, each with its own adaptive episodes, all judged against
the best value from before the batch. The journal first gets the batch (``kind: batch``: its
parameters and that best value), then each set's episodes as soon as they are in (``kind:
result``), and the evaluation records in the batch's order, so the run is the same whatever
order the sets finish in, and a resumed run finishes the batch it was in.

With ``randomize`` (a perturbation file) every training and validation episode plays under one
level of each of the file's perturbations, drawn from its seed; the file is checked against the
tree's scene before anything is written, and the journal header records its content
(``randomize_content``), so a resume with a changed file is refused.
"""
from __future__ import annotations

import hashlib
import json
import math
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from bebop_dsl.errors import BebopError, Diagnostic
from bebop_dsl.optimizer import registry as optimizers
from bebop_dsl.optimizer.protocol import Optimizer, OptimizerSettings, OptimizerUnavailable, ReplayError
from bebop_dsl.optimizer.space import SearchSpace
from bebop_dsl.runtime.policy import check_tree
from bebop_dsl.tuning.cascade import cascade
from bebop_dsl.tuning.config import TuneConfig
from bebop_dsl.tuning.evaluation import (EvaluationStrategy, evaluate_training, outcome_record, score_rewards,
                                         training_seed)
from bebop_dsl.tuning.executor import Executor, make_executor
from bebop_dsl.tuning.run_folder import (SOLVED, Batch, BatchResult, Candidate, CurveBuilder, Evaluation, Header,
                                         HeldOut, Record, RunFolder, Summary, Timing, Validation,
                                         final_rank)

# Settings a resumed run may change: they decide when to stop (or what the final tree is played
# on once it has), not what is proposed.
RESUMABLE_CHANGES = {"budget_steps", "budget_evals", "budget_seconds", "stop_success", "workers", "executor", "address",
                     "heldout_seed", "heldout_episodes", "allow_oversubscribe"}


def evaluation_strategy(config: TuneConfig) -> EvaluationStrategy:
    """The episodes and seed sets of a run with these settings (its training seeds are its
    repetition's own unless ``train_seed`` fixes them)."""
    return EvaluationStrategy.named(
        config.evaluation,
        train_seed=training_seed(config.train_seed, config.seed),
        validation_seed=config.validation_seed,
        validation_episodes=config.validation_episodes,
        confirmation_seed=config.confirmation_seed,
        confirmation_episodes=config.confirmation_episodes,
        heldout_seed=config.heldout_seed,
        heldout_episodes=config.heldout_episodes,
        race_failures=EvaluationStrategy.tolerated_failures(config.stop_success),
    )


def check_seeds(config: TuneConfig, where: str) -> EvaluationStrategy:
    """The run's strategy, or a BebopError when its seed sets are not disjoint (docs/method.md)."""
    strategy = evaluation_strategy(config)
    problems = strategy.seed_problems(per_repetition=config.train_seed is None)
    if problems:
        raise BebopError([Diagnostic(where, None, None, f"{problem}: a run's seed sets must be disjoint")
                          for problem in problems])
    return strategy


def tree_digest(tree: dict) -> str:
    """What identifies the tree a journal belongs to."""
    return hashlib.sha256(json.dumps(tree, sort_keys=True).encode()).hexdigest()


@dataclass
class _Stage:
    tree: dict
    names: list[str]
    optimizer: Optimizer
    best_value: float | None = None
    best_params: dict[str, Any] | None = None
    best_rewards: tuple[float, ...] | None = None  # the best set's training rewards, in seed order
    evaluations: int = 0
    batch_start_best: float | None = None


@dataclass
class _OpenBatch:
    """The batch being evaluated: its record, and the episodes of its sets that were in before
    their turn (by slot)."""

    record: Batch
    best_rewards: tuple[float, ...] | None = None  # the stage's best set's at the batch's start
    results: dict[int, tuple[dict, ...]] = field(default_factory=dict)

    @property
    def end(self) -> int:
        """The index of the first evaluation after the batch."""
        return self.record.first + len(self.record.params)


@dataclass
class TuneState:
    evaluations: int = 0
    steps: int = 0
    elapsed: float = 0.0
    best_value: float | None = None
    best_values: dict[str, Any] = field(default_factory=dict)  # the final tree's, all learnable params
    best_record: Evaluation | None = None  # the final tree's: validated, of the highest final_rank
    best_validation: Validation | None = None  # best_record's
    steps_to_solved: int | None = None  # the paper's rule: the first validation ≥ 95 %
    candidates: list[Candidate] = field(default_factory=list)  # new bests played on the confirmation seeds
    confirmed: Candidate | None = None  # the first confirmed at 95 % (validation and confirmation)
    stopping: Candidate | None = None  # the first confirmed at stop_success: the confirmed protocol stops
    heldout: HeldOut | None = None
    curve: CurveBuilder = field(default_factory=CurveBuilder)


def _make_optimizer(space: SearchSpace, config: TuneConfig, stage: int, priors: dict[str, Any] | None,
                    workdir: Path, carried: set[str] = frozenset()) -> Optimizer:
    """Stage ``stage``'s optimizer, the one ``config.search`` names. One that takes priors gets
    those of the stage before, else the tree's defaults (``prior: defaults``), else the values
    ``compile --reuse`` carried over from a tuned tree."""
    spec = optimizers.spec(config.search)
    if not spec.optimizer_class().takes_priors:
        priors = None
    elif priors is None and config.prior == "defaults":  # the tree's defaults as a πBO prior
        priors = space.defaults()
    elif priors is None and carried:
        priors = {name: value for name, value in space.defaults().items() if name in carried}
    settings = OptimizerSettings(design_start=config.design_start, design=config.design, n_initial=config.n_initial,
                                 uncertainty=config.uncertainty, priors=priors, prior_beta=config.prior_beta,
                                 workdir=workdir)
    return spec.build(space, config.seed + 1000 * stage, settings)


class Tuner:
    """Tunes one tree into one run folder. `run()` starts or resumes; it returns the summary."""

    def __init__(
        self,
        tree: dict,
        out_dir: str | Path,
        config: TuneConfig,
        *,
        backend=None,
        executor: Executor | None = None,
        progress: Callable[[dict[str, Any]], None] | None = None,
    ):
        self.tree = tree
        self.out = Path(out_dir)
        self.folder = RunFolder(self.out)
        self.config = config
        self.progress = progress or (lambda record: None)
        self.strategy = check_seeds(config, str(self.out))
        self.space = SearchSpace.from_parameters(tree["parameters"])
        if not self.space.names:
            raise BebopError([Diagnostic(str(self.out), None, None, "the tree has no learnable parameters: nothing to tune")])
        # Before run() makes the folder: a tree the backend refuses leaves nothing behind.
        check_tree(tree)
        self._check_optimizer(config)
        self._lock_file = None  # held while run() owns the folder (RunFolder.lock)
        played = dict(tree, reward=config.reward) if config.reward else tree  # the reward ablation
        self.stage_trees = cascade(played) if config.cascaded else [played]
        workers = max(config.workers, config.parallel_evals)  # a simulator for every set of a batch
        self.randomize = None
        if config.randomize:
            self.randomize, backend = _randomization(played, config.randomize, backend,
                                                     keep=executor is None and workers <= 1 and config.executor == "local")
        self.executor = executor or make_executor(self.stage_trees, workers, config.affordances, backend,
                                                  kind=config.executor, address=config.address,
                                                  randomize=self.randomize)
        self.stages: list[_Stage] = []
        self._batch: _OpenBatch | None = None  # the batch in progress (a resumed run's: from the journal)
        self.state = TuneState(curve=CurveBuilder(final_stage=len(self.stage_trees) - 1))

    def _check_optimizer(self, config: TuneConfig) -> None:
        """Refuse, before anything is written, an optimizer that cannot serve this run or whose
        library is not installed."""
        spec = optimizers.spec(config.search)
        kind = spec.optimizer_class()
        if config.cascaded and not kind.takes_priors:
            raise BebopError([Diagnostic(str(self.out), None, None,
                                         f"cascaded learning carries priors, which --search {config.search} does not take")])
        try:
            spec.check_installed()
        except OptimizerUnavailable as err:
            raise BebopError([Diagnostic(str(self.out), None, None, str(err))]) from None
        if config.parallel_evals > 1 and (not kind.makes_batches or config.cascaded):
            what = "cascaded learning" if config.cascaded else f"--search {config.search}"
            raise BebopError([Diagnostic(str(self.out), None, None,
                                         f"--parallel-evals needs batches of proposals, which {what} does not make")])

    # --- stages ---------------------------------------------------------------------
    def _open_stage(self, index: int) -> _Stage:
        stage_tree = self.stage_trees[index]
        names = [p["name"] for p in stage_tree["parameters"] if p.get("learnable", True)]
        priors = None
        if index > 0 and self.stages[-1].best_params:
            learned = set(self.stages[-1].names)  # subtrees nest: this covers every earlier stage
            priors = {n: v for n, v in self._full_values(self.stages[-1].best_params).items() if n in learned}
        carried = {p["name"] for p in stage_tree["parameters"] if p.get("prior")}
        stage = _Stage(stage_tree, names, _make_optimizer(self.space.subspace(names), self.config, index, priors,
                                                          self.folder.optimizer_dir, carried))
        self.stages.append(stage)
        return stage

    def _full_values(self, stage_params: dict[str, Any]) -> dict[str, Any]:
        """All learnable values: defaults, then the best of earlier stages, then these."""
        values = self.space.defaults()
        for stage in self.stages[:-1]:
            values.update(stage.best_params or {})
        values.update(stage_params)
        return values

    def _after_evaluation(self, stage: _Stage, record: Evaluation) -> None:
        """Update stage bookkeeping; in cascaded mode maybe move to the next stage.

        Called identically while running and while replaying the journal, which is what
        makes resume exact."""
        stage.evaluations += 1
        if stage.best_value is None or record.value > stage.best_value:
            stage.best_value, stage.best_params = record.value, dict(record.params)
            stage.best_rewards = tuple(float(e["reward"]) for e in record.episodes)
        index = len(self.stages) - 1
        last = index == len(self.stage_trees) - 1
        if self.config.cascaded and not last and stage.evaluations % self.config.cascade_batch == 0:
            improved = stage.batch_start_best is None or (stage.best_value or -math.inf) > stage.batch_start_best
            if improved:
                stage.batch_start_best = stage.best_value
            else:
                self._open_stage(index + 1)

    # --- starting and resuming -----------------------------------------------------------
    def _setup(self, resume: bool) -> None:
        try:
            self._start(resume)
        except OSError as err:  # an --out the user cannot write to (a file in the way, read-only, full disk)
            where = err.filename or self.out
            raise BebopError([Diagnostic(str(where), None, None, f"cannot write the run folder: {err.strerror or err}")]) from None

    def _start(self, resume: bool) -> None:
        """Own the run folder, then start its journal or pick the run up where the journal ends."""
        records = self._open_folder(resume)
        if records:
            self._check_header(records[0])
        else:
            self._begin_journal()
        self.folder.write_config(self.config)
        self._open_stage(0)
        self._replay(records[1:])
        self._restore_batch()

    def _open_folder(self, resume: bool) -> list[Record]:
        """Create and lock the folder; the journal's records when resuming (a torn last line is
        first set aside), none for a new run, which must not find a journal there."""
        self._lock_file = self.folder.lock()
        if not resume:
            if self.folder.has_journal():
                raise BebopError([Diagnostic(str(self.out), None, None, "this run folder already has a journal: "
                                             "continue it with --resume, or choose another --out")])
            return []
        self.folder.repair_torn_tail()  # the unfinished evaluation's bytes go beside the journal
        records = self.folder.read_journal().records
        if not records:
            raise BebopError([Diagnostic(str(self.folder.journal_file), None, None,
                                         "nothing to resume: no journal in this run folder")])
        return records

    def _check_header(self, header: Header) -> None:
        """Refuse to resume with another tree or settings that change what is proposed; settings
        older journals lack take the values those runs had."""
        where = str(self.folder.journal_file)
        if "design_start" not in header.config:
            # Runs journaled before the defaults joined the initial design had uniform designs.
            self.config = self.config.replace(design_start="random")
        if "design" not in header.config:  # and before the coordinate design, the paper's
            self.config = self.config.replace(design="random")
        if "protocol" not in header.config:  # and before confirmation, the paper's 20-seed criterion
            self.config = self.config.replace(protocol="paper")
        if header.tree_sha256 != tree_digest(self.tree):
            raise BebopError([Diagnostic(where, 1, 1, "this run was started with a different tree; resume it with "
                                         "the run folder's tree.json")])
        current = self.journal_config()
        if header.config.get("randomize_content") != current.get("randomize_content"):
            raise BebopError([Diagnostic(where, 1, 1, f"the perturbation file {self.config.randomize or '(none)'} is "
                                         "not the one this run was started with (the journal header records its "
                                         "content); resume with that file as it was")])
        differs = sorted(k for k, v in header.config.items() if k not in RESUMABLE_CHANGES and current.get(k) != v)
        if differs:
            raise BebopError([Diagnostic(where, 1, 1, f"the configuration differs from the run's ({', '.join(differs)}); "
                                         "resume with the saved config.yaml")])

    def journal_config(self) -> dict[str, Any]:
        """The settings the journal header records: the configuration, and the content of the
        perturbation file of a randomized run."""
        recorded = self.config.to_dict()
        if self.randomize is not None:
            recorded["randomize_content"] = self.randomize.text
        return recorded

    def _begin_journal(self) -> None:
        self.folder.write_tree(self.tree)
        self.folder.append(Header(tree_digest(self.tree), self.journal_config(), tuple(self.space.names)))

    def _replay(self, records: list[Record]) -> None:
        """Re-enter the journal's records after the header, in order (record k is on line k + 2)."""
        for line, record in enumerate(records, start=2):
            if isinstance(record, Batch):
                self._batch = _OpenBatch(record, self.stages[-1].best_rewards)
            elif isinstance(record, BatchResult):
                if self._batch is None or record.first != self._batch.record.first:
                    raise BebopError([Diagnostic(str(self.folder.journal_file), line, 1,
                                                 f"a result of the batch at evaluation {record.first}, which the "
                                                 "journal has not opened; it cannot be resumed")])
                self._batch.results[record.slot] = record.episodes
            else:
                self._replay_evaluation(record, line)

    def _replay_evaluation(self, record: Evaluation, line: int) -> None:
        stage = self.stages[-1]
        where = str(self.folder.journal_file)
        if record.stage != len(self.stages) - 1:
            raise BebopError([Diagnostic(where, line, 1, f"stage {record.stage} where {len(self.stages) - 1} was "
                                         "expected: the journal's stages do not follow the configuration; it cannot "
                                         "be resumed")])
        try:
            stage.optimizer.replay(record.params, record.value)
        except ReplayError as err:  # the library proposes otherwise than it did (another version?)
            raise BebopError([Diagnostic(where, line, 1, f"evaluation {record.index} cannot be replayed: {err}; the "
                                         "journal is kept as it is, a new run folder starts afresh")]) from None
        except ValueError as err:  # parameters that are not this stage's, or outside their bounds
            raise BebopError([Diagnostic(where, line, 1,
                                         f"evaluation {record.index} cannot be replayed: {err}")]) from None
        self._record_outcome(stage, record)

    def _restore_batch(self) -> None:
        """A batch the journal ends in: done if all its sets were journaled, else the optimizer
        counts its unfinished sets as proposed already (they are evaluated next)."""
        if self._batch is None:
            return
        if self.state.evaluations >= self._batch.end:
            self._batch = None
        else:
            self.stages[-1].optimizer.count_suggestions(self._batch.end - self.state.evaluations)

    # --- the loop -------------------------------------------------------------------
    def _record_outcome(self, stage: _Stage, record: Evaluation) -> None:
        s = self.state
        s.evaluations += 1
        s.steps = record.cum_steps
        s.elapsed = record.elapsed
        final_stage = len(self.stages) == len(self.stage_trees)
        if final_stage and (s.best_value is None or record.value > s.best_value):
            s.best_value = record.value
            if s.best_record is None:  # not validated yet (a record of an older run)
                s.best_values = self._full_values(record.params)
        if record.validation is not None:
            if s.best_record is None or final_rank(record) >= final_rank(s.best_record):
                s.best_record = record
                s.best_values = self._full_values(record.params)
                s.best_validation = record.validation
            if s.steps_to_solved is None and record.validation.success_rate >= SOLVED:
                s.steps_to_solved = s.steps
        if record.confirmation is not None:
            candidate = Candidate(record.index, record.cum_steps, record.validation.rate(), record.confirmation.rate())
            s.candidates.append(candidate)
            if s.confirmed is None and _passes(candidate, SOLVED):
                s.confirmed = candidate
            stop = self.config.stop_success
            if s.stopping is None and stop is not None and _passes(candidate, stop):
                s.stopping = candidate
        s.curve.add(record)
        self._after_evaluation(stage, record)

    def _done(self) -> str | None:
        c, s = self.config, self.state
        if c.budget_steps is not None and s.steps >= c.budget_steps:
            return f"step budget reached ({s.steps} ≥ {c.budget_steps})"
        if c.budget_evals is not None and s.evaluations >= c.budget_evals:
            return f"evaluation budget reached ({s.evaluations})"
        if c.budget_seconds is not None and s.elapsed >= c.budget_seconds:
            return f"time budget reached ({s.elapsed:.0f} s)"
        if c.protocol == "paper":
            if c.stop_success is not None and s.best_validation and s.best_validation.success_rate >= c.stop_success:
                return f"validation success {s.best_validation.success_rate:.0%} ≥ {c.stop_success:.0%}"
        elif s.stopping is not None:
            v, k = s.stopping.validation, s.stopping.confirmation
            return (f"validation success {v.rate:.0%} ≥ {c.stop_success:.0%}, confirmed: {k.rate:.0%} on "
                    f"{k.episodes} fresh seeds")
        return None

    def _wants_confirmation(self, validation: Validation) -> bool:
        """Whether a new best, validated so, is played on the confirmation seeds: under the
        confirmed protocol, when confirming it could make the run solved (none is yet, and it
        passed 95 %) or stop it (it passed stop_success)."""
        c, s = self.config, self.state
        if c.protocol != "confirmed":
            return False
        could_solve = s.confirmed is None and validation.success_rate >= SOLVED
        could_stop = c.stop_success is not None and validation.success_rate >= c.stop_success
        return could_solve or could_stop

    def run(self, resume: bool = False) -> dict[str, Any]:
        """Tune until a budget or the success target stops the run; returns the summary.

        With ``resume`` the run folder's journal is replayed first, and the run goes on exactly
        as an uninterrupted one would. Ctrl-C (KeyboardInterrupt) writes the outputs and
        propagates; no finished evaluation is lost.
        """
        try:
            self._setup(resume)
        except BaseException:
            if self._lock_file is not None:
                self._lock_file.close()
            raise
        started = time.monotonic() - self.state.elapsed
        reason = self._done()
        try:
            while reason is None:
                if self.config.parallel_evals > 1 or self._batch is not None:
                    self._run_batch(started)
                else:
                    stage, index = self.stages[-1], len(self.stages) - 1
                    clock = time.perf_counter()
                    params = stage.optimizer.suggest()
                    suggest_seconds = time.perf_counter() - clock
                    values = self._full_values(params)
                    episodes = evaluate_training(lambda seeds: self.executor.play(index, values, seeds),
                                                 self.strategy, stage.best_value, batch=self.executor.workers,
                                                 best_rewards=stage.best_rewards)
                    self._finish(index, params, [e.to_json() for e in episodes], started, suggest_seconds)
                reason = self._done()
            self._play_heldout()
        finally:
            self.write_outputs(reason or "interrupted")
            self._lock_file.close()  # releases the run folder
        return self.summary(reason).to_json()

    def _finish(self, index: int, params: dict[str, Any], episodes: list[dict] | tuple[dict, ...], started: float,
                suggest_seconds: float, batch: int | None = None, slot: int | None = None) -> None:
        """Observe one evaluation, validate it when it is a new best, and journal it."""
        stage = self.stages[index]
        value = score_rewards([e["reward"] for e in episodes])
        stage.optimizer.observe(params, value)
        clock = time.perf_counter()
        validation = confirmation = confirmation_seconds = None
        final_stage = index == len(self.stage_trees) - 1
        if final_stage and (self.state.best_value is None or value > self.state.best_value):
            validation = outcome_record(self.executor.play(index, self._full_values(params),
                                                        self.strategy.validation_seeds()))
        validation_seconds = time.perf_counter() - clock
        if validation is not None and self._wants_confirmation(validation):
            clock = time.perf_counter()
            confirmation = outcome_record(self.executor.play(index, self._full_values(params),
                                                          self.strategy.confirmation_seeds()))
            confirmation_seconds = round(time.perf_counter() - clock, 4)
        steps = sum(e["steps"] for e in episodes)
        record = Evaluation(
            index=self.state.evaluations, stage=index, params=params, value=value, steps=steps,
            cum_steps=self.state.steps + steps, elapsed=time.monotonic() - started, episodes=tuple(episodes),
            validation=validation, seconds=Timing(round(suggest_seconds, 4), round(validation_seconds, 4),
                                                  confirmation_seconds),
            batch=batch, slot=slot, confirmation=confirmation)
        with _signals_held():  # the journal and the summary must count the same evaluations
            self.folder.append(record)
            self._record_outcome(stage, record)
        self.folder.write_curve(self.state.curve.rows)
        if validation is not None:
            self._write_best()
        best_validation = self.state.best_validation.to_json() if self.state.best_validation else None
        self.progress(dict(record.to_json(), best_value=self.state.best_value, best_validation=best_validation))

    def _run_batch(self, started: float) -> None:
        """Propose (or, resumed, finish) one batch: its sets evaluated side by side, journaled as
        each is in, then observed and validated in the batch's order (see the module docstring)."""
        index = len(self.stages) - 1
        stage = self.stages[index]
        suggest_seconds = 0.0
        if self._batch is None:
            clock = time.perf_counter()
            proposals = stage.optimizer.suggest_batch(self.config.parallel_evals)
            suggest_seconds = time.perf_counter() - clock
            self._batch = _OpenBatch(Batch(self.state.evaluations, index, tuple(proposals), stage.best_value),
                                     stage.best_rewards)
            with _signals_held():
                self.folder.append(self._batch.record)
        batch, results = self._batch.record, self._batch.results
        first, proposals = batch.first, batch.params
        done = self.state.evaluations - first  # sets already journaled as evaluations

        def evaluate(slot: int) -> tuple[int, tuple[dict, ...]]:
            values = self._full_values(proposals[slot])
            episodes = evaluate_training(lambda seeds: self.executor.play(index, values, seeds), self.strategy, batch.best,
                                         best_rewards=self._batch.best_rewards)
            return slot, tuple(e.to_json() for e in episodes)

        todo = [slot for slot in range(done, len(proposals)) if slot not in results]
        pool = ThreadPoolExecutor(max_workers=max(len(todo), 1))
        try:
            futures = [pool.submit(evaluate, slot) for slot in todo]
            pending = as_completed(futures)
            for slot in range(done, len(proposals)):
                while slot not in results:
                    finished, episodes = next(pending).result()
                    results[finished] = episodes
                    if finished != slot:  # in before its turn: kept in the journal until then
                        with _signals_held():
                            self.folder.append(BatchResult(first, finished, episodes))
                self._finish(index, proposals[slot], results[slot], started, suggest_seconds if slot == 0 else 0.0,
                             batch=first, slot=slot)
        finally:
            pool.shutdown(wait=False, cancel_futures=True)
        self._batch = None

    def _play_heldout(self) -> None:
        """The final tree on the held-out seeds, once the run has ended (heldout.json). A record
        the folder has of the same final tree is kept (a finished run resumed, or one `bebop
        evaluate` played on more seeds)."""
        s = self.state
        if not s.best_values:
            return
        kept = self.folder.read_heldout() if self.folder.heldout_file.exists() else None
        if kept is not None and kept.params == s.best_values:
            s.heldout = kept
            return
        if self.config.heldout_episodes == 0:
            return
        played = self.executor.play(len(self.stage_trees) - 1, s.best_values, self.strategy.heldout_seeds())
        s.heldout = HeldOut(s.evaluations, dict(s.best_values), outcome_record(played))
        self.folder.write_heldout(s.heldout)

    # --- outputs --------------------------------------------------------------------
    def summary(self, reason: str | None) -> Summary:
        """What summary.json holds: why it stopped, totals, steps to 95 % by the paper's rule
        and to a confirmed 95 %, the candidates, the held-out figure, the best parameters."""
        s = self.state
        return Summary(stopped=reason, evaluations=s.evaluations, training_steps=s.steps,
                       wall_seconds=round(s.elapsed, 3), best_training_reward=s.best_value,
                       best_validation=s.best_validation, steps_to_95=s.steps_to_solved, best_params=s.best_values,
                       protocol=self.config.protocol, steps_to_confirmed=s.confirmed.steps if s.confirmed else None,
                       confirmed=s.confirmed, candidates=tuple(s.candidates),
                       heldout=s.heldout.rate() if s.heldout else None)

    def _write_best(self) -> None:
        if self.state.best_values:
            self.folder.write_best(self.tree, self.state.best_values)

    def write_outputs(self, reason: str) -> None:
        """Every convenience file of the folder, from the state (after each run and on stop)."""
        rows = self.state.curve.rows
        if not rows:
            return
        self._write_best()
        self.folder.write_curve(rows)
        self.folder.write_summary(self.summary(reason))
        self.folder.write_curve_plot(rows, title=self.tree.get("task", ""))


def _randomization(tree: dict, path: str, backend, keep: bool):
    """The perturbation file of ``randomize``, checked against the tree's scene (a simulator is
    made for it; `keep`: it is returned for the run's one simulator, else closed)."""
    from bebop_dsl.backends.registry import backend_class, make_backend
    from bebop_dsl.perturbfile import load_perturbations
    from bebop_dsl.runtime.perturbations import PerturbedRunner
    from bebop_dsl.runtime.policy import Policy

    perturbations = load_perturbations(path, tree["objects"], backend_class(tree["backend"]).observables)
    made = backend or make_backend(tree["backend"], tree["env"], tree["objects"])
    try:
        PerturbedRunner(Policy(tree, backend=made), perturbations)
    except BaseException:
        if backend is None:
            made.close()
        raise
    if not keep and backend is None:
        made.close()
        made = None
    return perturbations, made if keep else backend


def _passes(candidate: Candidate, bar: float) -> bool:
    """Whether a candidate reached ``bar`` on both its validation and its confirmation seeds."""
    return candidate.validation.rate >= bar and candidate.confirmation.rate >= bar


@contextmanager
def _signals_held():
    """Hold Ctrl-C and SIGTERM for the duration of the block, then deliver them.

    An interrupt between writing a journal record and counting it would leave a summary one
    evaluation short of the journal; held, the signal arrives just after, with its usual effect
    (including none, when it is ignored).
    """
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers can only be set (and only run) in the main thread
        return
    held: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, frame: held.append(signum)) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
        for sig in dict.fromkeys(held):
            signal.raise_signal(sig)

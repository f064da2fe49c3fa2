"""The protocol of a run's figures, on the toy backend: each repetition trains on its own seeds,
the seed sets are disjoint, a new best that passes validation is confirmed on fresh seeds
before the run says it is solved, and the final tree is played on the held-out seeds."""
import json

import pytest
from scipy.stats import binomtest

from click.testing import CliRunner

from bebop_dsl.backends.toy import ToyBackend
from bebop_dsl.cli import cli
from bebop_dsl.cli.tune import summary_lines
from bebop_dsl.errors import BebopError
from bebop_dsl.bounds import describe, wilson
from bebop_dsl.tuning.config import TuneConfig
from bebop_dsl.tuning.evaluation import CONFIRMATION_SEED, HELDOUT_SEED, VALIDATION_SEED
from bebop_dsl.tuning.run_folder import RunFolder
from bebop_dsl.tuning.tuner import Tuner
from tests.support.paths import FIXTURES


def toy_tree():
    return json.loads((FIXTURES / "toy_lift.json").read_text())


def config(**kw):
    base = dict(budget_evals=20, stop_success=0.95, n_initial=8, confirmation_episodes=10, heldout_episodes=10)
    base.update(kw)
    return TuneConfig(**base)


class SeedRangeToy(ToyBackend):
    """The toy world, except that an episode on a seed in [low, high) never succeeds: a tree that
    passes its validation seeds and fails its confirmation seeds."""

    def __init__(self, tree, low=CONFIRMATION_SEED, high=HELDOUT_SEED, failures=None):
        super().__init__(tree["env"], tree["objects"])
        self.low, self.high = low, high
        self.failures = failures  # None: always; N: only the first N episodes in the range (then as the toy)
        self.seed = None

    def reset(self, seed):
        self.seed = seed
        super().reset(seed)

    def success(self):
        if self.low <= self.seed < self.high and (self.failures is None or self.failures > 0):
            if self.failures is not None:
                self.failures -= 1
            return False
        return super().success()


def journal(run_dir):
    return RunFolder(run_dir).read_journal().evaluations


def without_clock(run_dir):
    return [{k: v for k, v in r.to_json().items() if k not in ("elapsed", "seconds")} for r in journal(run_dir)]


def test_each_repetition_trains_on_its_own_seeds_and_the_paper_s_seeds_stay_available(tmp_path):
    firsts = {}
    for name, settings in {"rep0": {"seed": 0}, "rep1": {"seed": 1}, "paper": {"seed": 1, "train_seed": 100}}.items():
        Tuner(toy_tree(), tmp_path / name, config(budget_evals=1, **settings)).run()
        firsts[name] = journal(tmp_path / name)[0].episodes[0]["seed"]
    assert firsts == {"rep0": 100_000, "rep1": 200_000, "paper": 100}


@pytest.mark.parametrize("settings, problem", [
    ({"train_seed": 1330}, "the training seeds 1330–1349 and the validation seeds 1337–1356 overlap"),
    ({"validation_seed": 99_990}, "the validation seeds 99990–100009 reach 100000"),
    ({"confirmation_seed": 50_005}, "the confirmation seeds 50005–50014 and the held-out seeds 50000–50009 overlap"),
])
def test_seed_sets_that_share_a_seed_are_refused_before_anything_is_written(tmp_path, settings, problem):
    with pytest.raises(BebopError) as err:
        Tuner(toy_tree(), tmp_path / "run", config(**settings))
    assert problem in str(err.value)
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
def test_a_candidate_that_fails_confirmation_is_not_solved_and_the_run_goes_on(tmp_path):
    tree = toy_tree()
    summary = Tuner(tree, tmp_path / "run", config(), backend=SeedRangeToy(tree)).run()
    records = journal(tmp_path / "run")
    confirmed = [r for r in records if r.confirmation is not None]
    assert confirmed, "a new best passed validation"
    first = confirmed[0]
    assert first.validation.success_rate >= 0.95 and first.confirmation.success_rate == 0.0
    assert [s.seed for s in first.confirmation.seeds] == list(range(CONFIRMATION_SEED, CONFIRMATION_SEED + 10))
    # the paper's rule would have called it solved and stopped; the confirmed protocol goes on to the budget
    assert summary["steps_to_95"] == first.cum_steps
    assert not summary["solved"] and summary["steps_to_confirmed"] is None and summary["confirmed"] is None
    assert summary["evaluations"] == 20 and summary["stopped"].startswith("evaluation budget")
    assert [c["evaluation"] for c in summary["candidates"]] == [r.index for r in confirmed]
    assert summary["candidates"][0]["validation"]["success_rate"] >= 0.95
    # confirmation episodes are recorded but are not training steps
    assert all(r.steps == sum(e["steps"] for e in r.episodes) for r in records)
    lines = summary_lines(summary)
    assert not any(line.startswith("solved") for line in lines)
    assert any(line.startswith(f"not solved: {len(confirmed)} new best(s) passed validation but not confirmation")
               for line in lines)


@pytest.mark.slow
def test_a_later_best_may_be_confirmed(tmp_path):
    tree = toy_tree()  # the confirmation seeds fail for the first candidate only
    backend = SeedRangeToy(tree, failures=10)
    summary = Tuner(tree, tmp_path / "run", config(budget_evals=40, design="random"), backend=backend).run()
    candidates = summary["candidates"]
    assert len(candidates) == 2 and candidates[0]["confirmation"]["successes"] == 0
    assert summary["solved"] and summary["confirmed"] == candidates[1]
    assert summary["steps_to_confirmed"] == candidates[1]["steps"] > summary["steps_to_95"] == candidates[0]["steps"]
    assert summary["stopped"].startswith("validation success") and "confirmed: 100% on 10 fresh seeds" in summary["stopped"]
    figure = candidates[1]["confirmation"]
    assert (figure["low"], figure["high"]) == pytest.approx(wilson(10, 10))
    assert f"solved: {describe(10, 10, figure['low'])} on 10 fresh seeds after {candidates[1]['steps']:,} training " \
           "steps" in summary_lines(summary)


class LaterValidationsFail(SeedRangeToy):
    """The toy world, except that on the validation seeds the first validation succeeds and
    every later one fails: a later new best, by its training reward, fails its validation."""

    def __init__(self, tree):
        super().__init__(tree, VALIDATION_SEED, VALIDATION_SEED + 20)
        self.passes = 20

    def success(self):
        if self.low <= self.seed < self.high:
            self.passes -= 1
            return self.passes >= 0
        return super().success()


def test_the_final_tree_is_the_best_validated_not_the_last_new_best(tmp_path):
    """A bin-picking run chose a tree of 40 % validation success as its final tree, over one of
    100 % validation and 91 % on 100 fresh seeds, because its training reward was higher; the held-out
    success was then 33 %."""
    tree = toy_tree()
    summary = Tuner(tree, tmp_path / "run", config(protocol="paper", stop_success=None, design="random"),
                    backend=LaterValidationsFail(tree)).run()
    validated = [r for r in journal(tmp_path / "run") if r.validation is not None]
    assert len(validated) >= 2 and validated[0].validation.success_rate == 1.0
    assert validated[-1].validation.success_rate == 0.0  # the last new best by training reward
    assert validated[-1].value > validated[0].value
    assert summary["best_params"] == {**summary["best_params"], **validated[0].params}
    assert summary["best_validation"]["success_rate"] == 1.0
    assert RunFolder(tmp_path / "run").read_best() == summary["best_params"]
    assert RunFolder(tmp_path / "run").read_heldout().params == summary["best_params"]


def test_the_paper_protocol_stops_on_validation_alone(tmp_path):
    tree = toy_tree()
    summary = Tuner(tree, tmp_path / "run", config(protocol="paper"), backend=SeedRangeToy(tree)).run()
    assert summary["solved"] and summary["stopped"].startswith("validation success")
    assert all(r.confirmation is None for r in journal(tmp_path / "run"))


@pytest.mark.slow
def test_a_resumed_run_with_confirmations_proposes_what_an_uninterrupted_one_does(tmp_path):
    tree = toy_tree()
    Tuner(tree, tmp_path / "whole", config(), backend=SeedRangeToy(tree)).run()
    Tuner(tree, tmp_path / "parts", config(budget_evals=7), backend=SeedRangeToy(tree)).run()
    Tuner(tree, tmp_path / "parts", config(), backend=SeedRangeToy(tree)).run(resume=True)
    assert without_clock(tmp_path / "parts") == without_clock(tmp_path / "whole")
    assert any(r.confirmation is not None for r in journal(tmp_path / "parts"))
    whole = RunFolder(tmp_path / "whole").read_summary().to_json()
    parts = RunFolder(tmp_path / "parts").read_summary().to_json()
    assert {k: v for k, v in parts.items() if k != "wall_seconds"} == {k: v for k, v in whole.items() if k != "wall_seconds"}


@pytest.mark.slow
def test_a_journal_from_before_protocols_resumes_as_it_ran(tmp_path):
    """A journal written before confirmation (no protocol, the paper's training seeds 100 ...)
    resumes on the paper's 20-seed criterion, with its own seeds."""
    old = dict(train_seed=100, protocol="paper")
    Tuner(toy_tree(), tmp_path / "whole", config(design="random", stop_success=None, **old)).run()
    run = tmp_path / "old"
    Tuner(toy_tree(), run, config(design="random", stop_success=None, budget_evals=5, **old)).run()
    lines = (run / "journal.jsonl").read_text().splitlines()
    header = json.loads(lines[0])
    for name in ("protocol", "confirmation_seed", "confirmation_episodes", "heldout_seed", "heldout_episodes"):
        del header["config"][name]  # as written by the code before them
    (run / "journal.jsonl").write_text("\n".join([json.dumps(header)] + lines[1:]) + "\n")
    Tuner(toy_tree(), run, config(design="random", stop_success=None, train_seed=100)).run(resume=True)
    assert without_clock(run) == without_clock(tmp_path / "whole")
    assert journal(run)[0].episodes[0]["seed"] == 100
    assert all(r.confirmation is None for r in journal(run))


@pytest.mark.slow
def test_the_final_tree_is_played_once_on_the_held_out_seeds(tmp_path, monkeypatch):
    run = tmp_path / "run"
    summary = Tuner(toy_tree(), run, config(budget_evals=6, stop_success=None, design="random")).run()
    heldout = RunFolder(run).read_heldout()
    assert [s.seed for s in heldout.result.seeds] == list(range(HELDOUT_SEED, HELDOUT_SEED + 10))
    assert heldout.params == summary["best_params"] and heldout.evaluations == 6
    assert summary["heldout"] == heldout.rate().to_json()
    assert summary["heldout"]["first_seed"] == HELDOUT_SEED and summary["heldout"]["episodes"] == 10
    # resuming the finished run plays no episode again: the held-out record is of the same tree
    played = []
    tuner = Tuner(toy_tree(), run, config(budget_evals=6, stop_success=None, design="random"))
    original = tuner.executor.play
    monkeypatch.setattr(tuner.executor, "play", lambda *args: played.append(args) or original(*args))
    assert tuner.run(resume=True)["heldout"] == summary["heldout"] and played == []
    # a longer budget: the final tree of the longer run is the one played
    summary = Tuner(toy_tree(), run, config(budget_evals=30, stop_success=None, design="random")).run(resume=True)
    heldout = RunFolder(run).read_heldout()
    assert heldout.params == summary["best_params"] and heldout.evaluations > 6


def test_no_held_out_episodes_when_asked_for_none(tmp_path):
    summary = Tuner(toy_tree(), tmp_path / "run", config(budget_evals=3, heldout_episodes=0)).run()
    assert summary["heldout"] is None and not (tmp_path / "run" / "heldout.json").exists()


def test_bebop_evaluate_plays_a_run_s_final_tree_on_its_held_out_seeds(tmp_path):
    run = tmp_path / "run"
    summary = Tuner(toy_tree(), run, config(budget_evals=4, heldout_episodes=0)).run()
    assert summary["heldout"] is None
    result = CliRunner().invoke(cli, ["evaluate", str(run), "--episodes", "12"])
    assert result.exit_code == 0, result.output
    assert "on 12 held-out seeds (seeds 50000–50011), the tree after 4 evaluations" in result.output
    heldout = RunFolder(run).read_heldout()
    assert heldout.params == summary["best_params"] and len(heldout.result.seeds) == 12
    assert RunFolder(run).read_summary().heldout == heldout.rate()
    # a resumed run keeps the figure of its final tree
    assert Tuner(toy_tree(), run, config(budget_evals=4, heldout_episodes=0)).run(resume=True)["heldout"]["episodes"] == 12
    overlapping = CliRunner().invoke(cli, ["evaluate", str(run), "--seed", "1340"])
    assert overlapping.exit_code == 2
    assert "the validation seeds 1337–1356 and the held-out seeds 1340–1439 overlap" in overlapping.output


@pytest.mark.parametrize("successes, episodes", [(97, 100), (0, 20), (20, 20), (19, 20), (1, 3), (50, 100)])
def test_wilson_bounds_match_scipy(successes, episodes):
    interval = binomtest(successes, episodes).proportion_ci(method="wilson")
    assert wilson(successes, episodes) == pytest.approx((interval.low, interval.high), abs=1e-12)


def test_a_figure_reads_with_its_bound_rounded_down():
    assert describe(97, 100, wilson(97, 100)[0]) == "97 % (≥ 91 % at 95 % confidence)"

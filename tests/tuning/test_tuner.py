"""The tuning loop: journal, exact resume (also after kill -9), budgets, cascades — on the toy backend."""
import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from bebop_dsl.errors import BebopError
from bebop_dsl.tuning.config import TuneConfig
from bebop_dsl.tuning.journal import Journal
from bebop_dsl.tuning.run_folder import RunFolder
from bebop_dsl.optimizer.space import SearchSpace
from bebop_dsl.tuning.tuner import Tuner
from tests.support.paths import FIXTURES, ROOT



def toy_tree():
    return json.loads((FIXTURES / "toy_lift.json").read_text())


def config(**kw):
    base = dict(budget_evals=30, validation_episodes=4, stop_success=None, n_initial=8)
    base.update(kw)
    return TuneConfig(**base)


def evaluations(run_dir):
    return [(r.index, r.stage, r.params, r.value, r.cum_steps) for r in RunFolder(run_dir).read_journal().evaluations]


@pytest.mark.slow
def test_a_run_writes_every_output_and_learns(tmp_path):
    summary = Tuner(toy_tree(), tmp_path / "run", config(budget_evals=40)).run()
    for name in ("tree.json", "config.yaml", "journal.jsonl", "tuned.json", "best.json", "curve.csv", "curve.png", "summary.json"):
        assert (tmp_path / "run" / name).exists(), name
    records = evaluations(tmp_path / "run")
    assert [r[0] for r in records] == list(range(40))
    assert summary["evaluations"] == 40 and summary["training_steps"] == records[-1][4]
    # the tuned tree carries the best values as defaults
    tuned = json.loads((tmp_path / "run" / "tuned.json").read_text())
    defaults = {p["name"]: p["default"] for p in tuned["parameters"]}
    assert all(defaults[k] == v for k, v in summary["best_params"].items())
    assert summary["best_training_reward"] == max(r[3] for r in records)


@pytest.mark.slow
def test_resume_continues_exactly_where_an_uninterrupted_run_would_be(tmp_path):
    Tuner(toy_tree(), tmp_path / "whole", config()).run()
    Tuner(toy_tree(), tmp_path / "parts", config(budget_evals=13)).run()
    Tuner(toy_tree(), tmp_path / "parts", config(budget_evals=30)).run(resume=True)  # a larger budget may be given
    assert evaluations(tmp_path / "parts") == evaluations(tmp_path / "whole")


@pytest.mark.slow
def test_a_run_journaled_before_design_start_existed_resumes_with_its_uniform_design(tmp_path):
    Tuner(toy_tree(), tmp_path / "whole", config(design_start="random")).run()
    Tuner(toy_tree(), tmp_path / "old", config(design_start="random", budget_evals=3)).run()
    journal = tmp_path / "old" / "journal.jsonl"
    lines = journal.read_text().splitlines()
    header = json.loads(lines[0])
    del header["config"]["design_start"]  # as written by the code before the setting
    journal.write_text("\n".join([json.dumps(header)] + lines[1:]) + "\n")
    Tuner(toy_tree(), tmp_path / "old", config()).run(resume=True)
    assert evaluations(tmp_path / "old") == evaluations(tmp_path / "whole")
    Tuner(toy_tree(), tmp_path / "new", config(budget_evals=1)).run()
    defaults = SearchSpace.from_parameters(toy_tree()["parameters"]).defaults()
    assert evaluations(tmp_path / "new")[0][2] == json.loads(json.dumps(defaults))  # new runs start at the defaults
    assert evaluations(tmp_path / "old")[0][2] != evaluations(tmp_path / "new")[0][2]


def test_resume_refuses_a_changed_search(tmp_path):
    Tuner(toy_tree(), tmp_path / "run", config(budget_evals=3)).run()
    with pytest.raises(BebopError, match="configuration differs.*uncertainty"):
        Tuner(toy_tree(), tmp_path / "run", config(uncertainty="trees")).run(resume=True)
    with pytest.raises(BebopError, match="already has a journal"):
        Tuner(toy_tree(), tmp_path / "run", config()).run()


def test_two_tuners_cannot_share_a_run_folder(tmp_path):
    first = Tuner(toy_tree(), tmp_path / "run", config(budget_evals=2))
    first._setup(resume=False)  # holds the folder, as a running tuner does
    with pytest.raises(BebopError, match="another bebop tune is running"):
        Tuner(toy_tree(), tmp_path / "run", config()).run(resume=True)
    first._lock_file.close()
    Tuner(toy_tree(), tmp_path / "run", config(budget_evals=2)).run(resume=True)


@pytest.mark.slow
def test_budget_in_steps_and_stop_on_success(tmp_path):
    summary = Tuner(toy_tree(), tmp_path / "a", config(budget_evals=None, budget_steps=600)).run()
    assert summary["training_steps"] >= 600 and "step budget" in summary["stopped"]
    records = evaluations(tmp_path / "a")
    assert records[-2][4] < 600  # it stopped at the first evaluation past the budget
    # the first evaluation is always the best so far, so it is validated, and 0 % is reached
    summary = Tuner(toy_tree(), tmp_path / "b", config(budget_evals=200, stop_success=0.0)).run()
    assert summary["evaluations"] == 1 and "validation success" in summary["stopped"]


@pytest.mark.slow
def test_cascaded_learning_moves_from_the_grasp_to_the_whole_tree(tmp_path):
    cfg = config(budget_evals=30, cascaded=True, cascade_batch=8)
    Tuner(toy_tree(), tmp_path / "whole", cfg).run()
    stages = [r[1] for r in evaluations(tmp_path / "whole")]
    assert stages[0] == 0 and stages[-1] == 1 and stages == sorted(stages)
    first_stage_params = evaluations(tmp_path / "whole")[0][2]
    assert set(first_stage_params) == {"grasp[0].offset.x", "grasp[0].offset.y", "grasp[0].offset.z", "grasp[0].yaw"}
    Tuner(toy_tree(), tmp_path / "parts", config(budget_evals=11, cascaded=True, cascade_batch=8)).run()
    Tuner(toy_tree(), tmp_path / "parts", cfg).run(resume=True)
    assert evaluations(tmp_path / "parts") == evaluations(tmp_path / "whole")


SCRIPT = """
import json, sys
from bebop_dsl.tuning.config import TuneConfig
from bebop_dsl.tuning.tuner import Tuner
from tests.support.paths import FIXTURES, ROOT
from tests.support.paths import ROOT, FIXTURES
tree = json.load(open(sys.argv[1]))
cfg = TuneConfig(budget_evals=int(sys.argv[3]), validation_episodes=4, stop_success=None, n_initial=8)
Tuner(tree, sys.argv[2], cfg).run(resume=sys.argv[4] == "resume")
"""


def without_clock(run_dir):
    """The evaluation records of a journal without their wall-clock fields."""
    return [{k: v for k, v in r.to_json().items() if k not in ("elapsed", "seconds")}
            for r in RunFolder(run_dir).read_journal().evaluations]


@pytest.mark.slow
def test_kill_9_at_five_random_points_loses_and_repeats_nothing(tmp_path):
    """kill -9 a real run five times at seeded random points (some in the middle of an evaluation,
    some perhaps mid-write), resuming after each: every finished evaluation survives, none is
    run twice, and the resumed runs propose exactly what an uninterrupted run does."""
    tree = str(FIXTURES / "toy_lift.json")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    subprocess.run([sys.executable, "-c", SCRIPT, tree, str(tmp_path / "whole"), "30", "new"], env=env, check=True)
    expected = without_clock(tmp_path / "whole")
    rng = random.Random(19)
    run = tmp_path / "killed"
    journal = run / "journal.jsonl"
    mode = "new"
    for lines in sorted(rng.sample(range(2, 28), 5)):  # journal lines (header + evaluations) to wait for
        proc = subprocess.Popen([sys.executable, "-c", SCRIPT, tree, str(run), "400", mode], env=env)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and (not journal.exists() or journal.read_bytes().count(b"\n") < lines):
            time.sleep(0.01)
        time.sleep(rng.uniform(0.0, 0.2))  # somewhere in the next evaluation
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        survived = without_clock(run)
        assert len(survived) >= lines - 1
        assert survived == expected[: len(survived)]  # nothing lost, repeated or proposed differently
        mode = "resume"
    subprocess.run([sys.executable, "-c", SCRIPT, tree, str(run), "30", "resume"], env=env, check=True)
    assert without_clock(run)[:30] == expected


def test_an_interrupt_while_a_record_is_written_still_counts_that_record(tmp_path, monkeypatch):
    """Ctrl-C landing between the journal write and the bookkeeping must not leave the summary
    one evaluation short of the journal."""
    appended = []
    original = Journal.append

    def append_then_interrupt(self, record):
        original(self, record)
        appended.append(record.kind)
        if appended.count("evaluation") == 5:
            signal.raise_signal(signal.SIGINT)  # arrives right after the line is on disk

    monkeypatch.setattr(Journal, "append", append_then_interrupt)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    with pytest.raises(KeyboardInterrupt):
        Tuner(toy_tree(), tmp_path / "run", config()).run()
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["stopped"] == "interrupted"
    assert summary["evaluations"] == len(evaluations(tmp_path / "run")) == 5


@pytest.mark.slow
def test_sigterm_stops_a_cli_run_cleanly_and_resume_continues(tmp_path):
    """`kill PID` on `bebop tune` (e.g. a background run, which ignores Ctrl-C) ends it like
    Ctrl-C: exit 130, outputs written, the journal intact; --resume goes on from there."""
    tree = str(FIXTURES / "toy_lift.json")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = tmp_path / "stopped"
    command = [sys.executable, "-m", "bebop_dsl", "tune", tree, "--out", str(run), "--budget-evals", "400", "--quiet",
               "--design", "random"]  # a run that is not solved in its first evaluations
    proc = subprocess.Popen(command, env=env, stderr=subprocess.PIPE, text=True)
    journal = run / "journal.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not journal.exists() or journal.read_text().count("\n") < 6):
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and f"bebop tune --resume {run}" in stderr
    summary = json.loads((run / "summary.json").read_text())
    done = len(evaluations(run))
    assert summary["stopped"] == "interrupted" and summary["evaluations"] == done and 5 <= done < 400
    subprocess.run([sys.executable, "-m", "bebop_dsl", "tune", "--resume", str(run), "--budget-evals", str(done + 3),
                    "--quiet"], env=env, check=True, capture_output=True)
    assert [r[0] for r in evaluations(run)] == list(range(done + 3))


@pytest.mark.slow
def test_a_paired_run_resumes_exactly_and_plays_no_more_than_the_unpaired_one(tmp_path):
    """evaluation adaptive-paired: the best set's episodes are rebuilt from the journal on
    resume, so a run split in two is the run made at once."""
    Tuner(toy_tree(), tmp_path / "whole", config(evaluation="adaptive-paired")).run()
    Tuner(toy_tree(), tmp_path / "parts", config(evaluation="adaptive-paired", budget_evals=13)).run()
    Tuner(toy_tree(), tmp_path / "parts", config(evaluation="adaptive-paired")).run(resume=True)
    assert evaluations(tmp_path / "parts") == evaluations(tmp_path / "whole")
    journal = RunFolder(tmp_path / "whole").read_journal()
    assert journal.header.config["evaluation"] == "adaptive-paired"
    assert all(3 <= len(r.episodes) <= 20 for r in journal.evaluations[1:])


def test_a_racing_run_stops_each_set_at_the_failure_a_solution_may_not_have(tmp_path):
    """evaluation adaptive-race at a 95 % target: no set plays on past its second failure
    (once it has played three), some set stops there before 20 episodes, and a run
    split in two is the run made at once. Noisy observations make the toy's outcomes differ
    from seed to seed."""
    (tmp_path / "noise.yaml").write_text("perturbations:\n  - {kind: observation_noise, levels: [0.01]}\n")
    settings = dict(evaluation="adaptive-race", stop_success=0.95, randomize=str(tmp_path / "noise.yaml"))
    Tuner(toy_tree(), tmp_path / "whole", config(**settings)).run()
    Tuner(toy_tree(), tmp_path / "parts", config(**settings, budget_evals=13)).run()
    Tuner(toy_tree(), tmp_path / "parts", config(**settings)).run(resume=True)
    assert evaluations(tmp_path / "parts") == evaluations(tmp_path / "whole")
    played = [r.episodes for r in RunFolder(tmp_path / "whole").read_journal().evaluations]
    assert all(len(episodes) <= 3 or sum(not e["success"] for e in episodes[:-1]) <= 1 for episodes in played)
    assert any(len(episodes) < 20 and sum(not e["success"] for e in episodes) == 2 for episodes in played)

"""bench/suite.py: suite files checked with positions, its statistics against hand-checked
examples, and the table it makes of run folders with chosen figures (tests/support/toy_run.py)."""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from bebop_dsl.errors import BebopError
from bebop_dsl.bounds import wilson
from tests.support.paths import FIXTURES, ROOT
from tests.support.toy_run import make_figures_run

TOY = FIXTURES / "toy_lift.json"


@pytest.fixture(scope="module")
def suite():
    spec = importlib.util.spec_from_file_location("bench_suite", ROOT / "bench/suite.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def write_suite(tmp_path, text: str, name: str = "s.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


SUITE = f"""\
name: hand
title: A hand-checked suite
tasks: [{{tree: {TOY}, name: a}}, {{tree: {TOY}, name: b}}]
methods: [bebop-scratch, random]
repetitions: 3
budget_steps: 1000
"""


# --- statistics ------------------------------------------------------------------------------

def test_the_interquartile_mean_is_the_mean_of_the_middle_half(suite):
    assert suite.iqm([1, 2, 3, 4, 5, 6, 7, 8]) == 4.5  # (3 + 4 + 5 + 6) / 4
    assert suite.iqm([100, 200, 300, 400, 500, 1000]) == 350.0  # one trimmed from each end of six
    assert suite.iqm([5.0]) == 5.0


def test_the_bootstrap_resamples_within_each_task(suite):
    # Task a's runs all score 0, b's all 1: every stratified resample keeps two of each, so the
    # IQM of four is always 0.5 and the interval is a point (a pooled bootstrap would spread).
    assert suite.interval([[0.0, 0.0], [1.0, 1.0]]) == (0.5, 0.5, 0.5)
    # One task, runs 0 and 1: a resample is {0,0}, {0,1}, {1,0} or {1,1}, so its IQM (the mean of
    # two) is 0, 0.5 or 1 with probabilities 1/4, 1/2, 1/4, and the 95 % interval spans [0, 1].
    replicates = suite.stratified_bootstrap([[0.0, 1.0]])
    frequencies = [np.mean(replicates == v) for v in (0.0, 0.5, 1.0)]
    assert frequencies == pytest.approx([0.25, 0.5, 0.25], abs=0.04)
    assert suite.interval([[0.0, 1.0]]) == (0.5, 0.0, 1.0)
    # seeded: the same interval every time (a table made twice is the same table)
    assert suite.interval([[1.0, 4.0, 2.0], [8.0, 3.0]]) == suite.interval([[1.0, 4.0, 2.0], [8.0, 3.0]])


def test_a_performance_profile_weights_each_task_alike(suite):
    # τ 0.5: a has one run of two ≥ τ, b its one → (1/2 + 1) / 2; τ 0.95: a none, b its one → 1/2
    # (a pooled fraction of runs would say 2/3 and 1/3)
    assert suite.profile([[0.2, 0.9], [1.0]], [0.0, 0.5, 0.95]).tolist() == [1.0, 0.75, 0.5]


# --- the table -------------------------------------------------------------------------------

@pytest.fixture
def runs(tmp_path):
    """a: solved at 100, 200, 300; b: 400, 500 and one unsolved at the budget (1,003 steps used).
    random: a solved once, then unsolved, then stopped (interrupted at 250); b unsolved thrice."""
    root = tmp_path / "runs"
    plan = {("a", "bebop-scratch"): [dict(solved_at=100, heldout=(97, 100), confirmation=(99, 100)),
                                     dict(solved_at=200, heldout=(100, 100), confirmation=(100, 100)),
                                     dict(solved_at=300, heldout=(90, 100), confirmation=(100, 100))],
            ("b", "bebop-scratch"): [dict(solved_at=400, heldout=(95, 100), confirmation=(90, 100)),
                                     dict(solved_at=500, heldout=(99, 100)),
                                     dict(heldout=(40, 100))],
            ("a", "random"): [dict(solved_at=600, paper_solved_at=450, heldout=(80, 100)), dict(heldout=(10, 100)),
                              dict(stopped="interrupted", training_steps=250)],
            ("b", "random"): [dict(heldout=(0, 100)), dict(heldout=(5, 100)), dict(heldout=(0, 100))]}
    for (task, method), reps in plan.items():
        for rep, figures in enumerate(reps):
            make_figures_run(root / task / method / f"rep{rep}", seed=rep, budget=1000, **figures)
    return root


def rows(section: str) -> dict[tuple[str, str], list[str]]:
    table = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("| a |") or line.startswith("| b |"):
            table[(cells[0], cells[1])] = cells
    return table


def aggregates(section: str) -> dict[str, list[str]]:
    return {cells[0]: cells for line in section.splitlines()
            if (cells := [c.strip() for c in line.strip("|").split("|")])[0] in ("bebop-scratch", "random")
            and line.startswith("| ")}


@pytest.mark.slow
def test_a_row_gives_protocol_seeds_steps_and_held_out_success_with_its_bound(suite, tmp_path, runs):
    spec = suite.load_suite(write_suite(tmp_path, SUITE))
    section = suite.write_table(spec, runs, tmp_path / "RESULTS.md", commit="abc1234")
    a = rows(section)[("a", "bebop-scratch")]
    assert a[2] == "confirmed" and a[3] == "3/3" and a[4] == "100,000, 200,000, 300,000"
    assert a[5] == "3/3" and a[6] == "200" and a[7] == "100, 200, 300"
    # the confirmation figure's interval, and whether the held-out figure lies inside it: 97 % in
    # [94.6, 99.8] of 99/100 does, 90 % is below [96.4, 100.0] of 100/100
    assert a[9] == "99 % [94.6, 99.8] ✓, 100 % [96.4, 100.0] ✓, 100 % [96.4, 100.0] ✗"
    low = int(wilson(97, 100)[0] * 100)  # rounded down: 91
    assert a[10].startswith(f"97 % (≥ {low} %)") and low == 91
    pooled = wilson(97 + 100 + 90, 300)[0]
    assert a[11] == f"96 % (≥ {int(pooled * 100)} %) of 300"
    # an unsolved run counts at its budget, and the mean over it is a lower bound
    b = rows(section)[("b", "bebop-scratch")]
    assert b[5] == "2/3" and b[6] == "≥ 633" and b[7] == "400, 500, ≥ 1,000"
    assert b[9] == "90 % [82.6, 94.4] ↑, —, —"  # 95 % held out is above the interval of 90 of 100
    assert "runs on code abc1234" in section.lower()


def test_across_tasks_the_iqm_counts_unsolved_runs_at_the_budget_as_lower_bounds(suite, tmp_path, runs):
    spec = suite.load_suite(write_suite(tmp_path, SUITE))
    section = suite.write_table(spec, runs, tmp_path / "RESULTS.md")
    scratch = aggregates(section)["bebop-scratch"]
    assert scratch[1] == "6" and scratch[2] == "5/6"
    point, low, high = suite.interval([[100, 200, 300], [400, 500, 1000]])
    assert point == 350.0  # the six runs, b's unsolved one at its budget of 1,000
    assert scratch[3] == f"≥ 350 [≥ {low:,.0f}, ≥ {high:,.0f}]"
    h, hl, hh = suite.interval([[0.97, 1.0, 0.9], [0.95, 0.99, 0.4]])
    assert scratch[4] == f"{h * 100:.0f} % [{hl * 100:.0f} %, {hh * 100:.0f} %]"


def test_methods_are_compared_over_the_tasks_every_one_has_finished(suite, tmp_path, runs):
    """A peer run only on the easy task must not be set against bebop's figure over both: the
    across-task table then covers the tasks every method has finished runs of, and says which
    it left out."""
    import shutil

    shutil.rmtree(runs / "b" / "random")
    spec = suite.load_suite(write_suite(tmp_path, SUITE))
    section = suite.write_table(spec, runs, tmp_path / "RESULTS.md")
    assert "Over the 1 tasks every method has finished runs of (left out: b):" in section
    scratch, peer = aggregates(section)["bebop-scratch"], aggregates(section)["random"]
    assert scratch[1] == "3" and scratch[2] == "3/3"  # a's three runs only
    point, low, high = suite.interval([[100, 200, 300]])
    assert scratch[3] == f"{point:,.0f} [{low:,.0f}, {high:,.0f}]"
    assert peer[1] == "2"


@pytest.mark.slow
def test_a_stopped_run_is_shown_as_stopped_and_left_out_of_the_figures(suite, tmp_path, runs):
    spec = suite.load_suite(write_suite(tmp_path, SUITE))
    section = suite.write_table(spec, runs, tmp_path / "RESULTS.md")
    a = rows(section)[("a", "random")]
    assert a[3] == "2/3, 1 stopped" and a[7] == "600, ≥ 1,000, stopped at 250"
    assert a[5] == "1/2" and a[6] == "≥ 800" and a[8] == "450"  # the paper's rule: 450 on validation alone
    assert a[9].endswith(", —")  # no held-out figure for the stopped run
    assert aggregates(section)["random"][1] == "5"  # 2 of a, 3 of b


@pytest.mark.slow
def test_the_section_replaces_its_markers_and_nothing_else(suite, tmp_path, runs):
    spec = suite.load_suite(write_suite(tmp_path, SUITE))
    results = tmp_path / "RESULTS.md"
    results.write_text("# Results\n\nbefore\n\n<!-- suite:hand -->\nold rows\n<!-- /suite:hand -->\n\nafter\n",
                       encoding="utf-8")
    suite.write_table(spec, runs, results, commit="abc1234")
    once = results.read_text(encoding="utf-8")
    suite.write_table(spec, runs, results, commit="abc1234")
    assert results.read_text(encoding="utf-8") == once
    assert once.count("<!-- suite:hand -->") == 1 and once.count("<!-- /suite:hand -->") == 1
    assert "old rows" not in once and once.startswith("# Results\n\nbefore\n\n<!-- suite:hand -->\n")
    assert once.endswith("<!-- /suite:hand -->\n\nafter\n")
    assert (tmp_path / "suite-hand-curves.png").stat().st_size > 0
    assert (tmp_path / "suite-hand-profiles.png").stat().st_size > 0
    # a suite not yet in the file is added at its end
    fresh = tmp_path / "FRESH.md"
    fresh.write_text("# Results\n", encoding="utf-8")
    suite.write_table(spec, runs, fresh)
    assert fresh.read_text(encoding="utf-8").startswith("# Results\n\n<!-- suite:hand -->\n")


@pytest.mark.slow
def test_repetitions_on_the_same_training_seeds_are_flagged(suite, tmp_path):
    root = tmp_path / "runs"
    for task in ("a", "b"):
        for method in ("bebop-scratch", "random"):
            for rep in range(3):
                make_figures_run(root / task / method / f"rep{rep}", seed=rep, solved_at=100, heldout=(100, 100),
                                 protocol="paper", train_seed=100)
    section = suite.write_table(suite.load_suite(write_suite(tmp_path, SUITE)), root, tmp_path / "RESULTS.md")
    a = rows(section)[("a", "bebop-scratch")]
    assert a[2] == "paper" and a[4] == "100, 100, 100 (**not distinct**)"


# --- suite files -----------------------------------------------------------------------------

def test_the_shipped_suites_read(suite):
    suites = {path.stem: suite.load_suite(path) for path in sorted((ROOT / "bench/suites").glob("*.yaml"))}
    assert set(suites) >= {"seven", "peers", "metaworld", "fetch"}
    assert [t.name for t in suites["seven"].tasks] == ["lift", "pnp", "stack", "nut", "peg", "door", "cleanup"]
    assert suites["peers"].methods == ("bebop-scratch", "optuna-tpe", "smac", "cmaes", "random")
    assert len(suites["metaworld"].tasks) == 25 and len(suites["fetch"].tasks) == 4
    assert all(t.domain.name == "manipulation.bdl" for t in suites["metaworld"].tasks + suites["fetch"].tasks)
    assert suites["metaworld"].tasks[0].name == "metaworld-assembly"


@pytest.mark.parametrize("text, where, problem", [
    ("name: s\ntasks: [lift]\nmethods: [bebop-scratch, bebop-fast]\n", "3:26", "unknown method 'bebop-fast'"),
    ("name: s\ntasks: [lift, nowhere]\nmethods: [random]\n", "2:15", "unknown task 'nowhere'"),
    ("name: s\ntasks: [tasks/none.goal]\nmethods: [random]\n", "2:9", "no such file: tasks/none.goal"),
    ("name: s\ntasks: [lift]\nmethods: [random]\nrepetitions: 0\n", "4:14", "repetitions is an integer ≥ 1"),
    ("name: s\ntasks: [lift]\nmethods: [random]\nprotocol: strict\n", "4:11", "protocol is confirmed or paper"),
    ("name: s\ntasks: [lift]\nmethods: [random]\nname: t\n", "4:1", "name is set twice (first on line 1)"),
    ("name: s\ntasks: [lift]\nmethods: [random]\nbudget: 5\n", "4:1", "unknown key 'budget'"),
    ("name: s\ntasks: [{goal: tasks/lift.goal, colour: red}]\nmethods: [random]\n", "2:33", "unknown key 'colour'"),
    ("name: s\ntasks: [paper-lift]\nmethods: [bebop-scratch]\n", "2:9", "bebop-scratch reads no task-file default"),
    ("name: s\nmethods: [random]\n", "1:1", "a suite needs tasks"),
    ("name: [s\n", "2:1", "invalid YAML"),
])
def test_a_bad_suite_file_is_an_error_at_its_line_and_column(suite, tmp_path, text, where, problem):
    path = write_suite(tmp_path, text)
    with pytest.raises(BebopError) as err:
        suite.load_suite(path)
    assert f"{path}:{where}: error: {problem}" in err.value.render()


# --- running ---------------------------------------------------------------------------------

@pytest.mark.slow
def test_run_skips_finished_runs_and_resumes_a_stopped_one(tmp_path):
    spec = write_suite(tmp_path, f"name: toy\ntasks: [{{tree: {TOY}, name: toy}}]\nmethods: [bebop-scratch]\n"
                                 "repetitions: 2\nbudget_steps: 300\nconfirmation_episodes: 5\nheldout_episodes: 5\n")
    runs = tmp_path / "runs"

    def run():
        done = subprocess.run([sys.executable, str(ROOT / "bench/suite.py"), "run", str(spec), "--runs", str(runs)],
                              capture_output=True, text=True, cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)))
        assert done.returncode == 0, done.stdout + done.stderr
        return {line.split()[0]: " ".join(line.split()[1:]) for line in done.stdout.splitlines()}

    assert [status.split(",")[0] for status in run().values()] == ["started", "started"]
    first = json.loads((runs / "toy/bebop-scratch/rep1/journal.jsonl").read_text().splitlines()[1])
    assert first["episodes"][0]["seed"] == 200_000  # repetition 1's own training seeds
    (runs / "toy/bebop-scratch/rep1/summary.json").unlink()  # as after kill -9
    statuses = run()
    assert statuses["toy/bebop-scratch/rep0"] == "skipped (finished)"
    assert statuses["toy/bebop-scratch/rep1"].startswith("resumed")
    assert (runs / "toy/bebop-scratch/rep1.commits").read_text().count("\n") == 2


def test_a_terminated_runner_stops_its_runs_too(tmp_path):
    """`kill RUNNER` (SIGTERM) used to leave its bebop tune children running on, holding their
    run folders' locks, so the next runner could not resume them; now they are stopped as by
    Ctrl-C: their journal stops growing and they read as stopped runs."""
    import signal
    import time

    spec = write_suite(tmp_path, f"name: toy\ntasks: [{{tree: {TOY}, name: toy}}]\nmethods: [random]\n"
                                 "repetitions: 1\nbudget_steps: 10000000\n")
    runs = tmp_path / "runs"
    journal = runs / "toy/random/rep0/journal.jsonl"
    runner = subprocess.Popen([sys.executable, str(ROOT / "bench/suite.py"), "run", str(spec), "--runs", str(runs)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT,
                              env=dict(os.environ, PYTHONPATH=str(ROOT)))
    try:
        deadline = time.monotonic() + 120
        while not (journal.exists() and journal.read_text().count("\n") >= 3):
            assert time.monotonic() < deadline and runner.poll() is None, runner.stdout.read() if runner.poll() else ""
            time.sleep(0.2)
        runner.send_signal(signal.SIGTERM)
        out, _ = runner.communicate(timeout=120)
    finally:
        if runner.poll() is None:
            runner.kill()
    assert runner.returncode == 130, out
    assert "toy/random/rep0" in out and "stopped after" in out
    size = journal.stat().st_size
    time.sleep(1.5)
    assert journal.stat().st_size == size  # nothing is tuning on
    summary = json.loads((runs / "toy/random/rep0/summary.json").read_text())
    assert "interrupt" in summary["stopped"]


def test_a_reference_puts_the_suites_own_figures_beside_the_tuned_trees(suite, tmp_path):
    root = tmp_path / "runs"
    for rep in range(2):
        make_figures_run(root / "a" / "bebop-scratch" / f"rep{rep}", seed=rep, budget=1000, solved_at=100,
                         heldout=(99, 100), validation_steps=[40, 60] if rep == 0 else None)
    reference = tmp_path / "ref.json"
    reference.write_text(json.dumps({"label": "expert", "source": "hand-written", "tasks": {
        "a": {"success_rate": 0.9, "mean_steps": 75.4}}}), encoding="utf-8")
    text = f"name: r\ntasks: [{{tree: {TOY}, name: a}}]\nmethods: [bebop-scratch]\nrepetitions: 2\n" \
           f"budget_steps: 1000\nreference: {reference}\n"
    section = suite.write_table(suite.load_suite(write_suite(tmp_path, text)), root, tmp_path / "RESULTS.md")
    line = next(x for x in section.splitlines() if x.startswith("| a | 100 %"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    # the first run validated on two episodes of 40 and 60 steps; the second recorded none
    assert cells[1:5] == ["100 %, —", "50, —", "90 %", "75"]
    assert "Beside the expert (hand-written)" in section


def test_the_headline_has_a_row_per_suite_with_its_across_task_figures(suite, tmp_path, runs):
    (tmp_path / "all").mkdir()
    (runs).rename(tmp_path / "all" / "hand")  # a suite's runs sit under its name
    spec = suite.load_suite(write_suite(tmp_path, SUITE))
    section = suite.write_headline([spec], tmp_path / "all", tmp_path / "RESULTS.md")
    scratch = next(line for line in section.splitlines() if "| bebop-scratch |" in line)
    cells = [c.strip() for c in scratch.strip("|").split("|")]
    # a is solved in all three repetitions, b in two of three: one task solved every time
    assert cells[2:5] == ["2", "1", "5/6"]
    assert cells[5].startswith("≥ ")  # an unsolved run counts at its budget: a lower bound
    assert "<!-- suite:headline -->" in (tmp_path / "RESULTS.md").read_text()

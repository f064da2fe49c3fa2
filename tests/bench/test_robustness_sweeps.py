"""bench/robustness.py: a sweeps file run on the toy world's tree and written into a results page
between its markers (idempotent), with the disturbed episodes counted per level."""
from __future__ import annotations

import importlib.util
import json
import shutil
import sys

import pytest

from tests.support.paths import FIXTURES, ROOT

PERTURB = """\
perturbations:
  - {kind: observation_noise, levels: [0, 0.02]}
  - {kind: displace, object: cube, direction: [1, 0, 0], at: 1, levels: [0, 2]}
"""


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_robustness", ROOT / "bench/robustness.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_sweeps_are_run_once_and_tabulated_between_the_markers(bench, tmp_path, capsys):
    (tmp_path / "runs" / "toy" / "rep0").mkdir(parents=True)
    shutil.copyfile(FIXTURES / "toy_lift.json", tmp_path / "runs" / "toy" / "rep0" / "tuned.json")
    (tmp_path / "p.yaml").write_text(PERTURB)
    (tmp_path / "sweeps.yaml").write_text(
        f"episodes: 4\nsweeps:\n  - {{name: toy, title: The toy, run: toy/rep0, perturb: {tmp_path / 'p.yaml'}}}\n"
        "  - {name: later, run: missing/rep0, perturb: p.yaml}\n")
    sweeps = bench.load_sweeps(tmp_path / "sweeps.yaml")
    assert bench.run(sweeps, tmp_path / "runs", tmp_path / "out") == 1  # the second has no run folder
    document = json.loads((tmp_path / "out" / "toy" / "robustness.json").read_text())
    assert document["seeds"] == {"first": 50000, "episodes": 4}

    results = tmp_path / "RESULTS.md"
    results.write_text("# Results\n\n<!-- robustness -->\nold\n<!-- /robustness -->\n\nafter\n")
    section = bench.table(sweeps, tmp_path / "out", results)
    lines = section.splitlines()
    assert lines[0] == "### The toy" and "Not run yet (`missing/rep0`, `p.yaml`)." in lines
    rows = [line for line in lines if line.startswith("| displace cube")]
    assert len(rows) == 2
    nominal, moved = rows
    assert "| 0 (nominal) | closed |" in nominal and nominal.split("|")[7].strip() == ""
    assert "| 2 | closed |" in moved and moved.split("|")[7].strip() == "4"  # displaced in every episode
    noise = next(r for r in document["rows"] if r["perturbation"] == "observation_noise" and r["level"] == 0.02)
    assert f"| {noise['successes']}/4 ({noise['success_rate']:.0%}) |" in section
    text = results.read_text()
    assert "old" not in text and text.endswith("<!-- /robustness -->\n\nafter\n")
    assert (tmp_path / "robustness-toy.png").read_bytes()[:4] == b"\x89PNG"
    bench.table(sweeps, tmp_path / "out", results)
    assert results.read_text() == text

    capsys.readouterr()
    bench.run(sweeps, tmp_path / "runs", tmp_path / "out")
    assert "toy                          skipped (done)" in capsys.readouterr().out


@pytest.mark.parametrize("text, problem", [
    ("sweeps: []\n", "a non-empty list `sweeps`"),
    ("sweeps:\n  - {name: a, run: r}\n", "needs `name`, `run` and `perturb`"),
    ("sweeps:\n  - {name: a, run: r, perturb: p, oops: 1}\n", "unknown key(s) oops"),
    ("sweeps:\n  - {name: a, run: r, perturb: p}\n  - {name: a, run: r, perturb: p}\n", "used twice"),
    ("episodes: 0\nsweeps:\n  - {name: a, run: r, perturb: p}\n", "`episodes` is a whole number"),
    ("sweeps:\n  - {name: a, run: r, perturb: p, randomize: [1, 2]}\n", "s.yaml:2:46: error: `randomize` is a text"),
    ("sweeps:\n  - {name: a, run: r, perturb: p, randomize: nothere.yaml}\n",
     "s.yaml:2:46: error: no perturbation file 'nothere.yaml'"),
    ("sweeps:\n  - {name: a, run: r, perturb: p, open_loop: 3}\n", "s.yaml:2:46: error: `open_loop` is true or false"),
])
def test_bad_sweeps_files_are_refused(bench, tmp_path, text, problem):
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(SystemExit) as err:
        bench.load_sweeps(tmp_path / "s.yaml")
    assert problem in str(err.value)


def test_a_randomize_sweep_tunes_under_the_variation_and_tables_both_trees(bench, tmp_path, capsys):
    """`randomize: FILE` tunes the run's tree again under the file (the run's own config.yaml,
    the file's content in the new journal), sweeps both final trees, and lists each level twice."""
    from bebop_dsl.tuning.config import TuneConfig
    from bebop_dsl.tuning.run_folder import RunFolder
    from bebop_dsl.tuning.tuner import Tuner

    nominal = tmp_path / "runs" / "toy" / "rep0"
    tree = json.loads((FIXTURES / "toy_lift.json").read_text())
    Tuner(tree, nominal, TuneConfig(budget_evals=3, validation_episodes=2, search="random", stop_success=None,
                                    heldout_episodes=0)).run()
    (tmp_path / "p.yaml").write_text(PERTURB)
    hardest = "perturbations:\n  - {kind: observation_noise, levels: [0.02]}\n"
    (tmp_path / "hard.yaml").write_text(hardest)
    (tmp_path / "sweeps.yaml").write_text(
        f"episodes: 3\nsweeps:\n  - {{name: toy, run: toy/rep0, perturb: {tmp_path / 'p.yaml'}, "
        f"randomize: {tmp_path / 'hard.yaml'}}}\n")
    sweeps = bench.load_sweeps(tmp_path / "sweeps.yaml")
    assert bench.run(sweeps, tmp_path / "runs", tmp_path / "out") == 0
    tuned = RunFolder(tmp_path / "out" / "toy" / "tuned").read_journal()
    assert tuned.header.config["randomize_content"] == hardest
    assert tuned.header.config["budget_evals"] == 3 and tuned.header.config["search"] == "random"
    assert (tmp_path / "out" / "toy" / "randomized" / "robustness.json").exists()

    results = tmp_path / "RESULTS.md"
    results.write_text("<!-- robustness -->\n<!-- /robustness -->\n")
    section = bench.table(sweeps, tmp_path / "out", results)
    assert "| perturbation | level | loop | tuned | success |" in section
    noisy = [line for line in section.splitlines() if line.startswith("| observation_noise | 0.02 |")]
    assert [line.split("|")[4].strip() for line in noisy] == ["nominal", "randomized"]
    assert "tuned from scratch under" in section

    capsys.readouterr()
    bench.run(sweeps, tmp_path / "runs", tmp_path / "out")
    assert "skipped (done)" in capsys.readouterr().out

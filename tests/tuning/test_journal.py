"""The journal: append, read, a crash in the middle of a write, and damaged lines."""
import json

import pytest

from bebop_dsl.errors import BebopError
from bebop_dsl.tuning.journal import Journal

HEADER = {"kind": "header", "format": "bebop-journal", "version": 1, "tree_sha256": "0" * 64, "config": {},
          "parameters": ["x"]}


def evaluation(index: int) -> dict:
    return {"kind": "evaluation", "index": index, "stage": 0, "params": {"x": 0.5}, "value": 1.0, "steps": 10,
            "cum_steps": 10 * (index + 1), "validation": None, "episodes": [], "elapsed": 0.1}


def test_journal_survives_a_torn_last_line(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    journal.append(HEADER)
    journal.append(evaluation(0))
    with open(journal.path, "a") as f:
        f.write('{"kind": "evaluation", "ind')  # a crash in the middle of a write
    contents = journal.read()
    assert [r["kind"] for r in contents.records] == ["header", "evaluation"]
    assert contents.torn == b'{"kind": "evaluation", "ind'
    journal.repair_torn_tail()  # what --resume does before it appends again
    journal.append(evaluation(1))
    assert [r.get("index") for r in journal.read().records] == [None, 0, 1]
    assert (tmp_path / "journal.jsonl.torn").read_bytes() == b'{"kind": "evaluation", "ind\n'  # kept aside


def lines_with(damage):
    lines = [json.dumps(HEADER)] + [json.dumps(evaluation(i)) for i in range(4)]
    return damage(lines)


@pytest.mark.parametrize("damage, line, problem", [
    (lambda ls: ["{not json"] + ls[1:], 1, "it is not JSON"),
    (lambda ls: [json.dumps(evaluation(0))] + ls[1:], 1, "first line of a journal is its header"),
    (lambda ls: [json.dumps({k: v for k, v in HEADER.items() if k != "config"})] + ls[1:], 1, "config is missing or not an object"),
    (lambda ls: ls[:2] + ["null"] + ls[2:], 3, "it is not JSON"),
    (lambda ls: ls[:2] + ["[1, 2]"] + ls[2:], 3, "it is not JSON"),
    (lambda ls: ls[:2] + ['{"kind": "evaluation", "index": 1}'] + ls[3:], 3, "stage is missing or not an integer"),
    (lambda ls: ls[:3] + ls[2:], 4, "index 1 where 2 was expected"),
    (lambda ls: ls[:2] + ls[3:], 3, "index 2 where 1 was expected"),
    (lambda ls: ls[:2] + ["", *ls[2:]], 3, "it is not JSON"),
    (lambda ls: ls[:2] + [ls[2].replace('"value": 1.0', '"value": NaN')] + ls[3:], 3, "finite numbers only"),
    (lambda ls: ls[:2] + [ls[2].replace('"value": 1.0', '"value": 1e400')] + ls[3:], 3, "finite numbers only"),
    (lambda ls: ls[:2] + [ls[2].replace('"episodes": []', '"episodes": [{"seed": 1}]')] + ls[3:], 3,
     "episodes[0].steps is missing or not an integer"),
    (lambda ls: ls[:2] + [ls[2].replace('"validation": null', '"validation": {"episodes": 1}')] + ls[3:], 3,
     "validation.success_rate is missing"),
    (lambda ls: ls[:2] + [ls[2].replace('"kind": "evaluation"', '"kind": "header"')] + ls[3:], 3, "kind 'header'"),
])
def test_a_damaged_line_is_refused_at_its_number_and_nothing_changes(tmp_path, damage, line, problem):
    journal = Journal(tmp_path / "journal.jsonl")
    journal.path.write_text("\n".join(lines_with(damage)) + "\n")
    before = journal.path.read_bytes()
    for read in (journal.read, journal.repair_torn_tail):
        with pytest.raises(BebopError) as err:
            read()
        assert f"journal.jsonl:{line}:1: error: line {line} is damaged" in err.value.render()
        assert problem in err.value.render()
    assert journal.path.read_bytes() == before
    assert not (tmp_path / "journal.jsonl.torn").exists()


def test_a_last_line_missing_only_its_newline_is_a_finished_record(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    journal.path.write_text(json.dumps(HEADER) + "\n" + json.dumps(evaluation(0)))
    assert [r["kind"] for r in journal.read().records] == ["header", "evaluation"]
    assert journal.repair_torn_tail() == 0 and journal.path.read_text().endswith("}\n")

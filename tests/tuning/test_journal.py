"""The journal: append, read, and a crash in the middle of a write."""
from bebop_dsl.tuning.journal import Journal


def test_journal_survives_a_torn_last_line(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    journal.append({"kind": "header"})
    journal.append({"kind": "evaluation", "index": 0})
    with open(journal.path, "a") as f:
        f.write('{"kind": "evaluation", "ind')  # a crash in the middle of a write
    contents = journal.read()
    assert [r["kind"] for r in contents.records] == ["header", "evaluation"]
    assert contents.torn == b'{"kind": "evaluation", "ind'
    journal.repair_torn_tail()  # what --resume does before it appends again
    journal.append({"kind": "evaluation", "index": 1})
    assert [r.get("index") for r in journal.read().records] == [None, 0, 1]
    assert (tmp_path / "journal.jsonl.torn").read_bytes() == b'{"kind": "evaluation", "ind\n'  # kept aside

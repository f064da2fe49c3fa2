"""The run records: each kind reads back to exactly what was written, older records still read,
and a damaged record says what is wrong with it."""
import json

import pytest

from bebop_dsl.tuning.records import (Batch, BatchResult, Evaluation, Header, HeldOut, RecordError, SuccessRate,
                                      Summary, Validation, record_from_json)

HEADER = {"kind": "header", "format": "bebop-journal", "version": 1, "tree_sha256": "0" * 64,
          "config": {"seed": 0, "search": "bo"}, "parameters": ["x", "n", "mode"]}
EPISODE = {"seed": 100, "status": "success", "steps": 10, "reward": 0.9, "dense_reward": 0.8, "affordance_penalty": 0.0,
           "success": True, "fault": None, "failed_node": None, "calls": [["n3", "grasp", 10, 1.0]],
           "goal_success": True, "env_success": None}
VALIDATION = {"episodes": 2, "success_rate": 0.5, "goal_success_rate": 0.5, "mean_reward": 1.25,
              "mean_dense_reward": 0.75, "mean_steps": 12.0, "total_steps": 24, "faults": 1,
              "seeds": [{"seed": 1337, "success": True, "reward": 1.0, "steps": 10, "status": "success", "fault": None},
                        {"seed": 1338, "success": False, "reward": 0.5, "steps": 14, "status": "failure",
                         "fault": "reach: unreachable"}]}
EVALUATION = {"kind": "evaluation", "index": 3, "stage": 0, "params": {"x": 0.1, "n": 3, "mode": "fast"},
              "value": -1.0000000000000002, "steps": 10, "cum_steps": 40, "validation": VALIDATION,
              "episodes": [EPISODE], "elapsed": 12.5, "seconds": {"suggest": 0.0123, "validation": 1.5},
              "batch": 3, "slot": 0}
BATCH = {"kind": "batch", "first": 3, "stage": 0, "params": [{"x": 0.1}, {"x": 0.30000000000000004}], "best": None}
RESULT = {"kind": "result", "first": 3, "slot": 1, "episodes": [EPISODE]}
SUMMARY = {"stopped": "evaluation budget reached (4)", "evaluations": 4, "training_steps": 40, "wall_seconds": 12.5,
           "best_training_reward": -1.0000000000000002, "best_validation": VALIDATION, "steps_to_95": None,
           "solved": False, "best_params": {"x": 0.1, "n": 3, "mode": "fast"}}

CONFIRMED = dict(EVALUATION, confirmation=dict(VALIDATION, seeds=[dict(VALIDATION["seeds"][0], seed=20000),
                                                                   dict(VALIDATION["seeds"][1], seed=20001)]),
                 seconds={"suggest": 0.0123, "validation": 1.5, "confirmation": 7.25})
RATE = {"successes": 97, "episodes": 100, "success_rate": 0.97, "low": 0.9154806357094724, "high": 0.9897454759759611,
        "first_seed": 20000}
CANDIDATE = {"evaluation": 3, "steps": 40, "validation": dict(RATE, successes=20, episodes=20, success_rate=1.0),
             "confirmation": RATE}
PROTOCOL_SUMMARY = dict(SUMMARY, protocol="confirmed", steps_to_confirmed=40, solved=True, confirmed=CANDIDATE,
                        candidates=[CANDIDATE], heldout=dict(RATE, first_seed=50000))
HELDOUT = {"kind": "heldout", "evaluations": 4, "params": {"x": 0.1}, "result": VALIDATION,
           "success": SuccessRate.of(1, 2, 1337).to_json()}


def line(data: dict) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


@pytest.mark.parametrize("data", [EVALUATION, dict(EVALUATION, validation=None),
                                  {k: v for k, v in EVALUATION.items() if k not in ("seconds", "batch", "slot")},
                                  BATCH, dict(BATCH, best=0.25), RESULT, CONFIRMED])
def test_a_record_reads_back_to_the_line_it_was_written_as(data):
    assert line(record_from_json(json.loads(line(data))).to_json()) == line(data)


def test_header_and_summary_read_back_exactly():
    assert line(Header.from_json(HEADER).to_json()) == line(HEADER)
    summary = Summary.from_json(SUMMARY)
    assert line(summary.to_json()) == line(SUMMARY) and not summary.solved
    assert Summary.from_json(dict(SUMMARY, steps_to_95=30, solved=True)).solved


def test_the_protocol_s_records_read_back_exactly():
    summary = Summary.from_json(PROTOCOL_SUMMARY)
    assert line(summary.to_json()) == line(PROTOCOL_SUMMARY) and summary.solved
    assert summary.confirmed.confirmation.rate == 0.97 and summary.heldout.first_seed == 50000
    # solved follows the protocol: a paper-rule 95 % alone does not make a confirmed run solved
    assert not Summary.from_json(dict(PROTOCOL_SUMMARY, steps_to_confirmed=None, steps_to_95=30)).solved
    assert Summary.from_json(dict(PROTOCOL_SUMMARY, protocol="paper", steps_to_95=30)).solved
    heldout = HeldOut.from_json(HELDOUT)
    assert line(heldout.to_json()) == line(HELDOUT) and heldout.rate() == SuccessRate.of(1, 2, 1337)
    record = Evaluation.from_json(CONFIRMED)
    assert record.confirmation.rate().first_seed == 20000 and record.seconds.confirmation == 7.25


def test_typed_fields():
    record = Evaluation.from_json(EVALUATION)
    assert record.validation.seeds[1].fault == "reach: unreachable" and record.seconds.suggest == 0.0123
    assert record.params["n"] == 3 and isinstance(record.params["n"], int)
    assert Batch.from_json(BATCH).params[1] == {"x": 0.30000000000000004}
    assert BatchResult.from_json(RESULT).episodes[0]["calls"] == [["n3", "grasp", 10, 1.0]]


def test_records_older_code_wrote_still_read():
    """Before the header's version, the timings and the full validation figures were written."""
    header = Header.from_json({k: v for k, v in HEADER.items() if k != "version"})
    assert header.version == 1 and header.parameters == ("x", "n", "mode")
    validation = {k: VALIDATION[k] for k in ("episodes", "success_rate", "mean_dense_reward", "seeds")}
    old = {k: v for k, v in EVALUATION.items() if k not in ("seconds", "batch", "slot")}
    record = Evaluation.from_json(dict(old, validation=validation))
    assert record.seconds is None and record.batch is None and record.validation.faults is None
    assert set(record.to_json()) == set(old) and set(record.validation.to_json()) == set(validation)
    assert Batch.from_json({k: v for k, v in BATCH.items() if k != "best"}).best is None


@pytest.mark.parametrize("parse, data, problem", [
    (Header.from_json, dict(HEADER, format="other"), "the first line of a journal is its header"),
    (Header.from_json, {k: v for k, v in HEADER.items() if k != "config"}, "config is missing or not an object"),
    (record_from_json, dict(HEADER), "kind 'header' where an evaluation record was expected"),
    (record_from_json, {"kind": "evaluation", "index": 1}, "stage is missing or not an integer"),
    (record_from_json, dict(EVALUATION, value=True), "value is missing or not an integer or a number"),
    (record_from_json, dict(EVALUATION, episodes=[{"seed": 1}]), "episodes[0].steps is missing or not an integer"),
    (record_from_json, dict(EVALUATION, validation={"episodes": 1}), "validation.success_rate is missing"),
    (record_from_json, dict(EVALUATION, validation=dict(VALIDATION, faults=0.5)), "validation.faults is not an integer"),
    (record_from_json, dict(EVALUATION, params={"x": None}), "params.x is None, not a number or a string"),
    (record_from_json, dict(EVALUATION, seconds={"suggest": 1}), "seconds.validation is missing"),
    (record_from_json, dict(BATCH, params=[1]), "params of a batch is not a list of objects"),
    (record_from_json, dict(BATCH, best="high"), "best is not a number"),
    (record_from_json, dict(RESULT, slot=None), "slot is missing or not an integer"),
    (Summary.from_json, [], "the record is not an object"),
    (Summary.from_json, dict(PROTOCOL_SUMMARY, protocol="strict"), "protocol is not one of confirmed, paper"),
    (Summary.from_json, dict(PROTOCOL_SUMMARY, heldout=dict(RATE, successes=101)),
     "heldout.successes is not between 0 and episodes"),
    (Summary.from_json, dict(PROTOCOL_SUMMARY, confirmed=dict(CANDIDATE, confirmation={"successes": 1})),
     "confirmed.confirmation.episodes is missing"),
    (record_from_json, dict(CONFIRMED, validation=None), "confirmation without a validation"),
    (HeldOut.from_json, dict(HELDOUT, result={"episodes": 2}), "result.success_rate is missing"),
    (Summary.from_json, dict(SUMMARY, steps_to_95=9.5), "steps_to_95 is not an integer"),
    (Validation.from_json, dict(VALIDATION, seeds=[dict(VALIDATION["seeds"][0], fault=3)]),
     "validation.seeds[0].fault is not a string"),
    # the final tree is ranked by these figures: a hand-edited count must not pass
    (Validation.from_json, dict(VALIDATION, episodes=0, seeds=[]), "validation.episodes is not the number of its seeds"),
    (Validation.from_json, dict(VALIDATION, episodes=len(VALIDATION["seeds"]) + 1),
     "validation.episodes is not the number of its seeds"),
    (Validation.from_json, dict(VALIDATION, success_rate=1.5), "validation.success_rate is not between 0 and 1"),
])
def test_a_damaged_record_says_what_is_wrong(parse, data, problem):
    with pytest.raises(RecordError) as err:
        parse(data)
    assert str(err.value).startswith(problem)

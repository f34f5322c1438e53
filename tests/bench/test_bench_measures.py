"""The registered benchmark measures (finder.bench.measures) and the typed outcome record."""

import pytest

from finder.bench.measures import (
    LOC_ERR,
    MEASURES,
    QA_ACC,
    S_ACC,
    S_AT,
    T_ACC_BACKREF,
    TEMP_ERR_MEDIAN,
    Rate,
    measure,
    register_measure,
)
from finder.bench.metrics import Outcome, OutcomeExtra


def _o(qid, dist, correct=True):
    return Outcome(
        query_id=qid, scene="s", method="m", split="hard", category="mug", status="found",
        distance=dist, category_correct=correct,
    )  # fmt: skip


def test_every_measure_is_registered_once_under_its_key():
    assert list(MEASURES) == [
        "S@0.5", "S@1", "S@3", "loc_err", "s_acc", "t_acc", "t_acc_backref", "qa_acc", "qa_acc_temporal",
        "qa_acc_non_temporal", "pos_err_m", "temp_err_min", "temp_err_when_last_seen_min", "temp_err_median_min",
    ]  # fmt: skip
    assert all(m.key == k and m.doc and m.label for k, m in MEASURES.items())
    assert measure("S@1") is S_AT[1.0]
    with pytest.raises(ValueError):
        register_measure(Rate(key="S@1", label="S@1", doc="twice"))


def test_retrieval_measures_hand_computed():
    outs = [_o("a", 0.2), _o("b", 0.7), _o("c", 2.0), _o("d", 0.1, correct=False), _o("e", None)]
    assert S_AT[0.5](outs) == pytest.approx(20.0) and S_AT[1.0](outs) == pytest.approx(40.0)
    assert S_AT[3.0](outs) == pytest.approx(60.0)
    assert LOC_ERR(outs) == pytest.approx(0.45)  # over the S@1 successes only
    assert S_AT[1.0]([]) is None and LOC_ERR([_o("c", 2.0)]) is None
    assert S_AT[1.0].format(200 / 3) == "66.67" and LOC_ERR.format(0.45) == "0.450" and LOC_ERR.format(None) == "--"
    assert LOC_ERR.short == "Err" and S_AT[0.5].short == ""


def test_task_measures_hand_computed():
    from types import SimpleNamespace as NS

    step = lambda ok, kind="describe": NS(correct=ok, kind=kind)  # noqa: E731
    chains = [NS(steps=[step(True), step(True, "refer")]), NS(steps=[step(True), step(False)])]
    assert S_ACC(chains) == pytest.approx(75.0) and S_ACC.share([step(False)]) == 0.0
    assert T_ACC_BACKREF(chains) == 100.0  # the one chain that refers back is all correct
    qs = [NS(correct=True, temp_err_min=3.0), NS(correct=False, temp_err_min=1.0), NS(correct=False, temp_err_min=None)]
    assert QA_ACC(qs) == pytest.approx(100 / 3) and TEMP_ERR_MEDIAN(qs) == 3.0  # the upper middle value


def test_outcome_extra_writes_only_what_is_set_and_keeps_unknown_keys():
    o = _o("a", 0.2)
    assert '"extra":{}' in o.model_dump_json()
    o2 = o.model_copy(update={"extra": OutcomeExtra(frames_per_loop=[], hint_kinds=["preference"])})
    assert o2.model_dump_json().endswith('"extra":{"frames_per_loop":[],"hint_kinds":["preference"]}}')
    line = o.model_dump_json().replace('"extra":{}', '"extra":{"object":"L0-mug-0","later":{"x":1}}')
    back = Outcome.model_validate_json(line)
    assert back.extra.object == "L0-mug-0" and back.model_dump_json() == line

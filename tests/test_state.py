import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from finder import state as S


def _target(name="mug", role="primary", **kw):
    return S.TargetSpec(name=name, role=role, phrases=[name, f"{name} cup"], **kw)


def _support(name="desk", mode="global"):
    return _target(
        name,
        "support",
        usage="disambiguate",
        relation=S.RelationSpec(type="on"),
        support_policy=S.SupportPolicy(semantic_type="anchor", execution_mode=mode, expected_value=0.7),
    )


def test_search_plan_round_trip_and_schema():
    plan = S.SearchPlan(
        primary=_target(),
        supports=[_support()],
        evidence_goals=["mug on desk"],
        scope_plan=S.ScopePlan(
            soft_scopes=[S.Scope(kind="room", name="office")], frame_budgets={"room:office": 120}, global_reserve=80
        ),
    )
    again = S.SearchPlan.from_json(plan.to_json())
    assert again == plan
    assert again.scope_plan.total_budget == 200
    schemas = S.json_schemas()
    assert set(schemas) >= {"SearchPlan", "JudgeDecision", "Verification", "FinderResult"}
    assert schemas["SearchPlan"]["additionalProperties"] is False


def test_two_primaries_rejected_naming_field():
    with pytest.raises(ValidationError, match=r"supports\[0\].*exactly one primary"):
        S.SearchPlan(primary=_target(), supports=[_target("cup")])


def test_expected_value_out_of_range_names_field():
    with pytest.raises(ValidationError, match="expected_value"):
        S.SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=1.7)


def test_unknown_execution_mode_rejected():
    with pytest.raises(ValidationError, match="execution_mode"):
        S.SupportPolicy(semantic_type="anchor", execution_mode="everywhere", expected_value=0.5)


def test_exactly_two_phrases():
    with pytest.raises(ValidationError, match="phrases"):
        S.TargetSpec(name="mug", role="primary", phrases=["mug"])
    with pytest.raises(ValidationError, match="phrases"):
        S.TargetSpec(name="mug", role="primary", phrases=["mug", "cup", "beaker"])


def test_support_target_requires_policy():
    with pytest.raises(ValidationError, match="support_policy"):
        S.TargetSpec(name="desk", role="support", phrases=["desk", "table"])


def test_unknown_field_rejected():
    with pytest.raises(ValidationError, match="colour"):
        S.TargetAttributes(colour="blue")


def test_accept_requires_selected_and_nan_rejected():
    with pytest.raises(ValidationError, match="selected"):
        S.JudgeDecision(action="accept", reason="clear winner")
    with pytest.raises(ValidationError, match="finite"):
        S.ResolvedObject(name="mug", position=(float("nan"), 0, 0))


def test_judge_decision_json_from_model_output():
    raw = json.dumps(
        {
            "action": "continue",
            "reason": "support not seen",
            "hints": {"phrase_policy": {"locked": True}, "preference": "routing"},
        }
    )
    d = S.JudgeDecision.from_json(raw)
    assert d.hints.phrase_policy.locked and d.hints.preference == "routing"


@given(st.integers(1, 12), st.integers(1, 12), st.integers(0, 2**31 - 1))
def test_mask_rle_round_trip(h, w, seed):
    rng = np.random.default_rng(seed)
    mask = rng.random((h, w)) < rng.random()
    rle = S.MaskRLE.encode(mask)
    assert np.array_equal(rle.decode(), mask)
    assert rle.area == int(mask.sum())
    assert S.MaskRLE.from_json(rle.to_json()) == rle

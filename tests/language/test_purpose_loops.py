"""A purpose reading across loops: the next serving categories when none of the last was seen
(``purpose.next_window``, ``hints.purpose_window``), and a detected label that serves the use
nearly as well answers (``purpose.serves_loosely``, ``facts.wrong_category``)."""

from __future__ import annotations

import pytest

from finder.config import FinderConfig
from finder.language import purpose as P
from finder.plan.hints import purpose_window
from finder.plan.rule_planner import RulePlanner
from finder.state import FinderRequest, LoopState, SearchPlan, TargetSpec
from finder.verify.facts import wrong_category

RANKING = [
    (0.50, "pot"),
    (0.46, "bowl"),
    (0.44, "plate"),
    (0.40, "cup"),
    (0.36, "mug"),
    (0.30, "kettle"),
    (0.1, "sofa"),
]
SOUP = "something to eat soup from"


@pytest.fixture
def ranking(monkeypatch: pytest.MonkeyPatch) -> None:
    P._category_scores.cache_clear()
    monkeypatch.setattr(P, "category_scores", lambda text, backend="auto": ("lexical", list(RANKING)))
    monkeypatch.setattr(P, "RETARGET_FLOORS", {"lexical": 0.25})
    monkeypatch.setattr(P, "LOOSE_MARGINS", {"lexical": 0.12})


def _primary(names: list[str], purpose: str = SOUP) -> TargetSpec:
    return TargetSpec(
        name=names[0], role="primary", phrases=[names[0], names[0] + "s"], any_of=names[1:], purpose=purpose
    )


def test_the_next_window_follows_the_ranking_above_the_floor(ranking: None) -> None:
    assert P.next_window(SOUP, ["pot", "bowl", "plate"]) == ["cup", "mug", "kettle"]
    assert P.next_window(SOUP, ["cup", "mug", "kettle"]) == []  # "sofa" is below the floor
    assert P.next_window(SOUP, ["bowl"]) == ["plate", "cup", "mug"]  # after the last one tried


def test_a_label_serves_loosely_within_the_margin_of_the_best(ranking: None) -> None:
    assert P.serves_loosely(SOUP, "plate")  # 0.44 >= 0.50 - 0.12
    assert P.serves_loosely(SOUP, "cup")  # 0.40 >= 0.38
    assert not P.serves_loosely(SOUP, "mug")  # 0.36 < 0.38
    assert not P.serves_loosely(SOUP, "sofa") and not P.serves_loosely(SOUP, "unknown thing")


def test_the_window_moves_on_only_when_nothing_of_it_was_seen_or_detected(ranking: None) -> None:
    first = ["pot", "bowl", "plate"]
    assert purpose_window(SOUP, first, None, [], {}, 0) == (first, None)  # the first loop
    prev = _primary(first)
    assert purpose_window(SOUP, first, prev, [], {}, 1) == (first, None)  # one empty loop may be its frames'
    assert purpose_window(SOUP, first, prev, ["bowl"], {}, 2) == (first, None)  # a bowl candidate was seen
    assert purpose_window(SOUP, first, prev, [], {"pot": 3}, 2) == (first, None)  # detected, no candidate yet
    # detected, but every candidate it formed is of another label ("pot" finding vases): moves on
    assert purpose_window(SOUP, first, prev, ["vase"], {"pot": 3}, 2)[0] == ["cup", "mug", "kettle"]
    # detected, and its candidates all rejected by the judge (another room): moves on too
    assert purpose_window(SOUP, first, prev, [], {"pot": 3}, 2, formed=True)[0] == ["cup", "mug", "kettle"]
    window, why = purpose_window(SOUP, first, prev, ["sofa"], {"pot": 0}, 2)
    assert window == ["cup", "mug", "kettle"]
    assert why is not None and "no pot / bowl / plate seen" in why and "cup / mug / kettle" in why
    last = _primary(["cup", "mug", "kettle"])
    assert purpose_window(SOUP, first, last, [], {}, 3) == (["cup", "mug", "kettle"], None)  # its second loop
    assert purpose_window(SOUP, first, last, [], {}, 4) == (["cup", "mug", "kettle"], None)  # none left: kept
    other = _primary(first, purpose="something to sit on")  # another query's plan: start over
    assert purpose_window(SOUP, first, other, [], {}, 2) == (first, None)


def test_a_serving_label_is_no_wrong_category_but_another_object_is(ranking: None) -> None:
    plan = SearchPlan(primary=_primary(["pot", "bowl", "plate"]))
    assert wrong_category("cup", plan) is None  # it serves the use nearly as well
    assert wrong_category("sofa", plan) is not None
    no_use = SearchPlan(primary=_primary(["pot", "bowl", "plate"], purpose=""))
    assert wrong_category("cup", no_use) is not None  # without a purpose, a cup is no pot


def test_the_planner_moves_to_the_next_categories_after_an_empty_loop(ranking: None) -> None:
    request = FinderRequest(query=SOUP)
    planner, config = RulePlanner(), FinderConfig()
    state = LoopState(request=request)
    first = planner.plan(request, state, None, config)
    assert first.primary.purpose == SOUP
    assert [first.primary.name, *first.primary.any_of] == ["pot", "bowl", "plate"]
    state.loop_index, state.previous_plan, state.previous_detections = 1, first, {"pot": 0}
    second = planner.plan(request, state, None, config)
    assert [second.primary.name, *second.primary.any_of] == ["pot", "bowl", "plate"]  # searched again first
    state.loop_index, state.previous_plan = 2, second
    third = planner.plan(request, state, None, config)
    assert [third.primary.name, *third.primary.any_of] == ["cup", "mug", "kettle"]
    assert any(e.kind == "reading" and "next serving" in e.text for e in planner.hint_effects)
    assert third.primary.alternatives == []


def test_a_window_seen_and_wholly_rejected_moves_on_at_once(ranking: None) -> None:
    first = ["pot", "bowl", "plate"]
    prev = _primary(first)
    # the pots seen were all rejected (another room): the next serving categories in loop 1 already
    window, why = purpose_window(SOUP, first, prev, [], {"pot": 2}, 1, formed=True, rejected_labels=["pot"])
    assert window == ["cup", "mug", "kettle"] and why is not None
    # an empty loop, or a rejected candidate of another category, waits PURPOSE_LOOPS loops as before
    assert purpose_window(SOUP, first, prev, [], {}, 1) == (first, None)
    assert purpose_window(SOUP, first, prev, [], {"pot": 2}, 1, formed=True, rejected_labels=["sofa"]) == (first, None)
    # one candidate of the window still standing keeps it
    assert purpose_window(SOUP, first, prev, ["bowl"], {"pot": 2}, 1, formed=True, rejected_labels=["pot"]) == (
        first,
        None,
    )

"""Describing tied candidates so a person can tell them apart, and reading the answer (issue 31),
on the shipped demo flat: two pillows (one in the bedroom, one in the living room), two apples."""

import pytest

from finder.api import Finder
from finder.clarify import AnswerError, make_pool, option_candidates, question_of
from finder.config import preset
from finder.evidence.describe import describe, room_words
from finder.find_cli import demo_scene_path
from finder.scene import load_scene


@pytest.fixture(scope="module")
def scene():
    return load_scene(demo_scene_path())


@pytest.fixture(scope="module")
def finder():
    return Finder(preset("adaptive").with_(ask="auto"))


@pytest.fixture(scope="module")
def asked(scene, finder):
    return finder.find(scene, "the pillow")


def _truth(scene, option):
    """The ground-truth object nearest an option's position."""
    import math

    return min(scene.objects, key=lambda o: math.dist(o.centroid, option.position))


def test_the_pillow_asks_one_question_with_two_described_options(scene, asked):
    assert asked.status == "needs_clarification" and len(asked.options) == 2
    q = asked.question
    assert q.startswith("Do you mean ") and q.endswith("?") and q.count("?") == 1
    assert [o.number for o in asked.options] == [1, 2]
    for o in asked.options:
        assert o.distinct and o.description.startswith("the ") and o.views
        assert _truth(scene, o).category == "pillow"
    assert asked.options[0].description in q  # the first says the noun, the later ones "one"
    assert "one" in q.split(" or ")[-1]


def test_every_option_description_selects_its_own_candidate_alone(scene, finder, asked):
    cands = option_candidates(asked, [o.candidate_key for o in asked.options])
    pool = make_pool(scene, finder.config, cands)  # stages rebuilt from the config: a fresh read
    for o in asked.options:
        reading = pool.read(o.description)
        assert reading.selected == [o.candidate_key], (o.description, reading)
        assert set(reading.excluded) == {c.key for c in cands} - {o.candidate_key}


def test_a_description_true_of_both_separates_neither(scene, finder, asked):
    cands = option_candidates(asked, [o.candidate_key for o in asked.options])
    pool = make_pool(scene, finder.config, cands)
    both = pool.read("the pillow")
    assert sorted(both.selected) == sorted(c.key for c in cands) and not both.excluded
    assert not any(pool.tells_apart("the pillow", c.key) for c in cands)


def test_answers_by_number_ordinal_and_free_words(scene, finder, asked):
    first, second = asked.options
    assert finder.answer(scene, asked, "2").candidate_key == second.candidate_key
    assert finder.answer(scene, asked, 1).candidate_key == first.candidate_key
    assert finder.answer(scene, asked, "the second one").candidate_key == second.candidate_key
    room = _truth(scene, first).room
    done = finder.answer(scene, asked, f"the one in {room_words(room)}")
    assert done.status == "found" and done.candidate_key == first.candidate_key
    assert done.centroid == first.position and "answered" in done.reason


def test_answers_that_pick_no_option_are_bad_input(scene, finder, asked):
    with pytest.raises(AnswerError, match="no option 3"):
        finder.answer(scene, asked, "3")
    with pytest.raises(AnswerError, match="does not pick one"):
        finder.answer(scene, asked, "the pillow")  # true of both
    found = finder.find(scene, "the towel in the bathroom")
    with pytest.raises(AnswerError, match="not a question"):
        finder.answer(scene, found, "1")


def test_candidates_nothing_separates_are_said_so_with_positions(scene, finder, asked):
    cands = option_candidates(asked, [o.candidate_key for o in asked.options])
    twin = cands[1].model_copy(update={"key": "twin", "centroid": cands[0].centroid})
    twin = twin.model_copy(update={"bbox_min": cands[0].bbox_min, "bbox_max": cands[0].bbox_max})
    pool = make_pool(scene, finder.config, [cands[0], twin.model_copy(update={"label": cands[0].label})])
    pool.points = {}  # no points: the two boxes are one, colour sampled alike
    out = describe(pool)
    assert [d.distinct for d in out] == [False, False]
    assert all("at (" in d.text for d in out) and "nothing measured" in out[0].why
    assert question_of([d.text for d in out], "pillow", distinct=False).startswith("I cannot tell the 2 pillows apart")


def test_a_tie_is_looked_at_once_more_on_fresh_frames_before_asking(scene, asked):
    first, last = asked.trace[0], asked.trace[-1]
    assert first.decision.action == "continue" and "before asking" in first.decision.reason
    assert last.decision.action == "clarify" and len(asked.trace) == 2  # once, not until the budget
    assert not set(first.routed_frames) & set(last.routed_frames)  # the second look saw new frames
    never = Finder(preset("adaptive")).find(scene, "the pillow")  # ask "never": today's one loop
    assert never.status == "found" and [s.decision.action for s in never.trace] == ["accept"]


def test_height_and_room_places_are_said_and_read_back(scene, finder, asked):
    from finder.evidence.describe import ROOM_PLACES, landmark_vocabulary, wordings

    cands = option_candidates(asked, [o.candidate_key for o in asked.options])
    up = tuple(v + 1.0 for v in cands[1].bbox_min), tuple(v + 1.0 for v in cands[1].bbox_max)
    raised = cands[1].model_copy(update={"bbox_min": up[0], "bbox_max": up[1]})
    raised = raised.model_copy(update={"centroid": tuple((a + b) / 2 for a, b in zip(*up))})
    pool = make_pool(scene, finder.config, [cands[0], raised])
    pool.points = {}  # the boxes alone: the raised one's top is a metre higher
    said = wordings(pool, raised, "pillow", landmark_vocabulary("pillow"))
    assert "the higher pillow" in said and all(f"the pillow {p}" in said for p in ROOM_PLACES)
    assert pool.tells_apart("the higher pillow", raised.key) and pool.tells_apart("the lower pillow", cands[0].key)
    assert not pool.tells_apart("the higher pillow", cands[0].key)


def test_tied_candidates_that_are_parts_of_one_object_are_found_as_one(scene, finder, asked):
    from finder.clarify import ask

    a, b = option_candidates(asked, [o.candidate_key for o in asked.options])
    top = a.bbox_max[2]
    part = b.model_copy(  # b moved onto a's top, seen only by frames that did not detect a
        update={
            "bbox_min": (a.bbox_min[0], a.bbox_min[1], top),
            "bbox_max": (a.bbox_max[0], a.bbox_max[1], top + 0.1),
            "centroid": (a.centroid[0], a.centroid[1], top + 0.05),
            "frame_indices": [f for f in b.frame_indices if f not in a.frame_indices] or [10_000],
        }
    )
    last = asked.trace[-1]
    others = [c for c in last.candidates if c.key not in (a.key, b.key)]
    trace = [*asked.trace[:-1], last.model_copy(update={"candidates": [a, part, *others]})]
    done = ask(scene, finder.config, None, asked.model_copy(update={"trace": trace}))
    assert done.status == "found" and done.candidate_key == f"{a.key}+{b.key}"
    assert "parts of one object" in done.reason and done.bbox_max[2] == pytest.approx(top + 0.1)
    assert ask(scene, finder.config, None, asked).status == "needs_clarification"  # apart: still asked


def test_a_candidate_between_two_others_of_its_kind_is_told_apart_by_an_ordinal_of_height(scene, finder, asked):
    from finder.evidence.describe import landmark_vocabulary, told_apart
    from finder.evidence.describe_among import among

    a = option_candidates(asked, [o.candidate_key for o in asked.options])[0]

    def raised(key, dz):
        lo, hi = (
            tuple(v + (dz if i == 2 else 0.0) for i, v in enumerate(a.bbox_min)),
            tuple(v + (dz if i == 2 else 0.0) for i, v in enumerate(a.bbox_max)),
        )
        return a.model_copy(
            update={"key": key, "bbox_min": lo, "bbox_max": hi, "centroid": tuple((p + q) / 2 for p, q in zip(lo, hi))}
        )

    mid, top = raised("mid", 0.5), raised("top", 1.0)  # three pillows one above the other
    pool = make_pool(scene, finder.config, [a, mid, top])
    pool.points = {}
    vocabulary = landmark_vocabulary("pillow")
    tried = ["the highest pillow", "the lowest pillow"]
    assert "the second highest pillow" in among(pool, mid, "pillow", tried)
    assert pool.tells_apart("the second highest pillow", mid.key)
    assert not pool.tells_apart("the second highest pillow", top.key)
    said = told_apart(pool, mid, "pillow", vocabulary)
    assert said is not None and pool.tells_apart(said, mid.key)


def test_a_free_answer_may_name_a_tied_candidate_the_question_left_unnamed(scene, finder, asked):
    """More tied candidates than a question names (``verify.clarify.MAX_OPTIONS``): an answer true
    of exactly one of those it left out selects it; here the question is cut to its first option."""
    first, second = asked.options
    last = asked.trace[-1]
    cut = last.decision.model_copy(update={"options": [first.candidate_key, second.candidate_key]})
    said = f"the one in {room_words(_truth(scene, second).room)}"
    shown = asked.model_copy(
        update={"options": [first], "trace": [*asked.trace[:-1], last.model_copy(update={"decision": cut})]}
    )
    assert finder.answer(scene, shown, said).candidate_key == first.candidate_key  # the one option not measured false
    cut = cut.model_copy(update={"unlisted": [second.candidate_key]})
    shown = shown.model_copy(update={"trace": [*asked.trace[:-1], last.model_copy(update={"decision": cut})]})
    done = finder.answer(scene, shown, said)
    assert done.status == "found" and done.candidate_key == second.candidate_key and done.centroid == second.position
    assert (
        finder.answer(scene, shown, f"the one in {room_words(_truth(scene, first).room)}").candidate_key
        == first.candidate_key
    )

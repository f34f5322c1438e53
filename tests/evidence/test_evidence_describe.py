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

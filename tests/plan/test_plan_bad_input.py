"""The query reader on bad input (issue 28): long words read in linear time and query limits at
every entry, every floor word read, counts never dropped, conflicting clauses refused, room
words read as rooms and checked against the scene, and a fix on every planner error."""

from __future__ import annotations

import time

import numpy as np
import pytest

from finder.cli import main
from finder.config import FinderConfig
from finder.errors import ConfigError, RequestError
from finder.find_cli import demo_scene_path
from finder.language import senses, wordnet
from finder.limits import MAX_COUNT, MAX_QUERY_CHARS, MAX_WORD_CHARS
from finder.plan.parse import parse_query
from finder.plan.rule_planner import RulePlanner
from finder.scene.model import Intrinsics, Room
from finder.state import FinderRequest, LoopState
from support.scenes import fake_scene

CFG = FinderConfig()
DEMO = str(demo_scene_path())
needs_wordnet = pytest.mark.skipif(wordnet.data_dir() is None, reason="WordNet noun files not installed")


def _scene(rooms: list[Room], name: str = "flat"):
    return fake_scene([np.eye(4) for _ in range(4)], Intrinsics.from_fov(32, 24, 90), name=name, rooms=rooms)


TWO_FLOORS = [
    Room(name="kitchen", floor=0, box=(0, 0, 5, 5)),
    Room(name="bathroom", floor=0, box=(5, 0, 8, 5)),
    Room(name="bedroom", floor=1, box=(0, 0, 5, 5), z_range=(3, 6)),
]


def plan(query: str, scene=None, **fields):
    request = FinderRequest(query=query, **fields)
    return RulePlanner().plan(request, LoopState(request=request), scene, CFG)


def cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def assert_refused(code: int, out: str, err: str, *words: str) -> None:
    """Bad input: exit 2, an ``error:`` and a ``fix:`` line on stderr naming ``words``, no traceback."""
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert lines[0].startswith("error:") and any(line.strip().startswith("fix:") for line in lines[1:]), err
    assert "Traceback" not in err and out == ""
    for w in words:
        assert w in err, (w, err)


# ---------------------------------------------------------------- 1. long words, query limits
def test_a_long_unknown_word_tries_no_split_point(monkeypatch):
    wn = wordnet.get_wordnet()
    if wn is None:
        pytest.skip("WordNet noun files not installed")
    calls = []
    real = type(wn).is_noun
    monkeypatch.setattr(type(wn), "is_noun", lambda self, w: calls.append(len(w)) or real(self, w))
    senses.resolve_noun.cache_clear()
    assert senses.resolve_noun("x" * 20_000) is None and senses._by_parts(wn, "q" * 20_000) is None
    assert calls == []  # was one look-up per split point, each in the word's length: quadratic
    assert senses.resolve_noun("barstool").category == "stool"  # a closed compound is still split


def test_reading_a_query_is_linear_in_its_length():
    for n in (1_000, 100_000):  # 20,000 characters took 7 s when each split point was tried
        t = time.perf_counter()
        q = parse_query("the " + "x" * n + " on the table")
        took = time.perf_counter() - t
        assert q.primary is not None and q.primary.name == "x" * n and not q.primary.known
        assert [s.name for s in q.supports] == ["table"]
    assert took < 5.0, took


def test_parse_refuses_a_too_long_query_before_reading_it(capsys):
    from finder.cli import plan_query

    t = time.perf_counter()
    with pytest.raises(ConfigError, match="MAX_QUERY_CHARS"):
        plan_query("x" * 20_000)  # took 7 s to read, and 100,000 characters never finished
    assert time.perf_counter() - t < 1.0
    code, out, err = cli(capsys, "parse", "x" * 20_000)
    assert_refused(code, out, err, "MAX_QUERY_CHARS", f"{MAX_QUERY_CHARS:,}")
    code, out, err = cli(capsys, "parse", "the " + "y" * (MAX_WORD_CHARS + 1) + " on the table")
    assert_refused(code, out, err, "MAX_WORD_CHARS")


def test_find_checks_the_query_before_the_scene(capsys, tmp_path):
    code, out, err = cli(capsys, "find", "--scene", str(tmp_path / "no-such-scene"), "-q", "the cup " * 300)
    assert_refused(code, out, err, "--query", "MAX_QUERY_CHARS")  # not the missing scene


def test_the_api_refuses_a_too_long_query_before_any_work(tmp_path):
    from finder.api import Finder

    with pytest.raises(ConfigError, match="MAX_QUERY_CHARS") as e:
        Finder().find(tmp_path / "no-such-scene", "the cup " * 300)  # the scene is never loaded
    assert e.value.fix


# ---------------------------------------------------------------- 2. floors
@pytest.mark.parametrize(
    "words, storey",
    [
        ("on the second floor", 1),
        ("on the ninth floor", 8),
        ("on the 9th floor", 8),
        ("on the tenth floor", 9),
        ("on the twenty first floor", 20),
        ("on the 12th level", 11),
        ("on floor 12", 12),
    ],
)
def test_every_floor_word_is_a_floor_refused_where_the_scene_lacks_it(words, storey):
    assert parse_query(f"the lamp {words}").floors == [storey]
    p = plan(f"the lamp {words}")  # no scene: kept as a floor scope
    assert [s.key for s in p.scope_plan.hard_scopes] == [f"floor:{storey}"]
    with pytest.raises(RequestError, match=f"floor {storey} .*{words}") as e:
        plan(f"the lamp {words}", _scene(TWO_FLOORS[:2]))  # floor 0 only
    assert e.value.fix == "floors in this scene: 0"


def test_an_unknown_floor_from_the_cli_is_refused_with_a_fix(capsys):
    code, out, err = cli(capsys, "parse", "--scene", DEMO, "the towel on the ninth floor")
    assert_refused(code, out, err, "floor 8", "ninth", "floors in this scene: 0")


def test_floor_alternatives_negations_and_conflicts():
    scene = _scene(TWO_FLOORS)
    assert parse_query("the lamp on the first or second floor").floors == [0, 1]
    assert parse_query("the lamp on the first floor or on the second floor").floors == [0, 1]
    hard = plan("the lamp not on the second floor", scene).scope_plan.hard_scopes
    assert [s.key for s in hard] == ["floor:0"]
    with pytest.raises(RequestError, match="'on the first floor' and 'on the second floor'"):
        plan("the lamp on the first floor on the second floor", scene)
    with pytest.raises(RequestError, match="'on the second floor' and 'not on the second floor'"):
        plan("the lamp on the second floor and not on the second floor")


# ---------------------------------------------------------------- 3. counts
def test_a_count_no_scene_holds_is_refused_not_dropped(capsys):
    with pytest.raises(RequestError, match=f"100,000,000,000,000,000,000,000 .*limit is {MAX_COUNT}") as e:
        plan("the shelf with 100000000000000000000000 books")
    assert "with 100000000000000000000000 books" in e.value.message and e.value.fix
    code, out, err = cli(capsys, "parse", "the shelf with 100000000000000000000000 books")
    assert_refused(code, out, err, "MAX_COUNT")


def test_every_count_up_to_the_limit_is_read():
    for said, count in (("3", 3), ("25", 25), (str(MAX_COUNT), MAX_COUNT)):
        (book,) = plan(f"the shelf with {said} books").supports
        assert book.relation.count == count and not book.relation.negated
    (book,) = plan("the shelf with 0 books").supports  # "no books", not "books"
    assert book.relation.count is None and book.relation.negated


# ---------------------------------------------------------------- 4. conflicting clauses
@pytest.mark.parametrize(
    "query, first, second",
    [
        ("the towel in the bathroom that is in the kitchen", "in the bathroom", "in the kitchen"),
        ("go to the kitchen and find the towel in the bathroom", "go to the kitchen", "in the bathroom"),
        ("the towel in the bathroom and not in the bathroom", "in the bathroom", "not in the bathroom"),
        ("the cup on the table under the table", "on the table", "under the table"),
        ("the lamp to the left of the sofa and to the right of the sofa", "to the left of the sofa", "right"),
        ("the cup on the table and not on the table", "on the table", "not on the table"),
        ("the chair next to the sofa, far from the sofa", "next to the sofa", "far from the sofa"),
        ("The cup is on the table. It is not on the table.", "on the table", "not on the table"),
        ("the chair against the wall, not against the wall", "against the wall", "not against the wall"),
    ],
)
def test_clauses_that_cannot_both_hold_are_refused_naming_both(query, first, second):
    for scene in (None, _scene(TWO_FLOORS)):
        with pytest.raises(RequestError, match="conflicting clauses") as e:
            plan(query, scene)
        assert first in e.value.message and second in e.value.message and e.value.fix


def test_a_conflict_from_the_cli_is_exit_2_with_a_fix(capsys):
    code, out, err = cli(capsys, "parse", "--scene", DEMO, "the towel in the bathroom that is in the kitchen")
    assert_refused(code, out, err, "'in the bathroom'", "'in the kitchen'", "fix: name one room")


def test_a_requested_room_and_another_room_in_the_query_conflict():
    with pytest.raises(RequestError, match="requested room 'kitchen'.*'in the bathroom'"):
        plan("the towel in the bathroom", _scene(TWO_FLOORS), room="kitchen")


def test_clauses_that_can_both_hold_are_kept_or_noted():
    scene = _scene(TWO_FLOORS)
    p = plan("the towel in the bathroom or the kitchen", scene)
    assert sorted(s.name for s in p.scope_plan.hard_scopes) == ["bathroom", "kitchen"]
    p = plan("the towel in the bathroom or in the kitchen", scene)
    assert sorted(s.name for s in p.scope_plan.hard_scopes) == ["bathroom", "kitchen"]
    p = plan("the towel not in the bathroom", scene)  # every other room of the scene
    assert sorted(s.name for s in p.scope_plan.hard_scopes) == ["bedroom", "kitchen"]
    assert "'not in the bathroom': searching the other rooms" in p.notes
    p = plan("the towel outside the bathroom")  # no scene: searched last, never a likely room
    assert p.scope_plan.hard_scopes == [] and "bathroom" not in [s.name for s in p.scope_plan.soft_scopes]
    assert [(c.kind, c.room) for c in p.scope_plan.explored_constraints] == [("room", "bathroom")]
    assert "bathroom searched last" in p.notes
    with pytest.raises(RequestError, match="rules out every room") as e:
        plan("the towel not in the bathroom, not in the kitchen, not in the bedroom", scene)
    assert e.value.fix == "rooms in this scene: bathroom, bedroom, kitchen"
    p = plan("the cup near the table and not on the table", scene)
    assert [(s.relation.type, s.relation.negated) for s in p.supports] == [("near", False)]
    assert "'not on the table' not applied" in p.notes  # one relation per landmark, and said so
    p = plan("the cup on the red table under the blue table", scene)  # two tables: no conflict
    assert [s.relation.type for s in p.supports] == ["on"] and "'under the blue table' not applied" in p.notes
    p = plan("the cup on the table under the other table", scene)
    assert "'under the other table' not applied" in p.notes


# ---------------------------------------------------------------- 5. room words
@needs_wordnet
@pytest.mark.parametrize("room", ["attic", "pantry", "loft", "storeroom", "game room"])
def test_a_room_word_is_a_room_not_a_landmark(room):
    q = parse_query(f"the towel in the {room}")
    assert q.hard_rooms == [room] and q.supports == []
    assert [s.key for s in plan(f"the towel in the {room}").scope_plan.hard_scopes] == [f"room:{room}"]
    with pytest.raises(RequestError, match=f"room '{room}' is not in scene 'flat'") as e:
        plan(f"the towel in the {room}", _scene(TWO_FLOORS))
    assert e.value.fix == "rooms in this scene: bathroom, bedroom, kitchen"
    has_it = _scene([*TWO_FLOORS, Room(name=room.replace(" ", "_"), box=(10, 10, 12, 12))])
    assert [s.key for s in plan(f"the towel in the {room}", has_it).scope_plan.hard_scopes] == [
        f"room:{room.replace(' ', '_')}"
    ]


@needs_wordnet
def test_object_words_stay_objects():
    assert [s.name for s in parse_query("the shirt in the closet").supports] == ["wardrobe"]
    assert [s.name for s in parse_query("the toy in the box").supports] == ["box"]
    assert parse_query("the stool at the bar").hard_rooms == []  # a bar is also a counter


@needs_wordnet
def test_an_unknown_room_word_is_refused_like_room(capsys):
    code, out, err = cli(capsys, "parse", "--scene", DEMO, "the towel in the attic")
    assert_refused(code, out, err, "room 'attic'", "rooms in this scene: bathroom, bedroom, kitchen, living_room")
    code, out, err = cli(capsys, "parse", "--scene", DEMO, "the towel in the bathroom", "--json")
    assert code == 0, err


def test_a_numbered_room_without_a_scene_is_kept_as_a_room():
    assert [s.key for s in plan("the lamp in bedroom 2").scope_plan.hard_scopes] == ["room:bedroom 2"]


def test_a_room_named_as_a_landmark_is_no_object():
    p = plan("the sofa next to the kitchen")
    assert p.supports == [] and "a room, read as a likely room" in p.notes
    assert "kitchen" in [s.name for s in p.scope_plan.soft_scopes]


# ---------------------------------------------------------------- 6. a fix on every error
def test_bad_planner_options_are_config_errors_with_a_fix():
    for bad in ({"unknown_room": "maybe"}, {"support_share": 2.0}):
        with pytest.raises(ConfigError) as e:
            RulePlanner(**bad)
        assert e.value.fix

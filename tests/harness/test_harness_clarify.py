"""A session keeps the question Finder asked back and the chosen object (issue 31), so "the other
one" later grounds the option the answer did not choose; the memory survives a save and load."""

import pytest

from finder.api import Finder
from finder.config import preset
from finder.find_cli import demo_scene_path
from finder.harness.context import resolve_step
from finder.harness.session import Session
from finder.scene import load_scene


@pytest.fixture(scope="module")
def scene():
    return load_scene(demo_scene_path())


@pytest.fixture(scope="module")
def finder():
    return Finder(preset("adaptive").with_(ask="auto"))


@pytest.mark.parametrize("chosen", [1, 2])
def test_the_other_one_is_the_option_not_chosen(scene, finder, tmp_path, chosen):
    asked = finder.find(scene, "the pillow")
    assert asked.status == "needs_clarification"
    done = finder.answer(scene, asked, str(chosen))
    s = Session(scene=str(demo_scene_path()))
    entry = s.record_answer(asked, done)
    assert entry is not None and entry.candidate_key == done.candidate_key and s.asked.chosen == chosen
    s = Session.load(s.save(tmp_path / "s.json"))
    other = s.other()
    assert other is not None and other.number == 3 - chosen
    ctx = resolve_step("pick up the other one", s)
    assert ctx.reference == "other" and ctx.query == f"the {other.label}"
    res = finder.find(scene, ctx.request)
    assert res.status == "found" and res.candidate_key == other.candidate_key


def test_without_an_answered_question_the_other_one_is_not_resolved(scene, finder):
    s = Session()
    assert s.other() is None
    asked = finder.find(scene, "the pillow")
    s.record_answer(asked)  # asked, not answered yet
    assert s.asked is not None and s.asked.chosen is None and s.other() is None and not s.history
    ctx = resolve_step("the other one", s)
    assert not any("of the last question" in n for n in ctx.notes) and not ctx.request.memory_hints

"""A general noun names its kinds ("the appliance next to the stove": any appliance but the stove),
and a light noun names none ("the small item next to the lamp": no object named, never "small")."""

from __future__ import annotations

import pytest

from finder.api import Finder
from finder.config import FinderConfig, preset
from finder.errors import NoObjectNamed
from finder.find_cli import demo_scene_path
from finder.language.kinds import KIND_SIMILARITY, general_kinds, kind_of
from finder.language.textsim import LexicalSimilarity
from finder.language.wordnet import get_wordnet
from finder.perceive.annotation import AnnotationDetector
from finder.plan.rule_planner import RulePlanner
from finder.scene import load_scene
from finder.state import FinderRequest, LoopState, SearchPlan, SupportPolicy, TargetSpec
from finder.verify.facts import wrong_category

needs_wordnet = pytest.mark.skipif(get_wordnet() is None, reason="WordNet data (the lexicon extra) not installed")


def _plan(query):
    request = FinderRequest(query=query)
    return RulePlanner().plan(request, LoopState(request=request), None, FinderConfig())


def _target(name, supports=()):
    policy = SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.5)
    sup = [TargetSpec(name=s, role="support", phrases=[s, s], support_policy=policy) for s in supports]
    return SearchPlan(primary=TargetSpec(name=name, role="primary", phrases=[name, name]), supports=sup)


@needs_wordnet
def test_a_general_noun_names_the_categories_below_it():
    assert {"fridge", "toaster", "microwave", "stove"} <= general_kinds("appliance")
    assert {"sofa", "bed", "chair", "wardrobe"} <= general_kinds("furniture")
    assert {"jar", "box", "bottle"} <= general_kinds("containers")  # the plural too
    assert {"pan", "pot"} <= general_kinds("cookware")
    assert "mug" not in general_kinds("appliance") and "sofa" not in general_kinds("cookware")
    assert general_kinds("mug") == frozenset()  # a category is no general noun
    assert general_kinds("thing") == general_kinds("object") == frozenset()  # too general to name a kind
    assert general_kinds("platter") == frozenset()  # a specific word WordNet knows is no general one
    assert kind_of("toaster", "appliance") and not kind_of("mug", "appliance")


@needs_wordnet
def test_the_detector_prompted_with_a_general_noun_fires_on_its_kinds():
    det = AnnotationDetector(similarity=LexicalSimilarity())
    assert det.label_similarity("appliance", "toaster") == pytest.approx(KIND_SIMILARITY)
    assert det.label_similarity("appliance", "mug") < det.threshold


@needs_wordnet
def test_the_judge_takes_a_kind_of_a_general_noun_never_its_landmark():
    assert wrong_category("toaster", _target("appliance", ["stove"])) is None
    assert "landmark" in wrong_category("stove", _target("appliance", ["stove"]))
    assert "no kind of" in wrong_category("mug", _target("appliance"))


@needs_wordnet
def test_the_plan_says_which_kinds_answer():
    notes = _plan("the appliance next to the fridge").notes
    assert "'appliance' names a kind: any of" in notes and "toaster" in notes


@needs_wordnet
@pytest.mark.parametrize(
    "query, found",
    [("the cookware on the stove", {"teapot", "pan"}), ("the appliance in the bathroom", {"washing machine"})],
)
def test_a_general_noun_finds_a_kind_of_it(query, found):
    scene = load_scene(demo_scene_path())
    res = Finder(preset("adaptive")).find(scene, FinderRequest(query=query))
    assert res.status == "found" and res.label in found


@needs_wordnet
def test_a_general_noun_never_answers_its_landmark():
    scene = load_scene(demo_scene_path())
    res = Finder(preset("adaptive")).find(scene, FinderRequest(query="the appliance next to the stove"))
    assert res.label != "stove"


@pytest.mark.parametrize(
    "query",
    [
        "the small item next to the lamp",
        "the wooden item on the shelf",
        "that stuff on the table",
        "my stuff",
        "the one that's not like the others",  # a pronoun is never read as an object by similarity
        "the odd one out",  # an adjective is no noun
    ],
)
def test_a_light_noun_names_no_object_and_its_description_no_target(query):
    with pytest.raises(NoObjectNamed):
        _plan(query)


@needs_wordnet
def test_a_compound_wordnet_lacks_names_its_general_heads_kinds():
    assert {"jar", "box"} <= general_kinds("storage container")
    assert {"toaster", "fridge"} <= general_kinds("electrical appliance")

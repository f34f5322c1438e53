"""The query's own word for an object read as another category ("bedstead" read as bed, "rack"
as shelf) is detected as well (``TargetSpec.said``): a detector whose labels hold the word (a
ScanNet "rack", an open-vocabulary model prompted with it) finds what was named."""

from __future__ import annotations

import numpy as np
import pytest

from finder.api import Finder
from finder.cli import plan_query
from finder.config import FinderConfig
from finder.evidence.cards import default_label_similarity, label_similarity
from finder.find_cli import demo_scene_path
from finder.language import vocab as V
from finder.perceive.annotation import AnnotationDetector
from finder.plan.hints import detection_phrases
from finder.scene import load_scene


@pytest.mark.parametrize(
    ("query", "name", "said"),
    [
        ("the bedstead", "bed", "bedstead"),
        ("the crate next to the sofa", "box", "crate"),
        ("the settee by the window", "sofa", "settee"),
    ],
)
def test_a_word_read_as_another_category_is_detected_too(query: str, name: str, said: str) -> None:
    plan = plan_query(query)
    assert (plan.primary.name, plan.primary.said) == (name, said)
    phrases = detection_phrases(plan.primary, FinderConfig())
    assert phrases[:2] == plan.primary.phrases and phrases[2] == said  # beyond the phrase budget
    assert f"{said!r} is detected too" in plan.notes


def test_a_landmark_word_is_detected_too() -> None:
    plan = plan_query("the towel on the crate")
    assert [(s.name, s.said) for s in plan.supports] == [("box", "crate")]


@pytest.mark.parametrize(
    "query",
    [
        "the lapm on the desk",  # a typo corrected: the word is no object's name
        "the couch",  # an alias: the category's own name
        "the whiteboard on the wall",  # looked for as itself first: the target is the word
        "something to sit on",  # a purpose: no word of an object
        "the mug",
    ],
)
def test_no_own_word_where_the_target_is_the_word_or_none_was_said(query: str) -> None:
    plan = plan_query(query)
    assert plan.primary.said == ""
    assert len(detection_phrases(plan.primary, FinderConfig())) == len(plan.primary.phrases) or plan.primary.any_of


def test_a_label_equal_to_the_said_word_matches_the_target() -> None:
    target = plan_query("the bedstead").primary
    assert label_similarity(default_label_similarity, "bedstead", target) == 1.0
    assert label_similarity(default_label_similarity, "lamp", target) < 0.5


class _StrictLabels(AnnotationDetector):
    """An annotation detector that fires only where the phrase is the label (a closed label space)."""

    def label_similarity(self, phrase: str, label: str) -> float:
        return float(V.singular_phrase(phrase) == V.singular_phrase(label))


def test_a_detector_that_knows_only_the_said_word_finds_the_object() -> None:
    scene = load_scene(demo_scene_path())
    scene.instance_labels[1] = "bedstead"  # the demo's bed, labelled as a scan's annotator might
    bed = next(o for o in scene.objects if o.id == 1)
    res = Finder("adaptive", detector=_StrictLabels()).find(scene, "the bedstead")
    assert res.status == "found" and res.label == "bedstead"
    assert res.centroid is not None and np.linalg.norm(np.subtract(res.centroid, bed.centroid)) < 0.5


@pytest.mark.parametrize(
    ("query", "said"),
    [
        ("the kitchen cabinet", "kitchen cabinet"),  # a scan's label: the compound as said
        ("the computer tower", "computer tower"),
        ("the bin", "bin"),  # an alias the category's phrases lack
        ("the left chair", ""),  # a side, a colour, a size, an owner: no part of the name
        ("the big blue mug", ""),
        ("sarah's mug", ""),
        ("the brown leather couch", ""),  # a material is the couch's, no part of its name
        ("the toilet paper holder", "toilet paper holder"),  # unless WordNet knows the compound
    ],
)
def test_the_compound_or_alias_said_is_detected_too(query: str, said: str) -> None:
    assert plan_query(query).primary.said == said

"""Issue 26: a query that names no object ends after zero loops with status not_found and the
reason "no object named in the query" (exit 1), never a search for a leftover word; a query that
does name one, among words that are not read, is searched for that object."""

import numpy as np
import pytest

from finder import state as S
from finder.api import Finder
from finder.config import FinderConfig
from finder.errors import NoObjectNamed
from finder.find_cli import exit_code
from finder.scene.model import Intrinsics
from finder.stages import Detector
from support.scenes import fake_scene


class Counting(Detector):
    """Records every call; sees nothing."""

    def __init__(self):
        self.calls = 0

    def detect(self, scene, frame_indices, queries):
        self.calls += 1
        return []


def _scene():
    return fake_scene([np.eye(4) for _ in range(10)], Intrinsics.from_fov(32, 24, 80))


@pytest.mark.parametrize("query", ["thanks a lot", "go to the kitchen", "I need something", "check the bedroom"])
def test_no_object_named_is_not_found_after_zero_loops(query):
    det = Counting()
    res = Finder(FinderConfig(max_loops=3), detector=det).find(_scene(), query)
    assert res.status == "not_found" and res.reason == NoObjectNamed.NO_OBJECT
    assert res.loops_used == 0 and res.trace == [] and det.calls == 0
    assert res.fix and "name the object" in res.fix
    assert exit_code(res) == 1


def test_the_named_object_is_searched_for_not_the_leftover():
    det = Counting()
    res = Finder(FinderConfig(max_loops=1), detector=det).find(_scene(), "could you please take a look for my candle")
    assert det.calls >= 1 and res.trace[0].plan.primary.name == "candle"
    assert "not read" in res.trace[0].plan.notes


def test_a_pronoun_without_context_is_still_an_input_error():
    res = Finder(FinderConfig(max_loops=1), detector=Counting()).find(_scene(), "pick it up")
    assert res.status == "error" and res.error_kind == "input" and res.loops_used == 0


def test_a_result_of_no_object_round_trips():
    res = Finder(FinderConfig(max_loops=1), detector=Counting()).find(_scene(), "thanks a lot")
    assert S.FinderResult.model_validate_json(res.model_dump_json()) == res

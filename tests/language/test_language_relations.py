"""The relation table (``finder.language.relations``): one RelationDef per RelationType, and the
readers, measures and world wording that use it; the facing relation read and measured; floors."""

from __future__ import annotations

from typing import get_args

import numpy as np
import pytest

from finder.evidence import relations as rel
from finder.evidence.rooms import parse_floor
from finder.language import floors as F
from finder.language import lexicon as L
from finder.language import relations as R
from finder.plan import grammar as G
from finder.plan.parse import parse_query
from finder.state import Candidate, RelationType
from finder.world.queries import phrasing, qc, spatial_wording


def _world_wording() -> set[str]:
    """Relations the synthetic world has wording for (its own templates, keyed by RelationType)."""
    worded = set(phrasing._REL_TEXT) | set(spatial_wording.CLAUSE_PHRASES)
    counts = [tmpl for tmpls in spatial_wording._COUNT.values() for tmpl, _ in tmpls]
    if any(w in tmpl.split() for tmpl in counts for w in R.relation("holds").words):
        worded.add("holds")  # "the counter holding two mugs"
    return worded


@pytest.mark.parametrize("kind", get_args(RelationType))
def test_every_relation_type_has_a_complete_definition(kind):
    d = R.relation(kind)
    assert d.type == kind and d.family in get_args(R.RelationFamily)
    assert d.words or d.structure, "read from phrases, or from a structure landmark ('next to the wall')"
    if d.structure:
        assert R.structure_relation(d.structure) == kind and d.family == "structural"
    if d.inverse is not None:
        assert d.inverse in get_args(RelationType)
    else:  # no single inverse: holds (on or inside), between (two landmarks), walls and corners
        assert kind == "holds" or d.family in ("group", "structural")
    assert d.measured == (d.measure is not None)
    if d.measured:
        assert d.measure in rel.MEASURES and callable(rel.MEASURES[d.measure])
    if d.pairwise and d.measured:
        assert kind in rel.PAIRWISE
    if d.benchmarked:
        assert kind in _world_wording(), "a benchmarked relation is worded by the synthetic world"


def test_the_world_wording_is_keyed_by_relation_type():
    assert set(phrasing._REL_TEXT) | set(spatial_wording.CLAUSE_PHRASES) <= set(get_args(RelationType))
    assert not R.relation("facing").benchmarked  # worded, but no suite generates it


def test_readers_use_the_table():
    assert L.RELATIONS == R.WORDS and L.NEGATIVE_RELATIONS == R.NEGATED_WORDS
    assert set(L.RELATIONS) >= {w for d in R.TABLE for w in d.words}
    assert R.PROXIMITY == {"near", "beside", "next_to"} == set(qc.PROXIMITY_RELATIONS)
    assert R.inverse("on") == "holds" and R.inverse("left_of") == "right_of" and R.inverse("holds") is None
    assert G.HAVING >= set(R.relation("holds").words)
    # every measured pairwise relation is measurable from two boxes
    t = rel.RelationThresholds()
    a, b = _box("A", (0, 0, 0), (0.5, 0.5, 0.5)), _box("B", (1.0, 0, 0), (1.5, 0.5, 0.5))
    pose = np.eye(4)
    for kind, factory in rel.PAIRWISE.items():
        ok, dist, metrics = factory(pose)(a, b, t)
        assert ok in (True, False, None) and isinstance(metrics, dict), kind


def test_the_table_keeps_the_words_unambiguous():
    seen: dict[str, str] = {}
    for d in R.TABLE:
        for w in (*d.words, *d.negated_words):
            assert seen.setdefault(w, d.type) == d.type, w


# ---------------------------------------------------------------- facing / opposite / across from
@pytest.mark.parametrize(
    "query, target, landmark",
    [
        ("the chair facing the desk", "chair", "desk"),
        ("the sofa opposite the tv", "sofa", "tv"),
        ("the armchair across from the bed", "armchair", "bed"),
        ("the lamp opposite to the window", "lamp", "window"),
    ],
)
def test_facing_opposite_and_across_from_read_as_the_facing_relation(query, target, landmark):
    q = parse_query(query)
    assert q.primary.name == target and [(s.name, s.relation) for s in q.supports] == [(landmark, "facing")]


def test_an_opening_facing_clause_stays_the_speakers_viewpoint():
    q = parse_query("facing the bed, the nightstand on the left")
    assert q.primary.name == "nightstand" and q.supports == []
    assert any("viewpoint" in n for n in q.notes)


def _box(key, lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return Candidate(
        key=key,
        target="x",
        role="primary",
        label="x",
        centroid=tuple((lo + hi) / 2),
        bbox_min=tuple(lo),
        bbox_max=tuple(hi),
        n_points=10,
        n_views=1,
        score=0.9,
    )


def test_facing_is_measured_across_open_floor():
    t = rel.RelationThresholds()
    tv = _box("tv", (0.0, 0.0, 0.5), (1.2, 0.2, 1.2))
    sofa = _box("sofa", (-0.2, 2.5, 0.0), (1.8, 3.4, 0.9))  # 2.3 m across the floor, overlapping in x
    ok, dist, m = rel.facing(sofa, tv, t)
    assert ok is True and dist == pytest.approx(2.3) and m["facing_axis"] == 1.0
    assert rel.PAIRWISE["facing"](None)(sofa, tv, t)[0] is True
    beside = _box("b", (1.25, 0.0, 0.0), (1.6, 0.3, 0.9))  # 5 cm away: side by side, not across
    assert rel.facing(beside, tv, t)[0] is False
    diagonal = _box("d", (3.0, 2.5, 0.0), (4.0, 3.4, 0.9))  # apart on both axes
    assert rel.facing(diagonal, tv, t)[0] is False
    far = _box("f", (0.0, 9.0, 0.0), (1.0, 9.5, 0.9))
    assert rel.facing(far, tv, t)[0] is False
    just_past = _box("j", (0.0, 4.4, 0.0), (1.0, 4.9, 0.9))  # 4.2 m: too close to call
    assert rel.facing(just_past, tv, t)[0] is None
    grazing = _box("g", (1.1, 2.0, 0.0), (3.1, 2.9, 0.9))  # overlaps the tv's width by 0.1 m only
    assert rel.facing(grazing, tv, t)[0] is None


# ---------------------------------------------------------------- floors
def test_one_floor_reading_for_the_parser_and_the_evidence():
    assert F.storey(1) == 0 == L.FLOOR_ORDINALS["first"] == parse_floor("first floor") == parse_floor("1st floor")
    assert L.FLOOR_ORDINALS["ninth"] == 8 == parse_floor("ninth floor")
    assert [parse_floor(s) for s in ("2", "floor_1", "ground floor", "basement", "upstairs", "attic")] == [
        2,
        1,
        0,
        -1,
        1,
        None,
    ]
    q = parse_query("the lamp on the second floor")
    assert [m.values for m in q.mentions if m.kind == "floor"] == [[1]] and parse_floor("second floor") == 1


def test_a_facing_landmark_is_measured_on_the_evidence_card():
    from finder.config import FinderConfig
    from finder.evidence.cards import GeometricEvidenceBuilder
    from finder.scene.model import Intrinsics
    from finder.state import FinderRequest, RelationSpec, SearchPlan, SupportPolicy, TargetSpec
    from support.scenes import fake_scene

    k = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
    tv = _box("L0-tv-0", (0.0, 0.0, 0.5), (1.2, 0.2, 1.2)).model_copy(update={"target": "tv", "role": "support"})
    sofas = [_box("L0-sofa-0", (-0.2, 2.5, 0.0), (1.8, 3.4, 0.9)), _box("L0-sofa-1", (3.0, 2.5, 0.0), (4.0, 3.4, 0.9))]
    policy = SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7)
    landmark = TargetSpec(
        name="tv",
        role="support",
        phrases=["tv", "television"],
        relation=RelationSpec(type="facing"),
        support_policy=policy,
    )
    plan = SearchPlan(primary=TargetSpec(name="x", role="primary", phrases=["x", "xs"]), supports=[landmark])
    scene = fake_scene([], k, name="t")
    ctx = GeometricEvidenceBuilder().build(
        scene, FinderRequest(query="the sofa facing the tv"), plan, sofas, {"tv": [tv]}, 0, FinderConfig()
    )
    verdicts = {c.candidate_key: c.support_relations[0].satisfied for c in ctx.cards}
    assert verdicts == {"L0-sofa-0": True, "L0-sofa-1": False}

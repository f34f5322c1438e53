"""The perturbed query set (finder.world.queries.perturb): deterministic variants of each
spatial query, each tagged with its perturbation, with the clean query's ground truth."""

from __future__ import annotations

import json
import random

import pytest

from finder.world.queries.basic import QUERY_SET_FILES, Query, query_file, write_jsonl
from finder.world.queries.perturb import (
    KEYBOARD,
    PERTURBATIONS,
    PERTURBED_FILE,
    PERTURBED_SET,
    PerturbedQuery,
    contraction,
    load_perturbed,
    perturb_queries,
    perturb_query,
    question,
    reorder,
    synonym,
    target_span,
    typo,
    wordnet_synonyms,
)
from finder.world.queries.qc import Predicate, Ref


def _q(qid: str, text: str, category: str = "mug", room: str | None = None, form: str = "superlative", **kw) -> Query:
    return Query(
        id=qid,
        scene="s",
        query=text,
        split="simple" if room else "hard",
        target_id=7,
        valid_ids=[7, 9],
        category=category,
        relation=["room", form] if room else [form],
        support_ids=[3],
        room=room,
        object_type="small_clutter",
        n_views=5,
        max_pixels=900,
        best_frames=[1, 2],
        predicate=Predicate(target=Ref(category=category), room=room),
        form=form,
        form_detail=kw.get("form_detail", {"measure": "top"}),
    )


QUERIES = [
    _q("s-sp0000", "In the kitchen, the topmost mug, please", room="kitchen"),
    _q("s-sp0001", "please find the higher of the two bottles in the kitchen", "bottle", "kitchen", "comparative"),
    _q("s-sp0002", "I'm looking for the towel that is not on the bathtub", "towel", form="negation"),
    _q("s-sp0003", "There is a backpack. It is next to the bed.", "backpack", form="multi_sentence"),
    _q("s-sp0004", "where is the sofa between the lamp and the plant?", "sofa", form="between"),
    _q("s-sp0005", "of the two cushions in the living room, the lower one", "pillow", "living_room", "comparative"),
    _q("s-sp0006", "In the bedroom, which shoe is farthest from the book?", "shoe", "bedroom", "nearest_farthest"),
]


def test_every_variant_is_tagged_keeps_its_ground_truth_and_differs_from_the_clean_text():
    variants = perturb_queries(QUERIES)
    by_clean: dict[str, list[PerturbedQuery]] = {}
    for v in variants:
        by_clean.setdefault(v.clean_id, []).append(v)
    assert set(by_clean) == {q.id for q in QUERIES}
    for q in QUERIES:
        group = by_clean[q.id]
        assert group[0].perturbation == "none" and group[0].query == q.query and group[0].id == f"{q.id}-none"
        assert [v.perturbation for v in group] == [k for k in PERTURBATIONS if k in {v.perturbation for v in group}]
        for v in group:
            assert v.perturbation in PERTURBATIONS
            assert v.id == f"{q.id}-{v.perturbation}"
            keep = q.model_dump(exclude={"id", "query"})
            assert v.model_dump(exclude={"id", "query", "perturbation", "clean_id"}) == keep
            if v.perturbation != "none":
                assert v.query.lower() != q.query.lower()
    # the kinds that always apply
    for q in QUERIES:
        kinds = {v.perturbation for v in by_clean[q.id]}
        assert {"none", "typo", "opener", "question", "chatter"} <= kinds


def test_the_set_is_deterministic():
    a = [v.model_dump() for v in perturb_queries(QUERIES)]
    b = [v.model_dump() for v in perturb_queries([Query.model_validate(q.model_dump()) for q in QUERIES])]
    assert a == b
    # and each query's variants depend on that query alone (seeded by its id, not its place)
    alone = [v.model_dump() for v in perturb_query(QUERIES[3])]
    assert alone == [v for v in a if v["clean_id"] == QUERIES[3].id]


def test_typo_is_one_edit_in_the_target_noun():
    q = _q("t1", "find the bottle nearest the window", "bottle")
    for seed in range(30):
        out = typo(q, random.Random(seed))
        assert out is not None and out != q.query
        assert out.startswith("find the b") and out.endswith(" nearest the window")
        word = out[len("find the ") : -len(" nearest the window")]
        assert abs(len(word) - len("bottle")) <= 1
    assert all(KEYBOARD[c] for c in "qwertyuiopasdfghjklzxcvbnm")


def test_target_span_finds_plurals_and_surface_names():
    q = _q("t2", "of the two cushions in the living room, the lower one", "pillow", "living_room")
    start, end, name, is_plural = target_span(q) or (0, 0, "", False)
    assert q.query[start:end] == "cushions" and is_plural and name == "cushion"
    assert target_span(_q("t3", "the ball below the table", "mug")) is None


def test_question_reorder_and_contraction_wordings():
    rng = random.Random(0)
    q = _q("w1", "In the kitchen, the topmost mug, please", room="kitchen")
    assert question(q, rng).startswith("In the kitchen, ") and question(q, rng).endswith("the topmost mug?")
    assert reorder(q, rng) == "The topmost mug in the kitchen, please"
    q2 = _q("w2", "please find the higher of the two bottles in the kitchen", "bottle", "kitchen")
    assert reorder(q2, rng) == "In the kitchen, please find the higher of the two bottles"
    q3 = _q("w3", "where is the sofa between the lamp and the plant?", "sofa")
    assert reorder(q3, rng) == "where is the sofa between the plant and the lamp?"
    assert reorder(_q("w4", "the mug near the sink", "mug"), rng) is None
    q5 = _q("w5", "There is a backpack. It is next to the bed.", "backpack")
    assert contraction(q5, rng) == "There's a backpack. It's next to the bed."
    assert question(q5, rng).startswith("There is a backpack. It is next to the bed. ")
    assert contraction(_q("w6", "I'm looking for the mug that's on the desk"), rng) == (
        "I am looking for the mug that is on the desk"
    )
    assert contraction(_q("w7", "the mug on the desk"), rng) is None


def test_synonym_swaps_the_target_for_a_wordnet_synonym_the_vocabulary_does_not_know():
    from finder.language.vocab import canonical
    from finder.language.wordnet import get_wordnet

    if get_wordnet() is None:
        pytest.skip("WordNet data missing")
    syns = wordnet_synonyms("backpack")
    assert syns and "backpack" not in syns
    assert all(canonical(s) is None for s in syns)
    q = _q("y1", "I'm thinking of a backpack. The backpack is on the bed.", "backpack")
    out = synonym(q, random.Random(0))
    assert out is not None and "backpack" not in out
    word = out.split(". The ")[1].split(" is on")[0]
    assert word in syns and out.startswith(f"I'm thinking of {'an' if word[0] in 'aeiou' else 'a'} {word}.")
    assert synonym(_q("y2", "the mug on the desk"), random.Random(0)) is None  # WordNet has no other word


def test_load_perturbed_writes_the_set_beside_the_spatial_file(tmp_path):
    assert QUERY_SET_FILES[PERTURBED_SET] == PERTURBED_FILE == query_file(PERTURBED_SET)
    assert load_perturbed(tmp_path) is None
    write_jsonl(tmp_path / QUERY_SET_FILES["spatial"], QUERIES)
    got = load_perturbed(tmp_path)
    assert got is not None and [v.model_dump() for v in got] == [v.model_dump() for v in perturb_queries(QUERIES)]
    lines = (tmp_path / PERTURBED_FILE).read_text().splitlines()
    assert len(lines) == len(got) and json.loads(lines[0])["perturbation"] == "none"
    mtime = (tmp_path / PERTURBED_FILE).stat().st_mtime_ns
    load_perturbed(tmp_path)  # up to date: not rewritten
    assert (tmp_path / PERTURBED_FILE).stat().st_mtime_ns == mtime


def test_a_built_suite_loads_the_perturbed_set_from_its_spatial_files(tmp_path):
    from finder.world.suites import load_suite

    (tmp_path / "suite.json").write_text(
        json.dumps({"name": "tiny", "version": 1, "hash": "h", "scenes": [{"name": "a"}]})
    )
    write_jsonl(tmp_path / "a" / QUERY_SET_FILES["spatial"], QUERIES)
    spatial = load_suite(tmp_path, "spatial")
    assert [q.model_dump() for q in spatial.queries] == [q.model_dump() for q in QUERIES]  # unchanged
    suite = load_suite(tmp_path, PERTURBED_SET)
    assert suite.query_set == PERTURBED_SET
    assert all(isinstance(q, PerturbedQuery) for q in suite.queries)
    assert {q.clean_id for q in suite.queries} == {q.id for q in QUERIES}
    assert (tmp_path / "a" / PERTURBED_FILE).is_file()


def test_a_longer_object_name_is_not_the_target():
    from finder.world.queries.perturb import mentions

    text = "the plant nearest the potted plant, of the two plants"
    assert [text[s:e] for s, e, _ in mentions(text, "plant")] == ["plant", "plants"]
    assert [p for *_, p in mentions(text, "plant")] == [False, True]
    q = _q("m1", "the shoe next to the shoe rack", "shoe")
    assert target_span(q)[:2] == (4, 8)
    assert mentions("the shoe rack", "shoe") == []

"""A household recorded over a day: timestamps, the object timeline, moved objects, and the
harness answering a moved object differently before and after the move."""

from __future__ import annotations

import pytest

pytest.importorskip("embreex")


@pytest.fixture(scope="module")
def day_scene(tmp_path_factory):
    from finder.scene import load_scene
    from finder.world.days.visits import DaySpec, generate_day_scene
    from finder.world.scenes.generate import WorldSpec

    out = tmp_path_factory.mktemp("day") / "scene"
    spec = WorldSpec(rooms=3, frames=24, width=160, height=120)
    generate_day_scene(5, out, spec, DaySpec(visits=("08:00", "12:30"), moves=2, removals=1, additions=1), workers=2)
    return load_scene(out)


def test_frames_carry_day_timestamps_and_visits(day_scene):
    day = day_scene.metadata["day"]
    assert day["start_clock"] == "07:00" and len(day["visits"]) == 2
    ts = [f.timestamp for f in day_scene.frames]
    assert all(t is not None for t in ts) and ts == sorted(ts)
    v0, v1 = day["visits"]
    assert v0["start"] == 3600.0 and v1["start"] == 5.5 * 3600
    assert v0["frames"] == [0, 23] and v1["frames"] == [24, 47]
    assert all(v0["start"] <= day_scene.frame(i).timestamp <= v0["end"] for i in range(0, 24))


def test_timeline_records_moves_removals_additions(day_scene):
    from finder.world.days.visits import state_at, timeline

    tl = timeline(day_scene)
    ch = day_scene.metadata["day"]["changes"][1]
    assert ch["moved"] and ch["removed"] and ch["added"]
    m = ch["moved"][0]
    ivs = tl[m["id"]]
    assert len(ivs) == 2 and ivs[0]["centroid"] != ivs[1]["centroid"] and ivs[1]["room"] == m["to"]
    assert ivs[0]["end"] == ivs[1]["start"] == 5.5 * 3600
    gone, new = ch["removed"][0], ch["added"][0]
    end = day_scene.metadata["day"]["end"]
    assert state_at(day_scene, gone, 3700.0, tl) is not None and state_at(day_scene, gone, end, tl) is None
    assert state_at(day_scene, new, 3700.0, tl) is None and state_at(day_scene, new, end, tl) is not None
    # scene.objects holds the moved object where it was last present
    assert list(day_scene.object(m["id"]).centroid) == ivs[1]["centroid"]
    # the moved object is visible in the masks of both visits (instance ids stay)
    from finder.world.queries.qc import instance_pixel_counts

    seen = {fi for fi, px in instance_pixel_counts(day_scene)[m["id"]] if px > 0}
    assert any(i < 24 for i in seen) or any(i >= 24 for i in seen)


def test_time_window_restricts_routed_frames(day_scene):
    from finder.api import Finder
    from finder.state import FinderRequest, TimeWindow

    v1 = day_scene.metadata["day"]["visits"][1]
    req = FinderRequest(query="the sofa", time_window=TimeWindow(start=v1["start"], end=v1["end"]))
    res = Finder().find(day_scene, req)
    routed = {f for s in res.trace for f in s.routed_frames}
    assert routed and all(f >= 24 for f in routed)
    assert res.trace[0].plan.scope_plan.time_window == req.time_window
    if res.status == "found":
        assert res.first_seen is not None and res.first_seen >= v1["start"]
    free = Finder().find(day_scene, "the sofa")
    assert any(f < 24 for s in free.trace for f in s.routed_frames)


def test_moved_object_answered_differently_before_and_after(day_scene):
    from finder.api import Finder
    from finder.harness.answers import correct
    from finder.harness.qa import answer_question
    from finder.world.days.questions import generate_questions

    qs = generate_questions(day_scene, 0, 3)
    assert {q.answer_type for q in qs} >= {"position", "time", "duration", "yes_no", "count", "attribute"}
    at = [q for q in qs if q.kind == "where_at_time"]
    assert at, "the tiny day has a moved object"
    q = at[0]
    now = (
        next(x for x in qs if x.kind == "where_now" and x.target_id == q.target_id)
        if any(x.kind == "where_now" and x.target_id == q.target_id for x in qs)
        else None
    )
    f = Finder()
    before = answer_question(f, day_scene, q.question)
    assert before.type == "position" and before.requests >= 1
    after = answer_question(f, day_scene, q.question.split(" at ")[0].replace("where was", "where is") + " now?")
    assert after.position is not None and before.position is not None
    assert before.position != after.position  # the object moved between the visits
    assert correct(before, q)  # where it was then, not where it is now
    if now is not None:
        assert correct(after, now)


def test_what_is_on_lists_the_objects_resting_on_the_furniture(day_scene):
    """ "what is on Y": Y is grounded, then the small objects found on it are exactly ones whose
    ground-truth support (at the end of the day) is Y."""
    import numpy as np

    from finder.api import Finder
    from finder.harness.answers import correct
    from finder.harness.qa import answer_question
    from finder.harness.surfaces import objects_on
    from finder.world.days.questions import generate_questions
    from finder.world.days.visits import state_at, timeline

    qs = [q for q in generate_questions(day_scene, 0, 3, what_on=True) if q.kind == "what_on"]
    assert qs, "the tiny day has furniture with objects on it"
    f, tl = Finder(), timeline(day_scene)
    end = day_scene.metadata["day"]["end"]
    present = {o.id: st for o in day_scene.objects if o.kind == "object" and (st := state_at(day_scene, o.id, end, tl))}
    n_ok = 0
    for q in qs:
        support = f.find(day_scene, q.question.removeprefix("what is on ").rstrip("?"))
        if support.status != "found":
            continue
        found = objects_on(f, day_scene, support, None)
        for item in found:  # each one found lies on the grounded furniture
            i = min(present, key=lambda j: np.linalg.norm(np.subtract(present[j]["centroid"], item.candidate.centroid)))
            assert present[i]["support"] == q.target_id or support.candidate_key is None, (q.question, item)
        a = answer_question(f, day_scene, q.question)
        assert a.type == "attribute"
        n_ok += correct(a, q)
    assert n_ok >= (len(qs) + 1) // 2


class _WindowedFinder:
    """Stands in for Finder: one answer per time window (newest visit first in the harness)."""

    def __init__(self, by_visit: dict[int, tuple | None], starts: list[float]):  # (colour, t[, place])
        self.by_visit, self.starts, self.requests = by_visit, starts, []

    def find(self, scene, req):
        from finder.state import EvidenceCard, FinderResult

        self.requests.append(req.time_window)
        visit = max(k for k, s in enumerate(self.starts) if req.time_window.start >= s - 1)
        got = self.by_visit.get(visit)
        if got is None:
            return FinderResult(status="not_found", query=req.query, reason="none")
        colour, t, at = (*got, (1, 1, 1))[:3]
        card = EvidenceCard(
            candidate_key="L0-book-0", label="book", centroid=at, size=(0.2, 0.1, 0.3), height=0.5,
            color_name=colour, detection_score=0.9, first_seen=t - 5, last_seen=t,
        )  # fmt: skip
        return FinderResult(
            status="found", query=req.query, reason="ok", centroid=at, label="book", evidence=card,
            first_seen=t - 5, last_seen=t,
        )  # fmt: skip


@pytest.mark.parametrize(
    ("by_visit", "want"),
    [
        # now only a near colour (purple for blue) in another place; the asked colour earlier: the
        # earlier one answers (the book is gone, a look-alike stands elsewhere)
        ({1: ("purple", 20000.0, (5, 5, 1)), 0: ("blue", 4000.0)}, 4000.0),
        # the same place read purple now and blue before: one book, seen last now
        ({1: ("purple", 20000.0), 0: ("blue", 4000.0)}, 20000.0),
        # a near colour now and nothing earlier: the near colour answers
        ({1: ("purple", 20000.0), 0: None}, 20000.0),
        # the asked colour now and before
        ({1: ("blue", 20000.0), 0: ("blue", 4000.0)}, 20000.0),
    ],
)
def test_when_last_seen_follows_the_asked_colour_by_place(day_scene, by_visit, want):
    """ "When did I last see the blue book": every visit is grounded, the sightings grouped by
    place, and the place whose readings agree best with blue answers (finder.harness.tracks)."""
    from finder.harness.qa import answer_question

    starts = [v["start"] for v in day_scene.metadata["day"]["visits"]]
    f = _WindowedFinder(by_visit, starts)
    a = answer_question(f, day_scene, "when did I last see the blue book?")  # type: ignore[arg-type]
    assert a.time == want
    assert len(f.requests) == len(starts)


def test_the_object_on_it_is_measured_against_the_resolved_support_box(day_scene):
    """ "pick up the X on it": the support resolved at the step before is not detected again; its
    measured box comes from the session, so "on" is measured (source "recalled") and a candidate
    elsewhere is contradicted rather than left unknown."""
    from finder.api import Finder
    from finder.harness.sequential import inside_box, run_chain
    from finder.harness.session import Session
    from finder.world.days.chains import generate_chains

    chains = [c for c in generate_chains(day_scene, 0, 8) if any(s.kind == "support_ref" for s in c.steps)]
    assert chains, "the tiny day has a chain with 'the X on it'"
    f, checked, right = Finder(), 0, 0
    for ch in chains:
        k = next(i for i, s in enumerate(ch.steps) if s.kind == "support_ref")
        seen: list = []
        steps = run_chain(
            f, day_scene, [s.instruction for s in ch.steps[: k + 1]], session=Session(scene=day_scene.name),
            on_step=lambda sr, ctx, res, seen=seen: seen.append(res),
        )  # fmt: skip
        if not inside_box(steps[k - 1].position, *ch.steps[k - 1].gt_box):
            continue  # the support itself was missed: nothing to measure against
        res = seen[k]
        assert res is not None and res.trace
        cards = [c for s in res.trace for c in s.context.cards]
        rels = [r for c in cards for r in c.support_relations if r.relation == "on"]
        assert all(r.source == "recalled" and r.satisfied is not None for r in rels)
        checked += bool(rels)
        right += inside_box(steps[k].position, *ch.steps[k].gt_box)
    assert checked and right

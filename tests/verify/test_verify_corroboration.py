"""The first loop's answer needs the views' agreement (issue 27, finder.verify.corroboration): split
votes, one view, or few of the views that show its place lead to a follow-up, the target's
confusable categories detected under its name; from the second loop on the budget decides."""

from finder.config import FinderConfig
from finder.plan.hints import detection_phrases, with_checks, with_landmark_checks
from finder.state import (
    EvidenceCard,
    FinderRequest,
    LandmarkEvidence,
    LoopContext,
    LoopState,
    NextLoopHints,
    RelationSpec,
    SearchPlan,
    SelectionPlan,
    SupportPolicy,
    SupportRelationEvidence,
    TargetSpec,
)
from finder.verify.corroboration import (
    check_labels,
    doubts,
    landmark_doubts,
    landmarks_of,
    reports_confusions,
    vote_line,
)
from finder.verify.rule_judge import EvidenceJudge
from finder.verify.rule_selector import EvidenceSelector

REQ = FinderRequest(query="the cabinet")
CFG = FinderConfig(max_loops=3)
PLAN = SearchPlan(primary=TargetSpec(name="cabinet", role="primary", phrases=["cabinet", "cupboard"]))


def _card(key, views=4, sightings=5, votes=None, det=0.8, centroid=(0.0, 2.0, 0.5)):
    return EvidenceCard(
        candidate_key=key,
        label="cabinet",
        centroid=centroid,
        size=(0.8, 0.5, 0.9),
        height=0.0,
        detection_score=det,
        label_similarity=1.0,
        n_views=views,
        n_sightings=sightings,
        label_votes=votes or {"cabinet": 0.8 * views},
        views=list(range(views)),
    )


def _judge(cards, loop=0):
    ctx = LoopContext(loop_index=loop, query=REQ.query, primary="cabinet", cards=cards)
    sp = SelectionPlan(shortlist=[c.candidate_key for c in cards], view_allocation={c.candidate_key: [] for c in cards})
    sel = EvidenceSelector().select(None, REQ, PLAN, ctx, sp, {})
    state = LoopState(request=REQ).model_copy(update={"loop_index": loop})
    return EvidenceJudge().judge(REQ, PLAN, ctx, sel, state, CFG)


def test_doubts_name_what_the_views_do_not_agree_on():
    assert doubts(_card("a")) == []
    assert doubts(_card("a", views=1, sightings=1)) == ["detected in one view only"]
    low = doubts(_card("a", views=2, sightings=9))
    assert low == ["detected in 2 of the 9 searched views that show its place"]
    split = _card("a", votes={"cabinet": 1.6, "bookshelf": 1.5})
    assert doubts(split) == [vote_line(split)] and vote_line(split) == "label votes: cabinet 1.6, bookshelf 1.5"
    # a clear majority, or an agreement not measured (0 sightings), is no doubt
    assert doubts(_card("a", votes={"cabinet": 3.0, "bookshelf": 0.5})) == []
    assert doubts(_card("a", views=3, sightings=0)) == []


def test_a_corroborated_winner_is_accepted_in_the_first_loop():
    d = _judge([_card("a", det=0.9), _card("b", det=0.3, views=4, centroid=(3.0, 0.0, 0.5))])
    assert (d.action, d.selected) == ("accept", "a")


def test_a_winner_seen_in_few_of_its_views_is_followed_up_with_its_confusables():
    d = _judge([_card("a", views=1, sightings=6, det=0.9), _card("b", det=0.3, centroid=(3.0, 0.0, 0.5))])
    assert d.action == "continue" and d.hints is not None
    assert d.hints.follow_up_candidates == ["a"] and d.hints.preference == "routing"
    # the target's confusables that would not answer "cabinet" themselves, at most two
    assert len(d.hints.check_labels) == 2 and "cabinet" not in d.hints.check_labels
    assert all(c in d.reason for c in d.hints.check_labels)
    # the second loop: the doubt no longer holds the answer back
    d1 = _judge([_card("a", views=1, sightings=6, det=0.9), _card("b", det=0.3, centroid=(3.0, 0.0, 0.5))], loop=1)
    assert (d1.action, d1.selected) == ("accept", "a")


def test_a_split_vote_checks_the_label_it_split_with_first():
    split = _card("a", votes={"cabinet": 1.6, "bookshelf": 1.5}, det=0.9)
    assert check_labels(PLAN, [split])[0] == "bookshelf"
    d = _judge([split])
    assert d.action == "continue" and d.hints is not None and d.hints.check_labels[0] == "bookshelf"
    # one view only is looked at again, but no confusable is checked for it
    assert check_labels(PLAN, [_card("a", views=1, sightings=1)]) == []
    # a category a choice accepts is never checked against the target
    choice = PLAN.model_copy(update={"primary": PLAN.primary.model_copy(update={"any_of": ["bookshelf"]})})
    assert "bookshelf" not in check_labels(choice, [split])


def test_the_planner_detects_the_checked_categories_under_the_primary():
    prev = PLAN
    hints = NextLoopHints(check_labels=["bookshelf"])
    state = LoopState(request=REQ, hints=hints, previous_plan=prev).model_copy(update={"loop_index": 1})
    primary, effects = with_checks(PLAN.primary, state, CFG)
    assert primary.check_labels == ["bookshelf"]
    assert [e.kind for e in effects] == ["confusable_check"] and "'bookshelf'" in effects[0].text
    assert "bookshelf" in detection_phrases(primary, CFG) and detection_phrases(primary, CFG)[:2] == [
        "cabinet",
        "cupboard",
    ]
    # kept for the episode, with no new effect; nothing in the first loop or without feedback
    later = LoopState(request=REQ, previous_plan=PLAN.model_copy(update={"primary": primary}))
    kept, again = with_checks(PLAN.primary, later.model_copy(update={"loop_index": 2}), CFG)
    assert kept.check_labels == ["bookshelf"] and again == []
    assert with_checks(PLAN.primary, state.model_copy(update={"loop_index": 0}), CFG) == (PLAN.primary, [])
    assert with_checks(PLAN.primary, state, CFG.model_copy(update={"feedback": False})) == (PLAN.primary, [])


# ------------------------------------------------------------ a landmark that may be its confusable
LAMP_REQ = FinderRequest(query="the lamp on the desk")
DESK = TargetSpec(
    name="desk",
    role="support",
    phrases=["desk", "writing desk"],
    relation=RelationSpec(type="on"),
    support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
)
LAMP_PLAN = SearchPlan(primary=TargetSpec(name="lamp", role="primary", phrases=["lamp", "light"]), supports=[DESK])
NOISY = FinderConfig(max_loops=3, detector=FinderConfig().detector.with_(noise="realistic"))


def _lamp(key="l", landmark="L0-desk-0", satisfied=True, det=0.9):
    rel = SupportRelationEvidence(
        support_target="desk", relation="on", satisfied=satisfied, support_candidate_key=landmark
    )
    card = _card(key, det=det).model_copy(update={"label": "lamp", "label_votes": {"lamp": 3.2}})
    return card.model_copy(update={"support_relations": [rel], "relation_satisfied": satisfied})


def _lamp_judge(cards, landmarks, cfg=NOISY, loop=0):
    ctx = LoopContext(loop_index=loop, query=LAMP_REQ.query, primary="lamp", cards=cards, landmarks=landmarks)
    sp = SelectionPlan(shortlist=[c.candidate_key for c in cards], view_allocation={c.candidate_key: [] for c in cards})
    sel = EvidenceSelector().select(None, LAMP_REQ, LAMP_PLAN, ctx, sp, {})
    state = LoopState(request=LAMP_REQ).model_copy(update={"loop_index": loop})
    return EvidenceJudge().judge(LAMP_REQ, LAMP_PLAN, ctx, sel, state, cfg)


def test_a_deciding_landmark_seen_once_or_split_is_checked_as_its_confusables():
    once = {"L0-desk-0": LandmarkEvidence(label="desk", label_votes={"desk": 0.7}, n_views=1)}
    got = landmark_doubts(LAMP_PLAN, _lamp(), once, confusions=True)
    assert list(got) == ["desk"] and "one view" in got["desk"][0]
    assert got["desk"][1] == ["table", "dining table"]  # the vocabulary's confusables of desk, at most two
    # exact perception never reports a confusion: a landmark seen once stays a landmark
    assert landmark_doubts(LAMP_PLAN, _lamp(), once, confusions=False) == {}
    split = {"L0-desk-0": LandmarkEvidence(label="desk", label_votes={"desk": 1.0, "table": 0.9}, n_views=3)}
    got = landmark_doubts(LAMP_PLAN, _lamp(), split, confusions=False)
    assert got["desk"][1][0] == "table" and "label votes: desk 1.0, table 0.9" in got["desk"][0]
    # a landmark well seen, a relation not satisfied, or one checked already: no doubt
    seen = {"L0-desk-0": LandmarkEvidence(label="desk", label_votes={"desk": 4.0}, n_views=5)}
    assert landmark_doubts(LAMP_PLAN, _lamp(), seen, confusions=True) == {}
    assert landmark_doubts(LAMP_PLAN, _lamp(satisfied=None), once, confusions=True) == {}
    checked = DESK.model_copy(update={"check_labels": ["table", "dining table", "console table", "piano"]})
    done = LAMP_PLAN.model_copy(update={"supports": [checked]})
    assert landmark_doubts(done, _lamp(), once, confusions=True) == {}


def test_the_primary_is_never_checked_as_its_own_landmark():
    """ "the chair near the sofa": the sofa's confusable chair, detected under the sofa's name, would
    make the target its own landmark."""
    sofa = DESK.model_copy(update={"name": "sofa", "phrases": ["sofa", "couch"]})
    plan = SearchPlan(primary=TargetSpec(name="chair", role="primary", phrases=["chair", "seat"]), supports=[sofa])
    card = _lamp().model_copy(
        update={
            "support_relations": [
                SupportRelationEvidence(
                    support_target="sofa", relation="near", satisfied=True, support_candidate_key="s"
                )
            ]
        }
    )
    got = landmark_doubts(plan, card, {"s": LandmarkEvidence(label="sofa", n_views=1)}, confusions=True)
    assert all("chair" not in c for _, cs in got.values() for c in cs)


def test_the_first_loop_follows_a_doubted_landmark_up_and_the_next_decides():
    once = {"L0-desk-0": LandmarkEvidence(label="desk", label_votes={"desk": 0.7}, n_views=1)}
    d = _lamp_judge([_lamp()], once)
    assert d.action == "continue" and d.hints is not None
    assert d.hints.landmark_checks == {"desk": ["table", "dining table"]} and d.hints.check_labels == []
    assert "as the landmark 'desk'" in d.reason
    assert (_lamp_judge([_lamp()], once, loop=1).action, _lamp_judge([_lamp()], once, cfg=CFG).action) == (
        "accept",
        "accept",
    )  # the second loop decides; exact perception accepts at once
    # the planner detects the confusables under the landmark's name, traced as "landmark_check"
    state = LoopState(request=LAMP_REQ, hints=d.hints, previous_plan=LAMP_PLAN).model_copy(update={"loop_index": 1})
    supports, effects = with_landmark_checks(LAMP_PLAN.supports, state, NOISY)
    assert supports[0].check_labels == ["table", "dining table"]
    assert [e.kind for e in effects] == ["landmark_check", "landmark_check"] and "landmark 'desk'" in effects[0].text
    assert "table" in detection_phrases(supports[0], NOISY)
    later = state.model_copy(
        update={
            "loop_index": 2,
            "previous_plan": LAMP_PLAN.model_copy(update={"supports": supports}),
            "hints": NextLoopHints(),
        }
    )
    kept, again = with_landmark_checks(LAMP_PLAN.supports, later, NOISY)
    assert kept[0].check_labels == ["table", "dining table"] and again == []  # kept for the episode


def test_the_loop_hands_the_judge_its_landmarks():
    from finder.state import Candidate

    c = Candidate(
        key="L0-desk-0",
        target="desk",
        role="support",
        label="desk",
        centroid=(0, 0, 0),
        bbox_min=(0, 0, 0),
        bbox_max=(1, 1, 1),
        n_points=10,
        n_views=2,
        score=0.8,
        label_votes={"desk": 0.8, "table": 0.7},
    )
    assert landmarks_of({"desk": [c]}) == {
        "L0-desk-0": LandmarkEvidence(label="desk", label_votes={"desk": 0.8, "table": 0.7}, n_views=2)
    }
    assert reports_confusions(NOISY) and not reports_confusions(CFG)


def test_a_colour_only_near_the_asked_one_is_looked_at_again_in_the_first_loop():
    from finder.state import TargetAttributes, Verification
    from finder.verify.corroboration import colour_doubt

    white = PLAN.model_copy(
        update={"primary": PLAN.primary.model_copy(update={"attributes": TargetAttributes(color="white")})}
    )
    near = Verification(candidate_key="a", color_match="partial")
    assert colour_doubt(white, near) == ["its colour only partly matches 'white'"]
    assert colour_doubt(PLAN, near) == []  # the query names no colour
    assert colour_doubt(white, near.model_copy(update={"color_match": "strong"})) == []
    gray = _card("a", det=0.9).model_copy(update={"color_name": "gray", "color_rgb": (122, 111, 101)})
    ctx = LoopContext(loop_index=0, query="the white cabinet", primary="cabinet", cards=[gray])
    sp = SelectionPlan(shortlist=["a"], view_allocation={"a": []})
    req = FinderRequest(query="the white cabinet")
    sel = EvidenceSelector().select(None, req, white, ctx, sp, {})
    first = EvidenceJudge().judge(req, white, ctx, sel, LoopState(request=req), CFG)
    assert first.action == "continue" and "only partly matches 'white'" in first.reason
    later = LoopState(request=req).model_copy(update={"loop_index": 1})
    assert EvidenceJudge().judge(req, white, ctx, sel, later, CFG).action == "accept"  # the budget decides


def test_of_two_counters_near_the_table_the_closer_one_is_by_it():
    from finder.state import Verification
    from finder.verify.rule_judge import Assessed, _closest_fit

    def member(key, dist, relation="near", satisfied=True, table="T0"):
        rel = SupportRelationEvidence(
            support_target="table", relation=relation, satisfied=satisfied, distance=dist, support_candidate_key=table
        )
        card = _card(key).model_copy(update={"support_relations": [rel]})
        return Assessed(key, card, Verification(candidate_key=key), 0.8, [])

    far, close = member("a", 0.63), member("b", 0.45)
    assert _closest_fit([far, close]) == (close, "the one closest to its landmark")
    assert _closest_fit([far, member("b", 0.61)])[0] is far  # within CLOSER_M: the highest-scoring
    assert _closest_fit([member("a", 0.6, relation="on"), member("b", 0.1, relation="on")])[1] == "the highest-scoring"
    assert _closest_fit([far, member("b", None, satisfied=None)])[0] is far  # a distance not measured
    assert _closest_fit([far, member("b", 0.1, table="T1")])[0] is far  # each near a table of its own
    assert _closest_fit([far, member("b", 0.0)])[0] is far  # one lies on the table: not "by" it


def test_of_look_alikes_none_in_the_asked_colour_the_closest_colour_is_meant():
    from finder.state import Verification
    from finder.verify.rule_judge import Assessed, _closest_fit

    def member(key, rgb, match="partial"):
        card = _card(key).model_copy(update={"color_name": "gray", "color_rgb": rgb})
        return Assessed(key, card, Verification(candidate_key=key, color_match=match), 0.8, [])

    mid, light = member("a", (95, 94, 94)), member("b", (139, 139, 135))
    assert _closest_fit([mid, light], "white") == (light, "the one whose colour is closest to white")
    assert _closest_fit([mid, light], "black")[0] is mid
    assert _closest_fit([mid, member("b", (105, 105, 104))], "white")[0] is mid  # within the margin
    assert _closest_fit([mid, light])[0] is mid  # no colour asked
    assert _closest_fit([mid, member("b", (139, 139, 135), match="strong")], "white")[0] is mid  # one matches


def test_of_look_alikes_all_named_gray_lightness_singles_out_the_one_meant():
    from finder.state import Verification
    from finder.verify.rule_judge import Assessed, _closest_fit

    def member(key, rgb):
        card = _card(key).model_copy(update={"color_name": "gray", "color_rgb": rgb})
        return Assessed(key, card, Verification(candidate_key=key, color_match="strong"), 0.8, [])

    # two white counters in shade and a gray one beside them: all read "gray"
    white_a, white_b, gray = member("a", (171, 171, 168)), member("b", (132, 129, 127)), member("c", (99, 97, 96))
    assert _closest_fit([white_a, white_b, gray], "gray")[0] is gray
    assert _closest_fit([white_a, gray], "white")[0] is white_a
    assert _closest_fit([white_a, white_b, gray], "white")[0] is white_a  # 171 vs 132: 1.3 times lighter
    assert _closest_fit([white_b, member("d", (120, 120, 120))], "gray")[0] is white_b  # too alike: the best
    assert _closest_fit([white_a, gray], "blue")[0] is white_a  # not a shade of gray: the best


def test_of_tied_serving_categories_the_one_that_serves_the_use_clearly_best_is_meant(monkeypatch):
    from finder.state import TargetSpec, Verification
    from finder.verify import rule_judge as RJ
    from finder.verify.rule_judge import Assessed, _best_serving

    def member(key, label):
        card = _card(key).model_copy(update={"label": label})
        return Assessed(key, card, Verification(candidate_key=key), 0.8, [])

    def scores(bed, stand):
        monkeypatch.setattr(RJ, "category_scores", lambda text: ("minilm", ((bed, "bed"), (stand, "nightstand"))))

    stand, bed = member("a", "nightstand"), member("b", "bed")
    night = TargetSpec(name="bed", role="primary", phrases=["bed", "bed"], any_of=["nightstand"], purpose="to sleep")
    scores(0.47, 0.41)
    assert _best_serving([stand, bed], night) == [bed]
    assert _best_serving([stand], night) == [stand]  # the only one seen answers
    scores(0.47, 0.45)  # within half the serving margin: a tie, the judge's other rules decide
    assert _best_serving([stand, bed], night) == [stand, bed]
    scores(0.47, 0.41)
    choice = night.model_copy(update={"purpose": ""})  # a choice question: the ranking decides
    assert _best_serving([stand, bed], choice) == [stand, bed]

"""Corroboration: what an answer of the first loop needs from a real detector's views (issue 27).

A real detector confuses labels on a share of views, misses objects, and reports clutter; the
first loop searches a budgeted subset of frames. So the evidence judge accepts in the first loop
only a candidate that the views agree on. ``doubts`` lists what they do not agree on:

- **split votes**: the candidate's label holds less than ``SPLIT_SHARE`` of its label votes
  (``Candidate.label_votes``, "label votes: desk 2.1, table 1.4");
- **one view**: the candidate was detected in one view only;
- **low view agreement**: of at least ``MIN_SIGHTINGS`` searched views that show its place, fewer
  than ``LOW_AGREEMENT`` detected it (``finder.perceive.sightings``): the signature of a confusion
  (a desk reported as a table on a tenth of its views) or of a false positive;
- **a colour only near the asked one**: the query names a colour and the candidate's measured
  colour matches it only partly (gray for "white", black for "gray"): the object asked for may
  stand in a view the first loop did not search, and its look-alike is all that was seen
  (``colour_doubt``);
- **an inconclusive relation**: measured against a detected landmark, the relation is neither
  satisfied nor violated (a landmark just beyond "near"): the landmark instance that decides may
  not be detected yet (a missed or confused landmark).

A doubted answer is followed up (``EvidenceJudge``): fresh views of the candidate, and, on split
votes or low agreement, the target's confusable categories detected under its name
(``check_labels``, the hint kind "confusable_check"), so the next loop's candidates vote between
them and an object seen as its confusable in most views takes that label. From the second loop on
the doubts no longer stop an answer: the budget decides.

A relation is only as sure as its landmark. The landmark that decides an answer (a relation
satisfied against a detected landmark candidate, ``LoopContext.landmarks``) is doubted when its
own label votes split, or, under a detector that reports confusions (``reports_confusions``),
when it was detected in one view only: a table reported as a desk on one view is a desk landmark
of one view. Either way, when its category has confusable categories (``vocab.confusable``) that
are not the primary's own, the first loop follows up by detecting them under the landmark's name
(``landmark_checks``, the hint kind "landmark_check"): the landmark's candidates then vote, and a
relation is measured against the candidates labelled as the landmark's category only
(``EvidenceBuilder.named_supports``), so the next loop decides on a landmark that stood the check.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from finder.language import vocab as V
from finder.language.kinds import kind_of
from finder.perceive.faults import detector_fault_options
from finder.perceive.sightings import agreement
from finder.state import Candidate, EvidenceCard, LandmarkEvidence, SearchPlan, Verification

if TYPE_CHECKING:
    from finder.config import FinderConfig

SPLIT_SHARE = 0.7  # the label's share of the votes below which the votes are split
MIN_SIGHTINGS = 3  # views showing the place before the agreement is read
LOW_AGREEMENT = 0.34  # share of those views that detected it, below which it is low
MAX_CHECKS = 2  # confusable categories checked per target


def vote_line(card: EvidenceCard) -> str:
    """ "label votes: desk 2.1, table 1.4" (empty when the views agree on one label)."""
    if len(card.label_votes) < 2:
        return ""
    return "label votes: " + ", ".join(f"{k} {v:.1f}" for k, v in card.label_votes.items())


def split_votes(card: EvidenceCard) -> bool:
    total = sum(card.label_votes.values())
    return len(card.label_votes) > 1 and total > 0 and card.label_votes.get(card.label, 0.0) / total < SPLIT_SHARE


def low_agreement(card: EvidenceCard) -> bool:
    a = agreement(card.n_views, card.n_sightings)
    return a is not None and card.n_sightings >= MIN_SIGHTINGS and a < LOW_AGREEMENT


def doubts(card: EvidenceCard) -> list[str]:
    """What the views do not agree on about ``card`` (module docstring); empty: corroborated."""
    out = []
    if split_votes(card):
        out.append(vote_line(card))
    if card.n_views == 1:  # (0: not measured, e.g. a card built from memory)
        out.append("detected in one view only")
    if low_agreement(card):
        out.append(f"detected in {card.n_views} of the {card.n_sightings} searched views that show its place")
    for r in card.support_relations:  # measured against a detected landmark, but neither near nor far
        if r.satisfied is None and r.source == "detected":
            out.append(f"'{r.relation} {r.support_target}' inconclusive")
    return out


def colour_doubt(plan: SearchPlan, ver: Verification) -> list[str]:
    """The doubt of a candidate whose colour only partly matches the colour the query names
    (module docstring); empty when the query names none or the colour matches or contradicts."""
    want = plan.primary.attributes.color
    if not want or ver.color_match != "partial":
        return []
    return [f"its colour only partly matches '{want}'"]


def check_labels(plan: SearchPlan, cards: list[EvidenceCard]) -> list[str]:
    """The confusable categories to detect under the primary's name for ``cards`` (split votes or
    low agreement only): first the other labels the doubted cards' views voted for, then the
    target's confusables (``vocab.confusable``), leaving out those that would answer the query
    themselves (a kind of the target, a category of a choice) and those checked already; at most
    ``MAX_CHECKS``."""
    doubted = [c for c in cards if split_votes(c) or low_agreement(c)]
    want = V.canonical(plan.primary.name)
    if not doubted or want is None:
        return []
    answers = {V.canonical(n) for n in plan.primary.any_of}
    done = set(plan.primary.check_labels)
    voted = [V.canonical(k) for c in doubted for k in c.label_votes]
    out: list[str] = []
    for c in dict.fromkeys([*(v for v in voted if v), *V.confusable(want)]):
        if c == want:
            continue
        if c in done or c in answers or kind_of(c, want):
            continue
        out.append(c)
        if len(out) >= MAX_CHECKS:
            break
    return out


def landmarks_of(supports: dict[str, list[Candidate]]) -> dict[str, LandmarkEvidence]:
    """Support candidate key -> what the judge reads of it (``LoopContext.landmarks``)."""
    return {
        c.key: LandmarkEvidence(label=c.label, label_votes=dict(c.label_votes), n_views=c.n_views)
        for cands in supports.values()
        for c in cands
    }


def reports_confusions(config: FinderConfig) -> bool:
    """Whether the run's detector may report an object under a confusable category: any model
    detector; the annotation detector only with ``confusion_rate`` or ``false_positive_rate`` > 0
    (exact annotation never does, and a clean run's landmarks seen once stay answers)."""
    if getattr(config.detector, "name", "") != "annotation":
        return True
    opts = detector_fault_options(config)
    return any(float(opts.get(k, 0) or 0) > 0 for k in ("confusion_rate", "false_positive_rate"))


def _landmark_split(lm: LandmarkEvidence) -> bool:
    total = sum(lm.label_votes.values())
    return len(lm.label_votes) > 1 and total > 0 and lm.label_votes.get(lm.label, 0.0) / total < SPLIT_SHARE


def _checkable(plan: SearchPlan, support: str, lm: LandmarkEvidence) -> list[str]:
    """The categories a landmark ``support`` may be instead (its other votes, then its confusables),
    leaving out its own and its kinds (``named_supports`` counts a kind of the landmark as the
    landmark), the primary's and kinds of it (detecting the target as a landmark would measure it
    against itself), and those checked already; at most ``MAX_CHECKS``. A broader category stays
    (a desk is a kind of table: "table" is checked, and a table is not counted as a desk)."""
    own = V.canonical(support)
    spec = next((t for t in plan.supports if t.name == support), None)
    if own is None or spec is None:
        return []
    avoid = {V.canonical(n) for n in (plan.primary.name, *plan.primary.any_of)}
    done = set(spec.check_labels)
    out: list[str] = []
    for c in dict.fromkeys([*(V.canonical(k) for k in lm.label_votes), *V.confusable(own)]):
        if not c or c == own or c in done or c in avoid or kind_of(c, own):  # a kind of it counts as it
            continue
        if any(a and (kind_of(c, a) or kind_of(a, c)) for a in avoid):
            continue
        out.append(c)
        if len(out) >= MAX_CHECKS:
            break
    return out


def landmark_doubts(
    plan: SearchPlan, card: EvidenceCard, landmarks: dict[str, LandmarkEvidence], confusions: bool
) -> dict[str, tuple[str, list[str]]]:
    """Support name -> (why, the categories to check) for each landmark that decides ``card`` (a
    relation satisfied against a detected landmark candidate) and is doubted (module docstring):
    its votes split, or, when the detector reports ``confusions``, it was seen in one view only."""
    out: dict[str, tuple[str, list[str]]] = {}
    for r in card.support_relations:
        lm = landmarks.get(r.support_candidate_key or "")
        if r.satisfied is not True or r.source != "detected" or lm is None or r.support_target in out:
            continue
        if _landmark_split(lm):
            why = ", ".join(f"{k} {v:.1f}" for k, v in lm.label_votes.items())
            why = f"landmark '{r.support_target}' ({r.support_candidate_key}) label votes: {why}"
        elif confusions and lm.n_views == 1:
            why = f"landmark '{r.support_target}' ({r.support_candidate_key}) detected in one view only"
        else:
            continue
        check = _checkable(plan, r.support_target, lm)
        if check:
            out[r.support_target] = (why, check)
    return out

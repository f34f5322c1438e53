"""Two-hop relations: a relative clause on a landmark, read both ways.

"the lamp on the table that stands by the sofa": the clause "that stands by the sofa" may
describe the table (two hops: the lamp is on a table, and that table is near the sofa) or the
lamp (one hop: the lamp is near the sofa). English allows both, so the plan keeps the clause as
the sofa's relation with ``RelationSpec.of = "table"`` and the evidence measures both:

- *two hops*: the *hosts* are the candidates of the landmark ``of`` that bear out the target's own
  relation to it (the tables the lamp is on, measured as that relation always is); the clause's
  relation is then measured from each host to the clause's landmark (the best host-landmark
  pair, satisfied first, then nearest - ``relations.best_pairwise``). No host: unknown while
  some host relation is unknown, else false;
- *one hop*: the target to the clause's landmark, as any relation.

The relation holds when either reading bears it out and fails when both measure it false;
otherwise it is unknown. The card's ``metrics`` say which reading held (``two_hop`` /
``one_hop``: 1 true, 0 false, -1 unknown) and which host (``host_key`` is not a metric: the
host's key is appended to the evidence's ``support_candidate_key`` as "landmark via host").
A candidate that holds the clause by both readings is right however it is read; one that holds
it by one reading only is right under that reading: its relation term in the card's rank score
counts ``ONE_READING`` instead of 1 (``reading_weight``), so the first wins a tie against the
second, and two candidates that each hold it by a different reading stay tied - an ambiguity the
judge reports as for any tie.
"""

from __future__ import annotations

import numpy as np

from finder.evidence import relations as rel
from finder.state import Candidate, RelationType, SupportRelationEvidence

Verdict = bool | None
ONE_READING = 0.8  # the relation term of a clause borne out by one of its two readings only
UNMARKED_HOP = 0.5  # the relation term of an unmarked phrase borne out by the landmark's reading only


def reading_weight(r: SupportRelationEvidence) -> float:
    """The relation term of a satisfied relation: 1, or ``ONE_READING`` for a relative clause on a
    landmark that one of its two readings measured false (``metrics`` one_hop / two_hop); for an
    unmarked phrase, the target's own reading counts 1 and the landmark's alone ``UNMARKED_HOP``
    (``attachment_weight``)."""
    m = r.metrics
    if m.get("unmarked"):
        return attachment_weight(r)
    if "two_hop" in m and "one_hop" in m and 0.0 in (m["one_hop"], m["two_hop"]):
        return ONE_READING
    return 1.0


def attachment_weight(r: SupportRelationEvidence) -> float:
    """``UNMARKED_HOP`` for a satisfied phrase said right after a holder with no relative pronoun
    ("the book on the coffee table beside the pillow") that only the landmark's reading bears out
    (the coffee table is beside the pillow, the book is not): the target's own reading is how such
    a phrase is mostly meant ("the cutting board on the counter next to the kettle"), so a
    candidate that bears it out itself wins; 1 otherwise."""
    m = r.metrics
    if m.get("unmarked") and r.satisfied is True and m.get("one_hop") != 1.0:
        return UNMARKED_HOP
    return 1.0


def _code(ok: Verdict) -> float:
    return -1.0 if ok is None else float(ok)


def hosts(
    kind: RelationType,
    cand: Candidate,
    host_cands: list[Candidate],
    t: rel.RelationThresholds,
    pose: np.ndarray | None = None,
) -> tuple[list[Candidate], bool]:
    """The candidates of the host landmark that bear out ``cand``'s relation ``kind`` to it, and
    whether some other host's relation is unknown (so a missing host may still be found)."""
    measure = rel.PAIRWISE[kind](pose)
    found, unknown = [], False
    for h in rel.others(cand, host_cands):
        ok = measure(cand, h, t)[0]
        if ok is True:
            found.append(h)
        elif ok is None:
            unknown = True
    return found, unknown


def two_hop(
    kind: RelationType,
    negated: bool,
    host_list: list[Candidate],
    landmarks: list[Candidate],
    t: rel.RelationThresholds,
) -> tuple[Verdict, float | None, Candidate | None, Candidate | None, dict[str, float]]:
    """The clause's relation measured from the hosts: (verdict, distance, host, landmark, metrics)
    of the best host-landmark pair (satisfied first, then nearest; ties by key)."""
    best = None
    for h in host_list:
        found = rel.best_pairwise(kind, h, landmarks, t, None, negated)
        if found is None:
            continue
        sup, (ok, dist, metrics) = found
        rank = (ok is not True, dist if dist is not None else np.inf, h.key, sup.key)
        if best is None or rank < best[0]:
            best = (rank, ok, dist, h, sup, metrics)
    if best is None:
        return None, None, None, None, {}
    _, ok, dist, h, sup, metrics = best
    return ok, dist, h, sup, metrics


def combine(
    one: SupportRelationEvidence,
    two: tuple[Verdict, float | None, Candidate | None, Candidate | None, dict[str, float]],
    unknown_hosts: bool,
    unmarked: bool = False,
) -> SupportRelationEvidence:
    """The clause's evidence from both readings (module docstring): ``one`` the one-hop
    measurement, ``two`` the two-hop one (``two_hop``); ``unknown_hosts`` whether a host relation
    was unknown (then a false two-hop reading is unknown, not false); ``unmarked``: the phrase had
    no relative pronoun (``metrics["unmarked"]``, ``attachment_weight``)."""
    ok2, dist2, host, sup2, metrics2 = two
    if ok2 is False and unknown_hosts:
        ok2 = None
    if host is None and not unknown_hosts:
        ok2 = False  # no candidate of the host landmark bears out the target's relation to it
    ok1 = one.satisfied
    ok = True if True in (ok1, ok2) else (False if ok1 is False and ok2 is False else None)
    metrics = {**one.metrics, "one_hop": _code(ok1), "two_hop": _code(ok2), **({"unmarked": 1.0} if unmarked else {})}
    if ok2 is True and ok1 is not True and sup2 is not None and host is not None:
        return one.model_copy(
            update={
                "satisfied": True,
                "distance": dist2,
                "support_candidate_key": f"{sup2.key} via {host.key}",
                "metrics": {**metrics, **{f"hop_{k}": v for k, v in metrics2.items()}},
            }
        )
    return one.model_copy(update={"satisfied": ok, "metrics": metrics})

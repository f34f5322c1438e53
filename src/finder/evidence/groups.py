"""Groups of candidates of one category: "the lone stool", "one of the twin lamps", "the middle
chair of the row", "whichever of the four mugs ...", "the only lamp on the desk" (issue 26).

Every definition works on the primary's candidates of its own category (for the rankings: the
ranking pool of ``finder.evidence.ranking``; for membership: the candidates whose label is the
target's category, as the pool reads it, inside the hard scope). Two candidates that are one
physical object (``relations.same_object``) count once. Gaps are box gaps
(``geometry.box_distance``, 0 when the boxes touch).

- *chained within t*: linked by a path of candidates whose consecutive gaps are at most t (single
  linkage: a row of chairs 0.5 m apart is one group however long it is).
- *a group that stands apart* (``clear_groups``): a set of two or more candidates chained within
  its inner gap (the widest link it needs) whose nearest other candidate is at least
  ``SEPARATION`` (0.5 m) farther than that: two lamps 1.9 m apart either side of a bed with the
  third lamp 4 m away are a pair; three mugs 0.3, 0.4 m apart are a group of three, not a pair.
  The whole pool always stands apart (nothing is outside it).
- ``PAIR_GAP`` (2.5 m): the widest inner gap of a pair (twin lamps flank a bed or a sofa);
  ``ROW_GAP`` (2.0 m): of a row or any other group ("one of the three stools").
- *isolation* (``RankQuantity`` "isolation"): the gap from the candidate to the nearest other
  candidate of the pool, capped at ``ALONE`` (10 m), which is also the value of a candidate with
  no other (a pool of one is trivially lone). "the lone stool", "the chair on its own": isolation
  max, decided with the rankings' group margin (``RankMargins.group_margin``, 0.25 m).
- *centrality* ("centrality"): the candidate's row is the largest group of three or more that
  stands apart within ``ROW_GAP`` and holds it; its centrality the distance from its centroid to
  the row's centroid along the row's principal line (the first principal axis of the members'
  centroids on the floor plane). With no such row, the members of a pair that stands apart are
  measured (the two tie: a pair, like any even row, has no middle and the ranking is not
  decisive); any other candidate is in no row (no value). "the middle chair of the row", "the
  centre one": centrality min.
- *membership* (``GroupSpec``): a candidate fits when it is in a group that stands apart, within
  the spec's gap (``group_gap``), with the spec's size (two or more when the spec gives none).
  When some candidate fits, a candidate that does not is contradicted (``strict`` specs;
  "whichever of the four mugs" only hints the size). When none fits, nothing is decided
  (``satisfied`` None): the candidates seen so far may lack a member that later frames show.
  Any member that fits answers the query (the judge accepts either of the twins,
  ``finder.verify.rule_judge``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np

from finder import geometry as geo
from finder.evidence.relations import same_object
from finder.language import vocab as V
from finder.state import Candidate, EvidenceCard, GroupEvidence, GroupSpec

ROW_GAP = 2.0  # metres: the widest link of a row or any group but a pair
PAIR_GAP = 2.5  # metres: the widest link of a pair (twin lamps either side of a bed)
SEPARATION = 0.5  # metres: a group stands apart when its nearest outsider is this much farther
ALONE = 10.0  # metres: isolation of a candidate with no other of its category (and the cap)
ROW_MIN = 3  # members a row needs to have a middle
MIN_LABEL = 0.55  # label similarity that makes a card a member of the target's category (as the pool)


class Cluster(NamedTuple):
    """A group that stands apart: its members, its widest inner link and its nearest outsider."""

    members: list[Candidate]
    inner: float
    outer: float  # inf when nothing is outside it

    @property
    def keys(self) -> frozenset[str]:
        return frozenset(c.key for c in self.members)


def _gap(a: Candidate, b: Candidate) -> float:
    return geo.box_distance(a.bbox_min, a.bbox_max, b.bbox_min, b.bbox_max)


def gap_matrix(cands: Sequence[Candidate]) -> np.ndarray:
    """(n, n) box gaps between ``cands`` (``geometry.box_gap``, Euclidean over the axes)."""
    lo = np.array([c.bbox_min for c in cands], float).reshape(-1, 3)
    hi = np.array([c.bbox_max for c in cands], float).reshape(-1, 3)
    return np.linalg.norm(geo.box_gap(lo[:, None], hi[:, None], lo[None], hi[None]), axis=-1)


def distinct(cands: Sequence[Candidate]) -> list[Candidate]:
    """``cands`` without those that are one physical object with an earlier one."""
    out: list[Candidate] = []
    for c in cands:
        if not any(same_object(c, o) for o in out):
            out.append(c)
    return out


def _components(gaps: np.ndarray, t: float) -> list[list[int]]:
    """Index groups chained within ``t`` (first-member order)."""
    n = len(gaps)
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(*np.nonzero(np.triu(gaps <= t, 1)), strict=True):
        parent[root(int(j))] = root(int(i))
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def chain_groups(cands: Sequence[Candidate], gap: float = ROW_GAP) -> list[list[Candidate]]:
    """The groups of ``cands`` chained within ``gap`` (input order kept inside a group; groups
    ordered by their first member)."""
    return [[cands[i] for i in g] for g in _components(gap_matrix(cands), gap)]


def clear_groups(cands: Sequence[Candidate], max_gap: float, separation: float = SEPARATION) -> list[Cluster]:
    """Every group of two or more of ``cands`` (one per physical object) that stands apart (module
    docstring) with an inner gap of at most ``max_gap``, smallest inner gap first."""
    cands = distinct(cands)
    gaps = gap_matrix(cands)
    levels = sorted({float(g) for g in gaps[np.triu_indices(len(cands), 1)] if g <= max_gap})
    seen: dict[frozenset[int], float] = {}
    for t in levels:  # a group is first whole at its widest inner link
        for g in _components(gaps, t):
            if len(g) > 1:
                seen.setdefault(frozenset(g), t)
    out = []
    for idx, inner in seen.items():
        rest = [j for j in range(len(cands)) if j not in idx]
        outer = float(gaps[np.ix_(sorted(idx), rest)].min()) if rest else math.inf
        if outer - inner >= separation:
            out.append(Cluster([cands[i] for i in sorted(idx)], inner, outer))
    return out


def isolation(cand: Candidate, pool: Sequence[Candidate]) -> float:
    """Box gap to the nearest other candidate of ``pool`` (not one object with ``cand``), capped at
    ``ALONE``; ``ALONE`` when there is none."""
    gaps = [_gap(cand, o) for o in pool if o.key != cand.key and not same_object(cand, o)]
    return min([ALONE, *gaps])


def principal_offset(cand: Candidate, group: Sequence[Candidate]) -> float:
    """Distance from ``cand``'s centroid to ``group``'s centroid along the group's principal line
    (floor plane; the first principal axis of the members' centroids)."""
    xy = np.array([c.centroid[:2] for c in group], dtype=float)
    mean = xy.mean(axis=0)
    centred = xy - mean
    if len(group) < 2 or not np.any(centred):
        return 0.0
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    return float(abs((np.asarray(cand.centroid[:2], float) - mean) @ vt[0]))


def rows(pool: Sequence[Candidate]) -> list[Cluster]:
    """The rows of ``pool``: the largest groups of ``ROW_MIN`` or more that stand apart within
    ``ROW_GAP`` (none inside a larger one); without any, the pairs that stand apart."""
    clear = clear_groups(pool, ROW_GAP)
    big = [c for c in clear if len(c.members) >= ROW_MIN] or [c for c in clear if len(c.members) == 2]
    return [c for c in big if not any(c.keys < o.keys for o in big)]


def centrality(cand: Candidate, pool: Sequence[Candidate]) -> float | None:
    """The module docstring's centrality of ``cand`` among ``pool``; None when it is in no row."""
    members = [cand, *(c for c in pool if c.key != cand.key)]
    for row in rows(members):
        if cand.key in row.keys:
            return principal_offset(cand, row.members)
    return None


# ---------------------------------------------------------------- membership
def _members(cards: Sequence[EvidenceCard], target: str, min_label: float) -> list[EvidenceCard]:
    """Cards of the target's category inside the hard scope: those labelled exactly the target's
    category when there are any (as the ranking pool), else those similar enough."""
    want = V.canonical(target) if target else None
    inside = [c for c in cards if c.label_similarity >= min_label and c.room_binding.in_hard_scope is not False]
    exact = [c for c in inside if want is not None and V.canonical(c.label) == want]
    return exact or inside


def group_gap(spec: GroupSpec) -> float:
    """The box gap that chains the spec's group: its own, else ``PAIR_GAP`` for a pair and
    ``ROW_GAP`` for any other group."""
    return spec.gap if spec.gap is not None else (PAIR_GAP if spec.kind == "pair" else ROW_GAP)


def fits(spec: GroupSpec, size: int) -> bool:
    """Whether a group of ``size`` members is the group the spec names."""
    return size == spec.size if spec.size is not None else size >= 2


def _own_cluster(key: str, clusters: Sequence[Cluster], fitting: Sequence[Cluster]) -> Cluster | None:
    """The group reported for candidate ``key``: the largest fitting group that holds it, else
    the smallest group standing apart that holds it; None when it is in none."""
    mine = [c for c in fitting if key in c.keys]
    if mine:
        return max(mine, key=lambda c: len(c.members))
    held = [c for c in clusters if key in c.keys]
    return min(held, key=lambda c: len(c.members)) if held else None


def group_cards(
    spec: GroupSpec,
    cards: list[EvidenceCard],
    candidates: Mapping[str, Candidate],
    target: str = "",
    min_label: float = MIN_LABEL,
) -> list[EvidenceCard]:
    """``cards`` with ``group`` filled for the members of the target's category (module
    docstring); other cards unchanged. A spec of kind "only" measures nothing."""
    if spec.kind == "only":
        return cards
    members = {c.candidate_key for c in _members(cards, target, min_label) if c.candidate_key in candidates}
    cands = distinct([candidates[k] for k in sorted(members)])
    gap = group_gap(spec)
    clusters = clear_groups(cands, gap)
    fitting = [c for c in clusters if fits(spec, len(c.members))]
    want = f"{spec.size}" if spec.size is not None else "two or more"
    said = f"'{spec.word or spec.kind}': {want}"
    out = []
    for card in cards:
        key = card.candidate_key
        if key not in members:
            out.append(card)
            continue
        if all(c.key != key for c in cands):  # one object with another member: that member's group
            key = next((c.key for c in cands if same_object(candidates[key], c)), key)
        own = _own_cluster(key, clusters, fitting)
        size = len(own.members) if own is not None else 1
        ok = own is not None and fits(spec, size)
        where = (
            f"in a group of {size} standing apart (links up to {own.inner:.2f} m, next one {own.outer:.2f} m)"
            if own is not None
            else f"in no group standing apart within {gap:.1f} m"
        )
        ev = GroupEvidence(
            members=[m.key for m in own.members] if own is not None else [card.candidate_key],
            size=size,
            satisfied=ok if fitting else None,
            reason=f"{where} ({said})" + ("" if fitting else f"; no group of {want} seen yet"),
        )
        out.append(card.model_copy(update={"group": ev}))
    return out


def group_contradiction(spec: GroupSpec | None, ev: GroupEvidence | None) -> str | None:
    """Why a card is not one of the stated group (a strict spec, its group measured as another
    size while a group of the stated size was seen); None otherwise."""
    if spec is None or ev is None or not spec.strict or ev.satisfied is not False:
        return None
    want = f"{spec.size}" if spec.size is not None else "two or more"
    return f"not one of the '{spec.word or spec.kind}' ({want}): {ev.reason.split(' (')[0]}"

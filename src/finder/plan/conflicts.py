"""Clauses the rule planner refuses rather than drops (``RequestError``, exit 2, error kind "input"):
room or floor mentions that share no room, a clause and its own negation, two relations to one
landmark that cannot both hold (``OPPOSED_RELATIONS``), and counts over ``finder.limits.MAX_COUNT``."""

from __future__ import annotations

from typing import TYPE_CHECKING

from finder.errors import RequestError
from finder.language import relations as R
from finder.language import vocab as V
from finder.limits import MAX_COUNT
from finder.plan.parse import ParsedQuery, ParsedTarget
from finder.plan.rooms import resolve_room, room_kind
from finder.state import (
    FinderRequest,
)

if TYPE_CHECKING:
    pass


# without a scene, the room types stand for the scene's rooms (scopes are named by room type)
ROOM_TYPE_ROWS: list[tuple[str, str | None, int | None]] = [(rt, rt, None) for rt in V.ROOM_TYPES]

PROXIMITY_RELATIONS = R.PROXIMITY

# Two relations to the same landmark that cannot both hold ("on the table under the table"), and
# the relations that put the target near its landmark (denied by "not near" / "far from").
OPPOSED_RELATIONS = {
    frozenset(p)
    for p in (
        ("on", "under"),
        ("above", "under"),
        ("left_of", "right_of"),
        ("in_front_of", "behind"),
        ("on", "holds"),
        ("above", "holds"),
        ("inside", "holds"),
    )
}

CLOSE_RELATIONS = R.PROXIMITY | {"on", "under", "inside", "holds"}

ROOM_FIX = "name one room, or join them with 'or' to search both ('in the bathroom or the kitchen')"

FLOOR_FIX = "name one floor, or join them with 'or' to search both ('on the first or second floor')"

NEGATION_FIX = "drop one of the two clauses"

RELATION_FIX = "keep one of the two relations, or say 'the other ...' when a second landmark is meant"


def _conflict(first: str, second: str, why: str, fix: str) -> RequestError:
    """The error for two clauses of a request that cannot both hold (see the module docstring)."""
    return RequestError(f"conflicting clauses {first!r} and {second!r}: {why}", fix)


def _storeys(specs: list, text: str, known: set[int], scene_name: str, notes: list[str] | None) -> set[int]:
    """The storeys a floor mention names: "upper" / "top" against the scene's ``known`` floors;
    a number the scene lacks is refused (RequestError), one without floor information noted.
    ``notes`` None reads a negated mention: nothing refused, nothing noted."""
    out: set[int] = set()
    for spec in specs:
        if isinstance(spec, str):  # "upper" / "top": relative to the scene's storeys
            if len(known) >= 2:
                out |= {max(known)} if spec == "top" else {f for f in known if f > min(known)}
            elif notes is not None:
                notes.append(f"query names the {spec} floor but the scene has floors {sorted(known)}")
        elif notes is None or (known and spec in known):
            out.add(int(spec))
        elif known:
            raise RequestError(
                f"floor {spec} ({text!r}; floor 0 is the ground floor) is not in scene {scene_name!r}",
                f"floors in this scene: {', '.join(map(str, sorted(known)))}",
            )
        else:
            notes.append(f"floor {spec} requested but the scene has no floor information")
    return out


def _rows_without_scene(parsed: ParsedQuery, request: FinderRequest) -> list[tuple[str, str | None, int | None]]:
    """The rooms a plan without a scene stands for: the room types, and every other room word
    the request names ("attic", "bedroom 2"), each kept as a room of its own."""
    rows = list(ROOM_TYPE_ROWS)
    words = [request.room] if request.room else []
    words += [w for m in parsed.mentions if m.kind == "room" for w in m.values]
    words += [w for t in [parsed.primary, *parsed.supports] if t is not None for w in t.rooms]
    for w in dict.fromkeys(words):
        if not resolve_room(w, rows):
            rows.append((w, room_kind(w) or V.normalize(w), None))
    return rows


def _refuse_counts(parsed: ParsedQuery) -> None:
    """A count over ``finder.limits.MAX_COUNT`` is bad input (RequestError naming the clause and the limit)."""
    for t in [parsed.primary, *parsed.supports]:
        if t is not None and t.count is not None and t.count > MAX_COUNT:
            raise RequestError(
                f"the count {t.count:,} in {t.clause or t.text!r} is more than a scene holds: the limit is "
                f"{MAX_COUNT} (finder.limits.MAX_COUNT)",
                f"give a count of at most {MAX_COUNT}, or drop the number ('the shelf with books')",
            )


def _same_landmark(a: ParsedTarget, b: ParsedTarget) -> bool:
    """Whether two landmark phrases name one object: the same category, neither "the other",
    and no attribute said differently ("the red table" and "the blue table" are two; "on the
    shelf, but not the top shelf": a shelf, not the top one)."""
    if a.name != b.name or a.other or b.other:
        return False
    if set(a.attributes.other) != set(b.attributes.other):
        return False
    return all(
        getattr(a.attributes, f) is None or getattr(b.attributes, f) in (None, getattr(a.attributes, f))
        for f in ("color", "size", "material")
    )


def _refuse_conflicts(parsed: ParsedQuery) -> None:
    """Refuse two clauses that cannot both hold for one target (RequestError naming both): a
    relation to a landmark and its own negation ("on the table and not on the table", "next to
    the sofa, far from the sofa"), two opposed relations to one landmark (``OPPOSED_RELATIONS``:
    "on the table under the table"), and the parser's own (``ParsedQuery.conflicts``: "against
    the wall ... not against the wall")."""
    for a_text, b_text in parsed.conflicts:
        raise _conflict(a_text, b_text, "a clause and its own negation", NEGATION_FIX)
    for k, a in enumerate(parsed.supports):
        for b in parsed.supports[k + 1 :]:
            if not _same_landmark(a, b):
                continue
            ra, rb = a.relation or "near", b.relation or "near"
            if a.negated == b.negated:
                clash = not a.negated and frozenset((ra, rb)) in OPPOSED_RELATIONS
                why = f"a {parsed.primary.name if parsed.primary else 'target'} cannot be both"
            else:
                pos, neg = (ra, rb) if b.negated else (rb, ra)
                clash = pos == neg or (neg == "near" and pos in CLOSE_RELATIONS)
                why = "a clause and its own negation"
            if clash:
                raise _conflict(
                    a.clause or a.text, b.clause or b.text, why, RELATION_FIX if "both" in why else NEGATION_FIX
                )

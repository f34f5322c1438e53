"""Questions about what changed over a recorded day (question set version 3), with ground truth.

Kinds beyond :mod:`finder.world.days.questions`'s, each in several wordings (picked by the random
stream; the wording lives here only, the harness reads questions without these templates):

==============  ==========================================================  =========
kind            e.g.                                                        answer
==============  ==========================================================  =========
what_moved      what moved between 08:00 and 12:30?                         attribute
new_since       what is new since this morning?                             attribute
before_move     where was the red mug before it was moved?                  position
room_more       which room has more mugs, the kitchen or the bedroom?       attribute
ever_left       did the red mug ever leave the kitchen?                     yes_no
==============  ==========================================================  =========

Ground truth reads the object timeline a second into each visit (an object is *present* at a visit
when an interval holds a second into it): ``what_moved`` accepts every category of an object present at
both visits whose centroid changed between them; ``new_since`` every category of an object present
at the last visit and absent at the named one; ``before_move`` is the place an object left at its
only move; ``room_more`` counts objects present at the end of the day (``kind_of`` names);
``ever_left`` is "yes" when the object was ever in another room or absent after it first appeared
(a wording that asks "did it stay" turns the answer round). As quality control, a question is
only about what the recording shows: moved and new objects seen (QC pixel threshold) in the
visits compared (no "what is new" when an object there all along is seen only in the later
visit), and objects of ``before_move`` / ``ever_left`` seen in every visit they are in. A named time is a visit's clock time,
or the part of the day ("this morning": 05-12, "this afternoon": 12-17, "this evening": 17-24)
when only that visit falls in it.
"""

from __future__ import annotations

import math
from typing import Any

from finder.language.vocab import plural
from finder.world.days.questions import _Questions, _words, kind_of

CHANGE_QUESTION_VERSION = 1
PARTS_OF_DAY = (("morning", 5, 12), ("afternoon", 12, 17), ("evening", 17, 24))
MOVED_M = 0.05  # a centroid that changed by more than this moved


def _hour(clock: str) -> int:
    return int(clock.split(":")[0])


def visit_phrase(clocks: list[str], k: int, rng) -> str:
    """How a question names visit ``k``: "this morning" when it is the day's only morning visit
    (half of the time), else its clock time ("8:00" or "08:00")."""
    h = _hour(clocks[k])
    part = next((p for p, a, b in PARTS_OF_DAY if a <= h < b), None)
    alone = part is not None and sum(a <= _hour(c) < b for p, a, b in PARTS_OF_DAY if p == part for c in clocks) == 1
    if alone and rng.random() < 0.5:
        return f"this {part}"
    return clocks[k].lstrip("0") if rng.random() < 0.5 and not clocks[k].startswith("00") else clocks[k]


class _Changes(_Questions):
    """The change kinds over ``_Questions``' timeline, visits and named objects."""

    def __init__(self, *a: Any, first_id: int = 0):
        super().__init__(*a)
        self.first_id = first_id
        day = self.scene.day
        self.clocks = [str(v.get("clock") or "") for v in self.visits]
        self.starts = [float(v["start"]) for v in self.visits]
        self.ok = day is not None and len(self.visits) >= 2 and all(self.clocks)

    def add(self, kind, text: str, **kw: Any) -> None:
        super().add(kind, text, **kw)
        self.out[-1].id = f"{self.scene.name}-qa{self.first_id + len(self.out) - 1:03d}"

    def at(self, i: int, v: int) -> dict[str, Any] | None:
        """Object ``i``'s interval during visit ``v`` (a second into it: intervals share their ends)."""
        return self.state(i, self.starts[v] + 1.0)

    def seen_in(self, i: int, v: int) -> bool:
        """Whether a frame of visit ``v`` shows object ``i`` at the QC pixel threshold."""
        lo, hi = self.visits[v]["frames"]
        return any(lo <= fi <= hi for fi in self.seen.get(i, []))

    def seen_whenever_there(self, i: int) -> bool:
        """Whether every visit that has object ``i`` shows it (what a question about it may assume)."""
        return all(self.seen_in(i, v) for v in range(len(self.visits)) if self.at(i, v) is not None)

    def pick(self, options: list[str]) -> str:
        return options[self.rng.randrange(len(options))]

    def moved_between(self, a: int, b: int) -> list[int]:
        out = []
        for i in self.objs:
            sa, sb = self.at(i, a), self.at(i, b)
            if sa is not None and sb is not None and math.dist(sa["centroid"], sb["centroid"]) > MOVED_M:
                if self.seen_in(i, a) and self.seen_in(i, b):  # a move one can see
                    out.append(i)
        return out

    def what_moved(self) -> None:
        n, last = len(self.visits), len(self.visits) - 1
        pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
        self.rng.shuffle(pairs)
        for a, b in pairs[: self.per_kind * 2]:
            if sum(q.kind == "what_moved" for q in self.out) >= self.per_kind:
                break
            ids = self.moved_between(a, b)
            if not ids:
                continue
            pa = visit_phrase(self.clocks, a, self.rng)
            opts = [
                f"what moved between {pa} and {self.clocks[b]}?",
                f"which object was moved between {pa} and {self.clocks[b]}?",
            ]
            if b == last:
                opts += [f"what has been moved since {pa}?", f"what is in another place now than at {pa}?"]
            cats = sorted({self.objs[i].category for i in ids})
            detail = {"from_visit": a, "to_visit": b, "ids": sorted(ids)}
            self.add(
                "what_moved",
                self.pick(opts),
                temporal=True,
                answer=cats[0],
                accept=cats,
                at=self.starts[a],
                detail=detail,
            )

    def new_since(self) -> None:
        last = len(self.visits) - 1
        order = list(range(last))
        self.rng.shuffle(order)
        for a in order[: self.per_kind]:
            ids = [
                i for i in self.objs if self.at(i, a) is None and self.at(i, last) is not None and self.seen_in(i, last)
            ]
            # an object there all along that only the last visit shows would look new: not asked then
            hidden = [
                i
                for i in self.objs
                if self.at(i, a) is not None and self.at(i, last) is not None
                and self.seen_in(i, last) and not self.seen_in(i, a)
            ]  # fmt: skip
            if not ids or hidden:
                continue
            pa = visit_phrase(self.clocks, a, self.rng)
            opts = [
                f"what is new since {pa}?",
                f"what appeared after {pa}?",
                f"what is there now that was not there at {pa}?",
            ]
            cats = sorted({self.objs[i].category for i in ids})
            detail = {"since_visit": a, "ids": sorted(ids)}
            self.add(
                "new_since",
                self.pick(opts),
                temporal=True,
                answer=cats[0],
                accept=cats,
                at=self.starts[a],
                detail=detail,
            )

    def before_move(self) -> None:
        n = 0
        for i in self.order(self.now):
            if n >= self.per_kind:
                break
            ivs = self.tl.get(i, [])
            places = [
                iv for k, iv in enumerate(ivs) if k == 0 or math.dist(iv["centroid"], ivs[k - 1]["centroid"]) > MOVED_M
            ]
            gaps = any(ivs[k]["start"] > ivs[k - 1]["end"] for k in range(1, len(ivs)))
            if len(places) != 2 or gaps or not self.seen_whenever_there(i):
                continue
            x = self.named[i]
            opts = [
                f"where was {x} before it was moved?",
                f"where did {x} stand before somebody moved it?",
                f"where was {x} originally?",
            ]
            self.placed("before_move", self.pick(opts), i, places[0], temporal=True)
            n += 1

    def room_more(self) -> None:
        rooms = sorted(r.name for r in self.scene.rooms)
        cats = sorted({o.category for o in self.objs.values()})
        changed_cats = {self.objs[i].category for i in self.changed if i in self.objs}
        self.rng.shuffle(cats)
        cats.sort(key=lambda c: c not in changed_cats)
        n = 0
        for c in cats:
            if n >= self.per_kind:
                break
            count = {
                r: sum(
                    kind_of(self.objs[i].category, c) and (s := self.state(i, self.end)) is not None and s["room"] == r
                    for i in self.objs
                )
                for r in rooms
            }
            pair = [r for r in rooms if count[r]]
            if not pair:
                continue
            r1 = self.rng.choice(pair)
            others = [r for r in rooms if count[r] != count[r1]]
            if not others:
                continue
            r2 = self.rng.choice(others)
            a, b = (r1, r2) if self.rng.random() < 0.5 else (r2, r1)
            cs, wa, wb = plural(c), _words(a), _words(b)
            opts = [
                f"which room has more {cs}, the {wa} or the {wb}?",
                f"are there more {cs} in the {wa} or in the {wb}?",
                f"where are there more {cs} now, in the {wa} or the {wb}?",
            ]
            best = a if count[a] > count[b] else b
            detail = {"rooms": [a, b], "counts": [count[a], count[b]]}
            self.add(
                "room_more",
                self.pick(opts),
                temporal=c in changed_cats,
                category=c,
                answer=best,
                room=best,
                detail=detail,
            )
            n += 1

    def ever_left(self) -> None:
        left: list[tuple[int, str, bool]] = []
        stayed: list[tuple[int, str, bool]] = []
        for i in self.order(self.visible):
            ivs = self.tl.get(i, [])
            if not ivs or not self.seen_whenever_there(i):
                continue
            room = ivs[0]["room"]
            gone = any(iv["room"] != room for iv in ivs) or any(
                ivs[k]["start"] > ivs[k - 1]["end"] for k in range(1, len(ivs))
            )
            gone = gone or ivs[-1]["end"] < self.end
            (left if gone else stayed).append((i, room, gone))
        mix = [x for pair in zip(left, stayed) for x in pair]
        for i, room, gone in mix[: self.per_kind]:
            x, r = self.named[i], _words(room)
            ask_stay = self.rng.random() < 0.4
            if ask_stay:
                text = self.pick([f"was {x} in the {r} all day?", f"did {x} stay in the {r} the whole day?"])
            else:
                text = self.pick([f"did {x} ever leave the {r}?", f"has {x} been out of the {r} at any time today?"])
            yes = gone != ask_stay
            self.about(
                "ever_left", text, i, temporal=gone, answer="yes" if yes else "no", room=room, detail={"left": gone}
            )


def generate_change_questions(scene, seed: int = 0, per_kind: int = 3, qc=None, first_id: int = 0) -> list:
    """Up to ``per_kind`` questions of each change kind (module docstring); ids from ``first_id``."""
    from finder.world.queries.qc import QCConfig

    q = _Changes(scene, seed, per_kind, qc or QCConfig(), first_id=first_id)
    if not q.ok:
        return []
    q.rng.seed(f"change-questions:{seed}:{scene.name}")
    q.what_moved()
    q.new_since()
    q.before_move()
    q.room_more()
    q.ever_left()
    return q.out


__all__ = ["PARTS_OF_DAY", "generate_change_questions", "visit_phrase"]

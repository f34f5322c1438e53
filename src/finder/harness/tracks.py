"""An object asked by its colour, followed across the recording's visits by place.

"When did I last see the black mug?" is asked of a mug that may be gone: the newest visits then
show its nearest look-alike, a dark gray mug read as black in some of them. Stopping at the
newest visit whose grounding reads the asked colour answers with the look-alike; skipping a visit
whose reading names another colour skips the object itself when its room's light shifts it (a
yellow jar read green). Here the object is grounded in every visit; the sightings are grouped
into *tracks* by place (one object standing in one place over visits: centroids within
``SAME_PLACE_M``), each track is scored by how well its colour readings agree with the asked
colour over all its sightings (by name; a reading of another name within ``NEAR_DE`` of it is a
near colour), and the best track is the object. Tracks that agree equally by name (a white plant
in shade and a gray plant, both "near" white) are told apart by how close their colours are
(mean CIELAB distance to the asked colour, by ``colours.MARGIN``), then by the latest seen. Its newest sighting answers.
Each visit's grounding is first moved to a look-alike of its loop whose colour is clearly closer
to the asked one (``finder.harness.colours.closest_colour``): a visit whose loop saw the object
and its look-alike both keeps the object. Before the best track is taken to end, each later visit
is searched again at its place (``look_where_it_was``): a small object a whole-home search routed
no view of is still there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from finder.harness.colours import MARGIN, closest_colour, colour_distance
from finder.language import vocab as V
from finder.state import FinderResult, TimeWindow

if TYPE_CHECKING:
    from finder.harness.qa import _Asker

SAME_PLACE_M = 0.15  # two sightings this close, in different visits, are one object staying put
NEAR_DE = 30.0  # CIELAB delta E to the asked colour's nearest prototype: a near colour, whatever its name
LEVEL_SCORE = {"strong": 1.0, "partial": 0.5, "unclear": 0.5, "mismatch": 0.0}


@dataclass
class Track:
    """Sightings of one object in one place, oldest first: (window index, result)."""

    sightings: list[tuple[int, FinderResult]] = field(default_factory=list)

    def score(self, want: str) -> float:
        """Mean colour agreement with ``want`` over the sightings."""
        levels = [LEVEL_SCORE[_level(r, want)] for _, r in self.sightings]
        return sum(levels) / len(levels)

    def distance(self, want: str) -> float:
        """Mean CIELAB distance of the sightings' colours to ``want`` (inf: none measured)."""
        ds = [
            d
            for _, r in self.sightings
            if r.evidence is not None and (d := colour_distance(r.evidence.color_rgb, want)) is not None
        ]
        return sum(ds) / len(ds) if ds else math.inf

    @property
    def newest(self) -> tuple[int, FinderResult]:
        return self.sightings[-1]


def _level(r: FinderResult, want: str) -> str:
    """The reading's agreement with ``want`` by colour name; one named another colour whose
    colour lies within ``NEAR_DE`` of the asked one is a near colour (a yellow jar in shade is
    named green)."""
    ev = r.evidence
    got = ev.color_name if ev is not None else None
    level = V.colour_level(got, want) if got else "unclear"
    d = colour_distance(ev.color_rgb, want) if ev is not None else None
    return "partial" if level == "mismatch" and d is not None and d <= NEAR_DE else level


def tracks_of(found: list[tuple[int, FinderResult]]) -> list[Track]:
    """Sightings (in time order) grouped by place: each joins the track whose newest sighting is
    within ``SAME_PLACE_M`` of it, or starts a new one."""
    out: list[Track] = []
    for k, r in found:
        if r.centroid is None:
            continue
        near = [t for t in out if math.dist(t.newest[1].centroid or r.centroid, r.centroid) <= SAME_PLACE_M]
        if near:
            near[0].sightings.append((k, r))
        else:
            out.append(Track([(k, r)]))
    return out


def best_track(
    asker: _Asker, windows: list[TimeWindow | None], want: str
) -> tuple[FinderResult | None, TimeWindow | None]:
    """The newest sighting of the track whose colour agrees best with ``want`` (module docstring);
    ``windows`` newest first, as ``finder.harness.qa._search`` takes them."""
    order = list(reversed(windows))  # oldest first
    found: list[tuple[int, FinderResult]] = []
    for k, w in enumerate(order):
        res = asker.run(asker.request(w))
        if res is not None and res.status == "found":
            found.append((k, closest_colour(res, want)))
    tracks = tracks_of(found)
    if not tracks:
        return None, None
    best = _best(tracks, want)
    again = look_where_it_was(asker, order, best, want)
    k, res = best.newest
    asker.ans.evidence.append(
        "tracks by place: "
        + "; ".join(f"{len(t.sightings)} sighting(s), colour {t.score(want):.2f}" for t in tracks)
        + (f"; seen again where it was in visit(s) {', '.join(str(j + 1) for j in again)}" if again else "")
        + f"; answering from visit {k + 1}"
    )
    return res, order[k]


def _best(tracks: list[Track], want: str) -> Track:
    """The track agreeing best with ``want`` by name; among tracks that agree equally but not
    fully (look-alikes both "near" the asked colour), those within ``MARGIN`` of the closest
    colour; then the latest seen. Fully agreeing tracks are one object that moved: the latest."""
    top = max(round(t.score(want), 6) for t in tracks)
    tied = [t for t in tracks if round(t.score(want), 6) == top]
    if top < 1.0:
        dist = {id(t): t.distance(want) for t in tied}
        closest = min(dist.values())
        tied = [t for t in tied if dist[id(t)] <= closest + MARGIN]  # inf: no colour measured
    return max(tied, key=lambda t: t.newest[0])


def look_where_it_was(asker: _Asker, order: list[TimeWindow | None], track: Track, want: str) -> list[int]:
    """Before the track ends, the visits after its newest sighting are searched again at its place:
    in its room, the candidate nearest its remembered position first (a referent memory hint). A
    small object stays unseen by a whole-home search that routes no view of it; one found within
    ``SAME_PLACE_M`` of the place, its colour not contradicting ``want``, extends the track. The
    window indices of the sightings added (``order`` oldest first); the first visit without one ends
    the search."""
    from finder.plan.context import REFERENT, REMEMBERED
    from finder.state import MemoryHint

    added: list[int] = []
    for j in range(track.newest[0] + 1, len(order)):
        last = track.newest[1]
        room = last.evidence.room_binding.room if last.evidence is not None else None
        if last.centroid is None or room is None:
            break
        hint = MemoryHint(
            label=f"{REMEMBERED} {asker.entity}", position=last.centroid, room=room, source=REFERENT, confidence=0.9
        )
        res = asker.run(asker.request(order[j], room).model_copy(update={"memory_hints": [hint]}))
        if res is None or res.status != "found" or res.centroid is None:
            break
        if math.dist(res.centroid, last.centroid) > SAME_PLACE_M or _level(res, want) == "mismatch":
            break
        track.sightings.append((j, res))
        added.append(j)
    return added

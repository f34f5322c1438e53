"""An object asked by its colour, followed across the recording's visits by place.

"When did I last see the black mug?" is asked of a mug that may be gone: the newest visits then
show its nearest look-alike, a dark gray mug read as black in some of them. Stopping at the
newest visit whose grounding reads the asked colour answers with the look-alike; skipping a visit
whose reading names another colour skips the object itself when its room's light shifts it (a
yellow jar read green). Here the object is grounded in every visit; the sightings are grouped
into *tracks* by place (one object standing in one place over visits: centroids within
``SAME_PLACE_M``), each track is scored by how well its colour readings agree with the asked
colour over all its sightings (by name; a reading of another name within ``NEAR_DE`` of it is a
near colour), and the best track is the object (ties: the track seen latest). Its newest
sighting answers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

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

    @property
    def newest(self) -> tuple[int, FinderResult]:
        return self.sightings[-1]


def _level(r: FinderResult, want: str) -> str:
    """The reading's agreement with ``want`` by colour name; one named another colour whose
    colour lies within ``NEAR_DE`` of the asked one is a near colour (a yellow jar in shade is
    named green)."""
    from finder.harness.colours import colour_distance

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
            found.append((k, res))
    tracks = tracks_of(found)
    if not tracks:
        return None, None
    best = max(tracks, key=lambda t: (round(t.score(want), 6), t.newest[0]))
    k, res = best.newest
    asker.ans.evidence.append(
        "tracks by place: "
        + "; ".join(f"{len(t.sightings)} sighting(s), colour {t.score(want):.2f}" for t in tracks)
        + f"; answering from visit {k + 1}"
    )
    return res, order[k]

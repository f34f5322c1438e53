"""Look-alikes the colour names cannot tell apart, told apart by how close their colours are.

Shading moves a white kitchen counter's pixels to a light gray: it is then named "gray", as the
gray counter beside it, and "the white counter" has two equally good answers by name. A person
describing one of two look-alikes by colour means the one that looks closer to it. So when the
loop's answer is not a strong colour match, the cards of its evidence of the same category are
compared by CIELAB distance to the asked colour (its nearest prototype in
``finder.evidence.color``), and a card closer by ``MARGIN`` or more becomes the answer.
"""

from __future__ import annotations

from finder.evidence.color import COLOUR_MARGIN, colour_distance
from finder.language import vocab as V
from finder.state import EvidenceCard, FinderResult

MARGIN = COLOUR_MARGIN  # CIELAB units (delta E): a clearly closer colour, not shading noise

__all__ = ["MARGIN", "as_answer", "closest_colour", "colour_distance"]


def closest_colour(res: FinderResult, want: str | None) -> FinderResult:
    """``res``, or the card of its loop's evidence (same category) whose colour is closer to
    ``want`` by ``MARGIN`` when ``res`` itself is not a strong colour match (module docstring)."""
    ev = res.evidence
    if not want or res.status != "found" or ev is None or res.centroid is None:
        return res
    if ev.color_name and V.colour_level(ev.color_name, want) == "strong":
        return res
    mine = colour_distance(ev.color_rgb, want)
    if mine is None:
        return res
    key = V.canonical(ev.label) or ev.label
    ctx = next((s.context for s in reversed(res.trace) if s.context is not None), None)
    cards = [c for c in (ctx.cards if ctx is not None else []) if (V.canonical(c.label) or c.label) == key]
    scored = [(d, c) for c in cards if (d := colour_distance(c.color_rgb, want)) is not None]
    if not scored:
        return res
    d, best = min(scored, key=lambda dc: dc[0])
    if d > mine - MARGIN:
        return res
    return as_answer(
        res, best, f"{best.candidate_key}: closer to {want} than the loop's answer (delta E {d:.0f} vs {mine:.0f})"
    )


def as_answer(res: FinderResult, c: EvidenceCard, reason: str) -> FinderResult:
    """``res`` pointing at the card ``c`` instead: its place, box, label, views and times, with ``reason``."""
    half = [s / 2 for s in c.size]
    return res.model_copy(
        update={
            "centroid": c.centroid,
            "bbox_min": tuple(a - h for a, h in zip(c.centroid, half, strict=True)),
            "bbox_max": tuple(a + h for a, h in zip(c.centroid, half, strict=True)),
            "candidate_key": c.candidate_key,
            "label": c.label,
            "evidence": c,
            "views": list(c.views),
            "first_seen": c.first_seen,
            "last_seen": c.last_seen,
            "reason": reason,
        }
    )

"""The typed optional parts of a scene: what ``scene.json``'s ``"metadata"`` object holds.

On disk nothing changed: ``scene.json`` keeps one free-form ``"metadata"`` object (the world
generator writes ``walls``, ``day`` and ``object_timeline`` there; loaders add ``up_axis``). In
memory the parts code reads are declared fields of ``Scene``:

=================== ============================== ===========================================
``scene.json`` key  ``Scene`` field                written by
=================== ============================== ===========================================
``up_axis``         ``up_axis: str | None``        a native scene, or the loader's guess
``up_vector``       ``up_vector: list | None``     the loader's guess (``guess_up_axis``)
``walls``           ``walls: list[Wall] | None``   the world generator (wall pieces, doors cut out)
``day``             ``day: DayInfo | None``        a recorded day (``finder.world.days.visits``)
``object_timeline`` ``timeline: dict | None``      a recorded day: per object id its ``Interval`` s
anything else       ``extra: dict[str, Any]``      kept as written (generator settings, floors,
                                                   doors, a loader's ``intrinsics_source``, ...)
=================== ============================== ===========================================

``split_metadata`` turns the on-disk object into those fields, ``join_metadata`` back (what
``Scene.metadata`` shows). Every part keeps keys it does not declare (``extra="allow"``), so a
scene read and shown again lists what its file says.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, TypeAdapter, ValidationError

from finder.errors import SceneError

__all__ = ["DayInfo", "Interval", "Visit", "VisitChanges", "Wall", "join_metadata", "split_metadata"]


class _Part(BaseModel):
    model_config = ConfigDict(extra="allow")

    def as_dict(self) -> dict[str, Any]:
        """The record as ``scene.json`` holds it (the keys it was given, undeclared ones too)."""
        return self.model_dump(exclude_unset=True)


class Wall(_Part):
    """A physical wall piece ``a``-``b`` (world x, y; a third value is ignored) on ``floor``
    (None: not said), from height ``z0`` to ``z1``."""

    a: list[float]
    b: list[float]
    floor: int | None = None
    z0: float | None = None
    z1: float | None = None


class Visit(_Part):
    """Visit ``visit`` of a day: from clock time ``clock``, ``start``-``end`` seconds since the day's
    start, frames ``frames[0]``..``frames[1]``."""

    visit: int = 0
    clock: str | None = None
    start: float = 0.0
    end: float | None = None
    frames: list[int] = []


class VisitChanges(_Part):
    """What changed before visit ``visit``: ``moved`` (``{id, from, to, onto}``), ``removed`` and
    ``added`` object ids."""

    visit: int = 0
    moved: list[dict[str, Any]] = []
    removed: list[int] = []
    added: list[int] = []


class DayInfo(_Part):
    """A recorded day: its ``start_clock`` ("07:00"), ``visits``, ``changes`` and ``end`` (seconds)."""

    start_clock: str | None = None
    visits: list[Visit] = []
    changes: list[VisitChanges] = []
    end: float | None = None


class Interval(_Part):
    """Where an object was from ``start`` to ``end`` (seconds since the day's start): the visit it
    appeared there, its room, support and box."""

    start: float
    end: float
    visit: int | None = None
    room: str | None = None
    support: int | None = None
    centroid: list[float] | None = None
    bbox_min: list[float] | None = None
    bbox_max: list[float] | None = None


_TIMELINE = TypeAdapter(dict[int, list[Interval]])
_TYPED = ("up_axis", "up_vector", "walls", "day", "object_timeline")


def _walls(value: Any) -> list[Wall]:
    """The wall records that parse; a malformed one is ignored, not fatal (as the readers always did)."""
    out = []
    for w in value if isinstance(value, list) else []:
        try:
            out.append(Wall.model_validate(w))
        except ValidationError:
            continue
    return out


def split_metadata(meta: dict[str, Any], where: str = "scene.json") -> dict[str, Any]:
    """``scene.json``'s ``"metadata"`` as ``Scene`` keyword arguments (``up_axis``, ``up_vector``,
    ``walls``, ``day``, ``timeline``, ``extra``). A ``day`` or ``object_timeline`` that does not
    parse is a SceneError naming it (``where``: the file)."""
    out: dict[str, Any] = {"extra": {k: v for k, v in meta.items() if k not in _TYPED}}
    for key in ("up_axis", "up_vector"):
        if key in meta:
            out[key] = meta[key]
    parsers = (("walls", "walls", _walls), ("day", "day", DayInfo.model_validate))
    for key, name, parse in (*parsers, ("object_timeline", "timeline", _TIMELINE.validate_python)):
        if key not in meta:
            continue
        if not meta[key]:  # null, [] or {}: no part (every reader took it so), shown as written
            out["extra"][key] = meta[key]
            continue
        try:
            out[name] = parse(meta[key])
        except ValidationError as e:
            err = e.errors()[0]
            loc = ".".join(map(str, err["loc"]))
            raise SceneError(
                f"{where}: metadata.{key}{'.' + loc if loc else ''}: {err['msg']}",
                "write it as finder world generate --long does (see finder.world.days.visits), or leave it out",
            ) from None
    return out


def join_metadata(
    *,
    up_axis: str | None = None,
    up_vector: list[float] | None = None,
    walls: list[Wall] | None = None,
    day: DayInfo | None = None,
    timeline: dict[int, list[Interval]] | None = None,
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The typed parts back as ``scene.json``'s ``"metadata"`` object (a new dict)."""
    out = dict(extra or {})
    if up_axis is not None:
        out["up_axis"] = up_axis
    if up_vector is not None:
        out["up_vector"] = list(up_vector)
    if walls is not None:
        out["walls"] = [w.as_dict() for w in walls]
    if day is not None:
        out["day"] = day.as_dict()
    if timeline is not None:
        out["object_timeline"] = {str(k): [iv.as_dict() for iv in ivs] for k, ivs in timeline.items()}
    return out

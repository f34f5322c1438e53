"""CachedDetector: detections cached per (scene, frame, phrase, detector.cache_key()).

Later loops and repeated queries often ask the same frame x phrase again (locked phrases,
follow-up views); detection is the expensive stage, so its results are kept in memory and,
when ``cache_dir`` is given, on disk as one small JSON file per entry (safe to delete). An
empty result is cached too: "nothing found here" is also an answer (but not for a frame the
scene could not read: that frame was skipped, not searched). The target/role of a
cached detection is rewritten to the asking query, since the same phrase may serve another
target in another request.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

from finder.errors import ConfigError, FinderError
from finder.limits import loads_json
from finder.stages import Detector, PhraseQuery
from finder.state import Detection

if TYPE_CHECKING:
    from finder.scene import Scene


def _digest(*parts: object) -> str:
    return hashlib.sha1("|".join(map(str, parts)).encode()).hexdigest()[:20]


CACHE_DIR_FIX = "set detection_cache_dir to a folder you can write, or to null to cache in memory only"


def check_cache_dir(cache_dir: str | Path) -> Path:
    """The folder ``detection_cache_dir`` names, created if missing; a ConfigError before any work
    when it cannot hold the cache: a file, under a file, or not writable."""
    what = f"detection_cache_dir {str(cache_dir)!r}"
    if not str(cache_dir).strip():  # Path("") is the working folder: never meant
        raise ConfigError(f"{what} is empty", CACHE_DIR_FIX)
    try:
        p = Path(cache_dir).expanduser()
        have = next(q for q in (p, *p.parents) if q.exists())  # the deepest part that exists
        if not have.is_dir():
            where = "is a file" if have == p else f"lies under {have}, a file"
            raise ConfigError(f"{what} {where}, not a folder", CACHE_DIR_FIX)
        if not os.access(have, os.W_OK | os.X_OK):
            raise ConfigError(f"{what} is not writable ({have} is read-only)", CACHE_DIR_FIX)
        p.mkdir(parents=True, exist_ok=True)
    except (OSError, ValueError, RuntimeError) as e:  # ValueError: a NUL in the name; RuntimeError: no home
        raise ConfigError(f"{what} cannot be used: {getattr(e, 'strerror', None) or e}", CACHE_DIR_FIX) from None
    return p


class CachedDetector(Detector):
    """Wraps any Detector; ``hits``/``misses`` count (frame, phrase) lookups. A ``cache_dir`` is
    checked here (``check_cache_dir``), when the stages are built, before any work."""

    def __init__(self, detector: Detector, cache_dir: str | Path | None = None):
        self.detector = detector
        self.name = detector.name
        self.cache_dir = check_cache_dir(cache_dir) if cache_dir is not None else None
        self._mem: dict[tuple[str, int, str, str], list[Detection]] = {}
        self._events: list[str] = []
        self.hits = 0
        self.misses = 0

    def cache_key(self) -> str:
        return self.detector.cache_key()

    def reset(self) -> None:  # the cache itself outlives episodes; the wrapped detector's memory does not
        self.detector.reset()

    def drain_events(self) -> list[str]:
        events, self._events = self._events, []
        return self.detector.drain_events() + events

    @property
    def stats(self) -> dict[str, int]:
        return {"hits": self.hits, "misses": self.misses, "entries": len(self._mem)}

    def _scene_id(self, scene: Scene) -> str:
        return f"{scene.name}@{scene.root}"

    def _path(self, key: tuple[str, int, str, str]) -> Path | None:
        if self.cache_dir is None:
            return None
        return self.cache_dir / _digest(key[0], key[3]) / f"{_digest(key[1], key[2])}.json"

    def _get(self, key: tuple[str, int, str, str]) -> list[Detection] | None:
        if key in self._mem:
            return self._mem[key]
        path = self._path(key)
        if path is None:
            return None
        try:
            if path.is_file():
                rec = loads_json(path.read_text(), str(path), "delete the cache entry")
                if rec.get("key") == list(key):  # guard against a (vanishingly rare) digest collision
                    dets = [Detection.model_validate(d) for d in rec["detections"]]
                    self._mem[key] = dets
                    return dets
        except (OSError, ValueError, KeyError, TypeError, AttributeError, FinderError):
            pass  # an unreadable or corrupt entry is a miss, and gets rewritten
        return None

    def _put(self, key: tuple[str, int, str, str], dets: list[Detection]) -> None:
        self._mem[key] = dets
        path = self._path(key)
        if path is None:
            return
        tmp = path.with_suffix(".tmp")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp.write_text(json.dumps({"key": list(key), "detections": [d.model_dump(mode="json") for d in dets]}))
            tmp.replace(path)  # atomic: a reader never sees half a file
        except OSError as e:  # e.g. the disk filled up during the run: the cache is only a saving
            with contextlib.suppress(OSError):
                tmp.unlink(missing_ok=True)
            self._events.append(
                f"detection cache: cannot write {path} ({e.strerror or e}); detections are kept in memory only"
            )
            self.cache_dir = None

    def detect(self, scene: Scene, frame_indices: list[int], queries: list[PhraseQuery]) -> list[Detection]:
        sid, dkey = self._scene_id(scene), self.detector.cache_key()
        found: dict[tuple[int, str], list[Detection]] = {}
        missing: dict[str, tuple[PhraseQuery, list[int]]] = {}
        phrases = {q.phrase: q for q in reversed(queries)}  # one lookup per phrase, first query wins
        for phrase, q in phrases.items():
            for fi in frame_indices:
                got = self._get((sid, fi, phrase, dkey))
                if got is None:
                    self.misses += 1
                    missing.setdefault(phrase, (q, []))[1].append(fi)
                else:
                    self.hits += 1
                    found[(fi, phrase)] = got
        # phrases missing on the same frames go in one call, so image models encode each frame once
        groups: dict[tuple[int, ...], list[PhraseQuery]] = {}
        for q, frames in missing.values():
            groups.setdefault(tuple(frames), []).append(q)
        for group, qs in groups.items():
            dets = self.detector.detect(scene, list(group), qs)
            per: dict[tuple[int, str], list[Detection]] = {(fi, q.phrase): [] for fi in group for q in qs}
            for d in dets:
                per.setdefault((d.frame_index, d.phrase), []).append(d)
            for (fi, phrase), lst in per.items():
                found[(fi, phrase)] = lst
                if fi not in scene.unreadable:  # a skipped frame found nothing: no answer to keep
                    self._put((sid, fi, phrase, dkey), lst)
        out: list[Detection] = []
        for fi in frame_indices:  # the wrapped detector's order: frame-major, then query
            for q in queries:
                out += [
                    d.model_copy(update={"target": q.target, "role": q.role}) for d in found.get((fi, q.phrase), [])
                ]
        return out

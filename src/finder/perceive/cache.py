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

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

from finder.stages import Detector, PhraseQuery
from finder.state import Detection

if TYPE_CHECKING:
    from finder.scene import Scene


def _digest(*parts: object) -> str:
    return hashlib.sha1("|".join(map(str, parts)).encode()).hexdigest()[:20]


class CachedDetector(Detector):
    """Wraps any Detector; ``hits``/``misses`` count (frame, phrase) lookups."""

    def __init__(self, detector: Detector, cache_dir: str | Path | None = None):
        self.detector = detector
        self.name = detector.name
        self.cache_dir = Path(cache_dir) if cache_dir is not None else None
        self._mem: dict[tuple[str, int, str, str], list[Detection]] = {}
        self.hits = 0
        self.misses = 0

    def cache_key(self) -> str:
        return self.detector.cache_key()

    def reset(self) -> None:  # the cache itself outlives episodes; the wrapped detector's memory does not
        self.detector.reset()

    def drain_events(self) -> list[str]:
        return self.detector.drain_events()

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
        if path is not None and path.is_file():
            try:
                rec = json.loads(path.read_text())
                if rec.get("key") == list(key):  # guard against a (vanishingly rare) digest collision
                    dets = [Detection.model_validate(d) for d in rec["detections"]]
                    self._mem[key] = dets
                    return dets
            except (ValueError, KeyError):  # a corrupt entry is a miss, and gets rewritten
                pass
        return None

    def _put(self, key: tuple[str, int, str, str], dets: list[Detection]) -> None:
        self._mem[key] = dets
        path = self._path(key)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps({"key": list(key), "detections": [d.model_dump(mode="json") for d in dets]}))
            tmp.replace(path)  # atomic: a reader never sees half a file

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

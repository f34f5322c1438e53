"""Content-addressed on-disk cache of model answers.

Key: sha256 of the canonical JSON of (backend, endpoint - the server's base URL or the
model file -, model, messages with images replaced by the hash of their encoded bytes,
response schema, schema name, sampling parameters): two servers never share answers,
whatever model name they report. Only answers the asking stage validated are stored
(``ChatModel.complete_json``), so an invalid answer is never replayed.

Storage: one JSON file per key under ``<dir>/<key[:2]>/<key>.json``. A writer puts the
value in a temporary file in the same folder and ``os.replace``s it into place, which
is atomic on POSIX and Windows, so several worker processes can share one cache: a
reader sees either no file or a complete one, and two writers of the same key write
the same content. A file that fails to parse (disk full, manual edit) counts as a miss
and is overwritten by the next write.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any


def canonical_json(obj: Any) -> str:
    """Stable JSON text: sorted keys, no whitespace, floats as Python prints them."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)


def cache_key(parts: dict[str, Any]) -> str:
    return hashlib.sha256(canonical_json(parts).encode("utf-8")).hexdigest()


class ResponseCache:
    """A folder of cached answers; ``get``/``put`` by key. Safe across processes."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(os.path.expanduser(str(root)))
        self.hits = 0
        self.misses = 0

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict | None:
        p = self.path(key)
        try:
            with open(p, encoding="utf-8") as f:
                value = json.load(f)
        except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError, OSError):
            self.misses += 1
            return None
        if not isinstance(value, dict) or "text" not in value:
            self.misses += 1
            return None
        self.hits += 1
        return value

    def put(self, key: str, value: dict) -> None:
        p = self.path(key)
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{key[:8]}-", suffix=".tmp", dir=p.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(value, f, ensure_ascii=False)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, p)
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise

    def __len__(self) -> int:
        return sum(1 for _ in self.root.glob("*/*.json")) if self.root.exists() else 0

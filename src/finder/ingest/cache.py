"""A bag (or Record3D export) given where a scene folder is expected, ingested once into a cache.

``scene_path(path)`` returns ``path`` itself for anything that is not a recording; for a bag it
returns ``$FINDER_CACHE/ingested/<hash>`` (``~/.cache/finder/ingested/<hash>`` without the variable),
where ``<hash>`` is the SHA-256 of the bag's bytes (its files' names and contents, in name order).
The first use ingests the bag with the default options into a temporary sibling folder and
renames it into place, so a cache folder is always a whole scene and a second use, by this
process or another, only hashes the bag.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

from finder.errors import ConfigError, SceneError

CHUNK = 1 << 22


def cache_root() -> Path:
    base = os.environ.get("FINDER_CACHE")
    return (Path(base).expanduser() if base else Path.home() / ".cache" / "finder") / "ingested"


def content_hash(path: Path) -> str:
    """SHA-256 of a recording: one file's bytes, or a folder's files (names and bytes, in name order)."""
    h = hashlib.sha256()
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    for f in files:
        h.update(str(f.relative_to(path) if f != path else f.name).encode() + b"\0")
        with open(f, "rb") as fh:
            while block := fh.read(CHUNK):
                h.update(block)
    return h.hexdigest()


def is_recording(path: Path) -> bool:
    from finder.ingest import is_bag, is_record3d

    return is_bag(path) or is_record3d(path)


def scene_path(path: Path | str) -> Path:
    """The scene folder for ``path``: itself, or the cached ingest of a bag or Record3D export."""
    path = Path(path)
    try:
        if not path.exists() or not is_recording(path):
            return path
    except OSError:  # unreadable: the scene loader names what is wrong and how to fix it
        return path
    target = cache_root() / content_hash(path)[:32]
    if (target / "scene.json").is_file() and (target / "frames.jsonl").is_file():
        return target
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    except OSError as e:
        raise ConfigError(
            f"cannot write the ingest cache {target.parent}: {e.strerror or e}",
            f"set FINDER_CACHE to a writable folder, or run `finder ingest {path} --out DIR` and pass that DIR",
        ) from None
    try:
        report = _ingest(path, tmp / "scene")
        try:
            os.replace(tmp / "scene", target)
        except OSError:  # another process put it there first: theirs is as good
            if not (target / "scene.json").is_file():
                raise
        print(f"note: ingested {path} into {target} ({report.frames} frames)", file=sys.stderr)
    except SceneError as e:  # the defaults did not fit this bag: say how to give the options
        raise SceneError(
            e.message, f"{e.fix} (options go to `finder ingest {path} --out DIR ...`; then `finder find --scene DIR`)"
        ) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return target


def _ingest(path: Path, out: Path):  # -> IngestReport (both kinds have .frames)
    from finder.ingest import is_record3d

    if is_record3d(path):
        from finder.ingest.record3d import ingest_record3d

        return ingest_record3d(path, out)
    from finder.ingest.pipeline import ingest_bag

    return ingest_bag(path, out)

"""Input limits: one rule each, checked before any work starts, with a message naming the limit.

- ``MAX_QUERY_CHARS``: a query (or a session step / question) longer than this is refused. The
  longest hand-written descriptions of ScanRefer / Nr3D run to a few hundred characters; a
  description of several sentences fits ten times over.
- ``MAX_WORD_CHARS``: a single word longer than this (no space, no hyphen) is refused: no word of
  English or of a label vocabulary comes near it, and reading one is work in its length.
- ``MAX_JSON_DEPTH``: a JSON document (scene.json, ``--config``, a run file) nested deeper than this
  is refused before it is parsed (Python's parser would hit its recursion limit).
- ``MAX_FRAMES``: a scene with more frames than this is refused at load.
- ``MAX_COUNT``: a count of landmarks ("the shelf with three books") above this is more than a
  scene holds of one category around one object: the query is refused, the count never dropped.
- ``MAX_CORRECTED_WORDS`` / ``MAX_CORRECTED_LETTERS``: the query reader's spelling correction
  (``finder.language.spelling``) looks up at most this many unknown words of a query, each of at
  most this many letters; the rest are read as they are. A description has a typo or two; a
  query of hundreds of unknown words is no description, and each look-up is a search of WordNet.
- ``check_limit``: the one rule for ``--limit N`` of every command: omitted means all, N >= 1.
- ``WORKERS_PER_CORE``: ``--workers`` of a process pool (or a local Ray) above this many per usable
  core is refused: the processes would only wait on each other, and a typo (``--workers 100000``)
  would fork until the machine runs out of memory.
"""

from __future__ import annotations

import json
import os
import re
from typing import Any

import numpy as np

from finder.errors import ConfigError

MAX_QUERY_CHARS = 2000
MAX_WORD_CHARS = 64
MAX_JSON_DEPTH = 64
MAX_FRAMES = 1_000_000
MAX_COUNT = 100
MAX_CORRECTED_WORDS = 12
MAX_CORRECTED_LETTERS = 24

_WORD = re.compile(r"[^\s\-/]+")
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)


def check_query(text: str, what: str = "the query") -> None:
    """Refuse a query over ``MAX_QUERY_CHARS`` characters or with a word over ``MAX_WORD_CHARS``."""
    if len(text) > MAX_QUERY_CHARS:
        raise ConfigError(
            f"{what} is {len(text):,} characters long; the limit is {MAX_QUERY_CHARS:,} (finder.limits.MAX_QUERY_CHARS)",
            "say what to find in fewer words",
        )
    longest = max((m.group(0) for m in _WORD.finditer(text)), key=len, default="")
    if len(longest) > MAX_WORD_CHARS:
        raise ConfigError(
            f"{what} holds a word of {len(longest):,} characters ({longest[:20]}...); the limit is "
            f"{MAX_WORD_CHARS} (finder.limits.MAX_WORD_CHARS)",
            "put spaces between the words",
        )


def json_depth(text: str) -> int:
    """The deepest nesting of arrays / objects in JSON ``text`` (strings skipped), in linear time."""
    bare = _STRING.sub('""', text)
    b = np.frombuffer(bare.encode("utf-8", "replace"), dtype=np.uint8)
    if b.size == 0:
        return 0
    step = np.isin(b, (ord("["), ord("{"))).astype(np.int64) - np.isin(b, (ord("]"), ord("}")))
    return int(np.cumsum(step).max(initial=0))


def loads_json(text: str, what: str, fix: str) -> Any:
    """``json.loads`` that refuses a document nested deeper than ``MAX_JSON_DEPTH`` (ConfigError)
    and reports invalid JSON as a ConfigError naming ``what``."""
    depth = json_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise ConfigError(
            f"{what} is nested {depth:,} levels deep; the limit is {MAX_JSON_DEPTH} (finder.limits.MAX_JSON_DEPTH)",
            fix,
        )
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ConfigError(f"{what} is not valid JSON: {e}", fix) from None
    except RecursionError:  # deeper than the interpreter allows, though under the limit
        raise ConfigError(f"{what} is nested too deeply to read", fix) from None


def read_text_file(path, what: str, fix: str, missing_fix: str | None = None) -> str:
    """The UTF-8 text of a file a user named (``what``: "config file", "session file", ...), or a
    ConfigError naming what is wrong: a folder, not a regular file (a FIFO or a device would block
    or never end), not found (fix ``missing_fix`` when given), unreadable or not UTF-8."""
    from pathlib import Path

    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{what} {path} is a folder", fix)
    if p.exists() and not p.is_file():
        raise ConfigError(f"{what} {path} is not a regular file", fix)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{what} {path} not found", missing_fix or fix) from None
    except (OSError, UnicodeDecodeError) as e:
        why = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        raise ConfigError(f"{what} {path} cannot be read ({why})", missing_fix or fix) from None


def check_limit(value: int | None, option: str = "--limit") -> None:
    """The one rule for ``--limit``: omitted (None) means all; otherwise it must be >= 1."""
    if value is not None and value < 1:
        raise ConfigError(f"{option} must be at least 1 (got {value})", f"omit {option} to run all, or give N >= 1")


WORKERS_PER_CORE = 8


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask on Linux), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def check_workers(workers: int, ray: str | None = None, option: str = "--workers", has_ray: bool = True) -> None:
    """Refuse (ConfigError, before any process starts) ``workers`` below 0 or over
    ``WORKERS_PER_CORE`` per usable core of this machine. Workers of a Ray cluster (an address other
    than "local") run on the cluster's nodes and are left to it; ``has_ray``: the command takes ``--ray``."""
    if workers < 0:
        raise ConfigError(f"{option} must be 0 or more (got {workers})", f"omit {option} for the default")
    if ray is not None and ray != "local":
        return
    most = WORKERS_PER_CORE * usable_cores()
    if workers > most:
        raise ConfigError(
            f"{option} {workers:,} is over the limit of {most} on this machine ({WORKERS_PER_CORE} per usable "
            "core; finder.limits.WORKERS_PER_CORE)",
            f"give {option} {usable_cores()} (one per core)"
            + (", or run on a cluster with --ray ADDRESS" if has_ray else ""),
        )

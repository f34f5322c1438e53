"""A benchmark run folder belongs to one configuration per method.

``<out>/run.json`` records, for each method, what its log was written with: the resolved
FinderConfig, the shared perception options, the suite (name, version, a hash of its manifest
and queries) and the finder version, with a hash of them all. A rerun into the same folder
resumes a method only when that record is unchanged; anything else is refused, so a log never
mixes outcomes of two configurations (a report would label noisy numbers as exact).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel

import finder
from finder.config import FinderConfig
from finder.errors import ConfigError
from finder.limits import loads_json, read_text_file

M = TypeVar("M", bound=BaseModel)


def _hash(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def _query_record(q) -> dict[str, Any]:
    """A query as the identity hashes it: a basic query without the (default) form fields, so
    run folders of basic queries written before language forms existed still resume."""
    d = q.model_dump(mode="json")
    if d.get("form", "basic") == "basic" and not d.get("form_detail"):
        d.pop("form", None)
        d.pop("form_detail", None)
    return d


def suite_identity(suite) -> dict[str, Any]:
    """Name, version, query set and a hash of the manifest's spec hash and every query (a
    finder.world.suites.Suite). The query set is recorded only when it is not "basic" (runs of
    the basic set keep their identity), so runs of different sets never resume into each other."""
    query_set = getattr(suite, "query_set", "basic")
    queries = [_query_record(q) for q in suite.queries]
    basis: dict[str, Any] = {"manifest": suite.manifest.get("hash"), "queries": queries}
    ident: dict[str, Any] = {"name": suite.name, "version": suite.version}
    if query_set != "basic":
        basis["query_set"] = query_set
        ident["query_set"] = query_set
    return {**ident, "hash": _hash(basis)}


def method_identity(config: FinderConfig, perception: dict[str, Any], suite: dict[str, Any]) -> dict[str, Any]:
    """What one method's outcomes depend on, and its hash."""
    ident = {
        "config": config.model_dump(mode="json"),
        "perception": perception,
        "suite": suite,
        "finder_version": finder.__version__,
    }
    return {"hash": _hash(ident), **ident}


def _differences(old: dict[str, Any], new: dict[str, Any]) -> str:
    diffs = [
        f"{k} {old.get(k)!r} -> {new[k]!r}" for k in ("finder_version", "suite", "perception") if old.get(k) != new[k]
    ]
    oc, nc = old.get("config"), new["config"]
    oc = oc if isinstance(oc, dict) else {}
    diffs += [f"{k} {oc.get(k)!r} -> {nc.get(k)!r}" for k in sorted(set(oc) | set(nc)) if oc.get(k) != nc.get(k)]
    return "; ".join(diffs)


def claim(out: Path, identities: dict[str, dict[str, Any]], logged: Iterable[str]) -> None:
    """Record ``identities`` (method -> :func:`method_identity`) in ``<out>/run.json``.

    Raises ConfigError, writing nothing, when a method is recorded there with another identity,
    or has a log in ``out`` (``logged``) but no record (a folder of an older finder)."""
    path = Path(out) / "run.json"
    recorded = _recorded(path, out)
    logged = set(logged)
    for name, ident in identities.items():
        old = recorded.get(name)
        if old is None and name in logged:
            raise ConfigError(
                f"{out} holds outcomes of method {name!r} with no recorded configuration",
                f"use another --out or delete {out}",
            )
        if old is not None and old.get("hash") != ident["hash"]:
            raise ConfigError(
                f"{out} holds outcomes of method {name!r} run with other settings: {_differences(old, ident)}",
                f"use another --out or delete {out}",
            )
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"methods": {**recorded, **identities}}, indent=1, sort_keys=True) + "\n")
    except OSError as e:  # before any query ran: nothing is lost
        raise ConfigError(
            f"run folder {out} cannot be written ({e.strerror or e})", "choose another --out or fix the permissions"
        ) from None


def _recorded(path: Path, out: Path) -> dict[str, Any]:
    """The method records of ``path`` (a run.json), {} when there is none; ConfigError (with a fix)
    when it cannot be read or is not ``{"methods": {name: {...}, ...}}``."""
    fix = f"use another --out or delete {out}"
    if not path.exists():
        return {}
    text = read_text_file(path, "run record", fix)
    doc = loads_json(text, str(path), fix)
    methods = doc.get("methods", {}) if isinstance(doc, dict) else None
    if not isinstance(methods, dict) or not all(isinstance(v, dict) for v in methods.values()):
        raise ConfigError(f'{path} is not a run record ({{"methods": {{...}}}}); finder writes it, never by hand', fix)
    return methods


def read_log(path: Path, model: type[M]) -> list[M]:
    """The ``model`` records of a JSONL log so far; a torn last line (killed mid-write) is ignored."""
    out: list[M] = []
    if not path.exists():
        return out
    for line in path.read_text().splitlines():
        try:
            out.append(model.model_validate_json(line))
        except ValueError:
            continue
    return out

"""Registries: a config string picks a stage or backend implementation.

Each stage kind (planner, router, detector, selection_planner, selector, judge,
...) has a registry. Implementations register with a decorator::

    @register("detector", "annotation")
    class AnnotationDetector(Detector): ...

Users plug in their own without touching Finder: either call ``register`` from
their code, or expose an entry point in the ``finder.plugins`` group named
``<kind>.<name>`` (e.g. ``detector.mydet = mypkg.det:MyDetector``).
"""

from __future__ import annotations

import importlib
import threading
from collections.abc import Callable, Iterable
from importlib import metadata
from typing import Any, TypeVar

from finder.errors import ConfigError

T = TypeVar("T")

_REGISTRY: dict[str, dict[str, Any]] = {}
# The registry owns the table of built-in implementations: modules imported on the first
# lookup of their kind (so heavy optional dependencies load only when chosen), whatever
# else was imported before.
_BUILTIN_MODULES: dict[str, list[str]] = {
    "planner": ["finder.plan.rule_planner", "finder.plan.llm_planner"],
    "router": ["finder.plan.router"],
    "detector": ["finder.perceive.annotation", "finder.perceive.hf"],
    "candidates": ["finder.perceive.candidates"],
    "evidence": ["finder.evidence.cards"],
    "selection_planner": ["finder.verify.selection_planner", "finder.verify.llm_selection_planner"],
    "selector": ["finder.verify.rule_selector", "finder.verify.vlm_selector"],
    "judge": ["finder.verify.rule_judge", "finder.verify.llm_judge"],
    "model": ["finder.models.openai_backend", "finder.models.llama_cpp_backend"],
    "scene_format": ["finder.scene.native", "finder.scene.formats"],
}
# First lookups may race (the HTTP service's worker threads): one thread loads a kind while
# the others wait, and a kind counts as loaded only once its imports are done. Re-entrant,
# because a module being imported may itself look something up.
_LOCK = threading.RLock()


def register(kind: str, name: str) -> Callable[[T], T]:
    """Register ``obj`` as ``name`` of ``kind``. The name is written once: a class that sets no
    ``name`` of its own gets this one, and the ``Options`` model it declares itself stands for
    this entry (``Options(...).setup()`` builds it)."""

    def deco(obj: T) -> T:
        _REGISTRY.setdefault(kind, {})[name] = obj
        if isinstance(obj, type):
            if "name" not in vars(obj):
                setattr(obj, "name", name)  # noqa: B010 - T has no name attribute to type-check
            opts = vars(obj).get("Options")
            if isinstance(opts, type) and not vars(opts).get("stage_name") and hasattr(opts, "stage_name"):
                setattr(opts, "stage_kind", kind)  # noqa: B010 - a StageConfig's ClassVars
                setattr(opts, "stage_name", name)  # noqa: B010
        return obj

    return deco


def register_builtin_modules(kind: str, modules: list[str]) -> None:
    """Declare more modules that register implementations of ``kind`` (imported lazily)."""
    with _LOCK:
        known = _BUILTIN_MODULES.setdefault(kind, [])
        known.extend(m for m in modules if m not in known)
        _SCANNED.discard(kind)  # a kind already scanned imports the new modules on its next lookup


_IMPORT_ERRORS: dict[str, list[str]] = {}
_SCANNED: set[str] = set()  # kinds whose built-ins and entry points were loaded
_LOADING: set[str] = set()  # kinds being loaded right now (under _LOCK)


def refresh() -> None:
    """Scan entry points again (after installing a plugin in a running process)."""
    _SCANNED.clear()


def _load(kind: str) -> None:
    if kind in _SCANNED:
        return
    with _LOCK:
        if kind in _SCANNED or kind in _LOADING:
            return  # loaded meanwhile by another thread, or being loaded by this one (a nested lookup)
        _LOADING.add(kind)
        try:
            _import_builtins(kind)
            _SCANNED.add(kind)
        finally:
            _LOADING.discard(kind)


def _import_builtins(kind: str) -> None:
    for mod in _BUILTIN_MODULES.get(kind, []):
        try:
            importlib.import_module(mod)
        except ImportError as e:  # an optional dependency is missing: report it only if asked for
            msgs = _IMPORT_ERRORS.setdefault(kind, [])
            if f"{mod}: {e}" not in msgs:
                msgs.append(f"{mod}: {e}")
    eps: Iterable[metadata.EntryPoint]
    try:
        eps = metadata.entry_points(group="finder.plugins")
    except Exception:  # pragma: no cover - broken metadata should not stop Finder
        eps = []
    for ep in eps:
        k, _, n = ep.name.partition(".")
        if k == kind and n and n not in _REGISTRY.get(kind, {}):
            _REGISTRY.setdefault(kind, {})[n] = ep  # resolved on lookup


def lookup(kind: str, name: str) -> Any:
    """Return the implementation registered as ``name`` for ``kind``.

    ``name`` may also be ``"package.module:Attr"`` to import a user class directly.
    """
    if ":" in name:
        mod, _, attr = name.partition(":")
        try:
            return getattr(importlib.import_module(mod), attr)
        except (ImportError, AttributeError) as e:
            raise ConfigError(f"cannot import {kind} {name!r}: {e}", "check the module path and attribute name") from e
    _load(kind)
    table = _REGISTRY.get(kind, {})
    if name not in table:
        known = ", ".join(sorted(table)) or "none"
        failed = "; ".join(_IMPORT_ERRORS.get(kind, []))
        raise ConfigError(
            f"unknown {kind} {name!r}", f"known {kind}s: {known}" + (f" (could not import: {failed})" if failed else "")
        )
    obj = table[name]
    if isinstance(obj, metadata.EntryPoint):
        obj = table[name] = obj.load()
    return obj


def available(kind: str) -> list[str]:
    _load(kind)
    return sorted(_REGISTRY.get(kind, {}))


def create(kind: str, name: str, **kwargs: Any) -> Any:
    """Instantiate the implementation ``name`` of ``kind`` with ``kwargs``."""
    return lookup(kind, name)(**kwargs)

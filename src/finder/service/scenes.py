"""The scene registry: scenes by name, each an immediate subfolder of one data root.

A request names a scene, never a path. A name is one folder name (letters, digits, '.', '_', '-',
not starting with '.'), so '/', '..' and absolute paths never reach the file system; a folder
(a symlink, say) that resolves outside the root is refused before anything in it is read. Scenes
load lazily on first use (``load_scene`` with ``allow_outside_paths=False``, so frame files stay
inside the scene folder) and stay cached, least recently used evicted beyond ``max_cached``.

Live scenes (``finder.scene.live``, ``POST /v1/scenes``) live here too, in memory, by name (a
name no scene folder of the root has), never evicted: ``create_live`` / ``live`` / ``drop_live``.
"""

from __future__ import annotations

import re
import threading
from collections import OrderedDict, deque
from collections.abc import Callable
from pathlib import Path

from finder.errors import ConfigError, FinderError
from finder.scene import Scene, detect_format, load_scene
from finder.service.models import ServiceError

NAME_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._-]{0,127}")
MAX_LISTED = 1000


class SceneRegistry:
    def __init__(self, data_root: Path | str, max_cached: int = 8):
        root = Path(data_root).expanduser()
        if not root.is_dir():
            raise ConfigError(f"data root {root} is not a folder", "pass --data-root DIR, a folder of scene folders")
        self.root = root.resolve()
        self.max_cached = max_cached
        self._scenes: OrderedDict[str, Scene] = OrderedDict()
        self._lock = threading.Lock()
        self._loading: dict[str, threading.Lock] = {}
        self.resolved: deque[Path] = deque(maxlen=1000)  # folders this registry resolved (tests audit it)
        self._live: dict[str, Scene] = {}  # live scenes by name (finder.scene.live)

    # ------------------------------------------------------------ names
    def _inside(self, path: Path) -> bool:
        return path.parent == self.root

    def path(self, name: str) -> Path:
        """The folder of scene ``name``, checked to lie directly under the data root."""
        if not isinstance(name, str) or not NAME_RE.fullmatch(name):
            raise ServiceError(
                400,
                f"invalid scene name {name!r:.80}: a scene is named by its folder under the "
                "data root (letters, digits, '.', '_', '-'; no '/', no '..', no path)",
                "scene",
                fix="name a scene GET /v1/scenes lists",
            )
        real = _resolve(self.root / name)
        if real is None or not self._inside(real):
            raise ServiceError(
                403,
                f"scene {name!r} resolves outside the data root and is refused",
                "scene",
                fix="name a scene GET /v1/scenes lists; the operator may copy the scene into the data root",
            )
        if not real.is_dir():
            raise ServiceError(404, f"unknown scene {name!r}", "scene", fix="name a scene GET /v1/scenes lists")
        self.resolved.append(real)
        return real

    def names(self) -> list[str]:
        """Immediate subfolders that hold a known scene layout (the layout is detected, not loaded)."""
        out: list[str] = []
        for entry in sorted(self.root.iterdir(), key=lambda p: p.name)[: MAX_LISTED * 4]:
            if not NAME_RE.fullmatch(entry.name):
                continue
            real = _resolve(entry)
            if real is None or not self._inside(real) or not real.is_dir():
                continue
            try:
                detect_format(real)
            except FinderError:
                continue
            out.append(entry.name)
            if len(out) >= MAX_LISTED:
                break
        with self._lock:
            return sorted({*out, *self._live})

    # ------------------------------------------------------------ live scenes
    def create_live(self, name: str, make: Callable[[], Scene], max_live: int) -> Scene:
        """Register the live scene ``make()`` under ``name``: 409 when a scene (a folder or a live
        one) has the name, or ``max_live`` live scenes exist."""
        try:
            self.path(name)  # 400 for a bad name, 403 outside the root; a folder: taken
            taken = True
        except ServiceError as e:
            if e.status != 404:
                raise
            taken = False
        with self._lock:
            if taken or name in self._live:
                raise ServiceError(
                    409,
                    f"a scene named {name!r} exists already ({'a folder' if taken else 'a live scene'})",
                    "name",
                    fix="name the new live scene otherwise, or append to this one: POST /v1/scenes/{name}/frames",
                )
            if len(self._live) >= max_live:
                raise ServiceError(
                    409,
                    f"the server holds {len(self._live)} live scenes, its limit",
                    "name",
                    fix="delete one (DELETE /v1/scenes/{name}), or ask the operator for more (max_live_scenes)",
                )
            scene = self._live[name] = make()
        return scene

    def live(self, name: str) -> Scene | None:
        with self._lock:
            return self._live.get(name)

    def drop_live(self, name: str) -> Scene | None:
        with self._lock:
            return self._live.pop(name, None)

    # ------------------------------------------------------------ loading
    def get(self, name: str) -> Scene:
        """The loaded scene ``name`` (loaded once; concurrent first requests wait for one load), or
        the live scene ``name`` (a query takes its snapshot: ``Finder.find``)."""
        with self._lock:
            if name in self._live:
                return self._live[name]
            if name in self._scenes:
                self._scenes.move_to_end(name)
                return self._scenes[name]
        folder = self.path(name)
        with self._lock:
            gate = self._loading.setdefault(name, threading.Lock())
        with gate:
            with self._lock:
                if name in self._scenes:
                    return self._scenes[name]
            try:
                scene = load_scene(folder, allow_outside_paths=False)
            except FinderError as e:
                raise ServiceError(
                    422,
                    f"scene {name!r} cannot be loaded: {e.message}",
                    "scene",
                    fix=e.fix or "name a scene GET /v1/scenes lists, or ask the operator to fix this one",
                ) from None
            finally:
                with self._lock:
                    self._loading.pop(name, None)
            with self._lock:
                self._scenes[name] = scene
                while len(self._scenes) > self.max_cached:
                    self._scenes.popitem(last=False)
        return scene

    def cached(self, name: str) -> Scene | None:
        with self._lock:
            return self._live[name] if name in self._live else self._scenes.get(name)


def _resolve(path: Path) -> Path | None:
    try:
        return path.resolve()
    except (OSError, RuntimeError):  # a symlink loop, an unreadable link
        return None

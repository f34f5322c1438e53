"""One interface for every scene format (after nerfstudio's ``DataParser``).

A ``SceneFormat`` knows one on-disk layout: ``detect(path)`` says whether a folder holds it (cheap:
a few ``stat`` calls, no file read), ``load(path)`` parses its index into a ``Scene`` (no image is
read and no frame is checked: ``finder.scene.open_scene`` runs the checks after any format).
Formats register under the ``scene_format`` kind of ``finder.registry`` with ``register_format``;
a plugin may register its own the same way, or through a ``finder.plugins`` entry point named
``scene_format.<name>``. A plugin written before this interface (a class with static ``detect``
and ``load_raw``, no ``SceneFormat`` base) still loads: ``format_named`` adapts it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

from finder.registry import lookup, register

if TYPE_CHECKING:
    from finder.scene.model import Scene

__all__ = ["KIND", "SceneFormat", "format_named", "register_format"]

KIND = "scene_format"


class SceneFormat(ABC):
    """A scene layout on disk: ``name`` (what ``--format`` and the registry call it), ``detect``, ``load``.

    Formats are stateless: the registry holds the class and the methods are class-level."""

    name: ClassVar[str]

    @classmethod
    @abstractmethod
    def detect(cls, path: Path) -> bool:
        """Whether ``path`` holds a scene of this format (no file is parsed)."""

    @classmethod
    @abstractmethod
    def load(cls, path: Path) -> Scene:
        """Parse the scene index at ``path``; frames are not validated here (see ``finder.scene.validate``).
        A layout problem raises SceneError; an unexpected missing or unreadable file an OSError."""

    @classmethod
    def load_raw(cls, path: Path) -> Scene:
        """``load`` under its former name (what callers and plugins from before this interface use)."""
        return cls.load(path)


_F = TypeVar("_F", bound=type[SceneFormat])


def register_format(cls: _F) -> _F:
    """Class decorator: register a ``SceneFormat`` subclass under its ``name``."""
    if not (isinstance(cls, type) and issubclass(cls, SceneFormat)):
        raise TypeError(f"{cls!r} is not a SceneFormat subclass")
    return register(KIND, cls.name)(cls)


class _DuckFormat(SceneFormat):
    """A registered object with ``detect`` and ``load_raw`` but no ``SceneFormat`` base (older plugins)."""

    name = "plugin"
    impl: ClassVar[Any]

    @classmethod
    def detect(cls, path: Path) -> bool:
        return bool(cls.impl.detect(path))

    @classmethod
    def load(cls, path: Path) -> Scene:
        scene: Scene = cls.impl.load_raw(path)
        return scene


def format_named(name: str) -> type[SceneFormat]:
    """The format registered as ``name`` (a ConfigError naming the known ones when there is none)."""
    obj = lookup(KIND, name)
    if isinstance(obj, type) and issubclass(obj, SceneFormat):
        return obj
    return type(f"{getattr(obj, '__name__', 'Plugin')}Format", (_DuckFormat,), {"name": name, "impl": obj})

"""User-facing errors: each names what is wrong and how to fix it."""

from __future__ import annotations


class FinderError(Exception):
    """Base of errors meant for the user. ``str(err)`` is one clear line (plus a fix)."""

    def __init__(self, message: str, fix: str | None = None):
        self.message = message
        self.fix = fix
        super().__init__(message if not fix else f"{message} ({fix})")


class SceneError(FinderError):
    """A scene cannot be loaded or used."""


class ConfigError(FinderError):
    """A configuration value or registry name is wrong."""


class StageError(FinderError):
    """A stage could not do its work (model down, malformed output, missing data)."""

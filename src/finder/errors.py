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


class RequestError(StageError):
    """The request does not fit the scene (an unknown room or floor): the user's input is wrong,
    not a stage. A stage error for the loop (the episode ends with status "error"), but
    ``FinderResult.error_kind`` is "input" and the CLI exits 2, not 3."""


def check_output_path(path, what: str = "output file") -> None:
    """Fail before a run, not after it, when ``path`` cannot be written: a missing or
    read-only folder, or a folder where a file is wanted."""
    import os
    from pathlib import Path

    p = Path(path).expanduser()
    if p.is_dir():
        raise ConfigError(f"{what} {p} is a folder", "give a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ConfigError(f"the folder of {what} {p} does not exist", f"create it first: mkdir -p {parent}")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ConfigError(f"{what} {p} is not writable", "choose another path or fix the permissions")


class OutputError(StageError):
    """The work was done but its result could not be written (exit 3): the message names the path,
    and the caller has already printed the result, so nothing computed is lost."""


def write_after_work(path, text: str, what: str = "output file") -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, renamed into place, so
    a failed write never leaves half a file. Raises OutputError naming the path; callers print the
    result before they let it reach the user (a result computed is never lost)."""
    import os
    import tempfile
    from pathlib import Path

    p = Path(path).expanduser()
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent if str(p.parent) else ".")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, p)
    except OSError as e:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        raise OutputError(
            f"{what} {p} could not be written ({e.strerror or e}); the result was printed above",
            "free space or fix the permissions, then rerun or copy the printed result",
        ) from None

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


class NoObjectNamed(RequestError):
    """The query names no object to look for ("thanks a lot", "go to the kitchen"): the planner
    says so before any detection, and the loop ends the episode with status "not_found" after
    zero loops (reason ``NO_OBJECT``, exit 1), not with an error."""

    NO_OBJECT = "no object named in the query"

    def __init__(self, fix: str | None = None):
        super().__init__(self.NO_OBJECT, fix)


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
        above = next((q for q in parent.parents if q.exists()), None)
        if parent.exists() or (above is not None and not above.is_dir()):
            raise ConfigError(
                f"{what} {p}: {parent if parent.exists() else above} is a file, not a folder",
                "give a path inside a folder",
            )
        raise ConfigError(f"the folder of {what} {p} does not exist", f"create it first: mkdir -p {parent}")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ConfigError(f"{what} {p} is not writable", "choose another path or fix the permissions")


def check_output_folder(path, what: str = "--out") -> None:
    """Fail before any work when folder ``path`` cannot be written (ConfigError with a fix): it is
    a file, a file stands where one of its parents should be, or the folder (or, when it does not
    exist yet, the nearest folder above it) is not writable. A folder that does not exist is made
    by the command; this only checks that it can be."""
    import os
    from pathlib import Path

    p = Path(path).expanduser()
    if p.exists() and not p.is_dir():
        raise ConfigError(f"{what} {p} is a file, not a folder", "give a folder path (it is created if missing)")
    existing = p
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ConfigError(
            f"{what} {p} cannot be created: {existing} is a file", "give a folder path whose parents are folders"
        )
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ConfigError(f"{what} {existing} is not writable", "choose another folder or fix the permissions")


class OutputError(StageError):
    """The work was done but its result could not be written (exit 3): the message names the path,
    and the caller has already printed the result, so nothing computed is lost."""


def write_after_work(path, content, what: str = "output file", printed: bool = True) -> None:
    """Write ``content`` to ``path`` through a temporary file in the same folder, renamed into place,
    so a failed write never leaves half a file. ``content`` is text, or a function that writes the
    file at the temporary path it is given (a binary recording). Raises OutputError naming the path;
    callers print the result before they let it reach the user (``printed``: they did), so a result
    computed is never lost."""
    import os
    import tempfile
    from pathlib import Path

    p = Path(path).expanduser()
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent if str(p.parent) else ".")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            if isinstance(content, str):
                f.write(content)
        if not isinstance(content, str):
            content(tmp)
        os.replace(tmp, p)
    except OSError as e:
        raise OutputError(
            f"{what} {p} could not be written ({e.strerror or e})"
            + ("; the result was printed above" if printed else ""),
            "free space or fix the permissions, then rerun" + (" or copy the printed result" if printed else ""),
        ) from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)

"""``finder serve``: run the HTTP service (exit 2 on a bad option, as every sub-command)."""

from __future__ import annotations

import ipaddress
from pathlib import Path
from typing import Optional

import typer

from finder.errors import ConfigError

INSTALL = 'pip install "finder-grounding[serve]"'
MAX_TOKEN_BYTES = 4096


def is_loopback(host: str) -> bool:
    host = host.strip().strip("[]")
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def read_token(path: Path) -> str:
    fix = "pass a readable file holding the bearer token (one line)"
    p = Path(path).expanduser()
    try:
        if p.exists() and not p.is_dir() and not p.is_file():  # a FIFO would block, a device never end
            raise ConfigError(f"token file {path} is not a regular file", fix)
        if p.is_file() and p.stat().st_size > MAX_TOKEN_BYTES:
            raise ConfigError(f"token file {path} is over {MAX_TOKEN_BYTES} bytes; a token is one short line", fix)
        token = p.read_text(encoding="utf-8").strip()
    except FileNotFoundError:
        raise ConfigError(f"token file {path} not found", fix) from None
    except IsADirectoryError:
        raise ConfigError(f"token file {path} is a folder", fix) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"token file {path} cannot be read: {e}", fix) from None
    if not token or any(c.isspace() for c in token):
        raise ConfigError(f"token file {path} is empty or holds whitespace inside the token", fix)
    return token


def serve(
    data_root: Path = typer.Option(..., "--data-root", help="Folder whose subfolders are the scenes, by name."),
    host: str = typer.Option("127.0.0.1", help="Address to bind (anything but loopback needs --token-file)."),
    port: int = typer.Option(8000, help="Port to bind."),
    workers: int = typer.Option(2, help="Jobs run at once (worker threads)."),
    max_queue: int = typer.Option(16, "--max-queue", help="Jobs that may wait; more get 429."),
    job_timeout: float = typer.Option(
        300.0,
        "--job-timeout",
        help="Seconds a job may run (checked before every stage of a loop and between chunks of frames).",
    ),
    token_file: Optional[Path] = typer.Option(None, "--token-file", help="File holding the bearer token."),
) -> None:
    """Serve Finder over HTTP: POST /v1/find, GET /v1/jobs/{id}, sessions; the schema at /openapi.json."""
    try:
        import fastapi  # noqa: F401
        import uvicorn
    except ImportError as e:
        raise ConfigError(f"finder serve needs fastapi and uvicorn ({e})", INSTALL) from None
    from pydantic import ValidationError

    from finder.service.app import create_app
    from finder.service.models import ServiceSettings

    root = data_root.expanduser()
    if not root.exists():
        raise ConfigError(f"data root {root} does not exist", "pass --data-root DIR, a folder of scene folders")
    if not root.is_dir():
        raise ConfigError(f"data root {root} is not a folder", "pass --data-root DIR, a folder of scene folders")
    token = read_token(token_file) if token_file is not None else None
    if token is None and not is_loopback(host):
        raise ConfigError(
            f"refusing to serve on {host} without authentication",
            "bind to 127.0.0.1 (the default), or pass --token-file FILE",
        )
    try:
        settings = ServiceSettings(
            data_root=root,
            host=host,
            port=port,
            workers=workers,
            max_queue=max_queue,
            job_timeout=job_timeout,
            token=token,
        )
    except ValidationError as e:
        what = "; ".join(f"--{'-'.join(map(str, x['loc'])).replace('_', '-')}: {x['msg']}" for x in e.errors())
        raise ConfigError(f"invalid option: {what}", "see finder serve --help") from None
    server = uvicorn.Server(
        uvicorn.Config(
            create_app(settings), host=host, port=port, log_level="info", access_log=False, server_header=False
        )
    )
    try:
        server.run()
    except SystemExit as e:  # uvicorn exits 1 when it cannot bind
        if e.code not in (0, None):
            raise ConfigError(
                f"cannot serve on {host}:{port} (address in use or not available)", "choose another --port or --host"
            ) from None


def register(app: typer.Typer) -> None:
    app.command("serve")(serve)

"""``finder serve``: Finder as an HTTP service (FastAPI + uvicorn, the optional extra "serve").

- ``scenes``: the registry of scenes, by folder name, under one data root (never a path from a request);
- ``jobs``: the bounded worker pool, job queue, per-job deadline, cancellation and sessions;
- ``models``: the pydantic request/response models and the service settings;
- ``app``: ``create_app(settings) -> FastAPI`` (routes, auth, body limit, structured errors);
- ``cli``: the ``finder serve`` command.

Only ``app`` and ``cli`` import fastapi/uvicorn, and only when called: ``import finder`` never needs them.
"""

from __future__ import annotations

from finder.service.models import ServiceSettings

__all__ = ["ServiceSettings", "create_app"]


def create_app(settings: ServiceSettings, **kw):
    from finder.service.app import create_app as _create

    return _create(settings, **kw)

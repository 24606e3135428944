"""The application factory.

`create_app(database_url)` serves the API on that database (migrated to the latest schema
first). `embedded` passes a function that starts background work (the scheduler of `hullopt
serve`) with the app and returns the function that stops it. Every request passes the gate
(api/gate.py: API key, rate limit, body size) before any route.
"""

from __future__ import annotations

from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from sqlalchemy.orm import Session, sessionmaker

from api import dashboard, docs_page, errors
from api.gate import Gate
from api.headers import SecurityHeaders
from api.ratelimit import Buckets, MemoryBuckets, RedisBuckets
from api.routers import (
    campaigns,
    catalog,
    comparisons,
    evaluations,
    events,
    exports,
    health,
    regressions,
    studies,
)
from api.schemas.common import ErrorOut
from services.database import open_database
from shared.settings import Settings, get_settings

Embedded = Callable[[sessionmaker[Session]], Callable[[], None]]

DESCRIPTION = """\
Optimise AUV hulls: a genetic algorithm over the hulls of Eq. 1, evaluated by empirical
formulas or gmsh + OpenFOAM RANS. Post a study, follow its generations, read the best design.
Every bad value is answered 422 naming the field and the limit; unknown ids 404.
Every route but health, readiness and these docs needs a team's API key
(`Authorization: Bearer hk_<id>_<secret>`): 401 without one, 404 for another team's resources,
429 with Retry-After past the key's rate limit.
"""


def make_buckets(settings: Settings) -> Buckets | None:
    if settings.auth == "open" or settings.rate_limit == 0:
        return None
    if settings.shared_rate_limit:
        return RedisBuckets(
            settings.broker_url, settings.rate_limit, settings.rate_burst, settings.queue_prefix
        )
    return MemoryBuckets(settings.rate_limit, settings.rate_burst)


def _document_the_gate(app: FastAPI) -> Callable[[], dict[str, Any]]:
    """The OpenAPI document, with the gate's answers on every operation that needs a key."""
    ref = {"$ref": "#/components/schemas/ErrorOut"}

    def openapi() -> dict[str, Any]:
        if app.openapi_schema:
            return app.openapi_schema
        schema = get_openapi(
            title=app.title, version=app.version, description=app.description, routes=app.routes
        )
        schemas = schema.setdefault("components", {}).setdefault("schemas", {})
        schemas.setdefault("ErrorOut", ErrorOut.model_json_schema())
        for operations in schema.get("paths", {}).values():
            for operation in operations.values():
                if not operation.get("security"):
                    continue
                responses = operation.setdefault("responses", {})
                responses.setdefault(
                    "401",
                    {
                        "description": "no API key, or not a valid one",
                        "headers": {"WWW-Authenticate": {"schema": {"type": "string"}}},
                        "content": {"application/json": {"schema": ref}},
                    },
                )
                responses.setdefault(
                    "429",
                    {
                        "description": "the key's rate limit; retry after Retry-After seconds",
                        "headers": {"Retry-After": {"schema": {"type": "integer"}}},
                        "content": {"application/json": {"schema": ref}},
                    },
                )
        app.openapi_schema = schema
        return schema

    return openapi


def create_app(
    database_url: str | None = None,
    *,
    settings: Settings | None = None,
    sessions: sessionmaker[Session] | None = None,
    migrate: bool = True,
    embedded: Embedded | None = None,
) -> FastAPI:
    settings = settings or get_settings()
    if sessions is None:
        _engine, sessions = open_database(database_url or settings.database_url, migrate=migrate)
    factory = sessions
    buckets = make_buckets(settings)

    @asynccontextmanager
    async def lifespan(_app: FastAPI) -> AsyncIterator[None]:
        stop = embedded(factory) if embedded is not None else None
        try:
            yield
        finally:
            if stop is not None:
                stop()
            if isinstance(buckets, RedisBuckets):
                buckets.close()

    app = FastAPI(
        title="hullopt",
        version="0.1.0",
        description=DESCRIPTION,
        lifespan=lifespan,
        default_response_class=errors.CleanJSONResponse,
        # /docs is served from the installed package (api/docs_page), ReDoc not at all: both
        # of FastAPI's own pages load their scripts from a CDN.
        docs_url=None,
        redoc_url=None,
        swagger_ui_oauth2_redirect_url=None,
    )
    app.state.sessions = factory
    app.state.settings = settings
    app.state.stream_slots = events.StreamSlots(events.MAX_STREAMS_PER_KEY)
    errors.install(app)
    app.include_router(studies.router)
    app.include_router(events.router)
    app.include_router(evaluations.router)
    app.include_router(comparisons.router)
    app.include_router(campaigns.router)
    app.include_router(regressions.router)
    app.include_router(exports.router)
    app.include_router(catalog.router)
    app.include_router(health.router)
    dashboard.install(app)
    docs_page.install(app)
    app.add_middleware(Gate, sessions=factory, settings=settings, buckets=buckets)
    app.add_middleware(SecurityHeaders)  # outermost: the gate's refusals get them too
    app.openapi = _document_the_gate(app)  # type: ignore[method-assign]
    return app

"""The gate every request passes before any route: who is calling, how often, how much.

In order, for every path but the public ones (health, readiness, the API docs):

1. the bearer key: missing, malformed, unknown, revoked or wrong is 401 with
   `WWW-Authenticate: Bearer`; a valid key's team becomes the request's owner
   (`request.state.owner`, read by `api.deps.get_owner`). In open mode every caller is the
   team "local" and no key is asked for.
2. the key's rate limit (api/ratelimit.py): 429 with Retry-After.
3. the body's size: more than `max_body_bytes` is 422 naming the limit, decided before the
   body reaches the application (declared lengths at once, streamed bodies as they arrive).

It fails closed: a route added later is behind the key unless its path is listed public here.
It runs before the body is parsed, so a request without a key is 401 whatever its body.
"""

from __future__ import annotations

import logging
import math
from typing import Any

import anyio
from sqlalchemy.orm import Session, sessionmaker
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from api.deps import LOCAL_OWNER
from api.errors import CleanJSONResponse, validation_body
from api.ratelimit import Buckets
from services import keys
from shared.settings import Settings

log = logging.getLogger("hullopt.api")

#: Paths anyone may read: they carry no team's data. The dashboard's page (/, /ui, /ui/) is
#: static and asks for the key, which its scripts then send on every API call.
PUBLIC_PATHS = frozenset({"/healthz", "/readyz", "/docs", "/openapi.json", "/", "/ui", "/ui/"})
#: Path prefixes anyone may read (the dashboard's and the API docs' static scripts and
#: styles: no data).
PUBLIC_PREFIXES: tuple[str, ...] = ("/ui/static/", "/docs/static/")

REALM = 'Bearer realm="hullopt"'


def is_public(path: str) -> bool:
    return path in PUBLIC_PATHS or any(path.startswith(p) for p in PUBLIC_PREFIXES)


def _bearer(scope: Scope) -> str | None:
    for name, value in scope.get("headers", ()):
        if name == b"authorization":
            scheme, _, token = value.decode("latin-1").partition(" ")
            return token.strip() if scheme.lower() == "bearer" else ""
    return None


def unauthorized(detail: str, invalid: bool) -> CleanJSONResponse:
    header = f'{REALM}, error="invalid_token"' if invalid else REALM
    return CleanJSONResponse(
        status_code=401,
        content={"detail": detail, "message": detail},
        headers={"WWW-Authenticate": header},
    )


class Gate:
    def __init__(
        self,
        app: ASGIApp,
        *,
        sessions: sessionmaker[Session],
        settings: Settings,
        buckets: Buckets | None,
    ) -> None:
        self.app = app
        self.sessions = sessions
        self.open = settings.auth == "open"
        self.max_body = settings.max_body_bytes
        self.buckets = buckets

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        if not is_public(scope["path"]):
            refusal = await self._admit(scope)
            if refusal is not None:
                await refusal(scope, receive, send)
                return
        body = await self._read_body(scope, receive)
        if isinstance(body, CleanJSONResponse):
            await body(scope, receive, send)
            return
        if body is None:  # the client went away
            return
        await self.app(scope, _replay(body, receive), send)

    async def _admit(self, scope: Scope) -> CleanJSONResponse | None:
        """None if the caller may go on (and scope state then names its owner)."""
        state: dict[str, Any] = scope.setdefault("state", {})
        if self.open:
            state["owner"] = LOCAL_OWNER
            return None
        token = _bearer(scope)
        where = f"{scope.get('method')} {scope.get('path')}"
        if token is None:
            return unauthorized(
                "this needs an API key: send Authorization: Bearer hk_<id>_<secret>", False
            )
        found = await anyio.to_thread.run_sync(self._verify, token)
        if found is None:
            parsed = keys.parse(token)
            # Only the public id is ever logged, never what was sent after it.
            log.info(
                "%s: refused key %s", where, parsed[0] if parsed else "(malformed)"
            )
            return unauthorized("the API key is not valid (unknown, revoked or mistyped)", True)
        key_id, team = found
        state["owner"] = team
        state["key_id"] = key_id
        if self.buckets is not None:
            wait = await self.buckets.take(key_id)
            if wait > 0:
                retry = max(1, math.ceil(wait))
                detail = (
                    f"rate limit: {self.buckets.rate:g} requests/s per key, bursts of "
                    f"{self.buckets.burst} (HULLOPT_RATE_LIMIT, HULLOPT_RATE_BURST); "
                    f"retry in {retry} s"
                )
                return CleanJSONResponse(
                    status_code=429,
                    content={"detail": detail, "message": detail},
                    headers={"Retry-After": str(retry)},
                )
        return None

    def _verify(self, token: str) -> tuple[str, str] | None:
        with self.sessions() as session:
            row = keys.verify(session, token)
            return (row.id, row.team) if row is not None else None

    async def _read_body(self, scope: Scope, receive: Receive) -> bytes | CleanJSONResponse | None:
        declared = _content_length(scope)
        if declared is not None and declared > self.max_body:
            return self._too_large()
        chunks: list[bytes] = []
        size = 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return None
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.max_body:
                return self._too_large()
            chunks.append(chunk)
            if not message.get("more_body", False):
                return b"".join(chunks)

    def _too_large(self) -> CleanJSONResponse:
        error = {
            "loc": ("body",),
            "msg": f"the body is larger than this server's limit of {self.max_body} bytes "
            "(HULLOPT_MAX_BODY_BYTES)",
            "type": "too_large",
        }
        return CleanJSONResponse(status_code=422, content=validation_body([error]))


def _content_length(scope: Scope) -> int | None:
    for name, value in scope.get("headers", ()):
        if name == b"content-length":
            try:
                return int(value)
            except ValueError:
                return None
    return None


def _replay(body: bytes, receive: Receive) -> Receive:
    """The body once, as read; then whatever the client sends next (a disconnect)."""
    sent = False

    async def replay() -> Message:
        nonlocal sent
        if not sent:
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}
        return await receive()

    return replay

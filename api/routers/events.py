"""`GET /studies/{id}/events`: a study's progress as server-sent events.

State lives in the database only (the scheduler may be another process on another host), so
the stream polls the study row every POLL seconds and sends what changed:

    event: study        data: StudyOut                 at the start, then on any change of
                                                       status, progress or best
    id: N               event: generation              every committed generation after
                        data: GenerationOut            `after` (or Last-Event-ID), in order
    event: end          data: {"status": ...}          the study is completed, failed or
                                                       cancelled; the stream closes

plus a `: keep-alive` comment every KEEPALIVE seconds. A stream closes itself after
MAX_SECONDS; the client reconnects with `?after=<last generation id>` and misses nothing.
Clients that cannot hold a stream poll `GET /studies/{id}` and `.../generations?after=N`.

The key that opened a stream is checked again every KEY_RECHECK seconds: once it is revoked or
expired the stream sends `event: unauthorized` and closes. One key holds at most
MAX_STREAMS_PER_KEY streams at once per API process; one more is 429 with Retry-After.
"""

from __future__ import annotations

import asyncio
import json
import threading
import time
import weakref
from collections.abc import AsyncIterator
from typing import Annotated, Any

from fastapi import APIRouter, Header, HTTPException, Query, Request
from fastapi.responses import StreamingResponse
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from api.routers.studies import NOT_FOUND, OwnedStudy
from api.views import generation_out, study_out
from services import keys
from services.studies import problem_of
from shared.db.models import STUDY_ENDED, ApiKey, Generation, Study

router = APIRouter(prefix="/studies", tags=["studies"])

POLL = 0.5
KEEPALIVE = 15.0
MAX_SECONDS = 300.0
#: Generations sent per poll at most (a client far behind catches up over a few polls).
BATCH = 200
#: Seconds between checks that the stream's key is still live.
KEY_RECHECK = 5.0
#: Streams one key may hold open at once (per API process).
MAX_STREAMS_PER_KEY = 4


class StreamSlots:
    """Open streams per key. A slot is given back when its stream ends, or when the stream is
    dropped without ever being started (its generator is collected)."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self._open: dict[str, int] = {}
        self._lock = threading.Lock()

    def take(self, key_id: str) -> bool:
        with self._lock:
            if self._open.get(key_id, 0) >= self.limit:
                return False
            self._open[key_id] = self._open.get(key_id, 0) + 1
            return True

    def give_back(self, key_id: str) -> None:
        with self._lock:
            left = self._open.get(key_id, 0) - 1
            if left > 0:
                self._open[key_id] = left
            else:
                self._open.pop(key_id, None)

    def open(self, key_id: str) -> int:
        with self._lock:
            return self._open.get(key_id, 0)


def _slots(request: Request) -> StreamSlots:
    slots: StreamSlots = request.app.state.stream_slots  # made by create_app
    return slots


def _key_is_live(sessions: sessionmaker[Session], key_id: str) -> bool:
    with sessions() as session:
        row = session.get(ApiKey, key_id)
        return row is not None and keys.is_live(row)


def _frame(event: str, data: Any, event_id: int | None = None) -> str:
    head = f"id: {event_id}\n" if event_id is not None else ""
    return f"{head}event: {event}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"


def _read(
    sessions: sessionmaker[Session], study_id: str, after: int
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    with sessions() as session:
        study = session.get(Study, study_id)
        assert study is not None
        problem = problem_of(study)
        rows = session.scalars(
            select(Generation)
            .where(Generation.study_id == study_id, Generation.index > after)
            .order_by(Generation.index)
            .limit(BATCH)
        ).all()
        gens = [generation_out(problem, g).model_dump(mode="json") for g in rows]
        return study_out(session, study).model_dump(mode="json"), gens


def _fingerprint(body: dict[str, Any]) -> str:
    return json.dumps(
        [body["status"], body["cancel_requested"], body["progress"], body["best"], body["error"]],
        sort_keys=True,
    )


async def _stream(
    request: Request,
    sessions: sessionmaker[Session],
    study_id: str,
    after: int,
    key_id: str | None,
) -> AsyncIterator[str]:
    started = last_sent = last_key_check = time.monotonic()
    seen = ""
    yield "retry: 2000\n\n"
    while True:
        if key_id is not None and time.monotonic() - last_key_check >= KEY_RECHECK:
            last_key_check = time.monotonic()
            if not await run_in_threadpool(_key_is_live, sessions, key_id):
                yield _frame("unauthorized", {"detail": "the API key was revoked or expired"})
                return
        body, gens = await run_in_threadpool(_read, sessions, study_id, after)
        for g in gens:
            after = int(g["index"])
            yield _frame("generation", g, after)
        marker = _fingerprint(body)
        changed = marker != seen
        if changed:
            seen = marker
            yield _frame("study", body)
        if gens or changed:
            last_sent = time.monotonic()
        # All generations are sent before `end`: a finished study's last one arrives first.
        if body["status"] in STUDY_ENDED and len(gens) < BATCH:
            yield _frame("end", {"status": body["status"]})
            return
        now = time.monotonic()
        if now - started > MAX_SECONDS or await request.is_disconnected():
            return
        if now - last_sent > KEEPALIVE:
            last_sent = now
            yield ": keep-alive\n\n"
        await asyncio.sleep(POLL)


@router.get(
    "/{study_id}/events",
    response_class=StreamingResponse,
    responses={200: {"content": {"text/event-stream": {}}}, **NOT_FOUND},
    summary="Server-sent events: the study's progress and each generation as it commits",
)
def study_events(
    request: Request,
    study: OwnedStudy,
    after: Annotated[int, Query(ge=-1, le=10**6, description="last generation seen")] = -1,
    last_event_id: Annotated[
        str | None, Header(max_length=20, description="set by reconnecting clients")
    ] = None,
) -> StreamingResponse:
    if last_event_id is not None and last_event_id.strip().lstrip("-").isdigit():
        after = max(after, min(int(last_event_id), 10**6))
    sessions: sessionmaker[Session] = request.app.state.sessions
    key_id: str | None = getattr(request.state, "key_id", None)
    slots = _slots(request)
    if key_id is not None and not slots.take(key_id):
        raise HTTPException(
            status_code=429,
            detail=f"this key has {slots.limit} event streams open, this server's limit "
            "per key; close one (or poll GET /studies/{id})",
            headers={"Retry-After": "5"},
        )
    stream = _stream(request, sessions, study.id, after, key_id)
    if key_id is not None:
        stream = _released(stream, slots, key_id)
    return StreamingResponse(
        stream,
        media_type="text/event-stream",
        headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
    )


def _released(stream: AsyncIterator[str], slots: StreamSlots, key_id: str) -> AsyncIterator[str]:
    """`stream`, giving its slot back once, when it ends or is dropped unstarted."""
    held = [True]
    lock = threading.Lock()

    def give_back() -> None:
        with lock:
            if not held:
                return
            held.clear()
        slots.give_back(key_id)

    async def wrapped() -> AsyncIterator[str]:
        try:
            async for chunk in stream:
                yield chunk
        finally:
            give_back()

    generator = wrapped()
    weakref.finalize(generator, give_back)
    return generator

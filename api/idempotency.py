"""Idempotency-Key on POST: a retried request creates nothing twice.

The first request with a key stores its response in the same transaction as what it created
(study, evaluation order, status change), so either both exist or neither. A retry with the
same key and the same request (method, path and body, compared by a hash of the canonical
JSON) gets the stored response again, with `Idempotent-Replayed: true`. The same key with a
different request is refused with 422 naming the key. Two identical requests racing each
other: the second to commit trips the key's primary key, rolls back, and replays the first.

A retry gets the original's response whatever the limits say now: if the request is refused
(a limit, a conflict), the key is looked up again before the refusal is answered. The limits
lock the team (api/limits.py::lock_team) before they count, so a retry that raced its original
counts after the original committed, and finds the original's key then; a retry never counts
against a limit the study it asks for already holds.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Depends, Header, HTTPException, Request
from fastapi.exceptions import RequestValidationError
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from api.deps import get_owner
from api.errors import CleanJSONResponse
from shared.db.models import IdempotencyKey

MAX_KEY_LENGTH = 200
_KEY_CHARS = re.compile(r"^[\x21-\x7e]+$")  # visible ASCII, no spaces


def key_error(message: str, kind: str) -> RequestValidationError:
    """A 422 in the shape of every other one, against the header."""
    return RequestValidationError(
        [{"loc": ("header", "Idempotency-Key"), "msg": message, "type": kind}]
    )


def _body_hash(raw: bytes) -> str:
    try:
        canonical = json.dumps(json.loads(raw), sort_keys=True, separators=(",", ":"))
        data = canonical.encode()
    except ValueError:
        data = raw
    return hashlib.sha256(data).hexdigest()


@dataclass
class Idempotency:
    key: str | None
    owner: str
    method_path: str
    body_hash: str

    def replay(self, session: Session) -> CleanJSONResponse | None:
        """The stored response for this key, or None if the key is new (or absent)."""
        if self.key is None:
            return None
        row = session.get(IdempotencyKey, (self.key, self.owner))
        if row is None:
            return None
        if row.method_path != self.method_path or row.body_hash != self.body_hash:
            raise key_error(
                f"{self.key!r} was already used for a different request "
                f"({row.method_path} with another body); use a new key for a new request",
                "idempotency_key_reused",
            )
        headers = {"Idempotent-Replayed": "true"}
        if row.location:
            headers["Location"] = row.location
        return CleanJSONResponse(status_code=row.status_code, content=row.response, headers=headers)

    def once(
        self,
        session: Session,
        status_code: int,
        make: Callable[[], tuple[dict[str, Any], str | None]],
    ) -> CleanJSONResponse:
        """An idempotent POST whole: a retry gets the stored answer; otherwise `make` checks and
        does the request's work and returns the body and the Location (or None), which are
        committed with the key and answered."""
        replayed = self.replay(session)
        if replayed is not None:
            return replayed
        try:
            body, location = make()
        except (RequestValidationError, HTTPException):
            if self.key is None:
                raise
            # The original may have committed while this retry waited for the team's lock.
            session.rollback()
            replayed = self.replay(session)
            if replayed is not None:
                return replayed
            raise
        return self.commit(session, status_code, body, location=location)

    def commit(
        self,
        session: Session,
        status_code: int,
        body: dict[str, Any],
        location: str | None = None,
    ) -> CleanJSONResponse:
        """Commit the request's changes with the key, and answer. A lost race replays."""
        if self.key is not None:
            session.add(
                IdempotencyKey(
                    key=self.key,
                    owner=self.owner,
                    method_path=self.method_path,
                    body_hash=self.body_hash,
                    status_code=status_code,
                    response=body,
                    location=location,
                )
            )
        try:
            session.commit()
        except IntegrityError:
            session.rollback()
            replayed = self.replay(session)
            if replayed is None:
                raise
            return replayed
        headers = {"Location": location} if location else None
        return CleanJSONResponse(status_code=status_code, content=body, headers=headers)


async def idempotency(
    request: Request,
    owner: Annotated[str, Depends(get_owner)],
    key: Annotated[
        str | None,
        Header(
            alias="Idempotency-Key",
            max_length=MAX_KEY_LENGTH,
            description="any unique string; a retry with the same key creates nothing twice",
        ),
    ] = None,
) -> Idempotency:
    if key is not None and not _KEY_CHARS.match(key):
        raise key_error(
            f"use 1 to {MAX_KEY_LENGTH} visible ASCII characters, no spaces", "value_error"
        )
    raw = await request.body()
    return Idempotency(
        key=key,
        owner=owner,
        method_path=f"{request.method} {request.url.path}",
        body_hash=_body_hash(raw),
    )


IdempotencyDep = Annotated[Idempotency, Depends(idempotency)]

"""Rendered figures and CAD files, kept while their inputs stay the same.

A study's figures change only when a generation commits, and a hull's STL or STEP never
changes, so each is rendered once per version (the key says which) and served again from here,
with an ETag so a browser that has it gets 304. A render that cannot succeed (`Unrenderable`:
a hull the geometry kernel refuses) is kept too, so asking again costs nothing.

A key holds everything that is in the bytes: a file that names its requester (an STL header,
a STEP product name) is keyed with that name, so no team is served another's.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable

from fastapi import HTTPException, Request, Response

#: Entries kept (a rendered figure is 20-200 kB; a STEP file about 130 kB).
MAX_ENTRIES = 128


class Unrenderable(Exception):
    """`make` cannot render this key, ever (answered 422 with the message); kept as a result."""


class RenderCache:
    def __init__(self, size: int = MAX_ENTRIES) -> None:
        self.size = size
        self._items: OrderedDict[str, bytes | Unrenderable] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str, make: Callable[[], bytes]) -> bytes:
        """The bytes for `key`, rendered at most once; raises the kept `Unrenderable`."""
        with self._lock:
            found = self._items.get(key)
            if found is not None:
                self._items.move_to_end(key)
        if found is None:
            try:
                found = make()  # outside the lock: renders of different keys go side by side
            except Unrenderable as exc:
                found = exc
            with self._lock:
                self._items[key] = found
                self._items.move_to_end(key)
                while len(self._items) > self.size:
                    self._items.popitem(last=False)
        if isinstance(found, Unrenderable):
            raise found
        return found


def etag_of(key: str) -> str:
    return '"' + hashlib.sha256(key.encode()).hexdigest()[:32] + '"'


def cached_response(
    request: Request,
    cache: RenderCache,
    key: str,
    make: Callable[[], bytes],
    media_type: str,
    filename: str | None = None,
) -> Response:
    """The bytes for `key` (rendered at most once), or 304 when the client has them."""
    etag = etag_of(key)
    headers = {"ETag": etag, "Cache-Control": "private, no-cache"}
    if filename:
        headers["Content-Disposition"] = f'attachment; filename="{filename}"'
    if etag in request.headers.get("if-none-match", ""):
        return Response(status_code=304, headers=headers)
    try:
        body = cache.get(key, make)
    except Unrenderable as exc:
        raise HTTPException(status_code=422, detail=str(exc)) from None
    return Response(body, media_type=media_type, headers=headers)

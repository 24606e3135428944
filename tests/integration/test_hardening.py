"""Issue 18's smaller items: security headers, the API docs served from the package, event
streams that end with their key and are capped per key, suite names that cannot inject
Markdown into summary.md."""

from __future__ import annotations

import re
import threading
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker

from api.app import create_app
from api.routers import events
from services import keys
from services.executors.local import InlineExecutor
from services.scheduler import drive_until
from shared.db.session import session_scope
from shared.settings import Settings
from tests.support.auth import bearer, make_key

pytestmark = pytest.mark.integration

STUDY = {"problem": "P1", "speeds": [2.152], "fidelity": "empirical", "population": 6,
         "generations": 2, "seed": 1}


@pytest.fixture
def app(sqlite_sessions: sessionmaker[Session]) -> Any:
    return create_app(sessions=sqlite_sessions, settings=Settings(rate_limit=0))


@pytest.fixture
def token(sqlite_sessions: sessionmaker[Session]) -> str:
    return make_key(sqlite_sessions)


@pytest.fixture
def client(app: Any, token: str) -> Iterator[TestClient]:
    with TestClient(app, raise_server_exceptions=False, headers=bearer(token)) as c:
        yield c


def test_security_headers(client: TestClient) -> None:
    for path in ("/studies", "/designs", "/ui/", "/healthz", "/nope"):
        r = client.get(path)
        assert r.headers["x-content-type-options"] == "nosniff", path
        csp = r.headers["content-security-policy"]
        assert "frame-ancestors 'none'" in csp and "default-src 'self'" in csp, path
        assert "script-src 'self'" in csp and "unsafe-inline" not in csp, path
    # Authenticated JSON is for its team only: no shared cache keeps it.
    for path in ("/studies", "/designs"):
        assert "private" in client.get(path).headers["cache-control"], path
    # The gate's own refusals carry them too.
    r = client.get("/studies", headers={"Authorization": ""})
    assert r.status_code == 401 and r.headers["x-content-type-options"] == "nosniff"
    assert "private" in r.headers["cache-control"]


def test_the_docs_load_nothing_from_elsewhere(client: TestClient) -> None:
    page = client.get("/docs", headers={"Authorization": ""})
    assert page.status_code == 200 and "text/html" in page.headers["content-type"]
    sources = re.findall(r'(?:src|href)="([^"]+)"', page.text)
    assert sources and all(s.startswith("/") or s.startswith("data:") for s in sources), sources
    assert "<script>" not in page.text  # no inline script: the CSP allows none
    for src in sources:
        if src.startswith("/"):
            asset = client.get(src, headers={"Authorization": ""})  # public, like /docs
            assert asset.status_code == 200, src
    assert "SwaggerUIBundle" in client.get("/docs/static/ui/swagger-ui-bundle.js").text
    assert client.get("/redoc", headers={"Authorization": ""}).status_code == 401


def queued_study(client: TestClient) -> str:
    r = client.post("/studies", json=STUDY)  # no scheduler here: it stays queued
    assert r.status_code == 201, r.text
    return str(r.json()["id"])


def test_a_stream_ends_when_its_key_is_revoked(
    client: TestClient, token: str, sqlite_sessions: sessionmaker[Session],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(events, "KEY_RECHECK", 0.2)
    monkeypatch.setattr(events, "MAX_SECONDS", 8.0)  # the stream's own end, if nothing else
    study = queued_study(client)
    key_id = keys.parse(token)[0]  # type: ignore[index]

    def revoke() -> None:
        with session_scope(sqlite_sessions) as s:
            keys.revoke(s, key_id)

    timer = threading.Timer(1.0, revoke)
    timer.start()
    try:
        with client.stream("GET", f"/studies/{study}/events") as r:
            text = "".join(r.iter_text())
    finally:
        timer.cancel()
    assert "event: study" in text
    assert text.rstrip().split("\n\n")[-1].startswith("event: unauthorized"), text[-300:]


def test_streams_are_capped_per_key(
    app: Any, client: TestClient, token: str, sqlite_sessions: sessionmaker[Session]
) -> None:
    r = client.post("/studies", json=STUDY)
    study = r.json()["id"]
    drive_until(sqlite_sessions, InlineExecutor(),
                lambda: client.get(f"/studies/{study}").json()["status"] == "completed")
    key_id = keys.parse(token)[0]  # type: ignore[index]
    slots = app.state.stream_slots = events.StreamSlots(events.MAX_STREAMS_PER_KEY)
    for _ in range(events.MAX_STREAMS_PER_KEY):  # as if this key held its streams open
        assert slots.take(key_id)
    r = client.get(f"/studies/{study}/events")
    assert r.status_code == 429 and r.headers["retry-after"] == "5", r.text
    assert f"{events.MAX_STREAMS_PER_KEY} event streams" in r.text
    # Another key (of the same team) has its own.
    other = bearer(make_key(sqlite_sessions, "red"))
    with client.stream("GET", f"/studies/{study}/events", headers=other) as r:
        assert r.status_code == 200 and "event: end" in "".join(r.iter_text())
    slots.give_back(key_id)
    with client.stream("GET", f"/studies/{study}/events") as r:  # a finished study: it ends
        assert r.status_code == 200
        assert "event: end" in "".join(r.iter_text())
    # The stream gave its slot back when it ended.
    assert slots.open(key_id) == events.MAX_STREAMS_PER_KEY - 1


SUITE_CASE = {"name": "A1", "kind": "evaluation", "hull": "A1", "fidelity": "empirical",
              "quantities": ["drag"]}


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("x" * 101, "at most 100 characters"),
        ("ok`\n# injected\n| a | b |", "printable text on one line"),
        ("", "at least 1 character"),
    ],
)
def test_suite_names_are_checked(client: TestClient, name: str, words: str) -> None:
    r = client.post("/regressions", json={"suite": {"name": name, "case": [SUITE_CASE]},
                                          "allow_new": True})
    assert r.status_code == 422, r.text
    assert any(d["field"] == "suite.name" and words in d["msg"] for d in r.json()["detail"]), (
        r.json())


def test_suite_names_are_escaped_in_the_summary(
    client: TestClient, sqlite_sessions: sessionmaker[Session]
) -> None:
    name = "<b>bold</b> *x* [link](http://e.example) `code` |pipe| #"
    r = client.post("/regressions", json={"suite": {"name": name, "case": [SUITE_CASE]},
                                          "allow_new": True})
    assert r.status_code == 201, r.text
    url = r.headers["location"]
    drive_until(sqlite_sessions, InlineExecutor(),
                lambda: client.get(url).json()["status"] != "running")
    text = client.get(f"{url}/summary.md").text
    title = text.splitlines()[0]
    assert title.startswith("# Regression suite ")
    for raw in ("<b>", "*x*", "[link]", "`code`", "|pipe|"):
        assert raw not in title, (raw, title)
    assert r"\<b\>bold\</b\> \*x\* \[link\](http://e.example) \`code\` \|pipe\| \#" in title

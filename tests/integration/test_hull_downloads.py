"""Hull downloads (issue 18): the render cache never serves one team's names to another, a
degenerate hull is refused on the way in and never answers 500 on the way out, and a STEP
export that cannot succeed costs its child process once, with a cap on those running."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker

from api.app import create_app
from services import cad
from shared.db.models import EvaluationOrder, OrderStatus
from shared.db.session import session_scope
from shared.settings import Settings
from tests.support.auth import bearer, make_key

pytestmark = pytest.mark.integration

A1 = {"nose_length": 0.503, "mid_length": 1.356, "tail_length": 1.207, "max_radius": 0.14,
      "nose_exponent": 1.94, "tail_exponent": 2.55}
#: The review's degenerate tables: a 1e308 m hull, and one 1e-300 m long.
HUGE = [[0, 0], [1, 0.1], [2, 0.1], [1e308, 0]]
TINY = [[0, 0], [1e-300, 1e-300], [2e-300, 1e-300], [3e-300, 0]]


@pytest.fixture
def app(sqlite_sessions: sessionmaker[Session]) -> Any:
    return create_app(sessions=sqlite_sessions, settings=Settings(rate_limit=0))


@pytest.fixture
def red(app: Any, sqlite_sessions: sessionmaker[Session]) -> Iterator[TestClient]:
    with TestClient(app, raise_server_exceptions=False,
                    headers=bearer(make_key(sqlite_sessions, "red"))) as c:
        yield c


@pytest.fixture
def blue(app: Any, sqlite_sessions: sessionmaker[Session]) -> Iterator[TestClient]:
    with TestClient(app, raise_server_exceptions=False,
                    headers=bearer(make_key(sqlite_sessions, "blue"))) as c:
        yield c


def order_of(client: TestClient, hull: dict[str, Any]) -> str:
    r = client.post("/evaluations", json={"hull": hull, "operating_points": [{"speed": 2.0}]})
    assert r.status_code == 201, r.text
    return str(r.json()["id"])


def test_no_team_gets_another_teams_name_in_a_file(red: TestClient, blue: TestClient) -> None:
    red_order = order_of(red, {"parameters": A1})
    first = red.get(f"/evaluations/{red_order}/hull.stl")
    assert first.status_code == 200 and red_order.encode() in first.content[:80]
    # The same geometry, asked for by blue as Table 1's A1 and as blue's own order.
    design = blue.get("/designs/A1/hull.stl")
    assert design.status_code == 200
    assert red_order.encode() not in design.content and design.content[:80].startswith(
        b"hullopt A1 ")
    blue_order = order_of(blue, {"parameters": A1})
    mine = blue.get(f"/evaluations/{blue_order}/hull.stl")
    assert mine.status_code == 200
    assert red_order.encode() not in mine.content and blue_order.encode() in mine.content[:80]
    # The triangles are the same: only the header differs.
    assert mine.content[80:] == first.content[80:] == design.content[80:]


@pytest.mark.parametrize("table", [HUGE, TINY])
def test_degenerate_tables_are_refused_on_the_way_in(red: TestClient, table: list[Any]) -> None:
    r = red.post("/evaluations", json={"hull": {"offsets": table},
                                       "operating_points": [{"speed": 2.0}]})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert detail["field"] == "hull.offsets" and "length" in detail["msg"], detail
    assert "0.1 to 100 m" in detail["msg"]
    r = red.post("/comparisons", json={"designs": [{"name": "m", "offsets": table}],
                                       "speeds": [1.0]})
    assert r.status_code == 422 and "0.1 to 100 m" in r.text, r.text


def stored_order(sessions: sessionmaker[Session], offsets: list[Any]) -> str:
    """An order as a server with looser checks stored it (the table never passed today's)."""
    with session_scope(sessions) as s:
        row = EvaluationOrder(owner="red", hull={"offsets": offsets, "name": None},
                              fidelity="empirical", status=OrderStatus.COMPLETED)
        s.add(row)
        s.flush()
        return row.id


def test_a_stored_degenerate_hull_is_422_never_500(
    red: TestClient, sqlite_sessions: sessionmaker[Session]
) -> None:
    order_id = stored_order(sqlite_sessions, HUGE)
    for fmt in ("stl", "step", "csv"):
        r = red.get(f"/evaluations/{order_id}/hull.{fmt}")
        assert r.status_code == 422, (fmt, r.status_code, r.text)
        assert "Traceback" not in r.text and "length" in r.text


def test_a_hull_without_surface_is_422(monkeypatch: pytest.MonkeyPatch, red: TestClient) -> None:
    # A hull every sampled station of which has r = 0 (the outline misses its only bump).
    order_id = order_of(red, {"parameters": A1})
    monkeypatch.setattr(cad, "outline", lambda hull, n=cad.AXIAL_POINTS: (
        np.linspace(0.0, 1.0, 5), np.zeros(5)))
    r = red.get(f"/evaluations/{order_id}/hull.stl")
    assert r.status_code == 422 and "no surface" in r.text, r.text


def test_a_failing_step_export_is_tried_once(
    monkeypatch: pytest.MonkeyPatch, red: TestClient
) -> None:
    calls: list[str] = []

    def fails(spec: Any, name: str) -> bytes:
        calls.append(name)
        raise cad.CadError("STEP export failed: the kernel refused the profile")

    monkeypatch.setattr(cad, "_step_child", fails)
    order_id = order_of(red, {"parameters": {**A1, "max_radius": 0.15}})
    for _ in range(3):
        r = red.get(f"/evaluations/{order_id}/hull.step")
        assert r.status_code == 422 and "kernel refused" in r.text, r.text
    assert len(calls) == 1


def test_step_exports_are_capped(monkeypatch: pytest.MonkeyPatch, red: TestClient) -> None:
    calls: list[str] = []

    def made(spec: Any, name: str) -> bytes:
        calls.append(name)
        return b"STEP"

    monkeypatch.setattr(cad, "_step_child", made)
    order_id = order_of(red, {"parameters": {**A1, "max_radius": 0.13}})
    held = 0
    try:
        while cad._step_slots.acquire(blocking=False):  # every slot busy with other exports
            held += 1
        assert held == cad.MAX_STEP_BUILDS
        r = red.get(f"/evaluations/{order_id}/hull.step")
        assert r.status_code == 503 and r.headers["retry-after"] == "5", r.text
        assert calls == []  # refused at once: no child started, none queued on a thread
    finally:
        for _ in range(held):
            cad._step_slots.release()
    # Busy is not kept: once a slot is free the same request is served.
    r = red.get(f"/evaluations/{order_id}/hull.step")
    assert r.status_code == 200 and r.content == b"STEP"

"""Limits that protect the workers, each a setting, each refused with 422 naming the field, the
limit and the setting; nothing is stored by a refused request. The per-key rate limit is 429
with Retry-After. SQLite unless the test is about PostgreSQL's row lock."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from sqlalchemy.orm import Session, sessionmaker

from api.app import create_app
from services.database import open_database
from shared.db.models import Campaign, Comparison, EvaluationOrder, Study
from shared.db.session import session_scope
from shared.settings import Settings
from tests.support.auth import bearer, make_key
from tests.support.databases import fresh_postgres

pytestmark = pytest.mark.integration

LIMITS = Settings(
    max_population=10,
    max_generations=5,
    max_campaign_speeds=3,
    max_sweep_angles=2,
    max_offset_rows=6,
    max_body_bytes=4096,
    max_running_studies=2,
    rate_limit=0,
)
STUDY = {"problem": "P1", "speeds": [2.152], "fidelity": "empirical", "population": 8,
         "generations": 2, "seed": 1}
ROWS = [[0.0, 0.0], [0.2, 0.1], [0.5, 0.14], [2.5, 0.14], [3.0, 0.05], [3.066, 0.0]]


@pytest.fixture
def client(sqlite_sessions: sessionmaker[Session]) -> Iterator[TestClient]:
    app = create_app(sessions=sqlite_sessions, settings=LIMITS)
    with TestClient(app, raise_server_exceptions=False,
                    headers=bearer(make_key(sqlite_sessions))) as c:
        yield c


def rows(sqlite_sessions: sessionmaker[Session], model: type) -> int:
    with session_scope(sqlite_sessions) as s:
        return int(s.scalar(select(func.count()).select_from(model)) or 0)


def refused(r: Any, field: str, limit: int, setting: str) -> None:
    assert r.status_code == 422, r.text
    hits = [d for d in r.json()["detail"] if d["field"] == field]
    assert hits, r.json()
    assert f"limit of {limit}" in hits[0]["msg"] and setting in hits[0]["msg"], hits
    assert setting in r.json()["message"]


def race_study_posts(c: TestClient, count: int = 6) -> list[int]:
    """`count` POST /studies released at once (a barrier), their status codes."""
    codes: list[int] = []
    barrier = threading.Barrier(count)

    def post(seed: int) -> None:
        barrier.wait()
        codes.append(c.post("/studies", json={**STUDY, "seed": seed}).status_code)

    threads = [threading.Thread(target=post, args=(i,)) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return codes


@pytest.mark.parametrize(
    ("change", "field", "limit", "setting"),
    [
        ({"population": 11}, "population", 10, "HULLOPT_MAX_POPULATION"),
        ({"generations": 6}, "generations", 5, "HULLOPT_MAX_GENERATIONS"),
    ],
)
def test_study_sizes(client: TestClient, sqlite_sessions: sessionmaker[Session],
                     change: dict[str, int], field: str, limit: int, setting: str) -> None:
    refused(client.post("/studies", json={**STUDY, **change}), field, limit, setting)
    assert rows(sqlite_sessions, Study) == 0
    at_limit = {**STUDY, field: limit}
    assert client.post("/studies", json=at_limit).status_code == 201


def test_both_sizes_at_once_are_both_named(client: TestClient) -> None:
    r = client.post("/studies", json={**STUDY, "population": 11, "generations": 6})
    assert {d["field"] for d in r.json()["detail"]} == {"population", "generations"}


@pytest.mark.parametrize(
    ("body", "field", "limit", "setting"),
    [
        ({"speeds": [1.0, 1.5, 2.0, 2.152]}, "speeds", 3, "HULLOPT_MAX_CAMPAIGN_SPEEDS"),
        ({"speeds": [1.0, 2.0], "population": 12}, "population", 10, "HULLOPT_MAX_POPULATION"),
        ({"speeds": [1.0, 2.0], "generations": 9}, "generations", 5, "HULLOPT_MAX_GENERATIONS"),
    ],
)
def test_campaign_sizes(client: TestClient, sqlite_sessions: sessionmaker[Session],
                        body: dict[str, Any], field: str, limit: int, setting: str) -> None:
    full = {"fidelity": "empirical", "population": 4, "generations": 1, **body}
    refused(client.post("/campaigns", json=full), field, limit, setting)
    assert rows(sqlite_sessions, Campaign) == rows(sqlite_sessions, Study) == 0


def test_angles_per_sweep(client: TestClient, sqlite_sessions: sessionmaker[Session]) -> None:
    points = [{"speed": 2.0, "angle_of_attack": a} for a in (2.0, 4.0, 6.0)]
    r = client.post("/evaluations", json={"hull": {"design": "A1"}, "operating_points": points})
    refused(r, "operating_points", 2, "HULLOPT_MAX_SWEEP_ANGLES")
    r = client.post("/comparisons", json={"designs": ["A1"], "speeds": [1.0],
                                          "angles": [2.0, 4.0, 6.0]})
    refused(r, "angles", 2, "HULLOPT_MAX_SWEEP_ANGLES")
    # Table 7 sweeps six angles: more than this server allows.
    refused(client.post("/comparisons", json={"table": "7"}), "angles", 2,
            "HULLOPT_MAX_SWEEP_ANGLES")
    assert rows(sqlite_sessions, EvaluationOrder) == rows(sqlite_sessions, Comparison) == 0
    # Many speeds at two angles is a sweep of two angles.
    many = [{"speed": s, "angle_of_attack": a} for s in (1.0, 2.0, 3.0) for a in (0.0, 2.0)]
    ok = client.post("/evaluations", json={"hull": {"design": "A1"}, "operating_points": many})
    assert ok.status_code == 201, ok.text


def test_offset_table_rows(client: TestClient, sqlite_sessions: sessionmaker[Session]) -> None:
    seven = [*ROWS[:5], [3.03, 0.03], ROWS[5]]
    point = [{"speed": 2.0}]
    r = client.post("/evaluations", json={"hull": {"offsets": seven}, "operating_points": point})
    refused(r, "hull.offsets", 6, "HULLOPT_MAX_OFFSET_ROWS")
    r = client.post("/comparisons", json={"designs": [{"name": "mine", "offsets": seven}],
                                          "speeds": [1.0]})
    refused(r, "designs.0.offsets", 6, "HULLOPT_MAX_OFFSET_ROWS")
    assert rows(sqlite_sessions, EvaluationOrder) == 0
    r = client.post("/evaluations", json={"hull": {"offsets": ROWS}, "operating_points": point})
    assert r.status_code == 201, r.text


@pytest.mark.parametrize(
    ("table", "words"),
    [
        ("[[0, 0], [1, 0.1], [0.5, 0.1], [2, 0]]", "x must increase"),
        ("[[0, 0], [1, -0.1], [2, 0.1], [3, 0]]", "r must be >= 0"),
        ("[[0, 0], [1, 0.1], [2, 0.1], [3, 1e400]]", "finite"),
    ],
)
def test_offset_values_are_checked(client: TestClient, table: str, words: str) -> None:
    json_ = {"content-type": "application/json"}
    order = f'{{"hull": {{"offsets": {table}}}, "operating_points": [{{"speed": 2.0}}]}}'
    r = client.post("/evaluations", content=order, headers=json_)
    assert r.status_code == 422 and words in r.text, r.text
    comparison = f'{{"designs": [{{"name": "m", "offsets": {table}}}], "speeds": [1.0]}}'
    r = client.post("/comparisons", content=comparison, headers=json_)
    assert r.status_code == 422 and "Traceback" not in r.text, r.text


def test_body_size_declared_and_streamed(client: TestClient, sqlite_sessions: sessionmaker[Session]
                                         ) -> None:
    big = b'{"problem": "P1", "name": "' + b"x" * 5000 + b'"}'
    r = client.post("/studies", content=big, headers={"content-type": "application/json"})
    refused(r, "body", 4096, "HULLOPT_MAX_BODY_BYTES")

    def chunks() -> Iterator[bytes]:  # no Content-Length: the gate counts as it reads
        for _ in range(10):
            yield b" " * 1000

    r = client.post("/studies", content=chunks(), headers={"content-type": "application/json"})
    refused(r, "body", 4096, "HULLOPT_MAX_BODY_BYTES")
    assert rows(sqlite_sessions, Study) == 0
    # Without a key, the key is refused first and the body is never read.
    r = client.post("/studies", content=big, headers={"Authorization": ""})
    assert r.status_code == 401


def test_running_studies_per_team(
    client: TestClient, sqlite_sessions: sessionmaker[Session]
) -> None:
    first = client.post("/studies", json=STUDY).json()["id"]
    assert client.post("/studies", json={**STUDY, "seed": 2}).status_code == 201
    refused(client.post("/studies", json={**STUDY, "seed": 3}), "max_running_studies", 2,
            "HULLOPT_MAX_RUNNING_STUDIES")
    r = client.post("/campaigns", json={"speeds": [1.0, 2.0], "fidelity": "empirical",
                                        "population": 4, "generations": 1})
    refused(r, "max_running_studies", 2, "HULLOPT_MAX_RUNNING_STUDIES")
    assert rows(sqlite_sessions, Study) == 2 and rows(sqlite_sessions, Campaign) == 0
    # Another team has its own allowance.
    other = bearer(make_key(sqlite_sessions, "blue"))
    assert client.post("/studies", json=STUDY, headers=other).status_code == 201
    # A cancelled study frees its place; resuming it takes one again.
    assert client.post(f"/studies/{first}/cancel").json()["status"] == "cancelled"
    third = client.post("/studies", json={**STUDY, "seed": 3})
    assert third.status_code == 201, third.text
    refused(client.post(f"/studies/{first}/resume"), "max_running_studies", 2,
            "HULLOPT_MAX_RUNNING_STUDIES")
    client.post(f"/studies/{third.json()['id']}/cancel")
    assert client.post(f"/studies/{first}/resume").json()["status"] == "queued"


def test_racing_posts_respect_the_limit_on_postgresql() -> None:
    with fresh_postgres() as url:
        engine, sqlite_sessions = open_database(url)
        try:
            app = create_app(sessions=sqlite_sessions, settings=LIMITS)
            headers = bearer(make_key(sqlite_sessions))
            with TestClient(app, raise_server_exceptions=False, headers=headers) as c:
                codes = race_study_posts(c)
            assert sorted(codes) == [201, 201, 422, 422, 422, 422], codes
            assert rows(sqlite_sessions, Study) == 2
        finally:
            engine.dispose()


def test_rate_limit_per_key(sqlite_sessions: sessionmaker[Session]) -> None:
    # 3 requests in a burst, then one token a thousand seconds: the 4th must wait.
    app = create_app(sessions=sqlite_sessions, settings=Settings(rate_limit=0.001, rate_burst=3))
    red, blue = bearer(make_key(sqlite_sessions, "red")), bearer(make_key(sqlite_sessions, "blue"))
    with TestClient(app, raise_server_exceptions=False) as c:
        assert [c.get("/studies", headers=red).status_code for _ in range(3)] == [200] * 3
        r = c.get("/studies", headers=red)
        assert r.status_code == 429, r.text
        assert 900 <= int(r.headers["retry-after"]) <= 1000
        assert "HULLOPT_RATE_LIMIT" in r.json()["detail"]
        # Per key: blue's bucket is full; health checks are never limited.
        assert c.get("/studies", headers=blue).status_code == 200
        assert c.get("/healthz").status_code == 200
        # Failed keys do not spend anyone's tokens.
        assert c.get("/studies", headers={"Authorization": "Bearer x"}).status_code == 401
        assert c.get("/studies", headers=blue).status_code == 200


# -- points per request, and the team's budget of queued work (issue 18, item 1) -----------

A1_PARAMETERS = {"nose_length": 0.503, "mid_length": 1.356, "tail_length": 1.207,
                 "max_radius": 0.14, "nose_exponent": 1.94, "tail_exponent": 2.55}


def test_points_per_regression_case_and_per_comparison(
    client: TestClient, sqlite_sessions: sessionmaker[Session]
) -> None:
    # 5 speeds x 5 angles = 25 points, one more than POST /evaluations takes.
    speeds, angles = [1.0, 1.5, 2.0, 2.5, 3.0], [0.0, 0.5, 1.0, 1.5, 2.0]
    case = {"name": "big", "kind": "evaluation", "hull": "A1", "speeds": speeds,
            "angles": angles, "fidelity": "empirical", "quantities": ["drag"]}
    r = client.post("/regressions", json={"suite": {"name": "s", "case": [case]},
                                          "allow_new": True})
    assert r.status_code == 422, r.text
    assert "at most 24 operating points" in r.text and "5 x 5 = 25" in r.text
    # The 821-byte request: 100 speeds x 12 angles in one case.
    many = {**case, "speeds": [0.1 + 0.1 * i for i in range(100)],
            "angles": [float(a) for a in range(12)]}
    r = client.post("/regressions", json={"suite": {"name": "s", "case": [many]}})
    assert r.status_code == 422 and "= 1200" in r.text, r.text
    r = client.post("/comparisons", json={"designs": ["A1"], "speeds": speeds, "angles": angles})
    assert r.status_code == 422, r.text
    assert "at most at 24 operating points" in r.text and "5 x 5 = 25" in r.text
    assert rows(sqlite_sessions, EvaluationOrder) == rows(sqlite_sessions, Comparison) == 0
    # Within 24 points per design (and HULLOPT_MAX_SWEEP_ANGLES, 2 here) it is taken.
    ok = client.post("/comparisons", json={"designs": ["A1"], "speeds": speeds[:4],
                                           "angles": [0.0, 1.0]})
    assert ok.status_code == 201, ok.text


def budget_client(sqlite_sessions: sessionmaker[Session], team: str = "red") -> TestClient:
    # 100 core-seconds: 34 rans-axi-coarse evaluations (2.9 s each), no rans-axi-fine one.
    settings = Settings(max_queued_work=100.0, rate_limit=0)
    headers = bearer(make_key(sqlite_sessions, team))
    return TestClient(create_app(sessions=sqlite_sessions, settings=settings),
                      raise_server_exceptions=False, headers=headers)


def order(speeds: list[float], hull: dict[str, Any], fidelity: str = "rans-axi-coarse"
          ) -> dict[str, Any]:
    return {"hull": hull, "fidelity": fidelity,
            "operating_points": [{"speed": s} for s in speeds]}


def test_queued_work_is_counted_per_team_by_cost(sqlite_sessions: sessionmaker[Session]) -> None:
    speeds = [0.5 + 0.25 * i for i in range(24)]
    with budget_client(sqlite_sessions) as red, budget_client(sqlite_sessions, "blue") as blue:
        # 24 x 2.9 = 69.6 core-seconds: within 100.
        first = red.post("/evaluations", json=order(speeds, {"parameters": A1_PARAMETERS}))
        assert first.status_code == 201, first.text
        orders = rows(sqlite_sessions, EvaluationOrder)
        # Another 24 points of another hull would make 139.2: every kind of request refused.
        refused(red.post("/evaluations", json=order(speeds, {"design": "D4"})),
                "max_queued_work", 100, "HULLOPT_MAX_QUEUED_WORK")
        r = red.post("/comparisons", json={"designs": ["D4", "D7"], "speeds": speeds[:12],
                                           "fidelity": "rans-axi-coarse"})
        refused(r, "max_queued_work", 100, "HULLOPT_MAX_QUEUED_WORK")
        case = {"name": "c", "kind": "evaluation", "hull": "D4", "speeds": speeds,
                "fidelity": "rans-axi-coarse", "quantities": ["drag"]}
        r = red.post("/regressions", json={"suite": {"name": "s", "case": [case]},
                                           "allow_new": True})
        refused(r, "max_queued_work", 100, "HULLOPT_MAX_QUEUED_WORK")
        # A study queues a generation (8 x 2.9) and its final stage at rans-axi-fine (2040).
        r = red.post("/studies", json={**STUDY, "fidelity": "rans-axi-coarse"})
        refused(r, "max_queued_work", 100, "HULLOPT_MAX_QUEUED_WORK")
        assert "has 70 core-seconds" in r.json()["detail"][0]["msg"]
        assert rows(sqlite_sessions, EvaluationOrder) == orders
        assert rows(sqlite_sessions, Study) == rows(sqlite_sessions, Comparison) == 0
        # Cheap work still fits; the empirical preset costs milliseconds.
        assert red.post("/evaluations", json=order(speeds, {"design": "D4"}, "empirical")
                        ).status_code == 201
        assert red.post("/studies", json=STUDY).status_code == 201
        # Blue's budget is its own: the same order (the same pending evaluations) fits.
        again = blue.post("/evaluations", json=order(speeds, {"parameters": A1_PARAMETERS}))
        assert again.status_code == 201, again.text
        # Work that is done no longer counts.
        with session_scope(sqlite_sessions) as s:
            for row in s.scalars(select(EvaluationOrder).where(EvaluationOrder.owner == "red")):
                row.status = "completed"
        assert red.post("/evaluations", json=order(speeds, {"design": "D4"})).status_code == 201


# -- the running-studies limit under racing requests, and idempotent retries (items 4, 6) ----


def slow_create_study(monkeypatch: pytest.MonkeyPatch, delay: float) -> None:
    """Make the window between counting and committing wide, as a loaded server's is."""
    import api.routers.studies as studies_router
    from services.studies import create_study as create

    def slow(*args: Any, **kwargs: Any) -> Any:
        made = create(*args, **kwargs)
        time.sleep(delay)
        return made

    monkeypatch.setattr(studies_router, "create_study", slow)


def test_racing_posts_respect_the_limit_on_sqlite(
    sqlite_sessions: sessionmaker[Session], monkeypatch: pytest.MonkeyPatch
) -> None:
    slow_create_study(monkeypatch, 0.2)
    app = create_app(sessions=sqlite_sessions, settings=Settings(max_running_studies=3,
                                                                 rate_limit=0))
    headers = bearer(make_key(sqlite_sessions))
    with TestClient(app, raise_server_exceptions=False, headers=headers) as c:
        assert c.post("/studies", json=STUDY).status_code == 201  # one of three slots used
        codes = race_study_posts(c)
    assert sorted(codes) == [201, 201, 422, 422, 422, 422], codes
    assert rows(sqlite_sessions, Study) == 3


def test_a_retry_gets_its_original_whatever_the_limit_says(
    sessions: sessionmaker[Session], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The original takes the last place and is still committing when its retry arrives: the
    retry finds no stored answer yet, waits for the team's lock, and must then be given the
    original's 201, not a 422 for the place its own study holds."""
    slow_create_study(monkeypatch, 0.5)
    app = create_app(sessions=sessions, settings=Settings(max_running_studies=1, rate_limit=0))
    headers = {**bearer(make_key(sessions)), "Idempotency-Key": "retry-1"}
    answers: dict[str, Any] = {}
    with TestClient(app, raise_server_exceptions=False, headers=headers) as c:

        def send(name: str) -> None:
            answers[name] = c.post("/studies", json=STUDY)

        original = threading.Thread(target=send, args=("original",))
        original.start()
        time.sleep(0.2)  # the original is inside, holding the lock
        send("retry")
        original.join()
    first, retry = answers["original"], answers["retry"]
    assert first.status_code == 201, first.text
    assert retry.status_code == 201, retry.text
    assert retry.json()["id"] == first.json()["id"]
    assert retry.headers.get("idempotent-replayed") == "true"
    with session_scope(sessions) as s:
        assert s.scalar(select(func.count()).select_from(Study)) == 1

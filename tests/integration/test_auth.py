"""Keys and teams over HTTP, on SQLite and PostgreSQL: every route of the app, found by walking
`app.routes`, is either on the public list or refuses a missing, malformed, unknown or revoked
key with 401 and another team's resource with the 404 an id that never existed gets. A route
added later fails `test_every_route_is_classified` until it is put in one of the tables below.

The world: team red owns a completed study (one of its evaluations with a kept OpenFOAM case),
an evaluation order, a comparison and a completed campaign; team blue owns nothing at first.
Blue must never see red's ids, names or files in any answer it gets, even where the shared
cache answers blue with the numbers red's runs paid for.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi import FastAPI
from fastapi.dependencies.models import Dependant
from fastapi.routing import iter_route_contexts
from fastapi.testclient import TestClient
from sqlalchemy import select, update
from sqlalchemy.orm import Session, sessionmaker
from starlette.routing import Mount

from api.app import create_app
from api.deps import get_owner
from api.gate import is_public
from services import keys
from services.database import open_database
from services.executors.local import InlineExecutor
from services.scheduler import drive_until
from shared.db.models import (
    Campaign,
    Candidate,
    CandidateEvaluation,
    Comparison,
    Evaluation,
    EvaluationOrder,
    Regression,
    Study,
)
from shared.db.session import session_scope
from shared.settings import Settings
from tests.support.auth import bearer, make_key
from tests.support.databases import fresh_postgres

pytestmark = pytest.mark.integration

#: Paths anyone may read (health, readiness, the API docs, the dashboard's static page).
#: Nothing else may answer without a key.
PUBLIC = {"/healthz", "/readyz", "/docs", "/docs/static/init.js", "/openapi.json",
          "/", "/ui", "/ui/"}
#: Mounted static files anyone may read (the dashboard's scripts: no data).
PUBLIC_MOUNTS = {"/ui/static": "app.js", "/docs/static/ui": "swagger-ui-bundle.js"}

STUDY = {"problem": "P1", "speeds": [2.152], "fidelity": "empirical", "population": 8,
         "generations": 2, "seed": 1}
ORDER = {"hull": {"design": "A1"}, "operating_points": [{"speed": 2.152}, {"speed": 1.0}]}
COMPARISON = {"designs": ["A1", "D4"], "speeds": [1.0], "fidelity": "empirical"}
CAMPAIGN = {"speeds": [1.0, 2.152], "fidelity": "empirical", "population": 4, "generations": 1,
            "name": "red-secret-campaign"}
REGRESSION = {"suite": {"name": "red-secret-suite", "case": [
    {"name": "A1", "kind": "evaluation", "hull": "A1", "fidelity": "empirical",
     "quantities": ["drag"]}]}, "allow_new": True}

#: What a caller creates (its own rows only), and the body it takes.
CREATES: dict[str, dict[str, Any]] = {
    "/studies": STUDY,
    "/evaluations": ORDER,
    "/comparisons": COMPARISON,
    "/campaigns": {**CAMPAIGN, "name": "blue campaign"},
    "/regressions": {**REGRESSION, "suite": {**REGRESSION["suite"], "name": "blue-suite"}},
}
#: Routes that name no team's resource in their path: creates, lists of the caller's own rows,
#: checks that store nothing, and published data (Table 1, the problems), keyed all the same.
UNOWNED = {
    *(("POST", path) for path in CREATES),
    ("GET", "/studies"),
    ("GET", "/campaigns"),
    ("GET", "/regressions"),
    ("GET", "/tables/studies.{fmt}"),
    ("POST", "/studies/validate"),
    ("GET", "/designs"),
    ("GET", "/designs/{name}/hull.{fmt}"),
    ("GET", "/problems"),
}
#: Path parameters naming a team's resource: the World's `resources` has red's of each kind.
OWNED_PARAMS = {"study_id", "order_id", "comparison_id", "campaign_id", "evaluation_id",
                "candidate_id", "regression_id"}
#: Values for the other path parameters (formats, table and figure names), per route.
PLAIN_PARAMS: dict[str, dict[str, str]] = {
    "/tables/studies.{fmt}": {"fmt": "csv"},
    "/studies/{study_id}/tables/{table}.{fmt}": {"table": "generations", "fmt": "csv"},
    "/studies/{study_id}/plots/{plot}.{fmt}": {"plot": "convergence", "fmt": "svg"},
    "/studies/{study_id}/best/hull.{fmt}": {"fmt": "csv"},
    "/studies/{study_id}/candidates/{candidate_id}/hull.{fmt}": {"fmt": "csv"},
    "/designs/{name}/hull.{fmt}": {"name": "A1", "fmt": "csv"},
    "/evaluations/{order_id}/hull.{fmt}": {"fmt": "csv"},
    "/studies/{study_id}/evaluations/{evaluation_id}/{table}.{fmt}": {"table": "result",
                                                                       "fmt": "csv"},
    "/studies/{study_id}/evaluations/{evaluation_id}/plots/pressure.{fmt}": {"fmt": "svg"},
    "/campaigns/{campaign_id}/tables/{table}.{fmt}": {"table": "drag", "fmt": "csv"},
    "/campaigns/{campaign_id}/plots/{plot}.{fmt}": {"plot": "excess", "fmt": "svg"},
    "/campaigns/{campaign_id}/designs/{name}/hull.{fmt}": {"name": "D1", "fmt": "csv"},
}


@dataclass
class World:
    app: FastAPI
    sessions: sessionmaker[Session]
    red: str
    blue: str
    revoked: str
    #: path parameter name -> red's resource of that kind
    resources: dict[str, str]
    #: the evaluation of red's study whose case was kept
    kept: int
    #: every id and name of red's that blue must never read
    secrets: set[str] = field(default_factory=set)

    def client(self, token: str | None) -> TestClient:
        headers = bearer(token) if token is not None else {}
        return TestClient(self.app, raise_server_exceptions=False, headers=headers)


def _drive(sessions: sessionmaker[Session], done: Callable[[Session], bool]) -> None:
    def check() -> bool:
        with session_scope(sessions) as s:
            return done(s)

    drive_until(sessions, InlineExecutor(), check, concurrency=8, poll=0.05, wait=0.05)


def _status(
    s: Session, model: type[Study] | type[Campaign] | type[Regression], row_id: str
) -> str:
    row = s.get(model, row_id)
    assert row is not None
    return row.status


def _build(sessions: sessionmaker[Session], store: Path) -> World:
    app = create_app(sessions=sessions, settings=Settings(rate_limit=0, case_store=store))
    red, blue = make_key(sessions, "red"), make_key(sessions, "blue")
    revoked = make_key(sessions, "red", label="old laptop")
    with session_scope(sessions) as session:
        keys.revoke(session, keys.key_id_of(revoked))
    with TestClient(app, headers=bearer(red), raise_server_exceptions=False) as c:
        study = c.post("/studies", json={**STUDY, "name": "red-secret-study"},
                       headers={"Idempotency-Key": "shared-key"})
        order = c.post("/evaluations", json=ORDER)
        comparison = c.post("/comparisons", json=COMPARISON)
        campaign = c.post("/campaigns", json=CAMPAIGN)
        regression = c.post("/regressions", json=REGRESSION)
        for r in (study, order, comparison, campaign, regression):
            assert r.status_code == 201, r.text
    study_id, order_id = study.json()["id"], order.json()["id"]
    comparison_id, campaign_id = comparison.json()["id"], campaign.json()["id"]
    regression_id = regression.json()["id"]

    def settled(s: Session) -> bool:
        orders = s.scalars(select(EvaluationOrder.status)).all()
        return (_status(s, Study, study_id) == _status(s, Campaign, campaign_id) == "completed"
                and all(status == "completed" for status in orders)
                and _status(s, Regression, regression_id) == "completed")

    _drive(sessions, settled)
    with session_scope(sessions) as s:
        # As if red's workers had kept their cases: the shared rows name red's files and hosts.
        for row in s.scalars(select(Evaluation)):
            assert row.requested_by == "red"
            result = dict(row.result or {})
            result.update(case_dir=f"/cases/red-secret-case-{row.id}",
                          worker_host="red-secret-host", log_tail="Case : red-secret-case")
            s.execute(update(Evaluation).where(Evaluation.id == row.id).values(
                result=result, log_tail="red-secret-log", worker_host="red-secret-host"))
        candidate, evaluation_id = s.execute(
            select(Candidate.id, CandidateEvaluation.evaluation_id)
            .join(CandidateEvaluation, CandidateEvaluation.candidate_id == Candidate.id)
            .where(Candidate.study_id == study_id, Candidate.status == "ok")
            .order_by(Candidate.id).limit(1)
        ).one()
        case = store / f"evaluation-{evaluation_id}"
        case.mkdir(parents=True)
        (case / "case.foam").write_text("")
        (case / "log.simpleFoam").write_text("red-secret-log\n")
        s.execute(update(Evaluation).where(Evaluation.id == evaluation_id).values(
            kept_case=f"evaluation-{evaluation_id}"))
        campaign_row = s.get(Campaign, campaign_id)
        comparison_row = s.get(Comparison, comparison_id)
        assert campaign_row is not None and comparison_row is not None
        hidden = {study_id, order_id, comparison_id, campaign_id, regression_id,
                  *campaign_row.study_ids, *comparison_row.order_ids,
                  *s.scalars(select(EvaluationOrder.id)), *s.scalars(select(Comparison.id))}
    return World(
        app=app,
        sessions=sessions,
        red=red,
        blue=blue,
        revoked=revoked,
        resources={"study_id": study_id, "order_id": order_id,
                   "comparison_id": comparison_id, "campaign_id": campaign_id,
                   "regression_id": regression_id,
                   "evaluation_id": str(evaluation_id), "candidate_id": str(candidate)},
        kept=evaluation_id,
        secrets=hidden | {"red-secret-study", "red-secret-campaign", "red-secret-case",
                          "red-secret-suite",
                          "red-secret-host", "red-secret-log"},
    )


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def world(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
          ) -> Iterator[World]:
    tmp = tmp_path_factory.mktemp("auth")
    if request.param == "sqlite":
        engine, sessions = open_database(f"sqlite:///{tmp / 'hullopt.db'}")
        yield _build(sessions, tmp / "cases")
        engine.dispose()
    else:
        with fresh_postgres() as url:
            engine, sessions = open_database(url)
            yield _build(sessions, tmp / "cases")
            engine.dispose()


# -- the routes ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Op:
    method: str
    path: str
    params: tuple[str, ...]
    dependant: Dependant | None
    mount: bool = False

    @property
    def owned(self) -> list[str]:
        return [p for p in self.params if p in OWNED_PARAMS]

    def url(self, values: dict[str, str]) -> str:
        plain = PLAIN_PARAMS.get(self.path, {})
        return re.sub(r"\{(\w+)\}", lambda m: {**values, **plain}[m.group(1)], self.path)


def operations(app: FastAPI) -> list[Op]:
    ops = []
    for route in iter_route_contexts(app.routes):
        path = route.path
        assert path is not None, route
        mount = isinstance(route.original_route, Mount)
        methods = sorted((route.methods or {"GET"}) - {"HEAD"})
        dependant = getattr(route, "dependant", None)
        for method in methods:
            params = tuple(re.findall(r"\{(\w+)\}", path))
            ops.append(Op(method, path, params, dependant, mount))
    return ops


def depends_on(dependant: Dependant, call: Callable[..., Any]) -> bool:
    return dependant.call is call or any(depends_on(d, call) for d in dependant.dependencies)


def protected(world: World) -> list[Op]:
    return [op for op in operations(world.app) if op.path not in PUBLIC and not op.mount]


def test_every_route_is_classified(world: World) -> None:
    ops = operations(world.app)
    assert len(ops) >= 40, ops  # the walk found the included routers' routes
    for op in ops:
        where = f"{op.method} {op.path}"
        if op.mount:
            assert op.path in PUBLIC_MOUNTS, f"{where}: a mount; public or not?"
            assert is_public(f"{op.path}/{PUBLIC_MOUNTS[op.path]}"), where
            continue
        if op.path in PUBLIC:
            assert is_public(op.path), where
            continue
        assert not is_public(op.path), f"{where} is public in the gate but not in PUBLIC here"
        assert op.dependant is not None, f"{where}: not a FastAPI route; classify it"
        # Whose rows it reads comes from the key, through get_owner, and nowhere else.
        assert depends_on(op.dependant, get_owner), f"{where} does not use OwnerDep"
        plain = [p for p in op.params if p not in OWNED_PARAMS]
        assert set(plain) == set(PLAIN_PARAMS.get(op.path, {})), (
            f"{where}: path parameters {plain} need values in PLAIN_PARAMS, or are a team's "
            "resource and belong in OWNED_PARAMS"
        )
        if not op.owned:
            assert (op.method, op.path) in UNOWNED, (
                f"{where}: names no team's resource; add it to UNOWNED if it reads only the "
                "caller's rows or published data"
            )


def test_public_routes_answer_without_a_key(world: World) -> None:
    with world.client(None) as c:
        for op in operations(world.app):
            if op.path in PUBLIC or op.mount:
                url = f"{op.path}/{PUBLIC_MOUNTS[op.path]}" if op.mount else op.path
                r = c.request(op.method, url, follow_redirects=False)
                assert r.status_code < 400, (op, r.status_code, r.text[:200])


def _assert_401(r: httpx.Response, invalid: bool, where: str) -> None:
    assert r.status_code == 401, (where, r.status_code, r.text)
    challenge = r.headers.get("www-authenticate", "")
    assert challenge.startswith("Bearer"), (where, r.headers)
    assert ('error="invalid_token"' in challenge) == invalid, (where, challenge)
    assert "API key" in r.json()["detail"]


def test_every_protected_route_refuses_without_a_valid_key(world: World) -> None:
    unknown = f"hk_{uuid.uuid4().hex[:16]}_{'A' * 43}"
    wrong_secret = world.red[:-4] + ("AAAA" if not world.red.endswith("AAAA") else "BBBB")
    tries: list[tuple[dict[str, str], bool]] = [
        ({}, False),
        ({"Authorization": "Basic cmVkOnJlZA=="}, True),
        ({"Authorization": "Bearer"}, True),
        ({"Authorization": "Bearer not-a-key"}, True),
        (bearer(unknown), True),
        (bearer(wrong_secret), True),
        (bearer(world.revoked), True),
    ]
    with world.client(None) as c:
        for op in protected(world):
            for headers, invalid in tries:
                # A body that would be refused anyway: the key is looked at first.
                r = c.request(op.method, op.url(world.resources), headers=headers, content=b"{")
                _assert_401(r, invalid, f"{op.method} {op.path} {headers}")


def test_another_teams_resource_is_404_like_a_missing_one(world: World) -> None:
    values = world.resources
    checked = 0
    with world.client(world.blue) as blue, world.client(world.red) as red:
        for op in protected(world):
            if not op.owned:
                continue
            where = f"{op.method} {op.path}"
            theirs = blue.request(op.method, op.url(values))
            fake = {**values, **{p: _fake(p) for p in op.owned}}
            missing = blue.request(op.method, op.url(fake))
            assert theirs.status_code == missing.status_code == 404, (where, theirs.text)
            expected = missing.json()["detail"]
            for p in op.owned:
                expected = expected.replace(fake[p], values[p])
            assert theirs.json()["detail"] == expected, where
            # Red gets past the owner check: an answer, or a 404 about something else.
            mine = red.request(op.method, op.url(values))
            assert mine.status_code != 401, (where, mine.text)
            if mine.status_code == 404:
                assert mine.json()["detail"] != theirs.json()["detail"], (where, mine.text)
            checked += 1
    assert checked >= 26, checked  # every id route of studies, orders, comparisons, campaigns


def _fake(param: str) -> str:
    # Ids that were never made: hex for row ids, a large integer for integer ids.
    return str(2**31 - 7) if param in ("evaluation_id", "candidate_id") else uuid.uuid4().hex


def test_blue_never_reads_reds_ids_names_or_files(world: World) -> None:
    seen: list[tuple[str, httpx.Response]] = []
    created: dict[str, Any] = {}
    with world.client(world.blue) as blue:
        # What blue creates with red's very inputs, red's idempotency key included.
        for path, body in CREATES.items():
            key = {"Idempotency-Key": "shared-key"} if path == "/studies" else {}
            r = blue.post(path, json=body, headers=key)
            assert r.status_code == 201, (path, r.text)
            assert "idempotent-replayed" not in r.headers, path
            seen.append((f"POST {path}", r))
            created[path] = r.json()
        order = created["/evaluations"]
        # The cache answers blue at once, with red's numbers and nothing else of red's.
        assert order["status"] == "completed" and all(p["cached"] for p in order["points"])
        for point in order["points"]:
            result = point["result"]
            assert result["drag"] > 0
            assert result["case_dir"] is None and result["worker_host"] is None
            assert result["log_tail"] is None
        study_id = created["/studies"]["id"]
        _drive(world.sessions, lambda s: _status(s, Study, study_id) == "completed")
        # Blue's study (same seed) was answered by red's evaluations, the kept one included.
        shared = blue.get(f"/studies/{study_id}/evaluations/{world.kept}")
        assert shared.status_code == 200, shared.text
        detail = shared.json()
        assert detail["case_kept"] is False and "case" not in detail["links"]
        assert detail["worker_host"] is None and detail["result"]["case_dir"] is None
        assert detail["result"]["drag"] > 0
        case = blue.get(f"/studies/{study_id}/evaluations/{world.kept}/case.tar.gz")
        assert case.status_code == 404 and "no kept case" in case.json()["detail"]
        # An evaluation of red's that blue's study never used is not reachable through it.
        assert blue.get(f"/studies/{study_id}/evaluations/{2**31 - 1}").status_code == 404
        # Past the largest id a column holds is a bad value, not a database error.
        assert blue.get(f"/studies/{study_id}/evaluations/{2**31}").status_code == 422

        comparison, campaign = created["/comparisons"]["id"], created["/campaigns"]["id"]
        urls = [
            "/studies", "/campaigns", "/tables/studies.csv", f"/studies/{study_id}",
            f"/studies/{study_id}/candidates?limit=200", f"/studies/{study_id}/generations",
            f"/studies/{study_id}/best", f"/studies/{study_id}/events",
            f"/studies/{study_id}/report.html", f"/studies/{study_id}/tables/candidates.json",
            f"/studies/{study_id}/evaluations/{world.kept}/result.json",
            f"/evaluations/{order['id']}", f"/comparisons/{comparison}",
            f"/comparisons/{comparison}/matrix.csv", f"/campaigns/{campaign}",
        ]
        for url in urls:
            r = blue.get(url)
            assert r.status_code == 200, (url, r.text)
            seen.append((f"GET {url}", r))
        seen.append(("detail", shared))
        listed = blue.get("/studies").json()
        ids = {s["id"] for s in listed["items"]}
        assert world.resources["study_id"] not in ids and study_id in ids
        assert blue.get("/campaigns").json()["total"] == 1
    for where, r in seen:
        for secret in world.secrets:
            assert secret not in r.text, (where, secret)


def test_red_reads_its_own_runs(world: World) -> None:
    study, kept = world.resources["study_id"], world.kept
    with world.client(world.red) as red:
        detail = red.get(f"/studies/{study}/evaluations/{kept}").json()
        assert detail["case_kept"] is True and detail["worker_host"] == "red-secret-host"
        case = red.get(f"/studies/{study}/evaluations/{kept}/case.tar.gz")
        assert case.status_code == 200 and case.headers["content-type"] == "application/gzip"
        order = red.get(f"/evaluations/{world.resources['order_id']}").json()
    assert all("red-secret-case" in p["result"]["case_dir"] for p in order["points"])


def test_openapi_declares_the_key_on_every_protected_operation(world: World) -> None:
    with world.client(None) as c:
        spec = c.get("/openapi.json").json()
    assert spec["components"]["securitySchemes"]["apiKey"]["scheme"] == "bearer"
    for path, operations_ in spec["paths"].items():
        for method, operation in operations_.items():
            if path in PUBLIC:
                assert "security" not in operation, (method, path)
                continue
            assert operation.get("security") == [{"apiKey": []}], (method, path)
            assert {"401", "429"} <= set(operation["responses"]), (method, path)


def test_open_mode_needs_no_key_and_is_team_local(tmp_path: Path) -> None:
    engine, sessions = open_database(f"sqlite:///{tmp_path / 'open.db'}")
    try:
        app = create_app(sessions=sessions, settings=Settings(auth="open"))
        with TestClient(app, raise_server_exceptions=False) as c:
            r = c.post("/studies", json=STUDY)
            assert r.status_code == 201, r.text
            # A key sent anyway changes nothing: open mode has one team.
            other = c.get("/studies", headers={"Authorization": "Bearer nonsense"})
            assert other.status_code == 200 and other.json()["total"] == 1
        with session_scope(sessions) as s:
            assert s.scalars(select(Study.owner)).all() == ["local"]
        # Switching the same database to keys: the team "local" keeps its rows.
        token = make_key(sessions, "local")
        keyed = create_app(sessions=sessions, settings=Settings(auth="keys"))
        with TestClient(keyed, raise_server_exceptions=False) as c:
            assert c.get("/studies").status_code == 401
            assert c.get("/studies", headers=bearer(token)).json()["total"] == 1
    finally:
        engine.dispose()

"""/regressions: a regression suite run by the service against its baseline."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Query, Response
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError

from api import limits
from api.deps import OwnerDep, SessionDep, SettingsDep
from api.idempotency import IdempotencyDep
from api.owned import owned
from api.paging import Offset, page
from api.schemas.common import ErrorOut
from api.schemas.regressions import RegressionOut, RegressionPage, RegressionRequest
from api.schemas.studies import StudyRequest
from services.regress.served import RegressionSpec, create_regression, regression_view
from shared.db.models import Regression
from shared.settings import Settings

router = APIRouter(prefix="/regressions", tags=["regressions"])

OwnedRegression = Annotated[
    Regression,
    Depends(owned(Regression, "regression run", "regression_id", described="regression run")),
]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorOut, "description": "no such regression run"}
}
NOT_READY: dict[int | str, dict[str, Any]] = {
    409: {"model": ErrorOut, "description": "the run has not finished"}
}


def _check_limits(spec: RegressionSpec, settings: Settings) -> int:
    """The worker limits on every case, as if each were posted on its own; the number of
    studies the run adds."""
    errors: list[Any] = []
    studies = 0
    selected = {c.name for c in spec.cases()}
    for i, case in enumerate(spec.suite.case):
        if case.name not in selected:
            continue
        loc = ("body", "suite", "case", i)
        if case.kind == "study":
            studies += 1
            try:  # as strictly as POST /studies takes a study
                study = StudyRequest.model_validate(case.study)
            except ValidationError as exc:
                errors += [{**e, "loc": (*loc, "study", *e["loc"])} for e in exc.errors()]
                continue
            errors += limits.search_errors(study, settings, (*loc, "study"))
        elif case.kind == "evaluation":
            points = [r.operating_point for r in case.requests()]
            errors += limits.sweep_errors(points, settings, (*loc, "angles"))
    if errors:
        raise RequestValidationError(errors)
    return studies


@router.post(
    "",
    status_code=201,
    response_model=RegressionOut,
    summary="Run a regression suite against its baseline",
    description="The suite is the suite file's content as JSON, the baseline the baseline "
    "file's `values`. Its evaluations and studies run on this server's workers through the "
    "evaluation cache; poll the Location until `status` is completed, then read `passed`, "
    "`junit.xml` and `summary.md`. An Idempotency-Key makes a retry safe.",
    responses={201: {"headers": {"Location": {"schema": {"type": "string"}}}}},
)
def post_regression(
    spec: RegressionRequest,
    session: SessionDep,
    owner: OwnerDep,
    idem: IdempotencyDep,
    settings: SettingsDep,
) -> Any:
    def make() -> tuple[dict[str, Any], str]:
        studies = _check_limits(spec, settings)
        budget = limits.WorkBudget(session, owner, settings)
        if studies:
            limits.check_running_studies(session, owner, settings, adding=studies)
        row = create_regression(session, spec, owner)
        budget.check()
        body = RegressionOut.model_validate(regression_view(session, row)).model_dump(mode="json")
        return body, f"/regressions/{row.id}"

    return idem.once(session, 201, make)


@router.get("", response_model=RegressionPage, summary="List regression runs, newest first")
def list_regressions(
    session: SessionDep,
    owner: OwnerDep,
    limit: Annotated[int, Query(ge=1, le=200)] = 20,
    offset: Offset = 0,
) -> Any:
    where = [Regression.owner == owner]
    return page(session, Regression, where, limit, offset, lambda r: regression_view(session, r))


@router.get("/{regression_id}", response_model=RegressionOut, responses=NOT_FOUND)
def get_regression(row: OwnedRegression, session: SessionDep) -> Any:
    return regression_view(session, row)


def _document(row: Regression, key: str) -> str:
    if row.result is None:
        raise HTTPException(status_code=409, detail=f"the regression run is {row.status}")
    return str(row.result[key])


@router.get(
    "/{regression_id}/junit.xml",
    response_class=Response,
    responses={200: {"content": {"application/xml": {}}}, **NOT_FOUND, **NOT_READY},
    summary="The run as JUnit XML: one testcase per case, a failure per quantity out of bounds",
)
def get_junit(row: OwnedRegression) -> Any:
    text = _document(row, "junit_xml")
    return Response(text, media_type="application/xml")


@router.get(
    "/{regression_id}/summary.md",
    response_class=Response,
    responses={200: {"content": {"text/markdown": {}}}, **NOT_FOUND, **NOT_READY},
    summary="The run as Markdown: per case, quantity, baseline, value, change and tolerance",
)
def get_summary(row: OwnedRegression) -> Any:
    text = _document(row, "markdown")
    return Response(text, media_type="text/markdown; charset=utf-8")

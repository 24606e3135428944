"""/comparisons: designs × operating points at one fidelity, or one of the paper's tables."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends
from fastapi.responses import Response

from api import limits
from api.deps import OwnerDep, SessionDep, SettingsDep
from api.idempotency import IdempotencyDep
from api.owned import owned
from api.schemas.common import ErrorOut
from api.schemas.comparisons import ComparisonOut, ComparisonRequest
from services.comparisons import comparison_view, create_comparison, matrix_of
from services.csv_text import dict_rows_csv
from shared.db.models import Comparison

router = APIRouter(prefix="/comparisons", tags=["comparisons"])

OwnedComparison = Annotated[
    Comparison, Depends(owned(Comparison, "comparison", "comparison_id"))
]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorOut, "description": "no such comparison"}
}
CSV: dict[int | str, dict[str, Any]] = {200: {"content": {"text/csv": {}}}, **NOT_FOUND}


@router.post(
    "",
    status_code=201,
    response_model=ComparisonOut,
    summary="Evaluate designs at operating points (or the paper's Table 4, 7 or 8)",
    description='One request for a whole sweep: `{"table": "7", "fidelity": ...}` is '
    "Table 7's designs at its six angles; or give designs (Table 1 names or hulls), speeds "
    "and angles. Cells already in the cache are answered at once. Poll the Location.",
    responses={201: {"headers": {"Location": {"schema": {"type": "string"}}}}},
)
def post_comparison(
    spec: ComparisonRequest,
    session: SessionDep,
    owner: OwnerDep,
    idem: IdempotencyDep,
    settings: SettingsDep,
) -> Any:
    def make() -> tuple[dict[str, Any], str]:
        limits.check_comparison(spec, settings)
        budget = limits.WorkBudget(session, owner, settings)
        row = create_comparison(session, spec, owner)
        budget.check()
        body = ComparisonOut.model_validate(comparison_view(session, row)).model_dump(mode="json")
        return body, f"/comparisons/{row.id}"

    return idem.once(session, 201, make)


@router.get("/{comparison_id}", response_model=ComparisonOut, responses=NOT_FOUND)
def get_comparison(row: OwnedComparison, session: SessionDep) -> Any:
    return comparison_view(session, row)


@router.get(
    "/{comparison_id}/matrix.csv",
    response_class=Response,
    responses=CSV,
    summary="The matrix as CSV: one row per (point, design), one column per quantity",
)
def get_comparison_csv(row: OwnedComparison, session: SessionDep) -> Any:
    matrix = matrix_of(session, row)
    return Response(matrix.to_csv(matrix.default_quantities()), media_type="text/csv")


@router.get(
    "/{comparison_id}/rows.csv",
    response_class=Response,
    responses=CSV,
    summary="A paper table's rows (ours, paper's, difference) as CSV",
)
def get_rows_csv(row: OwnedComparison, session: SessionDep) -> Any:
    view = comparison_view(session, row)
    rows = view["rows"] or []
    fields = [
        "table",
        "design",
        "condition",
        "quantity",
        "ours",
        "paper",
        "difference",
        "relative",
        "note",
    ]
    return Response(dict_rows_csv(rows, fields), media_type="text/csv")

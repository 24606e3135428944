"""Hulls as files (offset table CSV, STL, STEP): a study's best design and candidates, Table 1's
designs, an evaluation order's hull."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, HTTPException, Path, Request, Response

from api.deps import SessionDep, get_owner
from api.routers.evaluations import OwnedOrder
from api.routers.exports.common import (
    DesignName,
    HullFormat,
    content,
    hull_response,
)
from api.routers.studies import OwnedStudy
from api.schemas.common import MAX_ROW_ID
from api.schemas.exports import DesignOut
from services import study_views
from services.studies import problem_of
from shared.designs import TABLE_1
from shared.evaluation import HullSpec

router = APIRouter(tags=["exports"])


# -- hulls ------------------------------------------------------------------------------------


@router.get(
    "/studies/{study_id}/best/hull.{fmt}",
    response_class=Response,
    responses=content("csv", "stl", "step"),
    summary="The best design's hull: offset table (CSV, m), STL or STEP (mm)",
)
def best_hull(request: Request, study: OwnedStudy, fmt: HullFormat) -> Response:
    if study.best_vector is None:
        raise HTTPException(status_code=404, detail=f"study {study.id!r} has no best design yet")
    params = problem_of(study).hull_parameters(study.best_vector)
    spec = HullSpec.from_parameters(params, name="best")
    return hull_response(request, spec, f"best of {study.id}", fmt, f"study-{study.id}-best")


@router.get(
    "/studies/{study_id}/candidates/{candidate_id}/hull.{fmt}",
    response_class=Response,
    responses=content("csv", "stl", "step"),
    summary="A candidate's hull: offset table (CSV, m), STL or STEP (mm)",
)
def candidate_hull(
    request: Request,
    study: OwnedStudy,
    candidate_id: Annotated[int, Path(ge=1, le=MAX_ROW_ID)],
    fmt: HullFormat,
    session: SessionDep,
    ) -> Response:
    candidate = study_views.study_candidate(session, study, candidate_id)
    if candidate is None or not candidate.parameters:
        raise HTTPException(status_code=404, detail=f"no candidate {candidate_id} with a hull")
    spec = HullSpec(parameters=dict(candidate.parameters), name=f"candidate {candidate_id}")
    return hull_response(
        request, spec, f"candidate {candidate_id}", fmt, f"study-{study.id}-c{candidate_id}"
    )


# Table 1's designs are published data: no team's rows, but a key all the same.
@router.get(
    "/designs",
    response_model=list[DesignOut],
    summary="Table 1's designs",
    dependencies=[Depends(get_owner)],
)
def list_designs() -> list[DesignOut]:
    return [
        DesignOut(
            name=d.name,
            parameters=d.params.to_dict(),
            volume=d.hull().volume,
            links={f: f"/designs/{d.name}/hull.{f}" for f in ("csv", "stl", "step")},
        )
        for d in TABLE_1.values()
    ]


@router.get(
    "/designs/{name}/hull.{fmt}",
    response_class=Response,
    responses=content("csv", "stl", "step"),
    summary="A Table 1 design's hull: offset table (CSV, m), STL or STEP (mm)",
    dependencies=[Depends(get_owner)],
)
def design_hull(request: Request, name: DesignName, fmt: HullFormat) -> Response:
    design = TABLE_1[name]
    spec = HullSpec.from_parameters(design.params, name=design.name)
    return hull_response(request, spec, design.name, fmt, f"design-{design.name}")


@router.get(
    "/evaluations/{order_id}/hull.{fmt}",
    response_class=Response,
    responses=content("csv", "stl", "step"),
    summary="An evaluation order's hull: offset table (CSV, m), STL or STEP (mm)",
)
def order_hull(request: Request, order: OwnedOrder, fmt: HullFormat) -> Response:
    try:
        spec = HullSpec.model_validate(order.hull)
    except ValueError as exc:  # stored before the checks on the way in were tightened
        raise HTTPException(status_code=422, detail=f"hull: {exc}") from None
    return hull_response(request, spec, order.design or f"order {order.id}", fmt,
                         f"evaluation-{order.id}")

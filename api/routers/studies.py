"""/studies: create, list, read, cancel, resume; generations, candidates and the best design."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Query, Request
from sqlalchemy import select, update
from sqlalchemy.orm import selectinload

from api import limits
from api.deps import OwnerDep, SessionDep, SettingsDep
from api.idempotency import IdempotencyDep
from api.owned import owned
from api.paging import Offset, page
from api.schemas.common import MAX_ROW_ID, ErrorOut
from api.schemas.studies import (
    BestDesignOut,
    CandidatePage,
    GenerationPage,
    StudyOut,
    StudyPage,
    StudyRequest,
)
from api.views import candidate_out, generation_out, link_out, study_out, study_path
from services.results import design_summary
from services.studies import best_candidate, create_study, problem_of
from shared.db.models import Candidate, CandidateEvaluation, Generation, Study, StudyStatus, utcnow

router = APIRouter(prefix="/studies", tags=["studies"])

NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorOut, "description": "no such study"}
}
CONFLICT: dict[int | str, dict[str, Any]] = {
    409: {"model": ErrorOut, "description": "not possible in the study's state"}
}
MAX_PAGE = 200

OwnedStudy = Annotated[Study, Depends(owned(Study, "study", "study_id"))]
Limit = Annotated[int, Query(ge=1, le=MAX_PAGE, description="items per page")]


@router.post(
    "",
    status_code=201,
    response_model=StudyOut,
    summary="Start a study",
    description="Validated fully before it is accepted; everything not given is defaulted "
    "from the paper. Answers 201 with Location. An Idempotency-Key makes a retry safe.",
    responses={201: {"headers": {"Location": {"schema": {"type": "string"}}}}},
)
def post_study(
    spec: StudyRequest,
    session: SessionDep,
    owner: OwnerDep,
    idem: IdempotencyDep,
    settings: SettingsDep,
) -> Any:
    def make() -> tuple[dict[str, Any], str]:
        limits.check_study(spec, settings)
        budget = limits.WorkBudget(session, owner, settings)
        limits.check_running_studies(session, owner, settings)
        study = create_study(session, spec, owner=owner)
        budget.check()
        body = study_out(session, study).model_dump(mode="json")
        return body, study_path(study.id)

    return idem.once(session, 201, make)


@router.post(
    "/validate",
    response_model=dict[str, Any],
    summary="Check a study's settings as POST /studies does, creating nothing",
    description="200 with the settings every default filled in, or the 422 POST /studies "
    "would give (the dashboard's form validates through it).",
)
def validate_study(spec: StudyRequest, owner: OwnerDep, settings: SettingsDep) -> dict[str, Any]:
    limits.check_study(spec, settings)
    return spec.resolved()


@router.get("", response_model=StudyPage, summary="List studies, newest first")
def list_studies(
    request: Request,
    session: SessionDep,
    owner: OwnerDep,
    limit: Limit = 20,
    offset: Offset = 0,
    status: Annotated[StudyStatus | None, Query(description="only studies in this state")] = None,
) -> StudyPage:
    where = [Study.owner == owner]
    if status is not None:
        where.append(Study.status == status)
    found = page(session, Study, where, limit, offset, lambda s: study_out(session, s))
    next_url = None
    if offset + len(found["items"]) < found["total"]:
        params = f"limit={limit}&offset={offset + limit}" + (f"&status={status}" if status else "")
        next_url = f"/studies?{params}"
    return StudyPage(**found, next=next_url)


@router.get("/{study_id}", response_model=StudyOut, responses=NOT_FOUND, summary="One study")
def get_study(study: OwnedStudy, session: SessionDep) -> StudyOut:
    return study_out(session, study)


@router.get(
    "/{study_id}/generations",
    response_model=GenerationPage,
    responses=NOT_FOUND,
    summary="Committed generations, oldest first; poll with ?after=<last index seen>",
)
def list_generations(
    study: OwnedStudy,
    session: SessionDep,
    after: Annotated[int, Query(ge=-1, le=10**6, description="only generations after it")] = -1,
    limit: Limit = 100,
) -> GenerationPage:
    problem = problem_of(study)
    rows = session.scalars(
        select(Generation)
        .where(Generation.study_id == study.id, Generation.index > after)
        .order_by(Generation.index)
        .limit(limit)
    ).all()
    items = [generation_out(problem, g) for g in rows]
    return GenerationPage(items=items, next_after=items[-1].index if items else None)


@router.get(
    "/{study_id}/candidates",
    response_model=CandidatePage,
    responses=NOT_FOUND,
    summary="Candidates of committed generations in order; poll with ?after=<last id seen>",
)
def list_candidates(
    study: OwnedStudy,
    session: SessionDep,
    after: Annotated[
        int, Query(ge=0, le=MAX_ROW_ID, description="only candidates after this id")
    ] = 0,
    generation: Annotated[int | None, Query(ge=0, le=10**6)] = None,
    limit: Limit = 100,
) -> CandidatePage:
    # Candidates of the generation in progress may still be replaced (a resumed generation
    # starts its candidates afresh); committed ones never change, so the cursor is stable.
    where = [
        Candidate.study_id == study.id,
        Candidate.generation_index < study.generations_done,
        Candidate.id > after,
    ]
    if generation is not None:
        where.append(Candidate.generation_index == generation)
    rows = session.scalars(
        select(Candidate)
        .where(*where)
        .options(selectinload(Candidate.links).selectinload(CandidateEvaluation.evaluation))
        .order_by(Candidate.id)
        .limit(limit)
    ).all()
    items = [candidate_out(c) for c in rows]
    return CandidatePage(items=items, next_after=items[-1].id if items else None)


@router.get(
    "/{study_id}/best",
    response_model=BestDesignOut,
    responses=NOT_FOUND,
    summary="The best design so far (404 until one feasible design has a result)",
)
def get_best(study: OwnedStudy, session: SessionDep) -> BestDesignOut:
    if study.best_vector is None or study.best_fitness is None:
        raise HTTPException(status_code=404, detail=f"study {study.id!r} has no best design yet")
    problem = problem_of(study)
    summary = design_summary(problem, study.best_vector, study.best_fitness)
    candidate = best_candidate(session, study)
    evaluations = []
    if candidate is not None:
        links = sorted(candidate.links, key=lambda link: link.evaluation.speed)
        evaluations = [link_out(link) for link in links]
    return BestDesignOut(
        study=study.id,
        fitness=study.best_fitness,
        objective=candidate.objective if candidate is not None else None,
        objective_name=problem.objective,
        parameters=summary["parameters"],
        duct_angle=summary.get("duct_angle"),
        length=summary["length"],
        volume=summary["volume"],
        surface=summary["surface"],
        fineness_ratio=summary["fineness_ratio"],
        generation=candidate.generation_index if candidate is not None else None,
        candidate=candidate.id if candidate is not None else None,
        evaluations=evaluations,
    )


@router.post(
    "/{study_id}/cancel",
    response_model=StudyOut,
    responses={**NOT_FOUND, **CONFLICT},
    summary="Cancel: a queued study at once, a running one at its next result",
)
def cancel_study(study: OwnedStudy, session: SessionDep, idem: IdempotencyDep) -> Any:
    def make() -> tuple[dict[str, Any], None]:
        if study.status in (StudyStatus.COMPLETED, StudyStatus.FAILED):
            raise HTTPException(status_code=409, detail=f"study {study.id!r} is {study.status}")
        if study.status != StudyStatus.CANCELLED:
            study.cancel_requested = True
            # Nobody drives a queued study yet: it ends here. A running one is stopped by the
            # scheduler that holds it (it sees the flag when it renews its lease).
            session.execute(
                update(Study)
                .where(
                    Study.id == study.id,
                    Study.status == StudyStatus.QUEUED,
                    Study.lease_owner.is_(None),
                )
                .values(status=StudyStatus.CANCELLED, finished_at=utcnow())
            )
            session.flush()
            session.refresh(study)
        body = study_out(session, study).model_dump(mode="json")
        return body, None

    return idem.once(session, 200, make)


@router.post(
    "/{study_id}/resume",
    response_model=StudyOut,
    responses={**NOT_FOUND, **CONFLICT},
    summary="Resume a cancelled or failed study from its last committed generation",
)
def resume_study(
    study: OwnedStudy,
    session: SessionDep,
    owner: OwnerDep,
    idem: IdempotencyDep,
    settings: SettingsDep,
) -> Any:
    def make() -> tuple[dict[str, Any], None]:
        if study.status == StudyStatus.COMPLETED:
            raise HTTPException(status_code=409, detail=f"study {study.id!r} is completed")
        resumable = study.status in (StudyStatus.CANCELLED, StudyStatus.FAILED)
        budget = limits.WorkBudget(session, owner, settings) if resumable else None
        if resumable:
            limits.check_running_studies(session, owner, settings)
        if resumable or study.cancel_requested:
            study.status = StudyStatus.QUEUED if resumable else study.status
            study.cancel_requested = False
            study.error = None
            study.finished_at = None
        session.flush()
        if budget is not None:
            budget.check()
        body = study_out(session, study).model_dump(mode="json")
        return body, None

    return idem.once(session, 200, make)

"""/campaigns: P1 at several speeds, the drag matrix and the robust design (Tables 4-5)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Query

from api import limits
from api.deps import OwnerDep, SessionDep, SettingsDep
from api.idempotency import IdempotencyDep
from api.owned import owned
from api.paging import Offset, page
from api.schemas.common import ErrorOut
from api.schemas.comparisons import CampaignOut, CampaignPage, CampaignRequest
from services.campaigns import campaign_view, create_campaign
from shared.db.models import CAMPAIGN_ACTIVE, Campaign

router = APIRouter(prefix="/campaigns", tags=["campaigns"])

OwnedCampaign = Annotated[Campaign, Depends(owned(Campaign, "campaign", "campaign_id"))]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorOut, "description": "no such campaign"}
}


@router.post(
    "",
    status_code=201,
    response_model=CampaignOut,
    summary="Start a speed campaign",
    description="One P1 study per speed, run side by side; then every optimum at every speed, "
    "the excess-drag matrix and the min-max robust design over all speeds and the sub-range.",
    responses={201: {"headers": {"Location": {"schema": {"type": "string"}}}}},
)
def post_campaign(
    spec: CampaignRequest,
    session: SessionDep,
    owner: OwnerDep,
    idem: IdempotencyDep,
    settings: SettingsDep,
) -> Any:
    def make() -> tuple[dict[str, Any], str]:
        limits.check_campaign(spec, settings)
        budget = limits.WorkBudget(session, owner, settings)
        limits.check_running_studies(session, owner, settings, adding=len(spec.speeds))
        row = create_campaign(session, spec, owner)
        budget.check()
        body = CampaignOut.model_validate(campaign_view(session, row)).model_dump(mode="json")
        return body, f"/campaigns/{row.id}"

    return idem.once(session, 201, make)


@router.get("", response_model=CampaignPage, summary="List campaigns, newest first")
def list_campaigns(
    session: SessionDep,
    owner: OwnerDep,
    limit: Annotated[int, Query(ge=1, le=200)] = 20,
    offset: Offset = 0,
) -> Any:
    where = [Campaign.owner == owner]
    return page(session, Campaign, where, limit, offset, lambda r: campaign_view(session, r))


@router.get("/{campaign_id}", response_model=CampaignOut, responses=NOT_FOUND)
def get_campaign(row: OwnedCampaign, session: SessionDep) -> Any:
    return campaign_view(session, row)


@router.post(
    "/{campaign_id}/cancel",
    response_model=CampaignOut,
    responses={**NOT_FOUND, 409: {"model": ErrorOut, "description": "already finished"}},
    summary="Cancel the campaign and every study of it still running",
)
def cancel_campaign(row: OwnedCampaign, session: SessionDep) -> Any:
    if row.status not in CAMPAIGN_ACTIVE:
        raise HTTPException(status_code=409, detail=f"campaign is {row.status}")
    row.cancel_requested = True
    session.commit()
    return campaign_view(session, row)

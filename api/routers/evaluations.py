"""/evaluations: one hull at given operating points, through the evaluation cache."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends
from sqlalchemy.orm import selectinload

from api import limits
from api.deps import OwnerDep, SessionDep, SettingsDep
from api.idempotency import IdempotencyDep
from api.owned import owned
from api.schemas.common import ErrorOut
from api.schemas.evaluations import EvaluationOrderIn, EvaluationOrderOut
from api.views import order_out
from services.evaluation_orders import create_order
from shared.db.models import EvaluationOrder, EvaluationOrderPoint

router = APIRouter(prefix="/evaluations", tags=["evaluations"])

#: An evaluation order with its points' evaluations loaded (what order_out reads).
OwnedOrder = Annotated[
    EvaluationOrder,
    Depends(owned(
        EvaluationOrder, "evaluation", "order_id",
        options=[selectinload(EvaluationOrder.points).selectinload(EvaluationOrderPoint.evaluation)],
        described="evaluation order",
    )),
]


@router.post(
    "",
    status_code=201,
    response_model=EvaluationOrderOut,
    summary="Evaluate one hull at given operating points",
    description="Points already in the cache are answered at once (status completed when all "
    "are); the rest are run by a scheduler; poll the Location. An Idempotency-Key makes a "
    "retry safe.",
    responses={201: {"headers": {"Location": {"schema": {"type": "string"}}}}},
)
def post_evaluation(
    order_in: EvaluationOrderIn,
    session: SessionDep,
    owner: OwnerDep,
    idem: IdempotencyDep,
    settings: SettingsDep,
) -> Any:
    def make() -> tuple[dict[str, Any], str]:
        limits.check_evaluation(order_in.operating_points, order_in.hull.offsets, settings)
        budget = limits.WorkBudget(session, owner, settings)
        order = create_order(
            session,
            order_in.hull.spec(),
            order_in.operating_points,
            order_in.fidelity,
            duct_angle=order_in.duct_angle,
            design=order_in.hull.design,
            owner=owner,
        )
        budget.check()
        return order_out(order).model_dump(mode="json"), f"/evaluations/{order.id}"

    return idem.once(session, 201, make)


@router.get(
    "/{order_id}",
    response_model=EvaluationOrderOut,
    responses={404: {"model": ErrorOut, "description": "no such evaluation"}},
    summary="An evaluation order and the results that have arrived",
)
def get_evaluation(order: OwnedOrder) -> EvaluationOrderOut:
    return order_out(order)

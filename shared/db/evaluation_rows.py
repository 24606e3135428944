"""Reading and writing evaluation rows: the part of the cache both sides of the seam need.

The coordinator (services/cache.py) creates rows and reads results; a Celery worker, which gets
only an evaluation id, claims the row, keeps a heartbeat on it while it runs and writes the
result. Results are written once: every write is conditional on the row not being settled.

Claims: a worker claims a row for one delivery of its task message (the Celery task id). The
same delivery redelivered (its worker died; the broker handed the message out again) may take
the row over at once; a different message for the same row (a coordinator that re-sent it)
only once the holder's heartbeat has gone stale, so two live workers never run one evaluation.
"""

from __future__ import annotations

import datetime as dt
from typing import Literal

from sqlalchemy import case, or_, select, update
from sqlalchemy.orm import Session

from shared.case_store import relative_case
from shared.db.models import EVALUATION_SETTLED, Evaluation, EvaluationStatus, utcnow
from shared.evaluation import EvaluationRequest, EvaluationResult
from shared.settings import get_settings

#: (re-exported for the cache's users: the set itself is the models')
SETTLED = EVALUATION_SETTLED

Claim = Literal["claimed", "settled", "busy", "missing"]


def request_of(row: Evaluation) -> EvaluationRequest:
    return EvaluationRequest.model_validate(row.request)


def result_of(row: Evaluation) -> EvaluationResult | None:
    if row.status not in SETTLED or row.result is None:
        return None
    # Checked again on the way out: rows stored before the check existed may hold a runaway.
    result = EvaluationResult.model_validate(row.result).checked()
    if result.separated is None and result.pressure is not None and row.request is not None:
        # a wedge row stored before results judged separation: judged from its own C_f, as
        # the worker judges a fresh one (3-D rows of that age hold no shear; their case
        # version was bumped instead, shared/fidelity.py)
        result = result.with_separation_from_distribution(request_of(row).hull.build().length)
    return result


def store(session: Session, evaluation_id: int, result: EvaluationResult) -> bool:
    """Write a result once. Returns True if this call settled the row."""
    prop = result.propulsion
    values = {
        "status": result.status,
        "drag": result.drag,
        "friction_drag": result.friction_drag,
        "pressure_drag": result.pressure_drag,
        "cdv": result.cdv,
        "cfv": result.cfv,
        "cvv": result.cvv,
        "lift": result.lift,
        "delivered_power": prop.delivered_power if prop else None,
        "result": result.model_dump(mode="json"),
        "iterations": result.iterations,
        "wall_time": result.wall_time,
        "worker_host": result.worker_host,
        "log_tail": result.log_tail,
        "error": result.reason if not result.ok else None,
        "kept_case": relative_case(get_settings().case_store, result.case_dir),
        "finished_at": utcnow(),
    }
    outcome = session.execute(
        update(Evaluation)
        .where(Evaluation.id == evaluation_id, Evaluation.status.not_in(SETTLED))
        .values(**values)
    )
    return bool(getattr(outcome, "rowcount", 0))


def claim_delivery(
    session: Session, evaluation_id: int, delivery: str, stale_after: float
) -> Claim:
    """Take the row for one task delivery (see the module docstring)."""
    now = utcnow()
    stale = now - dt.timedelta(seconds=stale_after)
    outcome = session.execute(
        update(Evaluation)
        .where(
            Evaluation.id == evaluation_id,
            Evaluation.status.not_in(SETTLED),
            or_(
                Evaluation.status == EvaluationStatus.PENDING,
                Evaluation.claimed_by.is_(None),
                Evaluation.claimed_by == delivery,
                Evaluation.heartbeat_at.is_(None),
                Evaluation.heartbeat_at < stale,
            ),
        )
        .values(
            status=EvaluationStatus.RUNNING,
            claimed_by=delivery,
            attempts=Evaluation.attempts + 1,
            # Taking over a running row means the worker that ran it is gone.
            lost_workers=Evaluation.lost_workers
            + case((Evaluation.status == EvaluationStatus.RUNNING, 1), else_=0),
            started_at=now,
            heartbeat_at=now,
        )
    )
    if getattr(outcome, "rowcount", 0):
        return "claimed"
    status = session.scalar(select(Evaluation.status).where(Evaluation.id == evaluation_id))
    if status is None:
        return "missing"
    return "settled" if status in SETTLED else "busy"


def release_claim(session: Session, evaluation_id: int, delivery: str) -> None:
    """Give the row back (an infrastructure fault stopped this delivery, not the evaluation),
    so the retry is not counted as a lost worker."""
    session.execute(
        update(Evaluation)
        .where(
            Evaluation.id == evaluation_id,
            Evaluation.claimed_by == delivery,
            Evaluation.status.not_in(SETTLED),
        )
        .values(status=EvaluationStatus.PENDING, claimed_by=None, heartbeat_at=None)
    )


def heartbeat(session: Session, evaluation_id: int, delivery: str) -> bool:
    """Refresh the claim's heartbeat. False once the row is settled or claimed by another."""
    outcome = session.execute(
        update(Evaluation)
        .where(
            Evaluation.id == evaluation_id,
            Evaluation.claimed_by == delivery,
            Evaluation.status.not_in(SETTLED),
        )
        .values(heartbeat_at=utcnow())
    )
    return bool(getattr(outcome, "rowcount", 0))


def stale_running(session: Session, ids: list[int], stale_after: float) -> list[int]:
    """Of `ids`, the rows a worker claimed and stopped beating on (its host is gone)."""
    if not ids:
        return []
    stale = utcnow() - dt.timedelta(seconds=stale_after)
    return list(
        session.scalars(
            select(Evaluation.id).where(
                Evaluation.id.in_(ids),
                Evaluation.status == EvaluationStatus.RUNNING,
                Evaluation.heartbeat_at < stale,
            )
        )
    )


def settled_results(session: Session, ids: list[int]) -> list[tuple[int, EvaluationResult]]:
    """Of `ids`, the rows that carry a result, with it."""
    if not ids:
        return []
    rows = session.scalars(
        select(Evaluation).where(Evaluation.id.in_(ids), Evaluation.status.in_(SETTLED))
    ).all()
    out: list[tuple[int, EvaluationResult]] = []
    for row in rows:
        result = result_of(row)
        if result is not None:
            out.append((row.id, result))
    return out

"""How much evaluation work a team has queued, in core-seconds of the workers' time.

Every kind of request that queues evaluations is counted, weighted by its preset's measured
cost (`FidelityPreset.cost`; a P3 evaluation by `DUCTED_COST_FACTOR` more):

- evaluation orders, and so comparisons (one order per design) and regression runs' evaluation
  cases and parent hulls: each unfinished order's evaluations that are not settled yet, once
  each (an evaluation the cache already holds costs nothing; one still pending for another
  team counts for this team too, since its order waits for it);
- queued and running studies: the most one has queued at once, one generation (the GA's
  population, the surrogate's first design or batch) at every speed, and its final stage.

The API refuses a request that would take a team past its budget (api/limits.py).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from shared.db.models import (
    EVALUATION_SETTLED,
    ORDER_ACTIVE,
    STUDY_ACTIVE,
    Evaluation,
    EvaluationOrder,
    EvaluationOrderPoint,
    Study,
)
from shared.fidelity import DUCTED_COST_FACTOR, PRESETS


def evaluation_cost(fidelity: str, ducted: bool = False) -> float:
    """Core-seconds of one evaluation; a preset no longer known counts as the dearest."""
    preset = PRESETS.get(fidelity)
    cost = preset.cost if preset is not None else max(p.cost for p in PRESETS.values())
    return cost * (DUCTED_COST_FACTOR if ducted else 1.0)


def study_work(settings: Mapping[str, Any]) -> float:
    """A study's most work queued at once, from its resolved settings (`StudySpec.resolved`)."""
    speeds = len(settings.get("speeds") or [1])
    ducted = settings.get("problem") == "P3"
    if settings.get("strategy") == "surrogate":
        per_generation = max(
            int(settings.get("batch_size") or 1), int(settings.get("initial_points") or 1)
        )
    else:
        per_generation = int(settings.get("population") or 1)
    work = per_generation * speeds * evaluation_cost(str(settings.get("fidelity")), ducted)
    final = settings.get("final_fidelity")
    if final and final != "none":
        work += speeds * evaluation_cost(str(final), ducted)
    return work


def queued_work(session: Session, owner: str) -> float:
    """The team's queued evaluation work, core-seconds (what this module's docstring says)."""
    ducted = Evaluation.duct_angle.is_not(None)
    rows = session.execute(
        select(Evaluation.fidelity, ducted, func.count(func.distinct(Evaluation.id)))
        .select_from(EvaluationOrderPoint)
        .join(EvaluationOrder, EvaluationOrder.id == EvaluationOrderPoint.hull_evaluation_id)
        .join(Evaluation, Evaluation.id == EvaluationOrderPoint.evaluation_id)
        .where(
            EvaluationOrder.owner == owner,
            EvaluationOrder.status.in_(ORDER_ACTIVE),
            Evaluation.status.not_in(EVALUATION_SETTLED),
        )
        .group_by(Evaluation.fidelity, ducted)
    ).all()
    work = sum(int(n) * evaluation_cost(fidelity, bool(ducted_)) for fidelity, ducted_, n in rows)
    studies = session.scalars(
        select(Study.settings).where(Study.owner == owner, Study.status.in_(STUDY_ACTIVE))
    ).all()
    return work + sum(study_work(s) for s in studies)

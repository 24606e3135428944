"""Limits that protect the workers, set per deployment (shared/settings.py), each refused with
422 naming the field, the limit and the setting that holds it.

The request schemas carry the most any server accepts (their bounds are in the OpenAPI
document); these settings may only lower them. Mesh and solver sizes are never a user's
number: they come from the fidelity preset a request names.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fastapi.exceptions import RequestValidationError
from sqlalchemy import Integer, cast, func, select, update
from sqlalchemy.orm import Session

from services.queued_work import queued_work
from shared.campaign_spec import CampaignSpec
from shared.comparison_spec import ComparisonSpec, DesignRef
from shared.db.models import STUDY_ACTIVE, Study, Team
from shared.operating import OperatingPoint
from shared.settings import Settings
from shared.study_spec import StudySpec

#: The first key of PostgreSQL's advisory locks that serialise one team's limit checks.
_TEAM_LOCK_CLASS = 0x68756C6C  # "hull"


def _error(loc: tuple[str | int, ...], what: str, got: int, limit: int, setting: str) -> Any:
    return {
        "loc": loc,
        "msg": f"{what} {got} is more than this server's limit of {limit} ({setting})",
        "type": "limit_exceeded",
    }


def _raise(errors: list[Any]) -> None:
    if errors:
        raise RequestValidationError(errors)


def ga_errors(
    population: int, generations: int, settings: Settings, loc: tuple[str | int, ...] = ("body",)
) -> list[Any]:
    errors = []
    if population > settings.max_population:
        errors.append(
            _error((*loc, "population"), "population", population, settings.max_population,
                   "HULLOPT_MAX_POPULATION")
        )
    if generations > settings.max_generations:
        errors.append(
            _error((*loc, "generations"), "generations", generations, settings.max_generations,
                   "HULLOPT_MAX_GENERATIONS")
        )
    return errors


def search_errors(
    spec: StudySpec, settings: Settings, loc: tuple[str | int, ...] = ("body",)
) -> list[Any]:
    """The GA's population and generations, or the surrogate's budget and batch size."""
    if spec.strategy == "ga":
        return ga_errors(spec.population, spec.generations, settings, loc)
    errors = []
    if spec.resolved_budget > settings.max_budget:
        errors.append(
            _error((*loc, "budget"), "budget", spec.resolved_budget, settings.max_budget,
                   "HULLOPT_MAX_BUDGET")
        )
    if spec.resolved_batch_size > settings.max_population:
        errors.append(
            _error((*loc, "batch_size"), "batch_size", spec.resolved_batch_size,
                   settings.max_population, "HULLOPT_MAX_POPULATION")
        )
    return errors


def check_study(spec: StudySpec, settings: Settings) -> None:
    _raise(search_errors(spec, settings))


def check_campaign(spec: CampaignSpec, settings: Settings) -> None:
    errors = search_errors(spec.study_spec(spec.speeds[0]), settings)
    speeds = spec.speeds
    if len(speeds) > settings.max_campaign_speeds:
        errors.append(
            _error(("body", "speeds"), "speeds: a campaign of", len(speeds),
                   settings.max_campaign_speeds, "HULLOPT_MAX_CAMPAIGN_SPEEDS")
        )
    _raise(errors)


def sweep_errors(
    points: Sequence[OperatingPoint], settings: Settings, loc: tuple[str | int, ...]
) -> list[Any]:
    angles = {p.angle_of_attack for p in points}
    if len(angles) <= settings.max_sweep_angles:
        return []
    return [
        _error(loc, "angles of attack: a sweep of", len(angles), settings.max_sweep_angles,
               "HULLOPT_MAX_SWEEP_ANGLES")
    ]


def offsets_errors(
    rows: Sequence[Any] | None, settings: Settings, loc: tuple[str | int, ...]
) -> list[Any]:
    if rows is None or len(rows) <= settings.max_offset_rows:
        return []
    return [
        _error(loc, "offsets: a table of", len(rows), settings.max_offset_rows,
               "HULLOPT_MAX_OFFSET_ROWS")
    ]


def check_evaluation(
    points: Sequence[OperatingPoint], offsets: Sequence[Any] | None, settings: Settings
) -> None:
    _raise(
        sweep_errors(points, settings, ("body", "operating_points"))
        + offsets_errors(offsets, settings, ("body", "hull", "offsets"))
    )


def check_comparison(spec: ComparisonSpec, settings: Settings) -> None:
    _designs, points = spec.resolve()
    errors = sweep_errors(points, settings, ("body", "angles"))
    for i, item in enumerate(spec.designs or []):
        if isinstance(item, DesignRef):
            errors += offsets_errors(item.offsets, settings, ("body", "designs", i, "offsets"))
    _raise(errors)


def lock_team(session: Session, owner: str) -> None:
    """Hold the team's lock until the transaction ends, so that two requests of one team that
    count its studies or work count one after the other (the count, the new rows and the
    commit happen under it).

    PostgreSQL: a transaction-scoped advisory lock on the team's name (the team needs no row;
    open mode's "local" has none). SQLite: a write to the team's table, which takes the
    database's one write lock (as BEGIN IMMEDIATE would) at the request's first write, before
    anything is counted; a second request waits for the first to commit (busy timeout)."""
    if session.get_bind().dialect.name == "postgresql":
        session.execute(
            select(
                func.pg_advisory_xact_lock(cast(_TEAM_LOCK_CLASS, Integer), func.hashtext(owner))
            )
        )
    else:
        session.execute(update(Team).where(Team.name == owner).values(name=Team.name))


def check_running_studies(
    session: Session, owner: str, settings: Settings, adding: int = 1
) -> None:
    """Refuse `adding` more active studies if the team would then have more than its limit.

    The team is locked first (`lock_team`), so racing requests count one after the other."""
    lock_team(session, owner)
    active = session.scalar(
        select(func.count())
        .select_from(Study)
        .where(Study.owner == owner, Study.status.in_(STUDY_ACTIVE))
    ) or 0
    limit = settings.max_running_studies
    if active + adding > limit:
        raise RequestValidationError(
            [
                {
                    "loc": ("max_running_studies",),
                    "msg": f"the team has {active} studies queued or running and this would "
                    f"add {adding}, more than this server's limit of {limit} "
                    "(HULLOPT_MAX_RUNNING_STUDIES); cancel one or wait for one to finish",
                    "type": "limit_exceeded",
                }
            ]
        )


class WorkBudget:
    """The team's budget of queued evaluation work (services/queued_work.py), around a request
    that queues some: made before the request's rows (it locks the team and measures what is
    queued), then `check()` once they are flushed, which refuses the request (422; nothing is
    committed) if it would take the team past HULLOPT_MAX_QUEUED_WORK."""

    def __init__(self, session: Session, owner: str, settings: Settings) -> None:
        lock_team(session, owner)
        self.session = session
        self.owner = owner
        self.limit = settings.max_queued_work
        self.before = queued_work(session, owner)

    def check(self) -> None:
        self.session.flush()
        after = queued_work(self.session, self.owner)
        # A request that adds nothing (every point cached) is never refused.
        if after <= self.limit or after <= self.before + 1e-9:
            return
        raise RequestValidationError(
            [
                {
                    "loc": ("max_queued_work",),
                    "msg": f"the team has {self.before:.0f} core-seconds of evaluation work "
                    f"queued and this would add {after - self.before:.0f}, more than this "
                    f"server's limit of {self.limit:.0f} (HULLOPT_MAX_QUEUED_WORK; each "
                    "evaluation weighed by its preset's measured cost); ask for fewer points "
                    "or a cheaper fidelity, or wait for queued work to finish",
                    "type": "limit_exceeded",
                }
            ]
        )

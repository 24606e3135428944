"""Process-wide settings, from the environment (HULLOPT_*) with embedded defaults."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from shared.campaign_spec import MAX_CAMPAIGN_SPEEDS
from shared.evaluation import MAX_OFFSET_ROWS
from shared.operating import MAX_POINTS
from shared.study_spec import MAX_BUDGET, MAX_GENERATIONS, MAX_POPULATION, MIN_POPULATION


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="HULLOPT_", extra="ignore")

    #: SQLAlchemy URL. The embedded default is SQLite in the current folder.
    database_url: str = "sqlite:///hullopt.db"
    #: Celery broker (and result backend) URL; only the `celery` executor needs it.
    broker_url: str = "redis://127.0.0.1:6379/0"
    #: `local` (process pool, no broker) or `celery`.
    executor: str = "local"
    #: Processes of the local executor; 0 means one per core.
    local_workers: int = Field(default=0, ge=0, le=256)
    #: Seconds between scheduler polls for new or resumed studies.
    scheduler_poll: float = Field(default=1.0, gt=0)
    #: Seconds a scheduler's hold on a study lasts unless renewed; a dead scheduler's studies
    #: are taken over this long after it stopped renewing.
    lease_seconds: float = Field(default=30.0, gt=0, le=3600)
    #: Studies (and evaluation orders) one scheduler drives at the same time.
    scheduler_concurrency: int = Field(default=4, ge=1, le=64)
    #: Seconds between a Celery worker's heartbeats on the evaluation it runs; one older than
    #: `heartbeat_stale` means the worker is gone and the evaluation may be sent again.
    heartbeat_seconds: float = Field(default=10.0, gt=0, le=600)
    heartbeat_stale: float = Field(default=60.0, gt=0, le=7200)
    #: Prepended to every Celery queue name (several deployments or test runs on one Redis).
    queue_prefix: str = Field(default="", max_length=64, pattern=r"^[A-Za-z0-9_.-]*$")
    #: Directory where CFD workers keep each evaluation's OpenFOAM case (server-named
    #: subdirectories, shared/case_store.py); unset, no case is kept.
    case_store: Path | None = None

    # -- who may call the API (docs/security.md) ---------------------------------------------
    #: `keys`: every call but health and docs carries a team's API key. `open`: no keys, every
    #: caller is the team "local"; the CLI refuses it on any address but loopback.
    auth: Literal["open", "keys"] = "keys"
    #: Requests per second one API key may make on average, and the burst it may save up
    #: (a token bucket); 0 turns the limit off.
    rate_limit: float = Field(default=10.0, ge=0, le=100_000)
    rate_burst: int = Field(default=100, ge=1, le=1_000_000)
    #: Where the buckets live: `memory` (per API process) or `redis` (at broker_url, shared by
    #: every API process of the deployment); `auto`: `redis` when a broker is configured (the
    #: celery executor, or HULLOPT_BROKER_URL set), `memory` otherwise.
    rate_limit_backend: Literal["auto", "memory", "redis"] = "auto"

    # -- limits that protect the workers: each may only lower the schema's own bound ---------
    #: GA population and generations of one study (and of each study of a campaign).
    max_population: int = Field(default=128, ge=MIN_POPULATION, le=MAX_POPULATION)
    max_generations: int = Field(default=200, ge=1, le=MAX_GENERATIONS)
    #: Surrogate strategy: evaluations one study may spend at its searched fidelity.
    max_budget: int = Field(default=200, ge=1, le=MAX_BUDGET)
    #: Speeds (one study each) of one campaign.
    max_campaign_speeds: int = Field(default=MAX_CAMPAIGN_SPEEDS, ge=2, le=MAX_CAMPAIGN_SPEEDS)
    #: Distinct angles of attack one request may sweep (an evaluation order, a comparison).
    max_sweep_angles: int = Field(default=12, ge=1, le=MAX_POINTS)
    #: Rows of an uploaded offset table.
    max_offset_rows: int = Field(default=1000, ge=4, le=MAX_OFFSET_ROWS)
    #: Bytes of one request body.
    max_body_bytes: int = Field(default=1 << 20, ge=1024, le=64 << 20)
    #: Studies one team may have queued or running at once.
    max_running_studies: int = Field(default=8, ge=1, le=10_000)
    #: Core-seconds of evaluation work one team may have queued (orders, comparisons,
    #: regression cases, a generation of each study), each evaluation weighed by its preset's
    #: measured cost (services/queued_work.py). The default is a day of one core: 290
    #: rans-3d evaluations, 3,400 at rans-axi, 29,000 at rans-axi-coarse.
    max_queued_work: float = Field(default=86_400.0, gt=0, le=1e9)


    @property
    def shared_rate_limit(self) -> bool:
        """Whether the rate limit's buckets live in Redis (`rate_limit_backend`)."""
        if self.rate_limit_backend == "auto":
            return self.executor == "celery" or "broker_url" in self.model_fields_set
        return self.rate_limit_backend == "redis"


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    return Settings()

"""The token bucket on a clock the test moves (no sleeping, no timing)."""

from __future__ import annotations

import asyncio

import pytest

from api.app import make_buckets
from api.ratelimit import MemoryBuckets, RedisBuckets
from shared.settings import Settings


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_burst_then_refill_at_the_rate() -> None:
    clock = Clock()
    buckets = MemoryBuckets(rate=2.0, burst=3, clock=clock)
    assert [buckets.take_now("k") for _ in range(3)] == [0.0, 0.0, 0.0]
    assert buckets.take_now("k") == 0.5  # one token at 2/s
    clock.now += 0.25
    assert buckets.take_now("k") == 0.25  # half a token saved up; a refusal spends nothing
    clock.now += 0.25
    assert buckets.take_now("k") == 0.0
    clock.now += 1000
    assert [buckets.take_now("k") for _ in range(4)][-1] > 0  # never more than the burst


def test_buckets_are_per_key() -> None:
    buckets = MemoryBuckets(rate=1.0, burst=1, clock=Clock())
    assert buckets.take_now("a") == 0.0
    assert buckets.take_now("a") > 0
    assert buckets.take_now("b") == 0.0


def test_async_take_is_the_same_bucket() -> None:
    buckets = MemoryBuckets(rate=1.0, burst=1, clock=Clock())
    assert asyncio.run(buckets.take("a")) == 0.0
    assert buckets.take_now("a") > 0


def test_buckets_are_shared_in_redis_when_a_broker_is_configured(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Issue 18: several API processes on one broker share one limit without being told to.
    for name in ("BROKER_URL", "EXECUTOR", "RATE_LIMIT_BACKEND", "AUTH", "RATE_LIMIT"):
        monkeypatch.delenv(f"HULLOPT_{name}", raising=False)

    alone = make_buckets(Settings())
    assert isinstance(alone, MemoryBuckets)
    for settings in (Settings(executor="celery"), Settings(broker_url="redis://127.0.0.1:1/0")):
        shared = make_buckets(settings)
        assert isinstance(shared, RedisBuckets), settings
        shared.close()
    # Said outright, either way wins.
    assert isinstance(make_buckets(Settings(executor="celery", rate_limit_backend="memory")),
                      MemoryBuckets)
    told = make_buckets(Settings(rate_limit_backend="redis"))
    assert isinstance(told, RedisBuckets)
    told.close()

"""The embedded default: a process pool on this machine, no broker."""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import cast

from services.executors.base import Executor, Job, StopCheck, Task
from shared.case_store import keep_target
from shared.evaluation import EvaluationRequest, EvaluationResult
from shared.fidelity import get_preset
from shared.settings import get_settings
from workers.evaluate import evaluate

#: Times a job is retried after its worker process died (not after a CFD failure: that is a
#: result). A crash that repeats is the job's own fault and ends it as failed.
MAX_ATTEMPTS = 2
#: Seconds between looks at `should_stop` while waiting for results.
STOP_POLL = 0.5
#: Seconds between a pool worker's looks at whether the process that started it still lives.
PARENT_POLL = 1.0


def _exit_with_parent(parent: int) -> None:
    """A pool worker's initializer: leave when its parent is gone.

    A `hullopt` command killed by a signal cannot shut its pool down, and an orphaned worker
    would run its solver to the end for nobody. The kernel's parent-death signal (which the
    solver under a worker has, workers/openfoam/runner.py) does not fit here: it fires when the
    parent *thread* that spawned the worker ends, and a pool's workers are spawned from
    whichever study thread submitted first, which ends with its study while the pool serves
    the others. So a thread watches the parent's pid; the worker's exit takes its solver with
    it (the solver's own parent-death signal)."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def _run_one(task: Task, payload: str, keep: str | None = None) -> str:
    # Requests and results cross the process boundary as JSON, as they do over Celery.
    request = EvaluationRequest.model_validate_json(payload)
    if keep is None:
        return task(request).model_dump_json()
    # Only the real task function is handed a keep_case (a store is configured for CFD).
    keeping = cast(Callable[..., EvaluationResult], task)
    return keeping(request, keep_case=Path(keep)).model_dump_json()


def keep_case_for(job: Job) -> str | None:
    """Where this job's OpenFOAM case is kept (HULLOPT_CASE_STORE set, a CFD preset)."""
    store = get_settings().case_store
    if store is None or get_preset(job.request.fidelity).kind == "empirical":
        return None
    return str(keep_target(store, job.evaluation_id))


class LocalExecutor(Executor):
    """A process pool; safe to share between threads (a scheduler drives several studies).

    `task` must be a module-level function (it is pickled to the pool's processes).
    """

    def __init__(self, workers: int = 0, task: Task = evaluate) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.task = task
        # Several studies (a campaign, a scheduler) may share one executor from their threads.
        self._lock = threading.Lock()
        self._pool = self._new_pool()

    def _new_pool(self) -> ProcessPoolExecutor:
        # spawn, not fork: gmsh and OpenMP runtimes do not survive a fork of a threaded parent.
        return ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_exit_with_parent,
            initargs=(os.getpid(),),
        )

    def _replace_broken(self, broken: ProcessPoolExecutor) -> None:
        with self._lock:
            if self._pool is broken:
                broken.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()

    def run(
        self, jobs: Sequence[Job], should_stop: StopCheck | None = None
    ) -> Iterator[tuple[int, EvaluationResult]]:
        attempts = {job.evaluation_id: 0 for job in jobs}
        queue = list(jobs)
        while queue:
            with self._lock:
                pool = self._pool
            pending: dict[Future[str], Job] = {}
            for job in queue:
                attempts[job.evaluation_id] += 1
                future = pool.submit(
                    _run_one, self.task, job.request.model_dump_json(), keep_case_for(job)
                )
                pending[future] = job
            queue = []
            broken = False
            try:
                while pending:
                    timeout = None if should_stop is None else STOP_POLL
                    done, _ = wait(pending, timeout=timeout, return_when=FIRST_COMPLETED)
                    if not done and should_stop is not None and should_stop():
                        return
                    for future in done:
                        job = pending.pop(future)
                        try:
                            result = EvaluationResult.model_validate_json(future.result())
                        except BrokenProcessPool:
                            broken = True
                            if attempts[job.evaluation_id] < MAX_ATTEMPTS:
                                queue.append(job)
                                continue
                            result = EvaluationResult.failed(
                                job.request, "worker process died repeatedly on this evaluation"
                            )
                        except Exception as exc:
                            result = EvaluationResult.failed(job.request, f"worker error: {exc}")
                        yield job.evaluation_id, result
            finally:
                for future in pending:
                    future.cancel()
            if broken:
                self._replace_broken(pool)

    def close(self) -> None:
        with self._lock:
            self._pool.shutdown(wait=True, cancel_futures=True)


class InlineExecutor(Executor):
    """Runs jobs in this process, one after another (tests, and the cheapest fidelity)."""

    def __init__(self, task: Task = evaluate) -> None:
        self.task = task

    def run(
        self, jobs: Sequence[Job], should_stop: StopCheck | None = None
    ) -> Iterator[tuple[int, EvaluationResult]]:
        for job in jobs:
            if should_stop is not None and should_stop():
                return
            yield job.evaluation_id, self.task(job.request)

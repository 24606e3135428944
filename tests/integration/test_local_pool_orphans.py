"""A `hullopt` command's local pool does not outlive the command: killed by a signal (so it
cannot shut its pool down), its pool workers leave within seconds, and with them the solver
each was running (real processes: a spawned pool, a child process standing in for simpleFoam)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from services.executors.local import PARENT_POLL

TASK = '''
import os
from pathlib import Path

from workers.openfoam.runner import launch

def task(request):
    # A stand-in solver started exactly as the runner starts simpleFoam.
    here = Path(os.environ["ORPHAN_PIDS"]).parent
    with open(here / "log.solver", "wb") as log:
        child = launch(["sleep", "300"], here, log)
    Path(os.environ["ORPHAN_PIDS"]).write_text(f"{os.getpid()} {child.pid}")
    child.wait()
    raise RuntimeError("the solver should have been killed with its worker")
'''

DRIVER = '''
from services.executors.base import Job
from services.executors.local import LocalExecutor
from shared.designs import PARENT
from shared.evaluation import EvaluationRequest, HullSpec
from shared.operating import OperatingPoint
import orphan_task

request = EvaluationRequest(hull=HullSpec.from_parameters(PARENT.params),
                            operating_point=OperatingPoint(speed=2.152), fidelity="empirical")
executor = LocalExecutor(workers=1, task=orphan_task.task)
for _ in executor.run([Job(1, request)]):
    pass
'''


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"  # a zombie has exited (its reaper may be slow in a container)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_killed_command_leaves_no_pool_worker_or_solver_running(
    tmp_path: Path, sig: signal.Signals
) -> None:
    (tmp_path / "orphan_task.py").write_text(textwrap.dedent(TASK))
    pids_file = tmp_path / "pids"
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "ORPHAN_PIDS": str(pids_file),
           "PYTHONPATH": os.pathsep.join([str(tmp_path), str(root)])}
    driver = subprocess.Popen([sys.executable, "-c", DRIVER], env=env, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not pids_file.exists() or len(pids_file.read_text().split()) < 2:
            assert driver.poll() is None, "the command ended before its job started"
            assert time.monotonic() < deadline, "the pool worker never started the job"
            time.sleep(0.1)
        worker, solver = (int(p) for p in pids_file.read_text().split())
        assert _alive(worker) and _alive(solver)
        driver.send_signal(sig)
        driver.wait(timeout=30)
        deadline = time.monotonic() + 10 * PARENT_POLL + 5
        while (_alive(worker) or _alive(solver)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(worker), "the pool worker outlived the command"
        assert not _alive(solver), "the solver outlived its pool worker"
    finally:
        if driver.poll() is None:
            driver.kill()

"""A solver dies with its worker (issue 18): a worker process that runs `run_solver` is killed
with SIGKILL (as the OOM killer would: no `finally` runs), and every process the solver
launch made must be gone soon after, on one rank and under a real mpirun with two.

The solver is a stand-in that records its pid and sleeps (a real simpleFoam needs a meshed
case); it is started by the very launcher the worker uses (`workers.openfoam.runner`).
"""

from __future__ import annotations

import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

#: Args as the runner gives them: -case DIR -opt-switch ... [-parallel]. Records its pid, then
#: becomes a long sleep (exec keeps the pid).
FAKE_SOLVER = """#!/bin/sh
echo $$ > "$2/pid.$$"
exec sleep 300
"""

WORKER = """
import sys
from pathlib import Path
from workers.openfoam.convergence import ConvergenceCriteria
from workers.openfoam.runner import run_solver

criteria = ConvergenceCriteria(window=20, tolerance=0.0, min_iterations=60, max_iterations=300)
run_solver(Path(sys.argv[1]), criteria, timeout=600.0, n_procs=int(sys.argv[2]),
           solver="fakeFoam", poll=0.2)
"""


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.parametrize(
    "ranks",
    [
        1,
        pytest.param(2, marks=pytest.mark.integration, id="mpirun-2"),
    ],
)
def test_the_solver_dies_with_its_worker(tmp_path: Path, ranks: int) -> None:
    if ranks > 1 and shutil.which("mpirun") is None:
        pytest.fail("mpirun is not installed (scripts/setup.sh installs Open MPI with OpenFOAM)")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "fakeFoam"
    fake.write_text(FAKE_SOLVER)
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    case = tmp_path / "case"
    case.mkdir()
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
           "PYTHONPATH": str(REPO)}
    worker = subprocess.Popen([sys.executable, "-c", WORKER, str(case), str(ranks)], env=env,
                              cwd=REPO)
    pids: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(pids) < ranks and time.monotonic() < deadline:
            assert worker.poll() is None, "the worker ended before its solver started"
            pids = [int(p.read_text()) for p in case.glob("pid.*") if p.read_text().strip()]
            time.sleep(0.1)
        assert len(pids) == ranks, f"{len(pids)} of {ranks} solver processes started"
        assert all(alive(p) for p in pids)
        worker.send_signal(signal.SIGKILL)
        worker.wait(timeout=10)
        deadline = time.monotonic() + 20
        while any(alive(p) for p in pids) and time.monotonic() < deadline:
            time.sleep(0.1)
        survivors = [p for p in pids if alive(p)]
        assert survivors == [], f"solver processes {survivors} outlived their worker"
    finally:
        if worker.poll() is None:
            worker.kill()
            worker.wait()
        for pid in pids:  # only what this test started
            if alive(pid):
                os.kill(pid, signal.SIGKILL)

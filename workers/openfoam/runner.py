"""Run an OpenFOAM solver: its own process session, a watch on the drag, and a clean end.

The solver (or mpirun) starts in a new session, so every process it spawns can be found and
ended together. While it runs, the runner reads force.dat as it grows and judges convergence;
when the drag has settled it sends the solver the signal that makes it write its fields and
stop after the next iteration (OpenFOAM's stopAtWriteNowSignal). Divergence, a timeout or a
crash ends the whole session. Arguments are lists: no shell ever sees a command line.

A solver dies with its worker. Ending the session needs the worker alive; a worker killed
outright (SIGKILL, the OOM killer) runs no `finally`, so on Linux every child is started with
PR_SET_PDEATHSIG = SIGKILL (`launch`): the kernel kills it when the worker's thread that started
it is gone. Under mpirun the ranks are mpirun's children, so each rank is started through
util-linux's `setpriv --pdeathsig KILL` and dies with mpirun in turn.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Literal

from workers.openfoam.convergence import ConvergenceCriteria, Judgement, judge
from workers.openfoam.environment import require, solver_cpus, solver_environment
from workers.openfoam.parsing import (
    ForceHistory,
    parse_force_dat,
    parse_solver_log,
    tail_lines,
)

#: The signal the solver is told (by -opt-switch) to treat as "write now and stop".
STOP_SIGNAL = signal.SIGUSR1
#: How long a solver may take to write and stop after the stop signal, s.
STOP_GRACE = 60.0

Status = Literal["settled", "max-iterations", "diverged", "crashed", "timeout"]

#: prctl(2)'s option: the signal this process gets when its parent thread ends (Linux).
_PR_SET_PDEATHSIG = 1
_LIBC = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None


def _child_setup(parent: int, cpus: set[int] | None) -> Callable[[], None]:
    """What a child runs after fork (and setsid), before exec: its CPUs, and death with the
    worker. Loaded before the fork, so the child only calls into libc."""

    def setup() -> None:
        if cpus:
            os.sched_setaffinity(0, cpus)
        if _LIBC is not None:
            _LIBC.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
            if os.getppid() != parent:  # the worker died before prctl took effect
                os._exit(1)

    return setup


def launch(
    args: Sequence[str], case_dir: Path, log: IO[bytes], cpus: set[int] | None = None
) -> subprocess.Popen[bytes]:
    """Start an OpenFOAM process (or mpirun) in its own session, logging to `log`, set to die
    with this process (the module's docstring says how)."""
    return subprocess.Popen(
        list(args), cwd=case_dir, stdout=log, stderr=subprocess.STDOUT,
        env=solver_environment(), start_new_session=True,
        preexec_fn=_child_setup(os.getpid(), cpus),
    )


@dataclass
class RunOutcome:
    status: Status
    reason: str | None
    iterations: int
    wall_time: float  #: s, from start to exit
    log_tail: str
    forces: ForceHistory
    judgement: Judgement | None
    build: str | None = None
    log_path: Path | None = None
    leftover_processes: list[int] = field(default_factory=list)
    #: the iteration at which the forces first settled (a settled run; None otherwise): the
    #: result is read from the history up to it, whatever the solver ran after it
    settled_at: float | None = None

    @property
    def ok(self) -> bool:
        return self.status in ("settled", "max-iterations")


def session_pids(sid: int) -> list[int]:
    """Live processes of a session (read from /proc; Linux)."""
    pids: list[int] = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        pid = int(entry)
        try:
            if os.getsid(pid) == sid:
                with open(f"/proc/{pid}/stat") as fh:
                    state = fh.read().rsplit(")", 1)[1].split()[0]
                if state != "Z":
                    pids.append(pid)
        except (ProcessLookupError, PermissionError, FileNotFoundError, OSError):
            continue
    return pids


def end_session(proc: subprocess.Popen[bytes], grace: float = 2.0) -> list[int]:
    """Terminate, then kill, every process in the solver's session; return any survivors."""
    sid = proc.pid
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(sid, signal.SIGTERM)
    for pid in session_pids(sid):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and session_pids(sid):
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=0.05)
    for pid in session_pids(sid):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=5.0)
    time.sleep(0.05)
    return session_pids(sid)


def _signal_solvers(proc: subprocess.Popen[bytes], solver: str) -> None:
    """Send the stop signal to the solver processes themselves (under mpirun: every rank)."""
    sent = False
    for pid in session_pids(proc.pid):
        try:
            with open(f"/proc/{pid}/comm") as fh:
                name = fh.read().strip()
        except OSError:
            continue
        if name == solver[:15]:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, STOP_SIGNAL)
                sent = True
    if not sent:
        with contextlib.suppress(ProcessLookupError):
            os.kill(proc.pid, STOP_SIGNAL)


def solver_command(solver: str, case_dir: Path, n_procs: int) -> list[str]:
    args = [
        require(solver),
        "-case", str(case_dir),
        "-opt-switch", f"stopAtWriteNowSignal={int(STOP_SIGNAL)}",
    ]
    if n_procs > 1:
        # Each rank dies with mpirun (a rank's parent), as mpirun dies with the worker.
        setpriv = shutil.which("setpriv")
        with_parent = [setpriv, "--pdeathsig", "KILL"] if setpriv else []
        return [require("mpirun"), "-np", str(int(n_procs)), *with_parent, *args, "-parallel"]
    return args


def run_utility(
    args: Sequence[str],
    case_dir: Path,
    log_name: str,
    timeout: float,
    allowed_returncodes: Sequence[int] = (0,),
) -> str:
    """Run a short OpenFOAM utility (checkMesh, decomposePar...) in its own session."""
    log_path = case_dir / log_name
    with log_path.open("wb") as log:
        proc = launch(args, case_dir, log)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            end_session(proc)
            raise TimeoutError(f"{args[0]} timed out after {timeout:g} s") from None
        finally:
            if proc.poll() is None:
                end_session(proc)
    text = log_path.read_text(errors="replace")
    if rc not in allowed_returncodes:
        raise RuntimeError(f"{Path(args[0]).name} failed (exit {rc}): {tail_lines(text, 8)}")
    return text


def run_solver(
    case_dir: Path,
    criteria: ConvergenceCriteria,
    timeout: float,
    n_procs: int = 1,
    solver: str = "simpleFoam",
    forces_file: Path | None = None,
    poll: float = 0.2,
    on_progress: Callable[[Judgement], None] | None = None,
    monitor: Callable[[ForceHistory], Judgement] | None = None,
) -> RunOutcome:
    """Run the solver on a prepared case until settled, diverged, done, crashed or timed out.

    monitor judges the force history (default: the x force, the drag at zero incidence)."""
    forces_path = forces_file or case_dir / "postProcessing" / "hullForces" / "0" / "force.dat"

    def on_drag(h: ForceHistory) -> Judgement:
        return judge(h.drag, criteria)

    watch = monitor or on_drag
    log_path = case_dir / f"log.{solver}"
    cmd = solver_command(solver, case_dir, n_procs)
    cpus = solver_cpus()
    started = time.monotonic()
    text_buffer = ""
    offset = 0
    judgement: Judgement | None = None
    status: Status | None = None
    reason: str | None = None
    stop_requested_at: float | None = None
    with log_path.open("wb") as log:
        proc = launch(cmd, case_dir, log, cpus)
        try:
            while True:
                rc = proc.poll()
                if forces_path.exists():
                    with forces_path.open("r", errors="replace") as fh:
                        fh.seek(offset)
                        chunk = fh.read()
                    # keep a partial last line for the next read
                    cut = chunk.rfind("\n") + 1
                    text_buffer += chunk[:cut]
                    offset += len(chunk[:cut].encode())
                history = parse_force_dat(text_buffer)
                if stop_requested_at is None and len(history):
                    judgement = watch(history)
                    if on_progress is not None:
                        on_progress(judgement)
                    if judgement.verdict == "diverged":
                        status, reason = "diverged", judgement.detail
                        break
                    if judgement.verdict == "settled":
                        _signal_solvers(proc, solver)
                        stop_requested_at = time.monotonic()
                if rc is not None:
                    break
                now = time.monotonic()
                if now - started > timeout:
                    status = "timeout"
                    reason = f"solver did not finish within {timeout:g} s"
                    break
                if stop_requested_at is not None and now - stop_requested_at > STOP_GRACE:
                    status = "timeout"
                    reason = f"solver did not stop within {STOP_GRACE:g} s of the stop signal"
                    break
                time.sleep(poll)
        finally:
            leftovers = end_session(proc) if proc.poll() is None or session_pids(proc.pid) else []
    wall = time.monotonic() - started
    log_text = log_path.read_text(errors="replace")
    parsed = parse_solver_log(log_text)
    if forces_path.exists():
        history = parse_force_dat(forces_path.read_text(errors="replace"))
    rc = proc.returncode
    if status is None:
        if rc != 0:
            status = "crashed"
            reason = parsed.fatal or f"solver exited with code {rc}"
        elif parsed.fatal:
            status, reason = "crashed", parsed.fatal
        elif stop_requested_at is not None:
            status = "settled"
        else:
            status = "max-iterations"
            if len(history):
                judgement = watch(history)
    if status in ("settled", "max-iterations") and parsed.non_finite:
        status, reason = "diverged", "non-finite residual in the solver log"
    settled_at: float | None = None
    if status == "settled":
        n = first_settled(history, watch)
        if n is not None:
            history = history.head(n)
            settled_at = float(history.iteration[-1])
            judgement = watch(history)
    return RunOutcome(
        status=status,
        reason=reason,
        iterations=int(history.iteration[-1]) if len(history) else parsed.iterations,
        wall_time=wall,
        log_tail=tail_lines(log_text, 40),
        forces=history,
        judgement=judgement,
        build=parsed.build,
        log_path=log_path,
        leftover_processes=leftovers,
        settled_at=settled_at,
    )


def first_settled(history: ForceHistory, watch: Callable[[ForceHistory], Judgement]) -> int | None:
    """The number of rows at which `watch` first calls the history settled.

    The runner looks at the history every `poll` seconds and the solver runs on for an
    iteration or more after the stop signal, so how far past that point a run goes depends on
    the machine's load. Read at the point itself, a result is the same on an idle machine and
    a busy one (a model-driven search amplifies a difference in the sixth digit into another
    history)."""
    for n in range(1, len(history) + 1):
        if watch(history.head(n)).verdict == "settled":
            return n
    return None

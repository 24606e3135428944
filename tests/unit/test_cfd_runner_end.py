"""The runner judges the force history it reads after the solver has exited too, so a drag
that ran away in iterations written after its last look is divergence, not a result at the
limit."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import numpy as np
import pytest

from workers.openfoam.convergence import ConvergenceCriteria, judge
from workers.openfoam.parsing import read_force_dat
from workers.openfoam.runner import run_solver

#: A stand-in solver: writes its whole force history at once and exits 0 (as a fast case
#: at its iteration limit does between two polls of the runner).
FAKE_SOLVER = """#!/bin/sh
case="$2"
mkdir -p "$case/postProcessing/hullForces/0"
out="$case/postProcessing/hullForces/0/force.dat"
echo "# Time (total_x total_y total_z) (pressure_x ...) (viscous_x ...)" > "$out.tmp"
i=1
while [ $i -le 300 ]; do
  if [ $i -gt {start} ]; then d={late}; else d=2.0; fi
  echo "$i ($d 0 0) (0.1 0 0) ($d 0 0)" >> "$out.tmp"
  i=$((i+1))
done
mv "$out.tmp" "$out"
echo "End"
"""


def install_solver(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, script: str
) -> None:
    """Put a stand-in solver script on PATH under `name`."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / name
    fake.write_text(script)
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")


@pytest.mark.parametrize(("late", "verdict"), [("-1e19", "diverged"), ("2.0", "max-iterations")])
def test_a_late_runaway_is_divergence(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, late: str, verdict: str
) -> None:
    install_solver(tmp_path, monkeypatch, "fakeFoam",
                   FAKE_SOLVER.replace("{start}", "280").replace("{late}", late))
    case = tmp_path / "case"
    case.mkdir()
    # a tolerance no history meets, so the run can only end at its limit or as divergence
    criteria = ConvergenceCriteria(window=20, tolerance=0.0, min_iterations=60,
                                   max_iterations=300)
    outcome = run_solver(case, criteria, timeout=30.0, solver="fakeFoam", poll=5.0)
    assert outcome.status == verdict, outcome.reason
    if verdict == "diverged":
        assert outcome.reason is not None and "ran away" in outcome.reason


#: A stand-in solver that writes one row every few milliseconds, a drag settling as 2 + 1/i,
#: and on the stop signal runs on for 25 more rows before it exits (as simpleFoam finishes its
#: iteration and writes its fields), or stops at row 400.
SLOW_SOLVER = """#!/bin/bash
case="$2"
mkdir -p "$case/postProcessing/hullForces/0"
out="$case/postProcessing/hullForces/0/force.dat"
echo "# Time (total_x total_y total_z) (pressure_x ...) (viscous_x ...)" > "$out"
stop=0
trap 'stop=1' USR1
i=1; left=25
while [ $i -le 400 ]; do
  d=$(awk "BEGIN {printf \\"%.12f\\", 2 + 1 / $i}")
  echo "$i ($d 0 0) (0.1 0 0) ($d 0 0)" >> "$out"
  if [ $stop -eq 1 ]; then left=$((left-1)); [ $left -le 0 ] && break; fi
  i=$((i+1))
  sleep 0.002
done
echo "End"
"""


def test_a_settled_result_does_not_depend_on_when_the_runner_looked(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    install_solver(tmp_path, monkeypatch, "slowFoam", SLOW_SOLVER)
    criteria = ConvergenceCriteria(window=10, tolerance=2e-4, min_iterations=30,
                                   max_iterations=400)
    # where the drag 2 + 1/i first settles, judged row by row
    drag = np.array([2.0 + 1.0 / i for i in range(1, 401)])
    first = next(n for n in range(1, 401) if judge(drag[:n], criteria).verdict == "settled")
    outcomes = []
    for poll in (0.01, 0.3):  # an idle machine's prompt look, and a busy one's late look
        case = tmp_path / f"case-{poll}"
        case.mkdir()
        outcomes.append(run_solver(case, criteria, timeout=60.0, solver="slowFoam", poll=poll))
    for outcome in outcomes:
        assert outcome.status == "settled", outcome.reason
        assert outcome.iterations == first and outcome.settled_at == first
        assert len(outcome.forces) == first
    # the solver ran on past the point in both runs, by different amounts
    ran = [len(read_force_dat(tmp_path / f"case-{p}" / "postProcessing" / "hullForces" / "0"
                              / "force.dat")) for p in (0.01, 0.3)]
    assert all(r > first for r in ran) and ran[0] != ran[1]

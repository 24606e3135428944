"""Separation judged on real wedge runs (gmsh, OpenFOAM v1912) at rans-axi-coarse: A1's stern
is attached, a short bluff tail (L_a = 0.5 m, n_a = 8) separates; the CLI's JSON carries both.

Measured (docs/cfd.md, Separation): A1 attached; the bluff tail reversed from x/L = 0.964 over
2.6 % of L. About 10 s each on this 2-core host.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from shared.designs import get_design
from shared.evaluation import EvaluationRequest, HullSpec
from shared.operating import OperatingPoint
from workers.evaluate import evaluate

pytestmark = pytest.mark.integration

BLUFF = ("nose_length=0.503,mid_length=2.063,tail_length=0.5,max_radius=0.14,"
         "nose_exponent=1.94,tail_exponent=8.0")


def test_a1_is_attached_at_rans_axi_coarse(case_root: Path) -> None:
    a1 = get_design("A1")
    result = evaluate(EvaluationRequest(
        hull=HullSpec.from_parameters(a1.params, name="A1"),
        operating_point=OperatingPoint(speed=a1.speed),
        fidelity="rans-axi-coarse",
    ))
    assert result.ok, result.reason
    assert result.separated is False and result.separation_extent == 0.0
    assert result.pressure is not None and result.pressure.cf is not None
    assert min(result.pressure.cf) > 0.0  # not even the tip cells reverse on A1


def test_a_bluff_tail_separates_and_the_cli_says_so(case_root: Path) -> None:
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(root)}
    out = subprocess.run(
        [sys.executable, "-m", "cli", "evaluate", "--params", BLUFF, "--speed", "2.152",
         "--fidelity", "rans-axi-coarse", "--json"],
        capture_output=True, text=True, env=env, cwd=root, timeout=300, check=False,
    )
    assert out.returncode == 0, out.stderr
    (row,) = json.loads(out.stdout)["results"]
    assert row["status"] == "ok"
    assert row["separated"] is True
    # reversed over the last few per cent of the stern, not the whole tail (0.5 m = 16 % of L)
    assert 0.01 < row["separation_extent"] < 0.1
    cf = row["pressure"]["cf"]
    x = row["pressure"]["x"]
    reversed_x = [xi for xi, c in zip(x, cf, strict=True) if c < 0.0]
    assert reversed_x and min(reversed_x) > 3.066 - 0.5  # on the tail

"""P3 at rans-axi-coarse with real gmsh and OpenFOAM: Afterbody 1 with its ducted propeller at
the self-propulsion point. About 15 s on this 2-core machine (bare hull, towed run, 2-3
propelled restarts)."""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import pytest

from shared.designs import get_design
from shared.evaluation import EvaluationRequest, HullSpec
from shared.hull import HullParameters
from shared.operating import OperatingPoint
from shared.physics.virtual_disk import MAX_OUTER_ITERATIONS
from workers.evaluate import evaluate
from workers.openfoam.ducted import run_ducted

pytestmark = [
    pytest.mark.integration,
    pytest.mark.skipif(shutil.which("simpleFoam") is None, reason="OpenFOAM not installed"),
]


def p3_request(params: HullParameters, duct_angle: float = 10.0) -> EvaluationRequest:
    return EvaluationRequest(
        hull=HullSpec.from_parameters(params), operating_point=OperatingPoint(speed=2.152),
        fidelity="rans-axi-coarse", duct_angle=duct_angle,
    )


def test_a1_self_propels_with_physically_sensible_figures(case_root: Path, tmp_path: Path
                                                          ) -> None:
    keep = tmp_path / "kept"
    run = run_ducted(p3_request(get_design("A1").params), keep_case=keep)
    r = run.result
    assert r.status == "ok", r.reason
    p = r.propulsion
    assert p is not None and r.drag is not None
    # thrust carries hull and duct, which drag more than the bare hull
    assert p.thrust > r.drag > p.bare_hull_drag > 0.0
    assert 0.0 < p.thrust_deduction < 0.5
    assert 0.0 < p.wake_fraction < 0.6
    assert 1 <= p.outer_iterations <= MAX_OUTER_ITERATIONS
    assert not any("had not settled" in w for w in r.warnings), r.warnings
    assert 0.0 < p.eta_o < 0.8
    assert p.delivered_power > r.drag * r.speed  # P_D > P_E
    assert p.eta_d == pytest.approx(r.drag * r.speed / p.delivered_power, rel=1e-6)
    # the bare hull is P1's evaluation; two runs of it agree to the runner's stopping noise
    # (the stop signal lands an iteration or two apart)
    bare = evaluate(p3_request(get_design("A1").params).model_copy(update={"duct_angle": None}))
    assert bare.drag == pytest.approx(p.bare_hull_drag, rel=1e-3)
    # separation is judged on the propelled run's hull; the bare hull is attached (measured:
    # reversed shear under the duct's leading edge, 1.8 % of L propelled; docs/cfd.md)
    assert bare.separated is False
    assert r.separated is not None and r.separation_extent is not None
    assert 0.0 <= r.separation_extent < 0.1
    # no cold restart: every propelled run started from the last one's written fields
    assert r.case_dir is not None
    starts = sorted(int(d.name) for d in (Path(r.case_dir) / "postProcessing" / "wallForces")
                    .iterdir())
    assert starts[0] == 0 and len(starts) == p.outer_iterations + 1
    times = sorted(int(d.name) for d in Path(r.case_dir).iterdir() if d.name.isdigit())
    assert starts[1:] == times[1:-1]  # each restart began at the previous run's last write


def test_impossible_arrangement_fails_with_the_reason_and_no_solver(case_root: Path) -> None:
    full_tail = HullParameters(nose_length=0.368, mid_length=3.066 - 0.368 - 0.582,
                               tail_length=0.582, max_radius=0.169, nose_exponent=8.697,
                               tail_exponent=8.752)
    r = evaluate(p3_request(full_tail, duct_angle=9.7))
    assert r.status == "failed"
    assert r.reason is not None and r.reason.startswith("arrangement:")
    assert "hull" in r.reason
    assert not case_root.exists() or list(case_root.iterdir()) == []


def test_post_evaluations_gives_the_propulsion_fields(case_root: Path, tmp_path: Path) -> None:
    """`POST /evaluations` with a duct angle at rans-axi-coarse: the same worker, the same
    fields as `hullopt evaluate --problem P3` (SQLite, the scheduler driven inline)."""
    from fastapi.testclient import TestClient

    from api.app import create_app
    from services.database import open_database
    from services.executors.local import InlineExecutor
    from services.scheduler import Scheduler
    from tests.support.auth import bearer, make_key

    engine, sessions = open_database(f"sqlite:///{tmp_path / 'api.db'}")
    try:
        with TestClient(create_app(sessions=sessions), headers=bearer(make_key(sessions))) as c:
            order = {"hull": {"design": "A1"}, "operating_points": [{"speed": 2.152}],
                     "duct_angle": 10, "fidelity": "rans-axi-coarse"}
            r = c.post("/evaluations", json=order)
            assert r.status_code == 201, r.text
            # one scheduler driven inline until the order is settled (a CFD point takes ~10 s)
            scheduler = Scheduler(sessions, InlineExecutor(), lease_seconds=60, poll=0.05)
            deadline = time.monotonic() + 120.0
            scheduler.tick()
            while not scheduler.idle() and time.monotonic() < deadline:
                scheduler.tick()
                time.sleep(0.05)
            scheduler.shutdown()
            done = c.get(f"/evaluations/{r.json()['id']}").json()
        assert done["status"] == "completed", done
        result = done["points"][0]["result"]
        assert result["status"] == "ok", result.get("reason")
        prop = result["propulsion"]
        for field in ("bare_hull_drag", "thrust", "torque", "rpm", "thrust_deduction",
                      "wake_fraction", "eta_h", "eta_o", "eta_r", "eta_d", "delivered_power"):
            assert isinstance(prop[field], float), field
        assert result["drag"] > prop["bare_hull_drag"]
    finally:
        engine.dispose()

"""The search strategies at rans-axi: the best drag found after 20, 40 and 60 evaluations.

P1 at 2.152 m/s searched at rans-axi (real OpenFOAM, every candidate meshed with gmsh), each
run a study through the product's coordinator on its own fresh SQLite database (no warm start)
and a local process pool, seeded with A1 only:

- `surrogate`: the surrogate strategy with its defaults: the model over empirical (in-process
  trend) < rans-axi-coarse (screenings) < rans-axi;
- `surrogate-rans-axi-only`: the same with no cheaper fidelity (`cheap_fidelities = []`): the
  multi-fidelity ablation;
- `ga`: the GENOCOP GA, population 12 (the old main job's), as many generations as the budget
  needs.

The count is of candidates at rans-axi in the order they were evaluated (a screening at
rans-axi-coarse costs about an eighth of one and is reported beside). Figures are printed and
written to `--output`/search_cfd.json; A1 (17.893 N), D8 (17.483 N) and the plain Gaussian-
process check's 16.90 N (issue 13) are printed for reference.

Run: python -m bench.search_cfd [--seeds 3] [--budget 60] [--strategies surrogate ga ...]
(about 12 minutes per run with two workers on this 2-core machine; run it in the background).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from sqlalchemy import select

from services.coordinator import Coordinator
from services.database import open_database
from services.executors import make_executor
from services.studies import create_study, search_summary
from shared.db.models import Candidate, Evaluation, Study
from shared.db.session import session_scope
from shared.study_spec import StudySpec
from shared.surrogate.search import STOP_EI

REFERENCES = {"A1": 17.893, "D8": 17.483, "plain GP check (issue 13)": 16.90}
CHECKPOINTS = (20, 40, 60)
GA_POPULATION = 12


def spec_for(strategy: str, seed: int, budget: int) -> StudySpec:
    common: dict[str, Any] = {
        "problem": "P1", "speeds": [2.152], "fidelity": "rans-axi", "seed": seed,
        "final_fidelity": "none", "name": f"bench {strategy} seed {seed}",
    }  # fmt: skip
    if strategy == "ga":
        generations = 1 + math.ceil((budget - GA_POPULATION) / (GA_POPULATION - 2))
        return StudySpec(**common, population=GA_POPULATION, generations=generations)
    extra: dict[str, Any] = {"cheap_fidelities": []} if strategy.endswith("rans-axi-only") else {}
    return StudySpec(**common, strategy="surrogate", budget=budget, batch_size=2, **extra)


def one_run(
    strategy: str, seed: int, budget: int, out: Path, workers: int, resume: bool = False
) -> dict[str, Any]:
    """One study at rans-axi; its best after each checkpoint and after its whole budget."""
    folder = out / f"{strategy}-seed{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    db = folder / "hullopt.db"
    study_id: str | None = None
    if db.exists() and resume:
        # A run cut short goes on from its last committed generation (a study resumes to
        # the history of an uninterrupted one).
        _engine, sessions = open_database(f"sqlite:///{db}")
        with session_scope(sessions) as session:
            study_id = session.scalars(select(Study.id)).one()
    elif db.exists():
        db.unlink()  # a fresh database: no evaluation from another run to start warm from
    if study_id is None:
        _engine, sessions = open_database(f"sqlite:///{db}")
    t0 = time.perf_counter()
    with make_executor("local", workers=workers) as executor:
        if study_id is None:
            with session_scope(sessions) as session:
                study_id = create_study(session, spec_for(strategy, seed, budget)).id
        Coordinator(sessions, executor).run(study_id)
    wall = time.perf_counter() - t0
    return summarise(strategy, seed, sessions, study_id, wall, checkpoints_for(budget))


def checkpoints_for(budget: int) -> tuple[int, ...]:
    """20, 40, 60 and the budget itself (a run of budget 24 is also read at 24)."""
    return tuple(sorted({*CHECKPOINTS, budget}))


def summarise(
    strategy: str,
    seed: int,
    sessions: Any,
    study_id: str,
    wall: float,
    checkpoints: tuple[int, ...] = CHECKPOINTS,
) -> dict[str, Any]:
    """One finished run's figures, from its database."""
    with session_scope(sessions) as session:
        study = session.get(Study, study_id)
        assert study is not None
        rows = session.scalars(
            select(Candidate)
            .where(Candidate.study_id == study_id, Candidate.feasible.is_(True))
            .order_by(Candidate.generation_index, Candidate.position)
        ).all()
        drags = [c.fitness for c in rows]
        cpu = sum(
            e.wall_time or 0.0
            for e in session.scalars(select(Evaluation).where(Evaluation.status == "ok")).all()
        )
        by_fidelity = {
            f: len(session.scalars(select(Evaluation.id).where(Evaluation.fidelity == f)).all())
            for f in ("rans-axi", "rans-axi-coarse")
        }
        summary = search_summary(session, study)
        status = study.status
        best_row = min((c for c in rows if c.fitness is not None), key=lambda c: c.fitness or 0.0)
    # A run stopped by its expected-improvement rule keeps its best for the later columns; one
    # that ran out of budget or was cut short (an imported partial run) has no figure past
    # what it evaluated.
    # A failed evaluation was spent all the same: it counts towards k.
    best_after: dict[str, float | None] = {}
    for k in checkpoints:
        seen = [d for d in drags[:k] if d is not None]
        cut_short = len(drags) < k and summary["stop_reason"] != STOP_EI
        best_after[str(k)] = min(seen) if seen and not cut_short else None
    return {
        "strategy": strategy,
        "seed": seed,
        "evaluations": len(drags),
        "failed": sum(d is None for d in drags),
        "status": status,
        "best_after": best_after,
        "best": best_row.fitness,
        "best_parameters": best_row.parameters,
        "evaluations_by_fidelity": by_fidelity,
        "solver_seconds": cpu,
        "wall_seconds": wall,
        "stop_reason": summary["stop_reason"],
        "drags": drags,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--budget", type=int, default=60)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--strategies", nargs="*", default=["surrogate", "surrogate-rans-axi-only", "ga"]
    )
    parser.add_argument("--output", type=Path, default=Path("results/bench-search-cfd"))
    parser.add_argument("--resume", action="store_true",
                        help="go on with a run cut short (its database in --output) instead of "
                        "starting it afresh")
    parser.add_argument(
        "--import", dest="imports", nargs="*", default=[], metavar="STRATEGY:SEED:DATABASE",
        help="take a finished run from a study database (e.g. the main job's results/demo/"
        "hullopt.db, which is the surrogate strategy at budget 40, seed 1) instead of rerunning "
        "it; its wall time is not known and is reported as 0",
    )
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)
    report = args.output / "search_cfd.json"
    runs: list[dict[str, Any]] = json.loads(report.read_text()) if report.exists() else []
    for item in args.imports:
        strategy, seed_text, db_path = item.split(":", 2)
        _engine, sessions = open_database(f"sqlite:///{db_path}")
        with session_scope(sessions) as session:
            study_id = session.scalars(select(Study.id)).one()  # a run's database holds one
        run = summarise(
            strategy, int(seed_text), sessions, study_id, 0.0, checkpoints_for(args.budget)
        )
        runs = [r for r in runs if (r["strategy"], r["seed"]) != (strategy, int(seed_text))]
        runs.append(run)
        report.write_text(json.dumps(runs, indent=1))
    done = {(r["strategy"], r["seed"], r["evaluations"] >= args.budget) for r in runs}
    for strategy in args.strategies:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            if (strategy, seed, True) in done:
                continue  # measured already (the file keeps every finished run)
            run = one_run(strategy, seed, args.budget, args.output, args.workers, args.resume)
            runs = [r for r in runs if (r["strategy"], r["seed"]) != (strategy, seed)] + [run]
            report.write_text(json.dumps(runs, indent=1))
            print(f"{strategy} seed {seed}: best {run['best']:.3f} N after "
                  f"{run['evaluations']} rans-axi evaluations ({run['best_after']}), "
                  f"{run['evaluations_by_fidelity']['rans-axi-coarse']} at rans-axi-coarse, "
                  f"{run['wall_seconds'] / 60:.1f} min", flush=True)
    print("\nbest drag at rans-axi (N) after k evaluations at rans-axi, per seed:")
    columns = sorted({int(k) for r in runs for k in r["best_after"]})
    print(f"{'strategy':<26}{'seed':>5}" + "".join(f"{k:>9}" for k in columns)
          + f"{'coarse':>8}{'wall min':>10}")
    for r in sorted(runs, key=lambda r: (r["strategy"], r["seed"])):
        cells = "".join(
            f"{r['best_after'][str(k)]:9.3f}" if r["best_after"].get(str(k)) else f"{'-':>9}"
            for k in columns
        )
        print(f"{r['strategy']:<26}{r['seed']:>5}{cells}"
              f"{r['evaluations_by_fidelity']['rans-axi-coarse']:>8}"
              f"{r['wall_seconds'] / 60:>10.1f}")
    print("references: " + ", ".join(f"{k} {v:.3f} N" for k, v in REFERENCES.items()))


if __name__ == "__main__":
    main()

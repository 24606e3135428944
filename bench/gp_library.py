"""The Gaussian-process library, chosen by measurement: scikit-learn against SMT on real CFD.

Data: every settled rans-axi and rans-axi-coarse evaluation of P1 at 2.152 m/s in a results
database (default the main job's, `results/demo/hullopt.db`: run `bash scripts/demo.sh` first).
For each library, leave-one-out over the rans-axi hulls: the model is fitted without the hull
and predicts it; the error is in N. Two models each:

- one fidelity: the rans-axi points alone (scikit-learn: `shared.surrogate.gp`, Matérn 5/2 +
  linear trend + white noise, on ln(drag) in `shared.surrogate.space`'s coordinates; SMT:
  `KRG` with a Matérn 5/2 kernel and a linear trend, the same coordinates and scale);
- two fidelities: rans-axi-coarse under rans-axi (ours: `shared.surrogate.multifidelity`
  without the empirical trend, so both see the same data; SMT: `MFK`, Le Gratiet's recursive
  co-kriging with ρ by generalised least squares).

Also the wall time of one fit, the mean over the folds (measured in the same run for both
libraries; quote it as a ratio). Run: python -m bench.gp_library [--database PATH]
(SMT: `pip install -e .[bench]`).
"""

from __future__ import annotations

import argparse
import json
import math
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
from sqlalchemy import select

from services.database import open_database
from shared.db.models import Evaluation
from shared.db.session import session_scope
from shared.hull import HullParameters
from shared.problems import P1
from shared.surrogate.multifidelity import LevelData, MultiFidelityModel
from shared.surrogate.space import ModelSpace

FINE, COARSE = "rans-axi", "rans-axi-coarse"
Predict = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], float]


def load(path: Path) -> dict[str, dict[tuple[float, ...], float]]:
    _engine, sessions = open_database(f"sqlite:///{path}", migrate=False)
    data: dict[str, dict[tuple[float, ...], float]] = {FINE: {}, COARSE: {}}
    with session_scope(sessions) as session:
        for row in session.scalars(select(Evaluation).where(Evaluation.status == "ok")):
            request = row.request
            if row.fidelity not in data or request.get("mesh_refinement", 1.0) != 1.0:
                continue
            if row.drag is None or abs(row.speed - 2.152) > 1e-9 or row.angle_of_attack:
                continue
            params = HullParameters.from_dict(request["hull"]["parameters"])
            data[row.fidelity][tuple(np.round(P1.vector(params), 9))] = float(row.drag)
    return data


def ours_single(space: ModelSpace) -> Predict:
    def predict(xf, yf, xc, yc, x):  # type: ignore[no-untyped-def]
        model = MultiFidelityModel.fit(space, [LevelData(FINE, xf, yf)], seed=0)
        return float(model.predict(x[None, :])[0][0])

    return predict


def ours_two(space: ModelSpace) -> Predict:
    def predict(xf, yf, xc, yc, x):  # type: ignore[no-untyped-def]
        model = MultiFidelityModel.fit(
            space, [LevelData(COARSE, xc, yc), LevelData(FINE, xf, yf)], seed=0
        )
        return float(model.predict(x[None, :])[0][0])

    return predict


def smt_single(space: ModelSpace) -> Predict:
    from smt.surrogate_models import KRG

    def predict(xf, yf, xc, yc, x):  # type: ignore[no-untyped-def]
        sm = KRG(corr="matern52", poly="linear", print_global=False, nugget=1e-8)
        sm.set_training_values(space.coordinates(xf), np.log(yf))
        sm.train()
        return float(np.exp(sm.predict_values(space.coordinates(x[None, :]))[0, 0]))

    return predict


def smt_two(space: ModelSpace) -> Predict:
    from smt.applications.mfk import MFK

    def predict(xf, yf, xc, yc, x):  # type: ignore[no-untyped-def]
        sm = MFK(corr="matern52", poly="linear", print_global=False, nugget=1e-8)
        sm.set_training_values(space.coordinates(xc), np.log(yc)[:, None], name=0)
        sm.set_training_values(space.coordinates(xf), np.log(yf)[:, None])
        sm.train()
        return float(np.exp(sm.predict_values(space.coordinates(x[None, :]))[0, 0]))

    return predict


def leave_one_out(
    predict: Predict,
    fine: dict[tuple[float, ...], float],
    coarse: dict[tuple[float, ...], float],
    held_out: list[tuple[float, ...]],
) -> tuple[list[float], float]:
    keys = list(fine)
    errors: list[float] = []
    seconds = 0.0
    xc = np.array(list(coarse))
    yc = np.array(list(coarse.values()))
    for key in held_out:
        rest = [k for k in keys if k != key]
        xf = np.array(rest)
        yf = np.array([fine[k] for k in rest])
        t = time.perf_counter()
        value = predict(xf, yf, xc, yc, np.array(key))
        seconds += time.perf_counter() - t
        errors.append(value - fine[key])
    return errors, seconds / len(held_out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--database", type=Path, default=Path("results/demo/hullopt.db"))
    parser.add_argument("--output", type=Path, default=Path("results/bench/gp_library.json"))
    parser.add_argument("--folds", type=int, default=0,
                        help="hold out only this many rans-axi hulls, evenly spread over the "
                        "search's order (0: every one); SMT's MFK takes tens of seconds a fit")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    data = load(args.database)
    fine, coarse = data[FINE], data[COARSE]
    print(f"{args.database}: {len(fine)} rans-axi and {len(coarse)} rans-axi-coarse hulls "
          f"(P1, 2.152 m/s); leave-one-out, {args.folds or len(fine)} rans-axi hulls held out")
    keys = list(fine)
    if args.folds and args.folds < len(keys):
        keys = [keys[round(i)] for i in np.linspace(0, len(keys) - 1, args.folds)]
    space = ModelSpace(P1)
    rows = []
    for name, make in (
        ("scikit-learn, rans-axi only", ours_single),
        ("SMT KRG, rans-axi only", smt_single),
        ("scikit-learn recursive, coarse < rans-axi", ours_two),
        ("SMT MFK, coarse < rans-axi", smt_two),
    ):
        errors, seconds = leave_one_out(make(space), fine, coarse, keys)
        e = np.array(errors)
        best = sorted(keys, key=fine.__getitem__)[: max(3, len(keys) // 4)]
        near = np.array([errors[keys.index(k)] for k in best])
        row = {
            "model": name,
            "rmse": float(np.sqrt(np.mean(e**2))),
            "max_abs": float(np.max(np.abs(e))),
            "rmse_best_quarter": float(np.sqrt(np.mean(near**2))),
            "seconds_per_fit": seconds,
        }
        rows.append(row)
        print(f"  {name:<44} rmse {row['rmse']:.3f} N, max {row['max_abs']:.3f} N, "
              f"rmse over the best quarter {row['rmse_best_quarter']:.3f} N, "
              f"{seconds:.2f} s per fit")
    base = rows[0]["seconds_per_fit"]
    for row in rows:
        print(f"  fit time against scikit-learn one-fidelity: x{row['seconds_per_fit'] / base:.1f}"
              f"  ({row['model']})")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(rows, indent=1))
    if not math.isfinite(rows[0]["rmse"]):
        raise SystemExit("no result")


if __name__ == "__main__":
    main()

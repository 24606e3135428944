#!/usr/bin/env bash
# Sets up what the main job needs and runs it: a P1 optimisation of Afterbody 1 at 2.152 m/s,
# searched at the validated rans-axi preset (every candidate meshed with gmsh and solved with
# OpenFOAM) by the surrogate strategy: a Gaussian-process model over empirical < rans-axi-coarse
# < rans-axi, the GENOCOP GA searching it, rans-axi-coarse screening what rans-axi then pays for;
# seeded with A1 only, on the embedded default (SQLite in results/demo, a local process pool).
# Then the final stage: the optimum and A1 re-evaluated on three rans-axi grids, with the GCI of
# the improvement. Extra arguments go to `hullopt study run` and override these (e.g.
# --fidelity empirical --cheap-fidelities for a seconds-long run, --budget 60 for a longer one).
# A second run in the same folder starts warm from the first one's evaluations.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/hullopt study run --problem P1 --speed 2.152 --fidelity rans-axi \
    --strategy surrogate --budget 40 --seed 1 --final-fidelity rans-axi \
    --output results/demo "$@"

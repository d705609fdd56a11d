#!/usr/bin/env bash
# Cost of the step against the particle count N, for each PPE solver preset: the 3D excited tank and SPHERIC
# Test 2 (the dam break) at several resolutions, STEPS steps from t = 0 each (one run per case, resolution and
# preset), medians over steps 2..STEPS from steps.csv. Each case keeps its own scheme and PPE tolerance
# (excited tank 1e-8, SPHERIC 1e-6; the tank's time step d0 / 10 s/m); the presets change only the solver and
# preconditioner. A run whose directory holds a summary.json is not repeated (delete it to rerun).
#   bash scripts/cost_vs_n.sh [STEPS]         (env: TANK_D0, DAM_D0, PRESETS, THREADS, ROOT)
# Writes ROOT/cost_vs_n.csv, prints the markdown table, and draws ROOT/cost_vs_n.png (log-log).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
STEPS="${1:-12}"
TANK_D0="${TANK_D0:-0.02 0.01 0.005 0.003 0.002}"
DAM_D0="${DAM_D0:-0.05 0.04 0.03 0.02 0.015 0.01}"
PRESETS="${PRESETS:-cg-jacobi cg-chebyshev cg-muelu cg-riluk-kk}"
THREADS="${THREADS:-2}"
ROOT="${ROOT:-out/cost_vs_n}"
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
mkdir -p "$ROOT"
run() {  # case-name case-file tolerance d0 preset [extra mpsflow args]
  local name=$1 file=$2 tol=$3 d0=$4 preset=$5 dir="$ROOT/$1-$4-$5"
  shift 5
  if [ -f "$dir/summary.json" ]; then return; fi  # resumable: a finished run is not repeated
  echo "[cost_vs_n] $name d0=$d0 $preset" >&2
  OMP_NUM_THREADS=$THREADS OMP_PROC_BIND=spread OMP_PLACES=threads "$MPSFLOW" "$file" \
    --solver "input/solvers/$preset.xml" --set "Linear Solver/Solver Parameters/Convergence Tolerance=$tol" \
    --set "Linear Solver/On Failure=continue" --set "Scene/Particle Spacing=$d0" \
    --set "Time/Maximum Steps=$STEPS" --set "Output/Snapshot Interval=0" --set "Output/Directory=$dir" "$@" \
    > "$ROOT/$name-$d0-$preset.log" 2>&1 || echo "[cost_vs_n] $name d0=$d0 $preset: exit $?" >&2
}
for preset in $PRESETS; do
  # The tank's fixed time step scales with d0 (the paper's 1e-3 s at d0 = 0.01 m): at d0 = 0.003 m with 1e-3 s
  # a bottom corner particle left through the floor at step 5, p = 13 rho g h.
  for d0 in $TANK_D0; do
    run tank input/hydrostatic/excited-tank-3d.xml 1e-8 "$d0" "$preset" \
      --set "Time/Time Step=$(/usr/bin/python3 -c "print($d0 / 10)")"
  done
  for d0 in $DAM_D0; do run spheric input/dambreak/spheric-test2.xml 1e-6 "$d0" "$preset"; done
done
/usr/bin/python3 scripts/cost_vs_n.py "$ROOT"

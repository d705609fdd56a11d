#!/bin/bash
# The release of a water column against potential flow (doc/validation.md, "The release"): the 2D column
# (input/dambreak/column-2d.xml) and SPHERIC Test 2's reservoir (coarse, d0 = 0.04 m, and the case's 0.02 m),
# STEPS steps from rest with a snapshot at every step, under each free-surface rule, then
# scripts/release_acceleration.py at step 1 and at the last step. About 4 minutes here, most of it the exact
# series at the 176,646 particles of d0 = 0.02 m.
#   bash scripts/release.sh [STEPS] [RULES...]     (default: 6 zero hydrostatic gradient)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-6}; shift || true
rules=("$@"); [ ${#rules[@]} -eq 0 ] && rules=(zero hydrostatic gradient)
declare -A cases=(
  [column-2d]="input/dambreak/column-2d.xml"
  [spheric-coarse]="input/dambreak/spheric-test2.xml --overlay input/dambreak/coarse.xml"
  [spheric]="input/dambreak/spheric-test2.xml")
mkdir -p out/release
for c in column-2d spheric-coarse spheric; do
  for r in "${rules[@]}"; do
    out=out/release/$c-$r
    # shellcheck disable=SC2086
    OMP_NUM_THREADS=${OMP_NUM_THREADS:-2} build/apps/mpsflow ${cases[$c]} --set "Scheme/Free Surface Pressure=$r" \
      --set "Time/Maximum Steps=$steps" --set "Output/Snapshot Interval=1e-9" --set "Output/Directory=$out" > "$out.log" 2>&1 ||
      { echo "$c $r: failed, see $out.log"; continue; }
    for k in 1 "$steps"; do
      echo; echo "## $c, Free Surface Pressure = $r"
      /usr/bin/python3 scripts/release_acceleration.py "$out" --step "$k"
    done
  done
done

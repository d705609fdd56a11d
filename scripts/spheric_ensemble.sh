#!/usr/bin/env bash
# An ensemble of SPHERIC Test 2 runs with seeded perturbed starts (Scene/Perturbation: half of the fluid particles
# moved by +-0.05 d0 horizontally, seeds 1..N), so that a statement about the P1 peak and its arrival is about the
# method, not one run. Prints per run the smoothed P1 peak and first-impact time (scripts/compare_spheric.py),
# then their mean, standard deviation, minimum and maximum.
#   bash scripts/spheric_ensemble.sh SCHEME N [coarse|fine] [mpsflow options...]
# e.g. bash scripts/spheric_ensemble.sh cmps-hs-hl 5 coarse --set Scheme/Collision/Enabled=true
# Runs two at a time on one thread each, into out/ensemble/VARIANT-SCHEME-seedK.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
SCHEME="$1"; N="$2"; VARIANT="${3:-coarse}"; shift 3 || shift $#
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
overlay=(--overlay input/dambreak/coarse.xml); [ "$VARIANT" = fine ] && overlay=()
export OMP_NUM_THREADS=1 OMP_PROC_BIND=false MPSFLOW OVERLAY="${overlay[*]}" SCHEME VARIANT
export EXTRA="$(printf '%q ' "$@")"
run_seed() {
  local k="$1" out="out/ensemble/$VARIANT-$SCHEME-seed$1"
  eval "\"$MPSFLOW\" input/dambreak/spheric-test2.xml $OVERLAY --scheme input/schemes/$SCHEME.xml $EXTRA \
    --set Scene/Perturbation/Enabled=true --set Scene/Perturbation/Seed=$k --set Output/Directory=$out \
    --set 'Output/Progress Interval=600'" > "$out.log" 2>&1
  echo "seed $k: $(tail -n 1 "$out.log" | cut -c1-120)"
}
export -f run_seed
mkdir -p out/ensemble
seq 1 "$N" | xargs -P 2 -I{} bash -c 'run_seed {}'
/usr/bin/python3 - "$VARIANT" "$SCHEME" "$N" <<'PY'
import re, subprocess, sys
import numpy as np
variant, scheme, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
peaks, arrivals = [], []
for k in range(1, n + 1):
    run = "out/ensemble/%s-%s-seed%d" % (variant, scheme, k)
    out = subprocess.run(["/usr/bin/python3", "scripts/compare_spheric.py", run, run, "--until", "1.0", "--check-coarse"],
                         capture_output=True, text=True).stdout
    p = re.search(r"P1 smoothed peak ([0-9.]+) Pa", out)
    t = re.search(r"P1 first impact ([0-9.]+) s", out)
    if p and t:
        peaks.append(float(p.group(1)))
        arrivals.append(float(t.group(1)))
        print("%s seed %d: smoothed P1 peak %.0f Pa, first impact %.3f s" % (scheme, k, peaks[-1], arrivals[-1]))
for name, v, unit in (("smoothed P1 peak", peaks, "Pa"), ("P1 first impact", arrivals, "s")):
    v = np.array(v)
    if len(v):
        print("%s %s over %d runs: mean %.4g, std %.3g, min %.4g, max %.4g %s"
              % (scheme, name, len(v), v.mean(), v.std(ddof=1) if len(v) > 1 else 0.0, v.min(), v.max(), unit))
PY

#!/usr/bin/env bash
# How the PPE tolerance moves P1's impact peak at d0 = 0.02 m (SPHERIC Test 2, MPS-HS-HL, to t = 0.6 s):
# one run per tolerance, then the smoothed and raw P1 peaks against the 1e-10 run.
#   bash scripts/tolerance_p1.sh [--report] [TOLERANCES...]      (default: 1e-10 1e-6 1e-4)
# --report: no runs, only the tables of the runs already in out/tolerance-p1/ (the first tolerance is the reference).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND="${OMP_PROC_BIND:-spread}" OMP_PLACES="${OMP_PLACES:-threads}"
report_only=false; [ "${1:-}" = --report ] && { report_only=true; shift; }
tols=("$@"); [ ${#tols[@]} -gt 0 ] || tols=(1e-10 1e-6 1e-4)
$report_only || for tol in "${tols[@]}"; do
  "$MPSFLOW" input/dambreak/spheric-test2.xml --scheme input/schemes/mps-hs-hl.xml --set Scheme/Collision/Enabled=true \
    --set "Time/End Time=0.6" --set "Linear Solver/Solver Parameters/Convergence Tolerance=$tol" \
    --set "Output/Snapshot Interval=0" --set "Output/Directory=out/tolerance-p1/$tol" | tail -n 1
done
/usr/bin/python3 - "${tols[@]}" <<'PY'
import json, sys
sys.path.insert(0, "scripts")
import compare_spheric as cs
import numpy as np
ref = None
print("| tolerance | P1 peak raw [Pa] | P1 peak 5 ms [Pa] | change against the first | wall [s] | mean PPE it |")
print("|---|---|---|---|---|---|")
for tol in sys.argv[1:]:
    run = "out/tolerance-p1/" + tol
    s = cs.run_series(run)
    summ = json.load(open(run + "/summary.json"))
    raw, sm = np.nanmax(s["P1"]), np.nanmax(s["P1_smooth"])
    ref = ref or (raw, sm)
    print("| %s | %.0f | %.0f | %+.1f %% raw, %+.1f %% smoothed | %.0f | %.1f |" % (tol, raw, sm, 100 * (raw / ref[0] - 1),
          100 * (sm / ref[1] - 1), summ["wall_seconds"], summ["ppe_iterations"]["mean"]))
# Measures that average over the impact: peaks of longer running means, and the impulse over 0.35-0.6 s.
print()
print("| tolerance | peak of 10 ms mean [Pa] | peak of 20 ms mean [Pa] | peak of 50 ms mean [Pa] | impulse 0.35-0.6 s [Pa s] |")
print("|---|---|---|---|---|")
ref = None
for tol in sys.argv[1:]:
    s = cs.run_series("out/tolerance-p1/" + tol)
    t, p = s["time"], s["P1"]
    span = (t >= 0.35) & (t <= 0.6)
    vals = [np.nanmax(cs.smoothed(t, p, w)) for w in (0.01, 0.02, 0.05)] + [np.trapz(np.nan_to_num(p[span]), t[span])]
    ref = ref or vals
    print("| %s | " % tol + " | ".join(("%.0f" % v) + ("" if v is r else " (%+.0f %%)" % (100 * (v / r - 1)))
                                       for v, r in zip(vals, ref)) + " |")
PY

#!/usr/bin/env bash
# CG + Jacobi against CG + Chebyshev with the Gershgorin bound lambda_max = 2 (input/solvers/cg-chebyshev.xml) on
# the coarse SPHERIC Test 2 (MPS-HS-HL + collisions, d0 = 0.04 m, to 1 s) and the 3D excited tank (default, to
# 0.245 s), RUNS alternating runs each, 2 threads, one at a time; prints per run: status, steps, mean PPE
# iterations, solve + preconditioner seconds, wall seconds, and per case the medians. Also one run of the preset
# without the bound (Ifpack2's own eigenvalue estimate), which is how every dam-break run broke down before.
#   bash scripts/chebyshev_bound.sh [RUNS]       (doc/performance.md, "Chebyshev")
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
RUNS="${1:-3}"
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
export OMP_NUM_THREADS=2 OMP_PROC_BIND=false
root=out/chebyshev-bound
mkdir -p "$root"
dam=(input/dambreak/spheric-test2.xml --overlay input/dambreak/coarse.xml --scheme input/schemes/mps-hs-hl.xml
     --set Scheme/Collision/Enabled=true --set "Time/End Time=1.0")
tank=(input/hydrostatic/excited-tank-3d.xml --set "Time/End Time=0.245")
one() {  # case name, solver, run, extra args...
  local c="$1" s="$2" r="$3"; shift 3
  local out="$root/$c-$s-$r" args
  if [ "$c" = dam ]; then args=("${dam[@]}"); else args=("${tank[@]}"); fi
  local preset="input/solvers/$s.xml"; [ -f "$preset" ] || preset="$root/$s.xml"
  "$MPSFLOW" "${args[@]}" --solver "$preset" "$@" --set "Output/Snapshot Interval=0" \
    --set "Output/Progress Interval=600" --set "Output/Directory=$out" > "$out.log" 2>&1
  /usr/bin/python3 - "$out" "$c" "$s" <<'PY'
import json, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
sec = s["seconds"]
print("%s %s %s steps %d PPE iterations %.1f solve+preconditioner %.2f s wall %.2f s" % (
    sys.argv[2], sys.argv[3], s["status"].splitlines()[0][:160], s["steps"], s["ppe_iterations"]["mean"],
    sec["solve"] + sec["preconditioner"], s["wall_seconds"]))
PY
}
for c in dam tank; do
  for r in $(seq 1 "$RUNS"); do
    for s in cg-jacobi cg-chebyshev; do one "$c" "$s" "$r"; done
  done
done | tee "$root/runs.txt"
# the preset as it was: Ifpack2 estimates lambda_max itself
grep -v "chebyshev: max eigenvalue" input/solvers/cg-chebyshev.xml > "$root/cg-chebyshev-estimate.xml"
one dam cg-chebyshev-estimate 1 | tee -a "$root/runs.txt"
grep -h "PPE did not converge" "$root"/dam-cg-chebyshev-estimate-1.log | head -n 1 | cut -c1-200
/usr/bin/python3 - "$root/runs.txt" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"(\w+) (\S+) completed steps (\d+) PPE iterations ([0-9.]+) solve\+preconditioner ([0-9.]+) s wall ([0-9.]+) s", line)
    if m:
        rows.setdefault((m.group(1), m.group(2)), []).append([float(v) for v in m.groups()[2:]])
for (c, s), v in sorted(rows.items()):
    med = [statistics.median(x) for x in zip(*v)]
    print("median %s %s (%d runs): steps %d, PPE iterations %.1f, solve+preconditioner %.2f s, wall %.2f s"
          % (c, s, len(v), med[0], med[1], med[2], med[3]))
PY

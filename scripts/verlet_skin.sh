#!/usr/bin/env bash
# Verlet skins against a search every step, one run each (2 threads): the neighbour-search time (distribution
# and search, steps.csv t_neighbor summed), the whole run's step time, the list builds and reuses
# (summary.json), on three cases: SPHERIC Test 2 at d0 = 0.02 m for 25 steps from rest (CMPS-HS-HL +
# collisions), the coarse SPHERIC Test 2 (d0 = 0.04 m) to t = 1 s, and the 2D dam break to t sqrt(g/a) = 10.
#   bash scripts/verlet_skin.sh [SKINS...]      (default: 0 0.5 1.0)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
SKINS=("${@:-0 0.5 1.0}")
[ $# -gt 0 ] || SKINS=(0 0.5 1.0)
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
ROOT=out/verlet_skin
export OMP_NUM_THREADS=2 OMP_PROC_BIND=spread OMP_PLACES=threads
run() {  # name skin args...
  local name=$1 skin=$2; shift 2
  "$MPSFLOW" "$@" --set "Neighbor Search/Skin=$skin" --set "Output/Snapshot Interval=0" \
    --set "Output/Directory=$ROOT/$name-skin$skin" > "$ROOT/$name-skin$skin.log" 2>&1 || tail -n 2 "$ROOT/$name-skin$skin.log"
}
mkdir -p "$ROOT"
for s in "${SKINS[@]}"; do
  run spheric "$s" input/dambreak/spheric-test2.xml --scheme input/schemes/cmps-hs-hl.xml \
    --set Scheme/Collision/Enabled=true --set "Time/Maximum Steps=25"
  run spheric-coarse "$s" input/dambreak/spheric-test2.xml --overlay input/dambreak/coarse.xml \
    --scheme input/schemes/cmps-hs-hl.xml --set Scheme/Collision/Enabled=true --set "Time/End Time=1.0"
  run column-2d "$s" input/dambreak/column-2d.xml
done
/usr/bin/python3 - "$ROOT" "${SKINS[@]}" <<'PY'
import csv, json, sys
root, skins = sys.argv[1], sys.argv[2:]
print("| case | skin [d0] | status | steps | builds / reuses | neighbour search [s] | whole step [s] | particle-steps/s |")
print("|---|---|---|---|---|---|---|---|")
for case in ["spheric", "spheric-coarse", "column-2d"]:
    for s in skins:
        d = "%s/%s-skin%s" % (root, case, s)
        j = json.load(open(d + "/summary.json"))
        rows = list(csv.DictReader(open(d + "/steps.csv")))
        nb = sum(float(r["t_neighbor"]) for r in rows)
        st = sum(float(r["t_step"]) for r in rows)
        l = j["neighbor_lists"]
        print("| %s | %s | %s | %d | %d / %d | %.2f | %.2f | %.3g |" % (case, s, j["status"].split(":")[0], j["steps"],
              l["builds"], l["reuses"], nb, st, j["particles"]["total"] * j["steps"] / st))
PY

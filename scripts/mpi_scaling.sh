#!/usr/bin/env bash
# Wall time of the same case on 1 and 2 MPI ranks (one OpenMP thread each) and on 1 rank with 2 threads,
# REPEAT runs each, medians per component from rank 0's summary.json.
#   bash scripts/mpi_scaling.sh [REPEAT] [mpsflow case and options...]
# Default: the 3D excited tank (11,448 particles, CMPS-HS-HL at the lattice-stable radius) to t = 0.245 s.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
REPEAT="${1:-3}"; shift || true
if [ $# -eq 0 ]; then
  set -- input/hydrostatic/excited-tank-3d.xml --scheme input/schemes/cmps-hs-hl.xml \
    --overlay input/hydrostatic/lattice-stable-gradient.xml --set "Time/End Time=0.245"
fi
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_PROC_BIND=false
for variant in "1 1" "2 1" "1 2"; do
  read -r np threads <<<"$variant"
  for r in $(seq "$REPEAT"); do
    out="out/mpi-scaling/np${np}-t${threads}-$r"
    OMP_NUM_THREADS=$threads mpirun -np "$np" --oversubscribe --bind-to none "$MPSFLOW" "$@" \
      --set "Output/Snapshot Interval=0" --set "Output/Progress Interval=600" --set "Output/Directory=$out" >/dev/null
  done
done
/usr/bin/python3 - "$REPEAT" <<'PY'
import json, statistics, sys
rep = int(sys.argv[1])
print("| ranks x threads | wall [s] | neighbour+exchange | operators | assembly | preconditioner | solve | steps | particle-steps/s |")
print("|---|---|---|---|---|---|---|---|---|")
for np, th in ((1, 1), (2, 1), (1, 2)):
    runs = [json.load(open(f"out/mpi-scaling/np{np}-t{th}-{r}/summary.json")) for r in range(1, rep + 1)]
    med = lambda f: statistics.median(f(d) for d in runs)
    sec = lambda k: med(lambda d: d["seconds"][k])
    print(f"| {np} x {th} | {med(lambda d: d['wall_seconds']):.2f} | {sec('neighbor'):.2f} | {sec('operators'):.2f} | "
          f"{sec('pinning') + sec('assembly') + sec('matrix'):.2f} | {sec('preconditioner'):.2f} | {sec('solve'):.2f} | {runs[0]['steps']} | "
          f"{med(lambda d: d['particle_steps_per_second']):.3g} |")
PY

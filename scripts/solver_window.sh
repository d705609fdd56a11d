#!/usr/bin/env bash
# PPE solver presets compared on the same window of a run: each variant restarts a copy of RUN's newest
# checkpoint with its solver file (`mpsflow --restart COPY --solver FILE`) for STEPS steps, the variants
# alternating, REPEAT runs each; prints the window's sums over its steps (PPE iterations, preconditioner,
# solve, whole step) as the median over the runs, and each variant's solve + preconditioner against the first's.
# A variant is NAME=FILE, FILE a solver XML or "-" for the checkpoint's own solver. Runs on OMP_NUM_THREADS
# (default 2) threads; copies go to out/solver-window/NAME-R.
#   bash scripts/solver_window.sh RUN STEPS REPEAT NAME=FILE [NAME=FILE]...
# e.g. (a checkpoint of SPHERIC Test 2 at t = 0.4 s, before the box impact):
#   build/apps/mpsflow input/dambreak/spheric-test2.xml --set "Time/End Time=0.4" --set "Output/Snapshot Interval=0" \
#       --set Output/Directory=out/ck/fine-0.40
#   bash scripts/solver_window.sh out/ck/fine-0.40 60 3 jacobi=- mu-reuse=input/solvers/cg-muelu-reuse.xml
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
RUN="$1"; STEPS="$2"; REPEAT="$3"; shift 3
BIN="${MPSFLOW:-build/apps/mpsflow}"
ckpt=$(ls "$RUN"/checkpoints/checkpoint-*.h5 | tail -n 1)
start=$(basename "$ckpt" .h5); start=$((10#${start#checkpoint-}))
names=()
for r in $(seq "$REPEAT"); do
  for v in "$@"; do
    name="${v%%=*}"; file="${v#*=}"
    [ "$r" = 1 ] && names+=("$name")
    copy="out/solver-window/$name-$r"
    rm -rf "$copy"; mkdir -p "$copy/checkpoints"
    cp "$ckpt" "$copy/checkpoints/"
    cp "$RUN"/*.csv "$RUN"/parameters.xml "$copy/" 2>/dev/null || true
    solver=(); [ "$file" != "-" ] && solver=(--solver "$file")
    OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" "$BIN" --restart "$copy" "${solver[@]}" --set "Time/End Time=1000" \
      --set "Time/Maximum Steps=$((start + STEPS))" --set "Output/Snapshot Interval=0" > "$copy.log" 2>&1 \
      || { echo "$name run $r failed:"; tail -n 3 "$copy.log"; }
  done
done
/usr/bin/python3 - "$start" "$REPEAT" "${names[@]}" <<'PY'
import csv, statistics, sys
start, rep, names = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3:]
cols = ["ppe_iterations", "t_preconditioner", "t_solve", "t_step"]
def sums(path):
    rows = [r for r in csv.DictReader(open(path)) if int(r["step"]) > start]
    s = {c: sum(float(r[c]) for r in rows) for c in cols}
    s["steps"] = len(rows)
    s["reused"] = sum(int(r.get("preconditioner_reused") or 0) for r in rows)
    return s
print("| variant | steps | PPE it a step | preconditioner [s] | solve [s] | step [s] | solve + preconditioner of each run [s] |")
print("|---|---|---|---|---|---|---|")
ps = {}
for n in names:
    runs = [sums(f"out/solver-window/{n}-{r}/steps.csv") for r in range(1, rep + 1)]
    med = {c: statistics.median(run[c] for run in runs) for c in cols}
    ps[n] = statistics.median(run["t_preconditioner"] + run["t_solve"] for run in runs)
    steps = runs[0]["steps"]
    print(f"| {n} | {steps} | {med['ppe_iterations'] / steps:.1f} | {med['t_preconditioner']:.2f} | {med['t_solve']:.2f}"
          f" | {med['t_step']:.2f} | " + ", ".join(f"{run['t_preconditioner'] + run['t_solve']:.2f}" for run in runs) + " |")
for n in names[1:]:
    print(f"{n} / {names[0]} (solve + preconditioner, medians) = {ps[n] / ps[names[0]]:.3f}")
PY

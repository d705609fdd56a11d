#!/usr/bin/env bash
# A restart may swap the PPE solver with a solver file, and nothing else with any overlay:
#   restart_solver_swap.sh BIN SOURCE_DIR CHECKPOINT OUT
# Restarts a copy of CHECKPOINT (a CG + Jacobi run) for 10 steps with input/solvers/cg-chebyshev.xml: the run must
# say it solves with Chebyshev, its parameters.xml must hold it, and every new step must have converged with
# iterations; then a scheme file on the same restart must be refused (exit 2) naming a scheme entry. The copy
# holds the checkpoint alone: its steps.csv must start again with its header, and its probes.csv must hold the
# checkpoint's whole probe history, line for line as the original run wrote it (RUN/probes.csv beside
# RUN/checkpoints), then the new steps.
set -uo pipefail
bin="$1"; src="$2"; ckpt="$3"; out="$4"
rm -rf "$out"; mkdir -p "$out/run/checkpoints"
cp "$ckpt" "$out/run/checkpoints/"
step=$(basename "$ckpt" .h5); step=$((10#${step#checkpoint-}))
"$bin" --restart "$out/run" --solver "$src/input/solvers/cg-chebyshev.xml" --set "Time/End Time=1000" \
  --set "Time/Maximum Steps=$((step + 10))" > "$out/swap.log" 2>&1 || { tail -n 3 "$out/swap.log"; echo FAIL; exit 1; }
grep "PPE solver" "$out/swap.log"
grep -q "PPE solver: CG + CHEBYSHEV," "$out/swap.log" || { echo "FAIL: the restart did not take the solver file"; exit 1; }
grep -q '"Preconditioner" type="string" value="CHEBYSHEV"' "$out/run/parameters.xml" \
  || { echo "FAIL: parameters.xml does not hold the new solver"; exit 1; }
/usr/bin/python3 - "$out/run/steps.csv" "$step" <<'PY' || exit 1
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if int(r["step"]) > int(sys.argv[2])]
bad = [r["step"] for r in rows if r["ppe_converged"] != "1" or int(r["ppe_iterations"]) < 1]
print(f"steps after the checkpoint: {len(rows)}, PPE iterations {[int(r['ppe_iterations']) for r in rows]}")
if len(rows) != 10 or bad:
    print(f"FAIL: expected 10 converged steps with iterations, not converged or none at {bad}")
    sys.exit(1)
PY
orig="$(dirname "$(dirname "$ckpt")")/probes.csv"
rows=$((step + 1))  # the header and one row a step
head -n "$rows" "$orig" | cmp -s - <(head -n "$rows" "$out/run/probes.csv") \
  || { echo "FAIL: probes.csv's first $step rows are not the original run's"; exit 1; }
[ "$(wc -l < "$out/run/probes.csv")" = $((rows + 10)) ] || { echo "FAIL: probes.csv does not hold $step + 10 rows"; exit 1; }
echo "probes.csv: the checkpoint's $step rows as the original run wrote them, then 10"
"$bin" --restart "$out/run" --scheme "$src/input/schemes/mps.xml" > "$out/refused.log" 2>&1
rc=$?
cat "$out/refused.log"
[ "$rc" = 2 ] || { echo "FAIL: a scheme file on a restart ended with $rc, not 2"; exit 1; }
grep -q 'a restart cannot change the scene or the method: "Scheme/' "$out/refused.log" \
  || { echo "FAIL: the refusal does not name the scheme entry"; exit 1; }
echo PASS

#!/usr/bin/env bash
# A signal to one rank stops every rank at the end of the same step, with the last snapshot, the probes and the
# summary written:  mpi_signal.sh MPIEXEC MPSFLOW CASE.xml OUTDIR
# Starts the case on 2 ranks, waits for 20 steps in steps.csv, sends SIGTERM to rank 1 only (not to mpirun,
# which would forward it to every rank), then requires: every rank gone within 60 s, summary.json saying
# "interrupted by signal 15", a final snapshot in the XDMF index past the first one.
set -uo pipefail
MPIEXEC="$1"; MPSFLOW="$2"; CASE="$3"; OUT="$4"
rm -rf "$OUT"
"$MPIEXEC" -np 2 --oversubscribe --bind-to none "$MPSFLOW" "$CASE" --set "Output/Directory=$OUT" \
  --set "Time/End Time=100" --set "Output/Snapshot Interval=0" > "$OUT.log" 2>&1 &
launcher=$!
for _ in $(seq 600); do
  [ -f "$OUT/steps.csv" ] && [ "$(wc -l < "$OUT/steps.csv")" -gt 20 ] && break
  sleep 0.1
done
# The ranks are the launcher's mpsflow children; rank 1 is the one whose environment says so.
victim=""
for pid in $(pgrep -f "$MPSFLOW .*Output/Directory=$OUT"); do
  if tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then victim=$pid; fi
done
if [ -z "$victim" ]; then echo "FAIL: rank 1 not found"; kill "$launcher"; exit 1; fi
kill -TERM "$victim"
for _ in $(seq 600); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$launcher" 2>/dev/null; then echo "FAIL: the ranks did not stop within 60 s"; kill -9 "$launcher"; exit 1; fi
status=$(/usr/bin/python3 -c "import json,sys; print(json.load(open('$OUT/summary.json'))['status'])")
echo "summary status: $status"
case "$status" in *"interrupted by signal 15"*) ;; *) echo "FAIL: not stopped by the signal"; exit 1;; esac
snaps=$(grep -c '<Grid Name="step"' "$OUT/particles.xdmf" || true)
echo "snapshots in the index: $snaps"
[ "$snaps" -ge 2 ] || { echo "FAIL: no final snapshot"; exit 1; }
echo "PASS: rank 1 got SIGTERM, every rank stopped at step $(tail -n 1 "$OUT/steps.csv" | cut -d, -f1) with everything written"

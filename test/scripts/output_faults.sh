#!/usr/bin/env bash
# Faults of the output, each on the 3D excited tank (checkpoints every 0.05 s):
#  1. a file size limit reached mid-run (prlimit lowers RLIMIT_FSIZE of the running process, as ulimit -f would
#     for a new one; a full disk fails the same writes): the run ends with a message naming the file, the last
#     good checkpoint stays whole, and a restart from it reaches the straight run's final state (bitwise);
#  2. the output directory removed mid-run: the run ends with a message, no hang;
#  3. a second SIGINT during a PPE solve that would take minutes: the run stops at once (exit 130), the files
#     it leaves parse, and the newest checkpoint continues the run to the straight run's final state.
#   output_faults.sh MPSFLOW_BINARY SOURCE_DIR OUT_DIR
set -uo pipefail
bin="$1"; src="$2"; out="$3"
py=/usr/bin/python3
case_args=("$src/input/hydrostatic/excited-tank-3d.xml" --set "Time/End Time=0.245" --set "Output/Snapshot Interval=0.02"
           --set "Output/Checkpoint Interval=0.05" --set "Output/Progress Interval=600")
rm -rf "$out"; mkdir -p "$out"
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
wait_for() {  # wait_for FILE PID: until FILE exists or the process ends
  for _ in $(seq 1 1200); do [ -e "$1" ] && return 0; kill -0 "$2" 2>/dev/null || return 1; sleep 0.05; done; return 1
}
same_as_straight() { $py "$src/test/scripts/check_restart.py" "$out/straight" "$1" > "$1.compare.log" 2>&1 && tail -n 1 "$1.compare.log" | grep -q PASS; }

"$bin" "${case_args[@]}" --set "Output/Directory=$out/straight" > "$out/straight.log" 2>&1
check "the straight run completes" "grep -q completed '$out/straight.log'"

# 1. file size limit
r="$out/size-limit"
"$bin" "${case_args[@]}" --set "Output/Directory=$r" > "$r.log" 2>&1 &
pid=$!
wait_for "$r/checkpoints/checkpoint-0000000050.h5" $pid
limit=$(( $(stat -c %s "$r/steps.csv") + 2000 ))
prlimit --pid $pid --fsize=$limit:$limit
wait $pid; rc=$?
echo "   file size limit set to $limit bytes after the checkpoint of step 50; the run said:"
grep -E "^mpsflow:" "$r.log" | sed 's/^/     /'
check "size limit: the run ends with an error naming the file it could not write (rc $rc)" \
      "[ $rc -eq 1 ] && grep -Eq 'cannot write .*(File too large|file size limit)' '$r.log'"
check "size limit: the checkpoint of step 50 is whole" "$py -c \"import h5py; h5py.File('$r/checkpoints/checkpoint-0000000050.h5')['position'][:]\""
"$bin" --restart "$r" > "$r.restart.log" 2>&1
check "size limit: restarted from the newest whole checkpoint ($(sed -n 's/.*checkpoint-0*\([0-9]*\)\.h5 at step.*/step \1/p' "$r.restart.log")), completed" "grep -q completed '$r.restart.log'"
check "size limit: the same final state, probes and logs as the straight run (bitwise)" "same_as_straight '$r'"

# 2. the output directory vanishes
r="$out/vanished"
"$bin" "${case_args[@]}" --set "Output/Directory=$r" > "$r.log" 2>&1 &
pid=$!
wait_for "$r/checkpoints/checkpoint-0000000050.h5" $pid
rm -rf "$r"
start=$(date +%s%3N)
wait $pid; rc=$?
echo "   the run said: $(grep -E '^mpsflow:' "$r.log" | head -n 3 | tr '\n' ' ')"
check "vanished directory: the run ends at once with a message (rc $rc, $(( $(date +%s%3N) - start )) ms after)" \
      "[ $rc -eq 1 ] && grep -q 'vanished at step' '$r.log'"

# 3. a second SIGINT during a long solve: 50 normal steps, then a restart whose PPE would not converge for minutes
r="$out/second-sigint"
"$bin" "${case_args[@]}" --set "Time/Maximum Steps=50" --set "Output/Directory=$r" > "$r.log" 2>&1
# Jacobi-preconditioned fixed-point iteration stalls at round-off and never reaches 1e-30: the first solve
# would run 10^7 iterations (minutes).
"$bin" --restart "$r" --set "Time/Maximum Steps=-1" --set "Linear Solver/Solver=Fixed Point" \
  --set "Linear Solver/Solver Parameters/Convergence Tolerance=1e-30" \
  --set "Linear Solver/Solver Parameters/Maximum Iterations=10000000" > "$r.slow.log" 2>&1 &
pid=$!
sleep 2
kill -INT $pid; sleep 0.5
kill -0 $pid 2>/dev/null && first_pending=yes || first_pending=no
kill -INT $pid
start=$(date +%s%3N)
wait $pid; rc=$?
took=$(( $(date +%s%3N) - start ))  # ms
echo "   the run said: $(grep -E 'mpsflow:' "$r.slow.log" | tail -n 1)"
check "second SIGINT: the first one waited for the step's end (still running 0.5 s later: $first_pending)" "[ $first_pending = yes ]"
check "second SIGINT: stopped at once (rc $rc, $took ms after it)" "[ $rc -eq 130 ] && [ $took -lt 2000 ]"
check "second SIGINT: steps.csv, probes.csv and the XDMF index parse, every snapshot it names opens" \
      "$py '$src/test/scripts/check_leftovers.py' '$r'"
"$bin" --restart "$r" --set "Time/Maximum Steps=-1" > "$r.restart.log" 2>&1
check "second SIGINT: the newest checkpoint continues the run ($(sed -n 's/.*checkpoint-0*\([0-9]*\)\.h5 at step.*/step \1/p' "$r.restart.log")) to the straight run's final state" \
      "grep -q completed '$r.restart.log' && same_as_straight '$r'"
[ $fail -eq 0 ] && echo PASS || echo FAIL
exit $fail

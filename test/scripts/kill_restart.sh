#!/usr/bin/env bash
# kill -9 and restart: a run killed after a checkpoint, and runs killed inside a checkpoint write (the test-only
# fault hook MPSFLOW_TEST_FAULT), each restarted from what is on disk, must reach the same final state as the
# run made straight (bitwise: same build, same thread count); what a killed run leaves (probes.csv, steps.csv,
# the XDMF index and the snapshots it names) must parse.
#   kill_restart.sh MPSFLOW_BINARY SOURCE_DIR OUT_DIR
set -uo pipefail
bin="$1"; src="$2"; out="$3"
py=/usr/bin/python3
case_args=("$src/input/hydrostatic/excited-tank-3d.xml" --set "Time/End Time=0.245" --set "Output/Snapshot Interval=0.02"
           --set "Output/Checkpoint Interval=0.05" --set "Output/Progress Interval=600")
rm -rf "$out"; mkdir -p "$out"
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }

"$bin" "${case_args[@]}" --set "Output/Directory=$out/straight" > "$out/straight.log" 2>&1
check "the straight run completes" "grep -q completed '$out/straight.log'"

# What a killed run leaves must open: every probes.csv and steps.csv row whole, the index and its files.
leftovers_parse() { $py "$src/test/scripts/check_leftovers.py" "$1"; }

# 1. SIGKILL from outside once the checkpoint of step 100 is on disk.
run="$out/killed"
"$bin" "${case_args[@]}" --set "Output/Directory=$run" > "$run.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -e "$run/checkpoints/checkpoint-0000000100.h5" ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
check "killed (SIGKILL) after the checkpoint of step 100, before the end" "! grep -q completed '$run.log'"
echo "   killed at: $(tail -n 1 "$run/steps.csv" | cut -d, -f1,2) (step, t); checkpoints: $(ls "$run/checkpoints" | tr '\n' ' ')"
check "what the killed run left parses" "leftovers_parse '$run'"

# 2 and 3. Killed by the fault hook inside the second checkpoint write (step 100): after the temporary file
# is complete and before its rename, and halfway through it (a torn temporary file).
for fault in checkpoint-before-rename checkpoint-torn; do
  r="$out/$fault"
  MPSFLOW_TEST_FAULT="$fault:2" "$bin" "${case_args[@]}" --set "Output/Directory=$r" > "$r.log" 2>&1
  rc=$?
  check "$fault: the run died inside its 2nd checkpoint write (rc $rc)" "[ $rc -ne 0 ] && grep -q 'MPSFLOW_TEST_FAULT' '$r.log'"
  check "$fault: the temporary file is on disk, the checkpoint of step 50 whole" \
        "[ -e '$r/checkpoints/checkpoint-0000000100.h5.tmp' ] && [ ! -e '$r/checkpoints/checkpoint-0000000100.h5' ] && $py -c \"import h5py; h5py.File('$r/checkpoints/checkpoint-0000000050.h5')['position'][:]\""
  check "$fault: what the killed run left parses" "leftovers_parse '$r'"
done

# Each restarted from the newest checkpoint on disk (--restart RUN), to the end.
for r in "$out/killed" "$out/checkpoint-before-rename" "$out/checkpoint-torn"; do
  "$bin" --restart "$r" > "$r.restart.log" 2>&1
  check "$(basename "$r"): restarted ($(sed -n 's/^mpsflow: restart from .*checkpoint-0*\([0-9]*\)\.h5 at step.*/step \1/p' "$r.restart.log")) and completed" \
        "grep -q completed '$r.restart.log'"
  check "$(basename "$r"): no temporary file left" "[ -z \"\$(ls '$r/checkpoints' | grep tmp)\" ]"
  $py "$src/test/scripts/check_restart.py" "$out/straight" "$r" > "$r.compare.log" 2>&1
  check "$(basename "$r"): the same final state, probes and logs as the straight run (bitwise)" "tail -n 1 '$r.compare.log' | grep -q PASS"
  grep -E "position|pressure|probes.csv values|steps.csv:" "$r.compare.log" | sed 's/^/   /'
done
[ $fail -eq 0 ] && echo PASS || echo FAIL
exit $fail

#!/usr/bin/env bash
# A run made straight against the same run stopped at a checkpoint and restarted:
#   restart_equivalence.sh BIN SOURCE_DIR OUT TOTAL_STEPS FIRST_STEPS TOL RANKS_FIRST RANKS_RESTART CASE_ARGS...
# The straight run takes TOTAL_STEPS on one rank; the other stops after FIRST_STEPS (its final checkpoint) on
# RANKS_FIRST ranks and is restarted from it on RANKS_RESTART ranks to TOTAL_STEPS. test/scripts/check_restart.py
# compares them with TOL (0: bitwise). Ranks above 1 run under mpirun (MPIEXEC, default mpirun).
set -uo pipefail
bin="$1"; src="$2"; out="$3"; total="$4"; first="$5"; tol="$6"; np_first="$7"; np_restart="$8"; shift 8
launch() { if [ "$1" -gt 1 ]; then echo "${MPIEXEC:-mpirun} -np $1 --oversubscribe --bind-to none"; fi; }
rm -rf "$out"; mkdir -p "$out"
"$bin" "$@" --set "Time/Maximum Steps=$total" --set "Output/Directory=$out/straight" > "$out/straight.log" 2>&1 \
  || { tail -n 3 "$out/straight.log"; echo FAIL; exit 1; }
$(launch "$np_first") "$bin" "$@" --set "Time/Maximum Steps=$first" --set "Output/Directory=$out/restarted" \
  > "$out/first.log" 2>&1 || { tail -n 3 "$out/first.log"; echo FAIL; exit 1; }
ckpt=$(printf '%s/restarted/checkpoints/checkpoint-%010d.h5' "$out" "$first")
[ -e "$ckpt" ] || { echo "FAIL: no checkpoint $ckpt"; exit 1; }
$(launch "$np_restart") "$bin" --restart "$ckpt" --set "Time/Maximum Steps=$total" > "$out/restart.log" 2>&1 \
  || { tail -n 3 "$out/restart.log"; echo FAIL; exit 1; }
echo "straight: $(tail -n 1 "$out/straight.log")"
echo "first part on $np_first rank(s): $(tail -n 1 "$out/first.log")"
echo "restart on $np_restart rank(s): $(grep 'restart from' "$out/restart.log")"
echo "   $(tail -n 1 "$out/restart.log")"
/usr/bin/python3 "$src/test/scripts/check_restart.py" "$out/straight" "$out/restarted" --tol "$tol"

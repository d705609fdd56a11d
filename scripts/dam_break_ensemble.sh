#!/usr/bin/env bash
# The 2D dam break (input/dambreak/column-2d.xml, to t sqrt(g/a) = 10) run several times with the same scheme,
# each with another Verlet skin: the lists are exact in every run (ctest verlet_dam_break_2d checks them against
# brute force), but between rebuilds the particles keep their order, so each skin sums every pair loop in another
# order: an ensemble of round-off perturbations of one run. One line per run (how it ended, the front's largest
# error against Martin & Moyce up to the wall), then how many survived.
#   bash scripts/dam_break_ensemble.sh NAME [mpsflow options...]
# e.g. bash scripts/dam_break_ensemble.sh ds+collisions --set Scheme/Collision/Enabled=true
# Skins: SKINS="0 0.3 0.4 0.5 0.8 1.0 1.5" (the default); output in out/dam-break-ensemble/NAME-skinS.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
NAME="$1"; shift
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
ROOT=out/dam-break-ensemble
mkdir -p "$ROOT"
ok=0; all=0
for s in ${SKINS:-0 0.3 0.4 0.5 0.8 1.0 1.5}; do
  d="$ROOT/$NAME-skin$s"
  "$MPSFLOW" input/dambreak/column-2d.xml "$@" --set "Neighbor Search/Skin=$s" --set "Output/Snapshot Interval=0.05" \
    --set "Output/Directory=$d" > "$d.log" 2>&1
  rc=$?
  all=$((all + 1)); [ $rc -eq 0 ] && ok=$((ok + 1))
  front=$(/usr/bin/python3 scripts/surge_front.py "$d" 2>/dev/null | tail -n 1 | sed 's/.*up to the wall: \([0-9.]*\).*/\1/')
  printf '%-18s skin %-4s %s | front error %s\n' "$NAME" "$s" "$(tail -n 1 "$d.log" | cut -c1-120)" "$front"
done
echo "$NAME: $ok of $all runs reached t sqrt(g/a) = 10"

#!/usr/bin/env bash
# Runs the excited hydrostatic tank for the four schemes and both starts, each as the case is (gradient
# re = 2.1 d0) and with input/hydrostatic/lattice-stable-gradient.xml (re = 1.45 d0, collisions), then makes the
# figures and the table of doc/validation.md; with --convergence also MPS-HS-HL and CMPS-HS-HL (the latter with
# the overlay) at d0 = 0.02, 0.01, 0.005 m.
# The convergence runs keep dt / d0 at the paper's 1 ms per cm: CMPS's pair forces are explicit springs whose
# frequency grows as sqrt(p) / d0 (doc/theory.md), and at d0 = 0.005 m with dt = 1 ms CMPS-HS-HL blows up in
# 10 steps. END_TIME = 0 runs the convergence part only.
#   bash scripts/validate_hydrostatic.sh [END_TIME] [--convergence]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
END="${1:-0.6}"
MPSFLOW="${MPSFLOW_BUILD:-$here/build}/apps/mpsflow"
ROOT=out/validation/hydrostatic
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND="${OMP_PROC_BIND:-spread}" OMP_PLACES="${OMP_PLACES:-threads}"
[ "$END" = 0 ] || for scheme in mps cmps-hs cmps-hs-hl mps-hs-hl; do
  for start in regular irregular; do
    perturb=false; [ "$start" = irregular ] && perturb=true
    for variant in "" -lattice; do
      overlay=(); [ -n "$variant" ] && overlay=(--overlay input/hydrostatic/lattice-stable-gradient.xml)
      run="$ROOT/$scheme-$start$variant"
      echo "== $scheme $start$variant"
      "$MPSFLOW" input/hydrostatic/excited-tank-3d.xml --scheme "input/schemes/$scheme.xml" "${overlay[@]}" \
        --set "Time/End Time=$END" --set "Scene/Perturbation/Enabled=$perturb" \
        --set "Output/Directory=$run" --set "Output/Snapshot Interval=0.005" \
        --set "Output/Progress Interval=60" | tail -n 1 || echo "   (run stopped: see $run/summary.json)"
    done
  done
done
[ "$END" = 0 ] || /usr/bin/python3 scripts/plot_hydrostatic.py "$ROOT" doc/figures
if [ "${2:-}" = "--convergence" ]; then
  for scheme in mps-hs-hl cmps-hs-hl; do
    overlay=(); [ "$scheme" = cmps-hs-hl ] && overlay=(--overlay input/hydrostatic/lattice-stable-gradient.xml)
    for d0 in 0.02 0.01 0.005; do
      dt=$(/usr/bin/python3 -c "print($d0 * 0.1)")
      echo "== convergence $scheme d0 = $d0, dt = $dt"
      "$MPSFLOW" input/hydrostatic/excited-tank-3d.xml --scheme "input/schemes/$scheme.xml" "${overlay[@]}" \
        --set "Scene/Particle Spacing=$d0" --set "Time/Time Step=$dt" --set "Time/End Time=0.245" \
        --set "Output/Progress Interval=60" \
        --set "Output/Directory=$ROOT/convergence-$scheme-$d0" --set "Output/Snapshot Interval=0" | tail -n 1 || true
      /usr/bin/python3 scripts/check_hydrostatic.py "$ROOT/convergence-$scheme-$d0" --until 0.245 --no-plot
      /usr/bin/python3 scripts/check_hydrostatic.py "$ROOT/convergence-$scheme-$d0" --until 0.08 --no-plot
    done
  done
fi

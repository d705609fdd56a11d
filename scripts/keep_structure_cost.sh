#!/usr/bin/env bash
# What keeping the PPE's structure between steps ("Linear Solver/Keep Structure", LinearSolver) saves: each case
# and solver preset with Keep Structure true and false, alternating, REPEAT rounds; medians over steps 2..STEPS of
# each run, then over the rounds, of the Tpetra matrix, the preconditioner's set-up, the solve and the whole step,
# and the share of steps that kept the structure. Cases: the 3D tank at rest at d0 = 5 mm (dt 0.5 ms), whose
# pattern stays, with each preset, and SPHERIC Test 2 at d0 = 0.02 m (the case's scheme and solver: CG + Jacobi,
# tolerance 1e-6), whose pattern changes at nearly every step.
#   bash scripts/keep_structure_cost.sh [REPEAT] [STEPS] [PRESETS...]   (default 3 60 cg-jacobi cg-chebyshev cg-riluk-kk cg-muelu cg-muelu-rp)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
REPEAT="${1:-3}"; STEPS="${2:-60}"; shift 2 || true
PRESETS=("$@"); [ ${#PRESETS[@]} -eq 0 ] && PRESETS=(cg-jacobi cg-chebyshev cg-riluk-kk cg-muelu cg-muelu-rp)
MPSFLOW="${MPSFLOW:-$here/build/apps/mpsflow}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND=spread OMP_PLACES=threads
out=out/keep-structure-cost
tank=(input/hydrostatic/excited-tank-3d.xml --set Scene/Gravity/Type=constant --set "Scene/Particle Spacing=0.005"
      --set "Time/Time Step=0.0005")
dam=(input/dambreak/spheric-test2.xml)
for r in $(seq "$REPEAT"); do
  for case in tank dam; do
    presets=("${PRESETS[@]}"); [ "$case" = dam ] && presets=(case)  # the dam break: its own solver
    for preset in "${presets[@]}"; do
      for keep in true false; do
        args=("${tank[@]}" --solver "input/solvers/$preset.xml"); [ "$case" = dam ] && args=("${dam[@]}")
        "$MPSFLOW" "${args[@]}" --set "Linear Solver/Keep Structure=$keep" \
          --set "Time/Maximum Steps=$STEPS" --set "Output/Snapshot Interval=0" \
          --set "Output/Directory=$out/$case-$preset-$keep-$r" > /dev/null
      done
    done
  done
done
/usr/bin/python3 - "$out" "$REPEAT" "${PRESETS[@]}" <<'PY'
import csv, statistics as st, sys
out, rep, presets = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
cols = ["t_matrix", "t_preconditioner", "t_solve", "t_step"]
print("| case | preset | Keep Structure | kept | PPE it | matrix [s] | preconditioner [s] | solve [s] | step [s] | step of each run [s] |")
print("|---|---|---|---|---|---|---|---|---|---|")
for case in ("tank", "dam"):
    for preset in (presets if case == "tank" else ["case"]):
        steps = {}
        for keep in ("true", "false"):
            runs = [list(csv.DictReader(open(f"{out}/{case}-{preset}-{keep}-{r}/steps.csv")))[1:] for r in range(1, rep + 1)]
            med = {c: st.median(st.median(float(x[c]) for x in rows) for rows in runs) for c in cols}
            kept = sum(int(x["structure_kept"]) for x in runs[0]) / len(runs[0])
            its = st.median(float(x["ppe_iterations"]) for x in runs[0])
            each = ", ".join("%.4f" % st.median(float(x["t_step"]) for x in rows) for rows in runs)
            steps[keep] = med["t_step"]
            print(f"| {case} | {preset} | {keep} | {100 * kept:.0f} % | {its:.0f} | {med['t_matrix']:.5f} | "
                  f"{med['t_preconditioner']:.5f} | {med['t_solve']:.4f} | {med['t_step']:.4f} | {each} |")
        print(f"|  |  | kept / rebuilt (step) | {steps['true'] / steps['false']:.3f} |  |  |  |  |  |  |")
PY

"""Table and log-log figure of scripts/cost_vs_n.sh's runs: median per step over steps 2.. of each run.

  cost_vs_n.py ROOT [MORE_ROOTS...]
With several roots (repeats of the same runs, e.g. ROOT=out/rep1 ... of scripts/cost_vs_n.sh) each entry is the
median over the runs found for it, and the "runs" column says how many; the CSV and the figure go to ROOT.
"""
import csv, glob, json, os, statistics, sys

root = sys.argv[1]
runs = []
for summary in sorted(p for r in sys.argv[1:] for p in glob.glob(os.path.join(r, "*", "summary.json"))):
    d = os.path.dirname(summary)
    case, d0, preset = os.path.basename(d).split("-", 2)
    s = json.load(open(summary))
    steps = list(csv.DictReader(open(os.path.join(d, "steps.csv"))))[1:]  # step 1: first touch, cold guess
    if not steps:
        continue
    med = lambda c: statistics.median(float(r[c]) for r in steps)
    ok = all(r["ppe_converged"] in ("1", "true") for r in steps)
    N = s["particles"]["total"]
    setup = med("t_pinning") + med("t_assembly") + med("t_matrix")
    runs.append(dict(case=case, d0=float(d0), preset=preset, N=N, unknowns=int(med("unknowns")),
                     iterations=med("ppe_iterations"), t_preconditioner=med("t_preconditioner"),
                     t_solve=med("t_solve"), t_setup=setup, t_step=med("t_step"), converged=ok,
                     status=s.get("status", "?")))
rows = []
for key in sorted({(r["case"], r["d0"], r["preset"]) for r in runs}):
    same = [r for r in runs if (r["case"], r["d0"], r["preset"]) == key]
    row = dict(same[0])
    for c in ("iterations", "t_preconditioner", "t_solve", "t_setup", "t_step"):
        row[c] = statistics.median(r[c] for r in same)
    row["converged"] = all(r["converged"] for r in same)
    row["status"] = ",".join(sorted({r["status"] for r in same}))
    row["runs"] = len(same)
    rows.append(row)
rows.sort(key=lambda r: (r["case"], r["N"], r["preset"]))
with open(os.path.join(root, "cost_vs_n.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)
print("| case | d0 [m] | particles | unknowns | preset | runs | PPE it | preconditioner [s] | solve [s] | PPE set-up [s] "
      "| step [s] | step per particle [us] | solve per unknown [us] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    flag = "" if r["converged"] else " (not converged)"
    if r["status"] != "completed":  # a run that failed before its last step: its medians are of fewer steps
        flag += " (%s)" % r["status"].split(":")[0]
    print("| %s | %g | %d | %d | %s | %d | %g%s | %.4f | %.4f | %.4f | %.4f | %.3f | %.3f |" % (
        r["case"], r["d0"], r["N"], r["unknowns"], r["preset"], r["runs"], r["iterations"], flag, r["t_preconditioner"],
        r["t_solve"], r["t_setup"], r["t_step"], 1e6 * r["t_step"] / r["N"],
        1e6 * (r["t_solve"] + r["t_preconditioner"]) / max(r["unknowns"], 1)))
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
cases = sorted({r["case"] for r in rows})
fig, ax = plt.subplots(2, len(cases), figsize=(5.5 * len(cases), 8), squeeze=False)
for k, case in enumerate(cases):
    for preset in sorted({r["preset"] for r in rows}):
        rs = [r for r in rows if r["case"] == case and r["preset"] == preset]
        if not rs:
            continue
        N = [r["N"] for r in rs]
        ax[0][k].loglog(N, [1e6 * r["t_step"] / r["N"] for r in rs], "o-", label=preset)
        ax[1][k].loglog(N, [r["iterations"] for r in rs], "o-", label=preset)
    ax[0][k].set_title({"tank": "excited tank 3D", "spheric": "SPHERIC Test 2"}.get(case, case))
    ax[0][k].set_ylabel("whole step per particle [us]")
    ax[1][k].set_ylabel("PPE iterations per step")
    for a in ax[:, k]:
        a.set_xlabel("particles N")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(root, "cost_vs_n.png"), dpi=110)
print("figure:", os.path.join(root, "cost_vs_n.png"))

#!/usr/bin/python3
"""Speed against error: runs a matrix of (case x scheme x resolution x solver preset x tolerance), writes
OUT/benchmark.csv and OUT/benchmark.png (wall time against error, Pareto front marked).

Cases and their error:
  hydrostatic  the excited tank to t = 0.245 s; RMS of p_A against the analytical pressure / (rho g h_A)
  dambreak     SPHERIC Test 2 (coarse overlay by default) to t = 1.0 s; RMS of the 5 ms mean of P1 against MARIN,
               divided by the measured P1 peak, plus the mean over H1..H3 of RMS height error / 0.1 m
               (the two added: a single figure of merit; both parts are in the CSV)
  error_vs_finest  the same figure against the finest run of the same case and scheme (smallest d0, then the
               tightest tolerance) in place of the analytical pressure or the MARIN data

  scripts/benchmark.py OUT [--cases hydrostatic,dambreak] [--schemes mps-hs-hl,cmps-hs-hl]
      [--d0-hydrostatic 0.02,0.01] [--d0-dambreak 0.05,0.04] [--presets cg-jacobi,cg-chebyshev] [--tolerances 1e-4,1e-6,1e-8] [--mpsflow build/apps/mpsflow]

Wall-time figures depend on the machine and its load: the CSV keeps the machine's thread count beside them.
"""
import argparse
import csv
import itertools
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_hydrostatic import analytical, parameters, read_probe, rms_error  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")


def run_case(args, case, scheme, d0, preset, tol, outdir):
    if case == "hydrostatic":
        cmd = [args.mpsflow, os.path.join(ROOT, "input/hydrostatic/excited-tank-3d.xml"), "--set", "Time/End Time=0.245"]
    else:
        cmd = [args.mpsflow, os.path.join(ROOT, "input/dambreak/spheric-test2.xml"), "--overlay",
               os.path.join(ROOT, "input/dambreak/coarse.xml")]
    cmd += ["--scheme", os.path.join(ROOT, "input/schemes/%s.xml" % scheme)]
    if case == "dambreak":
        # After the scheme file (later entries win): the collisions and the gradient's own term in the PPE, as the
        # case and its coarse ctests run them; the scheme files alone blow up after the box impact (doc/validation.md)
        cmd += ["--set", "Scheme/Collision/Enabled=true", "--set",
                "Scheme/%s Offset In PPE=true" % ("CMPS" if scheme.startswith("cmps") else "Standard")]
    cmd += ["--solver", os.path.join(ROOT, "input/solvers/%s.xml" % preset),
            "--set", "Scene/Particle Spacing=%g" % d0,
            "--set", "Linear Solver/Solver Parameters/Convergence Tolerance=%g" % tol,
            "--set", "Output/Snapshot Interval=0", "--set", "Output/Progress Interval=1000",
            "--set", "Output/Directory=%s" % outdir]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    summary = json.load(open(os.path.join(outdir, "summary.json")))
    return proc.returncode, summary


def error_of(case, outdir):
    if case == "hydrostatic":
        prm = parameters(os.path.join(outdir, "parameters.xml"))
        exact, scale = analytical(prm)
        t, p = read_probe(os.path.join(outdir, "probes.csv"))
        return rms_error(t, p, exact, scale, 0.245), "", ""
    import compare_spheric as cs
    sim = cs.run_series(outdir)
    p1, h = dambreak_error(sim, cs.experiment(cs.DATA), "P1", min(1.0, float(sim["time"][-1])))
    return p1 + h, p1, h


def dambreak_error(sim, ref, ref_p1, until):
    """(RMS of the 5 ms mean of P1 against ref[ref_p1] / the measured P1 peak 11,239 Pa, mean RMS of H1..H3
    against ref / 0.1 m) over t <= until."""
    import compare_spheric as cs
    p1 = cs.rms_against(sim["time"], sim["P1_smooth"], ref["time"], ref[ref_p1], until) / 11239.0
    h = sum(cs.rms_against(sim["time"], sim[g], ref["time"], ref[g], until) for g in ("H1", "H2", "H3")) / 3 / 0.1
    return p1, h


def error_between(case, outdir, refdir):
    """The same figure of merit as error_of, with the reference run's probe series in place of the exact
    pressure (hydrostatic) or the MARIN data (dam break)."""
    import numpy as np
    import compare_spheric as cs
    if case == "hydrostatic":
        prm = parameters(os.path.join(refdir, "parameters.xml"))
        _, scale = analytical(prm)
        t, p = (np.array(v) for v in read_probe(os.path.join(outdir, "probes.csv")))
        tr, pr = (np.array(v) for v in read_probe(os.path.join(refdir, "probes.csv")))
        return cs.rms_against(t, p, tr, pr, min(0.245, tr[-1])) / scale
    sim, ref = cs.run_series(outdir), cs.run_series(refdir)
    p1, h = dambreak_error(sim, ref, "P1_smooth", min(1.0, float(sim["time"][-1]), float(ref["time"][-1])))
    return p1 + h


def add_error_against_finest(out, rows):
    """error_vs_finest: each run against the finest run of its case and scheme (smallest d0, then tightest
    tolerance, a completed run), which gets 0; the reference's name is in finest_run."""
    for key in sorted(set((r["case"], r["scheme"]) for r in rows)):
        group = [r for r in rows if (r["case"], r["scheme"]) == key]
        done = [r for r in group if r["status"] == "completed"]
        if not done:
            continue
        ref = min(done, key=lambda r: (r["d0"], r["tolerance"]))
        for r in group:
            r["finest_run"] = ref["name"]
            r["error_vs_finest"] = (error_between(r["case"], os.path.join(out, "runs", r["name"]),
                                                  os.path.join(out, "runs", ref["name"]))
                                    if r["status"] == "completed" else "")


def write_csv(out, rows):
    with open(os.path.join(out, "benchmark.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def pareto(points):
    """Indices of the points no other point beats in both time and error."""
    front = []
    for i, (ti, ei) in enumerate(points):
        if not any((tj <= ti and ej <= ei) and (tj < ti or ej < ei) for j, (tj, ej) in enumerate(points) if j != i):
            front.append(i)
    return front


def plot(rows, path):
    """Wall time against error, one panel per case. Colour: scheme; marker: preset; filled: the tightest
    tolerance of the matrix, hollow: looser; size: d0 (larger = finer). The Pareto front is a dashed line through
    ringed points, numbered, and the numbers are keyed below the panel (so that no label overlaps a point or another
    label); every other point is named by its style alone (legend)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    cases = sorted(set(r["case"] for r in rows))
    schemes = sorted(set(r["scheme"] for r in rows))
    presets = sorted(set(r["preset"] for r in rows))
    colours = dict(zip(schemes, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]))
    markers = dict(zip(presets, ["o", "s", "^", "D", "v"]))
    tightest = min(float(r["tolerance"]) for r in rows)
    fig, axes = plt.subplots(1, len(cases), figsize=(6.5 * len(cases), 6.2), squeeze=False)
    for ax, case in zip(axes[0], cases):
        sel = [r for r in rows if r["case"] == case and r["status"] == "completed" and r["error"] == r["error"]]
        d0s = sorted(set(float(r["d0"]) for r in sel), reverse=True)
        size = {d: 25 + 50 * k for k, d in enumerate(d0s)}
        for r in sel:
            c = colours[r["scheme"]]
            filled = float(r["tolerance"]) == tightest
            ax.scatter(float(r["wall_seconds"]), float(r["error"]), s=size[float(r["d0"])], marker=markers[r["preset"]],
                       facecolors=c if filled else "none", edgecolors=c, linewidths=1.2, alpha=0.8)
        pts = [(float(r["wall_seconds"]), float(r["error"])) for r in sel]
        on_front = sorted(pareto(pts), key=lambda i: pts[i][0])
        if on_front:
            ax.plot([pts[i][0] for i in on_front], [pts[i][1] for i in on_front], "k--", lw=1, zorder=0)
            ax.scatter([pts[i][0] for i in on_front], [pts[i][1] for i in on_front], s=160, facecolors="none",
                       edgecolors="k", linewidths=0.8)
            keys = []
            for k, i in enumerate(on_front):
                r = sel[i]
                ax.annotate(str(k + 1), pts[i], xytext=(7, 7 if k % 2 == 0 else -12), textcoords="offset points",
                            fontsize=8, weight="bold")
                keys.append("%d: %s d0=%g %s tol %g" % (k + 1, r["scheme"], float(r["d0"]), r["preset"],
                                                        float(r["tolerance"])))
            ax.text(0.0, -0.14, "Pareto front (ringed):\n" + "\n".join(keys), transform=ax.transAxes, ha="left", va="top",
                    fontsize=7, family="monospace")  # below the panel: it hides no point
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("error")
        ax.set_title("%s (%d runs; ringed: Pareto front)" % (case, len(sel)))
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
    handles = [Line2D([], [], color=colours[s], marker="o", ls="", label=s) for s in schemes]
    handles += [Line2D([], [], color="0.3", marker=markers[p], ls="", mfc="none", label=p) for p in presets]
    handles += [Line2D([], [], color="0.3", marker="o", ls="", label="tol %g (filled)" % tightest),
                Line2D([], [], color="0.3", marker="o", ls="", mfc="none", label="looser tol (hollow)")]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=7, frameon=False,
               title="marker size: d0 (larger = finer)", title_fontsize=7)
    fig.tight_layout(rect=(0, 0.14, 1, 1))
    fig.savefig(path, dpi=130)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--cases", default="hydrostatic,dambreak")
    ap.add_argument("--schemes", default="mps-hs-hl,cmps-hs-hl")
    ap.add_argument("--d0", default=None, help="for every case (default: --d0-hydrostatic, --d0-dambreak)")
    ap.add_argument("--d0-hydrostatic", default="0.02,0.01")
    ap.add_argument("--d0-dambreak", default="0.05,0.04")
    ap.add_argument("--presets", default="cg-jacobi,cg-chebyshev,cg-riluk-kk")
    ap.add_argument("--presets-dambreak", default=None, help="presets for the dam break (default: --presets)")
    ap.add_argument("--tolerances", default="1e-4,1e-6,1e-8")
    ap.add_argument("--mpsflow", default=os.path.join(ROOT, "build/apps/mpsflow"))
    ap.add_argument("--plot-only", action="store_true", help="redraw OUT/benchmark.png from OUT/benchmark.csv")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.plot_only:
        with open(os.path.join(args.out, "benchmark.csv")) as f:
            rows = [dict(r, error=float(r["error"]) if r["error"] else float("nan")) for r in csv.DictReader(f)]
        plot(rows, os.path.join(args.out, "benchmark.png"))
        print("wrote", os.path.join(args.out, "benchmark.png"))
        return 0
    rows = []
    for case in args.cases.split(","):
        d0s = args.d0 or (args.d0_hydrostatic if case == "hydrostatic" else args.d0_dambreak)
        presets = (args.presets_dambreak if case == "dambreak" and args.presets_dambreak else args.presets)
        for scheme, d0, preset, tol in itertools.product(args.schemes.split(","), [float(x) for x in d0s.split(",")],
                                                         presets.split(","),
                                                         [float(x) for x in args.tolerances.split(",")]):
            name = "%s-%s-%g-%s-%g" % (case, scheme, d0, preset, tol)
            outdir = os.path.join(args.out, "runs", name)
            rc, s = run_case(args, case, scheme, d0, preset, tol, outdir)
            completed = s["status"].startswith("completed")
            err, part_p, part_h = error_of(case, outdir) if completed else (float("nan"), "", "")
            row = dict(name=name, case=case, scheme=scheme, d0=d0, preset=preset, tolerance=tol, status=s["status"].split(":")[0],
                       wall_seconds=s["wall_seconds"], particles=s["particles"]["total"], steps=s["steps"],
                       particle_steps_per_second=s["particle_steps_per_second"],
                       mean_ppe_iterations=s["ppe_iterations"]["mean"], solve_seconds=s["seconds"]["solve"],
                       error=err, error_p1=part_p, error_heights=part_h, threads=s["threads"],
                       error_vs_finest="", finest_run="")
            rows.append(row)
            write_csv(args.out, rows)  # after every run: an interrupted matrix keeps what it measured
            print("%-55s %-9s %8.2f s  error %.4f  (%.1f PPE it)" % (name, row["status"], row["wall_seconds"], err,
                                                                    row["mean_ppe_iterations"]))
    add_error_against_finest(args.out, rows)
    write_csv(args.out, rows)
    for r in rows:
        print("%-55s error against %s: %s" % (r["name"], r["finest_run"] or "(no completed run)",
                                              "%.4f" % r["error_vs_finest"] if r["error_vs_finest"] != "" else "-"))
    plot(rows, os.path.join(args.out, "benchmark.png"))
    print("wrote", os.path.join(args.out, "benchmark.csv"), "and benchmark.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())

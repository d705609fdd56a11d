#!/usr/bin/python3
"""Every phase of the step is a Kokkos profiling region, once per step, and pushes and pops balance.

  check_regions.py MPSFLOW TOOL_LIBRARY CASE.xml OUT_DIR [--none-in-solve] [--mpiexec MPIEXEC --ranks N]
                   [mpsflow options...]

Runs CASE for 20 steps with collisions (so that every phase of the default step runs) with the region-counting
Kokkos Tools library loaded (KOKKOS_PROFILE_LIBRARY), then reads its report. After WARMUP steps (the work arrays
kept between steps are allocated by then) no phase of the step, nor the checks and the output after it (probes,
steps.csv, and in the 2D tank a snapshot every 5 steps), may allocate a Kokkos view, except the PPE solve,
where Tpetra's matrix and vectors, Belos's work vectors and Ifpack2's set-up are made for each new sparsity
pattern (reported, not asserted). With --none-in-solve the solve may not allocate either: where the pattern stays
the same (still water), the solver keeps its structure (Linear Solver/Keep Structure), CG's iteration included.
With --ranks N the case runs on N MPI ranks (one thread each) and every rank's report is checked alike (the
distribution's exchanges, concatenations and cell sort included: they write into kept buffers).
"""
import os
import subprocess
import sys

STEPS = 20
WARMUP = 5
SOLVE = "mpsflow::step/mpsflow::step::ppe_solve"
PHASES = ["explicit", "distribute", "neighbor_search", "number_density", "source", "ppe_pinning", "ppe_assembly",
          "ppe_solve", "ppe_scatter", "correction", "collision"]


def option(extra, name):
    """The value after `name` in extra (removed with it), or None."""
    if name not in extra:
        return None
    i = extra.index(name)
    value = extra[i + 1]
    del extra[i:i + 2]
    return value


def main():
    binary, tool, case, out = sys.argv[1:5]
    extra = sys.argv[5:]
    none_in_solve = "--none-in-solve" in extra
    extra = [a for a in extra if a != "--none-in-solve"]
    mpiexec = option(extra, "--mpiexec")
    ranks = int(option(extra, "--ranks") or 1)
    os.makedirs(out, exist_ok=True)
    args = [binary, case] + extra + ["--set", "Time/Maximum Steps=%d" % STEPS, "--set", "Scheme/Collision/Enabled=true",
                                     "--set", "Output/Directory=" + os.path.join(out, "run")]
    env = dict(os.environ, KOKKOS_PROFILE_LIBRARY=tool, MPSFLOW_REGION_WARMUP=str(WARMUP))
    if ranks > 1:  # one report per rank, named by OpenMPI's rank variable
        env["OMP_NUM_THREADS"] = "1"
        template = os.path.join(out, "regions.${OMPI_COMM_WORLD_RANK}.csv")
        cmd = [mpiexec, "-np", str(ranks), "--oversubscribe", "--bind-to", "none", "sh", "-c",
               'MPSFLOW_REGION_REPORT="%s" exec "$0" "$@"' % template] + args
        reports = [os.path.join(out, "regions.%d.csv" % r) for r in range(ranks)]
    else:
        env["MPSFLOW_REGION_REPORT"] = os.path.join(out, "regions.csv")
        cmd = args
        reports = [env["MPSFLOW_REGION_REPORT"]]
    for r in reports:
        if os.path.exists(r):
            os.remove(r)
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    print(p.stdout.splitlines()[-1] if p.stdout else p.stderr)
    ok = p.returncode == 0
    for report in reports:
        if ranks > 1:
            print("rank report %s:" % report)
        ok = check_report(report, none_in_solve) and ok
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def check_report(report, none_in_solve):
    """The checks above on one rank's report: True where all hold."""
    if not os.path.exists(report):
        print("FAIL no report %s" % report)
        return False
    rows = {}
    allocs = {}
    steady = {}
    footer = ""
    for line in open(report):
        if line.startswith("# still open"):
            footer = line.strip()
        elif line.startswith("# allocations,"):
            path, count, nbytes = line.strip()[len("# allocations,"):].rsplit(",", 2)
            allocs[path] = (int(count), int(nbytes))
        elif line.startswith("# steady allocations,"):
            path, count, nbytes = line.strip()[len("# steady allocations,"):].rsplit(",", 2)
            steady[path] = (int(count), int(nbytes))
        elif not line.startswith("#"):
            path, calls, seconds = line.rsplit(",", 2)
            rows[path] = (int(calls), float(seconds))
    ok = True
    for path, (calls, seconds) in sorted(rows.items(), key=lambda r: -r[1][1]):
        print("  %-55s %5d calls %8.4f s" % (path, calls, seconds))
    for ph in PHASES:
        path = "mpsflow::step/mpsflow::step::" + ph
        calls = rows.get(path, (0, 0))[0]
        good = calls == STEPS
        ok = ok and good
        print(("ok   " if good else "FAIL ") + "%s: %d calls (one per step: %d)" % (path, calls, STEPS))
    for top in ("mpsflow::step", "mpsflow::check", "mpsflow::output"):
        calls = rows.get(top, (0, 0))[0]
        good = calls == STEPS
        ok = ok and good
        print(("ok   " if good else "FAIL ") + "%s: %d calls" % (top, calls))
    # The allocation counter (informational: the step's hot path still allocates; doc/performance.md).
    in_step = {k: v for k, v in allocs.items() if k.startswith("mpsflow::step")}
    for path, (count, nbytes) in sorted(in_step.items(), key=lambda r: -r[1][0]):
        print("  allocations %-55s %7.1f a step, %8.2f MB a step" % (path, count / STEPS, nbytes / STEPS / 1e6))
    print("  allocations in the step: %.1f a step, %.2f MB a step" % (
        sum(c for c, _ in in_step.values()) / STEPS, sum(b for _, b in in_step.values()) / STEPS / 1e6))
    # After the warm-up: none in the step's own phases; the solve's, by Trilinos region, reported.
    later = STEPS - WARMUP
    def under(path, region):  # the region itself or a region nested in it ("mpsflow::check" is not "...checkpoint")
        return path == region or path.startswith(region + "/")
    own = {k: v for k, v in steady.items()
           if any(under(k, top) for top in ("mpsflow::step", "mpsflow::check", "mpsflow::output")) and not under(k, SOLVE)}
    for path, (count, nbytes) in sorted(steady.items()):
        if under(path, SOLVE):
            print("  steady allocations %-55s %6.1f a step, %8.3f MB a step (Trilinos objects of the step's system)" % (
                path, count / later, nbytes / later / 1e6))
    good = not own
    ok = ok and good
    print(("ok   " if good else "FAIL ") + "allocations in the step's own phases, its checks and its output after step %d: %s" % (
        WARMUP, ", ".join("%s %d" % (k, c) for k, (c, _) in sorted(own.items())) or "none"))
    if none_in_solve:
        in_solve = {k: v for k, v in steady.items() if under(k, SOLVE)}
        good = not in_solve
        ok = ok and good
        print(("ok   " if good else "FAIL ") + "allocations in the PPE solve after step %d: %s" % (
            WARMUP, ", ".join("%s %d" % (k, c) for k, (c, _) in sorted(in_solve.items())) or "none"))
    balanced = footer == "# still open at finalize: 0, pops without a push: 0"
    ok = ok and balanced
    print(("ok   " if balanced else "FAIL ") + footer.lstrip("# "))
    return ok


if __name__ == "__main__":
    sys.exit(main())

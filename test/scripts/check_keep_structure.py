#!/usr/bin/python3
"""The PPE's structure kept between steps ("Linear Solver/Keep Structure") changes nothing but the time.

  check_keep_structure.py MPSFLOW OUT --min-kept F [--launch "mpirun -np 2 ..."] -- CASE ARGS...

Runs the case twice into OUT/kept and OUT/rebuilt, with Keep Structure true and false, and checks:
- probes.csv byte for byte the same, and in steps.csv every step's PPE iterations, residual, unknowns and
  Dirichlet count (the kept matrix, vectors and preconditioner solve the same systems to the bit);
- the kept run kept its structure in at least F of its steps (steps.csv `structure_kept`), so the comparison is
  of something: a stamp that never matched would pass the first check with nothing kept;
- the rebuilt run kept it in none.
With --probe-tol T (a kept structure that is not the same to the bit: MueLu with "reuse: type" updates its
hierarchy on the kept graph instead of building it anew) every probe at every step is within T of its largest
|value| instead, the unknowns and Dirichlet counts are the same at each step, and the PPE iterations within
--iteration-slack of each other.
Prints PASS or FAIL lines; exit status 1 on a failure.
"""
import argparse
import csv
import os
import shlex
import subprocess
import sys


def run(launch, mpsflow, case, out, keep):
    cmd = shlex.split(launch) + [mpsflow] + case + [
        "--set", f"Output/Directory={out}", "--set", f"Linear Solver/Keep Structure={'true' if keep else 'false'}"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    tail = (done.stdout + done.stderr).strip().splitlines()[-1:] or ["(no output)"]
    print(f"  {'kept' if keep else 'rebuilt'}: {tail[0]}")
    if done.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited with {done.returncode}")


def probes_close(kept, rebuilt, tol):
    """Every probe at every row within tol of the rebuilt run's largest |value| of that probe."""
    def read(d):
        with open(os.path.join(d, "probes.csv"), newline="") as f:
            return list(csv.reader(f))
    pk, pr = read(kept), read(rebuilt)
    good = len(pk) == len(pr) and len(pk) > 1 and pk[0] == pr[0]
    worst = 0.0
    if good:
        for c in range(1, len(pk[0])):
            ref = [float(r[c]) for r in pr[1:]]
            scale = max((abs(v) for v in ref), default=0.0) or 1.0
            worst = max([worst] + [abs(float(x[c]) - y) / scale for x, y in zip(pk[1:], ref)])
        good = worst <= tol
    print(("ok  " if good else "FAIL") + f": probes within {worst:.2e} of their scale (allowed {tol:.1e}), "
          f"{len(pk) - 1} rows")
    return good


def steps(out):
    with open(os.path.join(out, "steps.csv"), newline="") as f:
        return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mpsflow")
    ap.add_argument("out")
    ap.add_argument("--min-kept", type=float, required=True, help="least share of the kept run's steps that kept it")
    ap.add_argument("--launch", default="", help="e.g. an mpirun prefix")
    ap.add_argument("--probe-tol", type=float, default=None, help="probes within this share of their scale, not bitwise")
    ap.add_argument("--iteration-slack", type=int, default=0, help="with --probe-tol: PPE iterations that may differ")
    ap.add_argument("--min-reused", type=float, default=None,
                    help="least share of the kept run's steps whose preconditioner was (in part) an earlier one's "
                         "(steps.csv preconditioner_reused; the rebuilt run's: none)")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    case = argv[cut + 1:]
    kept_dir, rebuilt_dir = os.path.join(a.out, "kept"), os.path.join(a.out, "rebuilt")
    run(a.launch, a.mpsflow, case, kept_dir, True)
    run(a.launch, a.mpsflow, case, rebuilt_dir, False)
    ok = True
    if a.probe_tol is None:
        with open(os.path.join(kept_dir, "probes.csv"), "rb") as f1, open(os.path.join(rebuilt_dir, "probes.csv"), "rb") as f2:
            same_probes = f1.read() == f2.read()
        print(("ok  " if same_probes else "FAIL") + ": probes.csv byte for byte the same")
    else:
        same_probes = probes_close(kept_dir, rebuilt_dir, a.probe_tol)
    ok &= same_probes
    sk, sr = steps(kept_dir), steps(rebuilt_dir)
    fields = ["ppe_iterations", "ppe_residual", "unknowns", "dirichlet"] if a.probe_tol is None else ["unknowns", "dirichlet"]
    differ = [int(x["step"]) for x, y in zip(sk, sr) if any(x[c] != y[c] for c in fields)]
    if a.probe_tol is not None:
        slack = max((abs(int(x["ppe_iterations"]) - int(y["ppe_iterations"])) for x, y in zip(sk, sr)), default=0)
        good = slack <= a.iteration_slack
        print(("ok  " if good else "FAIL") + f": PPE iterations differ by at most {slack} at a step "
              f"(allowed {a.iteration_slack})")
        ok &= good
    same_steps = len(sk) == len(sr) and len(sk) > 0 and not differ
    print(("ok  " if same_steps else "FAIL") + f": {len(sk)} and {len(sr)} steps, {', '.join(fields)} the same at each"
          + (f" (they differ at steps {differ[:10]})" if differ else ""))
    ok &= same_steps
    kept = sum(int(x["structure_kept"]) for x in sk)
    rebuilt_kept = sum(int(x["structure_kept"]) for x in sr)
    share = kept / max(1, len(sk))
    enough = share >= a.min_kept
    print(("ok  " if enough else "FAIL") + f": the structure kept in {kept} of {len(sk)} steps ({100 * share:.1f} %; "
          f"at least {100 * a.min_kept:.1f} % asked)")
    none = rebuilt_kept == 0
    print(("ok  " if none else "FAIL") + f": with Keep Structure = false kept in {rebuilt_kept} steps")
    ok &= enough and none
    if a.min_reused is not None:
        reused = sum(int(x["preconditioner_reused"]) for x in sk) / max(1, len(sk))
        rebuilt_reused = sum(int(x["preconditioner_reused"]) for x in sr)
        good = reused >= a.min_reused and rebuilt_reused == 0
        print(("ok  " if good else "FAIL") + f": the preconditioner reused in {100 * reused:.1f} % of the kept run's "
              f"steps (at least {100 * a.min_reused:.1f} % asked), in {rebuilt_reused} of the rebuilt run's")
        ok &= good
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""What a killed or stopped run leaves must open: every row of probes.csv and steps.csv whole (the header's
number of fields, every field a number), particles.xdmf well-formed, every snapshot it names readable by h5py.

  check_leftovers.py RUN        (exit 1 and the reason when something does not parse)
"""
import csv
import os
import re
import sys
import xml.dom.minidom

import h5py


def main():
    run = sys.argv[1]
    counts = {}
    for log in ("probes.csv", "steps.csv"):
        rows = list(csv.reader(open(os.path.join(run, log))))
        torn = [r for r in rows[1:] if len(r) != len(rows[0]) or any(not c for c in r)]
        if torn:
            print("FAIL %s: %d torn rows" % (log, len(torn)))
            return 1
        for r in rows[1:]:
            [float(c) for c in r]
        counts[log] = len(rows) - 1
    text = open(os.path.join(run, "particles.xdmf")).read()
    xml.dom.minidom.parseString(text)
    files = sorted(set(re.findall(r'>(snapshots/particles_\d+\.h5):/', text)))
    for name in files:
        with h5py.File(os.path.join(run, name), "r") as f:
            f["position"][:]
    print("   %s: probes.csv %d rows, steps.csv %d rows, particles.xdmf names %d snapshots, all open"
          % (run, counts["probes.csv"], counts["steps.csv"], len(files)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

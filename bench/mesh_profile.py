#!/usr/bin/env python3
"""Where `adf mesh --tolerance` spends its instructions, stage by stage (callgrind).

    bench/mesh_profile.py [--adf build/src/apps/adf/adf] M.adf T [M.adf T ...]

runs `taskset -c 0 valgrind --tool=callgrind adf mesh M.adf OUT.obj --tolerance T` for each ADF
(one CPU, so TBB runs every task on the calling thread and a stage's inclusive count holds all of
its work) and prints a Markdown table of the inclusive instruction counts, in billions, of: read
(the CLI before contouring), lattice sampling (sampleIsoGrid), crossings (findCrossings), vertex
placement (the contourer: clusters, merging, splitting), simplify's quadrics and queue (all but
the collapse checks), its checks (tryCollapse: link, normals, ADF samples, crossings), and write.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile


def inclusive(path: str) -> dict:
    out = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", path],
                         capture_output=True, text=True, check=True).stdout
    counts: dict = {}
    for line in out.splitlines():
        m = re.match(r"\s*([\d,]+) \([\s\d.]+%\)\s+\S*?:(.*)$", line)
        if m:
            counts.setdefault(m.group(2), int(m.group(1).replace(",", "")))
    return counts


def stage(counts: dict, pattern: str) -> int:
    return max([v for k, v in counts.items() if re.search(pattern, k)] or [0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--adf", default="build/src/apps/adf/adf")
    ap.add_argument("pairs", nargs="+", help="M.adf T (world units), repeated")
    args = ap.parse_args()
    if len(args.pairs) % 2:
        sys.exit("mesh_profile: give an ADF and a tolerance for each mesh")
    print("| input | total | read | lattice sampling | crossings | vertex placement "
          "| simplify: quadrics, queue | simplify: checks | write |\n"
          "|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for adf_path, tol in zip(args.pairs[::2], args.pairs[1::2]):
            out = os.path.join(work, "cg.out")
            subprocess.run(["taskset", "-c", "0", "valgrind", "--tool=callgrind",
                            f"--callgrind-out-file={out}", args.adf, "mesh", adf_path,
                            os.path.join(work, "m.obj"), "--tolerance", tol],
                           capture_output=True, check=True)
            c = inclusive(out)
            total = stage(c, r"^adf::cli::runMesh")
            contour = stage(c, r"^adf::contourAdf\(")
            write = stage(c, r"^adf::writeMesh\(")
            sample = stage(c, r"^adf::detail::sampleIsoGrid\(")
            cross = stage(c, r"^adf::detail::findCrossings\(")
            simplify = stage(c, r"^adf::simplifyOnAdf\(")
            checks = stage(c, r"Simplifier::tryCollapse\(")
            g = 1e9
            row = [total, total - contour - write, sample, cross,
                   contour - sample - cross - simplify, simplify - checks, checks, write]
            name = os.path.basename(adf_path)[:-4]
            print(f"| {name} | " + " | ".join(f"{v / g:.2f}" for v in row) + " |", flush=True)


if __name__ == "__main__":
    main()

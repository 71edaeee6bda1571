#!/usr/bin/env python3
"""`adf mesh` against OpenVDB's volumeToMesh on the same source level set.

For each bench mesh at each resolution, through the `adf` program and bench/mesh_extract.cpp:

    adf convert MESH.off M.vdb --resolution R     # the source level set (band 3 voxels)
    adf convert M.vdb M.adf                        # the default ADF (superficial, 0.5 voxel)
    adf_mesh_extract M.vdb M.adf RUNS              # volumeToMesh at 0 and 0.5 on M.vdb;
                                                   # contourAdf on M.adf at adaptivity 0 and 1,
                                                   # and with a tolerance of volumeToMesh 0.5's
                                                   # max error (simplified from adaptivity 1)

Each mesh's distance to the source's own zero iso-surface is |phi| sampled trilinearly from M.vdb
at every vertex and every triangle's centroid (max and mean, voxels); times are the median of RUNS
in one process, both extractors spread over every core by TBB (adf's simplification runs on one).
The verdict takes adf at that tolerance against the target: at most half the triangles of
volumeToMesh at adaptivity 0.5 for no larger measured max error, in at most twice its time.

Usage: bench/mesh_extract.py [--adf build/src/apps/adf/adf] [--extract build/bench/adf_mesh_extract]
           [--meshes build/data/meshes] [--res 256] [--runs 3] [--out docs/bench/mesh_extract.md]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile

MESHES = ("armadillo", "fandisk", "knot1", "ChineseDragon-10kv")


def run(*args: str) -> str:
    result = subprocess.run(list(args), capture_output=True, text=True, check=False)
    if result.returncode != 0:
        sys.exit(f"mesh_extract: {' '.join(args)} failed: {result.stderr.strip()}")
    return result.stdout


def measure(adf: str, extract: str, mesh_path: str, res: int, runs: int, work: str) -> list:
    stem = os.path.join(work, f"{os.path.basename(mesh_path)[:-4]}_{res}")
    run(adf, "convert", mesh_path, stem + ".vdb", "--resolution", str(res))
    run(adf, "convert", stem + ".vdb", stem + ".adf")
    rows = [json.loads(line) for line in run(extract, stem + ".vdb", stem + ".adf", str(runs))
            .splitlines() if line.startswith("{")]
    for name in os.listdir(work):
        os.remove(os.path.join(work, name))
    return rows


def verdict(rows: list) -> str:
    vdb = next(r for r in rows if r["method"] == "volumeToMesh" and r["adaptivity"] == 0.5)
    ours = [r for r in rows if r["method"] == "adf" and r["tolerance_voxels"] > 0]
    if not ours:
        return "volumeToMesh 0.5's max error is below the ADF's bound: no adf mesh at it"
    best = ours[0]
    tris = best["triangles"] / vdb["triangles"]
    time = best["seconds"] / vdb["seconds"]
    error_ok = best["max_voxels"] <= vdb["max_voxels"]
    met = "met" if tris <= 0.5 and time <= 2.0 and error_ok else "not met"
    return (f"adf at tolerance {best['tolerance_voxels']:.2f} voxels: {tris:.2f}x the triangles, "
            f"{time:.1f}x the time, max error {best['max_voxels']:.2f} vs "
            f"{vdb['max_voxels']:.2f} voxels: {met}")


def table(results: list) -> str:
    head = ("| input | method | adaptivity | tolerance (voxels) | triangles | time (s) "
            "| max \\|phi\\| (voxels) | mean \\|phi\\| (voxels) | closed 2-manifold |\n"
            "|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for name, rows in results:
        for r in rows:
            tol = f"{r['tolerance_voxels']:.3f}" if r["tolerance_voxels"] > 0 else "-"
            lines.append(
                f"| {name} | {r['method']} | {r['adaptivity']:g} | {tol} | {r['triangles']} "
                f"| {r['seconds']:.3f} | {r['max_voxels']:.3f} | {r['mean_voxels']:.4f} "
                f"| {'yes' if r['closed_manifold'] else 'no: ' + r['problem']} |")
    verdicts = "\n".join(f"- {name}: {verdict(rows)}" for name, rows in results)
    return head + "\n".join(lines) + "\n\nTarget (at most 1/2 the triangles of volumeToMesh at " \
        "0.5 for no larger max error, in at most 2x its time):\n\n" + verdicts + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--adf", default="build/src/apps/adf/adf")
    ap.add_argument("--extract", default="build/bench/adf_mesh_extract")
    ap.add_argument("--meshes", default="build/data/meshes")
    ap.add_argument("--names", nargs="+", default=list(MESHES))
    ap.add_argument("--res", type=int, nargs="+", default=[256])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="docs/bench/mesh_extract.md")
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as work:
        for res in args.res:
            for name in args.names:
                rows = measure(args.adf, args.extract, os.path.join(args.meshes, name + ".off"),
                               res, args.runs, work)
                results.append((f"{name}@{res}", rows))
                print(f"{name}@{res}: {verdict(rows)}", flush=True)
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    text = (
        "# Surface meshes: `adf mesh` against OpenVDB's volumeToMesh\n\n"
        f"Generated {datetime.date.today()} on {cpu} ({os.cpu_count()} threads), commit {commit}, "
        f"by\n\n    bench/mesh_extract.py --res {' '.join(map(str, args.res))} --runs {args.runs}\n\n"
        "Same source level set for both: `adf convert MESH --resolution R` (band 3 voxels); "
        "`adf mesh` runs on the default ADF of it (`adf convert M.vdb M.adf`: superficial, bound "
        "half a voxel), volumeToMesh on the level set itself (quads count as two triangles). "
        "The tolerance row is `adf mesh --tolerance T` with T volumeToMesh 0.5's max error on the "
        "same input (simplified from adaptivity 1). "
        "Error: |phi| of the source, trilinear, at every vertex and triangle centroid. Times: "
        f"median of {args.runs} runs in one process, every core used by both.\n\n" + table(results))
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

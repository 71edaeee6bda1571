#!/usr/bin/env python3
"""What the crack-free default costs: every mesh converted by `adf convert` (crack-free, the
default) and by `adf convert --no-crack-free` (the paper's reconstruction), in the same run, and,
with --baseline, by another build's `adf convert` with its defaults (e.g. the last release, to
compare against what users had). Cells, bytes and whole-process wall time (file read, extension,
build, normals, packing and write; best of --repeat runs), and the largest jump of the distance
across cell faces, measured exactly by `adf info`.

Meshes: the bench meshes at 512 voxels and every closed 2-manifold CGAL mesh (chosen by the check
of bench/tetmesh_corpus.py, not by hand) at 192, by default. Writes OUT.json and OUT.md.

    PYTHONPATH=build/python /usr/bin/python3 bench/crack_free.py --out docs/bench/crack_free \
        [--baseline /path/to/old/adf]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def convert(adf: str, mesh: str, res: int, flags: list, out: str, repeat: int) -> dict:
    cmd = [adf, "convert", mesh, out, "--resolution", str(res)] + flags
    best = float("inf")
    for _ in range(repeat):
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, capture_output=True, text=True)
        best = min(best, time.monotonic() - t0)
    info = json.loads(subprocess.run([adf, "info", out, "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    return {"cells": info["cells"], "bytes": info["bytes"], "wall": best,
            "subdivide": info["timings"]["subdivide"],
            "jump_voxels": info["continuity"]["largest_jump"] / info["source"]["voxel_size"],
            "crack_free": info["crack_free"], "bound": info["error_bound"]}


def pct(a: float, b: float) -> str:
    return f"{100.0 * (b - a) / a:+.1f}%"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--adf", default="build/src/apps/adf/adf")
    ap.add_argument("--meshes", default="build/data/meshes")
    ap.add_argument("--bench", default="armadillo,fandisk,knot1,camel",
                    help="bench meshes, converted at --bench-res")
    ap.add_argument("--bench-res", type=int, default=512)
    ap.add_argument("--corpus-res", type=int, default=192, help="0: no corpus")
    ap.add_argument("--repeat", type=int, default=2, help="runs per conversion (best wall)")
    ap.add_argument("--baseline", help="another build's adf, converted with its defaults")
    ap.add_argument("--out", default="docs/bench/crack_free")
    args = ap.parse_args()

    runs = [(os.path.join(args.meshes, m + ".off"), args.bench_res, "bench")
            for m in args.bench.split(",") if m]
    with tempfile.TemporaryDirectory() as work:
        if args.corpus_res > 0:
            import adf as adfpy
            from tetmesh_corpus import corpus
            chosen, _ = corpus(args.meshes, adfpy, work)
            runs += [(p, args.corpus_res, "corpus") for p in chosen]
        rows = []
        for mesh, res, kind in runs:
            name = os.path.splitext(os.path.basename(mesh))[0]
            out = os.path.join(work, "x.adf")
            row = {"mesh": name, "res": res, "kind": kind}
            try:
                row["crack_free"] = convert(args.adf, mesh, res, [], out, args.repeat)
                row["plain"] = convert(args.adf, mesh, res, ["--no-crack-free"], out, args.repeat)
                if args.baseline:
                    row["baseline"] = convert(args.baseline, mesh, res, [], out, args.repeat)
            except subprocess.CalledProcessError as e:
                row["failure"] = (e.stderr or "").strip().splitlines()[-1:]
            rows.append(row)
            print(json.dumps(row), flush=True)

    ok = [r for r in rows if "failure" not in r]
    head = ["mesh", "res", "cells plain", "cells crack-free", "wall plain s",
            "wall crack-free s", "largest jump plain / crack-free (voxels)"]
    if args.baseline:
        head[4:4] = ["cells before", "vs before"]
        head += ["wall before s", "vs before"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in ok:
        if r["kind"] != "bench":
            continue
        p, c = r["plain"], r["crack_free"]
        cells = [f"{p['cells']:,}", f"{c['cells']:,} ({pct(p['cells'], c['cells'])})"]
        if args.baseline:
            b = r["baseline"]
            cells += [f"{b['cells']:,}", pct(b["cells"], c["cells"])]
        row = [r["mesh"], str(r["res"])] + cells + [
            f"{p['wall']:.2f}", f"{c['wall']:.2f} ({pct(p['wall'], c['wall'])})",
            f"{p['jump_voxels']:.3g} / {c['jump_voxels']:.2g}"]
        if args.baseline:
            row += [f"{r['baseline']['wall']:.2f}", pct(r["baseline"]["wall"], c["wall"])]
        lines.append("| " + " | ".join(row) + " |")

    corpus_rows = [r for r in ok if r["kind"] == "corpus"]
    summary = []
    if corpus_rows:
        def ratios(key: str, ref: str) -> list:
            return [r["crack_free"][key] / r[ref][key] for r in corpus_rows]

        def describe(v: list) -> str:
            return (f"median {100 * (statistics.median(v) - 1):+.1f}%, worst "
                    f"{100 * (max(v) - 1):+.1f}%, best {100 * (min(v) - 1):+.1f}%")

        summary.append(f"Corpus: {len(corpus_rows)} closed CGAL meshes at {args.corpus_res} "
                       f"voxels, {len(rows) - len(ok)} failures. Crack-free against "
                       f"`--no-crack-free`: cells {describe(ratios('cells', 'plain'))}; wall "
                       f"{describe(ratios('wall', 'plain'))}.")
        if args.baseline:
            summary.append(f"Against the baseline build's defaults: cells "
                           f"{describe(ratios('cells', 'baseline'))}; wall "
                           f"{describe(ratios('wall', 'baseline'))}.")
        worst = max(r["crack_free"]["jump_voxels"] for r in corpus_rows)
        summary.append(f"Largest jump of any crack-free ADF: {worst:.2g} voxels.")
    text = "\n".join(lines) + "\n\n" + "\n\n".join(summary) + (
        f"\n\nMeasured by `bench/crack_free.py{' --baseline OLD_ADF' if args.baseline else ''}` "
        f"on {platform.node()} ({os.cpu_count()} cores), {time.strftime('%Y-%m-%d')}; wall: whole "
        f"`adf convert` process, best of {args.repeat}.\n")
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out + ".json", "w") as f:
        json.dump(rows, f, indent=1)
    with open(args.out + ".md", "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()

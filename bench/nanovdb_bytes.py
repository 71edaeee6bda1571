#!/usr/bin/env python3
"""Bytes of the default ADF against the NanoVDB buffers of its source level set, per codec.

For each bench mesh and resolution, through the `adf` program only:

    adf convert MESH.off M.vdb --resolution R       # the source level set (band 3 voxels)
    adf convert M.vdb M.adf                          # the default ADF: superficial, 0.5 voxel
    adf convert M.vdb M.float.adf --voxel-bits 32    # the same with float voxels
    adf convert M.vdb M.field.adf --normals field    # the same without a normal texture
    adf convert M.vdb M.small.adf --normals field --voxel-bits 8   # and with 8-bit codes
    adf convert M.vdb M.CODEC.nvdb --codec CODEC     # the source as NanoVDB (openToNanoVDB)

ADF bytes are `adf info --json`'s "bytes" (what a reader holds: textures and tables). NanoVDB
bytes are the grid buffer's size as the .nvdb file's header records it (gridSize: what a reader
holds; the file adds a 16-byte header and 176 bytes of metadata and the name). FpN runs with the
ADF's absolute bound as its tolerance (half a voxel by default: the same accuracy as the ADF's
within the band) and with half of it (what `adf export --codec fpn` uses). FpN holds distances
only; the distance-only ADF (`--normals field`, shaded from its voxels) is the like-for-like one,
and the smallest ADF adds `--voxel-bits 8` (8-bit codes where splitting the leaves they break adds
at most 15% to the cells).

Usage: bench/nanovdb_bytes.py [--adf build/src/apps/adf/adf] [--meshes build/data/meshes]
           [--res 256 512] [--out docs/bench/nanovdb_bytes.md] [--work DIR]
       bench/nanovdb_bytes.py --corpus --out docs/bench/nanovdb_corpus.md [--res 256 512]

--corpus: every closed mesh of the CGAL data instead of the bench meshes (chosen as
bench/tetmesh_corpus.py chooses them, by adf's mesh reader, with the Python module of the same
build), the default ADF and the distance-only one against FpN at its bound only; writes the
per-mesh table, a summary and OUT.png (ADF / FpN over the corpus).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import struct
import subprocess
import sys
import tempfile
import time

MESHES = ("armadillo", "fandisk", "knot1", "ChineseDragon-10kv")
FIXED_CODECS = ("float", "fp16", "fp8", "fp4")


def run(adf: str, *args: str) -> str:
    result = subprocess.run([adf, *args], capture_output=True, text=True, check=False)
    if result.returncode != 0:
        sys.exit(f"nanovdb_bytes: adf {' '.join(args)} failed: {result.stderr.strip()}")
    return result.stdout


def grid_bytes(path: str) -> int:
    """The first grid's buffer size from a .nvdb file's header (nanovdb::io::MetaData::gridSize)."""
    with open(path, "rb") as f:
        header = f.read(16 + 8)
    if header[:7] != b"NanoVDB":
        sys.exit(f"nanovdb_bytes: {path} is not a NanoVDB file")
    return struct.unpack_from("<Q", header, 16)[0]


def mib(n: float) -> str:
    return f"{n / 2**20:.2f} MiB"


def measure(adf: str, mesh_path: str, res: int, work: str, full: bool = True) -> dict:
    stem = os.path.join(work, f"{os.path.basename(mesh_path)[:-4]}_{res}")
    run(adf, "convert", mesh_path, stem + ".vdb", "--resolution", str(res))
    t0 = time.perf_counter()
    run(adf, "convert", stem + ".vdb", stem + ".adf")
    seconds = time.perf_counter() - t0
    info = json.loads(run(adf, "info", stem + ".adf", "--json"))
    row = {"adf": info["bytes"], "bound": info["error_bound"], "adf_seconds": seconds,
           "bits": info["voxel_bits"]}
    run(adf, "convert", stem + ".vdb", stem + ".field.adf", "--normals", "field")
    row["adf_field"] = json.loads(run(adf, "info", stem + ".field.adf", "--json"))["bytes"]
    run(adf, "convert", stem + ".vdb", stem + ".small.adf", "--normals", "field", "--voxel-bits",
        "8")
    small = json.loads(run(adf, "info", stem + ".small.adf", "--json"))
    row["adf_small"], row["bits_small"] = small["bytes"], small["voxel_bits"]
    if not full:
        out = stem + ".fpn.nvdb"
        run(adf, "convert", stem + ".vdb", out, "--codec", "fpn", "--tolerance",
            repr(info["error_bound"]))
        row["fpn"] = grid_bytes(out)
        for name in os.listdir(work):
            os.remove(os.path.join(work, name))
        return row
    run(adf, "convert", stem + ".vdb", stem + ".float.adf", "--voxel-bits", "32")
    row["adf_float"] = json.loads(run(adf, "info", stem + ".float.adf", "--json"))["bytes"]
    for codec in FIXED_CODECS:
        out = f"{stem}.{codec}.nvdb"
        run(adf, "convert", stem + ".vdb", out, "--codec", codec)
        row[codec] = grid_bytes(out)
    for key, tol in (("fpn", info["error_bound"]), ("fpn_half", 0.5 * info["error_bound"])):
        out = f"{stem}.{key}.nvdb"
        run(adf, "convert", stem + ".vdb", out, "--codec", "fpn", "--tolerance", repr(tol))
        row[key] = grid_bytes(out)
    for name in os.listdir(work):
        os.remove(os.path.join(work, name))
    return row


def table(rows: list[tuple[str, dict]]) -> str:
    head = (
        "| input | ADF (sup 0.5) | voxel bits | ADF, float voxels | NanoVDB float | Fp16 | Fp8 "
        "| Fp4 | FpN tol = bound | FpN tol = bound/2 | ADF / float | ADF / Fp8 | ADF / FpN "
        "| ADF / FpN bound/2 | float-voxel ADF / FpN | distance-only ADF | distance-only ADF / FpN "
        "| smallest ADF (bits) | smallest ADF / FpN |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for label, r in rows:
        lines.append(
            f"| {label} | {mib(r['adf'])} | {r['bits']} | {mib(r['adf_float'])} "
            f"| {mib(r['float'])} | {mib(r['fp16'])} "
            f"| {mib(r['fp8'])} | {mib(r['fp4'])} | {mib(r['fpn'])} | {mib(r['fpn_half'])} "
            f"| {r['adf'] / r['float']:.2f}× | {r['adf'] / r['fp8']:.2f}× "
            f"| **{r['adf'] / r['fpn']:.2f}×** | {r['adf'] / r['fpn_half']:.2f}× "
            f"| {r['adf_float'] / r['fpn']:.2f}× | {mib(r['adf_field'])} "
            f"| **{r['adf_field'] / r['fpn']:.2f}×** | {mib(r['adf_small'])} ({r['bits_small']}) "
            f"| **{r['adf_small'] / r['fpn']:.2f}×** |"
        )
    return "\n".join(lines)


def closed_meshes(meshes: str, build: str) -> list:
    """The corpus of bench/tetmesh_corpus.py: every closed mesh, one per name."""
    sys.path.insert(0, os.path.join(os.path.abspath(build), "python"))
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import adf as adf_module  # noqa: PLC0415 - only the corpus needs the module
    from tetmesh_corpus import corpus  # noqa: PLC0415

    with tempfile.TemporaryDirectory() as work:
        chosen, _ = corpus(meshes, adf_module, work)
    return chosen


def corpus_doc(rows: list, resolutions: list, out: str) -> str:
    """Per-mesh table, summary per resolution and the plot of ADF / FpN."""
    import numpy as np  # noqa: PLC0415

    lines = ["| mesh | res | ADF | voxel bits | distance-only ADF | smallest ADF (bits) "
             "| FpN tol = bound | ADF / FpN | distance-only ADF / FpN | smallest ADF / FpN |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['mesh']} | {r['res']} | {mib(r['adf'])} | {r['bits']} "
                     f"| {mib(r['adf_field'])} | {mib(r['adf_small'])} ({r['bits_small']}) "
                     f"| {mib(r['fpn'])} | {r['adf'] / r['fpn']:.2f}× "
                     f"| {r['adf_field'] / r['fpn']:.2f}× | {r['adf_small'] / r['fpn']:.2f}× |")
    summary = ["| res | ADF | meshes | ADF / FpN min | median | max | ≤ ½ | ≤ 1 |",
               "|---|---|---|---|---|---|---|---|"]
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(7, 4))
    for res in resolutions:
        for key, kind in (("adf", "default"), ("adf_field", "distance-only"),
                          ("adf_small", "smallest")):
            q = np.array([r[key] / r["fpn"] for r in rows if r["res"] == res])
            if not len(q):
                continue
            summary.append(f"| {res} | {kind} | {len(q)} | {q.min():.2f}× | {np.median(q):.2f}× "
                           f"| {q.max():.2f}× | {(q <= 0.5).sum()} | {(q <= 1.0).sum()} |")
            ax.hist(q, bins=np.arange(0, max(2.0, q.max()) + 0.05, 0.05), alpha=0.6,
                    label=f"{kind}, {res} voxels ({len(q)} meshes)")
    ax.axvline(0.5, color="k", ls="--", lw=1, label="target: half of FpN")
    ax.set_xlabel("ADF bytes / NanoVDB FpN bytes at the same bound")
    ax.set_ylabel("meshes")
    ax.set_title("Closed CGAL meshes, default conversion")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.splitext(out)[0] + ".png", dpi=110)
    return "\n".join(summary) + "\n\n" + "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--adf", default="build/src/apps/adf/adf")
    parser.add_argument("--meshes", default="build/data/meshes")
    parser.add_argument("--res", type=int, nargs="+", default=[256, 512])
    parser.add_argument("--names", default=None,
                        help="meshes of --meshes, comma-separated (default: the bench meshes; "
                        "with --corpus: those of the corpus only)")
    parser.add_argument("--out", default="docs/bench/nanovdb_bytes.md")
    parser.add_argument("--work", default=None, help="scratch folder (default: a temporary one)")
    parser.add_argument("--corpus", action="store_true",
                        help="every closed CGAL mesh, ADF against FpN at its bound")
    parser.add_argument("--build", default="build", help="--corpus: the build of its Python module")
    parser.add_argument("--limit", type=int, default=0, help="--corpus: first N meshes (0: all)")
    args = parser.parse_args()
    if args.corpus:
        os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
        chosen = closed_meshes(args.meshes, args.build)
        if args.names:
            names = set(args.names.split(","))
            chosen = [p for p in chosen if os.path.splitext(os.path.basename(p))[0] in names]
        if args.limit:
            chosen = chosen[: args.limit]
        rows = []
        with tempfile.TemporaryDirectory(prefix="adf-nanovdb-bytes-") as tmp:
            for i, path in enumerate(chosen):
                for res in args.res:
                    r = measure(args.adf, path, res, args.work or tmp, full=False)
                    r.update({"mesh": os.path.splitext(os.path.basename(path))[0], "res": res})
                    rows.append(r)
                    print(f"[{i + 1}/{len(chosen)}] {r['mesh']}@{res}: ADF / FpN "
                          f"{r['adf'] / r['fpn']:.2f}, distance-only "
                          f"{r['adf_field'] / r['fpn']:.2f}, smallest "
                          f"{r['adf_small'] / r['fpn']:.2f}", file=sys.stderr)
        command = "bench/nanovdb_bytes.py --corpus --res " + " ".join(map(str, args.res))
        if args.names:
            command += " --names " + args.names
        doc = (f"# ADF bytes against NanoVDB FpN over the corpus\n\nGenerated by `{command}` on "
               f"{datetime.date.today().isoformat()}: every closed CGAL mesh, its level set by "
               "`adf convert MESH M.vdb --resolution R`, the default ADF of it against "
               "`--codec fpn --tolerance BOUND` of the same level set (grid buffer bytes); "
               "distance-only = `--normals field`, smallest = `--normals field --voxel-bits 8`."
               "\n\n"
               + corpus_doc(rows, args.res, args.out) + "\n")
        with open(os.path.splitext(args.out)[0] + ".json", "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(doc)
        print(doc)
        return
    rows = []
    with tempfile.TemporaryDirectory(prefix="adf-nanovdb-bytes-") as tmp:
        work = args.work or tmp
        os.makedirs(work, exist_ok=True)
        for mesh in (args.names or ",".join(MESHES)).split(","):
            for res in args.res:
                r = measure(args.adf, os.path.join(args.meshes, mesh + ".off"), res, work)
                rows.append((f"{mesh}@{res}", r))
                print(f"{mesh}@{res}: ADF {mib(r['adf'])}, FpN {mib(r['fpn'])}", file=sys.stderr)
    command = "bench/nanovdb_bytes.py --res " + " ".join(map(str, args.res))
    doc = "\n".join(
        [
            "# ADF bytes against NanoVDB codecs of the source level set",
            "",
            f"Generated by `{command}` on {datetime.date.today().isoformat()}, "
            f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores "
            "(bytes do not depend on the machine).",
            "",
            "ADF: the default `adf convert` of the level set (superficial, max error 0.5 voxel), "
            "`adf info --json` bytes, with its voxels as the fewest bits that keep the bound "
            "(voxel bits) and, beside it, as floats (`--voxel-bits 32`, the same tree). NanoVDB: the grid buffer of the source level set "
            "(`adf convert M.vdb M.nvdb --codec C`, nanovdb::openToNanoVDB). Fp4/Fp8/Fp16 round "
            "each leaf's values to 2^bits levels between its minimum and maximum (error at most "
            "3 voxels / (2^bits - 1): 0.2, 0.012, 4.6e-5 voxel); FpN picks per leaf the fewest "
            "bits within the tolerance (nanovdb::AbsDiff), here the ADF's absolute bound (the "
            "same accuracy near the surface) or half of it (what `adf export --codec fpn` "
            "writes, so that the export is within 1.5x the ADF's bound of the source).",
            "",
            table(rows),
            "",
        ]
    )
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(doc)
    print(doc)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Open meshes: every CGAL mesh with boundary edges converted with the automatic sign (winding
numbers) and with the flood fill, through the `adf` program only:

    adf convert MESH M.adf --resolution 8                     # the topology: the "sign" line
    adf convert MESH M.adf --resolution R                     # sign auto (winding: not closed)
    adf convert MESH F.adf --resolution R --sign flood        # OpenVDB's flood fill
    adf render M.adf -o M.png --backend cpu                   # renders: the field crosses zero

Times are the wall-clock time of the whole `adf convert` (reading, level set, sign, extension,
build, pack, write). "renders" means `adf render` draws the zero iso-surface (exit 0); a field
positive everywhere is refused ("isovalue 0 is outside the distances this ADF holds").

Usage: bench/open_meshes.py [--adf build/src/apps/adf/adf] [--meshes build/data/meshes]
           [--res 256] [--only NAME ...] [--out docs/bench/open_meshes.md]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import subprocess
import sys
import tempfile
import time

EXTENSIONS = (".off", ".obj", ".stl", ".ply")
SIGN_LINE = re.compile(
    r"^sign\s+(\w+) \((closed mesh|mesh not closed): (\d+) boundary edges, (\d+) non-manifold"
    r" edges\)",
    re.M,
)


def run(adf: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([adf, *args], capture_output=True, text=True, check=False)


def topology(adf: str, path: str, work: str) -> tuple[int, int] | None:
    """Boundary and non-manifold edges of @p path, from a tiny conversion; None if refused."""
    r = run(adf, "convert", path, os.path.join(work, "t.adf"), "--resolution", "8")
    m = SIGN_LINE.search(r.stdout)
    return (int(m.group(3)), int(m.group(4))) if r.returncode == 0 and m else None


def convert(adf: str, path: str, res: int, work: str, *flags: str) -> dict:
    out = os.path.join(work, "m.adf")
    t0 = time.perf_counter()
    r = run(adf, "convert", path, out, "--resolution", str(res), *flags)
    seconds = time.perf_counter() - t0
    if r.returncode != 0:
        return {"error": r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "failed"}
    m = SIGN_LINE.search(r.stdout)
    png = os.path.join(work, "m.png")
    renders = run(adf, "render", out, "-o", png, "--backend", "cpu", "--width", "32",
                  "--height", "32").returncode == 0
    for name in ("m.adf", "m.png"):
        if os.path.exists(os.path.join(work, name)):
            os.remove(os.path.join(work, name))
    return {"seconds": seconds, "sign": m.group(1) if m else "?", "renders": renders}


def cell(r: dict, key: str) -> str:
    if "error" in r:
        return "refused"
    if key == "renders":
        return "yes" if r["renders"] else "**no**"
    return f"{r['seconds']:.2f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--adf", default="build/src/apps/adf/adf")
    parser.add_argument("--meshes", default="build/data/meshes")
    parser.add_argument("--res", type=int, nargs="+", default=[256])
    parser.add_argument("--only", nargs="*", default=None, help="mesh file names to keep")
    parser.add_argument("--out", default="docs/bench/open_meshes.md")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="adf-open-meshes-") as work:
        names = sorted(n for n in os.listdir(args.meshes) if n.lower().endswith(EXTENSIONS))
        if args.only:
            names = [n for n in names if n in args.only]
        for name in names:
            path = os.path.join(args.meshes, name)
            topo = topology(args.adf, path, work)
            if topo is None or topo[0] == 0:
                continue  # refused (broken or flat), or no boundary edges
            for res in args.res:
                winding = convert(args.adf, path, res, work)
                flood = convert(args.adf, path, res, work, "--sign", "flood")
                rows.append((name, res, topo, winding, flood))
                print(f"{name}@{res}: {winding} / flood {flood}", file=sys.stderr)
    head = (
        "| mesh | voxels | boundary edges | non-manifold edges | sign (auto) | time | renders "
        "| flood time | flood renders | winding / flood time |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for name, res, (boundary, nonmanifold), w, f in rows:
        ratio = (
            f"{w['seconds'] / f['seconds']:.2f}×" if "seconds" in w and "seconds" in f else "-"
        )
        lines.append(
            f"| {name} | {res} | {boundary} | {nonmanifold} | {w.get('sign', '-')} "
            f"| {cell(w, 'seconds')} | {cell(w, 'renders')} | {cell(f, 'seconds')} "
            f"| {cell(f, 'renders')} | {ratio} |"
        )
    ok = [r for r in rows if "seconds" in r[3]]
    summary = (
        f"{len(ok)} conversions of {len({r[0] for r in rows})} meshes with boundary edges: "
        f"{sum(r[3]['renders'] for r in ok)} render with the automatic sign, "
        f"{sum(r[4].get('renders', False) for r in ok)} with the flood fill."
    )
    command = "bench/open_meshes.py --res " + " ".join(map(str, args.res))
    if args.only:
        command += " --only " + " ".join(args.only)
    doc = "\n".join(
        [
            "# Open meshes: winding numbers against the flood fill",
            "",
            f"Generated by `{command}` on {datetime.date.today().isoformat()}, "
            f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores.",
            "",
            "Every CGAL mesh with boundary edges (found by `adf convert`'s topology, not by name), "
            "converted with `--resolution R` and the automatic sign (generalised winding numbers "
            "for a mesh that is not closed) and with `--sign flood`. Time: the whole `adf "
            "convert`. Renders: `adf render` finds the zero iso-surface, which is not to say that "
            "the inside is right: a flood fill that leaks often leaves some negative region, and a "
            "sheet lying on voxel centres can touch zero (tests/openvdb/"
            "test_mesh_sign.cpp compares the signs with the closed mesh's instead).",
            "",
            summary,
            "",
            "\n".join(lines),
            "",
        ]
    )
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(doc)
    print(doc)


if __name__ == "__main__":
    main()

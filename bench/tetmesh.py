#!/usr/bin/env python3
"""Benchmark of `adf tetmesh`: time per stage and quality against tet count on the bench meshes at
two resolutions (converted with --crack-free unless --plain), with the peer `tetgen` (Debian's binary, the same switches as ours but -Y, run on
the CGAL mesh itself) in the same run on the same machine.

    /usr/bin/python3 bench/tetmesh.py --adf build/src/apps/adf/adf \\
        --meshes build/data/meshes --out docs/bench/tetmesh

writes tetmesh.json, tetmesh.md (the table in docs/BENCHMARKS.md) and tetmesh.png (the plot).
Quality of both meshes is measured here with numpy from the files read back by meshio, not taken
from either program's report (ours is checked against it).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import tempfile
import time

import meshio
import numpy as np


def quality(points: np.ndarray, tets: np.ndarray) -> dict:
    """Volume, dihedral angles (degrees) and the worst radius-edge ratio of a tet mesh."""
    p = [points[tets[:, k]] for k in range(4)]
    b, c, d = p[1] - p[0], p[2] - p[0], p[3] - p[0]
    det = np.einsum("ij,ij->i", b, np.cross(c, d))
    # Normals of the face opposite each vertex, pointing away from it.
    normals = []
    for v in range(4):
        x, y, z = p[(v + 1) % 4], p[(v + 2) % 4], p[(v + 3) % 4]
        n = np.cross(y - x, z - x)
        flip = np.einsum("ij,ij->i", n, p[v] - x) > 0
        n[flip] = -n[flip]
        normals.append(n / np.linalg.norm(n, axis=1, keepdims=True))
    angles = []
    edges = [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)]
    shortest = np.full(len(tets), np.inf)
    for i, j, k, m in edges:
        cos = np.clip(np.einsum("ij,ij->i", normals[k], normals[m]), -1.0, 1.0)
        angles.append(180.0 - np.degrees(np.arccos(cos)))
        shortest = np.minimum(shortest, np.linalg.norm(p[i] - p[j], axis=1))
    angles = np.concatenate(angles)
    centre = (np.einsum("ij,ij->i", b, b)[:, None] * np.cross(c, d)
              + np.einsum("ij,ij->i", c, c)[:, None] * np.cross(d, b)
              + np.einsum("ij,ij->i", d, d)[:, None] * np.cross(b, c)) / (2.0 * det[:, None])
    return {
        "tets": int(len(tets)),
        "points": int(len(points)),
        "volume": float(np.abs(det).sum() / 6.0),
        "min_dihedral": float(angles.min()),
        "max_dihedral": float(angles.max()),
        "max_radius_edge": float((np.linalg.norm(centre, axis=1) / shortest).max()),
        "histogram": np.histogram(angles, bins=18, range=(0, 180))[0].tolist(),
    }


def run(cmd: list, cwd: str) -> tuple:
    start = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    return r, time.perf_counter() - start


def read_tets(path: str) -> tuple:
    m = meshio.read(path)
    return m.points, m.cells_dict["tetra"]


def bench_ours(args, work: str, mesh: str, resolution: int) -> dict:
    src = os.path.join(args.meshes, mesh + ".off")
    adf_file = os.path.join(work, f"{mesh}_{resolution}.adf")
    convert = [args.adf, "convert", src, adf_file, "--resolution", str(resolution)]
    r, _ = run(convert + ([] if args.plain else ["--crack-free"]), work)
    if r.returncode != 0:
        raise SystemExit(f"convert {mesh}: {r.stderr}")
    out = os.path.join(work, f"{mesh}_{resolution}.vtu")
    r, wall = run([args.adf, "tetmesh", adf_file, out, "--json"] + args.ours, work)
    if r.returncode != 0:
        return {"mesh": mesh, "resolution": resolution, "error": r.stderr.strip()}
    report = json.loads(r.stdout)
    q = quality(*read_tets(out))
    assert q["tets"] == report["tets"] and abs(q["min_dihedral"] - report["min_dihedral"]) < 1e-6
    return {"mesh": mesh, "resolution": resolution, "wall": wall, "report": report, "quality": q}


def bench_peer(args, work: str, mesh: str) -> dict:
    src = os.path.join(work, mesh + ".off")
    shutil.copy(os.path.join(args.meshes, mesh + ".off"), src)
    r, wall = run(["tetgen", "-" + args.peer, src], work)
    if r.returncode != 0:
        tail = (r.stdout.strip().splitlines() or [""])[-1]
        return {"mesh": mesh, "wall": wall, "error": f"exit {r.returncode}: {tail}"}
    q = quality(*read_tets(os.path.join(work, mesh + ".1.node")))
    return {"mesh": mesh, "wall": wall, "quality": q}


def table(ours: list, peers: list) -> str:
    lines = [
        "| mesh | res | tets | points | min / max dihedral | worst radius-edge | extract | remesh "
        "| tetgen | total (wall) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for o in ours:
        if "error" in o:
            lines.append(f"| {o['mesh']} | {o['resolution']} | failed: {o['error']} |||||||| ")
            continue
        r, q = o["report"], o["quality"]
        t = r["timings"]
        lines.append(
            f"| {o['mesh']} | {o['resolution']} | {q['tets']:,} | {q['points']:,} "
            f"| {q['min_dihedral']:.1f}° / {q['max_dihedral']:.1f}° | {q['max_radius_edge']:.2f} "
            f"| {t['extract']:.2f} s | {t['remesh']:.2f} s | {t['tetgen']:.2f} s "
            f"| {o['wall']:.2f} s |"
        )
    for p in peers:
        if "error" in p:
            lines.append(f"| {p['mesh']} (tetgen on the CGAL mesh) | – | failed: {p['error']} "
                         f"|||||||| ")
            continue
        q = p["quality"]
        lines.append(
            f"| {p['mesh']} (tetgen on the CGAL mesh) | – | {q['tets']:,} | {q['points']:,} "
            f"| {q['min_dihedral']:.3g}° / {q['max_dihedral']:.1f}° "
            f"| {q['max_radius_edge']:.3g} | – | – | {p['wall']:.2f} s | {p['wall']:.2f} s |"
        )
    return "\n".join(lines) + "\n"


def plot(ours: list, peers: list, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.2))
    good = [o for o in ours if "error" not in o]
    for mesh in sorted({o["mesh"] for o in good}):
        rows = [o for o in good if o["mesh"] == mesh]
        a.plot([o["quality"]["tets"] for o in rows], [o["quality"]["min_dihedral"] for o in rows],
               "o-", label=f"adf tetmesh: {mesh}")
        stages = np.array([[o["report"]["timings"][s] for s in ("extract", "remesh", "tetgen")]
                           for o in rows])
        x = [o["quality"]["tets"] for o in rows]
        b.plot(x, stages.sum(axis=1), "o-", label=mesh)
    for p in peers:
        if "error" not in p:
            a.plot([p["quality"]["tets"]], [max(p["quality"]["min_dihedral"], 1e-6)], "kx")
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xlabel("tets")
    a.set_ylabel("min dihedral angle (degrees)")
    a.set_title("quality vs size (x: tetgen on the CGAL mesh)")
    a.legend(fontsize=7)
    b.set_xscale("log")
    b.set_yscale("log")
    b.set_xlabel("tets")
    b.set_ylabel("seconds (extract + remesh + tetgen)")
    b.set_title("time vs size (shared 2-core machine)")
    b.legend(fontsize=7)
    biggest = max(good, key=lambda o: o["quality"]["tets"])
    h = np.array(biggest["quality"]["histogram"], dtype=float)
    c.bar(np.arange(18) * 10 + 5, h / h.sum(), width=9)
    c.set_xlabel("dihedral angle (degrees)")
    c.set_ylabel("fraction")
    c.set_title(f"dihedral angles: {biggest['mesh']} at {biggest['resolution']}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--adf", required=True, help="the adf program")
    ap.add_argument("--meshes", required=True, help="folder of the CGAL meshes (*.off)")
    ap.add_argument("--out", required=True, help="output prefix (writes .json, .md, .png)")
    ap.add_argument("--names", nargs="+", default=["armadillo", "fandisk", "knot1"])
    ap.add_argument("--resolutions", nargs="+", type=int, default=[64, 128])
    ap.add_argument("--ours", nargs="*", default=[], help="extra adf tetmesh options")
    ap.add_argument("--plain", action="store_true",
                    help="convert without --crack-free (the paper's reconstruction, with cracks)")
    ap.add_argument("--peer", default="pq1.5/12O7/7Q", help="tetgen switches, without '-'")
    args = ap.parse_args()
    args.adf, args.meshes = os.path.abspath(args.adf), os.path.abspath(args.meshes)
    with tempfile.TemporaryDirectory() as work:
        ours = [bench_ours(args, work, m, r) for m in args.names for r in args.resolutions]
        peers = [bench_peer(args, work, m) for m in args.names]
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out + ".json", "w") as f:
        json.dump({"ours": ours, "peers": peers, "peer_switches": args.peer}, f, indent=1)
    with open(args.out + ".md", "w") as f:
        f.write(table(ours, peers))
    plot(ours, peers, args.out + ".png")
    print(table(ours, peers))


if __name__ == "__main__":
    main()

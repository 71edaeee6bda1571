"""Convert a mesh into an ADF and plot slices of its distance field with matplotlib.

Writes a torus as an OFF mesh, converts it (mesh -> OpenVDB level set -> band extension ->
top-down superficial ADF), prints what the builder guarantees, and draws two slices through the
field to PNG files. Without the OpenVDB plugin it builds the analytic torus instead.

Run:  PYTHONPATH=build/python /usr/bin/python3 python/examples/slice_plot.py --out /tmp/adf-out
"""

from __future__ import annotations

import argparse
import math
import os

import adf
import adf.plots


def write_torus_off(path: str, major: float = 0.35, minor: float = 0.12, n: int = 48) -> None:
    """Write a closed triangulated torus around the z axis as an OFF file."""
    m = n // 2
    points = []
    for i in range(n):
        u = 2 * math.pi * i / n
        for j in range(m):
            v = 2 * math.pi * j / m
            r = major + minor * math.cos(v)
            points.append((r * math.cos(u), r * math.sin(u), minor * math.sin(v)))
    faces = []
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, ((i + 1) % n) * m + j
            c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
            faces += [(a, b, c), (a, c, d)]
    with open(path, "w", encoding="ascii") as out:
        out.write(f"OFF\n{len(points)} {len(faces)} 0\n")
        out.writelines(f"{x:.7f} {y:.7f} {z:.7f}\n" for x, y, z in points)
        out.writelines(f"3 {a} {b} {c}\n" for a, b, c in faces)


def main() -> None:
    """Convert, report and plot."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="adf-example-out", help="folder for the PNG files")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    if adf.features["openvdb"]:
        mesh = os.path.join(args.out, "torus.off")
        write_torus_off(mesh)
        field = adf.convert(mesh, resolution=64, mode="superficial")
    else:
        field = adf.shape("torus", mode="superficial")
    print(field)
    print(field.bound_statement)
    print("cells per level:", field.info["cells_per_level"])

    for axis in ("z", "y"):
        png = adf.plots.plot_slice(field, os.path.join(args.out, f"slice_{axis}.png"), axis=axis)
        print("wrote", png)


if __name__ == "__main__":
    main()

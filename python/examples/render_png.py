"""Render ADFs to numpy arrays and save PNG files: shaded, coloured by cell level, a strip of LOD
levels (paper figures 1b and 8), and a morph from a torus to a box (paper section 5).

Uses the OpenGL ray caster when this build has it (headless EGL; llvmpipe without a GPU), else the
CPU reference tracer.

Run:  PYTHONPATH=build/python /usr/bin/python3 python/examples/render_png.py --out /tmp/adf-out
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import adf


def main() -> None:
    """Render and save."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="adf-example-out", help="folder for the PNG files")
    parser.add_argument("--size", type=int, default=160, help="image side in pixels")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    backend = "gl" if adf.features["render_gl"] else "cpu"
    field = adf.shape("torus", mode="superficial", max_depth=7)
    size = args.size

    aovs = adf.render_aovs(field, width=size, height=size, backend=backend)
    hits = aovs["level"] >= 0
    print(f"{backend}: {hits.mean():.1%} of pixels hit; depth "
          f"{aovs['depth'][hits].min():.3f}..{aovs['depth'][hits].max():.3f}")
    adf.write_png(aovs["rgba"], os.path.join(args.out, "torus_shaded.png"))
    levels = adf.render(field, width=size, height=size, color="level", backend=backend)
    adf.write_png(levels, os.path.join(args.out, "torus_levels.png"))

    strip = [adf.render(field, width=size, height=size, lod=lod, backend=backend)
             for lod in (2, 3, 4, field.depth)]
    adf.write_png(np.concatenate(strip, axis=1), os.path.join(args.out, "torus_lod.png"))

    # Morph: the zero set of (1 - t) d_torus + t d_box, with interpolated normals, from one fixed
    # camera so the frames line up.
    box = adf.shape("box", mode="complete", max_depth=6)
    camera = adf.Camera(eye=(1.2, 1.0, 1.5), fov=40.0)
    frames = [adf.render(field, width=size, height=size, camera=camera, morph=box, t=t,
                         backend=backend) for t in np.linspace(0.0, 1.0, 5)]
    adf.write_png(np.concatenate(frames, axis=1), os.path.join(args.out, "torus_morph.png"))
    print("wrote", ", ".join(sorted(f for f in os.listdir(args.out) if f.startswith("torus_"))))


if __name__ == "__main__":
    main()

"""Query an ADF along a ray: the distance profile, and the first hit by sphere tracing.

Builds a complete ADF of the analytic torus, samples the signed distance at 2000 points along a
ray in one batched query, finds the first surface crossing by sphere tracing (stepping by the
distance itself, as the paper's ray caster does), checks it against the exact torus, and plots
the profile to a PNG.

Run:  PYTHONPATH=build/python /usr/bin/python3 python/examples/ray_query.py --out /tmp/adf-out
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import adf


def sphere_trace(field: adf.Field, origin: np.ndarray, direction: np.ndarray,
                 t_max: float, tolerance: float) -> float:
    """First t along origin + t * direction where the field is below ``tolerance`` (or inf).

    A complete ADF's error is at most ``field.error_bound``, so stepping by the reconstructed
    distance minus that bound never crosses the surface.
    """
    t = 0.0
    for _ in range(256):
        d = field.query((origin + t * direction)[None, :])[0]
        if d < tolerance:
            return t
        t += max(d - field.error_bound, 0.5 * tolerance)
        if t > t_max:
            break
    return float("inf")


def main() -> None:
    """Profile, trace, check, plot."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="adf-example-out", help="folder for the PNG file")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    field = adf.shape("torus", mode="complete", max_error=1e-3, max_depth=8)
    origin = np.array([-0.55, 0.05, 0.02])  # inside the domain: outside, points are clamped
    direction = np.array([1.0, 0.0, 0.0])
    t = np.linspace(0.0, 1.1, 2000)
    points = origin + t[:, None] * direction
    profile = field.query(points)                     # one batched query, GIL released
    exact = adf.shape_distance("torus", points)
    worst = np.abs(profile - exact).max()
    print(f"{field}\nmax |ADF - exact| along the ray: {worst:.2e} (bound {field.error_bound:.2e})")
    assert worst <= field.error_bound * (1 + 1e-6), "the complete ADF misses its bound"

    tolerance = 2 * field.error_bound
    hit = sphere_trace(field, origin, direction, t_max=1.1, tolerance=tolerance)
    exact_hit = t[np.argmax(exact < 0)]              # first sample inside the exact torus
    print(f"sphere-traced hit at t = {hit:.4f}; exact surface at t = {exact_hit:.4f}")
    # Stopping within `tolerance` of the surface along a ray at most |d| / |grad d| = d away.
    assert abs(hit - exact_hit) < tolerance + field.error_bound + (t[1] - t[0]), "hit is off"
    normal = field.normal((origin + hit * direction)[None, :])[0]
    print("smooth normal at the hit:", np.round(normal, 4))

    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure = Figure(figsize=(7, 4))
    FigureCanvasAgg(figure)
    ax = figure.subplots()
    ax.plot(t, profile, label="ADF")
    ax.plot(t, exact, "--", label="exact torus")
    ax.axhline(0.0, color="k", linewidth=0.5)
    ax.axvline(hit, color="r", linewidth=0.8, label="sphere-traced hit")
    ax.set_xlabel("t along the ray (world units)")
    ax.set_ylabel("signed distance")
    ax.legend()
    out = os.path.join(args.out, "ray_profile.png")
    figure.savefig(out, dpi=100)
    print("wrote", out)


if __name__ == "__main__":
    main()

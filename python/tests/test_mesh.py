"""Field.to_mesh: numpy arrays of a closed, outward-facing triangle mesh whose vertices lie on the
field's iso-surface, the same mesh `adf mesh` writes, and bad options refused."""

from __future__ import annotations

import os
import subprocess

import numpy as np
import pytest

import adf


@pytest.fixture(scope="module")
def box():
    return adf.shape("box", half_size=(0.4, 0.3, 0.2), max_depth=5, crack_free=True)


def _edges_closed(triangles):
    """Every edge of exactly two triangles, running it opposite ways."""
    directed = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    forward = {tuple(e) for e in directed.tolist()}
    return len(forward) == len(directed) and all((b, a) in forward for a, b in forward)


def test_arrays_closed_and_on_the_surface(box):
    points, triangles = box.to_mesh()
    assert points.dtype == np.float64 and points.shape[1] == 3
    assert triangles.dtype == np.int64 and triangles.shape[1] == 3
    assert triangles.min() == 0 and triangles.max() == len(points) - 1
    assert _edges_closed(triangles)
    a, b, c = (points[triangles[:, k]] for k in range(3))
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    assert volume == pytest.approx(0.8 * 0.6 * 0.4, rel=0.02)
    spacing = (box.bounds[1][0] - box.bounds[0][0]) / 2**box.depth
    assert np.abs(box.query(points)).max() <= box.error_bound + 1e-2 * spacing


def test_adaptivity_and_isovalue(box):
    fine = box.to_mesh()[1]
    coarse = box.to_mesh(adaptivity=1.0)[1]
    assert len(coarse) < len(fine)
    points, _ = box.to_mesh(isovalue=0.05)
    spacing = (box.bounds[1][0] - box.bounds[0][0]) / 2**box.depth
    assert np.abs(box.query(points) - 0.05).max() <= box.error_bound + 1e-2 * spacing


def test_tolerance_simplifies_within_it(box):
    coarsest = box.to_mesh(adaptivity=1.0)[1]
    spacing = (box.bounds[1][0] - box.bounds[0][0]) / 2**box.depth
    tolerance = box.error_bound + spacing
    points, triangles = box.to_mesh(tolerance=tolerance)
    assert len(triangles) <= len(coarsest) // 2
    assert _edges_closed(triangles)
    a, b, c = (points[triangles[:, k]] for k in range(3))
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    assert volume == pytest.approx(0.8 * 0.6 * 0.4, rel=0.02)
    # The vertices and centroids are among the certified sample points.
    limit = tolerance - box.error_bound + 1e-12
    assert np.abs(box.query(points)).max() <= limit
    assert np.abs(box.query((a + b + c) / 3.0)).max() <= limit


def test_bad_options(box):
    with pytest.raises(ValueError, match=r"adaptivity must be in \[0, 1\], got 2"):
        box.to_mesh(adaptivity=2.0)
    with pytest.raises(ValueError, match="isovalue must be finite"):
        box.to_mesh(isovalue=float("inf"))
    with pytest.raises(ValueError, match="not closed inside the domain"):
        box.to_mesh(isovalue=10.0)
    with pytest.raises(TypeError, match="adaptivity must be a number"):
        box.to_mesh(adaptivity="coarse")
    with pytest.raises(ValueError, match="tolerance must be at least the ADF's bound"):
        box.to_mesh(tolerance=box.error_bound / 2)
    with pytest.raises(ValueError, match="tolerance must be finite"):
        box.to_mesh(tolerance=float("nan"))


# CI always gives the program (ctest and scripts/test_install.sh set ADF_PROGRAM): there a missing
# path fails the test instead of skipping it.
@pytest.mark.skipif(
    "ADF_PROGRAM" not in os.environ and not os.environ.get("CI"),
    reason="the adf program's path is not given",
)
def test_same_counts_as_the_cli(box, tmp_path):
    path = str(tmp_path / "box.adf")
    box.save(path)
    for adaptivity in (0.0, 0.5):
        out = subprocess.run(
            [os.environ["ADF_PROGRAM"], "mesh", path, str(tmp_path / "box.obj"),
             "--adaptivity", str(adaptivity)],
            capture_output=True, text=True, check=True,
        ).stdout
        line = next(l for l in out.splitlines() if l.startswith("mesh "))
        vertices, triangles = (int(w) for w in line.split()[1:4:2])
        points, tris = box.to_mesh(adaptivity=adaptivity)
        assert (vertices, triangles) == (len(points), len(tris))

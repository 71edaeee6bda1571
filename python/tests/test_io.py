"""Files and properties: .adf round trips, atomic saves, pickling, info, bounds."""

from __future__ import annotations

import pickle

import numpy as np

import adf
from conftest import domain_points


def test_save_load_round_trip(tmp_path, torus_superficial, rng):
    path = tmp_path / "torus.adf"
    torus_superficial.save(path)
    loaded = adf.load(path)
    assert loaded.to_bytes() == torus_superficial.to_bytes()
    points = domain_points(torus_superficial, 10_000, rng)
    assert np.array_equal(loaded.query(points), torus_superficial.query(points))
    assert np.array_equal(loaded.normal(points), torus_superficial.normal(points))
    assert adf.load(str(path)).info == torus_superficial.info


def test_save_overwrites_atomically(tmp_path, sphere_complete, torus_superficial):
    path = tmp_path / "field.adf"
    sphere_complete.save(path)
    torus_superficial.save(path)
    assert adf.load(path).to_bytes() == torus_superficial.to_bytes()
    assert [p.name for p in tmp_path.iterdir()] == ["field.adf"]


def test_pickle_and_bytes(sphere_complete, rng):
    clone = pickle.loads(pickle.dumps(sphere_complete))
    points = domain_points(sphere_complete, 1000, rng)
    assert np.array_equal(clone.query(points), sphere_complete.query(points))
    assert adf.from_bytes(bytearray(sphere_complete.to_bytes())).depth == sphere_complete.depth


def test_properties(sphere_complete, torus_superficial):
    f = sphere_complete
    assert f.mode == "complete" and torus_superficial.mode == "superficial"
    (lo, hi) = f.bounds
    assert all(h > l for l, h in zip(lo, hi))
    assert np.allclose(np.subtract(hi, lo), hi[0] - lo[0])  # a cube
    assert lo[0] <= -0.5 and hi[0] >= 0.5  # covers the sphere
    assert 0 < f.error_bound <= 2e-3 * 2
    assert f.relative_bound == 0.0 and abs(torus_superficial.relative_bound - 0.1) < 1e-12
    assert f.bound_exact is False  # analytic source: an estimate
    assert "|error|" in f.bound_statement
    assert f.depth <= 7 and f.cell_count > 8 and f.nbytes > 0
    assert "complete" in repr(f)
    assert "cells" in f.describe()


def test_info_dict(torus_superficial):
    info = torus_superficial.info
    for key in ("mode", "error_bound", "cells_per_level", "bytes_per_part", "timings", "source"):
        assert key in info
    assert info["mode"] == "superficial"
    assert info["error_bound"] == torus_superficial.error_bound
    assert sum(info["cells_per_level"]) == torus_superficial.cell_count
    info["mode"] = "changed"  # a fresh dict each time
    assert torus_superficial.info["mode"] == "superficial"


def test_content_digest(tmp_path, torus_superficial):
    digest = torus_superficial.content_digest
    assert len(digest) == 16 and int(digest, 16) >= 0
    assert torus_superficial.info["content_digest"] == digest
    # The same input and options: the same digest, in another run and after a save and load.
    again = adf.shape("torus", mode="superficial", max_error=2e-3, max_depth=7)
    assert again.content_digest == digest
    (tmp_path / "a").mkdir()
    torus_superficial.save(tmp_path / "a" / "t.adf")
    assert adf.load(tmp_path / "a" / "t.adf").content_digest == digest
    # Other options: another digest.
    other = adf.shape("torus", mode="superficial", max_error=3e-3, max_depth=7)
    assert other.content_digest != digest


def test_shape_parameters_change_the_field(rng):
    small = adf.shape("sphere", radius=0.25, center=(1.0, 2.0, 3.0), mode="complete", max_depth=6)
    (lo, hi) = small.bounds
    assert lo[0] < 0.75 and hi[0] > 1.25 and lo[2] < 2.75
    d = small.query(np.array([[1.0, 2.0, 3.0], [1.25, 2.0, 3.0]]))
    assert abs(d[0] + 0.25) < 5e-3 and abs(d[1]) < 5e-3
    capsule = adf.shape("capsule", a=(0, 0, 0), b=(1, 0, 0), radius=0.1, max_depth=6)
    pts = np.array([[0.5, 0.0, 0.0], [0.5, 0.3, 0.0]])
    want = adf.shape_distance("capsule", pts, a=(0, 0, 0), b=(1, 0, 0), radius=0.1)
    assert np.allclose(want, [-0.1, 0.2])
    assert np.allclose(capsule.query(pts), want, atol=capsule.error_bound + 0.02)
    for name in ("box", "plate"):
        field = adf.shape(name, max_depth=5)
        assert field.query(np.zeros((1, 3)))[0] < 0


def test_distance_only_field(tmp_path, rng):
    """normals="field": no normal texture, the same distances, unit normals from the voxels
    near the stored ones, a file that round-trips and says so."""
    stored = adf.shape("torus", max_error=2e-3, max_depth=7)
    bare = adf.shape("torus", max_error=2e-3, max_depth=7, normals="field")
    assert stored.normals == "stored" and bare.normals == "field"
    assert bare.info["normals"] == "field"
    parts = bare.info["bytes_per_part"]
    assert parts["normals"] == 0
    assert bare.nbytes == stored.nbytes - stored.info["bytes_per_part"]["normals"]
    assert bare.content_digest != stored.content_digest
    path = tmp_path / "bare.adf"
    bare.save(path)
    loaded = adf.load(path)
    assert loaded.normals == "field"
    assert loaded.to_bytes() == bare.to_bytes()
    assert loaded.content_digest == bare.content_digest
    points = domain_points(stored, 5000, rng)
    assert np.array_equal(loaded.query(points), stored.query(points))
    near = points[np.abs(stored.query(points)) < 0.02]
    assert len(near) > 50
    n_bare, n_stored = loaded.normal(near), stored.normal(near)
    assert np.allclose(np.linalg.norm(n_bare, axis=1), 1.0)
    degrees = np.degrees(np.arccos(np.clip(np.sum(n_bare * n_stored, axis=1), -1.0, 1.0)))
    assert degrees.mean() < 3.0, degrees.mean()
    try:
        adf.shape("torus", max_depth=4, normals="sideways")
    except ValueError as e:
        assert "normals is 'sideways'; expected stored or field" in str(e)
    else:
        raise AssertionError("a bad normals name was accepted")


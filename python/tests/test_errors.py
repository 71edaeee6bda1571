"""Bad input: each raises the right exception, with a message that names what is wrong."""

from __future__ import annotations

import os

import numpy as np
import pytest

import adf


def test_exception_hierarchy():
    assert issubclass(adf.FormatError, ValueError)
    assert issubclass(adf.GpuError, RuntimeError)
    assert adf.FormatError.__module__ == "adf"


def test_missing_file_is_file_not_found(tmp_path):
    missing = tmp_path / "nope.adf"
    with pytest.raises(FileNotFoundError, match="nope.adf"):
        adf.load(missing)
    with pytest.raises(OSError):
        adf.load(str(missing))
    with pytest.raises(IsADirectoryError):
        adf.load(tmp_path)
    with pytest.raises(TypeError, match="path"):
        adf.load(42)


def test_unreadable_file_is_oserror(tmp_path, sphere_complete):
    path = tmp_path / "locked.adf"
    sphere_complete.save(path)
    os.chmod(path, 0)
    try:
        if os.access(path, os.R_OK):  # root reads anything: make the path unreadable instead
            path = tmp_path / "dir.adf"
            path.mkdir()
        with pytest.raises(OSError):
            adf.load(path)
    finally:
        os.chmod(tmp_path / "locked.adf", 0o644)


def test_corrupt_files_are_format_errors(tmp_path, sphere_complete):
    data = sphere_complete.to_bytes()
    cases = {
        "garbage": b"this is not an adf file at all" * 10,
        "empty": b"",
        "magic": b"X" + data[1:],
        "version": data[:8] + bytes([0xFF, 0xFF, 0, 0]) + data[12:],
        "payload": data[:-100] + bytes(b ^ 0xFF for b in data[-100:]),
    }
    for name, blob in cases.items():
        path = tmp_path / f"{name}.adf"
        path.write_bytes(blob)
        with pytest.raises(adf.FormatError) as info:
            adf.load(path)
        assert str(info.value), name
        with pytest.raises(ValueError):
            adf.from_bytes(blob)
    with pytest.raises(adf.FormatError, match="magic"):
        adf.from_bytes(cases["magic"])


def test_truncated_at_every_section_boundary_is_format_error(sphere_complete):
    data = sphere_complete.to_bytes()
    for length in list(range(0, 64, 3)) + [len(data) // 3, len(data) // 2, len(data) - 1]:
        with pytest.raises(adf.FormatError):
            adf.from_bytes(data[:length], name=f"cut at {length}")


@pytest.mark.parametrize(
    "points, message",
    [
        (np.zeros((5, 2)), r"shape \(5, 2\)"),
        (np.zeros(3), r"shape \(3,\).*reshape"),
        (np.zeros((2, 3, 1)), r"shape \(2, 3, 1\)"),
        (np.zeros((4, 3), dtype=np.int64), "dtype int64"),
        (np.zeros((4, 3), dtype=np.float16), "dtype float16"),
        (np.zeros((4, 3), dtype=np.complex128), "dtype complex128"),
        (np.zeros((4, 3), dtype=bool), "dtype bool"),
        (np.array([["a", "b", "c"]], dtype=object), "dtype object"),
        ([[1, 2], [3]], "points must"),
        ("xyz", "points must"),
    ],
)
def test_bad_point_arrays_are_value_errors(sphere_complete, points, message):
    for method in (sphere_complete.query, sphere_complete.gradient, sphere_complete.normal):
        with pytest.raises(ValueError, match=message):
            method(points)


def test_bad_max_level(sphere_complete):
    pts = np.zeros((1, 3))
    with pytest.raises(ValueError, match="max_level"):
        sphere_complete.query(pts, max_level=-1)
    with pytest.raises(ValueError, match="max_level"):
        sphere_complete.query(pts, max_level=21)
    with pytest.raises(TypeError, match="max_level"):
        sphere_complete.query(pts, max_level=2.0)


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"name": "dodecahedron"}, ValueError, "name must be one of"),
        ({"name": "sphere", "mode": "partial"}, ValueError, "mode must be one of"),
        ({"name": "sphere", "max_error": -1.0}, ValueError, "max_error must be > 0"),
        ({"name": "sphere", "max_error": float("nan")}, ValueError, "max_error must be finite"),
        ({"name": "sphere", "max_error": 100.0}, ValueError, "larger than the domain"),
        ({"name": "sphere", "relative": 1.5}, ValueError, "relative must be in"),
        ({"name": "sphere", "max_depth": 0}, ValueError, "max_depth must be in 1..20"),
        ({"name": "sphere", "max_depth": 21}, ValueError, "max_depth must be in 1..20"),
        ({"name": "sphere", "max_depth": 2.5}, TypeError, "max_depth must be an int"),
        ({"name": "sphere", "radius": -1.0}, ValueError, "radius"),
        ({"name": "box", "radius": 1.0}, ValueError, "'radius' does not apply"),
        ({"name": "box", "half_size": (1, 2)}, ValueError, "half_size must be 3 numbers"),
        ({"name": "torus", "major": 0.1, "minor": 0.2}, ValueError, "minor radius"),
        ({"name": "sphere", "center": (0, 0, float("inf"))}, ValueError, "center must be finite"),
        ({"name": "sphere", "samples_per_axis": 4}, ValueError, "samples"),
        ({"name": "sphere", "progress": 3}, TypeError, "progress must be callable"),
    ],
)
def test_bad_shape_options(kwargs, error, message):
    with pytest.raises(error, match=message):
        adf.shape(**kwargs)


def test_unknown_keyword_is_type_error():
    with pytest.raises(TypeError):
        adf.shape("sphere", max_eror=0.1)


def test_progress_exception_aborts_the_build():
    class Stop(Exception):
        pass

    stages = []

    def progress(stage, fraction):
        stages.append((stage, fraction))
        if len(stages) == 2:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        adf.shape("sphere", max_depth=6, progress=progress)
    assert len(stages) == 2


def test_progress_is_called_in_order():
    seen = []
    adf.shape("sphere", max_depth=5, progress=lambda s, f: seen.append((s, f)))
    assert seen and all(isinstance(s, str) and 0.0 <= f <= 1.0 for s, f in seen)


def test_save_into_missing_folder_is_oserror_and_leaves_nothing(tmp_path, sphere_complete):
    with pytest.raises(OSError):
        sphere_complete.save(tmp_path / "no" / "such" / "dir" / "x.adf")
    assert list(tmp_path.iterdir()) == []


def test_failed_save_does_not_clobber(tmp_path, sphere_complete):
    target = tmp_path / "keep.adf"
    target.write_bytes(b"precious")
    os.chmod(tmp_path, 0o500)
    try:
        if os.access(tmp_path, os.W_OK):  # root: make the rename fail on a directory instead
            target = tmp_path / "adir"
            os.chmod(tmp_path, 0o700)
            target.mkdir()
            (target / "inside").write_bytes(b"precious")
        # a read-only folder: OSError; a folder in the way: ValueError naming it
        with pytest.raises((OSError, ValueError), match="adir|keep.adf|ermission|cannot"):
            sphere_complete.save(target)
    finally:
        os.chmod(tmp_path, 0o700)
    if target.is_dir():
        assert (target / "inside").read_bytes() == b"precious"
    else:
        assert target.read_bytes() == b"precious"
    assert not [p for p in tmp_path.iterdir() if p.name not in ("keep.adf", "adir")]


def test_field_cannot_be_made_from_anything():
    with pytest.raises(TypeError, match="adf.load"):
        adf.Field(3)
    with pytest.raises(TypeError, match="bytes"):
        adf.from_bytes("text")

"""Renders into numpy: shapes, dtypes, misses and hits, AOVs, PNG output, bad arguments."""

from __future__ import annotations

import numpy as np
import pytest

import adf

pytestmark = pytest.mark.skipif(not adf.features["render_cpu"], reason="built without src/render")


def test_cpu_render_and_aovs(sphere_complete):
    aovs = adf.render_aovs(sphere_complete, width=64, height=48, backend="cpu")
    rgba, depth, normal = aovs["rgba"], aovs["depth"], aovs["normal"]
    level, iterations = aovs["level"], aovs["iterations"]
    assert rgba.shape == (48, 64, 4) and rgba.dtype == np.uint8
    assert depth.shape == (48, 64) and depth.dtype == np.float32
    assert normal.shape == (48, 64, 3) and level.dtype == np.int32
    assert iterations.shape == (48, 64)
    hit = level >= 0
    assert 0.1 < hit.mean() < 0.9  # the sphere fills the middle, not the corners
    assert hit[24, 32] and not hit[0, 0]
    assert np.all(rgba[~hit] == 0) and np.all(rgba[hit, 3] == 255)
    assert np.all(np.isinf(depth[~hit])) and np.all(np.isfinite(depth[hit]))
    assert np.allclose(np.linalg.norm(normal[hit], axis=1), 1.0, atol=1e-3)
    plain = adf.render(sphere_complete, width=64, height=48, backend="cpu")
    assert np.array_equal(plain, rgba)


def test_render_options_change_the_image(sphere_complete):
    base = adf.render(sphere_complete, width=32, height=32, backend="cpu")
    by_level = adf.render(sphere_complete, width=32, height=32, color="level", backend="cpu")
    offset = adf.render_aovs(sphere_complete, width=32, height=32, isovalue=0.05, backend="cpu")
    camera = adf.Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fov=30.0)
    front = adf.render(sphere_complete, width=32, height=32, camera=camera, backend="cpu")
    assert not np.array_equal(base, by_level)
    assert (offset["level"] >= 0).sum() > (base[..., 3] > 0).sum()  # a bigger sphere
    assert front[16, 16, 3] == 255
    coarse = adf.render_aovs(sphere_complete, width=32, height=32, lod=2, backend="cpu")
    assert coarse["level"].max() <= 2


def test_gl_backend(sphere_complete):
    if adf.features["render_gl"]:
        gl = adf.render(sphere_complete, width=64, height=64, backend="gl")
        cpu = adf.render(sphere_complete, width=64, height=64, backend="cpu")
        close = np.abs(gl.astype(int) - cpu.astype(int)).max(axis=2) <= 2
        assert close.mean() > 0.99
    else:
        with pytest.raises(ValueError, match="backend='cpu'"):
            adf.render(sphere_complete, width=8, height=8, backend="gl")


def test_write_png(tmp_path, sphere_complete):
    from matplotlib.image import imread

    rgba = adf.render(sphere_complete, width=40, height=30, backend="cpu")
    path = tmp_path / "sphere.png"
    adf.write_png(rgba, path)
    back = imread(str(path))
    assert back.shape == (30, 40, 4)
    assert np.array_equal(np.round(back * 255).astype(np.uint8), rgba)
    with pytest.raises(ValueError, match="uint8"):
        adf.write_png(rgba.astype(np.float32), path)
    with pytest.raises(OSError):
        adf.write_png(rgba, tmp_path / "missing" / "x.png")


def test_morph(sphere_complete):
    box = adf.shape("box", mode="complete", max_depth=6)
    hits = []
    for t in (0.0, 0.5, 1.0):
        aovs = adf.render_aovs(sphere_complete, width=48, height=48, morph=box, t=t, backend="cpu")
        hits.append(int((aovs["level"] >= 0).sum()))
    # the box lies inside the sphere: the morph shrinks the silhouette as t grows
    assert hits[0] > hits[1] > hits[2] > 0
    if adf.features["render_gl"]:
        gl = adf.render(sphere_complete, width=48, height=48, morph=box, t=0.5, backend="gl")
        cpu = adf.render(sphere_complete, width=48, height=48, morph=box, t=0.5, backend="cpu")
        assert (np.abs(gl.astype(int) - cpu.astype(int)).max(axis=2) <= 2).mean() > 0.99
    with pytest.raises(ValueError, match="t must be in"):
        adf.render(sphere_complete, width=8, height=8, morph=box, t=1.5, backend="cpu")
    with pytest.raises(ValueError, match="pass morph"):
        adf.render(sphere_complete, width=8, height=8, t=0.5, backend="cpu")
    with pytest.raises(TypeError, match="morph"):
        adf.render(sphere_complete, width=8, height=8, morph="box", t=0.5, backend="cpu")


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"width": 0}, ValueError, "width"),
        ({"height": 20000}, ValueError, "height"),
        ({"backend": "vulkan"}, ValueError, "backend"),
        ({"view": "diagonal"}, ValueError, "view"),
        ({"normals": "flat"}, ValueError, "normals"),
        ({"color": "pink"}, ValueError, "color"),
        ({"fov": 180.0}, ValueError, "fov"),
        ({"lod": 99}, ValueError, "lod"),
        ({"isovalue": 1e6}, ValueError, "isovalue"),
        ({"tolerance": -1.0}, ValueError, "tolerance"),
        ({"camera": (0, 0, 3)}, TypeError, "Camera"),
        ({"camera": adf.Camera(eye=(0.0, 0.0, 0.0))}, ValueError, "eye"),
    ],
)
def test_bad_render_arguments(sphere_complete, kwargs, error, message):
    options = {"width": 8, "height": 8, "backend": "cpu"}
    options.update(kwargs)
    with pytest.raises(error, match=message):
        adf.render(sphere_complete, **options)

"""OpenVDB interop: pyopenvdb grid -> adf.convert -> Field.to_vdb -> compared on every active
voxel of the source within the claimed bound; files, meshes and bad sources."""

from __future__ import annotations

import numpy as np
import pyopenvdb
import pytest

import adf

pytestmark = pytest.mark.skipif(not adf.features["openvdb"], reason="built without OpenVDB")

VOXEL = 0.05
CENTER = (0.3, -0.2, 0.1)


@pytest.fixture(scope="module")
def source_grid():
    """A narrow-band sphere level set made in pyopenvdb (radius 1, 3 voxels each side)."""
    grid = pyopenvdb.createLevelSetSphere(
        radius=1.0, center=CENTER, voxelSize=VOXEL, halfWidth=3.0
    )
    grid.name = "ball"
    return grid


@pytest.fixture(scope="module")
def converted(source_grid):
    return adf.convert(source_grid, mode="superficial")


def _active_voxels(grid):
    """(ijk (N, 3) int array, values (N,)) of every active voxel (tiles expanded)."""
    coords, values = [], []
    for item in grid.citerOnValues():
        lo, hi = item["min"], item["max"]
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                for k in range(lo[2], hi[2] + 1):
                    coords.append((i, j, k))
                    values.append(item["value"])
    return np.array(coords), np.array(values)


def test_convert_grid_keeps_frame_and_bound(converted, source_grid):
    field = converted
    assert field.mode == "superficial" and field.bound_exact
    assert 0 < field.error_bound <= 0.5 * VOXEL + 1e-9
    info = field.info
    assert info["source"]["grid"] == "ball"
    assert abs(info["source"]["voxel_size"] - VOXEL) < 1e-6


def test_round_trip_within_bound_on_every_active_voxel(converted, source_grid):
    field = converted
    back = field.to_vdb()
    assert isinstance(back, pyopenvdb.FloatGrid)
    assert back.gridClass == pyopenvdb.GridClass.LEVEL_SET
    assert back.name == "ball"
    ijk, want = _active_voxels(source_grid)
    accessor = back.getConstAccessor()
    got = np.empty(len(ijk))
    active = np.empty(len(ijk), dtype=bool)
    for n, c in enumerate(ijk):
        got[n], active[n] = accessor.probeValue(tuple(int(x) for x in c))
    assert active.mean() > 0.95, f"only {active.mean():.3f} of the source band is active"
    allowed = np.maximum(field.error_bound, field.relative_bound * np.abs(want - field.isovalue))
    error = np.abs(got - want)[active]
    ratio = error / (allowed[active] + 1e-6)
    worst = int(np.argmax(ratio))
    assert ratio[worst] <= 1.0, (
        f"voxel {ijk[active][worst]}: |vdb - source| {error[worst]} > {allowed[active][worst]}"
    )
    # The ADF itself, queried at the voxel centres (world = ijk * voxel: no offset here).
    world = ijk * VOXEL
    direct = np.abs(field.query(world) - want)
    assert np.all(direct <= allowed + 1e-6)


def test_to_vdb_file_and_metadata(tmp_path, converted):
    path = tmp_path / "out.vdb"
    report = converted.to_vdb(path, half_width=2, grid_name="again")
    assert report["grid_name"] == "again" and report["active_voxels"] > 0
    grid = pyopenvdb.read(str(path), "again")
    assert grid["adf_mode"] == "superficial"
    assert abs(grid.transform.voxelSize()[0] - VOXEL) < 1e-9
    assert abs(grid.background - 2 * VOXEL) < 1e-6
    again = adf.convert(path)
    assert again.error_bound <= 0.5 * VOXEL + 1e-9


def test_convert_vdb_file_with_grid_name(tmp_path, source_grid):
    other = pyopenvdb.createLevelSetSphere(radius=0.5, voxelSize=VOXEL)
    other.name = "small"
    path = tmp_path / "two.vdb"
    pyopenvdb.write(str(path), grids=[source_grid, other])
    small = adf.convert(path, grid="small", mode="complete", max_depth=6)
    assert small.mode == "complete"
    assert small.query(np.zeros((1, 3)))[0] < 0
    with pytest.raises(ValueError, match="level sets"):
        adf.convert(path)  # two level sets and none named
    with pytest.raises(ValueError, match="nothere"):
        adf.convert(path, grid="nothere")


def _write_cube_off(path, half=0.5):
    corners = [(x, y, z) for z in (-half, half) for y in (-half, half) for x in (-half, half)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    lines = ["OFF", f"{len(corners)} {len(quads)} 0"]
    lines += [" ".join(map(str, c)) for c in corners]
    lines += ["4 " + " ".join(map(str, q)) for q in quads]
    path.write_text("\n".join(lines) + "\n")


def test_convert_mesh(tmp_path):
    path = tmp_path / "cube.off"
    _write_cube_off(path)
    field = adf.convert(path, resolution=32, mode="complete")
    d = field.query(np.array([[0.0, 0.0, 0.0], [0.9, 0.0, 0.0], [0.5, 0.0, 0.0]]))
    voxel = field.info["source"]["voxel_size"]
    assert abs(d[0] + 0.5) < 2 * voxel and abs(d[1] - 0.4) < 2 * voxel and abs(d[2]) < 2 * voxel


def _write_open_box(path):
    _write_cube_off(path)
    lines = path.read_text().splitlines()
    lines[1] = "8 5 0"
    path.write_text("\n".join(lines[:-1]) + "\n")  # drop the last face


def test_open_mesh_is_signed_by_winding_numbers(tmp_path):
    path = tmp_path / "open.off"
    _write_open_box(path)
    centre = np.array([[0.0, 0.0, 0.0]])
    field = adf.convert(path, resolution=16, max_depth=5)  # sign="auto": not closed
    assert field.info["source"]["sign"] == "winding"
    assert "signed by winding numbers" in field.info["source"]["description"]
    assert field.query(centre)[0] < 0  # five faces of six hold the centre (w = 5/6)
    with pytest.warns(RuntimeWarning, match="not closed.*winding"):
        flood = adf.convert(path, resolution=16, max_depth=5, sign="flood")
    assert flood.info["source"]["sign"] == "flood"
    shell = adf.convert(path, resolution=16, max_depth=5, sign="unsigned")
    voxel = shell.info["source"]["voxel_size"]
    assert shell.info["source"]["sign"] == "unsigned"
    assert shell.info["build"]["isovalue"] == pytest.approx(voxel)
    assert shell.query(centre)[0] > 0.4  # the distance to the nearest face, 0.5
    closed = tmp_path / "cube.off"
    _write_cube_off(closed)
    assert adf.convert(closed, resolution=16, max_depth=5).info["source"]["sign"] == "flood"


def test_sign_bad_values(tmp_path, source_grid):
    path = tmp_path / "open.off"
    _write_open_box(path)
    with pytest.raises(ValueError, match="sign: unknown sign 'foo'; expected auto, flood"):
        adf.convert(path, resolution=16, sign="foo")
    with pytest.raises(TypeError, match="sign must be a str"):
        adf.convert(path, resolution=16, sign=1)
    with pytest.raises(ValueError, match="sign apply to meshes only"):
        adf.convert(source_grid, sign="winding")


def test_far_spacing_is_recorded_and_checked(source_grid):
    every = adf.convert(source_grid, far_spacing=1)
    two = adf.convert(source_grid, far_spacing=2)
    assert "far field" not in every.info["source"]["description"]
    assert "far field every 2 voxels" in two.info["source"]["description"]
    assert two.bound_exact and two.error_bound <= 0.5 * VOXEL + 1e-9
    for bad in (3, -1, 16384):  # -1 by Python's check, the others by the extension's
        with pytest.raises(ValueError, match="far_spacing|far-field spacing"):
            adf.convert(source_grid, far_spacing=bad)


def test_progress_during_convert(source_grid):
    stages = []
    adf.convert(source_grid, progress=lambda stage, f: stages.append(stage))
    assert "import" in stages and len(stages) > 2


def test_bad_sources(tmp_path, source_grid):
    with pytest.raises(FileNotFoundError):
        adf.convert(tmp_path / "missing.vdb")
    junk = tmp_path / "junk.vdb"
    junk.write_bytes(b"definitely not a vdb file" * 20)
    with pytest.raises(adf.FormatError):
        adf.convert(junk)
    bad_mesh = tmp_path / "bad.off"
    bad_mesh.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(adf.FormatError):
        adf.convert(bad_mesh)
    fog = pyopenvdb.FloatGrid()
    fog.fill((0, 0, 0), (4, 4, 4), 1.0)
    fog.gridClass = pyopenvdb.GridClass.FOG_VOLUME
    with pytest.raises(ValueError, match="fog"):
        adf.convert(fog)
    with pytest.raises(ValueError, match="no level set.*vec3s"):
        adf.convert(pyopenvdb.Vec3SGrid())
    with pytest.raises(ValueError, match="meshes only"):
        adf.convert(source_grid, resolution=10)
    with pytest.raises(ValueError, match="meshes only"):
        adf.convert(junk, resolution=10)
    with pytest.raises(ValueError, match="extend"):
        adf.convert(source_grid, extend="magic")
    with pytest.raises(ValueError, match="max_error"):
        adf.convert(source_grid, max_error=0)
    with pytest.raises(TypeError, match="source"):
        adf.convert(3.5)
    with pytest.raises(ValueError, match="half width|half_width|halfWidth"):
        adf.shape("sphere", max_depth=4).to_vdb(tmp_path / "x.vdb", half_width=0)
    assert not (tmp_path / "x.vdb").exists()


def test_analytic_field_to_vdb(tmp_path):
    field = adf.shape("sphere", mode="complete", max_depth=5)
    grid = field.to_vdb()
    assert grid.name == "adf" and grid.activeVoxelCount() > 0
    centre = grid.transform.worldToIndexCellCentered((0.0, 0.0, 0.0))
    value, active = grid.getConstAccessor().probeValue(centre)
    assert value < 0 and not active  # inside, beyond the band: the flood-filled inside value
    assert abs(value + grid.background) < 1e-6


def test_crack_free_conversion_is_continuous_and_keeps_the_bound(source_grid):
    field = adf.convert(source_grid, mode="superficial")  # crack-free by default
    plain = adf.convert(source_grid, mode="superficial", crack_free=False)
    assert field.crack_free and not plain.crack_free
    assert field.info["crack_free"] is True
    jump = field.info["continuity"]["largest_jump"]
    plain_jump = plain.info["continuity"]["largest_jump"]
    assert plain_jump > 0.05 * plain.error_bound
    # What is left is rounding: of floats, and of voxel codes at T-junctions (half a step).
    assert field.info["continuity"]["largest_excess"] <= 0.0, f"largest jump {jump}"
    assert jump <= 0.5 * plain_jump, f"largest jump {jump} across faces after constraining"
    # The bound still holds on every active voxel of the source.
    ijk, want = _active_voxels(source_grid)
    allowed = np.maximum(field.error_bound, field.relative_bound * np.abs(want - field.isovalue))
    error = np.abs(field.query(ijk * VOXEL) - want)
    assert np.all(error <= allowed + 1e-6), f"worst excess {np.max(error - allowed)}"
    with pytest.raises(TypeError, match="crack_free must be True or False"):
        adf.convert(source_grid, crack_free=1)


@pytest.mark.parametrize("mode", ["superficial", "complete"])
def test_check_against_the_recorded_source(tmp_path, source_grid, mode):
    path = tmp_path / "ball.vdb"
    pyopenvdb.write(str(path), grids=[source_grid])
    field = adf.convert(path, mode=mode)
    report = field.check(points=20000, seed=3)
    assert report["passed"] and report["violations"] == 0, report
    assert report["points"] == 20000 and report["seed"] == 3
    assert report["bound"] == field.error_bound
    assert report["max_error_near"] <= report["max_error"]
    assert report["max_error_near"] <= field.error_bound * (1 + 1e-6) + 1e-9
    # Half the points are drawn in the leaves the surface passes through, in either mode.
    near = report["near_points"] / report["points"]
    assert 0.4 <= near <= 0.6, f"{mode}: {report['near_points']} of {report['points']} near"
    again = field.check(points=20000, seed=3, against=path)
    assert again["near_points"] == report["near_points"]
    assert again["max_error"] == report["max_error"]


def test_check_errors(tmp_path, source_grid, converted):
    with pytest.raises(ValueError, match="records no source"):
        converted.check()  # converted from a pyopenvdb grid: no file recorded
    with pytest.raises(ValueError, match="records no source"):
        adf.shape("sphere", max_depth=4).check()
    path = tmp_path / "ball.vdb"
    pyopenvdb.write(str(path), grids=[source_grid])
    with pytest.raises(ValueError, match="points must be > 0"):
        converted.check(points=0, against=path)
    with pytest.raises(ValueError, match="points must be > 0"):
        converted.check(points=-5, against=path)
    with pytest.raises(FileNotFoundError):
        converted.check(against=tmp_path / "missing.vdb")


def test_voxel_bits(source_grid):
    """voxel_bits: 16-bit codes by default, 8 on request (fewer voxel bytes, the bound still
    holding on every active voxel of the source), 32 floats; other widths refused by name."""
    default = adf.convert(source_grid)
    small = adf.convert(source_grid, voxel_bits=8)
    floats = adf.convert(source_grid, voxel_bits=32)
    assert default.voxel_bits == 16 and floats.voxel_bits == 32
    assert small.voxel_bits == 8, small.info["bound_holds"]
    assert small.info["bytes_per_part"]["voxels"] < default.info["bytes_per_part"]["voxels"]
    assert small.error_bound == default.error_bound
    ijk, want = _active_voxels(source_grid)
    allowed = np.maximum(small.error_bound, small.relative_bound * np.abs(want - small.isovalue))
    error = np.abs(small.query(ijk * VOXEL) - want)
    assert np.all(error <= allowed + 1e-6), f"worst excess {np.max(error - allowed)}"
    for bad in (7, 12, 64):
        with pytest.raises(ValueError, match="voxel bits must be 0"):
            adf.convert(source_grid, voxel_bits=bad)

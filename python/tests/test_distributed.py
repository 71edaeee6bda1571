"""Frame sequences from Python: adf.frame_sequence (the patterns of `adf convert`) and
adf.distributed.convert_frames on a Dask LocalCluster of 2 worker processes, 1 thread each."""

from __future__ import annotations

import os
import time

import pytest

import adf

pytestmark = [
    pytest.mark.skipif(not adf.features["openvdb"], reason="built without OpenVDB"),
    # tornado, inside distributed 2022.12, on Python 3.11: not ours to fix
    pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning"),
]

import distributed  # Debian's python3-distributed (scripts/setup.sh): required, never skipped
import pyopenvdb

import adf.distributed as adf_distributed

FRAMES = 4
OPTIONS = {"mode": "complete"}


@pytest.fixture(scope="module")
def sequence(tmp_path_factory) -> str:
    """Four level-set frames cache/fluid.0001.vdb .. 0004.vdb (spheres of growing radius)."""
    folder = tmp_path_factory.mktemp("frames") / "cache"
    folder.mkdir()
    for frame in range(1, FRAMES + 1):
        grid = pyopenvdb.createLevelSetSphere(
            radius=0.5 + 0.1 * frame, center=(0.1 * frame, 0, 0), voxelSize=0.05, halfWidth=3
        )
        grid.name = "fluid"
        pyopenvdb.write(str(folder / f"fluid.{frame:04d}.vdb"), grids=[grid])
    return str(folder / "fluid.####.vdb")


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of 2 worker processes with 1 thread each."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as local:
        yield local


def test_frame_sequence_expands_every_token_style(sequence):
    folder = os.path.dirname(sequence)
    inputs = [os.path.join(folder, f"fluid.{f:04d}.vdb") for f in range(1, FRAMES + 1)]
    for pattern in ("fluid.####.vdb", "fluid.%04d.vdb", "fluid.$F4.vdb", "fluid.${F4}.vdb"):
        frames = adf.frame_sequence(os.path.join(folder, pattern), "out/f.$F.adf")
        assert [f.frame for f in frames] == [1, 2, 3, 4], pattern
        assert [f.input for f in frames] == inputs, pattern
        assert frames[2].output == "out/f.3.adf"
        assert not frames[2].up_to_date
    given = adf.frame_sequence(sequence, None, "1-9x4")
    assert [(f.frame, os.path.basename(f.input), f.output) for f in given] == [
        (1, "fluid.0001.vdb", ""), (5, "fluid.0005.vdb", ""), (9, "fluid.0009.vdb", "")]
    assert adf.frame_range([3, 1, 3]) == [1, 3]
    assert adf.frame_path("a.%03d.png", 7) == "a.007.png"


def test_frame_sequence_refuses_what_the_cli_refuses(sequence):
    with pytest.raises(ValueError, match="holds no frame token, but the input"):
        adf.frame_sequence(sequence, "one.adf")
    with pytest.raises(ValueError, match="refusing to overwrite"):
        adf.frame_sequence(sequence, sequence.replace("####", "%04d"))
    with pytest.raises(ValueError, match="frame range '5-1'"):
        adf.frame_sequence(sequence, "o.####.adf", "5-1")
    with pytest.raises(ValueError, match="no file matches"):
        adf.frame_sequence(sequence.replace("fluid", "none"), "o.####.adf")
    with pytest.raises(TypeError, match="frame numbers must be ints"):
        adf.frame_sequence(sequence, "o.####.adf", [1, "2"])


def test_convert_frames_on_a_local_cluster_matches_direct_conversions(sequence, tmp_path):
    out = str(tmp_path / "adf" / "fluid.$F4.adf")  # the folder does not exist yet
    workers = set()
    # No client, no scheduler: a LocalCluster of 2 worker processes (1 thread each) for the call.
    results = adf_distributed.convert_frames(sequence, out, n_workers=2, **OPTIONS)
    assert [r.frame for r in results] == [1, 2, 3, 4]
    for r in results:
        assert r.status == "ok" and r.ok, r
        assert r.output == str(tmp_path / "adf" / f"fluid.{r.frame:04d}.adf")
        assert r.seconds > 0 and r.timings["subdivide"] >= 0
        workers.add(r.worker)
        direct = adf.convert(r.input, **OPTIONS)
        written = adf.load(r.output)
        assert written.content_digest == direct.content_digest == r.content_digest, r.frame
        assert written.mode == "complete"
    # Each frame is its own surface: the digests differ.
    assert len({r.content_digest for r in results}) == FRAMES
    assert None not in workers and 1 <= len(workers) <= 2, workers


def test_convert_frames_reports_failures_per_frame_and_skips_up_to_date(
    sequence, cluster, tmp_path
):
    folder = tmp_path / "cache"
    folder.mkdir()
    for frame in (1, 2, 3):
        src = sequence.replace("####", f"{frame:04d}")
        (folder / os.path.basename(src)).write_bytes(open(src, "rb").read())
    (folder / "fluid.0002.vdb").write_bytes(b"not a vdb")  # corrupt, in the middle
    pattern = str(folder / "fluid.####.vdb")
    out = str(tmp_path / "o.####.adf")
    seen = []
    # Any cluster, by its scheduler's address (a dask-scheduler elsewhere works the same way).
    results = adf_distributed.convert_frames(
        pattern, out, "1-4", scheduler=cluster.scheduler_address, on_result=seen.append, **OPTIONS
    )
    assert [r.status for r in results] == ["ok", "error", "ok", "error"]
    assert {r.worker for r in results} <= set(cluster.scheduler_info["workers"])
    assert sorted(r.frame for r in seen) == [1, 2, 3, 4]
    assert results[1].error_kind == "input" and "fluid.0002.vdb" in results[1].error
    assert "FormatError" in results[1].error
    assert results[3].error_kind == "input" and "FileNotFoundError" in results[3].error
    assert sorted(os.listdir(tmp_path)) == ["cache", "o.0001.adf", "o.0003.adf"]

    # A client of one's own, left open: up-to-date frames are skipped unless forced.
    with distributed.Client(cluster) as client:
        # The workers convert with the adf this test imports (the installed one, in
        # scripts/test_install.sh), not another found on their path.
        assert set(client.run(lambda: adf.__file__).values()) == {adf.__file__}
        before = os.stat(tmp_path / "o.0001.adf").st_mtime_ns
        again = adf_distributed.convert_frames(pattern, out, [1, 3], client=client, **OPTIONS)
        assert [r.status for r in again] == ["skipped", "skipped"]
        assert os.stat(tmp_path / "o.0001.adf").st_mtime_ns == before
        time.sleep(0.01)
        forced = adf_distributed.convert_frames(
            pattern, out, [1], client=client, force=True, **OPTIONS
        )
        assert forced[0].status == "ok"
        assert os.stat(tmp_path / "o.0001.adf").st_mtime_ns > before
        assert forced[0].content_digest == results[0].content_digest


def test_convert_frames_checks_its_arguments(sequence, cluster):
    with pytest.raises(TypeError, match="no option 'max_eror'"):
        adf_distributed.convert_frames(sequence, "o.####.adf", max_eror=1.0)
    with pytest.raises(TypeError, match="'threads' is set per frame"):
        adf_distributed.convert_frames(sequence, "o.####.adf", threads=2)
    with pytest.raises(ValueError, match="not both"):
        adf_distributed.convert_frames(
            sequence, "o.####.adf", client=object(), scheduler=cluster.scheduler_address
        )
    with pytest.raises(ValueError, match="holds no frame token"):
        adf_distributed.convert_frames(sequence, "o.adf", scheduler=cluster.scheduler_address)

"""Convert frame sequences on a Dask cluster (``dask.distributed``), or on a local one.

Frames are independent, so a sequence scales over machines by handing each frame to a Dask worker;
each worker converts its frames with :func:`adf.convert` (the code path of ``adf convert``) and
writes them with :meth:`adf.Field.save`. One very large level set is a different problem: that is
the sparse conversion's job, on one machine (see README.md, "Frame sequences")::

    import adf.distributed
    results = adf.distributed.convert_frames("cache/fluid.####.vdb", "adf/fluid.####.adf",
                                             frames="1-240", mode="complete")
    failed = [r for r in results if not r.ok]

Without ``client`` or ``scheduler`` a ``LocalCluster`` of worker processes is started for the call
and closed after it; with ``scheduler="tcp://host:8786"`` (a ``dask-scheduler``), the same call runs
on that cluster's workers. The workers must see the files under the same paths (a shared file
system) and have the same ``adf`` installed. Importing this module needs Debian's
``python3-distributed``.
"""

from __future__ import annotations

import inspect
import os
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional

import distributed

from . import _adf
from ._arrays import PathLike, integer, path_arg
from ._field import convert
from ._frames import Frames, frame_range, frame_sequence, is_up_to_date

__all__ = ["FrameResult", "convert_frames"]

# Peak memory of one conversion per byte of its .vdb file, as the `adf` program assumes
# (src/apps/adf/frames.h): for the default number of local workers.
_BYTES_PER_INPUT_BYTE = 8.0


@dataclass
class FrameResult:
    """What became of one frame."""

    frame: int  #: the frame number
    input: str  #: the input file
    output: str  #: the output .adf file
    #: ``"ok"`` (converted and written), ``"skipped"`` (output up to date) or ``"error"``
    status: str
    error: Optional[str] = None  #: the error's message (``"ValueError: ..."``), if it failed
    #: ``"input"`` (a bad or missing file, bad options: ``ValueError``, ``OSError``) or
    #: ``"internal"`` (anything else, a worker that died included), if it failed
    error_kind: Optional[str] = None
    seconds: float = 0.0  #: wall-clock seconds on the worker (read, convert, write)
    #: the build's stage timings (``Field.info["timings"]``: extend, subdivide, normals, ...)
    timings: Dict[str, float] = field(default_factory=dict)
    content_digest: Optional[str] = None  #: of the written field (:attr:`adf.Field.content_digest`)
    worker: Optional[str] = None  #: address of the Dask worker that ran it

    @property
    def ok(self) -> bool:
        """True unless the frame failed (a skipped frame is fine)."""
        return self.status != "error"


def _worker_address() -> Optional[str]:
    """The address of the Dask worker running this task (None outside a worker)."""
    try:
        return distributed.get_worker().address
    except ValueError:
        return None


def _convert_frame(
    frame: int,
    source: str,
    output: str,
    *,
    force: bool,
    options: Dict[str, Any],
    threads: Dict[str, int],
) -> FrameResult:
    """One frame, on a worker: skip it if up to date, else convert and save it. Never raises for
    the frame's own errors: they are returned."""
    start = time.perf_counter()
    worker = _worker_address()
    result = FrameResult(frame, source, output, "ok", worker=worker)
    try:
        if not force and is_up_to_date(source, output):
            result.status = "skipped"
            return result
        folder = os.path.dirname(output)
        if folder:
            os.makedirs(folder, exist_ok=True)
        nthreads = threads.get(worker or "", 0) or None
        converted = convert(source, threads=nthreads, **options)
        converted.save(output)
        result.content_digest = converted.content_digest
        result.timings = dict(converted.info.get("timings", {}))
    except (ValueError, OSError) as exc:  # adf.FormatError is a ValueError
        result.status, result.error_kind = "error", "input"
        result.error = f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # noqa: BLE001 - reported per frame, as the CLI does
        result.status, result.error_kind = "error", "internal"
        result.error = f"{type(exc).__name__}: {exc}"
    finally:
        result.seconds = time.perf_counter() - start
    return result


def _usable_cores() -> int:
    """The cores this process may run on (its affinity mask), as TBB counts them."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _threads_per_worker(client: "distributed.Client") -> Dict[str, int]:
    """For each worker, its share of its machine's cores: the cores divided by the task threads
    of all the workers on that machine (so that workers on one machine do not oversubscribe it)."""
    cores = client.run(_usable_cores)
    workers = client.scheduler_info()["workers"]
    per_host: Counter = Counter()
    for info in workers.values():
        per_host[info["host"]] += info["nthreads"]
    return {
        address: max(1, int(cores.get(address) or 1) // max(1, per_host[info["host"]]))
        for address, info in workers.items()
    }


def _default_workers(plan_inputs: List[str], frames: int) -> int:
    """Local workers when not told: the `adf` program's rule (cores, frames, memory)."""
    largest = 0
    for path in plan_inputs:
        try:
            largest = max(largest, os.path.getsize(path))
        except OSError:
            pass
    return _adf.choose_frame_jobs(
        _usable_cores(),
        frames,
        float(largest),
        _BYTES_PER_INPUT_BYTE,
        float(_adf.available_memory_bytes()),
    )


def convert_frames(
    input_pattern: PathLike,
    output_pattern: PathLike,
    frames: Frames = None,
    *,
    client: Optional["distributed.Client"] = None,
    scheduler: Optional[str] = None,
    n_workers: Optional[int] = None,
    force: bool = False,
    on_result: Optional[Callable[[FrameResult], Any]] = None,
    **convert_options: Any,
) -> List[FrameResult]:
    """Convert every frame of a sequence into an ADF on a Dask cluster.

    Args:
        input_pattern: the .vdb (or mesh) files, with a frame token in the file name: ``####``,
            ``%04d`` or ``$F4`` (see :func:`adf.frame_sequence`).
        output_pattern: the .adf files to write, with a frame token too. Outputs are never an
            input; they are written atomically; their folder is made if missing.
        frames: ``"1-240"``, ``"1-240x2"``, ``"1,5,10-20"``, frame numbers, or None for every
            input file the pattern matches (globbed here, on the calling machine).
        client: a ``distributed.Client`` to use (left open).
        scheduler: the address of a Dask scheduler (``"tcp://host:8786"``) to connect to instead;
            the connection is closed at the end.
        n_workers: without ``client`` and ``scheduler``, the local worker processes to start
            (one task thread each); None = as many as the cores, the frames and the memory allow
            (the ``adf`` program's ``--jobs`` rule).
        force: convert frames whose output is up to date too (otherwise they are skipped).
        on_result: called on the calling machine with each :class:`FrameResult` as it arrives.
        convert_options: options of :func:`adf.convert` (``mode``, ``max_error``, ``relative``,
            ``max_depth``, ``isovalue``, ``grid``, ``resolution``, ``voxel_size``, ``extend``,
            ``far_spacing``, ``sign``), the same for every frame. Each worker's conversions use its share of
            its machine's cores (the cores over the task threads of the workers there).

    Returns:
        One :class:`FrameResult` per frame, in frame order. A frame that fails does not stop the
        others and raises nothing: its result says ``status="error"`` and why.

    Raises:
        ValueError: on bad patterns or frames (see :func:`adf.frame_sequence`), or both
            ``client`` and ``scheduler``. TypeError: on an option :func:`adf.convert` does not
            take.
    """
    where = "adf.distributed.convert_frames"
    for name in ("source", "progress", "threads"):
        if name in convert_options:
            raise TypeError(f"{where}: '{name}' is set per frame and cannot be given")
    unknown = sorted(set(convert_options) - set(inspect.signature(convert).parameters))
    if unknown:
        raise TypeError(f"{where}: adf.convert takes no option {', '.join(map(repr, unknown))}")
    if client is not None and scheduler is not None:
        raise ValueError(f"{where}: give client or scheduler, not both")
    plan = frame_sequence(
        path_arg(input_pattern, where), path_arg(output_pattern, where), frame_range(frames, where)
    )

    own_cluster = None
    own_client = None
    if client is None:
        if scheduler is not None:
            own_client = distributed.Client(scheduler)
        else:
            workers = (
                _default_workers([p.input for p in plan], len(plan))
                if n_workers is None
                else integer(n_workers, "n_workers", where, 1, 4096)
            )
            own_cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            own_client = distributed.Client(own_cluster)
        client = own_client
    try:
        threads = _threads_per_worker(client)
        futures = client.map(
            _convert_frame,
            [p.frame for p in plan],
            [p.input for p in plan],
            [p.output for p in plan],
            pure=False,
            force=bool(force),
            options=dict(convert_options),
            threads=threads,
        )
        index = {future.key: i for i, future in enumerate(futures)}
        results: List[Optional[FrameResult]] = [None] * len(plan)
        for future in distributed.as_completed(futures):
            i = index[future.key]
            try:
                result = future.result()
            except Exception as exc:  # noqa: BLE001 - the task itself died (a killed worker)
                p = plan[i]
                result = FrameResult(
                    p.frame, p.input, p.output, "error",
                    error=f"{type(exc).__name__}: {exc}", error_kind="internal",
                )
            results[i] = result
            if on_result is not None:
                on_result(result)
        return [r for r in results if r is not None]
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()

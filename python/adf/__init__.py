"""adf: GPU-friendly adaptively sampled distance fields (Bastos & Celes 2008) for OpenVDB users.

Build error-bounded complete or superficial ADFs from VDB level sets, meshes or analytic shapes,
query distances, gradients and normals on numpy arrays, render them, and export them back to VDB::

    import adf, numpy as np
    field = adf.shape("torus", mode="complete", max_error=1e-3)
    d = field.query(np.random.rand(1000, 3) - 0.5)        # (1000,) signed distances
    field.save("torus.adf")
    grid = adf.convert("bunny.vdb").to_vdb()               # a pyopenvdb.FloatGrid

Errors: ``ValueError`` for bad arguments, :class:`FormatError` (a ``ValueError``) for corrupt or
unsupported files, ``OSError`` (``FileNotFoundError`` for a missing file) for files that cannot
be read or written, :class:`GpuError` (a ``RuntimeError``) for OpenGL failures.

Frame sequences: :func:`frame_sequence` expands ``fluid.####.vdb`` / ``%04d`` / ``$F4`` patterns
and frame ranges as ``adf convert`` does; ``adf.distributed.convert_frames`` (imported on first
use; needs dask.distributed) converts a sequence on a local or remote Dask cluster.

``adf.plots`` (imported on first use; needs matplotlib) draws slices and accuracy-cost figures.
``adf.features`` says which optional parts this build has (OpenVDB, CPU and GL rendering).
"""

from __future__ import annotations

import importlib
from typing import Any, Dict

try:
    from . import _adf
except ImportError as _exc:  # pragma: no cover - only without a built extension
    raise ImportError(
        "adf: the compiled extension adf._adf is missing or does not load "
        f"({_exc}). Build the project with CMake (ADF_BUILD_PYTHON=ON) and put "
        "<build>/python on PYTHONPATH, or install it; use Debian's /usr/bin/python3."
    ) from _exc

from ._field import (
    Field,
    ProgressCallback,
    convert,
    from_bytes,
    load,
    shape,
    shape_distance,
)
from ._frames import Frame, frame_path, frame_range, frame_sequence, is_up_to_date

#: Corrupt, truncated or unsupported bytes (a bad .adf, .vdb or mesh file). A ``ValueError``.
FormatError = _adf.FormatError
FormatError.__module__ = "adf"
FormatError.__doc__ = (
    "Corrupt, truncated or unsupported bytes: a bad .adf, .vdb or mesh file. A ValueError "
    "subclass (a bad file is bad data handed to us, as json.JSONDecodeError is)."
)
#: An OpenGL failure (no context, a shader that does not compile...). A ``RuntimeError``.
GpuError = _adf.GpuError
GpuError.__module__ = "adf"
GpuError.__doc__ = "An OpenGL failure: no context, a shader that does not compile. A RuntimeError."

__version__: str = _adf.__version__

#: Which optional parts this build has: ``openvdb`` (convert, to_vdb), ``render_cpu``
#: (render, render_aovs with backend="cpu", morphs included), ``render_gl`` (backend="gl"), and
#: ``tetgen`` (tetmesh), the ``max_level`` and ``format_version`` of packed ADFs.
features: Dict[str, Any] = dict(_adf.features())

__all__ = [
    "Field",
    "FormatError",
    "Frame",
    "GpuError",
    "ProgressCallback",
    "features",
    "frame_path",
    "frame_range",
    "frame_sequence",
    "from_bytes",
    "is_up_to_date",
    "load",
    "shape",
    "shape_distance",
]

if features["openvdb"]:
    __all__ += ["convert"]
else:  # a function that is not built is not there
    del convert

if features.get("tetgen"):
    from ._tetmesh import TetMesh, tetmesh

    __all__ += ["TetMesh", "tetmesh"]

if features["render_cpu"]:
    from ._render import Camera, render, render_aovs, write_png

    __all__ += ["Camera", "render", "render_aovs", "write_png"]


def __getattr__(name: str) -> Any:
    """Import ``adf.plots`` and ``adf.distributed`` on first use, so ``import adf`` loads neither
    matplotlib nor dask."""
    if name in ("plots", "distributed"):
        return importlib.import_module("." + name, __name__)
    raise AttributeError(f"module 'adf' has no attribute '{name}'")

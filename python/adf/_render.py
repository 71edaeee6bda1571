"""Sphere-traced renders of a Field into numpy arrays (Bastos & Celes 2008, section 4).

Two backends draw the same image: ``"gl"``, the OpenGL 4.5 ray caster through a headless EGL
context (Mesa's llvmpipe without a GPU), and ``"cpu"``, the CPU tracer, which walks the same cells
with the shader's float arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import _adf
from ._arrays import MAX_LEVEL, PathLike, choice, integer, number, path_arg, vector3
from ._field import Field

# The names the C++ renderer parses (none in a build without it, where render() says so).
_CHOICES: Dict[str, Any] = (
    _adf.render_choices()
    if hasattr(_adf, "render_choices")
    else {"views": [], "normals": [], "colors": [], "backends": []}
)
_VIEWS = tuple(_CHOICES["views"])
_NORMALS = tuple(_CHOICES["normals"])
_COLORS = tuple(_CHOICES["colors"])
_BACKENDS = tuple(_CHOICES["backends"])


@dataclass(frozen=True)
class Camera:
    """A pinhole camera in world units.

    Attributes:
        eye: world position of the eye.
        target: world point at the centre of the image.
        up: approximate up direction (need not be orthogonal to the view direction).
        fov: vertical field of view, degrees, in (0, 180).
    """

    eye: Tuple[float, float, float]
    target: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: Tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 40.0

    def _as_tuple(self, where: str) -> Tuple[float, ...]:
        """The 10 numbers the C++ side takes: eye, target, up, fov."""
        values = (
            vector3(self.eye, "camera.eye", where)
            + vector3(self.target, "camera.target", where)
            + vector3(self.up, "camera.up", where)
            + (number(self.fov, "camera.fov", where),)
        )
        return values


def render_aovs(
    field: Field,
    *,
    width: int = 512,
    height: int = 512,
    camera: Optional[Camera] = None,
    view: str = "iso",
    fov: float = 40.0,
    isovalue: Optional[float] = None,
    lod: Optional[int] = None,
    normals: str = "smooth",
    color: str = "shade",
    max_iterations: int = 128,
    tolerance: Optional[float] = None,
    backend: str = "gl",
    morph: Optional[Field] = None,
    t: float = 0.0,
    morph_fit: bool = False,
) -> Dict[str, np.ndarray]:
    """Render ``field`` and return the colour with every arbitrary output value (AOV).

    Args:
        field: the ADF.
        width, height: image size in pixels.
        camera: an :class:`adf.Camera`; None = a preset ``view`` fitted to the surface.
        view: ``"iso"``, ``"front"`` (looks along -z), ``"back"`` (+z), ``"side"`` (-x) or
            ``"top"`` (-y).
        fov: vertical field of view of the preset view, degrees.
        isovalue: iso-surface to draw, world units (offset surfaces); None = the field's build
            isovalue. A value outside the distances the ADF holds is a ``ValueError``.
        lod: LOD cap: deepest octree level used (None = all).
        normals: ``"smooth"`` (normal texture) or ``"cell"`` (cell gradients, C1 seams visible).
        color: ``"shade"`` (Phong), ``"level"`` (tinted by cell level) or ``"iterations"``
            (heat map of sphere-tracing steps).
        max_iterations: sphere-tracing step cap; a ray that reaches it is a miss.
        tolerance: hit tolerance, world units, larger than the error bound (None = automatic).
        backend: ``"gl"`` or ``"cpu"``.
        morph: a second field to morph towards (paper section 5): the surface drawn is the zero
            set of ``(1 - t) * dA + t * dB``, shaded with the interpolated normals. None = draw
            ``field`` alone.
        t: morph weight of ``morph``, in [0, 1].
        morph_fit: morphs: move and scale ``morph``'s surface box onto ``field``'s (centres
            matched, longest sides equal) instead of keeping both where they are in the world.

    Returns:
        A dict of arrays, row 0 at the top: ``rgba`` (H, W, 4) uint8 (straight alpha; misses are
        (0, 0, 0, 0)), ``depth`` (H, W) float32 distance from the eye (inf on misses), ``normal``
        (H, W, 3) float32, ``level`` (H, W) int32 (-1 on misses), ``iterations`` (H, W) int32.

    Raises:
        ValueError: on bad arguments. adf.GpuError: if the GL backend has no OpenGL 4.5 context.
    """
    where = "adf.render"
    if not isinstance(field, Field):
        raise TypeError(f"{where}: field must be an adf.Field, got {type(field).__name__}")
    w = integer(width, "width", where, 1, 16384)
    h = integer(height, "height", where, 1, 16384)
    cam = None
    if camera is not None:
        if not isinstance(camera, Camera):
            raise TypeError(f"{where}: camera must be an adf.Camera or None")
        cam = camera._as_tuple(where)
    choice(view, "view", where, _VIEWS)
    f = number(fov, "fov", where)
    if not 0.0 < f < 180.0:
        raise ValueError(f"{where}: fov must be in (0, 180) degrees, got {f}")
    iso = None if isovalue is None else number(isovalue, "isovalue", where)
    level = -1 if lod is None else integer(lod, "lod", where, 0, MAX_LEVEL)
    choice(normals, "normals", where, _NORMALS)
    choice(color, "color", where, _COLORS)
    iters = integer(max_iterations, "max_iterations", where, 1, 1 << 20)
    tol = 0.0 if tolerance is None else number(tolerance, "tolerance", where)
    if tolerance is not None and tol <= 0.0:
        raise ValueError(f"{where}: tolerance must be > 0, got {tol}")
    choice(backend, "backend", where, _BACKENDS)
    if morph is not None and not isinstance(morph, Field):
        raise TypeError(f"{where}: morph must be an adf.Field or None, got {type(morph).__name__}")
    weight = number(t, "t", where)
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"{where}: t must be in [0, 1], got {weight}")
    if morph is None and weight != 0.0:
        raise ValueError(f"{where}: t is the weight of a morph; pass morph=<second field>")
    if backend == "gl" and not _adf.features()["render_gl"]:
        raise ValueError(
            f"{where}: this build has no OpenGL renderer (ADF_BUILD_RENDER=OFF); use backend='cpu'"
        )
    return dict(
        _adf.render(
            field._impl, w, h, cam, view, f, iso, level, normals, color, iters, tol, backend,
            None if morph is None else morph._impl, weight, bool(morph_fit),
        )
    )


def render(field: Field, **options: Any) -> np.ndarray:
    """Render ``field`` to an (H, W, 4) uint8 RGBA image; options as :func:`render_aovs`."""
    return render_aovs(field, **options)["rgba"]


def write_png(rgba: Any, path: PathLike) -> None:
    """Write an (H, W, 4) uint8 RGBA array (row 0 at the top) as a PNG file, atomically.

    Raises:
        ValueError: on another shape or dtype. OSError: if the file cannot be written.
    """
    arr = np.asarray(rgba)
    if arr.dtype != np.uint8 or arr.ndim != 3 or arr.shape[2] != 4:
        raise ValueError(
            f"adf.write_png: expected an (H, W, 4) uint8 array, got {arr.dtype} {tuple(arr.shape)}"
        )
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError("adf.write_png: the image is empty")
    _adf.write_png(np.ascontiguousarray(arr), path_arg(path, "adf.write_png"))

"""The ``Field`` class and the functions that make one: ``load``, ``from_bytes``, ``shape`` and
``convert`` (Bastos & Celes 2008: error-bounded complete or superficial ADFs built top-down)."""

from __future__ import annotations

import json
import os
import sys
import tempfile
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _adf
from ._arrays import (
    MAX_LEVEL,
    PathLike,
    as_points,
    check_max_level,
    choice,
    existing_file,
    flag,
    integer,
    number,
    path_arg,
    positive,
    vector3,
)

#: A progress callback: ``progress(stage, fraction)``, stage a name such as ``"subdivide"``,
#: fraction in [0, 1]. It is called from the calling thread; an exception it raises aborts the
#: build and propagates (so does Ctrl-C).
ProgressCallback = Callable[[str, float], Any]

_MODES = ("superficial", "complete")
_MESH_EXTENSIONS = (".off", ".obj", ".stl", ".ply")
_EXTEND_METHODS = ("fast-sweeping", "exact", "none")


class Field:
    """A packed adaptively sampled distance field (paper section 3), ready to query or render.

    Make one with :func:`adf.load`, :func:`adf.shape`, :func:`adf.convert` or
    :func:`adf.from_bytes`. A field is immutable; it can be pickled (as its .adf bytes).

    All distances and coordinates are in world units. Points outside the domain (see
    :attr:`bounds`) are clamped onto its boundary before the lookup.
    """

    __slots__ = ("_impl",)

    def __init__(self, impl: "_adf.Adf") -> None:
        """Wrap a compiled ADF; use the module-level functions rather than this constructor."""
        if not isinstance(impl, _adf.Adf):
            raise TypeError(
                "Field() wraps a compiled ADF; use adf.load, adf.shape or adf.convert to make one"
            )
        self._impl = impl

    # What it is -------------------------------------------------------------------------------

    @property
    def info(self) -> Dict[str, Any]:
        """Everything ``adf info`` shows, as a new dict: cells and leaves per level, bytes per
        part, the error bound and where it holds, the build options and timings, the source, and
        the ``content_digest`` (see :attr:`content_digest`)."""
        return json.loads(self._impl.info_json())

    @property
    def content_digest(self) -> str:
        """What the field *is*, as 16 hex digits (FNV-1a 64 over its cells, hash, voxels, normals,
        frame, build options, bound and source record, but not its timings or file paths): equal
        for fields built from the same input with the same options, whatever the thread count or
        the run, and kept by a save and load."""
        return self._impl.content_digest

    @property
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]:
        """The domain cube (the root cell) as ``((xmin, ymin, zmin), (xmax, ymax, zmax))``."""
        origin = tuple(self._impl.origin)
        size = self._impl.size
        return (
            (origin[0], origin[1], origin[2]),
            (origin[0] + size, origin[1] + size, origin[2] + size),
        )

    @property
    def mode(self) -> str:
        """``"complete"`` or ``"superficial"``."""
        return self._impl.mode

    @property
    def error_bound(self) -> float:
        """The absolute error bound the builder guarantees, world units. It holds everywhere in a
        complete ADF, and in a superficial one in the cells that meet the iso-surface; see
        :attr:`relative_bound` and :attr:`bound_statement`."""
        return self._impl.error_bound

    @property
    def relative_bound(self) -> float:
        """Superficial ADFs: away from the iso-surface ``|error(p)| <= max(error_bound,
        relative_bound * |d(p) - isovalue|)``. 0 for complete ADFs."""
        return self._impl.relative_bound

    @property
    def bound_exact(self) -> bool:
        """True if the bound is proven at every point (a source on a lattice, such as a VDB level
        set, checked at every source voxel); False if it was checked at sample points only."""
        return self._impl.bound_exact

    @property
    def crack_free(self) -> bool:
        """True if the build constrained every T-junction (``crack_free=True``): the distance is
        then continuous across every face between cells, up to rounding. The measured
        largest jump is ``info["continuity"]["largest_jump"]``, for any field."""
        return self._impl.crack_free

    @property
    def voxel_bits(self) -> int:
        """Bits of a stored distance: 8 or 16 (codes with a decode per voxel block) or 32
        (floats); the builder keeps the fewest with which the bound still holds."""
        return self._impl.voxel_bits

    @property
    def normals(self) -> str:
        """Where the smooth shading normals come from: ``"stored"`` (a normal texture of the
        source's normals, 2 bytes a texel) or ``"field"`` (a distance-only ADF, built with
        ``normals="field"``: the normal is taken from the voxels of the cell's block, as the
        ray casters do; :meth:`normal` does the same)."""
        return self._impl.normals

    @property
    def bound_statement(self) -> str:
        """One sentence saying what the bound is and where it holds."""
        return self._impl.bound_statement()

    @property
    def isovalue(self) -> float:
        """The iso-surface the ADF was refined for, world units."""
        return self._impl.isovalue

    @property
    def depth(self) -> int:
        """The deepest octree level present (the root is level 0)."""
        return self._impl.depth

    @property
    def cell_count(self) -> int:
        """Number of octree cells (internal and leaves)."""
        return self._impl.cell_count

    @property
    def nbytes(self) -> int:
        """Bytes of the packed arrays (voxels, normals, cell table, offset table)."""
        return self._impl.total_bytes

    def __repr__(self) -> str:
        """A one-line summary."""
        (lo, hi) = self.bounds
        return (
            f"<adf.Field {self.mode} depth={self.depth} cells={self.cell_count} "
            f"error_bound={self.error_bound:.3g} domain={lo}..{hi}>"
        )

    def __reduce__(self) -> Tuple[Callable[[bytes], "Field"], Tuple[bytes]]:
        """Pickle as the .adf bytes."""
        return (from_bytes, (self.to_bytes(),))

    def describe(self) -> str:
        """The text ``adf info`` prints: a few aligned lines and a per-level table."""
        return self._impl.info_text()

    # Queries ----------------------------------------------------------------------------------

    def _batch(self, kind: str, where: str, points: Any, max_level: Optional[int]) -> np.ndarray:
        """Check the arguments and run one batched query of ``kind`` in C++."""
        pts = as_points(points, where)
        level = check_max_level(max_level, where)
        return self._impl.query_batch(kind, pts, level)

    def query(self, points: Any, max_level: Optional[int] = None) -> np.ndarray:
        """Signed distance at each point (negative inside), world units.

        The points are spread over threads (TBB) with the GIL released; the result equals the
        C++ ``adf::Query`` bit for bit.

        Args:
            points: ``(N, 3)`` float32 or float64 array (any strides), world units.
            max_level: LOD cap: use no cell deeper than this level (None = the whole tree).

        Returns:
            ``(N,)`` float64 array; NaN where a point has a NaN or infinite coordinate.

        Raises:
            ValueError: on a wrong shape, dtype or ``max_level``.
        """
        return self._batch("distance", "Field.query", points, max_level)

    def gradient(self, points: Any, max_level: Optional[int] = None) -> np.ndarray:
        """Gradient of the trilinear reconstruction of the cell holding each point.

        Cell-local (it jumps across cell faces, the paper's C1 seams); see :meth:`normal` for
        the smooth normals. Arguments as :meth:`query`.

        Returns:
            ``(N, 3)`` float64 array (world units per world unit); NaN rows for NaN points.
        """
        return self._batch("gradient", "Field.gradient", points, max_level)

    def normal(self, points: Any, max_level: Optional[int] = None) -> np.ndarray:
        """Smooth unit normal at each point, from the normal texture (paper section 4.3), or,
        for a distance-only field (:attr:`normals` ``"field"``), from the voxels of the cell's
        block as the ray casters take it.

        Arguments as :meth:`query`.

        Returns:
            ``(N, 3)`` float64 array of unit vectors; NaN rows for NaN points.
        """
        return self._batch("normal", "Field.normal", points, max_level)

    def to_mesh(
        self,
        isovalue: Optional[float] = None,
        adaptivity: Optional[float] = None,
        tolerance: Optional[float] = None,
    ) -> Tuple[np.ndarray, np.ndarray]:
        """The iso-surface as a closed, consistently oriented 2-manifold triangle mesh.

        The mesh ``adf mesh`` writes: dual contouring on the lattice of the field's finest cells,
        vertices merged up the octree as ``adaptivity`` allows, sharp edges kept where the
        gradients show one. Every edge belongs to exactly two triangles, triangles face outward
        (counter-clockwise seen from where the distance is above the isovalue), and every vertex
        ``v`` has ``abs(query(v) - isovalue)`` at most ``error_bound`` plus a hundredth of the
        finest cell's side (where the reconstruction of an ADF that is not crack-free jumps across
        the isovalue, a vertex may sit on the jump instead).

        With ``tolerance``, the mesh is then simplified by edge collapse (cheapest quadric error
        first), still a closed oriented 2-manifold, and every triangle a collapse makes has
        ``abs(query(s) - isovalue) <= tolerance - error_bound`` at its sample points ``s`` (its
        vertices, its centroid and a barycentric lattice one finest cell apart): there the source
        the field was built from is within ``tolerance`` of the isovalue.

        Args:
            isovalue: the iso-surface, world units (None: the field's build isovalue).
            adaptivity: in [0, 1], as OpenVDB's ``volumeToMesh``: 0 a vertex per crossed finest
                cell; 1 the coarsest mesh whose vertices' tangent planes stay within the field's
                error bound of the surface they replace (None: 0, or 1 with a tolerance).
            tolerance: world units, at least ``error_bound`` (None: no simplification).

        Returns:
            ``(vertices, triangles)``: an ``(N, 3)`` float64 array of world positions and an
            ``(M, 3)`` int64 array of indices into it.

        Raises:
            ValueError: if ``adaptivity`` is outside [0, 1], ``tolerance`` is below the error
                bound, or the iso-surface is not closed inside the domain or does not exist.
        """
        where = "Field.to_mesh"
        nan = float("nan")
        iso = nan if isovalue is None else number(isovalue, "isovalue", where)
        level = None if adaptivity is None else number(adaptivity, "adaptivity", where)
        tol = nan if tolerance is None else number(tolerance, "tolerance", where)
        points, triangles, _ = self._impl.contour(iso, level, tol)
        return points, triangles

    def _query_one(self, x: float, y: float, z: float, max_level: Optional[int] = None) -> float:
        """Distance at one point through a fresh ``adf::Query`` (the non-batched C++ path)."""
        level = check_max_level(max_level, "Field._query_one")
        return self._impl.query_one("distance", float(x), float(y), float(z), level)

    def _gradient_one(
        self, x: float, y: float, z: float, max_level: Optional[int] = None
    ) -> Tuple[float, float, float]:
        """Gradient at one point through a fresh ``adf::Query``."""
        level = check_max_level(max_level, "Field._gradient_one")
        return self._impl.query_one("gradient", float(x), float(y), float(z), level)

    def _normal_one(
        self, x: float, y: float, z: float, max_level: Optional[int] = None
    ) -> Tuple[float, float, float]:
        """Smooth normal at one point through a fresh ``adf::Query``."""
        level = check_max_level(max_level, "Field._normal_one")
        return self._impl.query_one("normal", float(x), float(y), float(z), level)

    # Files ------------------------------------------------------------------------------------

    def save(self, path: PathLike) -> None:
        """Write the field as a .adf file, atomically: a temporary file in the same folder, then a
        rename, so ``path`` is never left half-written or clobbered by a failed save.

        Raises:
            OSError: if the file cannot be written.
        """
        self._impl.save(path_arg(path, "Field.save"))

    def to_bytes(self) -> bytes:
        """The bytes of the .adf file (see :func:`adf.from_bytes`)."""
        return self._impl.encode()

    def to_vdb(
        self,
        path: Optional[PathLike] = None,
        half_width: float = 3,
        voxel_size: Optional[float] = None,
        grid_name: Optional[str] = None,
    ) -> Any:
        """Sample the field back into an OpenVDB narrow-band level set.

        The grid is a ``GRID_LEVEL_SET`` with the source's transform and name when the field came
        from a VDB (else voxels the size of the finest cell, named ``"adf"``), background
        ``half_width * voxel_size``, signed flood fill, and ``adf_*`` metadata.

        Args:
            path: a ``.vdb`` file to write (atomically); None = return a ``pyopenvdb.FloatGrid``
                instead (made by exporting to a temporary file and reading it with pyopenvdb).
            half_width: narrow band half width in voxels (>= 1).
            voxel_size: world units; None = the source's (see above).
            grid_name: None = the source's grid name, or ``"adf"``.

        Returns:
            With ``path``: a dict of what was written (grid_name, voxel_size, active_voxels,
            queries, seconds). Without: the ``pyopenvdb.FloatGrid``.

        Raises:
            ValueError: on bad options. OSError: if the file cannot be written.
            ImportError: with ``path=None``, if pyopenvdb is not installed.
        """
        where = "Field.to_vdb"
        width = number(half_width, "half_width", where)
        size = positive(voxel_size, "voxel_size", where)
        name = "" if grid_name is None else str(grid_name)
        if not hasattr(_adf, "export_vdb"):
            raise RuntimeError(
                f"{where}: built without the OpenVDB plugin (ADF_PLUGIN_OPENVDB=OFF)"
            )
        if path is not None:
            return dict(_adf.export_vdb(self._impl, path_arg(path, where), width, size, name))
        import pyopenvdb  # noqa: PLC0415 (optional dependency, imported on use)

        with tempfile.TemporaryDirectory(prefix="adf-to-vdb-") as tmp:
            file = os.path.join(tmp, "export.vdb")
            report = _adf.export_vdb(self._impl, file, width, size, name)
            return pyopenvdb.read(file, report["grid_name"])

    # Checks -----------------------------------------------------------------------------------

    def check(
        self,
        points: Optional[int] = None,
        seed: Optional[int] = None,
        against: Optional[PathLike] = None,
    ) -> Dict[str, Any]:
        """Re-measure the field against its source, as ``adf check`` does: the source recorded
        in the field (its .vdb or mesh, re-imported the way it was built) or ``against``.

        Half the points are uniform in the domain, half in the leaves the iso-surface may pass
        through (decided from each leaf's corners, in both modes). At each point ``|ADF - source|``
        is compared with the bound the field claims there (see :attr:`bound_statement`); a
        crack-free field's jumps across cell faces are measured too.

        Args:
            points: how many points; None = ``adf check``'s default.
            seed: the random seed; None = ``adf check``'s default.
            against: a ``.vdb`` or mesh to check against instead of the recorded source.

        Returns:
            A dict: ``points``, ``near_points`` (of which ``|d - isovalue| < near_band``, world
            units), ``max_error`` and ``max_error_near`` (largest ``|ADF - source|`` overall and
            near the surface), ``bound`` and ``relative_bound`` (as :attr:`error_bound`,
            :attr:`relative_bound`), ``bound_statement``, ``worst_ratio`` (largest error over
            the allowance; <= 1 passes) at ``worst_point`` with ``worst_adf`` and
            ``worst_source``, ``violations``, ``seconds``, ``source``, ``seed``, for crack-free
            fields ``continuity`` (``largest_jump``, ``junctions``, ``tolerance``, ``passed``),
            and ``passed``.

        Raises:
            ValueError: on bad options (``points`` of 0 or less), if the field records no source
                file and ``against`` is None (fields from :func:`adf.shape` or a pyopenvdb
                grid), or if the domain is not inside the source's.
            FileNotFoundError: if the source is missing.
        """
        where = "Field.check"
        if not hasattr(_adf, "check_adf"):
            raise RuntimeError(
                f"{where}: built without the OpenVDB plugin (ADF_PLUGIN_OPENVDB=OFF)"
            )
        other = "" if against is None else existing_file(against, where)
        return dict(_adf.check_adf(self._impl, other, points, seed))

    def to_nanovdb(
        self,
        path: PathLike,
        codec: str = "float",
        tolerance: Optional[float] = None,
        half_width: float = 3,
        voxel_size: Optional[float] = None,
        grid_name: Optional[str] = None,
    ) -> Dict[str, Any]:
        """Sample the field into the level set of :meth:`to_vdb` and write it as a NanoVDB file.

        The grid (name, level set class, transform and band as in :meth:`to_vdb`) is encoded by
        NanoVDB's ``openToNanoVDB`` with its full checksum and written atomically. Its values are
        within ``quantisation`` (in the returned dict) of the field's: 0 for ``"float"`` (float
        rounding only); half a quantum of each 8^3 leaf for ``"fp16"``, ``"fp8"`` and ``"fp4"``
        (at most ``half_width * voxel_size / (2**bits - 1)``); ``tolerance`` for ``"fpn"``. The
        field's own bound of its source comes on top.

        Args:
            path: the ``.nvdb`` file to write.
            codec: ``"float"``, ``"fp16"``, ``"fp8"``, ``"fp4"`` or ``"fpn"``.
            tolerance: ``"fpn"`` only: the largest error of a stored value, world units; None =
                half the field's absolute error bound (1.5 times that bound of the source).
            half_width, voxel_size, grid_name: as for :meth:`to_vdb`.

        Returns:
            A dict of what was written: grid_name, voxel_size, active_voxels, queries, seconds,
            codec, tolerance, quantisation (world units), grid_bytes, file_bytes.

        Raises:
            ValueError: on bad options (an unknown codec, a tolerance for another codec).
            OSError: if the file cannot be written.
        """
        where = "Field.to_nanovdb"
        width = number(half_width, "half_width", where)
        size = positive(voxel_size, "voxel_size", where)
        tol = positive(tolerance, "tolerance", where)
        name = "" if grid_name is None else str(grid_name)
        if not hasattr(_adf, "export_nanovdb"):
            raise RuntimeError(
                f"{where}: built without the OpenVDB plugin (ADF_PLUGIN_OPENVDB=OFF)"
            )
        return dict(
            _adf.export_nanovdb(
                self._impl, path_arg(path, where), str(codec), tol, width, size, name
            )
        )


def load(path: PathLike) -> Field:
    """Read a .adf file, checking its magic, version, endianness, section table and checksums.

    Raises:
        FileNotFoundError: if there is no file at ``path`` (an ``OSError``).
        OSError: if it cannot be read.
        adf.FormatError: if its bytes are not a valid .adf file (the message says what is wrong).
    """
    return Field(_adf.load(existing_file(path, "adf.load")))


def from_bytes(data: bytes, name: str = "<bytes>") -> Field:
    """Decode the bytes of a .adf file (as :meth:`Field.to_bytes` makes them).

    Args:
        data: the bytes (bytes, bytearray or memoryview).
        name: how error messages name the data.

    Raises:
        adf.FormatError: if the bytes are not a valid .adf file.
    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise TypeError(f"adf.from_bytes: data must be bytes, got {type(data).__name__}")
    return Field(_adf.decode(bytes(data), str(name)))


def _build_options(
    where: str,
    mode: str,
    max_error: Optional[float],
    relative: float,
    max_depth: Optional[int],
    isovalue: float,
    default_depth: int,
) -> Tuple[str, float, float, int, float]:
    """Check the build options common to shape and convert."""
    choice(mode, "mode", where, _MODES)
    error = positive(max_error, "max_error", where)
    rel = number(relative, "relative", where)
    if mode == "superficial" and not 0.0 < rel < 1.0:
        raise ValueError(f"{where}: relative must be in (0, 1) for a superficial ADF, got {rel}")
    depth = (
        default_depth
        if max_depth is None
        else integer(max_depth, "max_depth", where, 1, MAX_LEVEL)
    )
    iso = number(isovalue, "isovalue", where)
    return mode, error, rel, depth, iso


def _check_progress(
    progress: Optional[ProgressCallback], where: str
) -> Optional[ProgressCallback]:
    """Return ``progress`` if it is None or callable, else raise ``TypeError``."""
    if progress is not None and not callable(progress):
        kind = type(progress).__name__
        raise TypeError(f"{where}: progress must be callable or None, got {kind}")
    return progress


# Each analytic shape's size parameters and their defaults, as adf::makeShape has them.
_SHAPES: Dict[str, Dict[str, List[float]]] = _adf.shapes()


def _shape_sizes(name: str, params: Dict[str, Any], where: str) -> Dict[str, List[float]]:
    """The size parameters given (not None), each as the list of numbers makeShape takes; the
    C++ side refuses those the shape does not take and fills in the others' defaults."""
    choice(name, "name", where, tuple(_SHAPES))
    sizes = {}
    for key, value in params.items():
        if value is None:
            continue
        own = _SHAPES[name].get(key)
        if own is None:  # not this shape's: makeShape names the ones it takes
            sizes[key] = []
        elif len(own) == 3:
            sizes[key] = list(vector3(value, key, where))
        else:
            sizes[key] = [number(value, key, where)]
    return sizes


def shape(
    name: str,
    *,
    center: Sequence[float] = (0.0, 0.0, 0.0),
    radius: Optional[float] = None,
    half_size: Optional[Sequence[float]] = None,
    major: Optional[float] = None,
    minor: Optional[float] = None,
    side: Optional[float] = None,
    thickness: Optional[float] = None,
    a: Optional[Sequence[float]] = None,
    b: Optional[Sequence[float]] = None,
    margin: float = 0.1,
    mode: str = "superficial",
    max_error: Optional[float] = None,
    relative: float = 0.1,
    max_depth: Optional[int] = None,
    isovalue: float = 0.0,
    samples_per_axis: int = 9,
    crack_free: bool = True,
    voxel_bits: int = 16,
    normals: str = "stored",
    progress: Optional[ProgressCallback] = None,
) -> Field:
    """Build the ADF of an analytic shape (exact signed distance) top-down.

    Shapes and their size parameters (defaults: those of ``adf::makeShape``, about unit size):
    ``"sphere"`` (radius 0.5), ``"box"`` (half_size (0.4, 0.3, 0.2), sharp edges),
    ``"torus"`` (major 0.35, minor 0.12, around z), ``"plate"`` (side 0.8, thickness 0.02, a thin
    feature in the xy plane), ``"capsule"`` (radius 0.15, from a to b; default ends
    center -+ (0.3, 0.1, 0)). A size parameter that another shape takes is a ``ValueError``.

    Args:
        center: world position of the shape (ignored by a capsule given both ends).
        margin: room around the shape's bounding box that the domain must cover, world units.
        mode: ``"superficial"`` (the paper's relative rule away from the surface) or
            ``"complete"`` (absolute bound everywhere).
        max_error: absolute error bound, world units; None = 1/1000 of the domain side.
        relative: superficial only: the relative discard rule (paper: 0.1).
        max_depth: levels below the root, 1..20; None = 8.
        isovalue: the iso-surface a superficial ADF refines.
        samples_per_axis: check points per cell side (odd, 3..65): analytic fields have no
            lattice, so the bound is an estimate checked at these points (see ``bound_exact``).
        crack_free: constrain T-junctions so the distance is continuous across every face
            between cells of different sizes (see :attr:`Field.crack_free`); False gives the
            paper's reconstruction, which jumps across those faces by up to the bound.
        voxel_bits: bits of a stored distance: 16 (16-bit codes, or floats where they cannot
            keep the bound), 8 (the fewest of 8, 16 and 32: smaller, with more cells and a
            longer build; 0 says the same) or 32 (floats); ``adf convert --voxel-bits``.
        normals: ``"stored"`` (a normal texture) or ``"field"`` (none: a smaller, distance-only
            ADF shaded from its voxels; see :attr:`Field.normals`).
        progress: ``progress(stage, fraction)`` callback, or None.

    Raises:
        ValueError: on an unknown shape or a bad option (the message names it).
    """
    where = "adf.shape"
    params = {
        "radius": radius,
        "half_size": half_size,
        "major": major,
        "minor": minor,
        "side": side,
        "thickness": thickness,
        "a": a,
        "b": b,
    }
    sizes = _shape_sizes(name, params, where)
    c = vector3(center, "center", where)
    m = number(margin, "margin", where)
    mode, error, rel, depth, iso = _build_options(
        where, mode, max_error, relative, max_depth, isovalue, default_depth=8
    )
    spa = integer(samples_per_axis, "samples_per_axis", where, 3, 65)
    return Field(
        _adf.build_shape(
            name, c, sizes, m, mode, error, rel, depth, iso, spa,
            flag(crack_free, "crack_free", where), integer(voxel_bits, "voxel_bits", where, 0, 1 << 16), normals,
            _check_progress(progress, where),
        )
    )


def shape_distance(name: str, points: Any, **params: Any) -> np.ndarray:
    """Exact signed distance of the analytic shape ``adf.shape(name, **params)`` builds, at
    ``(N, 3)`` points: the source an analytic ADF is measured against.

    Args:
        name, params: as :func:`shape` (its size parameters, ``center`` and ``margin`` only).
    """
    where = "adf.shape_distance"
    center = params.pop("center", (0.0, 0.0, 0.0))
    margin = params.pop("margin", 0.1)
    sizes = _shape_sizes(name, params, where)
    pts = as_points(points, where)
    return _adf.shape_distance(
        name, vector3(center, "center", where), sizes, number(margin, "margin", where), pts
    )


def _pyopenvdb_grid(source: Any) -> bool:
    """True if ``source`` is a pyopenvdb grid (checked without importing pyopenvdb)."""
    module = sys.modules.get("pyopenvdb")
    if module is None:
        return False
    return isinstance(source, tuple(getattr(module, "GridTypes", ())))


def convert(
    source: Any,
    *,
    mode: str = "superficial",
    max_error: Optional[float] = None,
    relative: float = 0.1,
    max_depth: Optional[int] = None,
    isovalue: float = 0.0,
    grid: Optional[str] = None,
    resolution: Optional[int] = None,
    voxel_size: Optional[float] = None,
    extend: str = "fast-sweeping",
    far_spacing: int = 0,
    sign: str = "auto",
    crack_free: bool = True,
    voxel_bits: int = 16,
    normals: str = "stored",
    threads: Optional[int] = None,
    progress: Optional[ProgressCallback] = None,
) -> Field:
    """Convert a VDB level set or a mesh into an ADF (what ``adf convert`` does).

    The narrow band is first extended over the whole domain cube (``extend``), so the ADF is never
    built from clamped values; the bound is then exact with respect to the extended grid.

    Args:
        source: a path to a ``.vdb`` file or a mesh (``.off``, ``.obj``, ``.stl``, ``.ply``), or a
            ``pyopenvdb.FloatGrid`` / ``DoubleGrid`` level set. A grid is written to a temporary
            .vdb with ``pyopenvdb.write`` and converted from there (the robust route: no object
            crosses between Boost.Python and pybind11); its name, transform and values are kept.
        mode: ``"superficial"`` or ``"complete"``.
        max_error: absolute bound, world units; None = half a source voxel.
        relative: superficial only: the relative discard rule (paper: 0.1).
        max_depth: levels below the root, 1..20; None = deep enough that the finest cell is one
            source voxel.
        isovalue: the iso-surface a superficial ADF refines, world units.
        grid: ``.vdb`` files: the grid to read (None = the only level set in the file).
        resolution: meshes: voxels along the longest side of the bounding box
            (None = 244, so the domain cube is 256 voxels a side).
        voxel_size: meshes: voxel size, world units (overrides ``resolution``).
        extend: band extension: ``"fast-sweeping"``, ``"exact"`` or ``"none"``.
        far_spacing: fast sweeping: voxels between the far field's nodes, a power of two in
            [1, 8192] (1 sweeps every voxel of the cube; 0 = automatic: at least 2, at most 128
            nodes along the cube's edge). See plugins/openvdb/README.md.
        sign: meshes: how inside is told from outside (``adf convert --sign``): ``"winding"``
            (generalised winding numbers: open meshes, holes, triangle soups), ``"flood"``
            (OpenVDB's flood fill: closed meshes only), ``"auto"`` (winding unless the mesh is
            closed) or ``"unsigned"`` (the unsigned distance, for surfaces with no inside: the
            isovalue defaults to one voxel, a shell drawn around the mesh). The sign used is
            ``field.info["source"]["sign"]``.
        crack_free: constrain T-junctions so the distance is continuous across every face
            between cells of different sizes (the default; ``adf convert --no-crack-free`` is
            False: the paper's reconstruction, which jumps across those faces by up to the bound).
        voxel_bits: bits of a stored distance: 16 (16-bit codes, or floats where they cannot
            keep the bound), 8 (the fewest of 8, 16 and 32: smaller, with more cells and a
            longer build; 0 says the same) or 32 (floats); ``adf convert --voxel-bits``.
        normals: ``"stored"`` (a normal texture) or ``"field"`` (none: a smaller, distance-only
            ADF shaded from its voxels, ``adf convert --normals field``; see
            :attr:`Field.normals`).
        threads: at most this many threads for the conversion (None = every core this process
            may use); :func:`adf.distributed.convert_frames` shares a machine's cores this way.
            The result does not depend on it (see :attr:`Field.content_digest`).
        progress: ``progress(stage, fraction)`` callback, or None.

    Raises:
        FileNotFoundError: if the path does not exist. OSError: if it cannot be read.
        adf.FormatError: if the file is not a valid VDB or mesh file.
        ValueError: on bad options, or a grid that is no level set (fog volume, vectors,
            non-uniform voxels, empty...): the message names the grid and the problem.
    """
    where = "adf.convert"
    if not hasattr(_adf, "convert_file"):
        raise RuntimeError(f"{where}: built without the OpenVDB plugin (ADF_PLUGIN_OPENVDB=OFF)")
    mode, error, rel, depth, iso = _build_options(
        where, mode, max_error, relative, max_depth, isovalue, default_depth=0
    )
    choice(extend, "extend", where, _EXTEND_METHODS)
    if not isinstance(sign, str):
        raise TypeError(f"{where}: sign must be a str, got {type(sign).__name__}")
    progress = _check_progress(progress, where)
    if grid is not None and not isinstance(grid, str):
        raise TypeError(f"{where}: grid must be a grid name (str) or None")
    res = 0 if resolution is None else integer(resolution, "resolution", where, 1, 1 << 16)
    vsize = positive(voxel_size, "voxel_size", where)
    # The extension refuses a spacing that is not 0 or a power of two within its limit.
    spacing = integer(far_spacing, "far_spacing", where, 0, 1 << 30)
    nthreads = 0 if threads is None else integer(threads, "threads", where, 1, 1 << 16)
    crack = flag(crack_free, "crack_free", where)
    bits = integer(voxel_bits, "voxel_bits", where, 0, 1 << 16)  # the builder checks the width
    if not isinstance(normals, str):
        raise TypeError(f"{where}: normals must be a str, got {type(normals).__name__}")

    def run(path: str, grid_name: str) -> Field:
        impl, warnings, _mesh, _method = _adf.convert_file(
            path, mode, error, rel, depth, iso, grid_name, res, vsize, extend, spacing, sign,
            crack, bits, normals, nthreads, progress,
        )
        for line in warnings:
            import warnings as _warnings  # noqa: PLC0415

            _warnings.warn(f"{where}: {line}", RuntimeWarning, stacklevel=3)
        return Field(impl)

    if _pyopenvdb_grid(source):
        if grid is not None:
            raise ValueError(f"{where}: grid= names a grid in a file; the source is a grid")
        if resolution is not None or voxel_size is not None or sign != "auto":
            raise ValueError(f"{where}: resolution, voxel_size and sign apply to meshes only")
        import pyopenvdb  # noqa: PLC0415 (already imported: source is one of its grids)

        with tempfile.TemporaryDirectory(prefix="adf-convert-") as tmp:
            file = os.path.join(tmp, "pyopenvdb-grid.vdb")
            pyopenvdb.write(file, grids=[source])
            field = run(file, "")
        field._impl.set_source_file("")  # the temporary file is gone; record no path
        return field
    if isinstance(source, (str, bytes, os.PathLike)):
        path = existing_file(source, where)
        is_mesh = os.path.splitext(path)[1].lower() in _MESH_EXTENSIONS
        if not is_mesh and (resolution is not None or voxel_size is not None or sign != "auto"):
            raise ValueError(
                f"{where}: resolution, voxel_size and sign apply to meshes only: {path}"
            )
        if is_mesh and grid is not None:
            raise ValueError(f"{where}: grid= applies to .vdb files only, not {path}")
        return run(path, grid or "")
    raise TypeError(
        f"{where}: source must be a path or a pyopenvdb grid, got {type(source).__name__}"
    )

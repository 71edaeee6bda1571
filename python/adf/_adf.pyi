"""Type stub of the compiled extension adf._adf (private: use the adf package)."""

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class FormatError(ValueError):
    """Corrupt, truncated or unsupported bytes."""

class GpuError(RuntimeError):
    """An OpenGL failure."""

_Progress = Optional[Callable[[str, float], Any]]
_Vec3 = Tuple[float, float, float]

class Adf:
    """A packed ADF (opaque)."""

    @property
    def mode(self) -> str: ...
    @property
    def error_bound(self) -> float: ...
    @property
    def relative_bound(self) -> float: ...
    @property
    def bound_exact(self) -> bool: ...
    @property
    def crack_free(self) -> bool: ...
    @property
    def normals(self) -> str: ...
    @property
    def isovalue(self) -> float: ...
    @property
    def origin(self) -> List[float]: ...
    @property
    def size(self) -> float: ...
    @property
    def depth(self) -> int: ...
    @property
    def cell_count(self) -> int: ...
    @property
    def total_bytes(self) -> int: ...
    @property
    def content_digest(self) -> str: ...
    @property
    def source_file(self) -> str: ...
    def set_source_file(self, file: str) -> None: ...
    def info_json(self) -> str: ...
    def info_text(self) -> str: ...
    def bound_statement(self) -> str: ...
    def query_batch(
        self, kind: str, points: npt.NDArray[np.float64], max_level: int
    ) -> npt.NDArray[np.float64]: ...
    def query_one(
        self, kind: str, x: float, y: float, z: float, max_level: int
    ) -> Any: ...
    def contour(
        self, isovalue: float, adaptivity: Optional[float], tolerance: float
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], Dict[str, Any]]: ...
    def save(self, path: str) -> None: ...
    def encode(self) -> bytes: ...

def load(path: str) -> Adf: ...
def decode(data: bytes, name: str) -> Adf: ...
def build_shape(
    name: str,
    center: _Vec3,
    size: Sequence[float],
    a: Optional[_Vec3],
    b: Optional[_Vec3],
    margin: float,
    mode: str,
    max_error: float,
    relative: float,
    max_depth: int,
    isovalue: float,
    samples_per_axis: int,
    crack_free: bool,
    voxel_bits: int,
    normals: str,
    progress: _Progress,
) -> Adf: ...
def shape_distance(
    name: str,
    center: _Vec3,
    size: Sequence[float],
    a: Optional[_Vec3],
    b: Optional[_Vec3],
    margin: float,
    points: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]: ...
def features() -> Dict[str, Any]: ...
def plan_frames(
    input_pattern: str, output_pattern: str, frames: Optional[List[int]]
) -> List[Tuple[int, str, str, bool]]: ...
def parse_frame_range(spec: str) -> List[int]: ...
def is_frame_pattern(path: str) -> bool: ...
def is_up_to_date(input: str, output: str) -> bool: ...
def frame_path(pattern: str, frame: int) -> str: ...
def choose_frame_jobs(
    cores: int,
    frames: int,
    largest_input_bytes: float,
    bytes_per_input_byte: float,
    available_bytes: float,
) -> int: ...
def available_memory_bytes() -> int: ...

# Present when the OpenVDB plugin is built.
def convert_file(
    path: str,
    mode: str,
    max_error: float,
    relative: float,
    max_depth: int,
    isovalue: float,
    grid: str,
    resolution: int,
    voxel_size: float,
    extend: str,
    far_spacing: int,
    sign: str,
    crack_free: bool,
    voxel_bits: int,
    normals: str,
    threads: int,
    progress: _Progress,
) -> Tuple[Adf, List[str], Dict[str, Any], str]: ...
def export_vdb(
    adf: Adf, path: str, half_width: float, voxel_size: float, grid_name: str
) -> Dict[str, Any]: ...
def export_nanovdb(
    adf: Adf,
    path: str,
    codec: str,
    tolerance: float,
    half_width: float,
    voxel_size: float,
    grid_name: str,
) -> Dict[str, Any]: ...
def mesh_to_vdb(
    mesh_path: str, vdb_path: str, resolution: int, voxel_size: float, half_width: float, sign: str
) -> Dict[str, Any]: ...
def check_adf(
    adf: Adf, against: str, points: Optional[int], seed: Optional[int]
) -> Dict[str, Any]: ...

# Present when the renderer (src/render) is built.
def render(
    adf: Adf,
    width: int,
    height: int,
    camera: Optional[Tuple[float, ...]],
    view: str,
    fov: float,
    isovalue: Optional[float],
    lod: int,
    normals: str,
    color: str,
    max_iterations: int,
    tolerance: float,
    backend: str,
    morph: Optional[Adf],
    t: float,
    morph_fit: bool,
) -> Dict[str, np.ndarray]: ...
def write_png(rgba: npt.NDArray[np.uint8], path: str) -> None: ...

# Present when the TetGen plugin (plugins/tetgen) is built.
def tetmesh(
    adf: Adf,
    mesher: str,
    isovalue: float,
    edge_length: float,
    size: str,
    radius_edge: float,
    min_dihedral: float,
    max_dihedral: float,
    max_volume: float,
    remesh_iterations: int,
    time_limit: float,
    progress: _Progress,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str]: ...
def write_tetmesh(
    points: npt.NDArray[np.float64], tets: npt.NDArray[np.int64], path: str
) -> None: ...

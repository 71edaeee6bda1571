"""Argument checks shared by the adf package: point arrays, numbers, paths.

Everything here raises ``ValueError`` for a bad value and ``TypeError`` for a value of the wrong
type, with a message that names the function and the argument, what was expected and what was
given.
"""

from __future__ import annotations

import errno
import math
import os
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]

#: The deepest octree level a packed ADF may hold (the root is level 0).
MAX_LEVEL = 20


def as_points(points: Any, where: str) -> np.ndarray:
    """Return ``points`` as a C-contiguous ``(N, 3)`` float64 array, or raise ``ValueError``.

    Numpy arrays must hold float32 or float64 values (any byte order, any strides: they are
    copied when needed); other sequences are converted with ``numpy.asarray(dtype=float64)``.
    ``N`` may be 0. NaN or infinite coordinates are allowed (their results are NaN).

    Args:
        points: the points, world units.
        where: the public function name, for messages (``"Field.query"``).
    """
    if isinstance(points, np.ndarray):
        arr = points
        if arr.dtype.kind != "f" or arr.dtype.itemsize not in (4, 8):
            raise ValueError(
                f"{where}: points must be a float32 or float64 array, got dtype {arr.dtype}"
            )
    else:
        try:
            arr = np.asarray(points, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{where}: points must be an (N, 3) array of numbers: {exc}"
            ) from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(
            f"{where}: points must have shape (N, 3), got shape {tuple(arr.shape)}"
            + (" (use points.reshape(1, 3) for one point)" if arr.shape == (3,) else "")
        )
    return np.ascontiguousarray(arr, dtype=np.float64)


def check_max_level(max_level: Optional[int], where: str) -> int:
    """Return the LOD cap as the C++ code wants it (-1 = none), or raise."""
    if max_level is None:
        return -1
    if isinstance(max_level, bool) or not isinstance(max_level, (int, np.integer)):
        raise TypeError(
            f"{where}: max_level must be an int or None, got {type(max_level).__name__}"
        )
    if not 0 <= int(max_level) <= MAX_LEVEL:
        raise ValueError(f"{where}: max_level must be in 0..{MAX_LEVEL}, got {max_level}")
    return int(max_level)


def number(value: Any, name: str, where: str) -> float:
    """Return ``value`` as a finite float, or raise ``TypeError`` / ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{where}: {name} must be a number, got {type(value).__name__}")
    result = float(value)
    if not math.isfinite(result):
        raise ValueError(f"{where}: {name} must be finite, got {result}")
    return result


def positive(value: Optional[Any], name: str, where: str) -> float:
    """Return ``value`` as a positive finite float, or 0.0 for ``None`` (the default)."""
    if value is None:
        return 0.0
    result = number(value, name, where)
    if result <= 0.0:
        raise ValueError(f"{where}: {name} must be > 0, got {result}")
    return result


def integer(value: Any, name: str, where: str, low: int, high: int) -> int:
    """Return ``value`` as an int in ``[low, high]``, or raise ``TypeError`` / ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{where}: {name} must be an int, got {type(value).__name__}")
    if not low <= int(value) <= high:
        raise ValueError(f"{where}: {name} must be in {low}..{high}, got {value}")
    return int(value)


def flag(value: Any, name: str, where: str) -> bool:
    """Return ``value`` if it is a bool (numpy's included), or raise ``TypeError``."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{where}: {name} must be True or False, got {type(value).__name__}")
    return bool(value)


def vector3(value: Any, name: str, where: str) -> Tuple[float, float, float]:
    """Return ``value`` as a tuple of 3 finite floats, or raise ``ValueError``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: {name} must be 3 numbers, got {value!r}") from None
    if arr.shape != (3,):
        raise ValueError(f"{where}: {name} must be 3 numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{where}: {name} must be finite, got {tuple(arr.tolist())}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def choice(value: Any, name: str, where: str, allowed: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``allowed``, or raise ``ValueError`` listing them."""
    if not isinstance(value, str) or value not in allowed:
        options = ", ".join(repr(a) for a in allowed)
        raise ValueError(f"{where}: {name} must be one of {options}, got {value!r}")
    return value


def path_arg(path: Any, where: str) -> str:
    """Return ``path`` (str, bytes or os.PathLike) as a str, or raise ``TypeError``."""
    try:
        return os.fsdecode(os.fspath(path))
    except TypeError:
        raise TypeError(
            f"{where}: path must be a str or os.PathLike, got {type(path).__name__}"
        ) from None


def existing_file(path: Any, where: str) -> str:
    """Return ``path`` as a str; raise ``FileNotFoundError`` if nothing is there."""
    text = path_arg(path, where)
    if not os.path.exists(text):
        raise FileNotFoundError(errno.ENOENT, f"{where}: no such file", text)
    if os.path.isdir(text):
        raise IsADirectoryError(errno.EISDIR, f"{where}: expected a file, got a directory", text)
    return text

"""Frame sequences: which input frame becomes which output file, with the patterns, ranges and
up-to-date rule of the ``adf`` program (one C++ implementation, ``adf/io/frame_sequence.h``)."""

from __future__ import annotations

import operator
from typing import Iterable, List, NamedTuple, Optional, Union

from . import _adf
from ._arrays import PathLike, path_arg

#: The frames of a sequence: a range string such as ``"1-240"``, ``"1-240x2"`` or
#: ``"1,5,10-20"``, an iterable of frame numbers, or None for every input file found.
Frames = Union[None, str, Iterable[int]]


class Frame(NamedTuple):
    """One frame of a sequence."""

    frame: int  #: the frame number
    input: str  #: its input file (it may not exist when the frames were given)
    output: str  #: its output file ("" for a sequence of inputs only)
    up_to_date: bool  #: the output exists and is not older than the input


def frame_range(frames: Frames, where: str = "adf.frame_range") -> Optional[List[int]]:
    """The frame numbers of ``frames`` (see :data:`Frames`), increasing and without repeats;
    None for None.

    Raises:
        ValueError: on a malformed range, a negative frame or more than 1,000,000 frames.
        TypeError: if ``frames`` is neither a str nor an iterable of ints.
    """
    if frames is None:
        return None
    if isinstance(frames, str):
        return _adf.parse_frame_range(frames)
    try:
        values = list(frames)
    except TypeError:
        raise TypeError(
            f"{where}: frames must be a range string such as '1-240', frame numbers or None, "
            f"got {type(frames).__name__}"
        ) from None
    numbers = set()
    for value in values:
        try:
            if isinstance(value, bool):
                raise TypeError
            numbers.add(operator.index(value))
        except TypeError:
            raise TypeError(f"{where}: frame numbers must be ints, got {value!r}") from None
    return sorted(numbers)


def frame_sequence(
    input_pattern: PathLike, output_pattern: Optional[PathLike] = None, frames: Frames = None
) -> List[Frame]:
    """The frames of a sequence, as ``adf convert fluid.####.vdb fluid.####.adf`` sees them.

    A pattern holds one frame token in its file name: ``####`` (padded with zeros to as many
    digits as ``#``), ``%04d`` / ``%d`` (printf's), or ``$F4`` / ``$F`` / ``${F4}`` (Houdini's).

    Args:
        input_pattern: the input files' pattern, e.g. ``"cache/fluid.$F4.vdb"``.
        output_pattern: the output files' pattern (must hold a token too), or None.
        frames: which frames (see :data:`Frames`); None = every file the input pattern matches.

    Returns:
        The :class:`Frame` list, in increasing frame order.

    Raises:
        ValueError: if a pattern has no token or two, the output pattern has none, an output would
            overwrite an input, or (frames None) no file matches.
    """
    where = "adf.frame_sequence"
    pattern_in = path_arg(input_pattern, where)
    pattern_out = "" if output_pattern is None else path_arg(output_pattern, where)
    plan = _adf.plan_frames(pattern_in, pattern_out, frame_range(frames, where))
    return [Frame(*row) for row in plan]


def frame_path(pattern: PathLike, frame: int) -> str:
    """The path of ``frame`` in ``pattern`` (``frame_path("f.####.vdb", 7) == "f.0007.vdb"``)."""
    return _adf.frame_path(path_arg(pattern, "adf.frame_path"), int(frame))


def is_up_to_date(input_path: PathLike, output_path: PathLike) -> bool:
    """True if ``output_path`` exists and ``input_path`` is not newer: a frame ``adf convert``
    (and :func:`adf.distributed.convert_frames`) skips unless forced."""
    where = "adf.is_up_to_date"
    return _adf.is_up_to_date(path_arg(input_path, where), path_arg(output_path, where))

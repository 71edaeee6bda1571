"""Plots of fields and of what accuracy costs, with matplotlib's Agg canvas (no display needed).

The benchmark report regenerates its accuracy-cost figures with :func:`plot_accuracy_cost` from
the rows the sweep writes (CSV or JSON, see :func:`load_rows`); :func:`plot_slice` draws a plane
through a field. Both write PNG files atomically and use matplotlib's object API only, so they
never touch pyplot's global state or the user's chosen backend.
"""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._arrays import PathLike, choice, existing_file, integer, number, path_arg

#: Columns of an accuracy-cost row, as the benchmark sweep writes them.
ROW_KEYS = ("mode", "max_error", "cells", "bytes", "build_s", "measured_error")

_LABELS = {
    "max_error": "requested max error (world units)",
    "measured_error": "measured max |error| (world units)",
    "build_s": "build time (s)",
    "bytes": "packed size (bytes)",
    "cells": "cells",
    "query_ns": "query time (ns / point)",
    "frame_ms": "frame time (ms)",
}


def load_rows(path: PathLike) -> List[Dict[str, Any]]:
    """Read accuracy-cost rows from a ``.csv`` file (a header line, one row a line) or a
    ``.json`` file (a list of objects, or an object whose ``"rows"`` is one).

    Numeric CSV fields become floats; the rest stay strings.

    Raises:
        FileNotFoundError: if there is no file. ValueError: if it holds no rows or is malformed.
    """
    file = existing_file(path, "adf.plots.load_rows")
    if file.lower().endswith(".json"):
        with open(file, encoding="utf-8") as handle:
            try:
                data = json.load(handle)
            except json.JSONDecodeError as exc:
                raise ValueError(f"adf.plots.load_rows: {file} is not valid JSON: {exc}") from None
        rows = data.get("rows") if isinstance(data, dict) else data
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise ValueError(f"adf.plots.load_rows: {file}: expected a list of objects")
    else:
        with open(file, newline="", encoding="utf-8") as handle:
            rows = [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(handle)]
    if not rows:
        raise ValueError(f"adf.plots.load_rows: {file} holds no rows")
    return rows


def _cell(text: Optional[str]) -> Any:
    """A CSV field as a float when it is a number."""
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return text


def _save(figure: Any, out_png: PathLike, dpi: int) -> str:
    """Write ``figure`` as a PNG atomically (temporary file beside it, then a rename)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415

    out = path_arg(out_png, "adf.plots")
    folder = os.path.dirname(os.path.abspath(out))
    FigureCanvasAgg(figure)
    handle, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".png", dir=folder)
    try:
        with os.fdopen(handle, "wb") as stream:
            figure.savefig(stream, format="png", dpi=dpi)
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return out


def plot_accuracy_cost(
    rows: Iterable[Mapping[str, Any]],
    out_png: PathLike,
    *,
    x_keys: Sequence[str] = ("build_s", "bytes"),
    error_key: str = "measured_error",
    bound_key: Optional[str] = "max_error",
    group_key: str = "mode",
    title: Optional[str] = None,
    dpi: int = 120,
) -> str:
    """Draw error against cost, log-log, one panel per cost and one line per group.

    Each panel plots ``error_key`` (measured error) against one of ``x_keys`` (build time, bytes,
    cells, query or frame time...), a line per value of ``group_key`` (the mode), points sorted by
    cost; with ``bound_key`` the requested bound is drawn too, dashed, so one sees where the
    measured error sits under the promise.

    Args:
        rows: mappings holding at least ``x_keys``, ``error_key`` and ``group_key``
            (see :data:`ROW_KEYS`); e.g. :func:`load_rows` of the sweep's output.
        out_png: the PNG to write (atomically).
        title: figure title (None = none).

    Returns:
        The path written.

    Raises:
        ValueError: if there are no rows, a row lacks a key, or a value is not a positive number
            (a log axis cannot show it).
    """
    from matplotlib.figure import Figure  # noqa: PLC0415 (matplotlib is needed by plots only)

    where = "adf.plots.plot_accuracy_cost"
    table = [dict(r) for r in rows]
    if not table:
        raise ValueError(f"{where}: no rows to plot")
    if not x_keys:
        raise ValueError(f"{where}: x_keys is empty")
    needed = list(x_keys) + [error_key, group_key] + ([bound_key] if bound_key else [])
    for i, row in enumerate(table):
        for key in needed:
            if key not in row:
                raise ValueError(f"{where}: row {i} has no '{key}' (it has {sorted(row)})")
        for key in list(x_keys) + [error_key] + ([bound_key] if bound_key else []):
            value = row[key]
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{where}: row {i}: {key} = {value!r} is not a number") from None
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{where}: row {i}: {key} = {v} cannot go on a log axis")

    groups: Dict[str, List[Dict[str, Any]]] = {}
    for row in table:
        groups.setdefault(str(row[group_key]), []).append(row)

    figure = Figure(figsize=(5.0 * len(x_keys), 4.2))
    axes = figure.subplots(1, len(x_keys), squeeze=False)[0]
    for ax, x_key in zip(axes, x_keys):
        for index, (name, members) in enumerate(sorted(groups.items())):
            members = sorted(members, key=lambda r: float(r[x_key]))
            xs = [float(r[x_key]) for r in members]
            line = ax.plot(
                xs, [float(r[error_key]) for r in members], marker="o", label=f"{name}: measured"
            )[0]
            if bound_key:
                ax.plot(
                    xs,
                    [float(r[bound_key]) for r in members],
                    linestyle="--",
                    color=line.get_color(),
                    alpha=0.6,
                    label=f"{name}: bound",
                )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(_LABELS.get(x_key, x_key))
        ax.set_ylabel(_LABELS.get(error_key, error_key))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    return _save(figure, out_png, dpi)


def field_slice(
    field: Any,
    *,
    axis: str = "z",
    at: Optional[float] = None,
    resolution: int = 256,
    max_level: Optional[int] = None,
) -> Tuple[np.ndarray, Tuple[float, float, float, float]]:
    """Sample ``field`` on a square grid in the plane ``axis = at`` across its domain.

    Args:
        field: an :class:`adf.Field`.
        axis: ``"x"``, ``"y"`` or ``"z"``: the axis normal to the plane.
        at: position of the plane on that axis, world units (None = the domain's centre).
        resolution: samples along each side of the plane.
        max_level: LOD cap of the queries.

    Returns:
        ``(values, extent)``: ``values`` is (resolution, resolution) float64, row 0 at the low
        end of the plane's second axis; ``extent`` is (u_min, u_max, v_min, v_max) for imshow.
    """
    where = "adf.plots.field_slice"
    choice(axis, "axis", where, ("x", "y", "z"))
    n = integer(resolution, "resolution", where, 2, 8192)
    lo, hi = field.bounds
    k = "xyz".index(axis)
    u, v = [i for i in range(3) if i != k]
    position = 0.5 * (lo[k] + hi[k]) if at is None else number(at, "at", where)
    us = np.linspace(lo[u], hi[u], n)
    vs = np.linspace(lo[v], hi[v], n)
    grid_u, grid_v = np.meshgrid(us, vs)
    points = np.empty((n * n, 3))
    points[:, u] = grid_u.ravel()
    points[:, v] = grid_v.ravel()
    points[:, k] = position
    values = field.query(points, max_level=max_level).reshape(n, n)
    return values, (lo[u], hi[u], lo[v], hi[v])


def plot_slice(
    field: Any,
    out_png: PathLike,
    *,
    axis: str = "z",
    at: Optional[float] = None,
    resolution: int = 256,
    max_level: Optional[int] = None,
    levels: int = 12,
    title: Optional[str] = None,
    dpi: int = 120,
) -> str:
    """Draw a slice of ``field`` (see :func:`field_slice`): the signed distance in a diverging
    colour map, iso-distance contours, and the iso-surface as a thick black line.

    Returns:
        The path written (atomically).
    """
    from matplotlib.figure import Figure  # noqa: PLC0415

    values, extent = field_slice(
        field, axis=axis, at=at, resolution=resolution, max_level=max_level
    )
    names = [c for c in "xyz" if c != axis]
    figure = Figure(figsize=(6.0, 5.0))
    ax = figure.subplots()
    limit = float(np.nanmax(np.abs(values))) or 1.0
    image = ax.imshow(
        values, origin="lower", extent=extent, cmap="RdBu", vmin=-limit, vmax=limit
    )
    ax.contour(values, levels=levels, extent=extent, colors="k", linewidths=0.4, alpha=0.5)
    iso = getattr(field, "isovalue", 0.0)
    if np.nanmin(values) < iso < np.nanmax(values):
        ax.contour(values, levels=[iso], extent=extent, colors="k", linewidths=2.0)
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_aspect("equal")
    figure.colorbar(image, ax=ax, label="signed distance (world units)")
    if title is None:
        k = "xyz".index(axis)
        lo, hi = field.bounds
        position = 0.5 * (lo[k] + hi[k]) if at is None else float(at)
        title = f"{getattr(field, 'mode', '')} ADF, slice {axis} = {position:.4g}"
    ax.set_title(title)
    figure.tight_layout()
    return _save(figure, out_png, dpi)

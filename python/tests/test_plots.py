"""adf.plots: accuracy-cost figures from rows, CSV and JSON, and slices of a field."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from matplotlib.image import imread

import adf.plots as plots

ROWS = [
    {"mode": mode, "max_error": e, "cells": int(1e3 / e), "bytes": int(1e5 / e),
     "build_s": 0.01 / e ** 0.7, "measured_error": 0.8 * e}
    for mode in ("complete", "superficial")
    for e in (1e-2, 3e-3, 1e-3, 3e-4)
]


def _is_png(path):
    image = imread(str(path))
    return image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100


def test_plot_accuracy_cost(tmp_path):
    out = tmp_path / "cost.png"
    assert plots.plot_accuracy_cost(ROWS, out, title="torus") == str(out)
    assert _is_png(out)
    assert [p.name for p in tmp_path.iterdir()] == ["cost.png"]  # no temporary left behind
    plots.plot_accuracy_cost(ROWS, out, x_keys=("cells",), bound_key=None)
    assert _is_png(out)


def test_rows_from_csv_and_json(tmp_path):
    csv_path = tmp_path / "rows.csv"
    with open(csv_path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(plots.ROW_KEYS))
        writer.writeheader()
        writer.writerows(ROWS)
    rows = plots.load_rows(csv_path)
    assert len(rows) == len(ROWS) and rows[0]["mode"] == "complete"
    assert rows[0]["max_error"] == pytest.approx(1e-2)
    json_path = tmp_path / "rows.json"
    json_path.write_text(json.dumps({"rows": ROWS}))
    assert plots.load_rows(json_path) == ROWS
    plots.plot_accuracy_cost(plots.load_rows(csv_path), tmp_path / "from_csv.png")
    assert _is_png(tmp_path / "from_csv.png")


def test_bad_rows(tmp_path):
    with pytest.raises(ValueError, match="no rows"):
        plots.plot_accuracy_cost([], tmp_path / "x.png")
    with pytest.raises(ValueError, match="has no 'build_s'"):
        plots.plot_accuracy_cost([{"mode": "c", "max_error": 1, "bytes": 1, "measured_error": 1}],
                                 tmp_path / "x.png")
    zero = dict(ROWS[0], measured_error=0.0)
    with pytest.raises(ValueError, match="log axis"):
        plots.plot_accuracy_cost([zero], tmp_path / "x.png")
    with pytest.raises(FileNotFoundError):
        plots.load_rows(tmp_path / "none.csv")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="JSON"):
        plots.load_rows(bad)
    assert not (tmp_path / "x.png").exists()


def test_field_slice_and_plot(tmp_path, sphere_complete):
    values, extent = plots.field_slice(sphere_complete, axis="y", at=0.0, resolution=33)
    assert values.shape == (33, 33)
    lo, hi = sphere_complete.bounds
    assert extent == (lo[0], hi[0], lo[2], hi[2])
    assert values[16, 16] == pytest.approx(sphere_complete.query(np.array([[0.0, 0.0, 0.0]]))[0])
    out = plots.plot_slice(sphere_complete, tmp_path / "slice.png", resolution=64)
    assert _is_png(out)
    with pytest.raises(ValueError, match="axis"):
        plots.field_slice(sphere_complete, axis="w")

"""Queries: bit-for-bit agreement with the C++ adf::Query, accuracy against the analytic source,
gradients against finite differences, big batches, and every array layout numpy can hand us."""

from __future__ import annotations

import time

import numpy as np
import pytest

import adf
from conftest import SEED, domain_points


@pytest.mark.parametrize("kind", ["query", "gradient", "normal"])
def test_batched_equals_cpp_query_bit_for_bit(torus_superficial, rng, kind):
    field = torus_superficial
    points = domain_points(field, 3000, rng)
    batched = getattr(field, kind)(points)
    one = {"query": field._query_one, "gradient": field._gradient_one, "normal": field._normal_one}
    single = np.array([one[kind](*p) for p in points])
    assert batched.dtype == np.float64
    assert np.array_equal(batched, single), f"seed {SEED}: batched {kind} differs from adf::Query"


def test_batched_equals_cpp_query_with_lod(torus_superficial, rng):
    field = torus_superficial
    points = domain_points(field, 1000, rng)
    for level in (0, 1, 3):
        single = np.array([field._query_one(*p, max_level=level) for p in points])
        assert np.array_equal(field.query(points, max_level=level), single), f"level {level}"


def test_complete_sphere_within_bound_at_1e5_points(sphere_complete, rng):
    field = sphere_complete
    points = domain_points(field, 100_000, rng)
    exact = np.linalg.norm(points, axis=1) - 0.5
    assert np.allclose(adf.shape_distance("sphere", points), exact, atol=1e-12)
    error = np.abs(field.query(points) - exact)
    worst = int(np.argmax(error))
    assert error[worst] <= field.error_bound * (1 + 1e-6) + 1e-7, (
        f"seed {SEED}: |error| {error[worst]} > bound {field.error_bound} at {points[worst]}"
    )


def test_superficial_torus_within_claimed_bound(torus_superficial, rng):
    field = torus_superficial
    # half uniform, half near the surface (where the absolute bound must hold)
    uniform = domain_points(field, 50_000, rng)
    near = uniform + rng.normal(scale=0.01, size=uniform.shape)
    lo, hi = field.bounds
    near = np.clip(near, lo, hi)
    points = np.vstack([uniform, near])
    exact = adf.shape_distance("torus", points)
    error = np.abs(field.query(points) - exact)
    allowed = np.maximum(field.error_bound, field.relative_bound * np.abs(exact - field.isovalue))
    ratio = error / (allowed * (1 + 1e-6) + 1e-7)
    worst = int(np.argmax(ratio))
    assert ratio[worst] <= 1.0, (
        f"seed {SEED}: |error| {error[worst]} > allowed {allowed[worst]} at {points[worst]}"
    )


def test_gradient_matches_finite_differences(sphere_complete, rng):
    field = sphere_complete
    points = domain_points(field, 2000, rng) * 0.9
    h = 1e-6
    grad = field.gradient(points)
    fd = np.empty_like(grad)
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = h
        fd[:, axis] = (field.query(points + step) - field.query(points - step)) / (2 * h)
    close = np.all(np.abs(grad - fd) <= 1e-4 + 1e-4 * np.abs(grad), axis=1)
    # A point within h of a cell face differentiates two cells: allow a few of those.
    assert close.mean() > 0.99, f"seed {SEED}: only {close.mean():.4f} of gradients match"


def test_normals_are_unit_and_point_outward(sphere_complete, rng):
    field = sphere_complete
    direction = rng.normal(size=(2000, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    points = 0.5 * direction  # on the surface
    normal = field.normal(points)
    assert np.allclose(np.linalg.norm(normal, axis=1), 1.0, atol=2e-3)
    assert np.min(np.sum(normal * direction, axis=1)) > 0.99, f"seed {SEED}"


def test_million_points_and_per_point_cost(sphere_complete, rng):
    field = sphere_complete
    big = domain_points(field, 1_000_000, rng)
    result = field.query(big)
    assert result.shape == (1_000_000,) and np.all(np.isfinite(result))
    assert np.array_equal(result[:1000], field.query(big[:1000]))
    assert field.gradient(big).shape == (1_000_000, 3)
    # The same points in one batch of 10^6 and in 1000 batches of 10^3 (best of 3 each, so the
    # noise of a shared machine is filtered): one big batch must not cost more per point.
    chunks = [np.ascontiguousarray(c) for c in np.split(big, 1000)]
    big_time = min(_timed(lambda: field.query(big)) for _ in range(3))
    small_time = min(_timed(lambda: [field.query(c) for c in chunks]) for _ in range(3))
    assert big_time <= 2.0 * small_time, (
        f"10^6 at once: {big_time * 1e3:.0f} ns/pt, 10^3 at a time: {small_time * 1e3:.0f} ns/pt"
    )


def _timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def test_float32_strided_fortran_and_lists(sphere_complete, rng):
    field = sphere_complete
    points = domain_points(field, 501, rng)
    want = field.query(points)
    as32 = points.astype(np.float32)
    assert np.array_equal(field.query(as32), field.query(as32.astype(np.float64)))
    assert np.array_equal(field.query(np.asfortranarray(points)), want)
    wide = np.zeros((501, 6))
    wide[:, ::2] = points
    assert np.array_equal(field.query(wide[:, ::2]), want)
    assert np.array_equal(field.query(np.repeat(points, 2, axis=0)[::2]), want)  # row stride
    assert np.array_equal(field.query(points.T.copy().T), want)
    assert np.array_equal(field.query(points.astype(">f8")), want)
    readonly = points.copy()
    readonly.setflags(write=False)
    assert np.array_equal(field.query(readonly), want)
    assert np.array_equal(field.query(points.tolist()), want)


def test_nan_points_give_nan_and_leave_others_alone(sphere_complete, rng):
    field = sphere_complete
    points = domain_points(field, 100, rng)
    want = field.query(points)
    bad = points.copy()
    bad[[3, 50], 1] = np.nan
    bad[7, 0] = np.inf
    got = field.query(bad)
    assert np.isnan(got[[3, 7, 50]]).all()
    keep = np.setdiff1d(np.arange(100), [3, 7, 50])
    assert np.array_equal(got[keep], want[keep])
    assert np.isnan(field.gradient(bad)[[3, 7, 50]]).all()
    assert np.isnan(field.normal(bad)[[3, 7, 50]]).all()
    assert np.isnan(field._query_one(np.nan, 0.0, 0.0))
    assert np.isnan(field._normal_one(0.0, np.inf, 0.0)).all()


def test_empty_arrays_give_empty_results(sphere_complete):
    field = sphere_complete
    empty = np.zeros((0, 3))
    assert field.query(empty).shape == (0,)
    assert field.gradient(empty).shape == (0, 3)
    assert field.normal(np.zeros((0, 3), np.float32)).shape == (0, 3)


def test_points_outside_the_domain_are_clamped(sphere_complete):
    field = sphere_complete
    lo, hi = field.bounds
    far = np.array([[10.0, 0.0, 0.0]])
    edge = np.array([[hi[0], 0.0, 0.0]])
    assert np.array_equal(field.query(far), field.query(edge))


def test_lod_cap_coarsens(sphere_complete, rng):
    field = sphere_complete
    points = domain_points(field, 5000, rng)
    exact = np.linalg.norm(points, axis=1) - 0.5
    fine = np.abs(field.query(points) - exact).max()
    coarse = np.abs(field.query(points, max_level=2) - exact).max()
    assert coarse > fine
    assert np.array_equal(field.query(points, max_level=field.depth), field.query(points))


def test_concurrent_queries_from_python_threads(torus_superficial, rng):
    """The GIL is released during a batch: threads run side by side and agree with one thread."""
    from concurrent.futures import ThreadPoolExecutor

    field = torus_superficial
    batches = [domain_points(field, 200_000, rng) for _ in range(4)]
    want = [field.query(b) for b in batches]
    with ThreadPoolExecutor(max_workers=4) as pool:
        got = list(pool.map(field.query, batches))
        normals = list(pool.map(field.normal, batches))
    assert all(np.array_equal(g, w) for g, w in zip(got, want))
    assert all(np.array_equal(n, field.normal(b)) for n, b in zip(normals, batches))

"""Shared fixtures of the adf Python tests (run by CTest with PYTHONPATH=<build>/python, and by
scripts/test_install.sh against the pip-installed package)."""

from __future__ import annotations

import os

import numpy as np
import pytest

import adf

# scripts/test_install.sh: the tests must exercise the installed package, not a build tree's.
_EXPECTED = os.environ.get("ADF_EXPECT_INSTALLED")
if _EXPECTED and os.path.dirname(os.path.abspath(adf.__file__)) != _EXPECTED:
    raise pytest.UsageError(f"adf imported from {adf.__file__}, expected the one in {_EXPECTED}")

#: Fixed seeds: every random test says its seed in its failure message.
SEED = 20081


@pytest.fixture(scope="session")
def sphere_complete() -> adf.Field:
    """A complete ADF of a sphere of radius 0.5 at the origin (analytic source)."""
    return adf.shape("sphere", mode="complete", max_error=2e-3, max_depth=7)


@pytest.fixture(scope="session")
def torus_superficial() -> adf.Field:
    """A superficial ADF of the default torus (analytic source)."""
    return adf.shape("torus", mode="superficial", max_error=2e-3, max_depth=7)


@pytest.fixture()
def rng() -> np.random.Generator:
    """A random generator with the fixed seed."""
    return np.random.default_rng(SEED)


def domain_points(field: adf.Field, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` uniform random points in the field's domain cube."""
    lo, hi = (np.asarray(b) for b in field.bounds)
    return lo + (hi - lo) * rng.random((n, 3))

"""Importing adf: from the build tree, next to pyopenvdb in either order (fresh interpreters),
and with only PyInit__adf exported by the extension (PLATFORM.md, import-order crash)."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys

import adf

_BOTH = """
import numpy as np
grid = pyopenvdb.createLevelSetSphere(radius=1.0, voxelSize=0.1)
field = adf.shape("sphere", max_depth=4)
assert field.query(np.zeros((1, 3)))[0] < 0
if adf.features["openvdb"]:
    converted = adf.convert(grid, max_depth=5)
    back = converted.to_vdb()
    assert isinstance(back, pyopenvdb.FloatGrid) and back.activeVoxelCount() > 0
print("ok")
"""


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=os.environ
    )


def test_imported_from_the_build():
    assert os.path.exists(adf._adf.__file__)
    assert os.path.dirname(adf._adf.__file__) == os.path.dirname(adf.__file__)


def test_adf_before_pyopenvdb():
    result = _run("import adf\nimport pyopenvdb\n" + _BOTH)
    assert result.returncode == 0 and "ok" in result.stdout, result.stderr


def test_pyopenvdb_before_adf():
    result = _run("import pyopenvdb\nimport adf\n" + _BOTH)
    assert result.returncode == 0 and "ok" in result.stdout, result.stderr


def test_only_pyinit_is_exported():
    out = subprocess.run(
        ["nm", "-D", "--defined-only", adf._adf.__file__],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert names == ["PyInit__adf"], names


def test_import_adf_loads_neither_matplotlib_nor_pyopenvdb():
    result = _run(
        "import sys, adf\n"
        "assert 'matplotlib' not in sys.modules and 'pyopenvdb' not in sys.modules\n"
        "import adf.plots\nassert 'matplotlib' not in sys.modules\nprint('ok')"
    )
    assert result.returncode == 0 and "ok" in result.stdout, result.stderr


def test_public_api_is_documented():
    for name in adf.__all__:
        obj = getattr(adf, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            assert obj.__doc__, name
    for name in dir(adf.Field):
        if not name.startswith("__") and name != "_impl":
            assert getattr(adf.Field, name).__doc__, name

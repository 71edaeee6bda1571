"""Build the `adf` Python package with the project's CMake build (see pyproject.toml).

The extension adf._adf is built by CMake (python/CMakeLists.txt) and the package is taken from
CMake's `python` install component, so pip installs exactly what `cmake --install --component
python` does. The version is the one in CMakeLists.txt's project() line: the C++ library, the
extension's __version__ and the wheel all read it from there.

Environment:
  ADF_BUILD_DIR     an already configured build tree (scripts/setup.sh's build/) to reuse: only
                    the _adf target is (re)built there. Without it, CMake configures a tree of its
                    own in build-pip/cmake (kept, so a second pip install is incremental).
  ADF_CMAKE_ARGS    extra arguments for that configure step (e.g. -DADF_PLUGIN_OPENVDB=OFF).
  CMAKE_BUILD_PARALLEL_LEVEL  compile jobs (CMake's own variable).
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
# setuptools' own scratch folder; the default, build/, is the CMake build tree of scripts/setup.sh.
BUILD_BASE = "build-pip"
(ROOT / BUILD_BASE).mkdir(exist_ok=True)


def cmake_version() -> str:
    """The version of `project(adf VERSION x.y.z ...)` in CMakeLists.txt."""
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(\s*adf\s+VERSION\s+([0-9][0-9.]*)", text)
    if not match:
        raise RuntimeError("setup.py: no `project(adf VERSION ...)` in CMakeLists.txt")
    return match.group(1)


def run(cmd: list[str]) -> None:
    print("setup.py: " + shlex.join(cmd), flush=True)
    subprocess.run(cmd, check=True)


class CMakeBuild(build_ext):
    """Build _adf with CMake and copy CMake's `python` component into the wheel's adf/."""

    def build_extension(self, ext: Extension) -> None:
        build_dir = os.environ.get("ADF_BUILD_DIR")
        if build_dir:
            build_dir = str(Path(build_dir).resolve())
            if not (Path(build_dir) / "CMakeCache.txt").is_file():
                raise RuntimeError(
                    f"setup.py: ADF_BUILD_DIR={build_dir} is not a configured CMake build tree "
                    "(no CMakeCache.txt); run scripts/setup.sh or unset ADF_BUILD_DIR"
                )
        else:
            build_dir = str(ROOT / BUILD_BASE / "cmake")
            generator = ["-G", "Ninja"] if shutil.which("ninja") else []
            run(
                ["cmake", "-S", str(ROOT), "-B", build_dir, *generator]
                + ["-DCMAKE_BUILD_TYPE=Release", f"-DPython_EXECUTABLE={sys.executable}"]
                + ["-DADF_BUILD_TESTS=OFF", "-DADF_BUILD_APPS=OFF", "-DADF_BUILD_VIEWER=OFF"]
                + ["-DADF_BUILD_PYTHON=ON", "-DADF_BUILD_BENCHMARKS=OFF"]
                + shlex.split(os.environ.get("ADF_CMAKE_ARGS", ""))
            )
        run(["cmake", "--build", build_dir, "--target", "_adf"])

        with tempfile.TemporaryDirectory(prefix="adf-pip-") as prefix:
            run(["cmake", "--install", build_dir, "--component", "python", "--prefix", prefix])
            found = sorted(Path(prefix).glob("**/adf/__init__.py"))
            if len(found) != 1:
                raise RuntimeError(
                    f"setup.py: `cmake --install --component python` put {len(found)} adf "
                    f"packages under the prefix (expected 1); is ADF_BUILD_PYTHON on in {build_dir}?"
                )
            package = found[0].parent
            # The extension must be for this interpreter (a build tree configured for another
            # Python would install a module that cannot be imported).
            suffix = sysconfig.get_config_var("EXT_SUFFIX")
            if not (package / f"_adf{suffix}").is_file():
                names = sorted(p.name for p in package.glob("_adf*"))
                raise RuntimeError(
                    f"setup.py: {build_dir} built {names}, not _adf{suffix} for {sys.executable}; "
                    "configure it with -DPython_EXECUTABLE pointing at this interpreter"
                )
            target = Path(self.build_lib) / "adf"
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(package, target)


setup(
    version=cmake_version(),
    ext_modules=[Extension("adf._adf", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    packages=[],
    options={"build": {"build_base": BUILD_BASE}, "egg_info": {"egg_base": BUILD_BASE}},
    zip_safe=False,
)

#!/usr/bin/env bash
# Use adf the way people outside the project do, from the built tree build/ (scripts/setup.sh):
#   1. `cmake --install` into a scratch prefix, then build and run examples/cpp against it through
#      find_package(adf) (a separate CMake project that cannot see the source or build tree,
#      linking adf::core, adf::openvdb and adf::trace);
#   2. `pip install` the package into a fresh venv (Debian's /usr/bin/python3 with system site
#      packages, for numpy and pyopenvdb), reusing build/ (ADF_BUILD_DIR), and run python/tests
#      with that venv's python from a folder outside the source tree, checking that they import
#      the installed adf, with the version CMakeLists.txt gives.
# Called by scripts/test.sh; runs alone too. Fails on the first broken step.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${ADF_BUILD_DIR:-$root/build}" && pwd)
scratch=$(mktemp -d "${TMPDIR:-/tmp}/adf-install-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
version=$(sed -n 's/^project(adf VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")
[ -n "$version" ] || { echo "test_install: no version in CMakeLists.txt" >&2; exit 1; }

echo "== test_install: cmake --install + examples/cpp (find_package(adf $version))"
cmake --install "$build" --prefix "$scratch/prefix" >/dev/null
test -f "$scratch/prefix/lib/cmake/adf/adfConfig.cmake"
cmake -S "$root/examples/cpp" -B "$scratch/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$scratch/prefix" >/dev/null
cmake --build "$scratch/example" -j "$(nproc)"
"$scratch/example/adf_example" "$scratch/torus.png" | tee "$scratch/example.out"
grep -q "^adf $version\$" "$scratch/example.out"
grep -q "^sphere: 64 points on the surface" "$scratch/example.out" # adf::openvdb was used
test -s "$scratch/torus.png"                                        # and adf::trace

echo "== test_install: pip install into a fresh venv, python/tests against the installed adf"
/usr/bin/python3 -m venv --system-site-packages "$scratch/venv"
py=$scratch/venv/bin/python
ADF_BUILD_DIR=$build "$py" -m pip install -q --no-build-isolation --no-index "$root"
site=$("$py" -c 'import sysconfig; print(sysconfig.get_path("purelib"))')
mkdir "$scratch/run"
cd "$scratch/run" # neither the source tree nor build/python is on sys.path from here
"$py" -c "import sys, adf
assert adf.__file__.startswith(sys.argv[1] + '/adf/'), adf.__file__
assert adf.__version__ == sys.argv[2], (adf.__version__, sys.argv[2])
print('installed', adf.__version__, 'at', adf.__file__)" "$site" "$version"
# ADF_PROGRAM: the CLI the mesh test compares Field.to_mesh with, so that it runs here too.
env -u PYTHONPATH MPLBACKEND=Agg PYTHONDONTWRITEBYTECODE=1 ADF_EXPECT_INSTALLED="$site/adf" \
    ADF_PROGRAM="$build/src/apps/adf/adf" "$py" -m pytest -q -p no:cacheprovider "$root/python/tests"

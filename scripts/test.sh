#!/usr/bin/env bash
# Set up adf (scripts/setup.sh) and run every test: the whole CTest suite of the Release build
# (C++ tests, GL tests on Mesa's llvmpipe, CLI and Python tests, a smoke run of the benchmarks),
# the installed CMake and pip packages (scripts/test_install.sh), the core and file tests again
# under AddressSanitizer + UndefinedBehaviorSanitizer, then the fuzzers (tests/fuzz) for a bounded
# time each.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# The benchmarks are built too, for the smoke run of scripts/bench.sh (the bench_smoke test).
ADF_CMAKE_ARGS="${ADF_CMAKE_ARGS:-} -DADF_BUILD_BENCHMARKS=ON" "$root/scripts/setup.sh"

export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
ctest --test-dir "$root/build" --output-on-failure -j "$(nproc)" --timeout 900

# The installed packages as others use them: examples/cpp through find_package(adf) against a
# `cmake --install` prefix, and python/tests against a pip install in a fresh venv (both from build/).
"$root/scripts/test_install.sh"

# Hostile input must not crash: the core's file, hash and packing tests (every truncation and
# flipped byte of an .adf file included) again, built with ASan and UBSan. Only the core: the rest
# links libraries that are not instrumented.
asan=$root/build-asan
cmake -S "$root" -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DADF_SANITIZE=ON \
    -DADF_PLUGIN_OPENVDB=OFF -DADF_PLUGIN_OPENEXR=OFF -DADF_BUILD_RENDER=OFF -DADF_BUILD_VIEWER=OFF \
    -DADF_BUILD_PYTHON=OFF -DADF_BUILD_APPS=OFF >/dev/null
cmake --build "$asan" -j "$(nproc)"
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
    ctest --test-dir "$asan" --output-on-failure -j "$(nproc)" --timeout 900 \
    -R 'AdfFile|AdfFormat|ContentDigest|PerfectHash|VoxelBlocks|PackedQuery|BuildOptionsCheck|BuildDeep|BuildCapped'

# Fuzzing: every reader of untrusted bytes (.adf, OFF/OBJ/STL/PLY, scenes, the VDB preflight) under
# libFuzzer + ASan + UBSan for ADF_FUZZ_SECONDS (15) each on a copy of its seed corpus, built with
# clang-14 in build-fuzz/ (tests/fuzz/CMakeLists.txt; without the OpenVDB plugin, whose heavy files
# take minutes under ASan: 75 s to build, 70 s to run on 2 cores). Any crash, leak or sanitizer
# report fails; the input is kept in build-fuzz/tests/fuzz/fuzz-artifacts/.
fuzz=$root/build-fuzz
cmake -S "$root" -B "$fuzz" -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
    -DADF_BUILD_FUZZERS=ON -DADF_BUILD_TESTS=OFF -DADF_BUILD_APPS=OFF -DADF_BUILD_RENDER=OFF \
    -DADF_BUILD_VIEWER=OFF -DADF_BUILD_PYTHON=OFF -DADF_PLUGIN_OPENEXR=OFF \
    -DADF_PLUGIN_OPENVDB=OFF >/dev/null
cmake --build "$fuzz" -j "$(nproc)"
ctest --test-dir "$fuzz" --output-on-failure -j "$(nproc)" -L '^fuzz$'

#!/usr/bin/env bash
# Set up adf on Debian 12: install the Debian packages it needs (only those missing), then
# configure and build it with CMake + Ninja in Release into build/. Safe to run again.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${ADF_BUILD_DIR:-$root/build}

packages=(
    build-essential cmake ninja-build pkg-config git
    libopenvdb-dev libnanovdb-dev libopenvdb-tools python3-openvdb libboost-iostreams-dev
    libtbb-dev libblosc-dev libopenexr-dev libglm-dev libglfw3-dev libx11-dev
    libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libglx-mesa0
    tetgen libtet1.5-dev libpng-dev libstb-dev
    python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib python3-imath
    python3-pip python3-build python3-venv python3-setuptools python3-wheel python3-distributed
    libgtest-dev libgmock-dev libbenchmark-dev xvfb xauth
    libimgui-dev libcli11-dev nlohmann-json3-dev glslang-tools libcgal-demo python3-meshio
    clang-14 libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
    echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The real meshes of Debian's libcgal-demo (armadillo, fandisk, knot1, ChineseDragon, ...), for
# the demo, the tests and the benchmarks: unpacked once into build/data/meshes.
meshes=$build/data/meshes
if [ ! -f "$meshes/armadillo.off" ]; then
    mkdir -p "$build/data"
    tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$build/data" --strip-components=1 data/meshes
fi

werror=OFF
[ -n "${CI:-}" ] && werror=ON
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DADF_WERROR="$werror" \
    -DPython_EXECUTABLE=/usr/bin/python3 ${ADF_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j "$(nproc)"

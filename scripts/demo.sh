#!/usr/bin/env bash
# Set up adf (scripts/setup.sh) and run the main job on an input that needs no download: the
# armadillo mesh of Debian's libcgal-demo becomes an OpenVDB level set, then a superficial ADF
# (what `adf info` shows is printed), which is ray-cast to build/demo/armadillo.png.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
adf=$root/build/src/apps/adf/adf
out=$root/build/demo
mkdir -p "$out"
"$adf" convert "$root/build/data/meshes/armadillo.off" "$out/armadillo.adf"
"$adf" check "$out/armadillo.adf" --points 200000
if ! "$adf" render "$out/armadillo.adf" -o "$out/armadillo.png" --view back; then
    echo "demo: OpenGL rendering failed (above); rendering with the CPU tracer instead" >&2
    "$adf" render "$out/armadillo.adf" -o "$out/armadillo.png" --view back --backend cpu
fi
echo "demo: wrote $out/armadillo.adf and $out/armadillo.png"

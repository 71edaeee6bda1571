#!/usr/bin/env bash
# A distance-only ADF (adf convert --normals field) against the same ADF with its stored normals:
# the angle between the two normals at the hit pixels of each view, the colour difference, the
# CPU and GL frame times and the bytes (bench/field_normals.cpp prints the table).
#   bench/field_normals.sh [build folder] [resolution] [frame] [mesh names...]
# Meshes come from BUILD/data/meshes (default: the six with detail at the voxel scale and the
# four bench meshes). A benchmark, not a test: it never runs in ctest.
set -euo pipefail
build=${1:-build}
res=${2:-256}
frame=${3:-512}
shift $(( $# < 3 ? $# : 3 ))
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
    names=(mpi rotor cheese knot2 3torus bones armadillo fandisk knot1 ChineseDragon-10kv)
fi
adf=$build/src/apps/adf/adf
tool=$build/bench/adf_field_normals
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
files=()
for n in "${names[@]}"; do
    mesh=$(ls "$build/data/meshes/$n".* 2>/dev/null | head -1)
    [ -n "$mesh" ] || { echo "field_normals: no mesh $n in $build/data/meshes" >&2; exit 2; }
    "$adf" convert "$mesh" "$work/$n@$res.adf" --resolution "$res" > /dev/null
    files+=("$work/$n@$res.adf")
done
echo "$(uname -n), ${frame}x${frame}, $res voxels, LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
echo
LP_NUM_THREADS=${LP_NUM_THREADS:-2} "$tool" "${files[@]}" --frame "$frame" --gl --repeat 3

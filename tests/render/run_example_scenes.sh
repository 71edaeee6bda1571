#!/usr/bin/env bash
# CTest: build the volumes of examples/scenes and render every example scene (CPU backend).
#   run_example_scenes.sh <adf> <examples/scenes> <output folder>
set -euo pipefail
adf=$1 scenes=$2 out=$3
mkdir -p "$out"
cp "$scenes"/*.json "$out"/
"$scenes/make_volumes.sh" "$adf" "$out"
for s in "$out"/*.json; do
    "$adf" render --scene "$s" -o "${s%.json}.png" --backend cpu
done

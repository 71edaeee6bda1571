#!/usr/bin/env bash
# Build the ADFs the example scenes name, next to the scenes (or in the folder given as $2):
#   examples/scenes/make_volumes.sh build/src/apps/adf/adf [folder]
# then render a scene:   adf render --scene examples/scenes/sphere_to_box_morph.json -o morph.png
# or look at it:         adf-view --scene examples/scenes/torus_offset_levels.json
set -euo pipefail
adf=${1:?usage: make_volumes.sh path/to/adf [folder]}
out=${2:-$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)}
"$adf" build torus --max-error 0.001 -o "$out/torus.adf" > /dev/null
# Morph inputs: complete ADFs (paper section 5), both in the same world frame.
"$adf" build sphere --mode complete --max-depth 6 -o "$out/sphere.adf" > /dev/null
"$adf" build box --mode complete --max-depth 6 -o "$out/box.adf" > /dev/null
echo "wrote $out/torus.adf $out/sphere.adf $out/box.adf"

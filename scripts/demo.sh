#!/usr/bin/env bash
# Set up adf (scripts/setup.sh) and run the main job on a default input that needs no download:
# build an ADF of an analytic torus and print what it holds.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
out=$root/build/demo
mkdir -p "$out"
"$root/build/src/apps/adf/adf" build torus --max-error 0.001 -o "$out/torus.adf"

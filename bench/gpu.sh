#!/usr/bin/env bash
# GL frame rates on this machine's GPU: the project's GL ray caster (adf-gl)
# and its peers on the same rays (dense-gl: a dense R32F 3D texture; pnanovdb-gl and
# pnanovdb-extended-gl: NanoVDB through PNanoVDB.h; bench/gl_peers.h), timed by GL_TIME_ELAPSED
# timer queries (median of the timed frames, warm-up frames excluded) through adf_bench_vdb
# --gl-only, then a table naming the GL vendor, renderer and driver: DIR/gpu.md, gpu.csv and
# gpu.json (bench/gpu_table.py).
#
#   bench/gpu.sh            armadillo, fandisk, knot1, ChineseDragon-10kv at 256 and 512 voxels,
#                           512x512 and 1920x1080, 5 warm-up and 50 timed frames
#   bench/gpu.sh --quick    knot1 at 32 voxels, 64x64, 1 warm-up and 2 timed frames (CI: runs on
#                           llvmpipe so this script cannot rot; the CTest test bench_gpu_quick)
#
# Options: --out DIR (default docs/bench/gpu), --bin DIR (a built bench/ folder; without it the
#          project is built into build/ by scripts/setup.sh with -DADF_BUILD_BENCHMARKS=ON when
#          adf_bench_vdb is missing there), --meshes "a b", --res "256 512",
#          --sizes "512x512 1920x1080", --frames N, --warmup N, --views "front iso".
# The OpenGL context: the first hardware EGL device (the NVIDIA driver's on a GPU machine), else
# Mesa's llvmpipe; ADF_EGL_DEVICE=surfaceless or =<index> picks one (src/render/gl/include/adf/gl/gl_context.h).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/docs/bench/gpu
bin=
meshes="armadillo fandisk knot1 ChineseDragon-10kv"
resolutions="256 512"
sizes="512x512 1920x1080"
frames=50
warmup=5
views=front
command="bench/gpu.sh${*:+ $*}" # as the table cites it
# --quick sets the defaults; options after or before it override them.
for a in "$@"; do
    [[ $a == --quick ]] && { meshes=knot1; resolutions=32; sizes=64x64; frames=2; warmup=1; }
done
while [[ $# -gt 0 ]]; do
    case $1 in
    --quick) ;;
    --out) out=$2; shift ;;
    --bin) bin=$2; shift ;;
    --meshes) meshes=$2; shift ;;
    --res) resolutions=$2; shift ;;
    --sizes) sizes=$2; shift ;;
    --frames) frames=$2; shift ;;
    --warmup) warmup=$2; shift ;;
    --views) views=$2; shift ;;
    -h | --help) sed -n '2,20p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "gpu.sh: error: unknown option $1" >&2; exit 2 ;;
    esac
    shift
done
log() { echo "gpu.sh: $(date -u +%H:%M:%S) $*" >&2; }

build=${ADF_BUILD_DIR:-$root/build}
if [[ -z $bin ]]; then
    bin=$build/bench
    if [[ ! -x $bin/adf_bench_vdb ]]; then
        log "building into $build (scripts/setup.sh, benchmarks on)"
        ADF_BUILD_DIR=$build ADF_CMAKE_ARGS="${ADF_CMAKE_ARGS:-} -DADF_BUILD_BENCHMARKS=ON" \
            "$root/scripts/setup.sh" >&2
    fi
fi
[[ -x $bin/adf_bench_vdb ]] || {
    echo "gpu.sh: error: $bin/adf_bench_vdb is missing (build with -DADF_BUILD_BENCHMARKS=ON)" >&2
    exit 2
}

# The meshes: Debian's libcgal-demo, unpacked by scripts/setup.sh into the build; else into the
# run's temporary folder.
data=$build/data/meshes
[[ -d $bin/../data/meshes ]] && data=$(cd "$bin/../data/meshes" && pwd)
tarball=/usr/share/doc/libcgal-dev/data.tar.gz
mkdir -p "$out"
tmp=$(mktemp -d "$out/.run.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
args=()
for m in $meshes; do
    f=$data/$m.off
    if [[ ! -f $f ]]; then
        [[ -f $tarball ]] || { echo "gpu.sh: error: $f and $tarball are missing (apt-get install libcgal-demo)" >&2; exit 2; }
        tar -xzf "$tarball" -C "$tmp" --strip-components=2 "data/meshes/$m.off" ||
            { echo "gpu.sh: error: no mesh $m.off in $tarball" >&2; exit 2; }
        f=$tmp/$m.off
    fi
    args+=(--mesh "$f")
done

export LP_NUM_THREADS=${LP_NUM_THREADS:-$(nproc)}
log "meshes: $meshes; voxels: $resolutions; sizes: $sizes; $warmup warm-up + $frames timed frames"
start=$(date +%s)
"$bin/adf_bench_vdb" "${args[@]}" --res "${resolutions// /,}" --gl-only \
    --gl-sizes "${sizes// /,}" --gl-frames "$frames" --gl-warmup "$warmup" --views "${views// /,}" \
    --benchmark_filter=BM_Frame --benchmark_out="$tmp/frames.json" --benchmark_out_format=json >&2
end=$(date +%s)

/usr/bin/python3 "$root/bench/gpu_table.py" --raw "$tmp/frames.json" --out "$tmp" \
    --command "$command" --seconds "$((end - start))" \
    --commit "$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
# Results move into place only when the whole run succeeded.
for f in gpu.md gpu.csv gpu.json frames.json; do mv -f "$tmp/$f" "$out/$f"; done
log "wrote $out/gpu.md ($(grep -c '^| ' "$out/gpu.md") table lines)"

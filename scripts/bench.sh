#!/usr/bin/env bash
# Build the benchmarks (build-bench/, -DADF_BUILD_BENCHMARKS=ON), run them on Debian's CGAL meshes
# side by side with OpenVDB and NanoVDB, and write docs/BENCHMARKS.md, its plots (PNG) and the raw
# figures (CSV, Google Benchmark JSON) under docs/bench/.
#
#   scripts/bench.sh            quick: armadillo, fandisk, knot1, ChineseDragon-10kv at 128, 256
#                               and 512 voxels (default), 10^6 query points, 3 repetitions
#                               (63 minutes on 2 cores)
#   scripts/bench.sh --full     the same with 10^7 points, 5 repetitions, complete ADFs at 0.1
#                               voxel at 256 and 0.5 at 512, the analytic sweep
#   scripts/bench.sh --smoke    seconds: one tiny input, into build-bench/smoke (a CTest test)
#
# Options: --out DIR (default docs), --bin DIR (prebuilt bench/ folder; skips the build),
#          --meshes "a b", --res "128 256".
# Timings are medians of repeated runs; each ratio is against the peer measured in the same run.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=quick
out=$root/docs
bin=
meshes=
resolutions=
while [[ $# -gt 0 ]]; do
    case $1 in
    --quick) mode=quick ;;
    --full) mode=full ;;
    --smoke) mode=smoke ;;
    --out) out=$2; shift ;;
    --bin) bin=$2; shift ;;
    --meshes) meshes=$2; shift ;;
    --res) resolutions=$2; shift ;;
    -h | --help) sed -n '2,14p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "bench.sh: error: unknown option $1" >&2; exit 1 ;;
    esac
    shift
done

case $mode in
smoke)
    : "${meshes:=knot1}"; : "${resolutions:=32}"
    errors=2,0.5; big_complete=2,0.5; huge_complete=2; depths=-1; runs=1; points=20000
    error_points=20000; frame=64; reps=1; scaling=16; analytic_runs=0
    [[ $out == "$root/docs" ]] && out=$root/build-bench/smoke
    ;;
quick)
    : "${meshes:=armadillo fandisk knot1 ChineseDragon-10kv}"; : "${resolutions:=128 256 512}"
    # complete ADFs at 0.1 voxel from 256 voxels up: millions of cells, a minute a build here (at
    # 512, complete ADFs only at 2 and 1 voxels); the analytic sweep (minutes: it samples 10^6
    # points near the surface by rejection) only in full
    errors=2,1,0.5,0.25,0.1; big_complete=2,1,0.5,0.25; huge_complete=2,1; depths=-1,-2,-3
    runs=3; points=1000000; error_points=1000000; frame=512; reps=3; scaling=64; analytic_runs=0
    ;;
full)
    : "${meshes:=armadillo fandisk knot1 ChineseDragon-10kv}"; : "${resolutions:=128 256 512}"
    errors=2,1,0.5,0.25,0.1; big_complete=$errors; huge_complete=2,1,0.5; depths=-1,-2,-3
    runs=3; points=10000000; error_points=1000000; frame=512; reps=5; scaling=64; analytic_runs=3
    ;;
esac

start=$(date +%s)
if [[ -z $bin ]]; then
    build=$root/build-bench
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DADF_BUILD_BENCHMARKS=ON \
        -DADF_BUILD_TESTS=OFF -DADF_BUILD_PYTHON=OFF -DADF_BUILD_VIEWER=OFF -DADF_BUILD_APPS=OFF \
        -DADF_PLUGIN_OPENVDB=ON -DADF_PLUGIN_OPENEXR=OFF -DADF_BUILD_RENDER=ON >/dev/null
    cmake --build "$build" --target adf_sweep_analytic adf_bench_vdb adf_sweep_vdb -j "$(nproc)"
    bin=$build/bench
fi
for exe in adf_sweep_analytic adf_bench_vdb adf_sweep_vdb; do
    [[ -x $bin/$exe ]] || { echo "bench.sh: error: $bin/$exe is missing" >&2; exit 2; }
done

# The meshes: Debian's libcgal-demo, extracted once next to the build (the smoke test's own copy
# next to its output).
data=$root/build-bench/data
[[ $mode == smoke ]] && data=$out/data
tarball=/usr/share/doc/libcgal-dev/data.tar.gz
for m in $meshes; do
    if [[ ! -f $data/meshes/$m.off ]]; then
        [[ -f $tarball ]] || { echo "bench.sh: error: $tarball is missing (apt-get install libcgal-demo)" >&2; exit 2; }
        mkdir -p "$data"
        tar -xzf "$tarball" -C "$data" --strip-components=1 "data/meshes/$m.off"
    fi
done

raw=$out/bench
mkdir -p "$raw"
tmp=$(mktemp -d "$raw/.run.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
export LP_NUM_THREADS=${LP_NUM_THREADS:-$(nproc)}
log() { echo "bench.sh: $(date -u +%H:%M:%S) $*" >&2; }

if [[ $analytic_runs -gt 0 ]]; then
    log "analytic sweep (torus)"
    "$bin/adf_sweep_analytic" torus "$analytic_runs" >"$tmp/sweep_analytic.md"
fi

first=${meshes%% *}
for m in $meshes; do
    for r in $resolutions; do
        # One process per input: the sweep, then the head-to-head benchmarks, on one extension.
        scale=()
        [[ $m == "$first" ]] && scale=(--scaling-threads 1 --scaling-csv "$tmp/scaling.csv")
        complete=$errors
        [[ $r -ge 256 ]] && complete=$big_complete
        [[ $r -ge 512 ]] && complete=$huge_complete
        log "$m at $r voxels: sweep, queries, rays"
        "$bin/adf_bench_vdb" --mesh "$data/meshes/$m.off" --res "$r" --points "$points" \
            --frame "$frame" --threads 1,2 --gl \
            --csv "$tmp/sweep.csv" --memory-csv "$tmp/memory.csv" "${scale[@]}" \
            --errors "$errors" --complete-errors "$complete" --depths "$depths" \
            --modes complete,superficial \
            --runs "$runs" \
            --build-threads "$(nproc)" --error-points "$error_points" \
            --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
            --benchmark_out="$tmp/vdb_${m}_$r.json" --benchmark_out_format=json >&2
    done
done

if [[ -n $scaling ]]; then
    log "scaling: $first at ${scaling// /, } voxels"
    "$bin/adf_sweep_vdb" --mesh "$data/meshes/$first.off" --res "${scaling// /,}" --errors 0.5 \
        --modes complete,superficial --runs "$runs" --build-threads "$(nproc)" \
        --scaling-threads 1 --no-measure --scaling-csv "$tmp/scaling.csv"
fi

end=$(date +%s)
log "report"
# Results move into place only when every run succeeded: an interrupted run leaves the old ones.
# Only this script's own files are replaced: the other bench scripts write beside them.
rm -f "$raw"/vdb_*.json "$raw"/sweep_analytic.md
mv -f "$tmp"/* "$raw"/
cmd="scripts/bench.sh --$mode"
/usr/bin/python3 "$root/bench/report.py" --raw "$raw" --out "$out/BENCHMARKS.md" \
    --mode "$mode" --command "$cmd" --seconds "$((end - start))" \
    --commit "$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
log "done in $(($(date +%s) - start)) s: $out/BENCHMARKS.md"

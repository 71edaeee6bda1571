#!/usr/bin/env bash
# End-to-end tests of the `adf` program, one case per CTest test:
#   cli_test.sh CASE ADF_BINARY MESH_DIR INPUT_DIR WORK_DIR
# Each case runs in a fresh WORK_DIR and checks exit codes (0 ok, 1 usage, 2 bad input,
# 4 check failed), messages on stderr, and that a failed command leaves no output file behind.
set -u
CASE=$1 ADF=$2 MESHES=$3 INPUTS=$4 WORK=$5
FUZZ=$(cd "$(dirname "${BASH_SOURCE[0]}")/../fuzz" && pwd)
rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK" || exit 1
FAILURES=0

fail() { echo "FAIL [$CASE]: $*" >&2; FAILURES=$((FAILURES + 1)); }

# run CODE ARGS...: run adf, expect exit CODE; stdout in out.txt, stderr in err.txt
run() {
    local want=$1; shift
    "$ADF" "$@" >out.txt 2>err.txt
    local got=$?
    if [ "$got" != "$want" ]; then
        fail "adf $* exited $got, expected $want"
        sed 's/^/  stderr: /' err.txt >&2
        sed 's/^/  stdout: /' out.txt | head -20 >&2
    fi
}
# expect_err TEXT: stderr of the last run contains TEXT
expect_err() { grep -qF -- "$1" err.txt || { fail "stderr lacks '$1'"; sed 's/^/  stderr: /' err.txt >&2; }; }
expect_out() { grep -qF -- "$1" out.txt || { fail "stdout lacks '$1'"; sed 's/^/  stdout: /' out.txt | head -20 >&2; }; }
expect_one_line_err() {
    [ "$(grep -c . err.txt)" = 1 ] || { fail "stderr is not one line"; sed 's/^/  stderr: /' err.txt >&2; }
}
# expect_clean: no file other than out.txt / err.txt / the ones named is in the folder
expect_only() {
    local f
    for f in *; do
        case " out.txt err.txt $* " in *" $f "*) ;; *) fail "unexpected file '$f' left behind" ;; esac
    done
}

case $CASE in
help)
    run 0 --help; expect_out "convert"; expect_out "export"; expect_out "check"
    for c in convert export check info; do
        run 0 "$c" --help; expect_out "Usage"
    done
    ;;
usage)
    run 1; run 1 nonsense; expect_err "unknown command"
    run 1 convert; run 1 convert "$INPUTS/sphere.vdb" out.adf --mode sideways
    expect_err "--mode must be complete or superficial"
    run 1 convert "$INPUTS/sphere.vdb" out.adf --no-such-flag
    run 1 convert "$INPUTS/sphere.vdb" out.adf --extend magic; expect_err "--extend"
    run 1 export; run 1 check
    expect_only
    ;;
convert_mesh)
    run 0 convert "$MESHES/knot1.off" knot.adf --resolution 64
    expect_out "superficial"; expect_out "wrote"; expect_out "fast-sweeping"
    run 0 info knot.adf --json; expect_out '"error_bound"'
    run 0 check knot.adf --points 50000; expect_out "PASS"
    run 0 export knot.adf knot.vdb; expect_out "'knot1'"
    run 0 convert knot.vdb knot2.adf --mode complete; expect_out "complete"
    run 0 check knot2.adf --against knot.vdb --points 20000 --seed 5; expect_out "PASS"
    # mesh to level set only
    run 0 convert "$MESHES/fandisk.off" fandisk.vdb --resolution 20; expect_out "wrote"
    run 0 convert fandisk.vdb fandisk.adf --extend exact; expect_out "exact"
    run 0 check fandisk.adf --points 20000; expect_out "PASS"
    expect_only knot.adf knot.vdb knot2.adf fandisk.vdb fandisk.adf
    ;;
convert_vdb)
    run 0 convert "$INPUTS/sphere.vdb" s.adf; expect_out "max error 0.25"
    run 0 convert "$INPUTS/two.vdb" b.adf --grid b --isovalue 2; expect_out "isovalue 2"
    run 0 check b.adf --points 20000; expect_out "PASS"
    run 0 export s.adf s.vdb --half-width 4 --voxel-size 0.25; expect_out "voxel 0.25"
    run 0 convert s.vdb s2.adf
    expect_only s.adf b.adf s.vdb s2.adf
    ;;
open_mesh)
    run 0 convert "$MESHES/elephant-with-holes.off" e.adf --resolution 48
    expect_err "warning"; expect_err "is not closed"; expect_err "boundary edges"
    expect_only e.adf
    ;;
bad_input)
    run 2 convert "$INPUTS/fog.vdb" x.adf; expect_err "holds no level set"; expect_one_line_err
    run 2 convert "$INPUTS/fog.vdb" x.adf --grid density; expect_err "is a fog volume"
    run 2 convert "$INPUTS/two.vdb" x.adf; expect_err "holds 2 level sets ('a', 'b')"
    expect_err "--grid"
    run 2 convert "$INPUTS/two.vdb" x.adf --grid c; expect_err "has no grid 'c'"
    run 2 convert "$MESHES/b9.ply" x.adf; expect_err "has no triangles"
    run 2 convert missing.vdb x.adf; expect_err "no such file"
    echo "not a vdb" >junk.vdb
    run 2 convert junk.vdb x.adf; expect_err "is not a VDB file or is truncated"
    head -c 300 "$INPUTS/sphere.vdb" >cut.vdb
    run 2 convert cut.vdb x.adf; expect_err "cut.vdb"
    run 2 convert "$INPUTS/sphere.vdb" x.adf --isovalue -50; expect_err "names no surface"
    run 2 convert "$INPUTS/sphere.vdb" x.adf --relative 2; expect_err "relative"
    run 2 convert "$INPUTS/sphere.vdb" x.adf --extend none; expect_err "refusing to build from clamped values"
    expect_only junk.vdb cut.vdb
    ;;
corrupt_vdb)
    # Files that crash OpenVDB's own reader (tests/fuzz/openvdb_findings) and the fuzz_vdb
    # regressions: refused as corrupt with exit 2, one line naming the file, no output.
    n=0
    for f in "$FUZZ"/openvdb_findings/*.vdb "$FUZZ"/regressions/fuzz_vdb/*.vdb; do
        [ -f "$f" ] || continue
        n=$((n + 1))
        name=$(basename "$f")
        run 2 convert "$f" x.adf
        grep -qE "^adf convert: error: importLevelSet: $name (is corrupt|is not a VDB file or is truncated) \\(" err.txt ||
            { fail "$name: not refused as corrupt"; sed 's/^/  stderr: /' err.txt >&2; }
        expect_one_line_err
    done
    [ "$n" -ge 3 ] || fail "only $n corrupt files found in $FUZZ"
    expect_only
    ;;
same_file)
    cp "$INPUTS/sphere.vdb" s.vdb
    before=$(md5sum <s.vdb)
    run 2 convert s.vdb s.vdb; expect_err "is the input"
    run 2 convert s.vdb ./s.vdb; expect_err "is the input"
    ln -s s.vdb link.vdb
    run 2 convert link.vdb s.vdb; expect_err "is the input"
    [ "$(md5sum <s.vdb)" = "$before" ] || fail "the input was modified"
    run 0 convert s.vdb s.adf
    run 2 export s.adf s.adf; expect_err "is the input"
    run 0 info s.adf
    expect_only s.vdb link.vdb s.adf
    ;;
check_fails)
    run 0 convert "$INPUTS/sphere.vdb" s.adf
    run 4 check s.adf --against "$INPUTS/sphere9.vdb" --points 20000; expect_out "FAIL"
    run 0 check s.adf --points 20000; expect_out "PASS"
    expect_only s.adf
    ;;
export_errors)
    run 0 convert "$INPUTS/sphere.vdb" s.adf
    head -c 100 s.adf >cut.adf
    run 2 export cut.adf out.vdb; expect_err "cut.adf"
    run 2 export missing.adf out.vdb
    run 2 export s.adf out.vdb --half-width 0; expect_err "half width"
    run 2 check cut.adf
    mkdir dir.vdb
    run 2 export s.adf dir.vdb
    expect_only s.adf cut.adf dir.vdb
    ;;
digest)
    # The same input and options give the same content digest: in another run, on one CPU
    # (TBB follows the affinity mask) or all of them, and from another path.
    digest_of() { sed -n 's/.*"content_digest": "\([0-9a-f]\{16\}\)".*/\1/p' out.txt; }
    one_cpu=()
    if command -v taskset >/dev/null; then one_cpu=(taskset -c 0); fi
    mkdir sub && cp "$INPUTS/sphere.vdb" sub/moved.vdb
    for input in "$INPUTS/sphere.vdb" "$MESHES/fandisk.off"; do
        opts=(--mode complete)
        case $input in *.off) opts+=(--resolution 32) ;; esac
        run 0 convert "$input" a.adf "${opts[@]}"
        run 0 info a.adf --json; want=$(digest_of)
        [ -n "$want" ] || fail "adf info --json has no content_digest"
        run 0 convert "$input" b.adf "${opts[@]}"
        run 0 info b.adf --json; [ "$(digest_of)" = "$want" ] || fail "$input: a second run differs"
        "${one_cpu[@]}" "$ADF" convert "$input" c.adf "${opts[@]}" >out.txt 2>err.txt ||
            fail "$input: convert on one CPU failed"
        run 0 info c.adf --json; [ "$(digest_of)" = "$want" ] || fail "$input: one CPU differs"
        echo "$input: content digest $want"
        rm -f a.adf b.adf c.adf
    done
    run 0 convert sub/moved.vdb moved.adf --mode complete
    run 0 convert "$INPUTS/sphere.vdb" here.adf --mode complete
    run 0 info moved.adf --json; moved=$(digest_of)
    run 0 info here.adf --json; [ "$(digest_of)" = "$moved" ] || fail "another path, another digest"
    run 0 info here.adf; expect_out "digest       $moved"
    expect_only sub moved.adf here.adf
    ;;
*)
    fail "unknown case"
    ;;
esac

[ "$FAILURES" = 0 ] && echo "PASS [$CASE]"
exit $((FAILURES > 0))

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
    # Crack-free by default; --no-crack-free gives the paper's reconstruction, with its jumps.
    run 0 info knot.adf; expect_out "crack-free: T-junctions constrained at build"
    run 0 info knot.adf --json; expect_out '"crack_free": true'; expect_out '"largest_jump"'
    run 0 check knot.adf --against knot.vdb --points 20000 --seed 6; expect_out "PASS"
    expect_out "crack-free          largest jump"
    run 0 convert knot.vdb knot3.adf --no-crack-free
    run 0 info knot3.adf; expect_out "not crack-free: largest jump"
    run 0 info knot3.adf --json; expect_out '"crack_free": false'
    # mesh to level set only
    run 0 convert "$MESHES/fandisk.off" fandisk.vdb --resolution 20; expect_out "wrote"
    run 0 convert fandisk.vdb fandisk.adf --extend exact; expect_out "exact"
    run 0 check fandisk.adf --points 20000; expect_out "PASS"
    expect_only knot.adf knot.vdb knot2.adf knot3.adf fandisk.vdb fandisk.adf
    ;;
convert_vdb)
    run 0 convert "$INPUTS/sphere.vdb" s.adf; expect_out "max error 0.25"
    run 0 convert "$INPUTS/two.vdb" b.adf --grid b --isovalue 2; expect_out "isovalue 2"
    run 0 check b.adf --points 20000; expect_out "PASS"
    run 0 export s.adf s.vdb --half-width 4 --voxel-size 0.25; expect_out "voxel 0.25"
    run 0 convert s.vdb s2.adf
    expect_only s.adf b.adf s.vdb s2.adf
    ;;
depth15)
    # Hard case: a level set whose domain is 2^15 voxels, converted with the defaults.
    run 0 convert "$INPUTS/blobs15.vdb" b.adf; expect_out "max depth 15"; expect_out "in 16 levels"
    run 0 info b.adf --json; expect_out '"depth": 15,'
    run 0 check b.adf --points 20000; expect_out "PASS"
    run 0 export b.adf b.vdb; expect_out "'blobs', voxel 0.05"
    run 0 convert b.vdb b2.adf; expect_out "max depth 15"
    expect_only b.adf b.vdb b2.adf
    ;;
open_mesh)
    # An open mesh is signed by winding numbers unless told otherwise; the choice is recorded,
    # shown by info, and check rebuilds the same field.
    run 0 convert "$MESHES/elephant-with-holes.off" e.adf --resolution 48
    expect_out "sign         winding (mesh not closed: "
    [ -s err.txt ] && fail "a warning for an open mesh signed by winding numbers: $(cat err.txt)"
    run 0 info e.adf; expect_out "signed by winding numbers"
    run 0 info e.adf --json; expect_out '"sign": "winding"'
    run 0 check e.adf --points 20000; expect_out "PASS"
    run 0 convert "$MESHES/knot1.off" k.adf --resolution 32
    expect_out "sign         flood (closed mesh: 0 boundary edges"
    run 0 convert "$MESHES/knot1.off" kw.adf --resolution 32 --sign winding
    expect_out "sign         winding (closed mesh"
    # The flood fill asked for on an open mesh: converted, with a warning that says what to use.
    run 0 convert "$MESHES/elephant-with-holes.off" f.adf --resolution 48 --sign flood
    expect_err "warning"; expect_err "is not closed"; expect_err "boundary edges"
    expect_err "sign it by winding numbers"
    # The unsigned distance: a shell one voxel thick unless an isovalue is given.
    run 0 convert "$MESHES/plane.off" u.adf --resolution 32 --unsigned; expect_out "sign         unsigned"
    run 0 info u.adf; expect_out "unsigned distance"
    run 0 info u.adf --json; expect_out '"sign": "unsigned"'
    run 0 check u.adf --points 20000; expect_out "PASS"
    run 0 convert "$MESHES/plane.off" u2.adf --resolution 32 --unsigned --isovalue 0.1
    expect_out "isovalue 0.1"
    # A mesh's level set as .vdb, signed the same way.
    run 0 convert "$MESHES/elephant-with-holes.off" e.vdb --resolution 32; expect_out "sign winding"
    run 0 convert e.vdb e2.adf; expect_out "wrote"
    # Bad values: one line, exit 2; the sign is for meshes; --sign and --unsigned exclude each other.
    run 2 convert "$MESHES/knot1.off" x.adf --sign foo
    expect_err "--sign: unknown sign 'foo'; expected auto, flood, winding or unsigned"
    expect_one_line_err
    run 2 convert "$INPUTS/sphere.vdb" x.adf --sign winding; expect_err "are for mesh inputs"
    expect_one_line_err
    run 2 convert "$INPUTS/sphere.vdb" x.adf --unsigned; expect_err "are for mesh inputs"
    run 1 convert "$MESHES/knot1.off" x.adf --sign flood --unsigned; expect_err "excludes"
    run 2 convert "$MESHES/plane.off" x.adf --unsigned --isovalue -1; expect_err "names no surface"
    expect_only e.adf k.adf kw.adf f.adf u.adf u2.adf e.vdb e2.adf
    ;;
open_mesh_render)
    # Open meshes render (their fields cross zero); a cylinder without caps flood filled does not
    # (positive everywhere); the unsigned shell renders at its isovalue, the ADF's own or one
    # given; at 0 it has no surface to draw.
    run 0 convert "$MESHES/elephant-with-holes.off" e.adf --resolution 48
    run 0 render e.adf -o e.png --backend cpu --width 64 --height 64; expect_out "wrote"
    run 0 convert "$MESHES/cylinder.off" c.adf --resolution 32
    run 0 render c.adf -o c.png --backend cpu --width 64 --height 64; expect_out "wrote"
    run 0 convert "$MESHES/cylinder.off" f.adf --resolution 32 --sign flood
    run 2 render f.adf -o f.png --backend cpu --width 64 --height 64
    expect_err "is outside the distances this ADF holds"
    run 0 convert "$MESHES/plane.off" u.adf --resolution 32 --unsigned
    run 0 render u.adf -o u.png --backend cpu --width 64 --height 64; expect_out "wrote"
    run 0 render u.adf -o u2.png --backend cpu --width 64 --height 64 --isovalue 0.05
    expect_out "wrote"
    run 2 render u.adf -o u3.png --backend cpu --width 64 --height 64 --isovalue 0
    expect_err "is outside the distances this ADF holds"
    expect_only e.adf e.png c.adf c.png f.adf u.adf u.png u2.png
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
export_nvdb)
    # NanoVDB out with every codec, back in, and checked against the .nvdb it was built from.
    run 0 convert "$INPUTS/sphere.vdb" s.adf
    for c in float fp16 fp8 fp4 fpn; do
        run 0 export s.adf "s.$c.nvdb" --codec $c; expect_out "codec        $c"; expect_out "wrote"
        [ "$(head -c 7 "s.$c.nvdb")" = "NanoVDB" ] || fail "s.$c.nvdb is not a NanoVDB file"
        run 0 convert "s.$c.nvdb" "s.$c.adf"; expect_out "wrote"
        run 0 check "s.$c.adf" --points 20000; expect_out "PASS"
    done
    run 0 export s.adf t.nvdb --codec fpn --tolerance 0.05; expect_out "tolerance 0.05"
    run 0 convert "$INPUTS/sphere.vdb" src.nvdb --codec fp8; expect_out "fp8"
    run 0 convert src.nvdb src.adf; run 0 check src.adf --points 20000; expect_out "PASS"
    cp s.adf f.0001.adf; cp s.adf f.0002.adf
    run 0 export 'f.####.adf' 'n.$F4.nvdb' --codec fp4; expect_out "2 frames: 2 written"
    # Hostile files: one line, exit 2, nothing written.
    head -c 1000 s.float.nvdb >cut.nvdb
    run 2 convert cut.nvdb x.adf; expect_err "cut.nvdb is truncated"; expect_one_line_err
    cp s.float.nvdb flip.nvdb
    printf '\x5a' | dd of=flip.nvdb bs=1 seek=$(($(stat -c %s flip.nvdb) / 2)) conv=notrunc 2>/dev/null
    cmp -s flip.nvdb s.float.nvdb && fail "flip.nvdb was not changed"
    run 2 convert flip.nvdb x.adf; expect_err "flip.nvdb is corrupt"; expect_one_line_err
    echo "not a nanovdb file" >junk.nvdb
    run 2 convert junk.nvdb x.adf; expect_err "junk.nvdb is not a NanoVDB file"; expect_one_line_err
    # Options that do not apply.
    run 1 export s.adf x.vdb --codec fp8; expect_err "--codec and --tolerance are for .nvdb"
    run 1 export s.adf x.nvdb --codec fp8 --tolerance 0.1; expect_err "--tolerance is for --codec fpn"
    run 1 export s.adf x.nvdb --codec fp3; expect_err "--codec"
    run 1 convert "$INPUTS/sphere.vdb" x.adf --codec fp8; expect_err "are for .nvdb outputs"
    expect_only s.adf s.float.nvdb s.fp16.nvdb s.fp8.nvdb s.fp4.nvdb s.fpn.nvdb s.float.adf \
        s.fp16.adf s.fp8.adf s.fp4.adf s.fpn.adf t.nvdb src.nvdb src.adf f.0001.adf f.0002.adf \
        n.0001.nvdb n.0002.nvdb cut.nvdb flip.nvdb junk.nvdb
    ;;
output_formats)
    # Every command that writes a file refuses an output format it does not write, in one line.
    run 0 convert "$INPUTS/sphere.vdb" s.adf
    run 2 export s.adf s.xyz; expect_err "unknown output format '.xyz'"; expect_one_line_err
    run 2 export s.adf s; expect_err "unknown output format"
    run 2 convert "$INPUTS/sphere.vdb" x.xyz; expect_err "unknown output format '.xyz'"
    expect_one_line_err
    run 2 convert "$INPUTS/sphere.vdb" x.vdb; expect_err "a .vdb output is made from a mesh"
    run 2 convert "$MESHES/fandisk.off" x.nvdb --resolution 16; expect_err "convert"
    expect_err "to .vdb first"
    run 2 convert "$INPUTS/seq/fluid.####.vdb" 'o.####.png'; expect_err "unknown output format"
    expect_one_line_err
    cp s.adf f.0001.adf; cp s.adf f.0002.adf
    run 2 export 'f.####.adf' 'o.####.xyz'; expect_err "unknown output format"; expect_one_line_err
    rm f.0001.adf f.0002.adf
    run 2 build sphere --max-depth 3 -o x.vdb; expect_err "unknown output format '.vdb'"
    if "$ADF" --help | grep -q render; then
        run 1 render s.adf -o x.nvdb --backend cpu; expect_err "must end in .png or .exr"
    fi
    if "$ADF" --help | grep -q tetmesh; then
        run 2 tetmesh s.adf x.nvdb; expect_err "unknown output format"
    fi
    expect_only s.adf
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
frames_patterns)
    # Every frame-token style, in and out; --frames ranges, steps and lists; folders made.
    SEQ=$INPUTS/seq
    run 0 convert "$SEQ/fluid.####.vdb" a/f.####.adf
    expect_out "4 frames: 4 written, 0 up to date, 0 failed"
    for f in 1 2 3 4; do [ -s a/f.000$f.adf ] || fail "a/f.000$f.adf not written"; done
    run 0 convert "$SEQ/fluid.%04d.vdb" 'b/f.%d.adf' --frames 2-3
    expect_out "2 frames: 2 written"
    run 0 convert "$SEQ/"'fluid.$F4.vdb' 'c.$F.adf' --frames 1-4x2; expect_out "frame 3: wrote c.3.adf"
    run 0 convert "$SEQ/"'fluid.${F4}.vdb' 'd.#.adf' --frames 4,1 --jobs 2; expect_out "2 at once"
    ls b >b.txt; [ "$(tr '\n' ' ' <b.txt)" = "f.2.adf f.3.adf " ] || fail "b/ holds $(cat b.txt)"
    rm b.txt
    # A frame of the sequence is the ADF of its file converted alone.
    digest_of() { sed -n 's/.*"content_digest": "\([0-9a-f]\{16\}\)".*/\1/p' out.txt; }
    run 0 convert "$SEQ/fluid.0003.vdb" alone.adf
    run 0 info alone.adf --json; want=$(digest_of)
    for got in a/f.0003.adf b/f.3.adf c.3.adf; do
        run 0 info "$got" --json; [ "$(digest_of)" = "$want" ] || fail "$got differs from alone.adf"
    done
    # Export a sequence back to VDB, and convert that sequence again.
    run 0 export a/f.####.adf 'e/f.$F4.vdb' --frames 1-2; expect_out "2 frames: 2 written"
    run 0 convert 'e/f.$F4.vdb' 'e/g.####.adf'; expect_out "2 frames: 2 written"
    expect_only a b c.1.adf c.3.adf d.1.adf d.4.adf alone.adf e
    ;;
distance_only)
    # --normals field: an ADF without a normal texture, smaller by it, that says so, checks,
    # exports, converts as a sequence, and renders on the CPU and through OpenGL, shaded from
    # its voxels; the same hits as the ADF with stored normals.
    digest_of() { sed -n 's/.*"content_digest": "\([0-9a-f]\{16\}\)".*/\1/p' out.txt; }
    bytes_of() { sed -n 's/^  "bytes": \([0-9]*\),$/\1/p' out.txt; }
    run 0 convert "$MESHES/knot1.off" s.adf --resolution 48
    run 0 info s.adf; expect_out "normals      stored: 16-bit octahedral"
    run 0 info s.adf --json; expect_out '"normals": "stored"'; stored=$(digest_of); sbytes=$(bytes_of)
    run 0 convert "$MESHES/knot1.off" f.adf --resolution 48 --normals field
    expect_out "normals      field: none stored (distance-only)"
    run 0 info f.adf --json; expect_out '"normals": "field"'; expect_out '"normals": 0,'
    field=$(digest_of); fbytes=$(bytes_of)
    [ -n "$field" ] && [ "$field" != "$stored" ] || fail "the digests of both kinds are '$stored' and '$field'"
    [ "$fbytes" -lt "$sbytes" ] || fail "distance-only bytes $fbytes, stored $sbytes"
    run 0 convert "$MESHES/knot1.off" f2.adf --resolution 48 --normals field
    run 0 info f2.adf --json; [ "$(digest_of)" = "$field" ] || fail "a second run differs"
    run 0 check f.adf --points 20000; expect_out "PASS"
    run 0 export f.adf f.vdb; expect_out "wrote"
    run 0 export s.adf s.vdb
    run 0 convert f.vdb ff.adf; run 0 info ff.adf --json; fromField=$(digest_of)
    run 0 convert s.vdb ss.adf; run 0 info ss.adf --json
    [ "$(digest_of)" = "$fromField" ] || fail "the two kinds export different level sets"
    rm -f ff.adf ss.adf
    run 0 build sphere -o b.adf --max-depth 5 --normals field; expect_out "normals      field"
    run 1 convert "$MESHES/knot1.off" x.adf --normals sideways
    expect_err "--normals is 'sideways'; expected stored or field"
    for backend in cpu gl; do
        run 0 render f.adf -o f_$backend.png --backend $backend --width 64 --height 64
        expect_out "wrote"
        run 0 render f.adf -o c_$backend.png --backend $backend --width 64 --height 64 --normals cell
        run 0 render b.adf --morph s.adf --t 0.5 -o m_$backend.png --backend $backend --width 48 --height 48
    done
    # A sequence of distance-only frames.
    run 0 convert "$INPUTS/seq/fluid.####.vdb" q/f.####.adf --frames 1-2 --normals field
    expect_out "2 frames: 2 written"
    run 0 info q/f.0002.adf; expect_out "normals      field"
    run 0 render q/f.####.adf -o 'q/f.####.png' --backend cpu --width 32 --height 32
    expect_out "2 frames: 2 written"
    rm -rf q
    expect_only s.adf f.adf f2.adf f.vdb s.vdb b.adf f_cpu.png f_gl.png c_cpu.png c_gl.png \
        m_cpu.png m_gl.png
    ;;
frames_skip)
    # Frames whose output is not older than the input are skipped; --force redoes them.
    cp -r "$INPUTS/seq" seq
    run 0 convert 'seq/fluid.####.vdb' 'o.####.adf'; expect_out "4 written"
    sums=$(md5sum o.*.adf)
    run 0 convert 'seq/fluid.####.vdb' 'o.####.adf'
    expect_out "4 frames: 0 written, 4 up to date"; expect_out "frame 2: skipped"
    [ "$(md5sum o.*.adf)" = "$sums" ] || fail "skipped frames were rewritten"
    touch -d '1 hour ago' o.0003.adf # now older than its input
    run 0 convert 'seq/fluid.####.vdb' 'o.####.adf'
    expect_out "4 frames: 1 written, 3 up to date"; expect_out "frame 3: wrote o.0003.adf"
    run 0 convert 'seq/fluid.####.vdb' 'o.####.adf' --force; expect_out "4 frames: 4 written"
    # The progress line counts frames on a terminal (script(1) gives adf one).
    if command -v script >/dev/null; then
        script -qec "'$ADF' convert 'seq/fluid.####.vdb' 'o.####.adf' --force" /dev/null >tty.txt
        grep -q "frames 4/4 100%" tty.txt || { fail "no frame progress on a terminal"; cat tty.txt >&2; }
        rm tty.txt
    fi
    expect_only seq o.0001.adf o.0002.adf o.0003.adf o.0004.adf
    ;;
frames_errors)
    # A corrupt frame in the middle: one line naming it, the others converted, exit 2.
    cp -r "$INPUTS/seq" seq
    echo "not a vdb" >seq/fluid.0002.vdb
    run 2 convert 'seq/fluid.####.vdb' 'o/f.####.adf'
    expect_err "frame 2: importLevelSet: fluid.0002.vdb is not a VDB file"
    [ "$(grep -c 'error:' err.txt)" = 1 ] || fail "not one error line"
    expect_out "4 frames: 3 written, 0 up to date, 1 failed (2)"
    ls o >o.txt; [ "$(tr '\n' ' ' <o.txt)" = "f.0001.adf f.0003.adf f.0004.adf " ] ||
        fail "o/ holds $(cat o.txt)"
    rm o.txt
    # A frame asked for but missing fails alone too.
    run 2 convert 'seq/fluid.####.vdb' 'o/f.####.adf' --frames 3-5
    expect_err "frame 5: cannot open 'seq/fluid.0005.vdb': no such file"
    expect_out "3 frames: 0 written, 2 up to date, 1 failed (5)"
    # Patterns that cannot be a sequence, and inputs never overwritten.
    before=$(md5sum seq/*)
    run 2 convert 'seq/fluid.####.vdb' one.adf; expect_err "holds no frame token, but the input"
    run 2 convert 'seq/fluid.####.vdb' 'seq/fluid.%04d.vdb'; expect_err "refusing to overwrite"
    run 2 convert 'seq/fluid.vdb' 'o.####.adf'; expect_err "holds no frame token"
    run 2 convert 'seq/none.####.vdb' 'o.####.adf'; expect_err "no file matches the frame pattern"
    run 2 convert 'seq/fluid.####.$F.vdb' 'o.####.adf'; expect_err "holds 2 frame tokens"
    run 2 convert 'seq_####/fluid.vdb' 'o.####.adf'; expect_err "is in a folder name"
    run 2 convert 'seq/fluid.%4d.vdb' 'o.####.adf'; expect_err "pads with spaces"
    run 2 convert 'seq/fluid.####.vdb' 'o.####.adf' --frames 5-1; expect_err "frame range '5-1'"
    run 1 convert 'seq/fluid.####.vdb' 'o.####.adf' --jobs -1; expect_err "--jobs"
    run 1 convert 'seq/fluid.####.vdb' 'o.####.adf' --json; expect_err "--json"
    [ "$(md5sum seq/*)" = "$before" ] || fail "an input was modified"
    expect_only seq o
    ;;
frames_render)
    # A sequence of ADFs rendered with one camera; morphs still take a frame count.
    run 0 convert "$INPUTS/seq/fluid.####.vdb" 'f.####.adf' --frames 1-3
    run 0 render 'f.####.adf' -o 'img.####.png' --backend cpu --width 48 --height 32
    expect_out "3 frames: 3 written"; expect_out "frame 2: wrote img.0002.png"
    run 0 render 'f.$F4.adf' -o 'gl.%d.png' --frames 2-3 --width 48 --height 32
    expect_out "2 frames: 2 written"
    for f in img.0001.png img.0002.png img.0003.png gl.2.png gl.3.png; do
        [ "$(head -c 4 "$f" | tail -c 3)" = "PNG" ] || fail "$f is not a PNG"
    done
    run 0 render 'f.####.adf' -o 'img.####.png' --backend cpu; expect_out "3 up to date"
    run 0 render f.0001.adf --morph f.0003.adf --frames 2 -o 'm.##.png' --backend cpu --width 32 \
        --height 32; expect_out "2 frames"
    run 1 render f.0001.adf --morph f.0003.adf --frames 1-2 -o 'm.##.png'; expect_err "frame count"
    run 1 render f.0001.adf -o 'one.####.png'; expect_err "one image"
    run 1 render 'f.####.adf' --morph f.0001.adf -o 'x.####.png'; expect_err "cannot be morphed"
    run 2 render 'f.####.adf' -o 'single.png'; expect_err "holds no frame token"
    expect_only f.0001.adf f.0002.adf f.0003.adf img.0001.png img.0002.png img.0003.png gl.2.png \
        gl.3.png m.00.png m.01.png
    ;;
mesh)
    # The iso-surface in every mesh format, read back as a closed mesh; frames; refusals.
    run 0 build box -o b.adf --max-depth 5 --crack-free
    for f in obj ply stl off; do
        run 0 mesh b.adf "b.$f"; expect_out "closed 2-manifold"; expect_out "wrote        b.$f"
        [ -s "b.$f" ] || fail "b.$f is empty"
        run 0 convert "b.$f" r.adf --resolution 16 # read back: closed, or convert warns
        grep -q "may be wrong" err.txt && fail "b.$f read back is not closed"
    done
    run 0 mesh b.adf c.obj --adaptivity 1 --isovalue 0.01; expect_out "isovalue     0.01"
    [ "$(grep -c '^f ' c.obj)" -lt "$(grep -c '^f ' b.obj)" ] || fail "adaptivity 1 merged nothing"
    # Simplified to a tolerance: far fewer triangles, still closed; bad tolerances refused.
    run 0 mesh b.adf s.obj --tolerance 0.05; expect_out "simplified"; expect_out "closed 2-manifold"
    [ "$(grep -c '^f ' s.obj)" -lt "$(grep -c '^f ' c.obj)" ] || fail "--tolerance collapsed nothing"
    run 0 convert s.obj r.adf --resolution 16
    grep -q "may be wrong" err.txt && fail "s.obj read back is not closed"
    run 2 mesh b.adf x.obj --tolerance 0; expect_err "--tolerance must be a positive finite number"
    expect_one_line_err
    run 2 mesh b.adf x.obj --tolerance 1e-9; expect_err "the tolerance must be at least the ADF's bound"
    expect_one_line_err
    cp b.adf f.0001.adf; cp b.adf f.0002.adf
    run 0 mesh 'f.####.adf' 'm.$F4.ply'; expect_out "2 frames: 2 written"
    run 0 mesh 'f.####.adf' 'm.$F4.ply'; expect_out "2 up to date"
    run 2 mesh b.adf b.xyz; expect_err "unknown output format '.xyz'"; expect_one_line_err
    run 2 mesh 'f.####.adf' 'm.$F4.xyz'; expect_err "unknown output format"; expect_one_line_err
    run 2 mesh b.adf x.obj --adaptivity 1.5; expect_err "--adaptivity must be in [0, 1], got 1.5"
    expect_one_line_err
    run 2 mesh b.adf x.obj --adaptivity -1; expect_err "--adaptivity must be in [0, 1]"
    run 2 mesh b.adf x.obj --isovalue nan; expect_err "--isovalue must be a finite number"
    run 2 mesh b.adf x.obj --isovalue 50; expect_err "not closed inside the domain"
    expect_one_line_err
    run 2 mesh missing.adf x.obj; expect_err "no such file"
    head -c 100 b.adf >cut.adf
    run 2 mesh cut.adf x.obj; expect_err "cut.adf"
    expect_only b.adf b.obj b.ply b.stl b.off c.obj s.obj r.adf f.0001.adf f.0002.adf m.0001.ply \
        m.0002.ply cut.adf
    ;;
tetmesh)
    # Stuffing (the default) meshes a plain ADF with its bound and no warning; TetGen's remesher
    # warns about one, not about a crack-free one.
    run 0 build sphere -o p.adf --max-depth 5 --no-crack-free
    run 0 tetmesh p.adf p.vtu; expect_out "proven in [10.7, 164.8]"; expect_out "wrote"
    grep -q warning err.txt && fail "stuffing warned about a plain ADF"
    run 0 tetmesh p.adf p.vtu --mesher tetgen; expect_err "p.adf is not crack-free"
    expect_out "tetgen       -"
    rm -f p.adf p.vtu
    run 0 build sphere -o s.adf --max-depth 5
    run 0 tetmesh s.adf s.vtu; expect_out "tets"; expect_out "dihedral"; expect_out "wrote"
    run 0 tetmesh s.adf s.vtu --mesher tetgen
    grep -q warning err.txt && fail "a crack-free ADF was warned about"
    run 0 tetmesh s.adf s.msh --mesher tetgen --size auto; expect_out "radius-edge"
    run 0 tetmesh s.adf s.mesh --mesher tetgen --edge-length 0.1 --min-dihedral 10 --radius-edge 1.4
    run 0 tetmesh s.adf s.node --json; expect_out '"min_dihedral"'; expect_out '"timings"'
    expect_out '"mesher": "stuffing"'; expect_out '"angle_bound": [10.7, 164.8]'
    grep -q "<VTKFile" s.vtu || fail "s.vtu is not VTK XML"
    grep -q '^\$MeshFormat' s.msh || fail "s.msh is not Gmsh"
    [ "$(head -1 s.ele | cut -d' ' -f2)" = 4 ] || fail "s.ele is not a TetGen .ele"
    # A sequence: every frame meshed, then skipped while up to date; --json is for one file.
    cp s.adf f.0001.adf; cp s.adf f.0002.adf
    run 0 tetmesh 'f.####.adf' 't.$F4.vtu'; expect_out "2 frames: 2 written"
    expect_out "frame 2: wrote t.0002.vtu"
    run 0 tetmesh 'f.####.adf' 't.$F4.vtu' --frames 2; expect_out "1 up to date"
    run 1 tetmesh 'f.####.adf' 't.$F4.vtu' --json; expect_err "not a sequence"
    expect_only s.adf s.vtu s.msh s.mesh s.node s.ele f.0001.adf f.0002.adf t.0001.vtu t.0002.vtu
    ;;
tetmesh_errors)
    run 0 build sphere -o s.adf --max-depth 4
    run 2 tetmesh missing.adf out.vtu; expect_err "no such file"
    run 2 tetmesh s.adf out.xyz; expect_err "unknown output format"; expect_one_line_err
    run 1 tetmesh s.adf out.vtu --size magic; expect_err "--size must be edge or auto"
    run 2 tetmesh s.adf out.vtu --radius-edge 0.5; expect_err "--radius-edge"
    run 2 tetmesh s.adf out.vtu --mesher delaunay; expect_err "'stuffing' or 'tetgen'"
    run 1 tetmesh s.adf out.vtu --isovalue nan; expect_err "--isovalue must be a finite number"
    run 2 tetmesh s.adf out.vtu --size auto; expect_err "--size auto is for --mesher tetgen"
    run 2 tetmesh s.adf out.vtu --isovalue 50; expect_err "not closed inside the domain"
    expect_one_line_err
    run 2 tetmesh s.adf out.vtu --isovalue 50 --mesher tetgen
    expect_err "not closed inside the domain"
    run 2 tetmesh s.adf out.vtu --isovalue -50; expect_err "no lattice edge crosses"
    run 2 tetmesh s.adf out.vtu --isovalue -50 --mesher tetgen; expect_err "no iso-surface"
    head -c 100 s.adf >cut.adf
    run 2 tetmesh cut.adf out.vtu; expect_err "cut.adf"
    cp s.adf same.vtu
    run 2 tetmesh same.vtu same.vtu; expect_err "is the input"
    # Two overlapping unit cubes: each closed, together self-intersecting. TetGen's child fails.
    {
        echo "OFF"; echo "16 24 0"
        for o in "" .5; do # the second cube is the first moved by (0.5, 0.5, 0.5)
            for c in 0 1 2 3 4 5 6 7; do
                echo "$((c & 1))$o $(((c >> 1) & 1))$o $(((c >> 2) & 1))$o"
            done
        done
        for b in 0 8; do
            for q in "0 2 3 1" "4 5 7 6" "0 1 5 4" "2 6 7 3" "0 4 6 2" "1 3 7 5"; do
                set -- $q
                echo "3 $(($1 + b)) $(($2 + b)) $(($3 + b))"; echo "3 $(($1 + b)) $(($3 + b)) $(($4 + b))"
            done
        done
    } >cubes.off
    run 2 tetmesh cubes.off out.vtu; expect_err "only --mesher tetgen"
    run 2 tetmesh cubes.off out.vtu --mesher tetgen; expect_err "intersects itself"
    expect_one_line_err
    run 2 tetmesh "$MESHES/elephant-with-holes.off" out.vtu --mesher tetgen
    expect_err "not a closed 2-manifold"
    expect_only s.adf cut.adf same.vtu cubes.off
    ;;
*)
    fail "unknown case"
    ;;
esac

[ "$FAILURES" = 0 ] && echo "PASS [$CASE]"
exit $((FAILURES > 0))

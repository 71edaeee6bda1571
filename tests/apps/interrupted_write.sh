#!/usr/bin/env bash
# Interrupted writes: `adf convert` and `adf export` are killed (SIGKILL) at seeded random moments
# while they write onto an existing output; the output must then be the old file, intact, or a
# complete new one (loaded and compared by content digest or bytes), and the temporaries the
# killed runs leave must be removed by the next run, which must not trip on them.
#   interrupted_write.sh ADF_BINARY MESH_DIR WORK_DIR SEED
set -u
ADF=$1 MESHES=$2 WORK=$3 SEED=$4
MOMENTS=${ADF_KILL_MOMENTS:-6} # per command
rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK" || exit 1
FAILURES=0
fail() { echo "FAIL: $*" >&2; FAILURES=$((FAILURES + 1)); }

digest() { "$ADF" info "$1" --json 2>/dev/null | sed -n 's/.*"content_digest": *"\([0-9a-f]*\)".*/\1/p'; }
seconds() { date +%s.%N; }

# moments N T: N kill delays (seconds) for a run of T seconds, from SEED: half anywhere in the
# run, half in its last fifth (where the output is written and renamed).
moments() {
    awk -v n="$1" -v t="$2" -v seed="$SEED" 'BEGIN {
        srand(seed)
        for (i = 0; i < n; i++) {
            f = (i % 2 == 0) ? rand() : 0.8 + 0.25 * rand()
            printf "%.3f\n", f * t
        }
    }'
}

# attack NAME OLD REF CHECK -- ARGS...: for each moment, copy OLD onto the output (ARGS' last), run `adf ARGS` and kill it after the delay, then ask CHECK whether the output is OLD or
# REF. CHECK prints "old", "new" or anything else for a broken file.
attack() {
    local name=$1 old=$2 ref=$3 check=$4
    shift 5
    local out=${*: -1} t0 t1 t
    t0=$(seconds)
    "$ADF" "$@" >/dev/null 2>&1 || { fail "$name: a clean run failed"; return; }
    t1=$(seconds)
    t=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
    local seen_old=0 seen_new=0 d got
    for d in $(moments "$MOMENTS" "$t"); do
        cp "$old" "$out"
        "$ADF" "$@" >/dev/null 2>&1 &
        local pid=$!
        sleep "$d"
        kill -KILL "$pid" 2>/dev/null
        wait "$pid" 2>/dev/null
        got=$($check "$out" "$old" "$ref")
        case $got in
        old) seen_old=$((seen_old + 1)) ;;
        new) seen_new=$((seen_new + 1)) ;;
        *) fail "$name killed after ${d}s of ${t}s: the output is neither the old file nor a complete new one ($got)" ;;
        esac
    done
    echo "$name: run of ${t}s killed at $MOMENTS moments: $seen_old left the old file, $seen_new the new one"
    [ "$seen_old" -ge 1 ] || fail "$name: no kill came before the commit (moments too late to test anything)"
    # The next run must not trip on what the killed ones left, and must remove it.
    "$ADF" "$@" >/dev/null 2>err.txt || { fail "$name: the run after the kills failed"; cat err.txt >&2; }
    [ "$($check "$out" "$old" "$ref")" = new ] || fail "$name: the run after the kills wrote a wrong file"
    local stale
    stale=$(ls -A | grep -F "$(basename "$out").tmp-")
    [ -z "$stale" ] || fail "$name: temporaries of killed runs left behind: $stale"
}

# An .adf output is compared by content digest (adf info loads and checks it whole).
check_adf() {
    local d
    d=$(digest "$1")
    if [ -z "$d" ]; then echo "unloadable"; elif [ "$d" = "$(digest "$2")" ] && cmp -s "$1" "$2"; then
        echo old
    elif [ "$d" = "$(digest "$3")" ]; then echo new; else echo "digest $d"; fi
}

# A .vdb output: OpenVDB writes a fresh uuid (bytes 21 to 56) into each file; all else must match.
check_vdb() {
    if cmp -s "$1" "$2"; then echo old
    elif [ "$(stat -c %s "$1")" = "$(stat -c %s "$3")" ] &&
        cmp -s <(head -c 21 "$1") <(head -c 21 "$3") &&
        cmp -s <(tail -c +58 "$1") <(tail -c +58 "$3"); then echo new
    else echo "$(stat -c %s "$1") bytes, differs from both"; fi
}

mesh=$MESHES/knot1.off
"$ADF" convert "$mesh" old.adf --resolution 40 >/dev/null || fail "cannot make old.adf"
"$ADF" convert "$mesh" ref.adf --resolution 96 >/dev/null || fail "cannot make ref.adf"
attack convert old.adf ref.adf check_adf -- convert "$mesh" --resolution 96 out.adf

"$ADF" export old.adf old.vdb >/dev/null || fail "cannot make old.vdb"
"$ADF" export ref.adf ref.vdb --voxel-size 0.003 >/dev/null || fail "cannot make ref.vdb"
attack export old.vdb ref.vdb check_vdb -- export ref.adf --voxel-size 0.003 out.vdb

[ "$FAILURES" = 0 ] || { echo "$FAILURES failure(s)" >&2; exit 1; }
echo "interrupted writes: ok"

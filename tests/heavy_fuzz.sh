# Fuzzing as part of the suite (fuzz/README.md): builds the libFuzzer
# targets of fuzz/ with clang into $WORK (ASan, UBSan with
# float-cast-overflow, every report fatal), replays the committed findings
# (fuzz/findings/TARGET/: each must now pass), then fuzzes each target from
# its seed corpus for a fixed number of inputs with a fixed seed (about a
# minute each here; the same inputs on every run of the same build), with
# -rss_limit_mb=2048 -timeout=10 and leak detection, and -malloc_limit_mb=256
# (no input of a few KB has any business making a reader allocate more: a
# size read from the input and trusted). Prints the executions
# per target; fails on any report (crash, leak, timeout, out of memory,
# UBSan, an HDF5 object left open). Skips (77) only if clang is missing,
# which scripts/install-deps prevents.
#
# TB_FUZZ_TIME=S fuzzes each target for S seconds instead (a longer campaign
# by hand: `TB_FUZZ_TIME=600 ctest -R heavy_fuzz`); new inputs go to
# $WORK/corpus, never into the source tree.
. "$SRC/tests/lib.sh"

clang=$(command -v clang || command -v clang-14 || true)
if [ -z "$clang" ]; then
    echo "skipped: clang is not installed (scripts/install-deps installs it)"
    exit 77
fi

build="$WORK/build"
# the option builds the whole project with clang; only the fuzz targets are made
if ! CC="$clang" cmake -S "$SRC" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTUMBLER_FUZZ=ON \
        > "$WORK/cmake.log" 2>&1; then
    cat "$WORK/cmake.log"
    fail "configure with clang and -DTUMBLER_FUZZ=ON failed"
    finish heavy_fuzz
    exit 1
fi
if ! cmake --build "$build" --target fuzz_all -j "$(nproc)" > "$WORK/build.log" 2>&1; then
    tail -50 "$WORK/build.log"
    fail "building the fuzz targets failed"
    finish heavy_fuzz
    exit 1
fi
targets=$(tr ';' ' ' < "$build/fuzz/targets.txt")
grep '^-- fuzz:' "$WORK/cmake.log" || :

# inputs per target: about a minute each on this machine (2 cores, ASan)
runs_for() {
    case $1 in
        fuzz_scene) echo 1000000 ;;
        fuzz_fill) echo 1200000 ;;
        fuzz_zstd) echo 600000 ;;
        fuzz_frames) echo 600 ;;   # each input also runs the probe process (analysis/h5_probe.c)
        fuzz_checkpoint) echo 2500 ;;
        fuzz_lammps) echo 40000 ;;   # ~650 inputs/s (150000 ran clean, 4 min)
        *) echo 2000 ;;
    esac
}

# HDF5 loads no plugin from the environment: our filter is registered in
# process; temporary input files (fuzz_frames) go under $WORK
mkdir -p "$WORK/no-plugins" "$WORK/tmp"
export HDF5_PLUGIN_PATH="$WORK/no-plugins" TMPDIR="$WORK/tmp"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

summary=""
for t in $targets; do
    name=${t#fuzz_}
    art="$WORK/artifacts/$name"
    corpus="$WORK/corpus/$name"
    mkdir -p "$art" "$corpus"
    dict=""
    [ -f "$SRC/fuzz/$name.dict" ] && dict="-dict=$SRC/fuzz/$name.dict"

    # the committed findings: each reproducer must pass now
    findings=$(find "$SRC/fuzz/findings/$name" -type f ! -name '*.md' 2> /dev/null | sort || :)
    if [ -n "$findings" ]; then
        ok
        # shellcheck disable=SC2086
        if ! "$build/fuzz/$t" -rss_limit_mb=2048 -malloc_limit_mb=256 -timeout=10 $findings > "$WORK/$name.findings.log" 2>&1; then
            grep -E 'ERROR|SUMMARY|Running:' "$WORK/$name.findings.log" | tail -20
            fail "$t: a committed finding (fuzz/findings/$name/) still fails: $WORK/$name.findings.log"
        fi
    fi

    if [ -n "${TB_FUZZ_TIME:-}" ]; then
        bound="-max_total_time=$TB_FUZZ_TIME"
    else
        bound="-runs=$(runs_for "$t") -seed=1"
    fi
    ok
    set +e
    # shellcheck disable=SC2086
    "$build/fuzz/$t" $bound -rss_limit_mb=2048 -malloc_limit_mb=256 -timeout=10 -print_final_stats=1 $dict \
        -artifact_prefix="$art/" "$corpus" "$SRC/fuzz/corpus/$name" < /dev/null > "$WORK/$name.log" 2>&1
    status=$?
    set -e
    # libFuzzer's own exit codes (77 on a crash, 70 on a timeout) are not ours
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$WORK/$name.log" | tail -1)
    reports=$(find "$art" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
    echo "$t: ${execs:-?} executions, exit status $status, $reports reports ($WORK/$name.log)"
    summary="$summary $t=${execs:-?}"
    if [ "$status" != 0 ] || [ "$reports" != 0 ]; then
        grep -E '^(==[0-9]+==)?ERROR|SUMMARY|runtime error|HDF5 objects left open' "$WORK/$name.log" | head -10
        fail "$t: fuzzing found a fault (exit status $status, reproducers in $art)"
    fi
done
echo "executions per target:$summary"
finish heavy_fuzz

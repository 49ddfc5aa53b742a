#!/bin/sh
# Cost against size (issue 7): particle-steps per second for drums of run A's
# cross-section from about 5 000 to 200 000 particles, on 1 and 2 threads,
# medians of ROUNDS runs with sizes and thread counts interleaved.
#   sh bench/size_scaling.sh [SETTLED_RUN [ROUNDS [LENGTHS]]]
# SETTLED_RUN: run A settled (default bench/out/A-settled, made with
# `tumbler advance --to-rev 1` when missing). Longer drums are copies of its
# bed laid end to end (bench/tile_drum.py), warmed up WARM (300) steps; each
# timed run is about 2e7 particle-steps (at least 200 steps). Wrap it in
# bench/quiet.sh on a shared machine. Environment: TUMBLER, WARM, WAIT (the
# OpenMP wait policy of the timed runs: passive unless set, as in the other
# benchmarks; WAIT= empty leaves libgomp's default, what a user gets).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
settled=${1:-"$top/bench/out/A-settled"}
rounds=${2:-3}
lengths=${3:-"40 80 160 240 480 960 1520"}
warm=${WARM:-300}
wait_policy=${WAIT-passive}
tumbler=${TUMBLER:-"$top/build/tumbler"}
# --fixed-threads (binaries that have a thread governor, engine/threads.h):
# timed runs keep the threads they are given
fixed=$("$tumbler" advance --help 2>/dev/null | grep -q -- --fixed-threads && echo --fixed-threads || :)
[ -x "$tumbler" ] || sh "$top/scripts/build"
if [ ! -d "$settled/checkpoints" ]; then
    "$tumbler" init "$top/runs/A.scene" "$settled"
    "$tumbler" advance "$settled" --to-rev 1 --threads 2 | tail -n 1
fi
work="$top/bench/out/size"
mkdir -p "$work"
"$tumbler" export "$settled" --csv "$work/settled.csv"
rate() { jq -r .particle_steps_per_second; }   # of advance --json's closing record (docs/json.md)

for L in $lengths; do
    d="$work/L$L"
    if [ ! -d "$d/run/checkpoints" ]; then
        rm -rf "$d"
        python3 "$top/bench/tile_drum.py" "$settled/scene.ini" "$work/settled.csv" "$L" "$d"
        "$tumbler" init "$d/drum.scene" "$d/run" > "$d/init.log"
        "$tumbler" advance "$d/run" --steps "$warm" --threads 2 | tail -n 1 > "$d/warm.log"
    fi
done

echo "machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1)"
echo "drums: run A's cross-section from $settled, tiled; $warm warm-up steps; median of $rounds; OMP_WAIT_POLICY ${wait_policy:-(unset)}"
: > "$work/rates"
for r in $(seq "$rounds"); do
    for L in $lengths; do
        d="$work/L$L"
        n=$("$tumbler" info --json "$d/run" | jq -r .n)   # docs/json.md
        steps=$((20000000 / n)); [ "$steps" -ge 200 ] || steps=200
        for t in 1 2; do
            rm -rf "$d/copy" && cp -r "$d/run" "$d/copy"
            x=$(env ${wait_policy:+OMP_WAIT_POLICY=$wait_policy} "$tumbler" advance "$d/copy" --steps "$steps" --threads "$t" $fixed --json | tail -n 1 | rate)
            echo "$L $n $t $x" >> "$work/rates"
        done
        rm -rf "$d/copy"
    done
done
awk '
    {k = $1 " " $3; n[$1] = $2; c[k]++; r[k, c[k]] = $4; if (!($1 in seen)) {seen[$1] = 1; order[++m] = $1}}
    function median(k,   i, j, t, a, q) {
        q = c[k]; for (i = 1; i <= q; i++) a[i] = r[k, i]
        for (i = 1; i <= q; i++) for (j = i + 1; j <= q; j++) if (a[j] < a[i]) {t = a[i]; a[i] = a[j]; a[j] = t}
        return a[int((q + 1) / 2)]}
    END {
        printf "%8s %8s %14s %14s %9s\n", "L", "N", "1 thread", "2 threads", "speed-up"
        for (i = 1; i <= m; i++) {
            L = order[i]; a = median(L " 1"); b = median(L " 2")
            printf "%8s %8d %14.4g %14.4g %9.2f\n", L, n[L], a, b, b / a
            if (i == 1 || a < lo1) lo1 = a; if (i == 1 || a > hi1) hi1 = a
            if (i == 1 || b < lo2) lo2 = b; if (i == 1 || b > hi2) hi2 = b}
        printf "spread (largest / smallest rate): 1 thread %.2f, 2 threads %.2f (goal: within 1.15)\n", hi1 / lo1, hi2 / lo2}' "$work/rates"

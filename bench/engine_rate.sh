#!/bin/sh
# Particle-steps per second of a scene after its bed has settled, on 1 and 2
# threads (and more if the machine has them).
#   sh bench/engine_rate.sh [SCENE [SETTLE_REVS [STEPS [REPEATS]]]]
# defaults: runs/A.scene, 1 revolution of settling, 2000 steps, 3 repeats.
# The settled state is kept in bench/out/ (not committed) and reused.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
scene=${1:-"$top/runs/A.scene"}
settle=${2:-1}
steps=${3:-2000}
repeats=${4:-3}
tumbler="$top/build/tumbler"
[ -x "$tumbler" ] || sh "$top/scripts/build"
# --fixed-threads (binaries that have a thread governor, engine/threads.h):
# timed runs keep the threads they are given
fixed=$("$tumbler" advance --help 2>/dev/null | grep -q -- --fixed-threads && echo --fixed-threads || :)
name=$(basename "$scene" .scene)
out="$top/bench/out/$name-settled"
mkdir -p "$top/bench/out"
if [ ! -d "$out/checkpoints" ]; then
    rm -rf "$out"
    "$tumbler" init "$scene" "$out"
fi
"$tumbler" advance "$out" --to-rev "$settle" | tail -n 1
echo "machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1)"
echo "scene: $scene, settled to revolution $settle; $steps steps per measurement, median of $repeats"
for threads in 1 2; do
    rates=""
    for r in $(seq "$repeats"); do
        w="$top/bench/out/$name-t$threads"
        rm -rf "$w"
        cp -r "$out" "$w"
        rate=$("$tumbler" advance "$w" --steps "$steps" --threads "$threads" $fixed --json | tail -n 1 |
               jq -r .particle_steps_per_second)   # the closing record: docs/json.md
        rates="$rates $rate"
        rm -rf "$w"
    done
    median=$(printf '%s\n' $rates | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
    echo "threads $threads: median $median particle-steps/s (runs:$rates)"
done

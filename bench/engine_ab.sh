#!/bin/sh
# Before/after of an optimisation: several tumbler binaries on copies of one
# settled run, rounds interleaved (so that a machine's drift hits them all),
# the closing line's particle-steps/s per run and the median per binary.
#   sh bench/engine_ab.sh RUNDIR STEPS THREADS ROUNDS BINARY...
# e.g. sh bench/engine_ab.sh bench/out/A-settled 1000 2 5 /tmp/old/tumbler build/tumbler
# On a shared machine wrap it in bench/quiet.sh (pauses background runs).
# MEASURE=cpu: each run's user+sys CPU seconds (GNU time) instead of the
# rate, for 1-thread comparisons on a machine whose wall clock is not its own.
set -eu
[ $# -ge 5 ] || { sed -n '2,7p' "$0"; exit 1; }
state=$1; steps=$2; threads=$3; rounds=$4; shift 4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# --fixed-threads (binaries that have a thread governor, engine/threads.h):
# timed runs keep the threads they are given
fixed_of() { "$1" advance --help 2>/dev/null | grep -q -- --fixed-threads && echo --fixed-threads || :; }
out=$work/rates
for r in $(seq "$rounds"); do
    k=0
    for b in "$@"; do
        k=$((k + 1))
        fixed=$(fixed_of "$b")
        rm -rf "$work/run" && cp -r "$state" "$work/run"
        if [ "${MEASURE:-rate}" = cpu ]; then
            OMP_WAIT_POLICY=passive /usr/bin/time -f '%U %S' -o "$work/time" \
                "$b" advance "$work/run" --steps "$steps" --threads "$threads" $fixed > /dev/null 2>&1
            rate=$(awk '{print $1 + $2}' "$work/time")
        else
            # the closing record (docs/json.md); an older binary: its done: line
            last=$(OMP_WAIT_POLICY=passive "$b" advance "$work/run" --steps "$steps" --threads "$threads" $fixed --json 2>/dev/null |
                   tail -n 1)
            rate=$(printf '%s\n' "$last" | jq -r .particle_steps_per_second 2>/dev/null || :)
            # a binary without --json refuses the option and leaves the run as it was
            case $rate in ''|null)
                rate=$(OMP_WAIT_POLICY=passive "$b" advance "$work/run" --steps "$steps" --threads "$threads" 2>/dev/null |
                       tail -n 1 | sed -n 's/.* \([0-9.e+]*\) particle-steps\/s.*/\1/p') ;;
            esac
        fi
        echo "$k $rate" >> "$out"
        echo "round $r: $b: $rate"
    done
done
k=0
for b in "$@"; do
    k=$((k + 1))
    rates=$(awk -v k="$k" '$1 == k {print $2}' "$out" | sort -g)
    median=$(printf '%s\n' $rates | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
    echo "$b: median $median $([ "${MEASURE:-rate}" = cpu ] && echo CPU s || echo particle-steps/s) (runs: $(echo $rates))"
done

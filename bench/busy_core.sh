#!/bin/sh
# Threads beside a busy core (issue 18): each binary on 1 and on 2 threads
# while another process keeps one core busy (a shell loop, at the same
# priority, as a user's other job would), rounds interleaved, medians of the
# particle-steps/s of the closing record. The OpenMP environment is the
# user's (no OMP_WAIT_POLICY unless the caller sets one).
#   sh bench/busy_core.sh RUNDIR STEPS ROUNDS BINARY...
# e.g. sh bench/quiet.sh sh bench/busy_core.sh bench/out/A-settled 1000 5 /tmp/old/tumbler build/tumbler
# (quiet.sh pauses background runs, so that the one busy core is the loop's)
# BUSY=0 measures without the loop (the idle reference).
set -eu
[ $# -ge 4 ] || { sed -n '2,10p' "$0"; exit 1; }
state=$1; steps=$2; rounds=$3; shift 3
work=$(mktemp -d)
spinner=
cleanup() { [ -n "$spinner" ] && kill "$spinner" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT INT TERM
if [ "${BUSY:-1}" != 0 ]; then
    sh -c 'while :; do :; done' &
    spinner=$!
fi
out=$work/rates
for r in $(seq "$rounds"); do
    k=0
    for b in "$@"; do
        k=$((k + 1))
        for t in 1 2; do
            rm -rf "$work/run" && cp -r "$state" "$work/run"
            rate=$("$b" advance "$work/run" --steps "$steps" --threads "$t" --json 2>/dev/null |
                   tail -n 1 | jq -r .particle_steps_per_second)
            echo "$k $t $rate" >> "$out"
            echo "round $r: $b, $t thread(s): $rate"
        done
    done
done
k=0
for b in "$@"; do
    k=$((k + 1))
    for t in 1 2; do
        rates=$(awk -v k="$k" -v t="$t" '$1 == k && $2 == t {print $3}' "$out" | sort -g)
        median=$(printf '%s\n' $rates | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
        echo "$b, $t thread(s)$([ -n "$spinner" ] && echo ", one core busy"): median $median particle-steps/s (runs: $(echo $rates))"
    done
done

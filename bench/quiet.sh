#!/bin/sh
# quiet.sh CMD...: run a benchmark while long background runs are paused.
# Benchmarks take turns (one lock, QUIET_LOCK, default /tmp/tumbler-quiet.lock),
# and the processes whose command line matches QUIET_PAUSE (a pgrep -f
# pattern; default: any `tumbler advance`, e.g. runs/validation/run.sh's)
# are SIGSTOPped for the duration and SIGCONTinued afterwards, even if CMD
# fails. A stopped engine loses nothing: its --max-wall clock just runs on.
lock=${QUIET_LOCK:-/tmp/tumbler-quiet.lock}
pattern=${QUIET_PAUSE:-tumbler advance}
exec 9> "$lock"
flock 9
# not this script itself, whose own command line may hold the pattern
pids=$(pgrep -f "$pattern" | grep -v -x "$$" || true)
[ -n "$pids" ] && kill -STOP $pids 2>/dev/null
trap '[ -n "$pids" ] && kill -CONT $pids 2>/dev/null' EXIT INT TERM
"$@"

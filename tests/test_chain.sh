# workflow/tumbler-chain with the real engine: chunks toward the scene's
# target (re-read on every call) that end bit-identical to one uninterrupted
# advance, a no-op at the target, busy (75) while chain.lock is held, a clean
# early stop and a forwarded SIGUSR1 exit 0, one log line per call, status
# text and valid --json, ensembles (the seed line replaced or added), and the
# cron line run the way cron runs it. Failures, the lease and Slurm:
# test_chain_faults.sh.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
json_ok() { /usr/bin/python3 -m json.tool "$1" > /dev/null 2>&1; }
lines() { if [ -f "$1" ]; then wc -l < "$1" | tr -d ' '; else echo 0; fi; }
last_field() { tail -n 1 "$1/chain.log" | sed -n "s/.* $2=\\([^ ]*\\).*/\\1/p"; }
revs_of() { "$TUMBLER" info "$1" | sed -n 's/^revolutions: //p'; }
set_target() { sed -i "s/^revolutions = .*/revolutions = $2/" "$1/scene.ini"; }
contains() { grep -q -e "$2" "$1" || fail "$3: no '$2' in $(cat "$1")"; ok; }

# the small scene: ~1500 steps of 660 particles a revolution, 3 revolutions
sed -e 's/^omega = .*/omega = 2.0/' -e 's/^revolutions = .*/revolutions = 3/' \
    "$SRC/runs/demo.scene" > "$WORK/small.scene"
run="$WORK/run"
"$TUMBLER" init "$WORK/small.scene" "$run" > /dev/null
cp -r "$run" "$WORK/usr1"
calls=0
step() { _want=$1; shift; calls=$((calls + 1)); expect_status "$_want" "$chain" step "$run" --threads 1 "$@"; }

# --- a chunk, then the log line
step 0 --revs 1
ok; [ "$(revs_of "$run")" = "1 of 3" ] || fail "--revs 1: at $(revs_of "$run")"
ok; [ "$(lines "$run/chain.log")" = 1 ] || fail "one call, $(lines "$run/chain.log") log lines"
ok; [ "$(last_field "$run" outcome)" = ok ] || fail "outcome $(last_field "$run" outcome)"
ok; [ "$(last_field "$run" revs)" = "0.000->1.000" ] || fail "revs $(last_field "$run" revs)"
ok; last_field "$run" pss | grep -Eq '^[0-9.]+e[-+][0-9]+$' || fail "no particle-steps/s in the log"
ok; last_field "$run" residual | grep -Eq '^-?[0-9.]+e[-+][0-9]+$' || fail "no energy residual in the log"
ok; head -n 1 "$run/chain.log" | grep -Eq '^[0-9-]{10}T[0-9:]{8}Z [0-9-]{10}T[0-9:]{8}Z outcome=' ||
    fail "log line: $(head -n 1 "$run/chain.log")"

# --- busy: chain.lock held by someone else
# (flock -o: the lock stays with flock itself, and goes when it is killed)
flock -o "$run/chain.lock" sleep 8 > /dev/null 2>&1 &
holder=$!
while flock -n "$run/chain.lock" true; do sleep 0.05; done
t0=$(date +%s)
step 75
ok; [ $(($(date +%s) - t0)) -le 5 ] || fail "busy took $(($(date +%s) - t0)) s: it must not wait for the lock"
contains "$WORK/out" busy "busy"
ok; [ "$(last_field "$run" outcome)" = busy ] || fail "busy call logged as $(last_field "$run" outcome)"
kill $holder
wait $holder 2> /dev/null || :

# --- the target is read from scene.ini on every call: at it, a no-op
set_target "$run" 1
step 0
contains "$WORK/out" "nothing to do" "at target"
ok; [ "$(last_field "$run" outcome)" = at-target ] || fail "at target logged as $(last_field "$run" outcome)"
ok; [ "$(revs_of "$run")" = "1 of 1" ] || fail "the no-op moved the run: $(revs_of "$run")"
set_target "$run" 3

# --- a clean early stop (--max-wall: engine status 5) exits 0
step 0 --max-wall 0.5
ok; [ "$(last_field "$run" outcome)" = stopped ] || fail "--max-wall stop logged as $(last_field "$run" outcome)"
ok; [ "$(last_field "$run" engine)" = 5 ] || fail "engine status $(last_field "$run" engine), expected 5"

# --- SIGUSR1 to the chain reaches the engine, which checkpoints: exit 0
set_target "$WORK/usr1" 40
"$chain" step "$WORK/usr1" --threads 1 > "$WORK/usr1.out" 2>&1 &
pid=$!
n=0
until grep -q 'engine=[1-9]' "$WORK/usr1/chain.running" 2>/dev/null || [ $n -ge 400 ]; do sleep 0.05; n=$((n + 1)); done
sleep 0.3
kill -USR1 $pid
set +e; wait $pid; st=$?; set -e
ok; [ $st = 0 ] || fail "SIGUSR1: exit $st: $(cat "$WORK/usr1.out")"
ok; [ "$(last_field "$WORK/usr1" outcome)" = stopped ] || fail "SIGUSR1 logged as $(last_field "$WORK/usr1" outcome)"
ok; "$TUMBLER" info "$WORK/usr1" > /dev/null || fail "after SIGUSR1 the run is unreadable"
ok; [ ! -f "$WORK/usr1/chain.running" ] || fail "chain.running left behind"

# --- the rest, then bit-identical to one uninterrupted advance
step 0
ok; [ "$(revs_of "$run")" = "3 of 3" ] || fail "not at target: $(revs_of "$run")"
step 0
contains "$WORK/out" "nothing to do" "at target"
"$TUMBLER" init "$WORK/small.scene" "$WORK/ref" > /dev/null
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-rev 3 --threads 1
ok; [ "$(state_hash "$run")" = "$(state_hash "$WORK/ref")" ] || fail "chained run differs from the uninterrupted one"
ok; [ "$(lines "$run/chain.log")" = $calls ] || fail "$calls calls, $(lines "$run/chain.log") log lines"

# --- status: text and JSON
expect_status 0 "$chain" status "$run"
contains "$WORK/out" "3/3" "status"
contains "$WORK/out" "done" "status"
"$chain" status "$run" --json > "$WORK/status.json"
ok; json_ok "$WORK/status.json" || fail "status --json is not JSON: $(cat "$WORK/status.json")"
ok; /usr/bin/python3 -c '
import json, sys
rows = json.load(open(sys.argv[1]))
r = rows[0]
assert len(rows) == 1 and r["kind"] == "run" and r["revolutions_done"] == 3 and r["revolutions_target"] == 3, rows
assert r["health"] == "done" and r["percent"] == 100.0 and r["last_outcome"] == "at-target", r
assert r["disk_used_kb"] > 0 and len(r["energy_residuals"]) >= 1, r
' "$WORK/status.json" || fail "status --json: wrong content: $(cat "$WORK/status.json")"

# --- ensemble: one run per seed, the seed line replaced or added
sed '/^seed = /d' "$WORK/small.scene" > "$WORK/noseed.scene"
expect_status 0 "$chain" ensemble "$WORK/small.scene" "$WORK/ens" --seeds 1-2
expect_status 0 "$chain" ensemble "$WORK/noseed.scene" "$WORK/ens" --seeds 2,7
for k in 1 2 7; do
    ok; [ "$(grep -c '^seed = ' "$WORK/ens/seed-$k/scene.ini")" = 1 ] || fail "seed-$k: not one seed line"
    ok; grep -q "^seed = $k\$" "$WORK/ens/seed-$k/scene.ini" || fail "seed-$k: seed is not $k"
done
contains "$WORK/out" "exists" "ensemble: an existing member"
ok; [ "$(state_hash "$WORK/ens/seed-1")" != "$(state_hash "$WORK/ens/seed-2")" ] || fail "seeds 1 and 2 give the same state"
expect_status 0 "$chain" step "$WORK/ens/seed-7" --revs 1 --threads 1
"$chain" status "$WORK/ens" "$run" --json > "$WORK/ens.json"
ok; json_ok "$WORK/ens.json" || fail "ensemble status --json is not JSON: $(cat "$WORK/ens.json")"
ok; /usr/bin/python3 -c '
import json, sys
rows = json.load(open(sys.argv[1]))
assert [r["kind"] for r in rows] == ["run", "run", "run", "total", "run"], rows
t = rows[3]
assert t["members"] == 3 and t["revolutions_done"] == 1 and t["revolutions_target"] == 9, t
' "$WORK/ens.json" || fail "ensemble status --json: wrong rows: $(cat "$WORK/ens.json")"
expect_status 0 "$chain" status "$WORK/ens"
contains "$WORK/out" "total" "ensemble status"

# --- the cron line, run the way cron runs it
line=$("$chain" cron "$run" --every 5)
echo "$line" | grep -Eq "^\*/5 \* \* \* \* /[^ ]*tumbler-chain step $run --max-wall 270 --tumbler /[^ ]* >> $run/cron.log 2>&1\$" ||
    fail "cron line: $line"
ok
ok; [ "$("$chain" cron "$run" --every 1 | cut -d ' ' -f 1-5)" = "* * * * *" ] || fail "--every 1"
ok; "$chain" cron "$run" --every 1 | grep -q -- '--max-wall 50 ' || fail "--every 1: max-wall not 50"
expect_status 1 "$chain" cron "$run" --every 1 --max-wall 60
cmd=$(echo "$line" | cut -d ' ' -f 6-)
env -i PATH=/usr/bin:/bin HOME="$WORK" /bin/sh -c "$cmd"
calls=$((calls + 1))
contains "$run/cron.log" "nothing to do" "the cron command"

# --- a kill between the last checkpoint and the output index (the engine
# dies at its index rename on the call that reaches the target): the next
# call, at the target, still brings output/run.h5 up to date, the same file
# as a kill-free run's
sed -e 's/^revolutions = .*/revolutions = 1/' "$WORK/small.scene" > "$WORK/one.scene"
"$TUMBLER" init "$WORK/one.scene" "$WORK/idx" > /dev/null
cp -r "$WORK/idx" "$WORK/idx-ref"
"$TUMBLER" advance "$WORK/idx-ref" --to-rev 1 --threads 1 > /dev/null
# (the first index rename is at the engine's start, the second after its checkpoint)
st=0; TUMBLER_CHAIN_BACKOFF=0 TUMBLER_FAULT=index-rename:2 "$chain" step "$WORK/idx" --threads 1 > "$WORK/idx.out" 2>&1 || st=$?
ok; [ "$(revs_of "$WORK/idx")" = "1 of 1" ] || fail "index kill: the checkpoint did not land ($(revs_of "$WORK/idx"), exit $st)"
ok; ! cmp -s "$WORK/idx/output/run.h5" "$WORK/idx-ref/output/run.h5" || fail "index kill: the index was written anyway"
st=0; TUMBLER_CHAIN_BACKOFF=0 "$chain" step "$WORK/idx" --threads 1 > "$WORK/idx.out" 2>&1 || st=$?
ok; [ $st = 0 ] || fail "index kill: the call at the target exited $st: $(cat "$WORK/idx.out")"
contains "$WORK/idx/chain.log" "outcome=at-target" "index kill: the call at the target"
ok; cmp -s "$WORK/idx/output/run.h5" "$WORK/idx-ref/output/run.h5" || fail "index kill: run.h5 not repaired at the target"

# --- usage and help
for c in step status cron slurm ensemble clear; do expect_status 0 "$chain" "$c" --help; done
expect_status 0 "$chain" --help
expect_status 1 "$chain" frobnicate
expect_status 1 "$chain" step "$run" --revs 0
expect_status 1 "$chain" step "$run" --bogus
expect_status 2 "$chain" step "$WORK"
finish test_chain


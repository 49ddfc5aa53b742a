# workflow/tumbler-chain against a stand-in engine (a shell script given with
# --tumbler) and stand-in sbatch/squeue: transient failures (status 3, killed
# by a signal, unexpected) are retried by a later call after 1, 2, 4 ... s up
# to a cap; a blow-up (4) or a continuity/input failure (2) marks the run
# failed, runs --on-failure exactly once, and refuses later calls until
# clear; the lease that replaces flock on NFS/Lustre (TUMBLER_CHAIN_LOCK=lease):
# a dead holder's or a stale lease is broken, a live one blocks, the heartbeat
# moves on; the Slurm job: --max-wall from the time left, USR1 passed on to
# the engine, the next link submitted (and not after scancel or at the
# target), an ensemble as a job array.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
json_ok() { /usr/bin/python3 -m json.tool "$1" > /dev/null 2>&1; }
lines() { if [ -f "$1" ]; then wc -l < "$1" | tr -d ' '; else echo 0; fi; }
last_field() { tail -n 1 "$1/chain.log" | sed -n "s/.* $2=\\([^ ]*\\).*/\\1/p"; }
contains() { grep -q -e "$2" "$1" || fail "$3: no '$2' in $(cat "$1")"; ok; }

# the stand-in engine: advance does what the next line of RUN/fake.plan says
# (ok; wait: until SIGUSR1 or SIGTERM, then exit 5; kill: SIGKILL itself;
# exit N: fail with status N); a
# stand-in run keeps its revolutions in RUN/fake.done. It speaks the real
# engine's JSON (docs/json.md): info --json, advance's closing record.
fake="$WORK/fake-tumbler"
cat > "$fake" << 'EOF'
#!/bin/sh
case $1 in
info)
    run=$3   # info --json RUN
    d=$(cat "$run/fake.done")
    printf '{"format": "tumbler-info", "format_version": 1, "step": %d, "time": %d.0, "revolutions": %d.0, "revolutions_done": %d, "revolutions_target": %d, "state_hash": "fake"}\n' \
        $((d * 100)) "$d" "$d" "$d" "$(sed -n 's/^revolutions = //p' "$run/scene.ini")" ;;
advance)
    run=$2
    # asked for no steps (the chain at the target): the real engine only
    # brings the output index up to date
    if [ "$3" = --steps ] && [ "$4" = 0 ]; then echo "nothing to do"; exit 0; fi
    echo "$*" >> "$run/fake.calls"
    action=$(head -n 1 "$run/fake.plan"); sed -i 1d "$run/fake.plan"
    record() { printf '{"format": "tumbler-advance", "format_version": 1, "outcome": "%s", "exit_status": %d, "particle_steps_per_second": 1000000.0, "energy_balance": {"residual": %s}}\n' "$@"; }
    ok() { echo "$1" > "$run/fake.done"
           echo "done: (the human closing line: the chain reads the record below)"
           record advanced 0 0.002; }
    case $action in
    ok) ok "$4" ;;
    wait) echo $$ > "$run/fake.pid"
          trap 'echo "done: (stopped)"; record stopped 5 0.003; exit 5' USR1 TERM
          sleep 30 9>&- & wait; ok "$4" ;;
    kill) kill -9 $$ ;;
    exit*) echo "tumbler: $run: simulated failure, status ${action#exit }" >&2; exit "${action#exit }" ;;
    esac ;;
esac
EOF
chmod +x "$fake"
make_fake() {
    mkdir -p "$1"
    printf '[drum]\nomega = 6.283185307179586\n[run]\nrevolutions = 3\n' > "$1/scene.ini"
    echo 0 > "$1/fake.done"
    : > "$1/fake.plan"
}
plan() { _r=$1; shift; for _a in "$@"; do echo "$_a" >> "$_r/fake.plan"; done; }
fcalls() { lines "$1/fake.calls"; }
fstep() { _want=$1 _r=$2; shift 2; expect_status "$_want" "$chain" step "$_r" --tumbler "$fake" "$@"; }

# --- transient failures: recorded, retried by a later call after 5, 10, ... s
# (the wait is skipped by moving chain.retry's next= into the past)
f="$WORK/fake-transient"
make_fake "$f"
plan "$f" "exit 3" "exit 3" ok
export TUMBLER_CHAIN_BACKOFF=5
elapse() { sed -i 's/^next=.*/next=0/' "$1/chain.retry"; }
fstep 3 "$f" --revs 1
contains "$f/chain.retry" '^failures=1$' "first failure"
contains "$f/chain.retry" '^delay=5$' "first failure"
contains "$f/chain.retry" "simulated failure" "chain.retry reason"
fstep 0 "$f" --revs 1
contains "$WORK/out" "retry after" "inside the back-off window"
ok; [ "$(fcalls "$f")" = 1 ] || fail "the engine was called inside the back-off window"
ok; [ "$(last_field "$f" outcome)" = backoff ] || fail "back-off call logged as $(last_field "$f" outcome)"
elapse "$f"
fstep 3 "$f" --revs 1
contains "$f/chain.retry" '^failures=2$' "second failure"
contains "$f/chain.retry" '^delay=10$' "second failure"
expect_status 0 "$chain" status "$f" --tumbler "$fake"
contains "$WORK/out" "retrying" "status of a retrying run"
elapse "$f"
fstep 0 "$f" --revs 1
ok; [ ! -f "$f/chain.retry" ] || fail "success did not clear the back-off"
ok; [ "$(cat "$f/fake.done")" = 1 ] || fail "not advanced after the back-off"
# the log's rate and residual come from the closing record, as the done line prints them
ok; [ "$(last_field "$f" pss) $(last_field "$f" residual)" = "1e+06 2.000e-03" ] ||
    fail "log line $(tail -n 1 "$f/chain.log"): pss and residual not from the record"
ok; ! grep -q '^{' "$WORK/out" || fail "the chain printed the engine's JSON record: $(cat "$WORK/out")"
ok; [ "$(lines "$f/chain.log")" = 4 ] || fail "4 calls, $(lines "$f/chain.log") log lines"
# the engine killed by a signal, or an unexpected status: transient too
plan "$f" kill "exit 9"
fstep 3 "$f"
contains "$f/chain.retry" "SIGKILL" "killed engine"
elapse "$f"
fstep 3 "$f"
contains "$f/chain.retry" "exited 9" "unexpected status"
# the delay doubles up to the cap
printf 'failures=20\ndelay=3600\nnext=0\nreason=x\n' > "$f/chain.retry"
plan "$f" "exit 3"
TUMBLER_CHAIN_BACKOFF=60 fstep 3 "$f"
ok; grep -q '^delay=3600$' "$f/chain.retry" || fail "no cap at 3600 s: $(cat "$f/chain.retry")"
expect_status 0 "$chain" clear "$f"
ok; [ ! -f "$f/chain.retry" ] || fail "clear left chain.retry"
# the clock set back after a failure: next= lies a day ahead for a delay of
# 5 s. The wait is cut to the delay counted from now, and kept (it waited
# the whole day, and a clock set back a year waited the year)
plan "$f" "exit 3"
fstep 3 "$f"
sed -i "s/^next=.*/next=$(($(date +%s) + 86400))/" "$f/chain.retry"
fstep 0 "$f"
contains "$WORK/err" "clock was set back" "a retry time beyond its delay"
next=$(sed -n 's/^next=//p' "$f/chain.retry")
ok; [ "$next" -le $(($(date +%s) + 5)) ] || fail "the wait is not capped at the delay: next=$next, now $(date +%s)"
ok; [ "$(last_field "$f" outcome)" = backoff ] || fail "capped wait logged as $(last_field "$f" outcome)"
# a retry time beyond the shell's integers (a corrupt file) is no wait, not
# a shell error
sed -i 's/^next=.*/next=99999999999999999999999/' "$f/chain.retry"
plan "$f" ok
fstep 0 "$f"
ok; [ ! -f "$f/chain.retry" ] || fail "a corrupt retry time: not retried ($(cat "$WORK/err"))"
# back-off settings beyond their bounds are usage errors (the doubling
# overflowed the shell's integers into a negative delay: a retry spin)
TUMBLER_CHAIN_BACKOFF_MAX=9223372036854775807 fstep 1 "$f"
TUMBLER_CHAIN_BACKOFF=99999999999999999999 fstep 1 "$f"

# --- a blow-up: marked failed, --on-failure once, refused until clear
f="$WORK/fake-blowup"
make_fake "$f"
plan "$f" "exit 4" ok
hook="echo \"\$TUMBLER_RUNDIR|\$TUMBLER_FAILURE\" >> '$WORK/hook.calls'"
fstep 4 "$f" --on-failure "$hook"
contains "$f/chain.failed" "numerical blow-up" "chain.failed"
contains "$f/chain.failed" "simulated failure, status 4" "chain.failed: the engine's stderr"
ok; [ "$(lines "$WORK/hook.calls")" = 1 ] || fail "--on-failure ran $(lines "$WORK/hook.calls") times"
contains "$WORK/hook.calls" "^$f|numerical blow-up" "--on-failure environment"
fstep 4 "$f" --on-failure "$hook"
contains "$WORK/err" "numerical blow-up" "a refused call says why"
fstep 4 "$f" --on-failure "$hook"
ok; [ "$(lines "$WORK/hook.calls")" = 1 ] || fail "--on-failure ran again: $(lines "$WORK/hook.calls") times"
ok; [ "$(fcalls "$f")" = 1 ] || fail "a failed run was advanced"
ok; [ "$(last_field "$f" outcome)" = refused ] || fail "refused call logged as $(last_field "$f" outcome)"
"$chain" status "$f" --json --tumbler "$fake" > "$WORK/failed.json"
ok; json_ok "$WORK/failed.json" || fail "status --json of a failed run: $(cat "$WORK/failed.json")"
contains "$WORK/failed.json" '"health": "failed: numerical blow-up' "status of a failed run"
expect_status 0 "$chain" clear "$f"
ok; [ ! -f "$f/chain.failed" ] || fail "clear left chain.failed"
fstep 0 "$f" --on-failure "$hook"
ok; [ "$(cat "$f/fake.done")" = 3 ] || fail "not advanced after clear"
ok; [ "$(lines "$f/chain.log")" = 5 ] || fail "5 calls, $(lines "$f/chain.log") log lines"

# --- a continuity / input failure (status 2): the same
f="$WORK/fake-input"
make_fake "$f"
plan "$f" "exit 2"
fstep 4 "$f" --on-failure "$hook"
contains "$f/chain.failed" "continuity" "chain.failed after status 2"
ok; [ "$(lines "$WORK/hook.calls")" = 2 ] || fail "--on-failure after status 2: $(lines "$WORK/hook.calls") calls in all"
fstep 4 "$f"

# --- the engine refusing the chain's request (status 1: a target beyond its
# range): refused again at every call, so marked failed, not retried forever
f="$WORK/fake-usage"
make_fake "$f"
plan "$f" "exit 1"
fstep 4 "$f"
contains "$f/chain.failed" "refused the request" "chain.failed after status 1"
ok; [ ! -f "$f/chain.retry" ] || fail "status 1 taken for a transient failure: $(cat "$f/chain.retry")"
ok; [ "$(last_field "$f" outcome)" = failed ] || fail "status 1 logged as $(last_field "$f" outcome)"

# --- the lease (TUMBLER_CHAIN_LOCK=lease)
export TUMBLER_CHAIN_LOCK=lease
f="$WORK/fake-lease"
make_fake "$f"
lease() { printf 'host=%s pid=%s engine=0 heartbeat=%s token=test\n' "$1" "$2" "$3" > "$f/chain.lease"; }
me=$(uname -n)
lease "$me" $$ "$(date +%s)"                     # a live holder on this host
fstep 75 "$f"
ok; grep -q token=test "$f/chain.lease" || fail "a live lease was broken"
lease elsewhere 1 "$(date +%s)"                  # a fresh one from another node
fstep 75 "$f"
sh -c 'exit 0' & dead=$!; wait $dead
lease "$me" $dead "$(date +%s)"                  # a dead holder on this host
plan "$f" ok
fstep 0 "$f" --revs 1
contains "$WORK/err" "breaking the lease" "dead holder"
ok; [ ! -e "$f/chain.lease" ] || fail "the lease is left after the step"
lease elsewhere 1 $(($(date +%s) - 100))         # another node's, heartbeat 100 s old
plan "$f" ok
TUMBLER_CHAIN_LEASE_TIMEOUT=5 fstep 0 "$f" --revs 1
contains "$WORK/err" "heartbeat" "stale heartbeat"
# while a step runs: the heartbeat moves on, and the lease blocks others
plan "$f" wait
TUMBLER_CHAIN_LEASE_INTERVAL=1 "$chain" step "$f" --tumbler "$fake" > "$WORK/lease.out" 2>&1 &
pid=$!
n=0
until [ -f "$f/fake.pid" ] || [ $n -ge 100 ]; do sleep 0.05; n=$((n + 1)); done
beat1=$(sed -n 's/.*heartbeat=\([0-9]*\).*/\1/p' "$f/chain.lease")
fstep 75 "$f"
sleep 2.2
beat2=$(sed -n 's/.*heartbeat=\([0-9]*\).*/\1/p' "$f/chain.lease")
ok; [ "${beat2:-0}" -gt "${beat1:-0}" ] || fail "heartbeat not refreshed: $beat1 then $beat2"
ok; grep -q "engine=$(cat "$f/fake.pid")" "$f/chain.lease" || fail "the lease does not name the engine: $(cat "$f/chain.lease")"
kill -USR1 "$(cat "$f/fake.pid")"
wait $pid
ok; [ ! -e "$f/chain.lease" ] || fail "the lease is left after the step"
unset TUMBLER_CHAIN_LOCK

# --- Slurm, against stand-in sbatch and squeue: the job script, the time
# limit turned into --max-wall, USR1 passed on, the next link submitted
mkdir -p "$WORK/bin"
cat > "$WORK/bin/sbatch" << EOF
#!/bin/sh
echo "\$*" >> "$WORK/sbatch.calls"
echo "4242;test"
EOF
cat > "$WORK/bin/squeue" << 'EOF'
#!/bin/sh
case "$*" in *%L*) echo "0:30" ;; esac
EOF
chmod +x "$WORK/bin/sbatch" "$WORK/bin/squeue"
f="$WORK/fake-slurm"
make_fake "$f"
PATH="$WORK/bin:$PATH" expect_status 0 "$chain" slurm "$f" --tumbler "$fake" --margin 5 --revs 1 -- --time=1 -p debug
job="$f/slurm/job.sh"
contains "$job" '^#SBATCH --signal=B:USR1@5$' "job.sh"
contains "$job" '^#SBATCH --time=1$' "job.sh"
contains "$job" '^#SBATCH -p debug$' "job.sh"
contains "$job" '^#SBATCH --job-name=tumbler-fake-slurm-' "job.sh"
contains "$WORK/sbatch.calls" "--parsable $job" "the first submission"
expect_status 1 "$chain" slurm "$f" --tumbler "$fake" --job-name=x
# a link: --max-wall from the 30 s left less the margin, then the next link
plan "$f" ok
SLURM_JOB_ID=4241 PATH="$WORK/bin:$PATH" expect_status 0 sh "$job"
contains "$f/fake.calls" "--to-rev 1 --max-wall 25" "the job's step"
ok; [ "$(lines "$WORK/sbatch.calls")" = 2 ] || fail "no next link: $(cat "$WORK/sbatch.calls")"
contains "$WORK/sbatch.calls" "--dependency=singleton $job" "the next link"
# USR1 (Slurm's warning before the time limit) stops the engine, and the chain goes on
plan "$f" wait
rm -f "$f/fake.pid"
SLURM_JOB_ID=4242 PATH="$WORK/bin:$PATH" sh "$job" > "$WORK/job.out" 2>&1 &
pid=$!
n=0
until [ -f "$f/fake.pid" ] || [ $n -ge 100 ]; do sleep 0.05; n=$((n + 1)); done
kill -USR1 $pid
set +e; wait $pid; st=$?; set -e
ok; [ $st = 0 ] || fail "USR1 job: exit $st: $(cat "$WORK/job.out")"
ok; [ "$(last_field "$f" outcome)" = stopped ] || fail "USR1 job: logged as $(last_field "$f" outcome)"
ok; [ "$(lines "$WORK/sbatch.calls")" = 3 ] || fail "USR1 job: no next link: $(cat "$WORK/job.out")"
# TERM (scancel) stops the engine too, and ends the chain
plan "$f" wait
rm -f "$f/fake.pid"
SLURM_JOB_ID=4243 PATH="$WORK/bin:$PATH" sh "$job" > "$WORK/job.out" 2>&1 &
pid=$!
n=0
until [ -f "$f/fake.pid" ] || [ $n -ge 100 ]; do sleep 0.05; n=$((n + 1)); done
kill -TERM $pid
set +e; wait $pid; st=$?; set -e
ok; [ "$(last_field "$f" outcome)" = stopped ] || fail "TERM job: logged as $(last_field "$f" outcome)"
ok; [ "$(lines "$WORK/sbatch.calls")" = 3 ] || fail "TERM job: submitted a next link"
contains "$WORK/job.out" "chain stops" "TERM job"
# at the target the chain ends
plan "$f" ok ok
SLURM_JOB_ID=4244 PATH="$WORK/bin:$PATH" expect_status 0 sh "$job"
SLURM_JOB_ID=4245 PATH="$WORK/bin:$PATH" expect_status 0 sh "$job"
ok; [ "$(cat "$f/fake.done")" = 3 ] || fail "slurm: not at target: $(cat "$f/fake.done")"
contains "$WORK/out" "chain is complete" "the last link"
ok; [ "$(lines "$WORK/sbatch.calls")" = 4 ] || fail "a link after the target: $(cat "$WORK/sbatch.calls")"
# an ensemble: a job array over the members that are not done
make_fake "$WORK/fens/a"; make_fake "$WORK/fens/b"; make_fake "$WORK/fens/c"
echo 3 > "$WORK/fens/b/fake.done"
PATH="$WORK/bin:$PATH" expect_status 0 "$chain" slurm "$WORK/fens" --tumbler "$fake" --revs 1
contains "$WORK/sbatch.calls" "--parsable --array=0,2 $WORK/fens/slurm/job.sh" "the ensemble's array"
plan "$WORK/fens/c" ok
SLURM_JOB_ID=4250 SLURM_ARRAY_TASK_ID=2 PATH="$WORK/bin:$PATH" expect_status 0 sh "$WORK/fens/slurm/job.sh"
ok; [ "$(cat "$WORK/fens/c/fake.done")" = 1 ] || fail "array task 2 did not advance member c"
contains "$WORK/sbatch.calls" "--array=2 --job-name=tumbler-fens-[0-9]*-2 $WORK/fens/slurm/job.sh" "a member's next link"

finish test_chain_faults

# A chain of many `tumbler-chain step --revs 1` calls, with kill -9 at random
# instants of the chain script, of the engine, or of both, before, during and
# after the engine's run, half of it under the lease (TUMBLER_CHAIN_LOCK=lease,
# 1 s heartbeat), ends bit-identical to one uninterrupted `tumbler advance
# --to-rev TARGET` (the state hash) and, file for file, to a run advanced
# without kills in the same one-revolution invocations (RUNDIR/output: the
# engine cuts its output segments at invocation boundaries); the log stays
# whole lines and status valid JSON. Killed engines are transient failures
# (retried at once here: TUMBLER_CHAIN_BACKOFF=0); an engine orphaned by a
# killed chain keeps the run busy until it ends.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
target=40
# omega sets how long one call's engine runs (a revolution of 2 pi / omega):
# long enough that most of the plan's kills (0.02 to 1.2 s in) land while
# it runs. At omega = 2 and 30 revolutions they did until the engine
# became twice as fast (25 December): then only 7 engine kills landed in
# 39 calls (at least 10 of each kind are asked for below).
sed -e 's/^omega = .*/omega = 1.0/' -e "s/^revolutions = .*/revolutions = $target/" \
    "$SRC/runs/demo.scene" > "$WORK/small.scene"
"$TUMBLER" init "$WORK/small.scene" "$WORK/ref" > /dev/null
cp -r "$WORK/ref" "$WORK/run"
cp -r "$WORK/ref" "$WORK/chunks"
run="$WORK/run"
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-rev $target --threads 1
want=$(state_hash "$WORK/ref")
k=0
while [ $k -lt $target ]; do
    k=$((k + 1))
    "$TUMBLER" advance "$WORK/chunks" --to-rev $k --threads 1 > /dev/null
done
ok; [ "$(state_hash "$WORK/chunks")" = "$want" ] || fail "one-revolution invocations differ from one advance"

export TUMBLER_CHAIN_BACKOFF=0 TUMBLER_CHAIN_LEASE_INTERVAL=1 TUMBLER_CHAIN_LEASE_TIMEOUT=3
revs_done() { "$TUMBLER" info "$run" 2> /dev/null | sed -n 's/^revolutions: \([0-9]*\) of .*/\1/p'; }
advance_of() { ps -o pid=,args= --ppid "$1" 2> /dev/null | awk '$3 == "advance" { print $1 }'; }

# kill plan from a fixed seed, so that a failure can be replayed: a victim
# (chain, engine, both, none) and a delay per call: for the chain, after the
# call starts; for the engine, after its `tumbler advance` appears
awk 'BEGIN { srand(20261215); split("chain chain engine engine both none", v, " ")
             for (i = 0; i < 400; i++) printf "%.2f %s\n", 0.02 + 1.2 * rand(), v[1 + int(6 * rand())] }' \
    > "$WORK/plan"
kills_chain=0 kills_engine=0 calls=0 finished=0 start=$(date +%s)
while read -r delay victim; do
    calls=$((calls + 1))
    mode=flock
    [ $((calls % 2)) = 0 ] || mode=lease
    TUMBLER_CHAIN_LOCK=$mode "$chain" step "$run" --revs 1 --threads 1 > "$WORK/last.out" 2>&1 &
    pid=$!
    case $victim in
    engine | both)
        n=0 e=''
        while [ -z "$e" ] && [ $n -lt 200 ] && kill -0 $pid 2> /dev/null; do
            sleep 0.02; n=$((n + 1)); e=$(advance_of $pid)
        done
        sleep "$(echo "$delay" | awk '{ print $1 / 3 }')"
        if [ -n "$e" ] && kill -KILL "$e" 2> /dev/null; then kills_engine=$((kills_engine + 1)); fi ;;
    *) sleep "$delay" ;;
    esac
    case $victim in
    chain | both) if kill -KILL $pid 2> /dev/null; then kills_chain=$((kills_chain + 1)); fi ;;
    esac
    set +e; wait $pid 2> /dev/null; st=$?; set -e
    case $st in
    0 | 3 | 75 | 137) ;;
    *) fail "call $calls ($mode, $victim after $delay s) exited $st: $(cat "$WORK/last.out")"; break ;;
    esac
    if [ "$(revs_done)" = $target ]; then finished=1; break; fi
    [ $(($(date +%s) - start)) -lt 400 ] || break
done < "$WORK/plan"
echo "campaign: $calls calls, $kills_chain chains and $kills_engine engines killed"
ok; [ $finished = 1 ] || fail "the run did not reach its target in $calls calls"
ok; if [ $kills_chain -lt 10 ] || [ $kills_engine -lt 10 ]; then fail "too few kills landed: $kills_chain chains, $kills_engine engines"; fi

# an engine orphaned by the last kill may still hold the run: wait for it
# (under the lease, so that a lease left by a killed call is broken)
n=0
until [ $n -ge 100 ]; do
    st=0; TUMBLER_CHAIN_LOCK=lease "$chain" step "$run" --threads 1 > "$WORK/last.out" 2>&1 || st=$?
    [ $st = 75 ] || break
    sleep 0.2; n=$((n + 1))
done
ok; grep -q "nothing to do" "$WORK/last.out" || fail "the final call: exit $st: $(cat "$WORK/last.out")"
ok; [ "$(state_hash "$run")" = "$want" ] || fail "after the kills the state differs from the uninterrupted run"
if [ -d "$WORK/chunks/output" ]; then
    names() { (cd "$1" && echo *); }
    ok; [ "$(names "$WORK/chunks/output")" = "$(names "$run/output")" ] ||
        fail "output files differ: $(names "$run/output") instead of $(names "$WORK/chunks/output")"
    for f in "$WORK/chunks/output"/*; do
        ok; cmp -s "$f" "$run/output/$(basename "$f")" || fail "output file $(basename "$f") differs"
    done
    echo "output: $(names "$run/output" | wc -w) files, identical to the kill-free run's"
fi
bad=$(grep -Evc '^[0-9-]{10}T[0-9:]{8}Z ([0-9-]{10}T[0-9:]{8}Z|-) outcome=[a-z-]+ status=[-0-9]+ engine=[-0-9]+ revs=[^ ]+ pss=[^ ]+ residual=[^ ]+ du=[-0-9]+ host=[^ ]+ pid=[-0-9]+$' "$run/chain.log") || :
ok; [ "$bad" = 0 ] || fail "$bad malformed lines in chain.log"
echo "chain.log: $(wc -l < "$run/chain.log") lines, $(grep -c outcome=interrupted "$run/chain.log") of killed invocations"
"$chain" status "$run" --json > "$WORK/status.json"
ok; /usr/bin/python3 -m json.tool "$WORK/status.json" > /dev/null || fail "status --json: $(cat "$WORK/status.json")"
ok; if [ -e "$run/chain.lease" ] || [ -e "$run/chain.running" ]; then fail "a lease or chain.running is left"; fi
finish heavy_chain_kills

# Ten concurrent `tumbler-chain step --revs 1` calls on one run, in two waves
# (flock, then the lease of NFS/Lustre): one advances at a time and the others
# are busy (75); nothing is corrupted (tumbler info works and the state hash
# equals that of a run advanced without contention to the same revolution);
# the log gets exactly ten new lines a wave, each one whole.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
sed -e 's/^omega = .*/omega = 2.0/' -e 's/^revolutions = .*/revolutions = 20/' \
    "$SRC/runs/demo.scene" > "$WORK/small.scene"
run="$WORK/run"
"$TUMBLER" init "$WORK/small.scene" "$run" > /dev/null
touch "$run/chain.log"

# wave MODE: ten calls at once, with TUMBLER_CHAIN_LOCK=MODE
wave() {
    before=$(wc -l < "$run/chain.log")
    pids=''
    for i in 1 2 3 4 5 6 7 8 9 10; do
        TUMBLER_CHAIN_LOCK=$1 "$chain" step "$run" --revs 1 --threads 1 > "$WORK/$1.$i.out" 2>&1 &
        pids="$pids $!"
    done
    advanced=0 busy=0
    for pid in $pids; do
        set +e; wait "$pid"; st=$?; set -e
        case $st in
        0) advanced=$((advanced + 1)) ;;
        75) busy=$((busy + 1)) ;;
        *) fail "$1: a call exited $st" ;;
        esac
    done
    ok; [ $advanced -ge 1 ] || fail "$1: no call advanced"
    ok; [ $((advanced + busy)) = 10 ] || fail "$1: $advanced advanced, $busy busy"
    tail -n +$((before + 1)) "$run/chain.log" > "$WORK/$1.log"
    ok; [ "$(wc -l < "$WORK/$1.log")" = 10 ] || fail "$1: $(wc -l < "$WORK/$1.log") new log lines, expected 10"
    ok; [ "$(grep -c ' outcome=ok ' "$WORK/$1.log")" = $advanced ] || fail "$1: log and exit statuses disagree"
    ok; [ "$(grep -c ' outcome=busy status=75 ' "$WORK/$1.log")" = $busy ] || fail "$1: busy calls not logged as busy"
    bad=$(grep -Evc '^[0-9-]{10}T[0-9:]{8}Z [0-9-]{10}T[0-9:]{8}Z outcome=[a-z-]+ status=[0-9]+ engine=[-0-9]+ revs=[-0-9.>]+ pss=[^ ]+ residual=[^ ]+ du=[-0-9]+ host=[^ ]+ pid=[0-9]+$' "$WORK/$1.log") || :
    ok; [ "$bad" = 0 ] || fail "$1: $bad malformed log lines: $(cat "$WORK/$1.log")"
    # one at a time: each advance starts where the one before ended
    sed -n 's/.* outcome=ok .* revs=\([0-9.]*\)->\([0-9.]*\) .*/\1 \2/p' "$WORK/$1.log" | sort -n > "$WORK/$1.revs"
    ok; awk 'NR > 1 && $1 != prev { exit 1 } { prev = $2 } $2 - $1 < 0.9 || $2 - $1 > 1.1 { exit 1 }' "$WORK/$1.revs" ||
        fail "$1: overlapping advances: $(cat "$WORK/$1.revs")"
    ok; "$TUMBLER" info "$run" > /dev/null 2>&1 || fail "$1: the run is unreadable"
    echo "$1: $advanced advanced, $busy busy"
}

wave flock
wave lease
ok; if [ -e "$run/chain.lease" ] || [ -e "$run/chain.running" ]; then fail "a lease or chain.running is left"; fi
done_revs=$("$TUMBLER" info "$run" | sed -n 's/^revolutions: \([0-9]*\) of.*/\1/p')
"$TUMBLER" init "$WORK/small.scene" "$WORK/ref" > /dev/null
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-rev "$done_revs" --threads 1
ok; [ "$(state_hash "$run")" = "$(state_hash "$WORK/ref")" ] || fail "after contention the state differs from an uncontended run to revolution $done_revs"
"$chain" status "$run" --json > "$WORK/status.json"
ok; /usr/bin/python3 -m json.tool "$WORK/status.json" > /dev/null || fail "status --json: $(cat "$WORK/status.json")"
finish test_chain_concurrent

# Bit-identity: the state after a given step is the same for 1 or 2 threads
# and for one invocation or a chain of them, compared 1500 steps after the
# split (which falls inside the settling growth, the hardest case).
. "$SRC/tests/lib.sh"

"$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/one" > /dev/null
cp -r "$WORK/one" "$WORK/two"
cp -r "$WORK/one" "$WORK/chain"

expect_status 0 "$TUMBLER" advance "$WORK/one" --to-step 2200 --threads 1
grep -q "threads 1," "$WORK/out" || fail "one thread expected: $(tail -1 "$WORK/out")"
expect_status 0 "$TUMBLER" advance "$WORK/two" --to-step 2200 --threads 2
grep -q "threads 2," "$WORK/out" || fail "two threads did not really run: $(tail -1 "$WORK/out")"
expect_status 0 "$TUMBLER" advance "$WORK/chain" --to-step 300 --threads 2
expect_status 0 "$TUMBLER" advance "$WORK/chain" --steps 400 --threads 1
expect_status 0 "$TUMBLER" advance "$WORK/chain" --to-step 2200 --threads 2

h1=$(state_hash "$WORK/one"); h2=$(state_hash "$WORK/two"); h3=$(state_hash "$WORK/chain")
ok; [ -n "$h1" ] || fail "no state hash"
ok; [ "$h1" = "$h2" ] || fail "1 vs 2 threads: $h1 != $h2"
ok; [ "$h1" = "$h3" ] || fail "one invocation vs a chain: $h1 != $h3"
# and the hash really depends on the state
expect_status 0 "$TUMBLER" advance "$WORK/one" --steps 1
ok; [ "$(state_hash "$WORK/one")" != "$h1" ] || fail "the hash did not change with the state"
finish test_determinism

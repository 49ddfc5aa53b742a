# Bit-identity: the state after a given step is the same for 1, 2 or 3 threads
# and for one invocation or a chain of them, compared 1500 steps after the
# split (which falls inside the settling growth, the hardest case); and
# when the thread governor (engine/threads.h) changes the count between
# steps, here forced to try every few microseconds of stepping.
. "$SRC/tests/lib.sh"

"$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/one" > /dev/null
cp -r "$WORK/one" "$WORK/two"
cp -r "$WORK/one" "$WORK/chain"
cp -r "$WORK/one" "$WORK/switching"
cp -r "$WORK/one" "$WORK/fixed"
cp -r "$WORK/one" "$WORK/three"

expect_status 0 "$TUMBLER" advance "$WORK/one" --to-step 2200 --threads 1
grep -q "threads 1," "$WORK/out" || fail "one thread expected: $(tail -1 "$WORK/out")"
expect_status 0 "$TUMBLER" advance "$WORK/two" --to-step 2200 --threads 2
grep -q "threads 2," "$WORK/out" || fail "two threads did not really run: $(tail -1 "$WORK/out")"
expect_status 0 "$TUMBLER" advance "$WORK/chain" --to-step 300 --threads 2
expect_status 0 "$TUMBLER" advance "$WORK/chain" --steps 400 --threads 1
expect_status 0 "$TUMBLER" advance "$WORK/chain" --to-step 2200 --threads 2
export TUMBLER_THREAD_WINDOW=0.000001
expect_status 0 "$TUMBLER" advance "$WORK/switching" --to-step 2200 --threads 2
grep -q "threads 2," "$WORK/out" || fail "the switching run never ran two threads: $(tail -1 "$WORK/out")"
# with a window of a microsecond every step ends one: the first try (one
# thread) comes after the first step, which ran on two ("threads 2" above);
# how the tries go after that depends on the timings, not on the bits
share=$(sed -n 's/.*fewer threads on \([0-9.]*\)% of the steps.*/\1/p' "$WORK/out")
ok; [ -n "$share" ] && awk -v x="$share" 'BEGIN {exit !(x > 0)}' ||
    fail "the governor did not switch between 1 and 2 threads: $(tail -1 "$WORK/out")"
expect_status 0 "$TUMBLER" advance "$WORK/fixed" --to-step 2200 --threads 2 --fixed-threads
ok; ! grep -q "fewer threads" "$WORK/out" || fail "--fixed-threads ran fewer threads: $(tail -1 "$WORK/out")"
unset TUMBLER_THREAD_WINDOW
# three threads (more than this machine's two cores, so shares of uneven
# length: the gather index's per-thread scatter, the list build's shares)
expect_status 0 "$TUMBLER" advance "$WORK/three" --to-step 2200 --threads 3 --fixed-threads
grep -q "threads 3," "$WORK/out" || fail "three threads did not run: $(tail -1 "$WORK/out")"

h1=$(state_hash "$WORK/one"); h2=$(state_hash "$WORK/two"); h3=$(state_hash "$WORK/chain")
h4=$(state_hash "$WORK/switching"); h5=$(state_hash "$WORK/fixed")
ok; [ -n "$h1" ] || fail "no state hash"
ok; [ "$h1" = "$h2" ] || fail "1 vs 2 threads: $h1 != $h2"
ok; [ "$h1" = "$h3" ] || fail "one invocation vs a chain: $h1 != $h3"
ok; [ "$h1" = "$h4" ] || fail "1 thread vs the governor switching 1 <-> 2: $h1 != $h4"
ok; [ "$h1" = "$h5" ] || fail "1 thread vs --fixed-threads 2: $h1 != $h5"
ok; [ "$h1" = "$(state_hash "$WORK/three")" ] || fail "1 vs 3 threads: $h1 != $(state_hash "$WORK/three")"
# ids shuffled in space: the demo's settled state as a CSV in a random row
# order (ids are the file order), so that about half the pairs join two
# threads' shares (their results added through their slots after the
# force pass's barrier) instead of the few per cent of a lattice fill,
# whose ids follow the drum's axis
expect_status 0 "$TUMBLER" export "$WORK/one" --csv "$WORK/settled.csv"
grep -v '^#' "$WORK/settled.csv" | sed 1d | awk 'BEGIN { srand(7) } { print rand() "\t" $0 }' |
    sort -k1,1 | cut -f2- > "$WORK/shuffled.csv"
sed '/^\[fill\]/,/^\[run\]/{/^\[run\]/!d}' "$SRC/runs/demo.scene" > "$WORK/shuffled.scene"
printf '[fill]\nparticles = %s\nseed = 1\n' "$WORK/shuffled.csv" >> "$WORK/shuffled.scene"
expect_status 0 "$TUMBLER" init "$WORK/shuffled.scene" "$WORK/shuf1"
cp -r "$WORK/shuf1" "$WORK/shuf2"; cp -r "$WORK/shuf1" "$WORK/shuf3"
# the energy balance's dissipation and wall work and the largest overlap
# (diagnostics, not in the state hash) must agree to the bit as well
diagnostics() {
    grep -o '"\(dissipated\|wall_work\|max_overlap\)": *[^,}]*' "$1" | tr -d ' '
}
for t in 1 2 3; do
    expect_status 0 "$TUMBLER" advance "$WORK/shuf$t" --steps 800 --threads $t --fixed-threads --json
    grep -q "\"threads\": *$t," "$WORK/out" || fail "shuffled ids: $t threads did not run: $(tail -c 300 "$WORK/out")"
    diagnostics "$WORK/out" > "$WORK/shuf$t.diag"
done
hs=$(state_hash "$WORK/shuf1")
ok; [ -n "$hs" ] && [ "$hs" = "$(state_hash "$WORK/shuf2")" ] || fail "shuffled ids, 1 vs 2 threads"
ok; [ "$hs" = "$(state_hash "$WORK/shuf3")" ] || fail "shuffled ids, 1 vs 3 threads"
ok; [ "$(wc -l < "$WORK/shuf1.diag")" = 3 ] || fail "shuffled ids: diagnostics not found: $(cat "$WORK/shuf1.diag")"
for t in 2 3; do
    ok; cmp -s "$WORK/shuf1.diag" "$WORK/shuf$t.diag" ||
        fail "shuffled ids, 1 vs $t threads: $(cat "$WORK/shuf1.diag") against $(cat "$WORK/shuf$t.diag")"
done
# and the hash really depends on the state
expect_status 0 "$TUMBLER" advance "$WORK/one" --steps 1
ok; [ "$(state_hash "$WORK/one")" != "$h1" ] || fail "the hash did not change with the state"
finish test_determinism

# A numerical blow-up (here: a time step far beyond the stability bound,
# which init accepts only with --force)
# stops the engine with status 4 and a message naming the step, the particle
# and the quantity; the bad state is never written, the last good
# checkpoint stays the newest.
. "$SRC/tests/lib.sh"

sed 's/^dt = auto/dt = 0.2/' "$SRC/runs/demo.scene" > "$WORK/unstable.scene"
grep -q "^dt = 0.2" "$WORK/unstable.scene" || fail "could not make the unstable scene"
# init refuses a dt beyond the stability bound, naming the key and the bound
expect_status 2 "$TUMBLER" init "$WORK/unstable.scene" "$WORK/run"
grep -q "\[run\] dt = 0.2 is beyond the Verlet stability bound 0\.0[0-9]* of one contact" "$WORK/err" ||
    fail "no key or bound in the refusal: $(cat "$WORK/err")"
ok; [ ! -e "$WORK/run" ] || fail "a refused init wrote $WORK/run"
# --force runs it anyway, with a warning
expect_status 0 "$TUMBLER" init --force "$WORK/unstable.scene" "$WORK/run"
grep -q "warning: .*beyond the stability bound" "$WORK/err" || fail "no warning: $(cat "$WORK/err")"
before=$(state_hash "$WORK/run")
ls "$WORK/run/checkpoints" > "$WORK/before.list"

expect_status 4 "$TUMBLER" advance "$WORK/run" --steps 2000
grep -q "blow-up at step [0-9]" "$WORK/err" || fail "no step in the message: $(cat "$WORK/err")"
grep -q "particle id [0-9]" "$WORK/err" || fail "no particle in the message: $(cat "$WORK/err")"
grep -Eq "overlap|non-finite|outside the drum" "$WORK/err" || fail "no quantity in the message: $(cat "$WORK/err")"
ls "$WORK/run/checkpoints" > "$WORK/after.list"
ok; cmp -s "$WORK/before.list" "$WORK/after.list" || fail "checkpoints changed: $(cat "$WORK/after.list")"
ok; [ "$(state_hash "$WORK/run")" = "$before" ] || fail "the run's newest state changed"
finish test_blowup

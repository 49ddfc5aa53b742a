# SIGTERM, SIGINT, SIGUSR1 and --max-wall: the current step is finished and
# checkpointed, the exit status is 5, and re-issuing the same absolute
# request ends bit-identical to an uninterrupted run.
. "$SRC/tests/lib.sh"

target=6000
"$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/ref" > /dev/null
for sig in TERM INT USR1 WALL WALLREF; do cp -r "$WORK/ref" "$WORK/$sig"; done
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-step $target
want=$(state_hash "$WORK/ref")

for sig in TERM INT USR1; do
    run="$WORK/$sig"
    "$TUMBLER" advance "$run" --to-step $target > "$WORK/$sig.out" 2>&1 &
    pid=$!
    sleep 0.4
    kill -s "$sig" $pid
    set +e; wait $pid; status=$?; set -e
    ok; [ "$status" = 5 ] || fail "SIG$sig: exit $status, expected 5: $(cat "$WORK/$sig.out")"
    step=$("$TUMBLER" info "$run" | sed -n 's/^step: //p')
    ok; [ "$step" -gt 0 ] && [ "$step" -lt $target ] || fail "SIG$sig: stopped at step $step"
    grep -q "stopped early" "$WORK/$sig.out" || fail "SIG$sig: no 'stopped early' line"
    expect_status 0 "$TUMBLER" advance "$run" --to-step $target
    ok; [ "$(state_hash "$run")" = "$want" ] || fail "SIG$sig: resumed run differs from the uninterrupted one"
done

# --max-wall 2.5: stops within the limit, well before the 400000 steps;
# the comparison goes 500 steps past wherever it stopped (how far 2.5 s
# reach depends on the machine and the engine's speed), against an
# uninterrupted run to the same step
start=$(date +%s)
expect_status 5 "$TUMBLER" advance "$WORK/WALL" --to-step 400000 --max-wall 2.5
elapsed=$(( $(date +%s) - start ))
ok; [ $elapsed -le 4 ] || fail "--max-wall 2.5 took $elapsed s"
step=$("$TUMBLER" info "$WORK/WALL" | sed -n 's/^step: //p')
ok; [ "$step" -gt 0 ] && [ "$step" -lt 400000 ] || fail "--max-wall: stopped at step $step"
wall_to=$((step + 500))
expect_status 0 "$TUMBLER" advance "$WORK/WALLREF" --to-step $wall_to
expect_status 0 "$TUMBLER" advance "$WORK/WALL" --to-step $wall_to
ok; [ "$(state_hash "$WORK/WALL")" = "$(state_hash "$WORK/WALLREF")" ] || fail "--max-wall: resumed run differs"

# --checkpoint-every: intermediate checkpoints change nothing either
cp -r "$WORK/ref" "$WORK/every" 2>/dev/null || true
rm -rf "$WORK/every"; "$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/every" > /dev/null
expect_status 0 "$TUMBLER" advance "$WORK/every" --to-step $target --checkpoint-every 0.2
grep -q "(intermediate)" "$WORK/out" || fail "no intermediate checkpoint written"
ok; [ "$(state_hash "$WORK/every")" = "$want" ] || fail "--checkpoint-every changed the run"
finish test_early_stop

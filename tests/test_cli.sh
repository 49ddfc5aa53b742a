# The command line: help, exit statuses, refusals that write nothing, the
# busy lock, and the revolution arithmetic of --to-rev / --revs.
. "$SRC/tests/lib.sh"

for c in "" init advance info export; do
    expect_status 0 "$TUMBLER" $c --help
    grep -q usage "$WORK/out" || fail "$c --help prints no usage"
done
expect_status 1 "$TUMBLER"
expect_status 1 "$TUMBLER" frobnicate

# a malformed scene is refused before anything is written
printf '[drum]\nlength = 10\ndiameter = -3\n' > "$WORK/bad.scene"
expect_status 2 "$TUMBLER" init "$WORK/bad.scene" "$WORK/never"
[ ! -e "$WORK/never" ] || fail "a refused scene created its run folder"
grep -q "bad.scene" "$WORK/err" || fail "the message does not name the file: $(cat "$WORK/err")"

run="$WORK/run"
expect_status 0 "$TUMBLER" init "$SRC/runs/demo.scene" "$run"
grep -q "^N: " "$WORK/out" || fail "init does not report N per species"
[ -f "$run/scene.ini" ] && [ -f "$run/checkpoints/ckpt-000000000000.h5" ] || fail "init wrote no scene copy or checkpoint"
cmp -s "$SRC/runs/demo.scene" "$run/scene.ini" || fail "scene.ini is not a copy of the scene"
# an existing non-empty folder is refused and left alone
expect_status 2 "$TUMBLER" init "$SRC/runs/demo.scene" "$run"
[ -f "$run/checkpoints/ckpt-000000000000.h5" ] || fail "a refused init touched the run"

expect_status 1 "$TUMBLER" advance "$run"
expect_status 1 "$TUMBLER" advance "$run" --steps -4
expect_status 1 "$TUMBLER" advance "$run" --steps 3 --to-rev 1

# the closing line reports cost and quality
expect_status 0 "$TUMBLER" advance "$run" --steps 40
grep -q "particle-steps/s" "$WORK/out" && grep -q "max overlap" "$WORK/out" \
    && grep -q "energy residual" "$WORK/out" || fail "no closing line: $(cat "$WORK/out")"

# a second advance while one holds the run exits at once as busy (75)
if command -v flock > /dev/null; then
    flock "$run/lock" sleep 3 &
    sleep 1
    expect_status 75 "$TUMBLER" advance "$run" --steps 10
    grep -q busy "$WORK/err" || fail "busy message missing"
    wait
fi

# --to-rev K ends at ceil(K T / dt); --revs N counts from completed revolutions
period_steps=$("$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/rev" | sed -n 's/.*time units = \([0-9]*\) steps.*/\1/p')
expect_status 0 "$TUMBLER" advance "$WORK/rev" --to-step 5000
expect_status 0 "$TUMBLER" advance "$WORK/rev" --revs 1
step=$("$TUMBLER" info "$WORK/rev" | sed -n 's/^step: //p')
[ "$step" = "$period_steps" ] || fail "--revs 1 from step 5000 ended at $step, not $period_steps"
"$TUMBLER" info "$WORK/rev" | grep -q "^revolutions: 1 of" || fail "info does not count the revolution"
expect_status 0 "$TUMBLER" advance "$WORK/rev" --to-rev 1
grep -q "nothing to do" "$WORK/out" || fail "re-issuing --to-rev 1 must be a no-op"

finish test_cli

# Kill -9 at any instant: a run advanced by re-issuing the same absolute
# request after every kill, with kills at random times (mid-step, mid-sample,
# mid-write) and kills injected at each write stage, ends bit-identical
# (state hash, and every output segment) to one that was never interrupted.
. "$SRC/tests/lib.sh"

# the demo drum sampling every revolution (profiles, frames, scalars), two
# revolutions (30044 steps)
target=30044
sed '/^\[output\]/,$d' "$SRC/runs/demo.scene" > "$WORK/demo.scene"   # its own [output] below
printf '\n[output]\nprofile_every = 1\nframe_every = 1\nframe_velocities = yes\n' >> "$WORK/demo.scene"
"$TUMBLER" init "$WORK/demo.scene" "$WORK/ref" > /dev/null
cp -r "$WORK/ref" "$WORK/random"
cp -r "$WORK/ref" "$WORK/init"
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-step $target --checkpoint-every 0.4
want=$(state_hash "$WORK/ref")

same_output() {  # the same whole-run series (the segment split follows the checkpoints)
    /usr/bin/python3 "$SRC/tests/compare_output.py" "$WORK/ref" "$1"
}

# random kills: delays from a fixed seed, so a failure can be replayed
delays=$(awk 'BEGIN { srand(20261214); for (i = 0; i < 400; i++) printf "%.2f ", 0.05 + 1.2 * rand() }')
kills=0
done_ok=0
for d in $delays; do
    "$TUMBLER" advance "$WORK/random" --to-step $target --checkpoint-every 0.3 > "$WORK/last.out" 2>&1 &
    pid=$!
    sleep "$d"
    if kill -KILL $pid 2> /dev/null; then kills=$((kills + 1)); fi
    set +e; wait $pid; status=$?; set -e
    if [ "$status" = 0 ]; then done_ok=1; break; fi
    case "$status" in 137|75) ;; *) fail "advance after $kills kills exited $status: $(cat "$WORK/last.out")"; break ;; esac
done
ok; [ $done_ok = 1 ] || fail "the run never finished within the campaign"
ok; [ $kills -ge 10 ] || fail "only $kills kills landed"
ok; [ "$(state_hash "$WORK/random")" = "$want" ] || fail "after $kills random kills the state differs"
ok; same_output "$WORK/random" || fail "after $kills random kills the output differs"
echo "random campaign: $kills kills, then finished"

# a kill injected at every write stage, each on a fresh copy of the run:
# the kill must land (status 137), and the resumed run must end identical
for stage in checkpoint-write image-write checkpoint-rename checkpoint-dirsync segment-write \
             segment-rename segment-dirsync index-write index-rename; do
    run="$WORK/stage-$stage"
    cp -r "$WORK/init" "$run"
    set +e
    TUMBLER_FAULT=$stage "$TUMBLER" advance "$run" --to-step $target --checkpoint-every 0.5 \
        > "$WORK/stage.out" 2>&1
    status=$?
    set -e
    ok; [ "$status" = 137 ] || fail "$stage: the injected kill did not happen (exit $status)"
    expect_status 0 "$TUMBLER" advance "$run" --to-step $target
    ok; [ "$(state_hash "$run")" = "$want" ] || fail "after a kill at $stage the state differs"
    ok; same_output "$run" > /dev/null || fail "after a kill at $stage the output differs"
    rm -rf "$run"
done
finish heavy_kill_campaign

# Kill -9 at any instant: a run advanced by re-issuing the same absolute
# request after every kill, with kills at random times (mid-step, mid-sample,
# mid-write) and kills injected at each write stage, ends bit-identical
# (state hash, and every output segment) to one that was never interrupted.
. "$SRC/tests/lib.sh"

target=12000
"$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/ref" > /dev/null
cp -r "$WORK/ref" "$WORK/random"
cp -r "$WORK/ref" "$WORK/stages"
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-step $target --checkpoint-every 0.4
want=$(state_hash "$WORK/ref")

same_output() {  # same segment files, byte for byte, as the reference
    [ -d "$WORK/ref/output" ] || return 0
    for f in "$WORK/ref/output"/seg-*.h5; do
        cmp -s "$f" "$1/output/$(basename "$f")" || { echo "segment $(basename "$f") differs"; return 1; }
    done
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

# a kill injected at every write stage, each on its own advance
for stage in checkpoint-write checkpoint-rename checkpoint-dirsync segment-write segment-rename \
             segment-dirsync index-write index-rename; do
    set +e
    TUMBLER_FAULT=$stage "$TUMBLER" advance "$WORK/stages" --to-step $target --checkpoint-every 0.5 \
        > "$WORK/stage.out" 2>&1
    status=$?
    set -e
    case "$status" in 0|137) ;; *) fail "$stage: exited $status: $(cat "$WORK/stage.out")" ;; esac
    ok; "$TUMBLER" info "$WORK/stages" > /dev/null 2>&1 || fail "$stage: the run is unreadable after the kill"
done
expect_status 0 "$TUMBLER" advance "$WORK/stages" --to-step $target
ok; [ "$(state_hash "$WORK/stages")" = "$want" ] || fail "after stage kills the state differs"
ok; same_output "$WORK/stages" || fail "after stage kills the output differs"
finish heavy_kill_campaign

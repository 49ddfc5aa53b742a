# Kill -9 at any instant: a run advanced by re-issuing the same absolute
# request after every kill, with kills at random times (mid-step, mid-sample,
# mid-write) and kills injected at each write stage (every tb_fault_point,
# at its 1st, 2nd and 3rd passage), each followed by THE SAME command
# re-issued, ends bit-identical (state hash, and every output segment) to one
# that was never interrupted. So do a killed init and a killed
# --rebuild-output (the unpack path of runs/validation/run.sh), re-issued.
# Prints the totals: kills, resumes, divergences.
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

# random kills: delays from a fixed seed, so a failure can be replayed. How
# many land before the run is done depends on the machine's speed, so the
# campaign goes round again from the initial state (each round checked
# against the reference) until at least 20 have landed.
delays=$(awk 'BEGIN { srand(20261214); for (i = 0; i < 400; i++) printf "%.2f ", 0.05 + 1.2 * rand() }')
kills=0
rounds=0
random_resumes=0
set -- $delays
while [ $kills -lt 20 ] && [ $# -gt 0 ]; do
    rounds=$((rounds + 1))
    rm -rf "$WORK/random" && cp -r "$WORK/init" "$WORK/random"
    done_ok=0
    first=1
    while [ $# -gt 0 ]; do
        d=$1; shift
        [ $first = 1 ] || random_resumes=$((random_resumes + 1))   # re-issues of the request
        first=0
        "$TUMBLER" advance "$WORK/random" --to-step $target --checkpoint-every 0.3 > "$WORK/last.out" 2>&1 &
        pid=$!
        sleep "$d"
        if kill -KILL $pid 2> /dev/null; then kills=$((kills + 1)); fi
        set +e; wait $pid; status=$?; set -e
        if [ "$status" = 0 ]; then done_ok=1; break; fi
        case "$status" in 137|75) ;; *) fail "advance after $kills kills exited $status: $(cat "$WORK/last.out")"; break 2 ;; esac
    done
    ok; [ $done_ok = 1 ] || fail "round $rounds never finished within the campaign"
    ok; [ "$(state_hash "$WORK/random")" = "$want" ] || fail "after $kills random kills (round $rounds) the state differs"
    ok; same_output "$WORK/random" || fail "after $kills random kills (round $rounds) the output differs"
done
ok; [ $kills -ge 20 ] || fail "only $kills random kills landed"
echo "random campaign: $kills kills in $rounds rounds, each finished"

# ------------------------------------------------ kills at each write stage
# A short run that writes segments (profiles every 250 steps) so that every
# stage is passed a few times in one advance; its own reference.
short=2000
sed '/^\[output\]/,$d' "$SRC/runs/demo.scene" > "$WORK/short.scene"
printf '\n[output]\nprofile_every_steps = 250\nframe_every_steps = 1000\n' >> "$WORK/short.scene"
"$TUMBLER" init "$WORK/short.scene" "$WORK/short-init" > /dev/null
want_init=$(state_hash "$WORK/short-init")
cp -r "$WORK/short-init" "$WORK/short-ref"
expect_status 0 "$TUMBLER" advance "$WORK/short-ref" --to-step $short --checkpoint-every 0
want_short=$(state_hash "$WORK/short-ref")
same_short() { /usr/bin/python3 "$SRC/tests/compare_output.py" "$WORK/short-ref" "$1" > /dev/null; }

stage_kills=0
resumes=$random_resumes
divergences=0
ok; [ "$(state_hash "$WORK/random")" = "$want" ] || divergences=1
# kill_then_reissue NAME RUN FAULT CMD...: CMD with TUMBLER_FAULT=FAULT must
# die by the kill (137) when MUST is set, then CMD re-issued must succeed
must=1
kill_then_reissue() {
    _name=$1; _fault=$2; shift 2
    set +e
    TUMBLER_FAULT=$_fault "$@" > "$WORK/stage.out" 2>&1
    _st=$?
    set -e
    if [ "$_st" = 137 ]; then
        stage_kills=$((stage_kills + 1))
    elif [ "$must" = 1 ] || [ "$_st" != 0 ]; then
        fail "$_name ($_fault): the injected kill did not happen (exit $_st): $(tail -3 "$WORK/stage.out")"
    fi
    expect_status 0 "$@"
    resumes=$((resumes + 1))
}
check_same() {   # NAME RUN WANT
    ok
    if [ "$(state_hash "$2")" != "$3" ]; then
        divergences=$((divergences + 1))
        fail "$1: the resumed state differs"
    fi
}

for stage in checkpoint-write image-write checkpoint-readback checkpoint-rename checkpoint-dirsync \
             segment-write segment-rename segment-dirsync index-write index-rename index-dirsync; do
    for k in 1 2 3; do
        # the 2nd and 3rd passage exist for image-write only in one advance
        # (segment, checkpoint, index): elsewhere they come with intermediate
        # checkpoints, which --checkpoint-every 0 does not write
        [ $k = 1 ] || [ $stage = image-write ] || continue
        must=1
        run="$WORK/stage-$stage-$k"
        cp -r "$WORK/short-init" "$run"
        kill_then_reissue "$stage:$k" "$stage:$k" "$TUMBLER" advance "$run" --to-step $short --checkpoint-every 0
        check_same "$stage:$k" "$run" "$want_short"
        ok; same_short "$run" || { divergences=$((divergences + 1)); fail "$stage:$k: the output differs"; }
        rm -rf "$run"
    done
done

# several kills in a row at the same stage, the same command each time: a
# run advanced in steps of 500 to the same end, killed at every stage of
# every step's writes and re-issued
run="$WORK/stage-chain"
cp -r "$WORK/short-init" "$run"
for to in 500 1000 1500 2000; do
    for stage in segment-write image-write checkpoint-readback checkpoint-rename index-rename; do
        must=0
        kill_then_reissue "chain $to $stage" "$stage:1" "$TUMBLER" advance "$run" --to-step $to --checkpoint-every 0
    done
done
must=1
check_same "chain" "$run" "$want_short"
ok; same_short "$run" || { divergences=$((divergences + 1)); fail "chain: the output differs"; }

# a killed init, re-issued (the same command), then the run to its end
for stage in init-scene image-write checkpoint-write checkpoint-readback checkpoint-rename \
             checkpoint-dirsync init-rename; do
    run="$WORK/init-$stage"
    kill_then_reissue "init $stage" "$stage:1" "$TUMBLER" init "$WORK/short.scene" "$run"
    check_same "init $stage" "$run" "$want_init"
    expect_status 0 "$TUMBLER" advance "$run" --to-step $short --checkpoint-every 0
    check_same "init $stage, advanced" "$run" "$want_short"
    rm -rf "$run"
done

# a killed --rebuild-output on a run holding one checkpoint and no output
mkdir -p "$WORK/one/checkpoints"
cp "$WORK/short-init/scene.ini" "$WORK/one/"
cp -r "$WORK/short-init" "$WORK/mid"
"$TUMBLER" advance "$WORK/mid" --to-step 1000 --checkpoint-every 0 > /dev/null
cp "$WORK/mid/checkpoints/ckpt-000000001000.h5" "$WORK/one/checkpoints/"
cp -r "$WORK/one" "$WORK/one-ref"
expect_status 0 "$TUMBLER" advance "$WORK/one-ref" --to-step $short --checkpoint-every 0 --rebuild-output
want_rebuild=$(state_hash "$WORK/one-ref")
ok; [ "$want_rebuild" = "$want_short" ] || fail "--rebuild-output changed the state"
for stage in image-write segment-write segment-rename checkpoint-write checkpoint-readback \
             checkpoint-rename checkpoint-dirsync index-write index-rename; do
    for k in 1 2; do
        [ $k = 1 ] || [ $stage = image-write ] || continue
        must=1
        run="$WORK/rebuild-$stage-$k"
        cp -r "$WORK/one" "$run"
        kill_then_reissue "rebuild $stage:$k" "$stage:$k" "$TUMBLER" advance "$run" --to-step $short \
            --checkpoint-every 0 --rebuild-output
        check_same "rebuild $stage:$k" "$run" "$want_rebuild"
        rm -rf "$run"
    done
done

total=$((kills + stage_kills))
echo "kill campaign: $total kills ($kills random, $stage_kills at write stages), $resumes resumes, $divergences divergences"
ok; [ $stage_kills -ge 30 ] || fail "only $stage_kills injected kills landed"
ok; [ $total -ge 50 ] || fail "only $total kills in all"
finish heavy_kill_campaign

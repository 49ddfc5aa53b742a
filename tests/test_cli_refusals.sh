# Every refusal of every command through the real CLI: the exit status, a
# message naming the file or key, and the last good state intact (its state
# hash from `tumbler info` unchanged). Also the write path's own faults: a
# stale or planted temporary file, a renamed checkpoint, a checkpoint that
# does not read back, a killed init, a deleted lock file.
. "$SRC/tests/lib.sh"
scene="$SRC/runs/demo.scene"

# ------------------------------------------------------------------- init
expect_status 1 "$TUMBLER" init
expect_status 1 "$TUMBLER" init "$scene"
expect_status 3 "$TUMBLER" init "$WORK/no-such.scene" "$WORK/r0"
expect_err "no-such.scene"
[ ! -e "$WORK/r0" ] || fail "a refused init created its run folder"
printf '[drum]\nlength = 24\nbogus_key = 3\n' > "$WORK/badkey.scene"
expect_status 2 "$TUMBLER" init "$WORK/badkey.scene" "$WORK/r0"
expect_err "badkey.scene" "bogus_key"
sed 's/^dt = auto/dt = 0.5/' "$scene" > "$WORK/bigdt.scene"
expect_status 2 "$TUMBLER" init "$WORK/bigdt.scene" "$WORK/r0"
expect_err "bigdt.scene" "dt"
[ ! -e "$WORK/r0" ] && [ ! -e "$WORK/r0.init-tmp" ] || fail "a refused init left a folder"

# a killed init, re-issued, succeeds and gives the same run
expect_status 0 "$TUMBLER" init "$scene" "$WORK/ref"
h0=$(state_hash "$WORK/ref")
for point in init-scene image-write checkpoint-readback init-rename; do
    expect_status 137 env TUMBLER_FAULT=$point "$TUMBLER" init "$scene" "$WORK/k-$point"
    expect_status 0 "$TUMBLER" init "$scene" "$WORK/k-$point"
    ok; [ "$(state_hash "$WORK/k-$point")" = "$h0" ] || fail "init killed at $point, re-issued: wrong state"
    ok; [ ! -e "$WORK/k-$point.init-tmp" ] || fail "init killed at $point left its temporary folder"
done
# a planted symlink in place of the temporary folder is removed, not followed
mkdir -p "$WORK/outside"; echo keep > "$WORK/outside/file"
ln -s "$WORK/outside" "$WORK/sl.init-tmp"
expect_status 0 "$TUMBLER" init "$scene" "$WORK/sl"
ok; [ "$(cat "$WORK/outside/file")" = keep ] && [ "$(ls "$WORK/outside")" = file ] \
    || fail "init followed a planted symlink: $(ls "$WORK/outside")"
# an existing run is refused and left alone
expect_status 2 "$TUMBLER" init "$scene" "$WORK/ref"
expect_err "$WORK/ref" "not empty"
ok; [ "$(state_hash "$WORK/ref")" = "$h0" ] || fail "a refused init changed the run"

# ------------------------------------------------- advance, info, export
run="$WORK/run"
"$TUMBLER" init "$scene" "$run" > /dev/null
"$TUMBLER" advance "$run" --to-step 300 --checkpoint-every 0 > /dev/null
good=$(state_hash "$run")
# a run folder or file that is not there: status 3 (cannot read), as init
expect_status 3 "$TUMBLER" advance "$WORK/nowhere" --steps 10
expect_err "$WORK/nowhere"
expect_status 1 "$TUMBLER" advance "$run" --bogus
expect_status 1 "$TUMBLER" info
expect_status 1 "$TUMBLER" export "$run"
for cmd in info export; do
    args=""; [ $cmd = export ] && args="--csv $WORK/x.csv"
    expect_status 3 "$TUMBLER" $cmd "$WORK/nowhere" $args
    expect_err "$WORK/nowhere/scene.ini"
done
expect_status 3 "$TUMBLER" export "$run" --csv "$WORK/no/such/dir/x.csv"
expect_err "$WORK/no/such/dir/x.csv"

# each broken run: every command refuses (status, message), no crash;
# mending the damage gives back the same state
cp "$run/scene.ini" "$WORK/scene.keep"
cp -r "$run/checkpoints" "$WORK/ckpt.keep"
restore() {
    cp "$WORK/scene.keep" "$run/scene.ini"
    rm -rf "$run/checkpoints"; cp -r "$WORK/ckpt.keep" "$run/checkpoints"
    ok; [ "$(state_hash "$run")" = "$good" ] || fail "$1: the last good state changed"
}
refused_everywhere() {   # STATUS TEXT...: advance, info and export all refuse
    _st=$1; shift
    expect_status $_st "$TUMBLER" advance "$run" --steps 10
    expect_err "$@"
    expect_status $_st "$TUMBLER" info "$run"
    expect_err "$@"
    expect_status $_st "$TUMBLER" export "$run" --csv "$WORK/x.csv"
    expect_err "$@"
}
# a physics change (the documented refusal)
sed -i 's/^kn = 1000/kn = 1001/' "$run/scene.ini"
refused_everywhere 2 "scene's physics changed" "$run/scene.ini" "ckpt-000000000300.h5"
restore kn
# a broken scene.ini
echo "this is not ini" >> "$run/scene.ini"
refused_everywhere 2 "$run/scene.ini:"
restore scene
rm "$run/scene.ini"
refused_everywhere 3 "$run/scene.ini"
restore noscene
# a truncated only checkpoint
rm "$run/checkpoints/ckpt-000000000000.h5"
head -c 5000 "$WORK/ckpt.keep/ckpt-000000000300.h5" > "$run/checkpoints/ckpt-000000000300.h5"
refused_everywhere 2 "ckpt-000000000300.h5" "no usable checkpoint"
ok; [ "$(wc -c < "$run/checkpoints/ckpt-000000000300.h5")" = 5000 ] || fail "the refused checkpoint was touched"
restore truncated
# an empty checkpoints/
rm "$run/checkpoints/"*
refused_everywhere 2 "no checkpoint in $run/checkpoints"
restore empty
# no checkpoints/ at all
rm -r "$run/checkpoints"
refused_everywhere 2 "$run/checkpoints"
restore nodir

# ---------------------------------------- the write path's own faults
# a checkpoint copied under a later step's name is refused, not taken as
# the newest (which would make advance delete the newer output)
cp "$run/checkpoints/ckpt-000000000000.h5" "$run/checkpoints/ckpt-000000099999.h5"
expect_status 0 "$TUMBLER" info "$run"
expect_err "ckpt-000000099999.h5" "records step 0" "file name says step 99999"
grep -q "^step: 300$" "$WORK/out" || fail "info did not fall back to step 300: $(cat "$WORK/out")"
rm "$run/checkpoints/ckpt-000000099999.h5"

# a checkpoint that does not read back is an I/O error; nothing replaced
cp -r "$run" "$WORK/run-rb"
expect_status 3 env TUMBLER_FAULT=image-corrupt:1:corrupt "$TUMBLER" advance "$WORK/run-rb" --to-step 400 --checkpoint-every 0
expect_err "cannot write checkpoint" "ckpt-000000000400.h5" "does not read back"
ok; [ ! -e "$WORK/run-rb/checkpoints/ckpt-000000000400.h5" ] || fail "a checkpoint that did not read back was kept"
ok; diff -r "$WORK/run-rb/checkpoints" "$WORK/ckpt.keep" > /dev/null || fail "the old checkpoints changed"
ok; [ "$(state_hash "$WORK/run-rb")" = "$good" ] || fail "the last good state changed"

# the reference: 300 -> 400 uninterrupted
cp -r "$run" "$WORK/ref400"
"$TUMBLER" advance "$WORK/ref400" --to-step 400 --checkpoint-every 0 > /dev/null
h400=$(state_hash "$WORK/ref400")

# a checkpoint with a damaged object header (the shape the stale-file bug
# wrote: its first half twice) is refused, the older one used, and HDF5
# prints nothing at exit
ck400="$WORK/ref400/checkpoints/ckpt-000000000400.h5"
size=$(wc -c < "$ck400")
cp -r "$run" "$WORK/run-bad"
{ head -c $((size / 2)) "$ck400"; head -c $((size - size / 2)) "$ck400"; } \
    > "$WORK/run-bad/checkpoints/ckpt-000000000400.h5"
# (under the sanitizers: HDF5's own leak on that path, tests/lsan_hdf5.supp)
expect_status 0 env LSAN_OPTIONS="suppressions=$SRC/tests/lsan_hdf5.supp" "$TUMBLER" info "$WORK/run-bad"
expect_err "ckpt-000000000400.h5 refused"
expect_err "checksum"
ok; ! grep -q "infinite loop" "$WORK/err" || fail "HDF5 printed at exit: $(cat "$WORK/err")"
grep -q "^step: 300$" "$WORK/out" || fail "info did not fall back to step 300"

# planted symlinks where temporary files go are replaced, never followed
echo keep > "$WORK/victim"
ln -s "$WORK/victim" "$run/checkpoints/.ckpt-000000000400.h5.tmp"
ln -s "$WORK/victim" "$run/output/.run.h5.tmp"
ln -s "$WORK/victim" "$run/output/.seg-000000000301-000000000400.h5.tmp"
cp -r "$run" "$WORK/run-sl"
expect_status 0 "$TUMBLER" advance "$WORK/run-sl" --to-step 400 --checkpoint-every 0
ok; [ "$(cat "$WORK/victim")" = keep ] || fail "a write followed a planted symlink"
ok; [ "$(state_hash "$WORK/run-sl")" = "$h400" ] || fail "symlinks planted: wrong state"

# killed in the final checkpoint's temporary write, then the same command
# again: the same state as uninterrupted, and a checkpoint info accepts
rm -f "$run/checkpoints/.ckpt-000000000400.h5.tmp" "$run/output/.run.h5.tmp" \
      "$run/output/.seg-000000000301-000000000400.h5.tmp"
expect_status 137 env TUMBLER_FAULT=image-write:1 "$TUMBLER" advance "$run" --to-step 400 --checkpoint-every 0
ok; [ -e "$run/checkpoints/.ckpt-000000000400.h5.tmp" ] || fail "the kill did not leave a temporary checkpoint"
expect_status 0 "$TUMBLER" advance "$run" --to-step 400 --checkpoint-every 0
expect_status 0 "$TUMBLER" info "$run"
ok; ! grep -q refused "$WORK/err" || fail "the re-issued run's checkpoint is refused: $(cat "$WORK/err")"
ok; [ "$(sed -n 's/^state-hash: //p' "$WORK/out")" = "$h400" ] || fail "killed and re-issued: wrong state"

# killed --rebuild-output on a run with one checkpoint (the unpack path of
# runs/validation/run.sh), re-issued: the checkpoint is not lost
for sub in ref rb; do
    cp -r "$WORK/ckpt.keep" "$WORK/$sub-ck"
    mkdir -p "$WORK/$sub-one/checkpoints"
    cp "$WORK/scene.keep" "$WORK/$sub-one/scene.ini"
    cp "$WORK/ckpt.keep/ckpt-000000000300.h5" "$WORK/$sub-one/checkpoints/"
done
expect_status 0 "$TUMBLER" advance "$WORK/ref-one" --to-step 400 --checkpoint-every 0 --rebuild-output
hrb=$(state_hash "$WORK/ref-one")
# (the 1st image is the rebuilt run index, the 2nd its MDAnalysis view
# frames.h5md, the 3rd the checkpoint)
expect_status 137 env TUMBLER_FAULT=image-write:3 "$TUMBLER" advance "$WORK/rb-one" --to-step 400 --checkpoint-every 0 --rebuild-output
ok; [ -e "$WORK/rb-one/checkpoints/.ckpt-000000000400.h5.tmp" ] || fail "the kill did not land in the checkpoint's write"
expect_status 0 "$TUMBLER" advance "$WORK/rb-one" --to-step 400 --checkpoint-every 0 --rebuild-output
expect_status 0 "$TUMBLER" info "$WORK/rb-one"
ok; ! grep -q refused "$WORK/err" || fail "--rebuild-output re-issued: checkpoint refused: $(cat "$WORK/err")"
ok; [ "$(sed -n 's/^state-hash: //p' "$WORK/out")" = "$hrb" ] || fail "--rebuild-output re-issued: wrong state"

# deleting RUNDIR/lock does not let a second advance in: the first one is
# held (stopped) at its checkpoint write while the second tries
TUMBLER_FAULT=checkpoint-write:1:stop "$TUMBLER" advance "$WORK/ref400" --to-step 450 --checkpoint-every 0 \
    > "$WORK/first.out" 2> "$WORK/first.err" &
first=$!
if wait_stopped $first; then
    rm -f "$WORK/ref400/lock"
    expect_status 75 "$TUMBLER" advance "$WORK/ref400" --to-step 500 --checkpoint-every 0
    expect_err "busy"
    kill -CONT $first
else
    fail "the first advance did not stop at its checkpoint write: $(cat "$WORK/first.err")"
fi
set +e; wait $first; st=$?; set -e
ok; [ "$st" = 0 ] || fail "the first advance exited $st: $(cat "$WORK/first.err")"
finish test_cli_refusals

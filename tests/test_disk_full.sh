# A full disk: on a small tmpfs, an advance that cannot write its checkpoint
# exits 3 with a clear message and leaves the previous checkpoint intact; a
# nearly full one is refused before any step is spent.
. "$SRC/tests/lib.sh"

mnt="$WORK/tmpfs"
mkdir -p "$mnt"
if ! mount -t tmpfs -o size=4m tmpfs "$mnt" 2> "$WORK/mount.err"; then
    echo "test_disk_full: SKIPPED: cannot mount a tmpfs (needs root): $(cat "$WORK/mount.err")"
    exit 77
fi
trap 'umount "$mnt" 2>/dev/null || true' EXIT

run="$mnt/run"
expect_status 0 "$TUMBLER" init "$SRC/runs/demo.scene" "$run"
expect_status 0 "$TUMBLER" advance "$run" --steps 100
before=$(state_hash "$run")
newest=$(ls "$run/checkpoints" | tail -n 1)
cp "$run/checkpoints/$newest" "$WORK/newest.copy"

# leave less room than a checkpoint needs: refused before stepping
dd if=/dev/zero of="$mnt/filler" bs=4096 2> /dev/null || true
sync
expect_status 3 "$TUMBLER" advance "$run" --steps 100
grep -q "free space" "$WORK/err" || fail "no free-space message: $(cat "$WORK/err")"
grep -q "$run" "$WORK/err" || fail "the message does not name the run"

# room for the check but not for the write: the advance is held (stopped)
# at its checkpoint write, the disk filled, then it goes on and the write
# itself hits ENOSPC -- its message, not the pre-check's
rm -f "$mnt/filler"
TUMBLER_FAULT=checkpoint-write:1:stop "$TUMBLER" advance "$run" --steps 400 --checkpoint-every 0 \
    > "$WORK/out2" 2> "$WORK/err2" &
pid=$!
if wait_stopped $pid; then
    dd if=/dev/zero of="$mnt/filler" bs=4096 2> /dev/null || true
    kill -CONT $pid
else
    fail "the advance did not stop at its checkpoint write: $(cat "$WORK/err2")"
fi
set +e; wait $pid; status=$?; set -e
ok; [ "$status" = 3 ] || fail "advance on a full disk exited $status, expected 3: $(cat "$WORK/err2")"
ok; grep -q "cannot write checkpoint .*No space left on device" "$WORK/err2" \
    || fail "no mid-write ENOSPC message: $(cat "$WORK/err2")"
ok; ! grep -q "free space" "$WORK/err2" || fail "the pre-check refused it, the write path went untested"

# the previous checkpoint is intact and still the one a reader takes
rm -f "$mnt/filler"
ok; cmp -s "$run/checkpoints/$newest" "$WORK/newest.copy" || fail "the previous checkpoint changed"
ok; [ "$(state_hash "$run")" = "$before" ] || fail "the run's state changed"
ok; [ -z "$(ls -A "$run/checkpoints" | grep tmp)" ] || fail "a temporary file was left: $(ls -A "$run/checkpoints")"
finish test_disk_full

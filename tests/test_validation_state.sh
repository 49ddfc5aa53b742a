# runs/validation/run.sh's committed state, end to end on a tiny drum: a run
# advanced to revolution 2 is packed (`save`: checkpoint, scene, chain log,
# records.h5 without frames), unpacked into a fresh WORKDIR as on another
# machine, packed again at once (nothing recorded there yet: the records of
# the first machine must survive), taken on to revolution 4 and packed
# again. Checks: the tar holds
# no segment and no frames; the continued run ends in the state an
# uninterrupted run to revolution 4 reaches (bit for bit); the second tar's
# records.h5 holds the profiles of all four revolutions (the two packed the
# first time and the two recorded after the move), equal sample for sample to
# the uninterrupted run's.
. "$SRC/tests/lib.sh"
py=/usr/bin/python3; [ -x "$py" ] || py=python3

# a copy of the validation tree with one tiny scene (run.sh runs every scene there)
tree=$WORK/tree
mkdir -p "$tree/runs/validation" "$tree/build"
cp "$SRC/runs/validation/run.sh" "$SRC/runs/validation/records_h5.py" "$tree/runs/validation/"
ln -s "$SRC/workflow" "$tree/workflow"
ln -s "$(dirname "$TUMBLER")/hdf5-plugins" "$tree/build/hdf5-plugins"
sed -e 's/^length = 24$/length = 12/' -e 's/^omega = 0.2$/omega = 2/' -e 's/^revolutions = .*/revolutions = 2/' \
    "$SRC/runs/demo.scene" > "$tree/runs/validation/tiny.scene"
grep -q '^revolutions = 2$' "$tree/runs/validation/tiny.scene" || fail "demo.scene changed its [run] lines"
run="sh $tree/runs/validation/run.sh"

expect_status 0 $run "$WORK/a" tiny
expect_status 0 $run "$WORK/a" save
tar -tf "$tree/runs/validation/state/tiny.tar" > "$WORK/list"
ok; grep -q '^records.h5$' "$WORK/list" || fail "no records.h5 in the tar: $(cat "$WORK/list")"
ok; ! grep -q 'output\|seg-' "$WORK/list" || fail "the tar holds output segments: $(cat "$WORK/list")"
ok; [ "$(grep -c '^checkpoints/ckpt-' "$WORK/list")" = 1 ] || fail "one checkpoint expected: $(cat "$WORK/list")"

# on "another machine": a fresh WORKDIR, the target raised to 4 once unpacked
mkdir -p "$WORK/b"
expect_status 0 $run "$WORK/b" tiny            # unpacks, already at its target of 2
ok; [ -f "$WORK/b/tiny/records.h5" ] || fail "the unpacked run has no records.h5"
expect_status 0 $run "$WORK/b" save            # at once: run.h5 maps no segment yet
mkdir -p "$WORK/y" && tar -C "$WORK/y" -xf "$tree/runs/validation/state/tiny.tar"
ok; HDF5_PLUGIN_PATH="$tree/build/hdf5-plugins" "$py" - "$WORK/y/records.h5" "$WORK/b/tiny/records.h5" <<'EOF' ||
import sys
import h5py
import numpy as np
a, b = (h5py.File(p, "r")["observables/axial_volume"] for p in sys.argv[1:])
assert len(a["step"]) > 0 and np.array_equal(a["step"][...], b["step"][...])
assert np.array_equal(a["value"][...], b["value"][...])
EOF
    fail "packing an unpacked run at once lost the records it came with"
sed -i 's/^revolutions = 2$/revolutions = 4/' "$WORK/b/tiny/scene.ini"
expect_status 0 $run "$WORK/b" tiny
expect_status 0 $run "$WORK/b" save

# the same scene uninterrupted
sed 's/^revolutions = 2$/revolutions = 4/' "$tree/runs/validation/tiny.scene" > "$WORK/tiny4.scene"
"$TUMBLER" init "$WORK/tiny4.scene" "$WORK/c" > /dev/null
"$TUMBLER" advance "$WORK/c" --to-rev 4 --threads 1 > /dev/null 2>&1
ok; [ -n "$(state_hash "$WORK/c")" ] && [ "$(state_hash "$WORK/b/tiny")" = "$(state_hash "$WORK/c")" ] ||
    fail "continued run $(state_hash "$WORK/b/tiny"), uninterrupted $(state_hash "$WORK/c")"

mkdir -p "$WORK/x" && tar -C "$WORK/x" -xf "$tree/runs/validation/state/tiny.tar"
ok; HDF5_PLUGIN_PATH="$tree/build/hdf5-plugins" "$py" - "$WORK/x/records.h5" "$WORK/c/output/run.h5" <<'EOF' ||
import sys
import h5py
import numpy as np
got, want = (h5py.File(p, "r") for p in sys.argv[1:])
g, w = got["observables/axial_volume"], want["observables/axial_volume"]
assert list(g["step"][...]) == list(w["step"][...]), (g["step"][...], w["step"][...])
assert np.array_equal(g["value"][...], w["value"][...]), "profiles differ"
assert "particles/all/position" not in got, "records.h5 holds frames"
EOF
    fail "the second tar's records.h5 is not the uninterrupted run's four profiles"
finish test_validation_state

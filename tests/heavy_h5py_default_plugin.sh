# The install step scripts/demo runs (as root: `cmake --install BUILD
# --component hdf5-plugin`) is done for real, into the system's folder, and
# then h5py and h5dump read a real segment's frame with NO HDF5_PLUGIN_PATH,
# equal to the float32 of what `tumbler export --csv` prints for that step,
# and ParaView (pvpython, libhdf5_openmpi) reads frames.xmf's frames.
# Heavy, because it writes into /usr (CI is a fresh Debian 12 run as root,
# which is what the demo does there); not root: skipped.
# test_h5py_plugin_install.py checks the same step into a DESTDIR.
. "$SRC/tests/lib.sh"

if [ "$(id -u)" != 0 ]; then
    echo "skipped: installing into libhdf5's plugin folder needs root"
    exit 77
fi
command -v h5dump > /dev/null || { fail "h5dump is missing (apt install hdf5-tools)"; finish heavy_h5py_default_plugin; }
build=$(dirname "$TUMBLER")
unset HDF5_PLUGIN_PATH
expect_status 0 cmake --install "$build" --component hdf5-plugin

run="$WORK/run"
expect_status 0 "$TUMBLER" init "$SRC/runs/demo.scene" "$run"
expect_status 0 "$TUMBLER" advance "$run" --steps 3000
expect_status 0 "$TUMBLER" export "$run" --csv "$WORK/p.csv"
seg="$run/output/seg-000000000001-000000003000.h5"

expect_status 0 h5dump -b LE -o "$WORK/frame.bin" -d /particles/all/position/value "$seg"
expect_status 0 /usr/bin/python3 - "$seg" "$WORK/p.csv" "$WORK/frame.bin" <<'PY'
import csv, os, sys
import h5py, numpy as np
assert "HDF5_PLUGIN_PATH" not in os.environ
seg, csv_path, dumped = sys.argv[1:]
rows = [r for r in list(csv.reader(open(csv_path, newline="")))[1:] if r]
want = np.array([[float(v) for v in r[2:5]] for r in rows]).astype(np.float32)
with h5py.File(seg, "r") as f:
    got = f["particles/all/position/value"][...]
    steps = f["particles/all/position/step"][...]
if list(steps) != [3000] or not np.array_equal(got[0], want):
    sys.exit("h5py's frame (steps %s) differs from the exported checkpoint" % list(steps))
if open(dumped, "rb").read() != want.astype("<f4").tobytes():
    sys.exit("h5dump's frame differs from the exported checkpoint")
PY

# ParaView (Debian's links libhdf5_openmpi, which searches hdf5/openmpi/plugins)
# reads the frames through the installed plugin too, with no variable
if command -v pvpython > /dev/null; then
    expect_status 0 pvpython --force-offscreen-rendering "$SRC/tests/paraview_xdmf_check.py" \
        "$run/output/frames.xmf" "$WORK/pv.json" 7
    expect_status 0 /usr/bin/python3 - "$run/output/run.h5" "$WORK/pv.json" <<'PY'
import json, os, sys
import h5py, numpy as np
assert "HDF5_PLUGIN_PATH" not in os.environ
with h5py.File(sys.argv[1], "r") as f:
    want = f["particles/all/position/value"][-1, 7]
got = np.float32(json.load(open(sys.argv[2]))["frames"][-1]["position"])
if not np.any(want) or not np.array_equal(got, want):
    sys.exit("ParaView's particle 7 at %s, run.h5 (h5py) %s: the installed plugin was not found" % (got, want))
PY
else
    fail "pvpython is missing (apt install python3-paraview; scripts/install-deps)"
fi
finish heavy_h5py_default_plugin

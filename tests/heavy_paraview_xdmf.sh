# ParaView opens RUNDIR/output/frames.xmf (issue 16, docs/output.md
# "ParaView and VisIt"): pvpython (Debian python3-paraview, ParaView 5.11)
# reads it offscreen with its "XDMF Reader", and every frame's point count,
# time, and one particle's position, species, diameter, id and (where
# recorded) velocity equal run.h5's read by h5py. The run: demo.scene's
# species in a drum of length 12, frames every 100 steps; 300 steps with
# frame_velocities = yes, then 300 without (RUNDIR/scene.ini edited between
# the invocations), so the sidecar has velocities on the first 3 frames
# only; then a third invocation, after which frames.xmf has the new frames.
# Heavy: ParaView is a large install and its start takes seconds.
. "$SRC/tests/lib.sh"

command -v pvpython > /dev/null || { fail "pvpython is missing (apt install python3-paraview; scripts/install-deps)"; finish heavy_paraview_xdmf; }
scene="$WORK/pv.scene"
sed -e '/^\[output\]/,$d' -e 's/^length = 24$/length = 12/' "$SRC/runs/demo.scene" > "$scene"
printf '[output]\nframe_every_steps = 100\nframe_velocities = yes\nprofile_every_steps = 100\n' >> "$scene"
grep -q '^length = 12$' "$scene" || fail "demo.scene changed its drum lines"
run="$WORK/run"
expect_status 0 "$TUMBLER" init "$scene" "$run"
expect_status 0 "$TUMBLER" advance "$run" --steps 300
sed -i 's/^frame_velocities = yes$/frame_velocities = no/' "$run/scene.ini"
expect_status 0 "$TUMBLER" advance "$run" --steps 300

# PARTICLE = 7; pvpython has no h5py: run.h5 is read by /usr/bin/python3
check_xmf() {
    _frames=$1
    ok
    pvpython --force-offscreen-rendering "$SRC/tests/paraview_xdmf_check.py" "$run/output/frames.xmf" \
        "$WORK/pv.json" 7 > "$WORK/pv.out" 2>&1 || { fail "pvpython failed: $(tail -20 "$WORK/pv.out")"; return; }
    expect_status 0 /usr/bin/python3 - "$run/output/run.h5" "$WORK/pv.json" "$_frames" <<'PY'
import json, sys
import h5py, numpy as np
h5, js, frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
pv = json.load(open(js))
P = 7
with h5py.File(h5, "r") as f:
    pos = f["particles/all/position/value"][...]
    time = f["particles/all/position/time"][...]
    pstep = f["particles/all/position/step"][...]
    vel = f["particles/all/velocity/value"][...]
    vstep = f["particles/all/velocity/step"][...]
    species, diameter, pid = (f["particles/all/" + k][P] for k in ("species", "diameter", "id"))
err = []
if len(time) != frames or len(pv["frames"]) != frames:
    err.append("frames: ParaView %d, run.h5 %d, expected %d" % (len(pv["frames"]), len(time), frames))
if pv["times"] != [float(t) for t in time]:
    err.append("time steps %s differ from run.h5's %s" % (pv["times"], list(time)))
for t, fr in enumerate(pv["frames"][:len(time)]):
    if fr["points"] != pos.shape[1]:
        err.append("frame %d: %d points, run.h5 %d particles" % (t, fr["points"], pos.shape[1]))
    if not np.array_equal(np.float32(fr["position"]), pos[t, P]):
        err.append("frame %d: particle %d at %s, run.h5 %s" % (t, P, fr["position"], pos[t, P]))
    if (fr.get("species"), fr.get("diameter"), fr.get("id")) != (species, diameter, pid):
        err.append("frame %d: species/diameter/id %s" % (t, (fr.get("species"), fr.get("diameter"), fr.get("id"))))
    k = np.nonzero(vstep == pstep[t])[0]
    if len(k) != ("velocity" in fr):
        err.append("frame %d (step %d): velocity in ParaView %s, recorded %s" % (t, pstep[t], "velocity" in fr, len(k) == 1))
    elif len(k) and not np.array_equal(np.float32(fr["velocity"]), vel[k[0], P]):
        err.append("frame %d: velocity %s, run.h5 %s" % (t, fr["velocity"], vel[k[0], P]))
if len(vstep) != 3:
    err.append("run.h5 should have 3 frames with velocities, has %d" % len(vstep))
sys.exit("\n".join(err) if err else 0)
PY
}
check_xmf 6
expect_status 0 "$TUMBLER" advance "$run" --steps 200
check_xmf 8
finish heavy_paraview_xdmf

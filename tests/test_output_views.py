"""The two views of run.h5's frames, frames.xmf (XDMF, for ParaView) and
frames.h5md (MDAnalysis), are kept in step with run.h5 (docs/output.md,
"Write order"), read here without ParaView (heavy_paraview_xdmf.sh opens
frames.xmf with ParaView itself; test_mdanalysis_read.py opens frames.h5md
with MDAnalysis).

A small run (demo.scene's species, drum length 12, frames every 100 steps)
is advanced 300 steps with velocities and 300 without. Then:
- frames.xmf parses as XML; its temporal collection has one grid per frame
  of run.h5, in order, each with run.h5's time, N points, a geometry that is
  the hyperslab [t, 0, 0] / [1, N, 3] of run.h5's position/value, species,
  diameter and id from run.h5, and a velocity hyperslab exactly on the
  frames whose step is in velocity/step, at that step's index; its second
  line records run.h5's segments_hash, and so does frames.h5md;
- killed right after run.h5's rename (TUMBLER_FAULT=index-dirsync) during
  a third advance, the views are stale (they record the old hash and miss
  the new frames); `advance --steps 0` brings both in step again, byte for
  byte equal to those of the same run advanced without the kill;
- a deleted or edited frames.xmf is rewritten by `advance --steps 0`;
  temporary views left by a kill are removed.

Environment (ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH.
"""
import filecmp
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET


def fail(msg):
    print("test_output_views: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
except ImportError as e:
    fail("%s (Debian: apt install python3-numpy python3-h5py)" % e)

TUMBLER, SRC, WORK = (os.environ.get(k) or fail("%s not set (ctest sets it)" % k) for k in ("TUMBLER", "SRC", "WORK"))
checks = 0


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


def run(*args, status=0, fault=None):
    e = dict(os.environ)
    if fault:
        e["TUMBLER_FAULT"] = fault
    r = subprocess.run([TUMBLER] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)
    if status is not None and r.returncode != status:
        fail("tumbler %s exited %d, expected %d\nstderr:\n%s" % (" ".join(args), r.returncode, status, r.stderr))
    return r


def numbers(text):
    return [int(v) for v in text.split()]


def check_views(rundir):
    out = os.path.join(rundir, "output")
    with h5py.File(os.path.join(out, "run.h5"), "r") as f:
        hsh = f.attrs["segments_hash"].decode()
        pos = f["particles/all/position/value"]
        T, N = pos.shape[0], pos.shape[1]
        time = f["particles/all/position/time"][...]
        pstep = f["particles/all/position/step"][...]
        vstep = list(f["particles/all/velocity/step"][...]) if "velocity" in f["particles/all"] else []
    with h5py.File(os.path.join(out, "frames.h5md"), "r") as f:
        check(f.attrs["segments_hash"].decode() == hsh, "frames.h5md records another segments_hash")
        check(f["particles/trajectory/position/value"].shape == (T, N, 3), "frames.h5md's frames")
    text = open(os.path.join(out, "frames.xmf")).read()
    check(text.split("\n")[1].endswith("segments_hash %s -->" % hsh), "frames.xmf line 2: %r" % text.split("\n")[1])
    root = ET.fromstring(text)
    check(root.tag == "Xdmf" and root.get("Version") == "2.0", "not an XDMF 2 file")
    coll = root.find("Domain/Grid")
    check(coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal", "no temporal collection")
    grids = coll.findall("Grid")
    check(len(grids) == T, "%d grids, run.h5 has %d frames" % (len(grids), T))
    for t, g in enumerate(grids):
        check(float(g.find("Time").get("Value")) == time[t], "grid %d: time %s, run.h5 %r" % (t, g.find("Time").get("Value"), time[t]))
        check(g.find("Topology").get("NumberOfElements") == str(N), "grid %d: points" % t)
        slab = g.find("Geometry/DataItem")
        sel, src = slab.findall("DataItem")
        check(numbers(sel.text) == [t, 0, 0, 1, 1, 1, 1, N, 3], "grid %d: hyperslab %s" % (t, sel.text))
        check(src.text == "run.h5:/particles/all/position/value" and src.get("Dimensions") == "%d %d 3" % (T, N),
              "grid %d: geometry source %s %s" % (t, src.text, src.get("Dimensions")))
        attrs = {a.get("Name"): a for a in g.findall("Attribute")}
        for name in ("species", "diameter", "id"):
            check(name in attrs and attrs[name].find("DataItem").text == "run.h5:/particles/all/" + name,
                  "grid %d: %s" % (t, name))
        if pstep[t] in vstep:
            k = vstep.index(pstep[t])
            check("velocity" in attrs, "grid %d (step %d): no velocity" % (t, pstep[t]))
            vsel, vsrc = attrs["velocity"].find("DataItem").findall("DataItem")
            check(numbers(vsel.text) == [k, 0, 0, 1, 1, 1, 1, N, 3] and
                  vsrc.text == "run.h5:/particles/all/velocity/value" and
                  vsrc.get("Dimensions") == "%d %d 3" % (len(vstep), N), "grid %d: velocity %s" % (t, vsel.text))
        else:
            check("velocity" not in attrs, "grid %d (step %d): velocity not recorded" % (t, pstep[t]))
    return T


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    check("length = 12" in text, "demo.scene changed its drum lines")
    scene = os.path.join(WORK, "v.scene")
    with open(scene, "w") as f:
        f.write(text + "\n[output]\nframe_every_steps = 100\nframe_velocities = yes\n")
    base = os.path.join(WORK, "base")
    run("init", scene, base)
    run("advance", base, "--steps", "300")
    ini = os.path.join(base, "scene.ini")
    edited = open(ini).read().replace("frame_velocities = yes", "frame_velocities = no")
    check("frame_velocities = no" in edited, "scene.ini has no frame_velocities line")
    open(ini, "w").write(edited)
    run("advance", base, "--steps", "300")
    check(check_views(base) == 6, "6 frames expected")

    plain, killed = os.path.join(WORK, "plain"), os.path.join(WORK, "killed")
    shutil.copytree(base, plain)
    shutil.copytree(base, killed)
    run("advance", plain, "--steps", "200")
    r = run("advance", killed, "--steps", "200", status=None, fault="index-dirsync")
    check(r.returncode == -9, "index-dirsync: exited %d, expected a kill" % r.returncode)
    out = os.path.join(killed, "output")
    with h5py.File(os.path.join(out, "run.h5"), "r") as f:
        check(f["particles/all/position/value"].shape[0] == 8, "the killed advance's run.h5 should have 8 frames")
        new_hash = f.attrs["segments_hash"].decode()
    check(new_hash not in open(os.path.join(out, "frames.xmf")).read(), "frames.xmf already current after the kill")
    open(os.path.join(out, ".frames.xmf.tmp"), "w").write("left by a kill")
    open(os.path.join(out, ".frames.h5md.tmp"), "w").write("left by a kill")
    run("advance", killed, "--steps", "0")
    check(check_views(killed) == 8, "8 frames expected after the re-issue")
    for name in ("run.h5", "frames.h5md", "frames.xmf"):
        check(filecmp.cmp(os.path.join(plain, "output", name), os.path.join(out, name), shallow=False),
              "%s differs from the kill-free run's" % name)
    check(not [p for p in os.listdir(out) if p.endswith(".tmp")], "temporary files left: %s" % os.listdir(out))

    xmf = os.path.join(out, "frames.xmf")
    os.unlink(xmf)
    run("advance", killed, "--steps", "0")
    check(os.path.exists(xmf) and filecmp.cmp(os.path.join(plain, "output", "frames.xmf"), xmf, shallow=False),
          "a deleted frames.xmf is not rebuilt")
    edited = open(xmf).read().replace(new_hash, "0" * 32)
    open(xmf, "w").write(edited)
    run("advance", killed, "--steps", "0")
    check(filecmp.cmp(os.path.join(plain, "output", "frames.xmf"), xmf, shallow=False),
          "an edited frames.xmf is not rewritten")
    print("test_output_views: %d checks passed" % checks)


main()

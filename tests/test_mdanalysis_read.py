"""MDAnalysis 2.4 (Debian python3-mdanalysis) opens a run's frames as
written: `MDAnalysis.Universe("RUNDIR/output/frames.h5md")`, no other
argument, no edit (issue 16, docs/output.md "MDAnalysis").

A demo-like run (demo.scene's species and contact law in a drum of length
12, turning fast enough that revolutions end within the run) is advanced in
two invocations, so that frames.h5md maps two segments; frames with
velocities every 100 steps, profiles every 50 steps, and the per-revolution
scalars at every revolution end: run.h5's observables have other lengths
than its frames (28 profiles, 2 revolutions against 14 frames), which is
what made MDAnalysis fail on run.h5's layout (IndexError). Then:
- the Universe has N atoms and as many frames as run.h5's
  particles/all/position;
- iterating every frame, its positions equal run.h5's (h5py) bit for bit
  (float32 both, unit labels that convert nothing), its velocities too, its
  time and step are run.h5's, and its box is the drum's [D, D, L, 90, 90,
  90];
- advancing again (a third segment) rewrites frames.h5md, and the Universe
  then has the new frames; a deleted frames.h5md is rebuilt by an advance
  with nothing to do.

Environment (ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH (build/hdf5-plugins:
MDAnalysis reads through h5py).
"""
import math
import os
import re
import shutil
import subprocess
import sys
import warnings


def fail(msg):
    print("test_mdanalysis_read: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # MDAnalysis 2.4 imports deprecated modules
        import MDAnalysis
except ImportError as e:
    fail("%s (Debian: apt install python3-mdanalysis python3-h5py; scripts/install-deps)" % e)


def env(name):
    v = os.environ.get(name)
    if not v:
        fail("environment variable %s is not set (ctest sets TUMBLER, SRC, WORK)" % name)
    return v


TUMBLER, SRC, WORK = env("TUMBLER"), env("SRC"), env("WORK")
checks = 0


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


def run(*args):
    r = subprocess.run([TUMBLER] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        fail("tumbler %s exited %d\nstdout:\n%s\nstderr:\n%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
    return r


def write_scene(path):
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = 5", text)
    check("length = 12" in text and "omega = 5" in text, "demo.scene changed its drum lines")
    with open(path, "w") as f:
        f.write(text + "\n[output]\nframe_every_steps = 100\nframe_velocities = yes\n"
                "profile_every_steps = 50\n")


def universe(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return MDAnalysis.Universe(path)


def compare(rundir):
    """Every frame of the Universe against run.h5; returns the frame count."""
    out = os.path.join(rundir, "output")
    with h5py.File(os.path.join(out, "run.h5"), "r") as f:
        pos = f["particles/all/position/value"][...]
        vel = f["particles/all/velocity/value"][...]
        step = f["particles/all/position/step"][...]
        time = f["particles/all/position/time"][...]
        lengths = {k: f["observables/%s/value" % k].shape[0] for k in f["observables"]}
        D, L = (float(v) for v in f["particles/all/box/edges"][[0, 2]])
    u = universe(os.path.join(out, "frames.h5md"))
    check(len(u.atoms) == pos.shape[1], "%d atoms, run.h5 has %d particles" % (len(u.atoms), pos.shape[1]))
    check(len(u.trajectory) == pos.shape[0], "%d frames, run.h5 has %d" % (len(u.trajectory), pos.shape[0]))
    check(any(n != pos.shape[0] for n in lengths.values()),
          "the run should have observables of other lengths than its %d frames: %s" % (pos.shape[0], lengths))
    seen = 0
    for ts in u.trajectory:
        t = ts.frame
        check(ts.positions.dtype == np.float32 and np.array_equal(ts.positions, pos[t]),
              "frame %d: positions differ from run.h5" % t)
        check(np.array_equal(ts.velocities, vel[t]), "frame %d: velocities differ from run.h5" % t)
        check(ts.time == time[t] and ts.data["step"] == step[t],
              "frame %d: time %r step %r, run.h5 %r %r" % (t, ts.time, ts.data["step"], time[t], step[t]))
        check(np.allclose(ts.dimensions, [D, D, L, 90, 90, 90]), "frame %d: box %s" % (t, ts.dimensions))
        seen += 1
    check(seen == pos.shape[0], "iterated %d frames of %d" % (seen, pos.shape[0]))
    u.trajectory.close()
    return seen


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    scene = os.path.join(WORK, "md.scene")
    write_scene(scene)
    rundir = os.path.join(WORK, "run")
    run("init", scene, rundir)
    run("advance", rundir, "--steps", "700")
    run("advance", rundir, "--steps", "700")
    n = compare(rundir)
    check(n == 14, "14 frames expected (steps 100..1400), got %d" % n)

    run("advance", rundir, "--steps", "200")
    check(compare(rundir) == 16, "frames.h5md did not follow the third segment")
    view = os.path.join(rundir, "output", "frames.h5md")
    os.unlink(view)
    run("advance", rundir, "--steps", "0")
    check(os.path.exists(view) and compare(rundir) == 16, "a missing frames.h5md was not rebuilt")
    print("test_mdanalysis_read: %d checks passed" % checks)


main()

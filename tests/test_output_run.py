"""Run output end to end (docs/output.md), read with an independent reader
(h5py + hdf5plugin, the zstd filter through HDF5_PLUGIN_PATH):

- a small drum (the demo's, L = 12, omega = 2: a revolution is 1503 steps)
  advanced in several invocations, one of them with intermediate
  checkpoints, and one pair with --checkpoint-every 0: output/run.h5 holds
  one continuous, strictly increasing series at exactly the revolution end
  steps; it equals, bit for bit, the series of a run advanced in one go;
  segments are named by the checkpoint intervals; frames equal the
  checkpoints' positions and velocities (as float32) at their steps; every
  axial profile sums to the total particle volume; the per-revolution
  energy residuals add up to what advance reports; the H5MD elements are
  there.
- re-running an advance reproduces its segment byte for byte, also after a
  kill at each segment and index write stage.
- continuity: a recorded segment deleted or changed makes the next advance
  exit 2 naming it; --rebuild-output continues with a warning naming the
  lost steps, and later advances need no flag; stray temporary files go.
- a scene with omega = 0 samples on the *_steps schedules.

Environment (set by ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH.
"""
import filecmp
import glob
import math
import os
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("test_output_run: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
    import hdf5plugin  # noqa: F401  (registers its filters, if it has any)
except ImportError as e:
    fail("%s (Debian: apt install python3-numpy python3-h5py python3-hdf5plugin)" % e)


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


def run(*args, status=0, extra_env=None):
    e = dict(os.environ)
    if extra_env:
        e.update(extra_env)
    r = subprocess.run([TUMBLER] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, env=e)
    if status is not None and r.returncode != status:
        fail("tumbler %s exited %d, expected %d\nstdout:\n%s\nstderr:\n%s"
             % (" ".join(args), r.returncode, status, r.stdout, r.stderr))
    return r


def scene(path, omega=2.0, output="profile_every = 1\nframe_every = 1\nframe_velocities = yes\n"):
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]  # own [output] below
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = %g" % omega, text)
    check("length = 12" in text and ("omega = %g" % omega) in text, "demo.scene changed its drum lines")
    with open(path, "w") as f:
        f.write(text + "\n[output]\n" + output)


def rev_end(k, dt, omega):
    return int(math.ceil(k * (2 * math.pi / omega) / dt))


def checkpoints(rundir):
    out = {}
    for p in glob.glob(os.path.join(rundir, "checkpoints", "ckpt-*.h5")):
        out[int(re.search(r"ckpt-(\d+)\.h5$", p).group(1))] = p
    return out


def segments(rundir):
    return sorted(os.path.basename(p) for p in glob.glob(os.path.join(rundir, "output", "seg-*.h5")))


SERIES = ["particles/all/position", "particles/all/velocity", "observables/axial_volume",
          "observables/kinetic_energy", "observables/rotational_energy", "observables/potential_energy",
          "observables/elastic_energy", "observables/energy_residual", "observables/max_overlap",
          "observables/pair_contacts", "observables/wall_contacts"]


def read_series(rundir):
    out = {}
    with h5py.File(os.path.join(rundir, "output", "run.h5"), "r") as f:
        for s in SERIES:
            if s in f:
                out[s] = {k: f[s][k][...] for k in ("step", "time", "value")}
    return out


def residual_of(r):
    m = re.search(r"energy residual ([-+0-9.e]+)", r.stdout)
    check(m is not None, "no residual in: %s" % r.stdout)
    return float(m.group(1))


# ------------------------------------------------------------------ the chain

def test_chain():
    sc = os.path.join(WORK, "drum.scene")
    scene(sc)
    chain, ref = os.path.join(WORK, "chain"), os.path.join(WORK, "ref")
    run("init", sc, chain)
    run("init", sc, ref)
    res = []
    res.append(residual_of(run("advance", chain, "--revs", "1", "--checkpoint-every", "0")))
    # --checkpoint-every 0, two invocations
    res.append(residual_of(run("advance", chain, "--to-rev", "2", "--checkpoint-every", "0")))
    # intermediate checkpoints at wall-clock instants: segments of their own
    r = run("advance", chain, "--to-rev", "4", "--checkpoint-every", "0.05")
    res.append(residual_of(r))
    run("advance", ref, "--to-rev", "4", "--checkpoint-every", "0")

    with h5py.File(checkpoints(chain)[max(checkpoints(chain))], "r") as f:
        dt = float(f.attrs["dt"])
    want = [rev_end(k, dt, 2.0) for k in range(1, 5)]
    a, b = read_series(chain), read_series(ref)
    check(sorted(a) == sorted(SERIES), "run.h5 series %s" % sorted(a))
    for s in SERIES:
        steps = a[s]["step"]
        check(list(steps) == want, "%s: steps %s, expected the revolution ends %s" % (s, list(steps), want))
        check(np.all(np.diff(steps) > 0), "%s: steps not strictly increasing" % s)
        check(np.array_equal(a[s]["time"], steps * dt), "%s: time != step * dt" % s)
        for k in ("step", "time", "value"):
            check(a[s][k].tobytes() == b[s][k].tobytes(),
                  "%s/%s differs between the chained run and the one-go run" % (s, k))

    # segments: one per checkpoint interval with samples, named by it
    segs = segments(chain)
    check(segs[:2] == ["seg-000000000001-%012d.h5" % want[0],
                       "seg-%012d-%012d.h5" % (want[0] + 1, want[1])], "segments %s" % segs)
    # increasing and disjoint; a checkpoint interval without samples (an
    # intermediate checkpoint inside a revolution) has no segment
    prev, ranges = 0, []
    for name in segs:
        lo, hi = map(int, re.fullmatch(r"seg-(\d{12})-(\d{12})\.h5", name).groups())
        check(lo > prev and hi >= lo, "segment %s does not follow step %d" % (name, prev))
        prev = hi
        ranges.append((lo, hi))
    check(prev == want[-1], "the last segment ends at %d, not %d" % (prev, want[-1]))
    for st in want:
        check(sum(lo <= st <= hi for lo, hi in ranges) == 1, "step %d in %s" % (st, segs))

    # frames against the retained checkpoints at the same steps
    ck = checkpoints(chain)
    compared = 0
    for step, path in ck.items():
        if step not in want:
            continue
        i = want.index(step)
        with h5py.File(path, "r") as f:
            pos = f["particles/position"][...].astype(np.float32)
            vel = f["particles/velocity"][...].astype(np.float32)
        check(np.array_equal(a["particles/all/position"]["value"][i], pos), "positions at step %d" % step)
        check(np.array_equal(a["particles/all/velocity"]["value"][i], vel), "velocities at step %d" % step)
        compared += 1
    check(compared >= 1, "no checkpoint at a revolution end to compare frames with")

    with h5py.File(os.path.join(chain, "output", "run.h5"), "r") as f:
        # H5MD 1.0
        check(list(f["h5md"].attrs["version"]) == [1, 0], "h5md version")
        check(f["h5md/author"].attrs["name"] == b"tumbler", "author name")
        check(f["h5md/creator"].attrs["name"] == b"tumbler" and "version" in f["h5md/creator"].attrs,
              "creator name/version")
        box = f["particles/all/box"]
        check(int(box.attrs["dimension"]) == 3, "box dimension")
        check([x.decode() for x in box.attrs["boundary"]] == ["none"] * 3, "box boundary")
        check(list(box["edges"][...]) == [16.0, 16.0, 12.0], "box edges %s" % box["edges"][...])
        for k in ("step", "time", "value"):
            check(k in f["particles/all/position"], "position/%s" % k)
        check(f["particles/all/position/value"].dtype == np.float32, "position value dtype")
        check(f["particles/all/position/step"].dtype == np.int64, "position step dtype")
        n = f["particles/all/diameter"].shape[0]
        check(f["particles/all/position/value"].shape == (4, n, 3), "position shape")
        d = f["particles/all/diameter"][...]
        names = [x.decode() for x in f["particles/all/species"].attrs["species_names"]]
        check(names == ["b", "m", "s"], "species names %s" % names)
        ax = f["observables/axial_volume"]
        check(ax["value"].shape == (4, 3, 12) and int(ax.attrs["nslices"]) == 12 and
              float(ax.attrs["slice_width"]) == 1.0, "axial_volume shape %s" % (ax["value"].shape,))
        total = float(np.sum(math.pi / 6 * d ** 3))
        sums = ax["value"][...].sum(axis=(1, 2))
        check(np.all(np.abs(sums - total) <= 1e-9 * total), "profiles sum to %s, not %r" % (sums, total))
        check(f["observables/pair_contacts/value"].dtype == np.int64, "contacts are integers")
        check(np.all(f["observables/max_overlap/value"][...] > 0), "max_overlap")
        check(f["particles/all/position/value"].is_virtual, "position is not a virtual dataset")
        # the per-revolution residuals add up to the invocations' residuals
        r = f["observables/energy_residual/value"][...]
    sums = [r[0], r[1], r[2] + r[3]]
    for k in range(3):
        check(abs(sums[k] - res[k]) <= 2e-3 * abs(res[k]) + 1e-12,
              "residual of advance %d: %r reported, %r summed over its revolutions" % (k, res[k], sums[k]))
    return sc, chain


# ------------------------------------------------------------------ reruns

def test_rerun(sc, chain):
    base = os.path.join(WORK, "rerun-base")
    shutil.copytree(chain, base)
    first = os.path.join(WORK, "rerun-a")
    shutil.copytree(base, first)
    run("advance", first, "--revs", "1", "--checkpoint-every", "0")
    new = sorted(set(segments(first)) - set(segments(base)))
    check(len(new) == 1, "one new segment expected, got %s" % new)
    seg = new[0]
    # the same advance again, from the same checkpoint, plain and after a
    # kill at each stage of the segment and index writes
    for stage in (None, "segment-write", "segment-rename", "segment-dirsync", "index-write",
                  "index-rename"):
        again = os.path.join(WORK, "rerun-%s" % (stage or "plain"))
        shutil.copytree(base, again)
        if stage:
            r = run("advance", again, "--revs", "1", "--checkpoint-every", "0", status=None,
                    extra_env={"TUMBLER_FAULT": stage})
            check(r.returncode == -9, "%s: exited %d, expected a kill" % (stage, r.returncode))
            # re-issue the same absolute request
            run("advance", again, "--to-rev", "5", "--checkpoint-every", "0")
        else:
            run("advance", again, "--revs", "1", "--checkpoint-every", "0")
        check(filecmp.cmp(os.path.join(first, "output", seg), os.path.join(again, "output", seg),
                          shallow=False), "%s: segment %s differs from the first run's" % (stage, seg))
        check(segments(again) == segments(first), "%s: segments %s" % (stage, segments(again)))
        check(filecmp.cmp(os.path.join(first, "output", "run.h5"), os.path.join(again, "output", "run.h5"),
                          shallow=False), "%s: run.h5 differs" % stage)
        check(not [p for p in os.listdir(os.path.join(again, "output")) if p.endswith(".tmp")],
              "%s: temporary files left" % stage)
        shutil.rmtree(again)
    shutil.rmtree(first)
    shutil.rmtree(base)


# ------------------------------------------------------------------ continuity

def test_continuity(chain):
    segs = segments(chain)
    victim = os.path.join(chain, "output", segs[1])
    keep = os.path.join(WORK, "victim.h5")
    shutil.copy(victim, keep)

    # missing
    os.unlink(victim)
    r = run("advance", chain, "--revs", "1", status=2)
    check(segs[1] in r.stderr and "missing" in r.stderr and "--rebuild-output" in r.stderr,
          "missing segment: %s" % r.stderr)
    # changed: one value altered, the file otherwise well-formed
    shutil.copy(keep, victim)
    with h5py.File(victim, "r+") as f:
        v = f["observables/kinetic_energy/value"]
        v[0] = v[0] * 1.5
    r = run("advance", chain, "--revs", "1", status=2)
    check(segs[1] in r.stderr and "changed" in r.stderr, "changed segment: %s" % r.stderr)
    # a file that is not HDF5 at all
    with open(victim, "wb") as f:
        f.write(b"not a segment")
    r = run("advance", chain, "--revs", "1", status=2)
    check(segs[1] in r.stderr and "changed" in r.stderr, "garbage segment: %s" % r.stderr)

    # --rebuild-output: continues, names the lost steps; then no flag needed
    os.unlink(victim)
    lo, hi = map(int, re.fullmatch(r"seg-(\d{12})-(\d{12})\.h5", segs[1]).groups())
    for name in (".%s.tmp" % segs[0], ".run.h5.tmp"):
        open(os.path.join(chain, "output", name), "wb").close()
    r = run("advance", chain, "--revs", "1", "--rebuild-output")
    check("warning" in r.stderr and ("%d..%d" % (lo, hi)) in r.stderr and segs[1] in r.stderr,
          "rebuild warning: %s" % r.stderr)
    check(not [p for p in os.listdir(os.path.join(chain, "output")) if p.endswith(".tmp")],
          "stray temporary files were not removed")
    run("advance", chain, "--revs", "1")
    with h5py.File(os.path.join(chain, "output", "run.h5"), "r") as f:
        steps = list(f["observables/kinetic_energy/step"][...])
    check(all(not (lo <= s <= hi) for s in steps), "run.h5 still maps the lost steps")
    check(np.all(np.diff(steps) > 0) and len(steps) >= 5, "steps after the rebuild: %s" % steps)

    # a changed segment, re-recorded by --rebuild-output as it is now
    segs = segments(chain)
    victim = os.path.join(chain, "output", segs[0])
    with h5py.File(victim, "r+") as f:
        v = f["observables/kinetic_energy/value"]
        v[0] = v[0] * 2.0
        changed = float(v[0])
    run("advance", chain, "--revs", "1", status=2)
    r = run("advance", chain, "--revs", "1", "--rebuild-output")
    check("changed" in r.stderr and segs[0] in r.stderr, "re-recorded warning: %s" % r.stderr)
    run("advance", chain, "--revs", "1")
    with h5py.File(os.path.join(chain, "output", "run.h5"), "r") as f:
        check(float(f["observables/kinetic_energy/value"][0]) == changed, "re-recorded value")

    # a missing run.h5 is rebuilt by any advance, even one with nothing to do
    os.unlink(os.path.join(chain, "output", "run.h5"))
    run("advance", chain, "--revs", "0")
    check(os.path.exists(os.path.join(chain, "output", "run.h5")), "run.h5 not rebuilt")


# ------------------------------------------------------------------ omega = 0

def test_steps_schedule():
    sc = os.path.join(WORK, "still.scene")
    scene(sc, omega=0.0, output="profile_every_steps = 100\nframe_every_steps = 150\n")
    rd = os.path.join(WORK, "still")
    run("init", sc, rd)
    run("advance", rd, "--steps", "200", "--checkpoint-every", "0")
    run("advance", rd, "--steps", "100", "--checkpoint-every", "0")
    s = read_series(rd)
    check(list(s["observables/axial_volume"]["step"]) == [100, 200, 300], "profile steps")
    check(list(s["particles/all/position"]["step"]) == [150, 300], "frame steps")
    check(list(s["observables/kinetic_energy"]["step"]) == [100, 150, 200, 300], "scalar steps")
    check("particles/all/velocity" not in s, "velocities recorded without frame_velocities")
    check(segments(rd) == ["seg-000000000001-000000000200.h5", "seg-000000000201-000000000300.h5"],
          "segments %s" % segments(rd))


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    if not h5py.h5z.filter_avail(32015):
        fail("h5py has no zstd filter (32015): HDF5_PLUGIN_PATH=%r should hold libh5zstd_tumbler.so"
             % os.environ.get("HDF5_PLUGIN_PATH"))
    sc, chain = test_chain()
    test_rerun(sc, chain)
    test_continuity(chain)
    test_steps_schedule()
    print("test_output_run: OK: %d checks" % checks)


if __name__ == "__main__":
    main()

"""tumbler-analyze on a real, tiny run: the engine's run.h5 (virtual datasets
over zstd-compressed segments) reads as h5py reads it.

A 12-long demo drum at omega = 2, advanced 3 revolutions with a profile and
a frame every revolution (under a second); then:
- spacetime: every CSV row's majority and fractions equal those computed
  here from h5py's observables/axial_volume;
- profiles --at 3 --average 3: the volume-weighted fractions equal h5py's;
- radial --at 3 --average 2: an angle is printed, |angle| < 90, fractions
  sum to one;
- killed before its first segment: run.h5 maps none; spacetime, profiles,
  radial and bands say so (exit 2);
- killed between its checkpoint and run.h5's rename while advancing to
  revolution 4 (TUMBLER_FAULT=index-rename): spacetime warns that run.h5
  maps fewer segments than output/ holds and names `advance --steps 0`,
  which repairs it (no warning, 4 samples);
- with the segment files gone, every sample reads NaN, time included:
  spacetime, profiles and radial refuse with status 2 and say the samples
  are missing.

Environment (ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH (tumbler's zstd
plugin for h5py; the analysis binary registers the filter itself).
"""
import glob
import os
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("test_analyze_run: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
    import hdf5plugin  # noqa: F401
except ImportError as e:
    fail("%s for %s (Debian: apt install python3-numpy python3-h5py python3-hdf5plugin)" % (e, sys.executable))

TUMBLER = os.environ.get("TUMBLER") or fail("TUMBLER not set (run through ctest)")
SRC = os.environ.get("SRC") or fail("SRC not set")
WORK = os.environ.get("WORK") or fail("WORK not set")
ANALYZE = os.environ.get("ANALYZE") or os.path.join(os.path.dirname(TUMBLER), "analysis", "tumbler-analyze")
checks = 0


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


def run(prog, *args, status=0):
    r = subprocess.run([prog] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(r.returncode >= 0, "%s %s crashed (signal %d)\n%s" % (prog, " ".join(map(str, args)), -r.returncode, r.stderr))
    if status is not None:
        check(r.returncode == status, "%s %s exited %d, expected %d\nstdout:\n%s\nstderr:\n%s"
              % (prog, " ".join(map(str, args)), r.returncode, status, r.stdout, r.stderr))
    return r


def read_csv(path):
    head, rows = None, []
    for line in open(path):
        if line.startswith("#"):
            continue
        if head is None:
            head = line.rstrip("\n").split(",")
        else:
            rows.append(line.rstrip("\n").split(","))
    return head, rows


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]  # own [output] below
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = 2", text)
    check("length = 12" in text and "omega = 2\n" in text, "demo.scene changed its drum lines")
    scene = os.path.join(WORK, "s.scene")
    open(scene, "w").write(text + "\n[output]\nprofile_every = 1\nframe_every = 1\n")
    rd = os.path.join(WORK, "run")
    run(TUMBLER, "init", scene, rd)
    # killed before its first segment: run.h5 exists and maps nothing; said so, exit 2
    k = subprocess.run([TUMBLER, "advance", rd, "--to-rev", "3", "--threads", "1"],
                       env=dict(os.environ, TUMBLER_FAULT="segment-write"), capture_output=True, text=True)
    check(k.returncode == -9, "the segment-write fault should kill the advance: %d %s" % (k.returncode, k.stderr))
    for cmd in (["spacetime"], ["profiles", "--at", 1], ["radial", "--at", 1], ["bands"]):
        r = run(ANALYZE, cmd[0], rd, *cmd[1:], "-o", os.path.join(WORK, "st0"), status=2)
        check("maps no segments yet" in r.stderr, "%s of a run without samples: %r" % (cmd[0], r.stderr))
    run(TUMBLER, "advance", rd, "--to-rev", 3, "--threads", 1)

    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        vol = f["observables/axial_volume/value"][...]
        names = [s.decode() for s in f["observables/axial_volume"].attrs["species_names"]]
    check(vol.shape[0] == 3, "3 profiles expected, got %s" % (vol.shape,))
    T, K, S = vol.shape

    out = os.path.join(WORK, "st")
    run(ANALYZE, "spacetime", rd, "-o", out)
    head, rows = read_csv(out + ".csv")
    check(len(rows) == T * S, "spacetime rows %d, expected %d" % (len(rows), T * S))
    for i, row in enumerate(rows):
        t, k = divmod(i, S)
        v = vol[t, :, k]
        check(row[4] == names[int(np.argmax(v))], "sample %d slice %d: majority %s, h5py %s" % (t, k, row[4], v))
        phi = np.array([float(x) for x in row[5:]])
        check(np.max(np.abs(phi - v / v.sum())) < 2e-6, "sample %d slice %d fractions %s vs %s" % (t, k, phi, v / v.sum()))
    check(os.path.getsize(out + ".png") > 1000, "spacetime PNG")

    out = os.path.join(WORK, "pr")
    run(ANALYZE, "profiles", rd, "--at", 3, "--average", 3, "-o", out)
    head, rows = read_csv(out + ".csv")
    acc = vol.sum(axis=0)
    want = acc / acc.sum(axis=0)
    for k, row in enumerate(rows):
        phi = np.array([float(x) for x in row[3:3 + K]])
        check(np.max(np.abs(phi - want[:, k])) < 2e-6, "profile slice %d: %s vs %s" % (k, phi, want[:, k]))

    out = os.path.join(WORK, "ra")
    r = run(ANALYZE, "radial", rd, "--at", 3, "--average", 2, "-o", out)
    m = re.search(r"angle of repose (-?[0-9.]+) deg", r.stdout)
    check(m is not None and abs(float(m.group(1))) < 90, "radial angle: %r" % r.stdout)
    head, rows = read_csv(out + ".csv")
    check(len(rows) > 3, "radial: %d slices" % len(rows))
    for row in rows:
        if row[3]:
            check(abs(sum(float(x) for x in row[3:3 + K]) - 1) < 1e-5, "radial fractions: %s" % row)

    # killed between the checkpoint and the index's rename (revolution 4): run.h5
    # still maps one segment of the two; the analysis warns and names the repair,
    # which `advance --steps 0` makes
    env = dict(os.environ, TUMBLER_FAULT="index-rename")
    k = subprocess.run([TUMBLER, "advance", rd, "--to-rev", "4", "--threads", "1"], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(k.returncode == -9, "the index-rename fault should kill the advance: %d %s" % (k.returncode, k.stderr))
    r = run(ANALYZE, "spacetime", rd, "-o", os.path.join(WORK, "st3"))
    check("maps 1 segments but" in r.stderr and "holds 2" in r.stderr and "--steps 0" in r.stderr,
          "stale index not reported: %r" % r.stderr)
    check("3 samples" in r.stdout, "the stale index still reads its 3 samples: %r" % r.stdout)
    run(TUMBLER, "advance", rd, "--steps", 0)
    r = run(ANALYZE, "spacetime", rd, "-o", os.path.join(WORK, "st3"))
    check("warning" not in r.stderr and "4 samples" in r.stdout, "after the repair: %r %r" % (r.stdout, r.stderr))

    # the segments gone: NaN samples
    segs = glob.glob(os.path.join(rd, "output", "seg-*.h5"))
    check(len(segs) == 2, "two segments expected: %s" % segs)
    for seg in segs:
        os.remove(seg)
    r = run(ANALYZE, "spacetime", rd, "-o", os.path.join(WORK, "st2"), status=2)
    check("missing" in r.stderr, "spacetime of a lost segment: %r" % r.stderr)
    r = run(ANALYZE, "profiles", rd, "--at", 3, "-o", os.path.join(WORK, "pr2"), status=2)
    check("missing" in r.stderr, "profiles of a lost segment: %r" % r.stderr)
    r = run(ANALYZE, "radial", rd, "--at", 3, "-o", os.path.join(WORK, "ra2"), status=2)
    check("missing" in r.stderr, "radial of a lost segment: %r" % r.stderr)
    print("test_analyze_run: %d checks passed" % checks)


main()

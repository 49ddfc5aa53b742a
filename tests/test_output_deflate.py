"""[output] compression = deflate (docs/scene.md, docs/output.md "Opening
the output in other tools"): frames for machines without tumbler's zstd
plugin.

The same small scene (demo.scene's species in a drum of length 12; frames
with velocities every 200 steps, profiles every 100) is advanced 600 steps
twice, with the default (zstd) and with compression = deflate. Then:
- every chunked dataset of the deflate run's segments, run.h5 and
  frames.h5md has the pipeline Fletcher32, shuffle, deflate (HDF5 filters 3,
  2, 1) and none has filter 32015; the zstd run's have 32015;
- with HDF5_PLUGIN_PATH at an empty folder (no plugin anywhere, as on a
  machine without tumbler), h5py in a child process reads every series of
  the deflate run's run.h5 (through its virtual datasets) and frames.h5md,
  equal to the zstd run's values read with the plugin; the zstd run's frame
  does not read there (the control);
- the checkpoints of both runs record the same segment checksums (they are
  over the contents, not the bytes), and the state hashes agree.

Environment (ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH.
"""
import json
import os
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("test_output_deflate: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
except ImportError as e:
    fail("%s (Debian: apt install python3-numpy python3-h5py)" % e)

PYTHON = "/usr/bin/python3"
TUMBLER, SRC, WORK = (os.environ.get(k) or fail("%s not set (ctest sets it)" % k) for k in ("TUMBLER", "SRC", "WORK"))
checks = 0
DEFLATE, SHUFFLE, FLETCHER32, ZSTD = 1, 2, 3, 32015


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


def write_scene(path, extra):
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    check("length = 12" in text, "demo.scene changed its drum lines")
    with open(path, "w") as f:
        f.write(text + "\n[output]\nframe_every_steps = 200\nframe_velocities = yes\n"
                "profile_every_steps = 100\n" + extra)


def filters(path):
    """{dataset: [filter ids]} of every chunked, non-virtual dataset."""
    out = {}
    fid = h5py.h5f.open(path.encode(), h5py.h5f.ACC_RDONLY)
    with h5py.File(fid) as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not obj.is_virtual and obj.chunks is not None:
                plist = obj.id.get_create_plist()
                out[name] = [plist.get_filter(i)[0] for i in range(plist.get_nfilters())]
        f.visititems(visit)
    return out


READER = r"""
import json, sys, h5py, numpy as np
out = {}
for path in sys.argv[1:]:
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[path.rsplit("/", 1)[-1] + ":" + name] = np.asarray(obj[...], dtype=float).ravel().tolist()
        f.visititems(visit)
print(json.dumps(out))
"""


def read_all(paths, plugin_path):
    e = dict(os.environ, HDF5_PLUGIN_PATH=plugin_path)
    r = subprocess.run([PYTHON, "-c", READER] + paths, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, env=e)
    return r, (json.loads(r.stdout) if r.returncode == 0 else None)


def segments(rundir):
    return sorted(p for p in os.listdir(os.path.join(rundir, "output")) if p.startswith("seg-"))


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    empty = os.path.join(WORK, "no-plugins")
    os.makedirs(empty)
    runs = {}
    for name, extra in (("zstd", ""), ("deflate", "compression = deflate\n")):
        scene = os.path.join(WORK, name + ".scene")
        write_scene(scene, extra)
        rundir = os.path.join(WORK, name)
        run("init", scene, rundir)
        run("advance", rundir, "--steps", "600")
        runs[name] = rundir
    z, d = runs["zstd"], runs["deflate"]
    check(segments(z) == segments(d) and len(segments(d)) == 1, "segments %s %s" % (segments(z), segments(d)))

    for name in segments(d) + ["run.h5", "frames.h5md"]:
        fd = filters(os.path.join(d, "output", name))
        fz = filters(os.path.join(z, "output", name))
        check(fd and set(fd) == set(fz), "%s: chunked datasets %s vs %s" % (name, sorted(fd), sorted(fz)))
        for ds, ids in fd.items():
            check(ids == [FLETCHER32, SHUFFLE, DEFLATE], "%s %s: filters %s, expected Fletcher32, shuffle, deflate"
                  % (name, ds, ids))
            check(fz[ds] == [FLETCHER32, SHUFFLE, ZSTD], "%s %s (zstd run): filters %s" % (name, ds, fz[ds]))

    views = lambda rd: [os.path.join(rd, "output", n) for n in ("run.h5", "frames.h5md")]
    r, got = read_all(views(d), empty)
    check(r.returncode == 0, "the deflate run does not read without the plugin:\n%s" % r.stderr)
    r, want = read_all(views(z), os.environ["HDF5_PLUGIN_PATH"])
    check(r.returncode == 0, "the zstd run does not read with the plugin:\n%s" % r.stderr)
    check(set(got) == set(want), "datasets differ: %s" % sorted(set(got) ^ set(want)))
    for k in want:
        check(np.array_equal(np.array(got[k]), np.array(want[k]), equal_nan=True), "%s differs" % k)
    check("run.h5:particles/all/position/value" in got and "frames.h5md:particles/trajectory/position/value" in got,
          "frames missing from what was read: %s" % sorted(got))
    r, _ = read_all(views(z)[:1], empty)
    check(r.returncode != 0, "control: the zstd run read without the plugin")

    info = {k: run("info", rd).stdout for k, rd in runs.items()}
    hashes = {k: re.search(r"(?m)^state-hash: (\S+)", v) for k, v in info.items()}
    check(all(hashes.values()) and hashes["zstd"].group(1) == hashes["deflate"].group(1),
          "state hashes differ or are missing:\n%s" % info)
    ck = lambda rd: sorted(p for p in os.listdir(os.path.join(rd, "checkpoints")) if p.endswith(".h5"))[-1]
    recs = []
    for rd in (z, d):
        with h5py.File(os.path.join(rd, "checkpoints", ck(rd)), "r") as f:
            recs.append(f["output/segments"][...].tolist())
    check(recs[0] == recs[1] and recs[0], "segment records differ: %s vs %s" % (recs[0], recs[1]))
    print("test_output_deflate: %d checks passed" % checks)


main()

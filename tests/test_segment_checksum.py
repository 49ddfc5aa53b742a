"""The segment content checksum covers attributes (engine/io/segment.c,
docs/output.md "Segment checksum"), and runs recorded before it did still
continue:

- every attribute of a small segment edited (value changed, same value
  under another type, deleted), and attributes added: each makes the next
  `tumbler advance` refuse (exit 2) naming the segment; the unedited
  segment is accepted;
- a run made by the previous binary (tests/fixtures/run-prev-binary.tar.gz:
  `tumbler init tests/fixtures/tiny.scene run`, then `tumbler advance run
  --steps 300` twice, with the engine before this change; its checkpoints
  record v1 checksums) continues with this one; before that, an edited
  `last_step` (the attribute run.h5 relies on) is refused; after it, its
  segments' records are brought to v2 and an edited `dt` is refused too.

Environment (set by ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH.
"""
import os
import shutil
import subprocess
import sys
import tarfile


def fail(msg):
    print("test_segment_checksum: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
except ImportError as e:
    fail("%s (Debian: apt install python3-numpy python3-h5py)" % e)

TUMBLER, SRC, WORK = (os.environ.get(k) or fail("%s not set (run through ctest)" % k)
                      for k in ("TUMBLER", "SRC", "WORK"))
FIX = os.path.join(SRC, "tests", "fixtures")
checks = 0


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


def run(*args, status=0):
    r = subprocess.run([TUMBLER] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True)
    check(r.returncode >= 0, "tumbler %s crashed (signal %d): %s" % (" ".join(args), -r.returncode, r.stderr))
    if status is not None:
        check(r.returncode == status, "tumbler %s exited %d, expected %d\nstderr:\n%s"
              % (" ".join(args), r.returncode, status, r.stderr))
    return r


def attributes(path):
    """(object path, attribute name) of every attribute in the file."""
    out = []
    with h5py.File(path, "r") as f:
        out += [("/", a) for a in f.attrs]
        f.visititems(lambda name, o: out.extend((name, a) for a in o.attrs) and None)
    return out


def changed(v):
    """A different value of the same type and shape."""
    a = np.array(v)
    if a.dtype.kind in "SU":
        flat = a.reshape(-1).copy()
        flat[0] = (flat[0][:-1] if len(flat[0]) > 1 else flat[0]) + (b"#" if a.dtype.kind == "S" else "#")
        return flat.reshape(a.shape).astype(a.dtype)
    flat = a.reshape(-1).copy()
    flat[0] = flat[0] + 1 if a.dtype.kind in "iu" else (flat[0] * 2 if flat[0] else 1.0)
    return flat.reshape(a.shape)


def retyped(v):
    """The same value under another type: int64 <-> int32, float64 ->
    float32 where exact, fixed strings -> variable-length."""
    a = np.array(v)
    if a.dtype.kind == "S":
        return [s.decode() for s in a.reshape(-1)] if a.ndim else a.item().decode(), h5py.string_dtype()
    if a.dtype.kind in "iu":
        return a, np.int32 if a.dtype.itemsize == 8 else np.int64
    return a, np.float32 if np.all(a.astype(np.float32) == a) else np.longdouble


def edits(path):
    """(description, function editing the open file) for every attribute."""
    out = []
    for obj, name in attributes(path):
        def change(f, obj=obj, name=name):
            f[obj].attrs[name] = changed(f[obj].attrs[name])

        def retype(f, obj=obj, name=name):
            v, t = retyped(f[obj].attrs[name])
            del f[obj].attrs[name]
            f[obj].attrs.create(name, v, dtype=t)

        def delete(f, obj=obj, name=name):
            del f[obj].attrs[name]
        out += [("%s@%s changed" % (obj, name), change), ("%s@%s retyped" % (obj, name), retype),
                ("%s@%s deleted" % (obj, name), delete)]
    for obj in ("/", "particles/all/position/value", "h5md"):
        def add(f, obj=obj):
            f[obj].attrs["added"] = 1
        out.append(("%s@added" % obj, add))
    return out


def test_attribute_edits():
    rd = os.path.join(WORK, "edits")
    run("init", os.path.join(FIX, "tiny.scene"), rd)
    run("advance", rd, "--steps", "200")
    seg = os.path.join(rd, "output", "seg-000000000001-000000000200.h5")
    clean = open(seg, "rb").read()
    todo = edits(seg)
    check(len(todo) >= 3 * 20, "only %d edits: the segment lost attributes?" % len(todo))
    for what, edit in todo:
        with h5py.File(seg, "r+") as f:
            edit(f)
        r = run("advance", rd, "--steps", "0", status=None)
        check(r.returncode == 2 and os.path.basename(seg) in r.stderr and "changed" in r.stderr,
              "edit %s: advance exited %d, expected 2 naming the segment; stderr:\n%s"
              % (what, r.returncode, r.stderr))
        open(seg, "wb").write(clean)
    run("advance", rd, "--steps", "0")
    r = run("advance", rd, "--steps", "100")
    check("step 300" in r.stdout or "..300" in r.stdout, "the clean segment's run continued: %s" % r.stdout)


def unpack_prev(name):
    rd = os.path.join(WORK, name)
    with tarfile.open(os.path.join(FIX, "run-prev-binary.tar.gz")) as t:
        t.extractall(os.path.join(WORK, name + ".d"))
    shutil.move(os.path.join(WORK, name + ".d", "run"), rd)
    return rd


def test_previous_binary():
    old = "seg-000000000001-000000000300.h5"
    # an edited last_step in a v1-recorded segment is refused (checked apart)
    rd = unpack_prev("prev-edited")
    with h5py.File(os.path.join(rd, "output", old), "r+") as f:
        f.attrs["last_step"] = np.int64(299)
    r = run("advance", rd, "--steps", "0", status=2)
    check(old in r.stderr, "edited last_step of a v1 segment: %s" % r.stderr)

    # the run continues; run.h5 maps the old and new segments
    rd = unpack_prev("prev")
    run("advance", rd, "--steps", "300")
    run("advance", rd, "--steps", "0")
    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        steps = f["particles/all/position/step"][...]
    check(list(steps) == list(range(100, 901, 100)), "run.h5 frame steps %s" % list(steps))
    # its old records are now v2: an edit the v1 checksum missed is refused
    with h5py.File(os.path.join(rd, "output", old), "r+") as f:
        f.attrs["dt"] = f.attrs["dt"] * 2
    r = run("advance", rd, "--steps", "0", status=2)
    check(old in r.stderr and "changed" in r.stderr, "edited dt after the upgrade: %s" % r.stderr)


if __name__ == "__main__":
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    test_previous_binary()
    test_attribute_edits()
    print("test_segment_checksum: %d checks, 0 failed" % checks)

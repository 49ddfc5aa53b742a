"""What tumbler-analyze's reader (analysis/frames.c) refuses: sizes and
samples a file claims that it cannot back (docs/analysis.md, "What the
reader refuses"). Each crafted file goes through the real CLI, which must
exit 2 with a message naming the file and the dataset, never crash, hang
or exit 0:

- 300 species and no species_names (the products' name and colour tables
  hold 16);
- 2^62 + 1 particles (the allocation size overflows) and 2^62 particles
  in a 13 KB file (nothing stored: reading them took forever);
- profile time running backwards, a duplicated profile sample, a
  duplicated frame step, negative and infinite volumes;
- and what stays accepted: a sample missing as run.h5 shows it (step -1,
  time NaN, values NaN), and the clean file.
"""
import os
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import ANALYZE, WORK, check, fail, names_attr, write_frames, write_profiles  # noqa: E402


def cli(*args):
    """Runs tumbler-analyze; a hang (minutes on a file of kilobytes) is a
    failure, not a wait forever."""
    try:
        r = subprocess.run([ANALYZE] + [str(a) for a in args], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, errors="replace", timeout=300)
    except subprocess.TimeoutExpired:
        fail("tumbler-analyze %s did not finish" % " ".join(map(str, args)))
    check(r.returncode >= 0, "tumbler-analyze %s crashed (signal %d): %s"
          % (" ".join(map(str, args)), -r.returncode, r.stderr))
    check("AddressSanitizer" not in r.stderr and "runtime error" not in r.stderr,
          "sanitizer report:\n%s" % r.stderr)
    return r


def refused(path, dataset, words, *cmd):
    out = os.path.join(WORK, "out")
    for c in cmd or (["spacetime"], ["profiles", "--at", "3"]):
        r = cli(c[0], path, *c[1:], "-o", out)
        check(r.returncode == 2, "%s on %s exited %d, expected 2; stderr:\n%s"
              % (c[0], os.path.basename(path), r.returncode, r.stderr))
        check(path in r.stderr and dataset in r.stderr and all(w in r.stderr for w in words),
              "%s on %s: the message should name the file, %s and %s:\n%s"
              % (c[0], os.path.basename(path), dataset, words, r.stderr))


def profiles_file(name, edit=None, T=6, K=3, S=4, names=True):
    path = os.path.join(WORK, name)
    vol = np.full((T, K, S), 0.5)
    write_profiles(path, vol, 2.0, 2.0 * S)
    with h5py.File(path, "r+") as f:
        g = f["observables/axial_volume"]
        if not names:
            del g.attrs["species_names"]
        if edit:
            edit(g)
    return path


def test_profiles():
    ok = profiles_file("clean.h5")
    r = cli("spacetime", ok, "-o", os.path.join(WORK, "clean"))
    check(r.returncode == 0, "clean file refused: %s" % r.stderr)

    def many(g):
        del g["value"]
        g["value"] = np.full((6, 300, 4), 0.01)
    refused(profiles_file("species300.h5", many, names=False), "observables/axial_volume/value",
            ["300 species"])

    def backwards(g):
        t = g["time"][...]
        t[3] = t[2] - 0.5
        g["time"][...] = t
    refused(profiles_file("backwards.h5", backwards), "observables/axial_volume/time", ["backwards"])

    def duplicated(g):
        s, t = g["step"][...], g["time"][...]
        s[4], t[4] = s[3], t[3]
        g["step"][...] = s
        g["time"][...] = t
    refused(profiles_file("duplicated.h5", duplicated), "observables/axial_volume/step", ["duplicated"])

    def negative(g):
        v = g["value"][...]
        v[2, 1, 3] = -0.25
        g["value"][...] = v
    refused(profiles_file("negative.h5", negative), "observables/axial_volume/value", ["volume -0.25"])

    def infinite(g):
        v = g["value"][...]
        v[1, 0, 0] = np.inf
        g["value"][...] = v
    refused(profiles_file("infinite.h5", infinite), "observables/axial_volume/value", ["volume inf"])

    def missing(g):   # as run.h5 reads a sample whose segment file is gone
        s, t, v = g["step"][...], g["time"][...], g["value"][...]
        s[2], t[2], v[2] = -1, np.nan, np.nan
        g["step"][...] = s
        g["time"][...] = t
        g["value"][...] = v
    r = cli("spacetime", profiles_file("missing.h5", missing), "-o", os.path.join(WORK, "missing"))
    check(r.returncode == 0, "a missing sample refused: %s" % r.stderr)


def frames_file(name, n=None, stored=True):
    """A frame file of 4 particles; n: the particle count its datasets claim
    instead (chunked, nothing written)."""
    path = os.path.join(WORK, name)
    pos = np.zeros((2, 4, 3))
    pos[:, :, 2] = [1, 2, 3, 4]
    write_frames(path, pos, [0, 1, 2, 0], [1.0] * 4, 4.0, 5.0)
    if n is not None:
        with h5py.File(path, "r+") as f:
            a = f["particles/all"]
            for k in ("species", "diameter", "position/value"):
                del a[k]
            a.create_dataset("species", shape=(n,), dtype=np.int32, chunks=(1024,))
            names_attr(a["species"], ["b", "m", "s"])
            a.create_dataset("diameter", shape=(n,), dtype=np.float64, chunks=(1024,))
            a.create_dataset("position/value", shape=(2, n, 3), dtype=np.float32, chunks=(1, 1024, 3))
            if stored:   # one chunk each, so that something is there
                a["species"][:4] = [0, 1, 2, 0]
                a["diameter"][:4] = 1.0
    return path


def rechunk(path, paths):
    """The datasets at paths rewritten chunked and zstd-compressed (filter
    32015), as the engine stores them: one chunk per sample."""
    with h5py.File(path, "r+") as f:
        for p in paths:
            v = f[p][...]
            attrs = dict(f[p].attrs)
            del f[p]
            chunks = (1,) + v.shape[1:] if v.ndim > 1 else (max(1, min(len(v), 3)),)
            f.create_dataset(p, data=v, chunks=chunks, compression=32015, compression_opts=(3,))
            f[p].attrs.update(attrs)


def test_frames():
    ok = frames_file("frames.h5")
    rechunk(ok, ["particles/all/species", "particles/all/diameter", "particles/all/position/value",
                 "particles/all/position/step", "particles/all/position/time"])
    r = cli("radial", ok, "--at", "1", "-o", os.path.join(WORK, "frames"))
    check(r.returncode in (0, 2) and "particles/all" not in r.stderr,
          "the clean chunked frame file was refused by the reader: %s" % r.stderr)
    ok = profiles_file("chunked.h5")
    rechunk(ok, ["observables/axial_volume/" + k for k in ("value", "step", "time")])
    r = cli("spacetime", ok, "-o", os.path.join(WORK, "chunked"))
    check(r.returncode == 0, "the clean chunked profile file was refused: %s" % r.stderr)
    big = frames_file("n2p62p1.h5", n=2 ** 62 + 1)
    check(os.path.getsize(big) < 64 * 1024, "crafted file is %d bytes" % os.path.getsize(big))
    refused(big, "particles/all/position/value", ["holds at most"], ["radial", "--at", "1"])
    hang = frames_file("n2p62.h5", n=2 ** 62, stored=False)
    refused(hang, "particles/all/position/value", ["holds at most"], ["radial", "--at", "1"],
            ["render", "--at", "1", "--view", "top"])

    path = frames_file("dupframes.h5")
    with h5py.File(path, "r+") as f:
        f["particles/all/position/step"][...] = [100, 100]
    refused(path, "particles/all/position/step", ["duplicated"], ["radial", "--at", "1"])


def test_damaged_heap():
    """A run.h5 with one byte changed in its global heap, where HDF5 keeps
    the virtual datasets' selections without a checksum: libhdf5 1.10.8
    aborts decoding it (fuzz/findings/frames/). The analysis must refuse it
    with a message, not die."""
    import shutil
    src = os.path.join(os.environ["SRC"], "fuzz", "findings", "frames",
                       "run-h5-vds-selection-overflow.h5")
    path = os.path.join(WORK, "damaged-heap.h5")
    shutil.copy(src, path)
    refused(path, "file", ["damaged", "HDF5 died", "--steps 0"],
            ["spacetime"], ["profiles", "--at", "3"])
    # another byte of that heap makes libhdf5 1.10.8 loop for ever decoding it:
    # refused once the probe's bound (2 s here, 30 s by default) is spent
    src = os.path.join(os.environ["SRC"], "fuzz", "findings", "frames", "global-heap-loop.h5")
    path = os.path.join(WORK, "looping-heap.h5")
    shutil.copy(src, path)
    os.environ["TUMBLER_ANALYZE_PROBE_SECONDS"] = "2"
    try:
        refused(path, "file", ["damaged", "did not finish", "--steps 0"], ["spacetime"])
    finally:
        del os.environ["TUMBLER_ANALYZE_PROBE_SECONDS"]


if __name__ == "__main__":
    test_profiles()
    test_frames()
    test_damaged_heap()
    import analyze_common
    print("test_analyze_reader: %d checks, 0 failed" % analyze_common.checks)

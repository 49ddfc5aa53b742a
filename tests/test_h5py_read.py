"""A checkpoint reads in Python (h5py + hdf5plugin) exactly as the engine
wrote it: init the demo scene, advance 200 steps, export the newest
checkpoint's particles as CSV (%.17g, so the numbers round-trip exactly),
and compare with what h5py reads from that checkpoint; check the position
table's filters (Fletcher32, shuffle, zstd 32015) and the step attribute.

Environment (set by ctest): TUMBLER (the engine binary), SRC (the source
tree), WORK (a scratch folder, wiped first).

Debian 12's python3-hdf5plugin ships none of its compiled filters, so the
zstd filter h5py uses is tumbler's own HDF5 plugin (build/hdf5-plugins, on
HDF5_PLUGIN_PATH, which ctest sets): the test fails if h5py cannot decode.
"""
import csv
import glob
import os
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("test_h5py_read: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
except ImportError:
    fail("numpy is missing for %s (Debian: apt install python3-numpy)" % sys.executable)
try:
    import h5py
except ImportError:
    fail("h5py is missing for %s (Debian: apt install python3-h5py)" % sys.executable)
try:
    import hdf5plugin  # noqa: F401  (registers its filters on import)
except ImportError:
    fail("hdf5plugin is missing for %s (Debian: apt install python3-hdf5plugin; "
         "pip: pip install hdf5plugin)" % sys.executable)

ZSTD_ID = 32015


def env(name):
    v = os.environ.get(name)
    if not v:
        fail("environment variable %s is not set (ctest sets TUMBLER, SRC and WORK)" % name)
    return v


def run(*args):
    r = subprocess.run(list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        fail("%s exited with %d\nstdout:\n%s\nstderr:\n%s"
             % (" ".join(args), r.returncode, r.stdout, r.stderr))
    return r


def newest_checkpoint(rundir):
    best = None
    for p in glob.glob(os.path.join(rundir, "checkpoints", "ckpt-*.h5")):
        m = re.fullmatch(r"ckpt-(\d{12,})\.h5", os.path.basename(p))
        if m and (best is None or int(m.group(1)) > best[0]):
            best = (int(m.group(1)), p)
    if best is None:
        fail("no checkpoint in %s/checkpoints" % rundir)
    return best[1]


# ------------------------------------------------------------------ the test

def main():
    tumbler, src, work = env("TUMBLER"), env("SRC"), env("WORK")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    rundir = os.path.join(work, "run")
    csv_path = os.path.join(work, "p.csv")

    run(tumbler, "init", os.path.join(src, "runs", "demo.scene"), rundir)
    run(tumbler, "advance", rundir, "--steps", "200")
    run(tumbler, "export", rundir, "--csv", csv_path)

    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header = ["species", "d", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
    if not rows or rows[0] != header:
        fail("%s: header %s, expected %s" % (csv_path, rows[0] if rows else None, header))
    body = [r for r in rows[1:] if r]
    species_csv = [r[0] for r in body]
    num = np.array([[float(v) for v in r[1:]] for r in body], dtype=np.float64)

    path = newest_checkpoint(rundir)
    if not h5py.h5z.filter_avail(ZSTD_ID):
        fail("h5py has no zstd filter (32015): HDF5_PLUGIN_PATH=%r should hold tumbler's "
             "libh5zstd_tumbler.so" % os.environ.get("HDF5_PLUGIN_PATH"))

    def read(dset):
        return dset[...]

    with h5py.File(path, "r") as f:
        n = int(f.attrs["n_particles"])
        if n != len(body):
            fail("n_particles %d, but the CSV has %d rows" % (n, len(body)))
        step = int(f.attrs["step"])
        if step != 200:
            fail("step attribute %d, expected 200" % step)

        pos_ds = f["particles/position"]
        plist = pos_ds.id.get_create_plist()
        codes = [plist.get_filter(k)[0] for k in range(plist.get_nfilters())]
        for code, name in ((ZSTD_ID, "zstd"), (h5py.h5z.FILTER_SHUFFLE, "shuffle"),
                           (h5py.h5z.FILTER_FLETCHER32, "fletcher32")):
            if code not in codes:
                fail("position dataset filters %s lack %s (%d)" % (codes, name, code))

        pos = read(pos_ds)
        vel = read(f["particles/velocity"])
        omega = read(f["particles/angular_velocity"])
        diam = read(f["particles/diameter"])
        species = read(f["particles/species"])
        names = [s.decode() if isinstance(s, bytes) else str(s) for s in f.attrs["species_names"]]

    checks = (("diameter", diam, num[:, 0]), ("position", pos, num[:, 1:4]),
              ("velocity", vel, num[:, 4:7]), ("angular velocity", omega, num[:, 7:10]))
    for what, got, want in checks:
        if got.shape != want.shape:
            fail("%s: shape %s in the checkpoint, %s in the CSV" % (what, got.shape, want.shape))
        if not np.array_equal(got, want):
            bad = np.argwhere(got != want)[0]
            fail("%s differs at %s: checkpoint %r, CSV %r"
                 % (what, tuple(bad), got[tuple(bad)], want[tuple(bad)]))
    by_name = [names[c] for c in species]
    if by_name != species_csv:
        fail("species names differ between the checkpoint and the CSV")

    print("test_h5py_read: OK: %d particles at step %d identical in h5py and the CSV; "
          "filters %s" % (n, step, codes))


if __name__ == "__main__":
    main()

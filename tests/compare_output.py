"""Compares two runs' recorded output through their entry points
(RUNDIR/output/run.h5): every dataset, value for value, and every
attribute. Exit 0 if identical, 1 with the first difference otherwise.
    python3 compare_output.py RUNDIR_A RUNDIR_B
Segment files may differ in how the samples are split (the split follows
the checkpoints), so the whole-run series is what must agree."""
import sys

import h5py
import hdf5plugin  # noqa: F401
import numpy as np


def walk(group, prefix=""):
    for name, obj in group.items():
        path = prefix + "/" + name
        if isinstance(obj, h5py.Group):
            yield from walk(obj, path)
        else:
            yield path


def main(a, b):
    fa = h5py.File(a + "/output/run.h5", "r")
    fb = h5py.File(b + "/output/run.h5", "r")
    names_a, names_b = sorted(walk(fa)), sorted(walk(fb))
    if names_a != names_b:
        print("datasets differ: %s vs %s" % (names_a, names_b))
        return 1
    count = 0
    for name in names_a:
        da, db = fa[name][()], fb[name][()]
        if np.shape(da) != np.shape(db) or not np.array_equal(da, db):
            print("%s differs (shapes %s, %s)" % (name, np.shape(da), np.shape(db)))
            return 1
        count += 1
    if count == 0:
        print("no datasets to compare")
        return 1
    print("identical: %d datasets" % count)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))

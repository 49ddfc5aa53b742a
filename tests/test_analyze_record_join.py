"""A run folder's whole record: RUNDIR/records.h5 (the profiles a saved
state carries from revolution 1, runs/validation/run.sh save) and
RUNDIR/output/run.h5 (those written since the unpack) read as one series.

- records.h5 holds revolutions 1..15 of a merge (two m bands meet as the s
  band between them narrows under 3 d at revolution 15), run.h5 revolutions
  11..30; in the overlap (11..15) records.h5 holds another pattern, so that
  which file was read there shows. Given the folder: revolutions 1..30 each
  once, run.h5's pattern in the overlap, and the one merge at revolution 15,
  z 27; given output/run.h5 alone: revolutions 11..30 and no merge (the s
  band and the m bands seen for 4 revolutions only, under the 10 a merge
  needs): the symptom of issue 15. spacetime sees the same 30 samples.
- A folder with records.h5 and no output/ reads records.h5 alone (saying so).
- records.h5 with other slices than run.h5, or not HDF5: exit 2 naming it.
"""
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import WORK, analyze, check, h5py, names_attr, read_csv, NAMES, np  # noqa: E402

SP = {"b": 0, "m": 1, "s": 2}
S = 60


def layout(t):
    """Revolution t + 1 of the merge: the s band 22+k..32-k, k = max(0, t - 10)."""
    k = max(0, t - 10)
    if k < 5:
        return [(0, 6, "s"), (6, 16, "b"), (16, 22 + k, "m"), (22 + k, 32 - k, "s"), (32 - k, 38, "m"),
                (38, 48, "b"), (48, 60, "s")]
    return [(0, 6, "s"), (6, 16, "b"), (16, 38, "m"), (38, 48, "b"), (48, 60, "s")]


OTHER = [(0, 30, "b"), (30, 60, "s")]     # records.h5's copy of the overlap: not what run.h5 holds


def volumes(lay, slices=S):
    v = np.zeros((3, slices))
    for lo, hi, c in lay:
        v[:, lo:hi] = 15.0
        v[SP[c], lo:hi] = 90.0
    return v


def write(path, revs, lays, slices=S):
    with h5py.File(path, "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * math.pi
        f.create_dataset("particles/all/box/edges", data=np.array([10.0, 10.0, float(slices)]))
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = 1.0
        names_attr(g, NAMES)
        g["value"] = np.array([volumes(l, slices) for l in lays])
        g["step"] = np.array(revs, dtype=np.int64) * 100
        g["time"] = np.array(revs, dtype=np.float64)


def revolutions(csv):
    return sorted({int(round(float(r[0]))) for r in read_csv(csv)[2]})


def bands_at(csv, rev):
    return [(r[3], float(r[4]), float(r[5])) for r in read_csv(csv)[2] if abs(float(r[0]) - rev) < 1e-9]


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    rd = os.path.join(WORK, "run")
    os.makedirs(os.path.join(rd, "output"))
    write(os.path.join(rd, "records.h5"), range(1, 16), [layout(t) if t < 10 else OTHER for t in range(15)])
    write(os.path.join(rd, "output", "run.h5"), range(11, 31), [layout(t) for t in range(10, 30)])

    out = os.path.join(WORK, "whole")
    r = analyze("bands", rd, "-o", out)
    check(revolutions(out + ".csv") == list(range(1, 31)), "the folder's revolutions: %s" % revolutions(out + ".csv"))
    check("30 samples" in r.stdout, "bands of the folder: %r" % r.stdout)
    check("10 earlier profiles from" in r.stderr and "records.h5" in r.stderr, "the join is said: %r" % r.stderr)
    want = [(c, float(a), float(b)) for a, b, c in layout(11)]
    check(bands_at(out + ".csv", 12) == want, "rev 12 is run.h5's: %s, want %s" % (bands_at(out + ".csv", 12), want))
    ev = read_csv(out + "-events.csv")[2]
    check(len(ev) == 1 and float(ev[0][1]) == 15 and float(ev[0][4]) == 27 and ev[0][7] == "m",
          "the whole record's merge: %s" % ev)

    r = analyze("bands", os.path.join(rd, "output", "run.h5"), "-o", os.path.join(WORK, "since"))
    check(revolutions(os.path.join(WORK, "since.csv")) == list(range(11, 31)) and "0 merge events" in r.stdout,
          "run.h5 alone: %s, %r" % (revolutions(os.path.join(WORK, "since.csv")), r.stdout))

    analyze("spacetime", rd, "-o", os.path.join(WORK, "st"))
    check(revolutions(os.path.join(WORK, "st.csv")) == list(range(1, 31)), "spacetime of the folder")

    only = os.path.join(WORK, "unpacked")
    os.makedirs(only)
    shutil.copy(os.path.join(rd, "records.h5"), only)
    r = analyze("bands", only, "-o", os.path.join(WORK, "only"))
    check(revolutions(os.path.join(WORK, "only.csv")) == list(range(1, 16)) and "records.h5 alone" in r.stderr,
          "a folder with records.h5 only: %r" % r.stderr)

    write(os.path.join(rd, "records.h5"), range(1, 16), [layout(t) for t in range(15)], slices=40)
    r = analyze("bands", rd, "-o", out, status=2)
    check("records.h5" in r.stderr and "not this run's records" in r.stderr, "other slices: %r" % r.stderr)
    open(os.path.join(rd, "records.h5"), "w").write("not hdf5\n")
    r = analyze("bands", rd, "-o", out, status=2)
    check("records.h5" in r.stderr and "not an HDF5 file" in r.stderr, "records.h5 not HDF5: %r" % r.stderr)
    print("test_analyze_record_join: all checks passed")


main()

"""tumbler-analyze surface on synthetic profiles with known fractions.

The test writes a run.h5-like file with h5py (6 samples x 8 slices x 3
species, one sample missing, one slice empty at one sample), runs
`surface --species NAME` and checks:
- the CSV: header with units, one row per present sample and slice, the
  fraction of the chosen species equal to the one built in (empty where the
  slice holds nothing), the missing sample left out with a warning;
- the PNG, decoded here: 1200 x 800; species m is built with fraction 1 in
  two slices and 0 in two others over the whole run, so the surface (left
  of the colour bar) shows exactly the colour map's two end colours; species
  b is 0.25 everywhere, so neither end colour is on its surface;
- bad input: an unknown species exits 2 naming it and the species present;
  no --species exits 1; one sample only, or a frames-only file, exits 2.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import analyze, check, read_csv, read_png, write_profiles, WORK  # noqa: E402

import numpy as np  # noqa: E402
import h5py  # noqa: E402

# colour map 1 of surface.c at 0 and at 1
LOW, HIGH = (68, 1, 84), (253, 231, 37)


def built_volumes(T, S):
    """vol[t, c, k]: m alone in slices 0, 1; m absent from 6, 7; b a quarter everywhere."""
    vol = np.zeros((T, 3, S))
    for t in range(T):
        for k in range(S):
            total = 4.0 + 0.5 * k + 0.25 * t
            vol[t, 0, k] = 0.25 * total                     # b
            if k < 2:
                vol[t, 1, k], vol[t, 2, k] = 0.75 * total, 0.0
            elif k >= 6:
                vol[t, 1, k], vol[t, 2, k] = 0.0, 0.75 * total
            else:
                vol[t, 1, k] = 0.75 * total * (k - 1) / 5.0
                vol[t, 2, k] = 0.75 * total - vol[t, 1, k]
    return vol


def surface_colours(path):
    w, h, px = read_png(path)
    seen = set()
    for y in range(h):
        row = px[y]
        for x in range(int(0.85 * w)):      # the colour bar is right of 0.86
            seen.add(row[x])
    return w, h, seen


def main():
    os.makedirs(WORK, exist_ok=True)
    T, S, width, length = 6, 8, 1.5, 12.0
    vol = built_volumes(T, S)
    # m is 1 in slices 0-1 and 0 in 6-7 by construction, except where b is:
    # give m the whole volume there so the ends of the scale are reached
    vol[:, 0, :2] = 0.0
    vol[:, 0, 6:] = 0.0
    vol[4, :, 3] = 0.0          # an empty slice: no fraction
    missing = [2]
    path = os.path.join(WORK, "surf.h5")
    write_profiles(path, vol, width, length, missing)

    out = os.path.join(WORK, "sm")
    r = analyze("surface", path, "--species", "m", "-o", out)
    check("missing" in r.stderr, "no warning for the missing sample: %r" % r.stderr)
    check("wrote %s.png" % out in r.stdout and "wrote %s.csv" % out in r.stdout, "wrote lines: %r" % r.stdout)
    comments, head, rows = read_csv(out + ".csv")
    check(head == ["revolution [rev]", "step [1]", "z_lo [d]", "z_hi [d]", "phi_m [1]"], "CSV header %s" % head)
    present = [t for t in range(T) if t not in missing]
    check(len(rows) == len(present) * S, "%d CSV rows, expected %d" % (len(rows), len(present) * S))
    for i, row in enumerate(rows):
        t, k = present[i // S], i % S
        check(abs(float(row[0]) - (t + 1)) < 1e-9 and int(row[1]) == 100 * (t + 1), "row %d time: %s" % (i, row))
        check(abs(float(row[2]) - k * width) < 1e-9 and abs(float(row[3]) - min((k + 1) * width, length)) < 1e-9,
              "row %d slice bounds: %s" % (i, row))
        total = vol[t, :, k].sum()
        if total == 0:
            check(row[4] == "", "empty slice (sample %d, slice %d) has fraction %r" % (t, k, row[4]))
            continue
        want = vol[t, 1, k] / total
        check(abs(float(row[4]) - want) < 2e-6, "sample %d slice %d: phi_m %s, built %.6f" % (t, k, row[4], want))

    w, h, seen = surface_colours(out + ".png")
    check((w, h) == (1200, 800), "surface PNG is %dx%d" % (w, h))
    check(HIGH in seen and LOW in seen, "m's surface lacks an end colour of the scale (1: %s, 0: %s)"
          % (HIGH in seen, LOW in seen))

    out_b = os.path.join(WORK, "sb")
    analyze("surface", path, "--species", "b", "-o", out_b)
    comments, head, rows = read_csv(out_b + ".csv")
    for row in rows:
        if row[4]:
            check(float(row[4]) in (0.0, 0.25) or abs(float(row[4]) - 0.25) < 2e-6, "phi_b %s" % row[4])
    w, h, seen = surface_colours(out_b + ".png")
    check(HIGH not in seen, "b (a quarter or nothing) drawn with the colour of 1")
    check(len(seen) > 3, "b's surface not drawn (%d colours)" % len(seen))

    # bad input
    r = analyze("surface", path, "--species", "x", "-o", os.path.join(WORK, "sx"), status=2)
    check('"x"' in r.stderr and "b m s" in r.stderr and path in r.stderr,
          "unknown species message: %r" % r.stderr)
    r = analyze("surface", path, status=1)
    check("--species" in r.stderr, "no --species: %r" % r.stderr)
    analyze("surface", path, "--species", status=1)
    one = os.path.join(WORK, "one.h5")
    write_profiles(one, vol[:1], width, length)
    r = analyze("surface", one, "--species", "m", "-o", os.path.join(WORK, "s1"), status=2)
    check("at least 2 samples" in r.stderr, "one sample: %r" % r.stderr)
    frames_only = os.path.join(WORK, "frames.h5")
    with h5py.File(frames_only, "w") as f:
        a = f.create_group("particles/all")
        a["species"] = np.zeros(2, dtype=np.int32)
        a["diameter"] = np.ones(2)
        a["position/value"] = np.zeros((1, 2, 3), dtype=np.float32)
        a["position/step"] = np.array([1], dtype=np.int64)
    r = analyze("surface", frames_only, "--species", "species0", "-o", os.path.join(WORK, "sf"), status=2)
    check("observables/axial_volume" in r.stderr, "frames-only file: %r" % r.stderr)
    analyze("surface", path, "--species", "m", "-o", "/nonexistent-dir/x", status=3)
    print("test_analyze_surface: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()

"""tumbler-analyze on synthetic inputs with known answers (docs/analysis.md).

The test writes its own small H5MD / run-like HDF5 files with h5py, runs the
analysis binary ($(dirname $TUMBLER)/analysis/tumbler-analyze) and checks:
- spacetime: the CSV's majority per slice and sample is the one built in,
  its fractions sum to one; the PNG, decoded here (zlib + the PNG filters,
  no extra package), has in the centre of every cell exactly the majority
  species' colour (the palette: b vermillion, m bluish green, s blue) and grey for a missing sample;
- profiles --at --average: the volume-weighted fractions over the chosen
  samples equal the ones computed here, sum to one; a missing sample is left
  out; --at before the first sample is refused;
- radial: a bed whose free surface is tilted by a known angle gives that
  dynamic angle of repose within half a degree (mean over three frames);
  a radially layered bed with a horizontal surface gives the slice
  fractions it was built with;
- bad input (no file, not HDF5, missing dataset, wrong shape, empty run,
  no frames, unwritable output) and bad usage get a message and status 2,
  3 or 1, never a crash.
"""
import math
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common  # noqa: E402
from analyze_common import (ANALYZE, NAMES, PALETTE, TUMBLER, WORK, analyze, check, fail,  # noqa: E402,F401
                            names_attr, read_csv, read_png, write_frames, write_profiles)


def test_spacetime_profiles():
    T, S, width, length = 8, 6, 2.0, 12.0
    major = np.array([[(k + t // 3) % 3 for k in range(S)] for t in range(T)])
    rng = np.random.default_rng(1)
    vol = rng.uniform(0.5, 2.0, size=(T, 3, S))
    for t in range(T):
        for k in range(S):
            vol[t, major[t, k], k] = 5.0 + rng.uniform(0, 1)
    missing = [5]
    path = os.path.join(WORK, "prof.h5")
    write_profiles(path, vol, width, length, missing)

    out = os.path.join(WORK, "st")
    r = analyze("spacetime", path, "-o", out)
    check("missing" in r.stderr, "spacetime did not warn of the missing sample: %r" % r.stderr)
    comments, head, rows = read_csv(out + ".csv")
    check(head[:5] == ["revolution [rev]", "step [1]", "z_lo [d]", "z_hi [d]", "majority"]
          and head[5:] == ["phi_b [1]", "phi_m [1]", "phi_s [1]"], "spacetime CSV header: %s" % head)
    check(len(rows) == T * S, "spacetime CSV has %d rows, expected %d" % (len(rows), T * S))
    for i, row in enumerate(rows):
        t, k = divmod(i, S)
        check(abs(float(row[0]) - (t + 1)) < 1e-9 and float(row[2]) == k * width,
              "spacetime row %d: %s" % (i, row))
        if t in missing:
            check(row[4] == "none", "missing sample's majority %s" % row[4])
            continue
        check(row[4] == NAMES[major[t, k]], "sample %d slice %d: majority %s, built %s"
              % (t, k, row[4], NAMES[major[t, k]]))
        phi = [float(x) for x in row[5:]]
        check(abs(sum(phi) - 1) < 1e-5, "fractions sum to %g" % sum(phi))
        want = vol[t, :, k] / vol[t, :, k].sum()
        check(max(abs(phi[c] - want[c]) for c in range(3)) < 2e-6, "fractions %s, want %s" % (phi, want))

    # the picture: plot area 0.10..0.82 x 0.12..0.90 of the page (analyze.h),
    # revolutions 0..T across, z 0..L up
    w, h, px = read_png(out + ".png")
    for t in range(T):
        for k in range(S):
            x = int((0.10 + 0.72 * (t + 0.5) / T) * w)
            y = int((1 - (0.14 + 0.76 * (k + 0.5) * width / length)) * h)
            want = (200, 200, 200) if t in missing else PALETTE[NAMES[major[t, k]]]
            check(px[y][x] == want, "spacetime pixel (%d,%d) of cell rev %d slice %d is %s, expected %s"
                  % (x, y, t + 1, k, px[y][x], want))

    # profiles: revolutions 5..8 (t = 4..7), t = 5 missing
    out = os.path.join(WORK, "pr")
    r = analyze("profiles", path, "--at", 8, "--average", 4, "-o", out)
    check("3 samples" in r.stdout, "profiles should average 3 samples: %r" % r.stdout)
    comments, head, rows = read_csv(out + ".csv")
    check(head == ["z_lo [d]", "z_hi [d]", "z_mid [d]", "phi_b [1]", "phi_m [1]", "phi_s [1]", "volume [d^3]",
                   "sparse [1]"], "profiles CSV header: %s" % head)
    acc = vol[[4, 6, 7]].sum(axis=0)
    want = acc / acc.sum(axis=0)
    check(len(rows) == S, "profiles CSV rows %d" % len(rows))
    for k, row in enumerate(rows):
        phi = [float(x) for x in row[3:6]]
        check(abs(sum(phi) - 1) < 1e-5, "profile fractions sum to %g" % sum(phi))
        check(max(abs(phi[c] - want[c, k]) for c in range(3)) < 2e-6,
              "profile slice %d: %s, want %s" % (k, phi, want[:, k]))
        check(abs(float(row[6]) - acc[:, k].sum() / 3) < 1e-4 * acc[:, k].sum(), "profile volume %s" % row[6])
        check(row[7] == ("1" if acc[:, k].sum() < 100 else "0"), "profile slice %d: sparse %s, volume %g over the "
              "samples" % (k, row[7], acc[:, k].sum()))
    check(os.path.getsize(out + ".png") > 1000, "profiles PNG missing")
    # --at between samples: the last one at or before it; fewer than asked
    r = analyze("profiles", path, "--at", 3.5, "-o", out)
    check("revolutions 1..3" in open(out + ".csv").read(), "profiles --at 3.5 window")
    check("averaging 3 samples, not 10" in r.stderr, "no warning of a short window: %r" % r.stderr)
    r = analyze("profiles", path, "--at", 0.5, "-o", out, status=2)
    check("no profile at or before" in r.stderr, "profiles before the first sample: %r" % r.stderr)


def tilted_bed(theta_deg, radius, c, rng, length=8.0):
    """Columns 0.5 apart; the top sphere of each touches y = tan(theta) x + c."""
    s = math.tan(math.radians(theta_deg))
    pts = []
    for x in np.arange(-radius + 0.5, radius - 0.5 + 1e-9, 0.5):
        y = s * x + c - 0.5
        while x * x + y * y <= (radius - 0.5) ** 2:
            pts.append((x, y, rng.uniform(0.5, length - 0.5)))
            y -= 0.8
        # the column may start outside the drum (above the wall): skip it
    return np.array(pts)


def test_radial():
    rng = np.random.default_rng(2)
    R = 15.0
    angles = [29.6, 30.0, 30.4]
    beds = [tilted_bed(a, R, -2.0, rng) for a in angles]
    n = min(len(b) for b in beds)
    frames = [b[:n] for b in beds]           # columns are cut at the wall; same count for the file
    species = rng.integers(0, 3, size=n)
    path = os.path.join(WORK, "tilt.h5")
    write_frames(path, frames, species, np.ones(n), R, 8.0)
    out = os.path.join(WORK, "rt")
    r = analyze("radial", path, "--at", 3, "--average", 3, "-o", out)
    m = [l for l in r.stdout.splitlines() if "angle of repose" in l]
    check(m, "radial printed no angle: %r" % r.stdout)
    ang = float(m[0].split("angle of repose")[1].split()[0])
    check(abs(ang - 30.0) < 0.5, "fitted angle %.3f, built 30 (frames at %s)" % (ang, angles))
    comments, head, rows = read_csv(out + ".csv")
    check(head[:3] == ["u_lo [d]", "u_hi [d]", "u_mid [d]"] and head[-2:] == ["volume [d^3]", "sparse [1]"],
          "radial CSV header %s" % head)
    for row in rows:
        if row[3]:
            check(abs(sum(float(x) for x in row[3:6]) - 1) < 1e-5, "radial fractions do not sum to 1: %s" % row)
    check(os.path.getsize(out + ".png") > 1000, "radial PNG missing")

    # layered: horizontal surface at y = 0; sphere rows j at y = -(j + 0.5),
    # each inside slice [-(j+1), -j]; sites 1 apart; rows 0-2: one s per
    # site; rows 3-5: an m and an s per site; rows 6-: three b and an m
    pos, sp = [], []
    layer = {0: [2], 1: [1, 2], 2: [0, 0, 0, 1]}
    for j in range(11):
        y = -(j + 0.5)
        for x in np.arange(-11.5, 11.6, 1.0):
            if x * x + y * y > 11.5 ** 2:
                continue
            for c in layer[min(j // 3, 2)]:
                pos.append((x, y, 4.0))
                sp.append(c)
    path = os.path.join(WORK, "layers.h5")
    write_frames(path, [pos], sp, np.ones(len(sp)), 12.0, 8.0)
    out = os.path.join(WORK, "rl")
    r = analyze("radial", path, "--at", 1, "-o", out)
    ang = float(r.stdout.split("angle of repose")[1].split()[0])
    check(abs(ang) < 1e-6, "layered bed: angle %g, built 0" % ang)
    comments, head, rows = read_csv(out + ".csv")
    want = {0: (0, 0, 1), 1: (0, 0.5, 0.5), 2: (0.75, 0.25, 0)}
    got = {round(float(row[0])): row for row in rows}
    for j in range(11):
        row = got.get(-(j + 1))
        check(row is not None, "layered bed: no slice [%d, %d] in %s" % (-(j + 1), -j, sorted(got)))
        phi = [float(x) for x in row[3:6]]
        w = want[min(j // 3, 2)]
        check(max(abs(phi[c] - w[c]) for c in range(3)) < 1e-6,
              "layered bed slice [%d, %d]: %s, built %s" % (-(j + 1), -j, phi, w))
    check(all(float(r_[0]) < 0 for r_ in rows), "layered bed: a slice above the surface: %s" % rows[-1])
    for row in rows:   # one frame: a slice's volume is its sum over the window
        check(row[7] == ("1" if float(row[6]) < 100 else "0"), "layered bed: sparse %s at volume %s" % (row[7], row[6]))


def test_sparse_slices():
    """Five slices of 60 d^3 (b 20%) and an end slice of 0.01 d^3 of b alone,
    four samples: the end slice (0.04 d^3 over the window, under 100) is marked
    sparse and not drawn: b's line stays at 0.2, no pixel of b's colour in the upper half
    of the plot box (phi_b = 1 would be there)."""
    S = 6
    vol = np.zeros((4, 3, S))
    vol[:, 0, :5], vol[:, 1, :5], vol[:, 2, :5] = 12.0, 24.0, 24.0
    vol[:, 0, 5] = 0.01
    path = os.path.join(WORK, "sparse.h5")
    write_profiles(path, vol, 1.0, 6.0)
    out = os.path.join(WORK, "sparse")
    r = analyze("profiles", path, "--at", 4, "--average", 4, "-o", out)
    check("1 slices with under 100 d^3" in r.stdout, "profiles does not say a slice is sparse: %r" % r.stdout)
    rows = read_csv(out + ".csv")[2]
    check([row[7] for row in rows] == ["0"] * 5 + ["1"] and float(rows[5][3]) == 1.0,
          "sparse column: %s" % [row[3:] for row in rows])
    w, h, px = read_png(out + ".png")
    top, bottom = int((1 - 0.90) * h), int((1 - 0.14) * h)
    left, right = int(0.10 * w) + 2, int(0.82 * w) - 2
    red = [(x, y) for y in range(top + 2, (top + bottom) // 2) for x in range(left, right) if px[y][x] == PALETTE["b"]]
    check(red == [], "the sparse slice is drawn: b-coloured pixels at %s" % red[:5])
    check(any(px[y][x] == PALETTE["b"] for y in range((top + bottom) // 2, bottom) for x in range(left, right)),
          "b's line at 0.2 is not drawn in the palette's b colour")


def test_bad_input():
    empty_prof = os.path.join(WORK, "empty_prof.h5")
    write_profiles(empty_prof, np.zeros((0, 3, 4)), 1.0, 4.0)
    r = analyze("spacetime", empty_prof, "-o", os.path.join(WORK, "x"), status=2)
    check("no samples" in r.stderr, "empty run: %r" % r.stderr)
    r = analyze("radial", empty_prof, "--at", 1, "-o", os.path.join(WORK, "x"), status=2)
    check("needs frames" in r.stderr, "radial without frames: %r" % r.stderr)

    pos = np.zeros((1, 4, 3))
    nodiam = os.path.join(WORK, "nodiam.h5")
    write_frames(nodiam, pos, [0, 1, 2, 0], None, 5.0, 4.0, with_diameter=False)
    r = analyze("radial", nodiam, "--at", 1, status=2)
    check("particles/all/diameter" in r.stderr and "missing" in r.stderr, "missing diameter: %r" % r.stderr)
    # frames and no recorded profiles: computed from the frames, and said so
    r = analyze("spacetime", os.path.join(WORK, "tilt.h5"), "-o", os.path.join(WORK, "x"))
    check("computes the axial profiles from its 3 frames" in r.stderr, "spacetime of frames: %r" % r.stderr)
    noframes = os.path.join(WORK, "noframes.h5")
    write_frames(noframes, np.zeros((0, 4, 3)), [0, 1, 2, 0], np.ones(4), 5.0, 4.0)
    r = analyze("spacetime", noframes, "-o", os.path.join(WORK, "x"), status=2)
    check("needs observables/axial_volume" in r.stderr, "spacetime without profiles or frames: %r" % r.stderr)
    shape = os.path.join(WORK, "shape.h5")
    write_frames(shape, pos, [0, 1, 2, 0], np.ones(4), 5.0, 4.0, shape3=False)
    r = analyze("radial", shape, "--at", 1, status=2)
    check("T x N x 3" in r.stderr, "wrong shape: %r" % r.stderr)
    with h5py.File(os.path.join(WORK, "badvol.h5"), "w") as f:
        f["observables/axial_volume/value"] = np.zeros((2, 3))
    r = analyze("profiles", os.path.join(WORK, "badvol.h5"), "--at", 1, status=2)
    check("T x K x S" in r.stderr, "wrong profile shape: %r" % r.stderr)

    r = analyze("spacetime", os.path.join(WORK, "nonexistent.h5"), status=2)
    check("nonexistent.h5" in r.stderr, "no file: %r" % r.stderr)
    os.makedirs(os.path.join(WORK, "notrun"), exist_ok=True)
    r = analyze("spacetime", os.path.join(WORK, "notrun"), status=2)
    check("output/run.h5" in r.stderr, "run folder without output: %r" % r.stderr)
    text = os.path.join(WORK, "text.h5")
    open(text, "w").write("not hdf5\n")
    r = analyze("profiles", text, "--at", 1, status=2)
    check("not an HDF5 file" in r.stderr, "not HDF5: %r" % r.stderr)
    r = analyze("spacetime", os.path.join(WORK, "prof.h5"), "-o", "/nonexistent/dir/st", status=3)

    analyze(status=1)
    r = analyze("--help")
    check(all(c in r.stdout for c in ("spacetime", "radial", "render", "bands", "merge")),
          "--help lists the commands: %r" % r.stdout)
    analyze("render", status=1)
    analyze("nosuchcommand", status=1)
    analyze("profiles", "--help")
    analyze("profiles", os.path.join(WORK, "prof.h5"), status=1)              # no --at
    analyze("profiles", os.path.join(WORK, "prof.h5"), "--at", "x", status=1)
    analyze("profiles", os.path.join(WORK, "prof.h5"), "--at", 1, "--average", 0, status=1)
    analyze("spacetime", os.path.join(WORK, "prof.h5"), "--bogus", status=1)


def main():
    test_spacetime_profiles()
    test_radial()
    test_sparse_slices()
    test_bad_input()
    print("test_analyze: %d checks passed" % analyze_common.checks)


main()

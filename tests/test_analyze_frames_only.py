"""Frames-only H5MD (issue 16): a file written by h5py with the frames of a
real run and no observables group, as another code would write it.

A 12-long demo drum at omega = 2 is advanced 3 revolutions with a profile
and a frame at every revolution (the same steps). Then:
- the engine's recorded profiles equal the sphere-slab volumes this test
  computes from the frames itself (cap volumes pi h^2 (3r - h) / 3, not the
  analysis' formula), to the float32 rounding of the frame positions: per
  slice at most sum pi r^2 |z| 2^-23 over the spheres a slice plane cuts;
- a copy of the frames (positions, species with their names, diameters,
  box, dt, omega) written by h5py without observables: spacetime, profiles,
  surface and bands succeed, say that they computed the profiles from the
  frames, and give the recorded run's answers: the same samples, slices,
  majorities and band rows, fractions to 2e-6 (the CSVs print 6 decimals);
- the same copy without box/edges: the slices span the first frame's reach
  ceil(max(z + d/2)), as computed here;
- a file with neither frames nor profiles exits 2.
"""
import math
import os
import re
import shutil
import subprocess
import sys

import analyze_common as ac
from analyze_common import analyze, check, read_csv, WORK, TUMBLER

import numpy as np
import h5py

try:
    import hdf5plugin  # noqa: F401
except ImportError as e:
    ac.fail("%s (Debian: apt install python3-hdf5plugin)" % e)

SRC = os.environ.get("SRC") or ac.fail("SRC not set")


def slab_volumes(z, diam, species, K, S, width):
    """vol[c, k], from the volume of a sphere below a plane (a cap)."""
    r = 0.5 * diam

    def below(plane):   # volume of each sphere below z = plane
        h = np.clip(plane - (z - r), 0, 2 * r)
        return math.pi * h * h * (3 * r - h) / 3

    vol = np.zeros((K, S))
    for k in range(S):
        lo = below(k * width) if k > 0 else np.zeros_like(z)
        hi = below((k + 1) * width) if k < S - 1 else 4 * math.pi * r ** 3 / 3
        np.add.at(vol, (species, np.full(len(z), k)), hi - lo)
    return vol


def rounding_bound(z, diam, species, K, S, width):
    """Per slice: what the float32 rounding of z can move, pi r^2 |dz| for each
    plane a sphere crosses, |dz| <= |z| 2^-24 (doubled for safety)."""
    r = 0.5 * diam
    bound = np.zeros((K, S))
    for k in range(S):
        for plane in ([k * width] if k > 0 else []) + ([(k + 1) * width] if k < S - 1 else []):
            cut = np.abs(z - plane) < r
            np.add.at(bound, (species[cut], np.full(int(cut.sum()), k)),
                      math.pi * r[cut] ** 2 * np.abs(z[cut]) * 2.0 ** -23)
    return bound + 1e-12


def frames_copy(src, dst, with_box=True):
    with h5py.File(src, "r") as f, h5py.File(dst, "w") as g:
        g.attrs["dt"] = f.attrs["dt"]
        g.attrs["omega"] = f.attrs["omega"]
        g.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        a = g.create_group("particles/all")
        if with_box:
            a["box/edges"] = f["particles/all/box/edges"][...]
        a["species"] = f["particles/all/species"][...]
        a["species"].attrs["species_names"] = f["particles/all/species"].attrs["species_names"]
        a["diameter"] = f["particles/all/diameter"][...]
        for k in ("value", "step", "time"):
            a["position/" + k] = f["particles/all/position/" + k][...]


def rows_of(path):
    return read_csv(path)[2]


def same_rows(a, b, what, float_cols):
    check(len(a) == len(b), "%s: %d rows against %d" % (what, len(a), len(b)))
    for i, (x, y) in enumerate(zip(a, b)):
        for j, (u, v) in enumerate(zip(x, y)):
            if j in float_cols and u and v:
                check(abs(float(u) - float(v)) <= 2e-6, "%s row %d column %d: %s vs %s" % (what, i, j, u, v))
            else:
                check(u == v, "%s row %d column %d: %r vs %r" % (what, i, j, u, v))


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = 2", text)
    check("length = 12" in text and "omega = 2\n" in text, "demo.scene changed its drum lines")
    scene = os.path.join(WORK, "s.scene")
    open(scene, "w").write(text + "\n[output]\nprofile_every = 1\nframe_every = 1\n")
    rd = os.path.join(WORK, "run")
    for args in (["init", scene, rd], ["advance", rd, "--to-rev", "3", "--threads", "1"]):
        p = subprocess.run([TUMBLER] + args, capture_output=True, text=True)
        check(p.returncode == 0, "tumbler %s: %s" % (" ".join(args), p.stderr))
    run_h5 = os.path.join(rd, "output", "run.h5")

    with h5py.File(run_h5, "r") as f:
        vol = f["observables/axial_volume/value"][...]
        width = float(f["observables/axial_volume"].attrs["slice_width"])
        psteps = f["observables/axial_volume/step"][...]
        pos = f["particles/all/position/value"][...]
        fsteps = f["particles/all/position/step"][...]
        species = f["particles/all/species"][...].astype(int)
        diam = f["particles/all/diameter"][...]
        L = float(f["particles/all/box/edges"][2])
        names = [s.decode() for s in f["particles/all/species"].attrs["species_names"]]
    T, K, S = vol.shape
    check(T == 3 and list(psteps) == list(fsteps), "profiles at steps %s, frames at %s" % (psteps, fsteps))
    check(width == 1.0 and S == math.ceil(L), "the engine's slices: width %g, %d of a %g drum" % (width, S, L))

    # the engine's record against this test's volumes of its float32 frames
    worst = 0.0
    for t in range(T):
        z = pos[t, :, 2].astype(np.float64)
        mine = slab_volumes(z, diam, species, K, S, width)
        bound = rounding_bound(z, diam, species, K, S, width)
        excess = np.abs(mine - vol[t]) - bound
        check(np.all(excess <= 0), "frame %d: volumes off by more than the float32 rounding: %s"
              % (t, np.max(excess)))
        worst = max(worst, float(np.max(np.abs(mine - vol[t]))))
        check(abs(vol[t].sum() - mine.sum()) < 1e-9 * mine.sum(), "frame %d: total volume" % t)
    print("test_analyze_frames_only: recorded against the frames' volumes: largest difference %.3g d^3" % worst)

    frames = os.path.join(WORK, "frames.h5")
    frames_copy(run_h5, frames)
    with h5py.File(frames, "r") as f:
        check("observables" not in f, "the copy has no observables")
    note = "computes the axial profiles from its 3 frames"
    for cmd, cols in ((["spacetime"], {5, 6, 7}), (["profiles", "--at", 3, "--average", 3], {3, 4, 5}),
                      (["surface", "--species", names[0]], {4})):
        a = os.path.join(WORK, cmd[0] + "-rec")
        b = os.path.join(WORK, cmd[0] + "-frm")
        ra = analyze(cmd[0], run_h5, *cmd[1:], "-o", a)
        rb = analyze(cmd[0], frames, *cmd[1:], "-o", b)
        check(note not in ra.stderr and note in rb.stderr, "%s: the note: %r / %r" % (cmd[0], ra.stderr, rb.stderr))
        same_rows(rows_of(a + ".csv"), rows_of(b + ".csv"), cmd[0], cols)
        if cmd[0] == "profiles":   # the volume column: 6 significant digits
            for x, y in zip(rows_of(a + ".csv"), rows_of(b + ".csv")):
                check(abs(float(x[6]) - float(y[6])) <= 1e-5 * abs(float(x[6])) + 1e-9, "profiles volume %s vs %s"
                      % (x[6], y[6]))
        check(os.path.getsize(b + ".png") > 1000, "%s PNG of the frames" % cmd[0])
    a, b = os.path.join(WORK, "bands-rec"), os.path.join(WORK, "bands-frm")
    bargs = ["--contrast", 0, "--min-width", 0]
    ra = analyze("bands", run_h5, *bargs, "-o", a)
    rb = analyze("bands", frames, *bargs, "-o", b)
    check(note in rb.stderr, "bands: the note: %r" % rb.stderr)
    check(ra.stdout.replace(run_h5, "X").replace(a, "O") == rb.stdout.replace(frames, "X").replace(b, "O"),
          "bands: stdout differs:\n%s\n%s" % (ra.stdout, rb.stdout))
    check(open(a + ".csv").read().split("\n", 1)[1] == open(b + ".csv").read().split("\n", 1)[1],
          "bands: the CSVs differ beyond their first line")

    # no box: the slices span the first frame's reach
    nobox = os.path.join(WORK, "nobox.h5")
    frames_copy(run_h5, nobox, with_box=False)
    reach = float(np.max(pos[0, :, 2].astype(np.float64) + 0.5 * diam))
    out = os.path.join(WORK, "st-nobox")
    analyze("spacetime", nobox, "-o", out)
    rows = rows_of(out + ".csv")
    check(len(rows) == T * math.ceil(reach), "no box: %d rows, want %d x ceil(%g)" % (len(rows), T, reach))

    # neither frames nor profiles
    empty = os.path.join(WORK, "empty.h5")
    with h5py.File(empty, "w") as f:
        a = f.create_group("particles/all")
        a["species"] = np.zeros(2, dtype=np.int32)
        a["diameter"] = np.ones(2)
        a["position/value"] = np.zeros((0, 2, 3), dtype=np.float32)
        a["position/step"] = np.zeros(0, dtype=np.int64)
    for cmd in (["spacetime"], ["profiles", "--at", 1], ["surface", "--species", "species0"]):
        r = analyze(cmd[0], empty, *cmd[1:], "-o", os.path.join(WORK, "e"), status=2)
        check("needs observables/axial_volume" in r.stderr, "%s of an empty file: %r" % (cmd[0], r.stderr))
    print("test_analyze_frames_only: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()

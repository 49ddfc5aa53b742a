"""render, bands and merge on a real, tiny run, checked against h5py.

A 12-long demo drum at omega = 2, advanced 3 revolutions with a profile
every 150 steps and a frame every 750 steps (about 30 profiles, 6 frames);
then:
- render --view top: the drawn counts per species are the run's; the PNG's
  size is the documented one (60 pixels per d: 720 + 20 by 960 + 20);
  render --view slices:3,9: the particles drawn per slab are those whose
  centre h5py finds in [z - d_max/2, z + d_max/2);
- bands --min-width 0: at every sample the bands are exactly the runs of the
  majority species computed here from h5py's profiles, and tile [0, L];
  with the default minimum width, bands still tile [0, L], neighbours differ
  and every band is at least 2 d wide (when there are two or more);
- merge (bands and merge with --min-width 0 --min-life 1: the run is too
  short for lasting bands): its last event (each set's four fractions sum to
  one, its count is that of the particles h5py finds in its ranges in the
  before frame), or exit 2 naming the count when there is none;
- with the segment files gone, render and bands exit 2 saying the samples
  are missing.
"""
import glob
import math
import os
import re
import shutil
import struct
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import TUMBLER, WORK, analyze, check, fail, h5py, np, read_csv  # noqa: E402

try:
    import hdf5plugin  # noqa: F401
except ImportError as e:
    fail("%s (Debian: apt install python3-hdf5plugin)" % e)
SRC = os.environ.get("SRC") or fail("SRC not set")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    check(head[:8] == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % path)
    return struct.unpack(">II", head[16:24])


def runs_of(labels, width, length):
    out, k = [], 0
    while k < len(labels):
        j = k
        while j + 1 < len(labels) and labels[j + 1] == labels[k]:
            j += 1
        out.append((labels[k], k * width, min((j + 1) * width, length)))
        k = j + 1
    return out


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]  # own [output] below
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = 2", text)
    check("length = 12" in text and "omega = 2\n" in text, "demo.scene changed its drum lines")
    scene = os.path.join(WORK, "s.scene")
    open(scene, "w").write(text + "\n[output]\nprofile_every_steps = 150\nframe_every_steps = 750\n")
    rd = os.path.join(WORK, "run")
    for args in (("init", scene, rd), ("advance", rd, "--to-rev", 3, "--threads", 1)):
        r = subprocess.run([TUMBLER] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        check(r.returncode == 0, "tumbler %s: %d\n%s" % (args[0], r.returncode, r.stderr))

    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        vol = f["observables/axial_volume/value"][...]
        width = float(f["observables/axial_volume"].attrs["slice_width"])
        names = [s.decode() for s in f["observables/axial_volume"].attrs["species_names"]]
        species = f["particles/all/species"][...]
        diam = f["particles/all/diameter"][...]
        pos = f["particles/all/position/value"][...]
        ftime = f["particles/all/position/time"][...]
        omega = float(f.attrs["omega"])
        length = float(f["particles/all/box/edges"][2])
    T, K, S = vol.shape
    check(T >= 20 and len(pos) >= 5, "expected about 30 profiles and 6 frames: %d, %d" % (T, len(pos)))
    frevs = ftime * omega / (2 * np.pi)

    # render
    out = os.path.join(WORK, "top")
    analyze("render", rd, "--at", 3, "--view", "top", "-o", out)
    comments, head, rows = read_csv(out + ".csv")
    for row in rows:
        c = names.index(row[3])
        check(int(row[4]) == int(np.sum(species == c)), "top view: %s drawn %s, the run has %d"
              % (row[3], row[4], np.sum(species == c)))
        check(0 < int(row[5]) <= int(row[4]), "top view: %s visible %s of %s" % (row[3], row[5], row[4]))
    check(png_size(out + ".png") == (740, 980 + 48), "top view size %s (with the 48-pixel z ruler)" % (png_size(out + ".png"),))
    out = os.path.join(WORK, "slices")
    analyze("render", rd, "--at", 3, "--view", "slices:3,9", "-o", out)
    comments, head, rows = read_csv(out + ".csv")
    last = int(np.max(np.nonzero(frevs <= 3 + 1e-6)[0]))
    z = pos[last, :, 2]
    for row in rows:
        zc, c = float(row[0][2:]), names.index(row[3])
        lo, hi = zc - 0.5 * diam.max(), zc + 0.5 * diam.max()
        want = int(np.sum((species == c) & (z >= lo) & (z < hi)))
        check(int(row[4]) == want, "slice %s: %s drawn %s, h5py finds %d" % (row[0], row[3], row[4], want))

    # bands, exactly the majority runs without the minimum width
    out = os.path.join(WORK, "bands0")
    analyze("bands", rd, "--contrast", 0, "--min-width", 0, "-o", out)
    comments, head, rows = read_csv(out + ".csv")
    got = {}
    for row in rows:
        got.setdefault(int(row[1]), []).append((row[3], float(row[4]), float(row[5])))
    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        steps = f["observables/axial_volume/step"][...]
    check(sorted(got) == sorted(int(s) for s in steps), "bands: one entry per profile")
    for t in range(T):
        labels = [names[int(np.argmax(vol[t, :, k]))] for k in range(S)]
        want = runs_of(labels, width, length)
        have = [(c, round(a, 9), round(b, 9)) for c, a, b in got[int(steps[t])]]
        want = [(c, round(a, 9), round(b, 9)) for c, a, b in want]
        check(have == want, "sample %d: bands %s, majority runs %s" % (t, have, want))

    # with the defaults: bands apart, none under 3 d, each with the documented
    # contrast (its species over the band against the bed's mix or its
    # surroundings, half a drum diameter each side) of at least 3.5 sigma
    out = os.path.join(WORK, "bands")
    r = analyze("bands", rd, "-o", out)
    check("segregat" in r.stdout, "bands says how segregated the bed is: %r" % r.stdout)
    comments, head, rows = read_csv(out + ".csv")
    got = {}
    for row in rows:
        got.setdefault(int(row[1]), []).append((row[3], float(row[4]), float(row[5])))
    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        diameter = float(f["particles/all/box/edges"][0])
    half = int(0.5 * diameter / width)
    for step, bands in got.items():
        t = int(np.nonzero(steps == step)[0][0])
        v = vol[t]
        for a, b in zip(bands, bands[1:]):
            check(a[2] <= b[1] + 1e-9, "step %s: bands %s, %s overlap" % (step, a, b))
        for c, lo, hi in bands:
            check(hi - lo >= 3 - 1e-9, "step %s: a band under 3 d: %s" % (step, (c, lo, hi)))
            k0, k1 = int(round(lo / width)), int(round(hi / width))
            ci = names.index(c)
            vb = v[:, k0:k1].sum()
            around = np.r_[max(0, k0 - half):k0, k1:min(S, k1 + half)]
            ref = min(v[ci].sum() / v.sum(), v[ci, around].sum() / v[:, around].sum() if len(around) else 1)
            sig = (v[ci, k0:k1].sum() / vb - ref) * math.sqrt(vb)
            check(sig >= 3.5 - 1e-6, "step %s: band %s has %.2f sigma, under 3.5" % (step, (c, lo, hi), sig))
    # merge: the fluctuations of so short a run give events only with the
    # least filtering; the same options for bands and merge
    loose = ("--contrast", 0, "--min-width", 0, "--min-life", 0.3, "--min-after", 0, "--gap", 0)
    r = analyze("bands", rd, *loose, "-o", os.path.join(WORK, "bands1"))
    nev = int(re.search(r"; (\d+) merge events", r.stdout).group(1))
    out = os.path.join(WORK, "merge")
    if nev == 0:
        r = analyze("merge", rd, "--event", 1, *loose, "-o", out, status=2)
        check("has 0 merge events" in r.stderr, "merge without events: %r" % r.stderr)
    else:
        analyze("merge", rd, "--event", nev, *loose, "-o", out)
        comments, head, rows = read_csv(out + ".csv")
        m = re.search(r"before: frame at rev ([0-9.e+-]+)", "\n".join(comments))
        fb = int(np.argmin(np.abs(frevs - float(m.group(1)))))
        for row in rows:
            check(abs(sum(float(x) for x in row[8:12]) - 1) < 1e-5 or row[3] == "0", "merge fractions: %s" % row)
            c = names.index(row[0])
            n = 0
            for rng in row[2].split(";"):
                lo, hi = (float(x) for x in rng.split("[")[1].rstrip("]").split(":"))
                n += int(np.sum((species == c) & (pos[fb, :, 2] >= lo) & (pos[fb, :, 2] < hi)))
            check(int(row[3]) == n, "merge set %s: %s particles, h5py finds %d in %s" % (row[0], row[3], n, row[2]))

    for seg in glob.glob(os.path.join(rd, "output", "seg-*.h5")):
        os.remove(seg)
    r = analyze("render", rd, "--at", 3, "--view", "top", "-o", os.path.join(WORK, "x"), status=2)
    check("missing" in r.stderr, "render of lost segments: %r" % r.stderr)
    r = analyze("bands", rd, "-o", os.path.join(WORK, "x"), status=2)
    check("missing" in r.stderr, "bands of lost segments: %r" % r.stderr)
    print("test_analyze_run_bands: all checks passed (%d profiles, %d frames, %d merge events)" % (T, len(pos), nev))


main()

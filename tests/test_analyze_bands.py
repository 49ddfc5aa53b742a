"""tumbler-analyze bands and merge on synthetic runs with known answers.

Profiles hold 135 d^3 of solid per 1-d slice (as the D = 30 validation
drum), so a band's contrast in noise units (docs/analysis.md, "bands") is
computed here from the built volumes.

- A banded profile series (60 slices of width 1): s 0-12 (with a one-slice b
  blip at 5-6, absorbed by the minimum width), m 12-20, b 20-32, m 32-36,
  s 36-48, b 48-60: six bands with those bounds at every sample; eight with
  --min-width 0; none with --contrast 0 --species-threshold 0.9.
- Noise is not a band: a mixed bed with Gaussian noise of 0.5/sqrt(V) per
  slice (half the documented noise) over 200 samples: no band, no merge,
  "not yet segregated"; a weak broad band (b +0.1 over 20 slices, 5.2
  sigma by the formula) is found, the same 3 slices wide (2 sigma) is not.
- A merge: s 0-6 | b 6-16 | m 16-(22+k) | s (22+k)-(32-k) | m (32-k)-38 |
  b 38-48 | s 48-60 with k = max(0, t - 10) at samples t = 0..13, the s band
  (2 d wide from t = 14, under the minimum width 3) gone from revolution 15:
  one event, at revolution 15, z = 27, m bands merged, s [25:29] vanished;
  frames at revolutions 10 and 30 whose particles were placed so that the
  tracked fractions are known (m: only the inner halves 19-22 and 32-35 of
  its bands count).
- A flicker: s 0-10 | b 10-20 | s 20-30 | b 30-40 | s 40-60, whose middle s
  band is gone at revolutions 7-8, back at 9-12 and gone for good from 13
  (30 samples): it keeps one id through the gap and the merge is counted
  once, at 13; with --gap 0 --min-after 0 --min-life 0 (no following) both
  vanishings are events; with --min-after 20 none, one unconfirmed.
- Bad input: --event beyond the count, no profiles, no frames, wrong shape,
  an empty run, --z not spanning a merge: exit 2 with a message.
"""
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import analyze, check, h5py, names_attr, read_csv, read_png, NAMES, WORK, np  # noqa: E402

SP = {"b": 0, "m": 1, "s": 2}


SCALE = 30.0   # 4.5 * 30 = 135 d^3 per slice


def profile(layout, S=60):
    """Volumes (K, S): the layout's species holds 3, the others 1 and 0.5 (x SCALE)."""
    if isinstance(layout, np.ndarray):
        return layout
    v = np.zeros((3, S))
    for lo, hi, c in layout:
        for k in range(lo, hi):
            v[:, k] = 1.0
            v[(SP[c] + 1) % 3, k] = 0.5
            v[SP[c], k] = 3.0
    return v * SCALE


def write_run(path, layouts, frames=None, species=None, frame_revs=None):
    T = len(layouts)
    with h5py.File(path, "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * math.pi            # one revolution per time unit
        f.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        f.create_dataset("particles/all/box/edges", data=np.array([10.0, 10.0, 60.0]))
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = 1.0
        g.attrs["nslices"] = 60
        names_attr(g, NAMES)
        g["value"] = np.array([profile(l) for l in layouts]).reshape((T, 3, 60))
        g["step"] = np.arange(1, T + 1, dtype=np.int64) * 100
        g["time"] = np.arange(1, T + 1, dtype=np.float64)
        if frames is not None:
            a = f["particles/all"]
            a["species"] = np.asarray(species, dtype=np.int32)
            names_attr(a["species"], NAMES)
            a["diameter"] = np.ones(len(species))
            a["position/value"] = np.asarray(frames, dtype=np.float32)
            a["position/step"] = np.asarray(frame_revs, dtype=np.int64) * 100
            a["position/time"] = np.asarray(frame_revs, dtype=np.float64)


def bands_at(rows, rev):
    return [(r[3], float(r[4]), float(r[5])) for r in rows if abs(float(r[0]) - rev) < 1e-9]


def test_banded():
    layout = [(0, 5, "s"), (5, 6, "b"), (6, 12, "s"), (12, 20, "m"), (20, 32, "b"), (32, 36, "m"),
              (36, 48, "s"), (48, 60, "b")]
    path = os.path.join(WORK, "banded.h5")
    write_run(path, [layout] * 3)
    out = os.path.join(WORK, "banded")
    r = analyze("bands", path, "-o", out)
    for suffix in (".png", ".csv", "-events.csv"):
        check("wrote %s%s" % (out, suffix) in r.stdout, "bands did not say it wrote %s%s: %r" % (out, suffix, r.stdout))
    check("6 bands at the first, 6 at the last" in r.stdout and "0 merge events" in r.stdout,
          "banded summary: %r" % r.stdout)
    comments, head, rows = read_csv(out + ".csv")
    check(head == ["revolution [rev]", "step [1]", "band [1]", "species", "z_lo [d]", "z_hi [d]", "width [d]"],
          "bands CSV header %s" % head)
    want = [("s", 0, 12), ("m", 12, 20), ("b", 20, 32), ("m", 32, 36), ("s", 36, 48), ("b", 48, 60)]
    for rev in (1, 2, 3):
        check(bands_at(rows, rev) == want, "bands at rev %d: %s, built %s" % (rev, bands_at(rows, rev), want))
    ids = [r[2] for r in rows]
    check(ids[:6] == ids[6:12] == ids[12:], "band ids not kept from sample to sample: %s" % ids)
    check(all(abs(float(r[6]) - (float(r[5]) - float(r[4]))) < 1e-9 for r in rows), "width = z_hi - z_lo")
    comments, head, ev = read_csv(out + "-events.csv")
    check(ev == [], "events in a static pattern: %s" % ev)

    analyze("bands", path, "--min-width", 0, "-o", out)
    comments, head, rows = read_csv(out + ".csv")
    check(len(bands_at(rows, 1)) == 8 and bands_at(rows, 1)[1] == ("b", 5, 6),
          "min width 0 keeps the blip: %s" % bands_at(rows, 1))
    r = analyze("bands", path, "--contrast", 0, "--species-threshold", 0.9, "-o", out)
    check("0 bands at the first" in r.stdout, "threshold 0.9 (slices hold 3/4.5 = 0.67): %r" % r.stdout)
    r = analyze("bands", path, "--contrast", 0, "-o", out)
    check("6 bands at the first" in r.stdout, "plain majority bands: %r" % r.stdout)


def noisy_bed(rng, T, S=60, V=135.0, amp=0.5, band=None):
    """T profiles of a mixed bed (1/3 each) with Gaussian noise amp/sqrt(V)
    on each fraction; band = (lo, hi, excess of b) adds a b-rich stretch."""
    out = []
    for _ in range(T):
        phi = np.full((3, S), 1 / 3) + rng.normal(0, amp / math.sqrt(V), (3, S))
        if band:
            phi[0, band[0]:band[1]] += band[2]
            phi[1:, band[0]:band[1]] -= band[2] / 2
        phi = np.clip(phi, 0.01, None)
        out.append(phi / phi.sum(0) * V)
    return out


def contrast_sigma(vol, lo, hi, c, half=5):
    """The documented contrast of species c over slices lo..hi-1, against the bed's
    mix or the surroundings (half a drum diameter, 5 d here, each side), in noise units."""
    mix = vol[c].sum() / vol.sum()
    vb = vol[:, lo:hi].sum()
    around = np.r_[max(0, lo - half):lo, hi:min(vol.shape[1], hi + half)]
    local = vol[c, around].sum() / vol[:, around].sum()
    return (vol[c, lo:hi].sum() / vb - min(mix, local)) / (1.0 / math.sqrt(vb))


def test_noise():
    rng = np.random.default_rng(7)
    path = os.path.join(WORK, "noise.h5")
    write_run(path, noisy_bed(rng, 200))
    out = os.path.join(WORK, "noise")
    r = analyze("bands", path, "-o", out)
    check("0 bands at the first, 0 at the last (min 0, max 0); 0 merge events" in r.stdout,
          "noise of half the documented level makes bands: %r" % r.stdout)
    check("not yet segregated" in r.stdout, "the mixed bed is not said to be unsegregated: %r" % r.stdout)
    # the same noise with the old plain-majority rules: many "bands" and merges
    r = analyze("bands", path, "--contrast", 0, "-o", out)
    check(int(re.search(r"\(min (\d+), max", r.stdout).group(1)) >= 2, "plain majority runs on noise: %r" % r.stdout)

    for lo, hi, found in ((20, 40, True), (28, 31, False)):
        layouts = noisy_bed(rng, 5, band=(lo, hi, 0.1))
        sig = min(contrast_sigma(v, lo, hi, 0) for v in layouts)
        check((sig > 4.0) == found, "built b stretch %d..%d: %.1f sigma" % (lo, hi, sig))
        write_run(path, layouts)
        analyze("bands", path, "-o", out)
        rows = read_csv(out + ".csv")[2]
        b = [(float(x[4]), float(x[5])) for x in rows if x[3] == "b"]
        if found:
            check(len(b) == 5 and all(abs(a - lo) <= 2 and abs(z - hi) <= 2 for a, z in b),
                  "b +0.1 over %d..%d (%.1f sigma): bands %s" % (lo, hi, sig, b))
        else:
            sig = max(contrast_sigma(v, lo, hi, 0) for v in layouts)
            check(b == [], "b +0.1 over %d..%d (%.1f sigma, under 3.5): bands %s" % (lo, hi, sig, b))


def merge_layout(t):
    k = max(0, t - 10)
    if k < 5:
        return [(0, 6, "s"), (6, 16, "b"), (16, 22 + k, "m"), (22 + k, 32 - k, "s"), (32 - k, 38, "m"),
                (38, 48, "b"), (48, 60, "s")]
    return [(0, 6, "s"), (6, 16, "b"), (16, 38, "m"), (38, 48, "b"), (48, 60, "s")]


def spread(n, lo, hi):
    return [lo + (i + 0.5) * (hi - lo) / n for i in range(n)]


def merge_frames():
    """Particles (species, z before, z after); the tracked ones' destinations
    are chosen so that the fractions are known."""
    parts = []
    # m, outer halves of its bands (16-19, 35-38): not tracked
    parts += [("m", z, 30.0) for z in spread(10, 16, 19) + spread(10, 35, 38)]
    # m, inner halves (19-22, 32-35): 20 tracked: 14 merged (16-38), 4 left (b 6-16), 2 right (b 38-48)
    dest = spread(14, 16, 38) + spread(4, 6, 16) + spread(2, 38, 48)
    parts += [("m", zb, za) for zb, za in zip(spread(10, 19, 22) + spread(10, 32, 35), dest)]
    # s of the vanishing band (22-32): 40: 20 merged, 6 left, 6 right, 8 elsewhere (s 0-6, 48-60)
    dest = spread(20, 16, 38) + spread(6, 6, 16) + spread(6, 38, 48) + spread(4, 0, 6) + spread(4, 48, 60)
    parts += [("s", zb, za) for zb, za in zip(spread(40, 22, 32), dest)]
    # the rest stays put: b bands, outer s bands
    parts += [("b", z, z) for z in spread(10, 6, 16) + spread(10, 38, 48)]
    parts += [("s", z, z) for z in spread(10, 0, 6) + spread(10, 48, 60)]
    species = [SP[c] for c, _, _ in parts]
    before = [(0.0, -3.0, zb) for _, zb, _ in parts]
    after = [(0.0, -3.0, za) for _, _, za in parts]
    return species, [before, after]


def test_merge():
    path = os.path.join(WORK, "merging.h5")
    species, frames = merge_frames()
    write_run(path, [merge_layout(t) for t in range(30)], frames, species, [10, 30])
    out = os.path.join(WORK, "merging")
    r = analyze("bands", path, "-o", out)
    check("7 bands at the first, 5 at the last" in r.stdout and "1 merge events" in r.stdout,
          "merging summary: %r" % r.stdout)
    comments, head, ev = read_csv(out + "-events.csv")
    check(head[:8] == ["event [1]", "revolution [rev]", "revolution_before [rev]", "step [1]", "z [d]",
                       "z_lo [d]", "z_hi [d]", "species"] and head[-2:] == ["vanished", "kind"], "events header %s" % head)
    check(len(ev) == 1, "one merge event expected: %s" % ev)
    e = ev[0]
    check(e[0] == "1" and float(e[1]) == 15 and float(e[2]) == 14 and float(e[4]) == 27 and e[7] == "m",
          "event: %s; want revolution 15 (after 14), z 27, m bands" % e)
    check(float(e[5]) == 16 and float(e[6]) == 38, "event extent %s..%s, want 16..38" % (e[5], e[6]))
    check(e[11].startswith("s#") and e[11].endswith("[25:29]") and ";" not in e[11], "vanished %s" % e[11])
    check(e[8] != e[9] and e[10] in (e[8], e[9]), "merged band keeps one of the ids: %s" % e)
    check(e[12] == "merge", "two bands that met: kind merge: %s" % e)
    check(any(l.startswith("merge 1 at rev 15") and "z 27" in l for l in r.stdout.splitlines()),
          "merge event line on stdout: %r" % r.stdout)

    want = {"m": ("merging", 20, (0.7, 0.2, 0.1, 0.0)), "s": ("vanishing", 40, (0.5, 0.15, 0.15, 0.2))}
    for args, tag in ((["--event", 1], "event"), (["--from", 10, "--to", 30, "--z", "16,38"], "explicit")):
        out = os.path.join(WORK, "m-" + tag)
        r = analyze("merge", path, *args, "-o", out)
        comments, head, rows = read_csv(out + ".csv")
        check(head[:4] == ["species", "role", "tracked_ranges", "particles [1]"] and head[11] == "frac_elsewhere [1]",
              "merge CSV header %s" % head)
        got = {row[0]: row for row in rows}
        check(sorted(got) == ["m", "s"], "%s: tracked sets %s, want m and s" % (tag, sorted(got)))
        for c, (role, n, fr) in want.items():
            row = got[c]
            check(row[1] == role and int(row[3]) == n, "%s: %s set %s, want %s of %d" % (tag, c, row, role, n))
            f = tuple(float(x) for x in row[8:12])
            check(max(abs(a - b) for a, b in zip(f, fr)) < 1e-6, "%s: %s fractions %s, built %s" % (tag, c, f, fr))
        check("[19:22]" in got["m"][2] and "[32:35]" in got["m"][2], "m inner halves: %s" % got["m"][2])
        for name in ("before-all", "after-all", "before-m", "after-m", "before-s", "after-s"):
            png = "%s-%s.png" % (out, name)
            check("wrote " + png in r.stdout and os.path.getsize(png) > 1000, "%s: no %s" % (tag, png))
        check("wrote %s.csv" % out in r.stdout, "merge wrote line for the CSV: %r" % r.stdout)
    # the set images draw only the set: 20 pixels per d along the drum (1200 / 60),
    # 10 of margin; spheres of radius 10 pixels; marks and outline are not spheres,
    # nor is the z ruler under the drum (from 2 rows below it: the last 48 + 10 rows)
    flat = {(24, 24, 28), (110, 110, 120), (70, 110, 160)}
    for name, ranges in (("before-s", [(22, 32)]), ("before-m", [(19, 22), (32, 35)])):
        w, h, px = read_png("%s-%s.png" % (out, name))
        cols = sorted({x for row in px[:h - 58] for x, c in enumerate(row) if c not in flat})
        inside = [any(10 + (lo - 0.5) * 20 <= x <= 10 + (hi + 0.5) * 20 for lo, hi in ranges) for x in cols]
        check(cols and all(inside), "%s: sphere pixels outside z %s: columns %s..%s"
              % (name, ranges, cols[:1], cols[-1:]))
    w, h, px = read_png("%s-after-all.png" % out)
    marks = sorted({x for x, c in enumerate(px[20]) if c == (70, 110, 160)})   # x = 4.5: no sphere there
    check(all(any(abs(x - (10 + z * 20)) <= 1 for x in marks) for z in (6, 16, 38, 48)),
          "after-all: marks at the merged band and its neighbours (z 6, 16, 38, 48): columns %s" % marks)

    # bad input
    r = analyze("merge", path, "--event", 2, "-o", out, status=2)
    check("has 1 merge event" in r.stderr, "--event beyond the count: %r" % r.stderr)
    r = analyze("merge", path, "--from", 10, "--to", 30, "--z", "0,12", "-o", out, status=2)
    check("must be two of one species" in r.stderr, "--z spanning no merge: %r" % r.stderr)
    noframes = os.path.join(WORK, "noframes.h5")
    write_run(noframes, [merge_layout(t) for t in range(30)])
    r = analyze("merge", noframes, "--event", 1, "-o", out, status=2)
    check("needs frames" in r.stderr, "merge without frames: %r" % r.stderr)
    for cmd in ("bands", "merge"):
        r = analyze(cmd, "--help")
        check(r.stdout.startswith("usage: tumbler-analyze " + cmd), "%s --help: %r" % (cmd, r.stdout))
    analyze("merge", path, "-o", out, status=1)                                  # neither form
    analyze("merge", path, "--event", 1, "--from", 1, "-o", out, status=1)
    analyze("merge", path, "--from", 5, "--to", 2, "--z", "1,2", "-o", out, status=1)
    analyze("merge", path, "--event", 0, "-o", out, status=1)


def test_merge_gap():
    """After the merge the right b band has drawn back to 42-48: slices 38-42
    hold no band; what lands there is counted in the right gap."""
    def layout(t):
        if t < 15:
            return merge_layout(t)
        v = profile([(0, 6, "s"), (6, 16, "b"), (16, 38, "m"), (42, 48, "b"), (48, 60, "s")])
        # 4 d of s-rich bed with next to no solid: a run of s (not absorbed:
        # 4 d is wide enough), but its excess is far under the sampling
        # noise of 0.4 d^3 of solid: mixed bed, no band
        v[:, 38:42] = 0.01
        v[SP["s"], 38:42] = 0.08
        return v
    path = os.path.join(WORK, "merging-gap.h5")
    species, frames = merge_frames()
    write_run(path, [layout(t) for t in range(30)], frames, species, [10, 30])
    out = os.path.join(WORK, "m-gap")
    r = analyze("merge", path, "--from", 10, "--to", 30, "--z", "16,38", "-o", out)
    comments, head, rows = read_csv(out + ".csv")
    check(head[4:8] == ["in_merged [1]", "in_left [1]", "in_right [1]", "elsewhere [1]"] and
          head[12:] == ["in_gap_left [1]", "in_gap_right [1]", "frac_gap_left [1]", "frac_gap_right [1]"],
          "merge CSV header %s" % head)
    check(any("right neighbour: b" in c and "z 42..48" in c for c in comments), "right neighbour: %s" % comments)
    got = {row[0]: [int(x) for x in row[3:8] + row[12:14]] for row in rows}
    # s (40): 20 merged, 6 left, 4 in b 42-48, 10 elsewhere of which 2 (z 38.8, 40.5) in the gap
    # m (20): 14 merged, 4 left, 1 right (z 45.5), 1 elsewhere, in the gap (z 40.5)
    check(got.get("s") == [40, 20, 6, 4, 10, 0, 2], "s counts %s, built [40, 20, 6, 4, 10, 0, 2]" % got.get("s"))
    check(got.get("m") == [20, 14, 4, 1, 1, 0, 1], "m counts %s, built [20, 14, 4, 1, 1, 0, 1]" % got.get("m"))
    check(r.stdout.count("0.050 in the gaps beside the merged band") == 2, "gaps on stdout: %r" % r.stdout)


def test_two_merges():
    """Three b bands, the s bands between them narrowing one after the other
    (under 3 d at revolutions 14 and 29), with the noise of test_noise on
    every fraction: both merges, each at its revolution and place."""
    rng = np.random.default_rng(11)

    def lay(t):
        k1, k2 = min(5, max(0, t - 9)), min(5, max(0, t - 24))
        out = [(0, 5, "s"), (5, 15 + k1, "b")]
        if k1 < 4:
            out.append((15 + k1, 25 - k1, "s"))
        out.append((25 - k1 if k1 < 4 else 15 + k1, 35 + k2, "b"))
        if k2 < 4:
            out.append((35 + k2, 45 - k2, "s"))
        out += [(45 - k2 if k2 < 4 else 35 + k2, 55, "b"), (55, 60, "s")]
        return out
    vols = []
    for t in range(45):
        v = profile(lay(t))
        phi = v / v.sum(0) + rng.normal(0, 0.5 / math.sqrt(135), v.shape)
        phi = np.clip(phi, 0.001, None)
        vols.append(phi / phi.sum(0) * 135)
    path = os.path.join(WORK, "two.h5")
    write_run(path, vols)
    out = os.path.join(WORK, "two")
    r = analyze("bands", path, "-o", out)
    ev = read_csv(out + "-events.csv")[2]
    got = [(float(e[1]), float(e[4]), e[7], e[11].split("#")[0], e[11].split("[")[1]) for e in ev]
    check(got == [(14.0, 20.0, "b", "s", "18:22]"), (29.0, 40.0, "b", "s", "38:42]")],
          "two merges (rev 14 at z 20, rev 29 at z 40, the s bands [18, 22] and [38, 42] vanished): %s\n%s"
          % (got, r.stdout))


def test_flicker():
    whole = [(0, 10, "s"), (10, 40, "b"), (40, 60, "s")]
    split = [(0, 10, "s"), (10, 20, "b"), (20, 30, "s"), (30, 40, "b"), (40, 60, "s")]
    layouts = [split] * 6 + [whole] * 2 + [split] * 4 + [whole] * 18
    path = os.path.join(WORK, "confirm.h5")
    write_run(path, layouts)
    out = os.path.join(WORK, "confirm")
    r = analyze("bands", path, "-o", out)
    check("1 merge events" in r.stdout and "merge 1 at rev 13" in r.stdout and "rev 7 (after" not in r.stdout,
          "the flicker's merge counted once, at its last vanishing: %r" % r.stdout)
    comments, head, ev = read_csv(out + "-events.csv")
    check(len(ev) == 1 and ev[0][0] == "1" and float(ev[0][1]) == 13 and float(ev[0][4]) == 25,
          "final event row: %s" % ev)
    rows = read_csv(out + ".csv")[2]
    mid = {int(float(x[0])): x[2] for x in rows if x[3] == "s" and float(x[4]) == 20}
    check(sorted(mid) == [1, 2, 3, 4, 5, 6, 9, 10, 11, 12] and len(set(mid.values())) == 1,
          "the flickering s band keeps one id through its gap: %s" % mid)
    check(ev[0][11] == "s#%s[20:30]" % mid[1], "vanished: %s" % ev[0][11])
    check(any("min after 10 rev, gap 10 rev" in c for c in read_csv(out + ".csv")[0]), "the CSV records the options")
    r = analyze("bands", path, "--gap", 0, "--min-after", 0, "--min-life", 0, "-o", out)
    check("2 merge events" in r.stdout and "merge 1 at rev 7" in r.stdout and "merge 2 at rev 13" in r.stdout,
          "without following the gap, both vanishings: %r" % r.stdout)
    r = analyze("bands", path, "--min-after", 20, "-o", out)
    check("0 merge events" in r.stdout and "1 more merges" in r.stdout and "not yet confirmed" in r.stdout,
          "--min-after 20: the merge too close to the end: %r" % r.stdout)
    analyze("bands", path, "--min-after", -1, "-o", out, status=1)
    analyze("bands", path, "--gap", "x", "-o", out, status=1)
    analyze("bands", path, "--contrast", -1, "-o", out, status=1)


def test_bad_input():
    out = os.path.join(WORK, "bad")
    frames_only = os.path.join(WORK, "frames_only.h5")
    with h5py.File(frames_only, "w") as f:
        a = f.create_group("particles/all")
        a["species"] = np.zeros(2, dtype=np.int32)
        a["diameter"] = np.ones(2)
        a["position/value"] = np.zeros((0, 2, 3), dtype=np.float32)   # no frames to compute profiles from
        a["position/step"] = np.zeros(0, dtype=np.int64)
    r = analyze("bands", frames_only, "-o", out, status=2)
    check("needs observables/axial_volume" in r.stderr, "bands without profiles: %r" % r.stderr)
    shape = os.path.join(WORK, "bandshape.h5")
    with h5py.File(shape, "w") as f:
        f["observables/axial_volume/value"] = np.zeros((2, 60))
    r = analyze("bands", shape, "-o", out, status=2)
    check("T x K x S" in r.stderr, "wrong shape: %r" % r.stderr)
    empty = os.path.join(WORK, "bandempty.h5")
    write_run(empty, [])
    r = analyze("bands", empty, "-o", out, status=2)
    check("no samples" in r.stderr, "empty run: %r" % r.stderr)
    r = analyze("bands", os.path.join(WORK, "nonexistent.h5"), "-o", out, status=2)
    analyze("bands", empty, "--min-width", "x", "-o", out, status=1)
    analyze("bands", empty, "--species-threshold", 2, "-o", out, status=1)
    analyze("bands", os.path.join(WORK, "banded.h5"), "-o", "/nonexistent/dir/x", status=3)


def main():
    test_banded()
    test_merge()
    test_merge_gap()
    test_noise()
    test_two_merges()
    test_flicker()
    test_bad_input()
    print("test_analyze_bands: all checks passed")


main()

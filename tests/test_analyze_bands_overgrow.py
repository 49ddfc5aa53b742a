"""tumbler-analyze bands: the second kind of merge, a band that fades into
the mixed bed and a neighbour of its species grows over the gap to its
place ("overgrow", docs/analysis.md, "bands"), on synthetic runs with known
answers; and a band that fades with no neighbour growing over it ("vanished
band", not a merge).

Profiles of 60 slices of 135 d^3 (as test_analyze_bands.py). A band slice
holds its species at 2/3 of the volume; a mixed slice ("x") holds the mix of
the banded slices (so the bed's mix is that mix) with m 0.02 over it and b,
s 0.01 under: labelled m, but (0.02 * sqrt(135 w) < 3.5 for any w here) no
band. Revolution r is sample r (one profile per revolution, from 1).

- Overgrow, lower neighbour: s 0-6 | b 6-20 (N) | s 20-28 | b 28-38 (F) |
  s 38-60; F is mixed bed from revolution 11, the s band between from 15;
  from 19 N grows 2 d per revolution, to z 26 at 21 (2 d short of F's
  place at 28: narrower than the minimum width 3, so no band could be
  between) and stops at 34 (F's upper part stays mixed, as an m margin
  would): one event of kind overgrow at revolution 21 (before: 10, F's
  last), z 24 (the middle of the gap between N and F at F's last sample),
  z_lo 6, z_hi 38, b, the s band [20:28] vanished, merged = N; the same
  mirrored (z -> 60 - z): at 21, z 36. With half the documented noise on
  every fraction: one event, revolution 21 +- 1, z 24 +- 1. `merge --event
  1` names the frames it needs (at or before 10, at or after 32), and with
  frames there whose particles were placed finds the placed fractions
  (b of N and F: 26/30 in the merged band, 4/30 elsewhere; s of the band
  between: 0.5, 0.25 left, 0.25 right). F back for two
  revolutions (a blip, under min_life) at 21-22 and N growing from 25: one
  event, at 27.
- Fade without overgrow: F fades at 11, the s band between stays: no merge,
  one vanished band, b [28:38] last seen at revolution 10.
- An overgrow that retreats (N back to 20 from 26): no merge; F and the s
  band between are vanished bands; one that covers the place for 15
  revolutions (21-35) and then leaves it for good (to 60): no merge, F a
  vanished band. One that gets there 6 revolutions before
  the end: no event, one not yet confirmed.
- F's place taken by a new b band (from 22, F unseen for more than the
  gap) which N then meets (an ordinary merge, at 27, the s band between
  under 3 d): exactly one event, of kind merge, at 27; not counted twice.
- Noise only: a mixed bed with half the documented noise, 200 revolutions,
  and a static banded pattern with the full documented noise: no event, no
  vanished band.
"""
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import WORK, analyze, check, h5py, names_attr, read_csv, NAMES, np  # noqa: E402

SP = {"b": 0, "m": 1, "s": 2}
S, V = 60, 135.0


def volumes(layout):
    """Volumes (3, S) of a layout [(lo, hi, species or 'x')]."""
    phi = np.zeros((3, S))
    mixed = np.zeros(S, dtype=bool)
    for lo, hi, c in layout:
        for k in range(lo, hi):
            if c == "x":
                mixed[k] = True
                continue
            phi[:, k] = 1 / 6
            phi[SP[c], k] = 2 / 3
    if mixed.any():
        banded = ~mixed
        mix = phi[:, banded].sum(1) / banded.sum() if banded.any() else np.full(3, 1 / 3)
        phi[:, mixed] = (mix + np.array([-0.01, 0.02, -0.01]))[:, None]
    return phi * V


def write_run(path, vols, frames=None):
    T = len(vols)
    with h5py.File(path, "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * math.pi            # one revolution per time unit
        f.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        f.create_dataset("particles/all/box/edges", data=np.array([10.0, 10.0, float(S)]))
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = 1.0
        g.attrs["nslices"] = S
        names_attr(g, NAMES)
        g["value"] = np.array(vols).reshape((T, 3, S))
        g["step"] = np.arange(1, T + 1, dtype=np.int64) * 100
        g["time"] = np.arange(1, T + 1, dtype=np.float64)
        if frames is not None:
            species, revs, zs = frames
            a = f["particles/all"]
            a["species"] = np.asarray(species, dtype=np.int32)
            names_attr(a["species"], NAMES)
            a["diameter"] = np.ones(len(species))
            a["position/value"] = np.array([[(0.0, -3.0, z) for z in zz] for zz in zs], dtype=np.float32)
            a["position/step"] = np.asarray(revs, dtype=np.int64) * 100
            a["position/time"] = np.asarray(revs, dtype=np.float64)


def noisy(vols, rng, amp):
    out = []
    for v in vols:
        phi = v / v.sum(0) + rng.normal(0, amp / math.sqrt(V), v.shape)
        phi = np.clip(phi, 0.001, None)
        out.append(phi / phi.sum(0) * V)
    return out


def mirror(layout):
    return [(S - hi, S - lo, c) for lo, hi, c in layout]


def overgrow_layout(r, top=34, retreat=None, start=18, blip=()):
    """N = b 6-e(r); F = b 28-38 until 10 (and at the revolutions in blip);
    the s band 20-28 until 14; the rest mixed. N grows from start + 1."""
    if r <= 10:
        return [(0, 6, "s"), (6, 20, "b"), (20, 28, "s"), (28, 38, "b"), (38, 60, "s")]
    e = 20 if r <= start else min(20 + 2 * (r - start), top)
    if retreat is not None and r >= retreat:
        e = 20
    out = [(0, 6, "s"), (6, e, "b")]
    if r in blip:
        out += [(e, 28, "x"), (28, 38, "b")]
    else:
        out += [(20, 28, "s"), (28, 38, "x")] if r <= 14 else [(e, 38, "x")]
    return out + [(38, 60, "s")]


def reborn_layout(r):
    """F fades at 11; a new b band in its place from 22 (F unseen for more than
    the gap); N grows from 25 and meets it at 27 (the s band between under 3 d)."""
    if r <= 10:
        return [(0, 6, "s"), (6, 20, "b"), (20, 28, "s"), (28, 38, "b"), (38, 60, "s")]
    if r <= 21:
        return [(0, 6, "s"), (6, 20, "b"), (20, 28, "s"), (28, 38, "x"), (38, 60, "s")]
    e = 20 if r <= 24 else min(20 + 2 * (r - 24), 28)
    mid = [(e, 28, "s")] if e < 28 else []
    return [(0, 6, "s"), (6, e, "b")] + mid + [(28, 38, "b"), (38, 60, "s")]


def run(name, vols, *opts, frames=None):
    path = os.path.join(WORK, name + ".h5")
    write_run(path, vols, frames)
    out = os.path.join(WORK, name)
    r = analyze("bands", path, "-o", out, *opts)
    comments, head, ev = read_csv(out + "-events.csv")
    return r, head, ev


def nevents(r):
    return int(re.search(r"; (\d+) merge events", r.stdout).group(1))


def vanished_lines(r):
    return [l for l in r.stdout.splitlines() if l.startswith("vanished band")]


def test_overgrow():
    T = 40
    for tag, flip, z in (("lower", False, 24.0), ("upper", True, 36.0)):
        lays = [overgrow_layout(r) for r in range(1, T + 1)]
        if flip:
            lays = [mirror(l) for l in lays]
        r, head, ev = run("overgrow-" + tag, [volumes(l) for l in lays])
        check(head[-1] == "kind", "events CSV: the last column is the kind: %s" % head)
        check(nevents(r) == 1 and len(ev) == 1, "%s: one merge event expected: %r\n%s" % (tag, ev, r.stdout))
        e = ev[0]
        zlo, zhi = (6.0, 38.0) if not flip else (22.0, 54.0)
        check(float(e[1]) == 21 and float(e[2]) == 10 and float(e[4]) == z and e[7] == "b" and e[-1] == "overgrow",
              "%s: event %s; want revolution 21 (before 10), z %g, b, overgrow" % (tag, e, z))
        check(float(e[5]) == zlo and float(e[6]) == zhi, "%s: extent %s..%s, want %g..%g" % (tag, e[5], e[6], zlo, zhi))
        want_v = "[20:28]" if not flip else "[32:40]"
        check(e[11].startswith("s#") and e[11].endswith(want_v) and ";" not in e[11], "%s: vanished %s" % (tag, e[11]))
        grown = e[9] if flip else e[8]
        check(e[8] != e[9] and e[10] == grown, "%s: the neighbour that grew is the merged band: %s" % (tag, e))
        check(any(l.startswith("merge 1 at rev 21") and "overgrow" in l for l in r.stdout.splitlines()),
              "%s: the event line says overgrow: %r" % (tag, r.stdout))
        check(vanished_lines(r) == [], "%s: F is the event's, not a vanished band: %r" % (tag, r.stdout))

    # merge on it: without frames it names the frames it needs (before: the
    # last sample with the s band at its widest and both b bands, 10; after:
    # the merge (21) plus as long again, 32); with frames at 10 and 32 whose
    # particles were placed, the fractions placed
    path = os.path.join(WORK, "overgrow-lower.h5")
    r = analyze("merge", path, "--event", 1, "-o", os.path.join(WORK, "og-m"), status=2)
    check("needs frames" in r.stderr and "at or before rev 10 and one at or after 32" in r.stderr,
          "merge without frames names the frames it needs: %r" % r.stderr)

    def spread(n, lo, hi):
        return [lo + (i + 0.5) * (hi - lo) / n for i in range(n)]
    # b: 20 of N (6-20) stay, 10 of F (28-38): 6 into the merged band (6-34), 4 into the mixed rest (34-38);
    # s of the band between (20-28): 4 merged, 2 left (s 0-6), 2 right (s 38-60); untracked s elsewhere
    parts = [(0, z, z) for z in spread(20, 6, 20)]
    parts += [(0, zb, za) for zb, za in zip(spread(10, 28, 38), spread(6, 20, 34) + spread(4, 34, 38))]
    parts += [(2, zb, za) for zb, za in zip(spread(8, 20, 28), spread(4, 20, 34) + spread(2, 0, 6) + spread(2, 38, 60))]
    parts += [(2, z, z) for z in spread(10, 0, 6) + spread(10, 40, 60)]
    frames = ([p[0] for p in parts], [10, 32], [[p[1] for p in parts], [p[2] for p in parts]])
    lays = [overgrow_layout(r) for r in range(1, T + 1)]
    run("overgrow-frames", [volumes(l) for l in lays], frames=frames)
    out = os.path.join(WORK, "og-m")
    r = analyze("merge", os.path.join(WORK, "overgrow-frames.h5"), "--event", 1, "-o", out)
    rows = {row[0]: row for row in read_csv(out + ".csv")[2]}
    want = {"b": ("merging", 30, (26 / 30, 0, 0, 4 / 30)), "s": ("vanishing", 8, (0.5, 0.25, 0.25, 0))}
    check(sorted(rows) == ["b", "s"], "overgrow merge sets: %s" % sorted(rows))
    for c, (role, n, fr) in want.items():
        row = rows[c]
        f = tuple(float(x) for x in row[8:12])
        check(row[1] == role and int(row[3]) == n and max(abs(x - y) for x, y in zip(f, fr)) < 1e-5,
              "overgrow merge: %s set %s, want %s of %d with %s" % (c, row, role, n, fr))

    rng = np.random.default_rng(5)
    lays = [overgrow_layout(r) for r in range(1, T + 1)]
    r, head, ev = run("overgrow-noisy", noisy([volumes(l) for l in lays], rng, 0.5))
    check(len(ev) == 1 and abs(float(ev[0][1]) - 21) <= 1 and abs(float(ev[0][4]) - 24) <= 1
          and ev[0][-1] == "overgrow", "noisy overgrow: %s\n%s" % (ev, r.stdout))

    lays = [overgrow_layout(r, start=24, blip=(21, 22)) for r in range(1, T + 1)]
    r, head, ev = run("overgrow-blip", [volumes(l) for l in lays])
    check(len(ev) == 1 and float(ev[0][1]) == 27 and float(ev[0][4]) == 24 and ev[0][-1] == "overgrow"
          and vanished_lines(r) == [], "F back as a blip under min_life: still one overgrow, at 27: %s\n%s"
          % (ev, r.stdout))


def test_fade_only():
    T = 40

    def lay(r):
        if r <= 10:
            return [(0, 6, "s"), (6, 20, "b"), (20, 28, "s"), (28, 38, "b"), (38, 60, "s")]
        return [(0, 6, "s"), (6, 20, "b"), (20, 28, "s"), (28, 38, "x"), (38, 60, "s")]
    r, head, ev = run("fade", [volumes(lay(x)) for x in range(1, T + 1)])
    check(nevents(r) == 0 and ev == [], "a faded band with no overgrow is not a merge: %s\n%s" % (ev, r.stdout))
    v = vanished_lines(r)
    check(len(v) == 1 and "b #" in v[0] and "z 28..38" in v[0] and "last seen at rev 10" in v[0],
          "one vanished band, b z 28..38 last seen at rev 10: %r" % r.stdout)
    check("1 vanished band" in r.stdout, "the summary counts the vanished band: %r" % r.stdout)

    # N grows to F's place, then goes back: not final
    r, head, ev = run("retreat", [volumes(overgrow_layout(x, retreat=26)) for x in range(1, T + 1)])
    v = vanished_lines(r)
    check(ev == [] and len(v) == 2 and any("b #" in l and "z 28..38" in l for l in v)
          and any("s #" in l and "z 20..28" in l for l in v),
          "an overgrow that retreats: no event, F and the s band vanished: %s\n%s" % (ev, r.stdout))
    # it covers the place for 15 revolutions (21-35), then leaves it for good (to 60)
    r, head, ev = run("leaves", [volumes(overgrow_layout(x, retreat=36)) for x in range(1, 61)])
    check(ev == [] and any("b #" in l and "z 28..38" in l for l in vanished_lines(r)),
          "a cover lost for longer than the gap is not final: %s\n%s" % (ev, r.stdout))
    # it reaches F's place 6 revolutions before the end (21 of 27)
    r, head, ev = run("late", [volumes(overgrow_layout(x)) for x in range(1, 28)])
    check(ev == [] and "1 more merges" in r.stdout and "not yet confirmed" in r.stdout,
          "an overgrow too close to the end: %s\n%s" % (ev, r.stdout))

    # F's place taken by a new b band before N grows: N meets it, an ordinary merge
    r, head, ev = run("reborn", [volumes(reborn_layout(x)) for x in range(1, T + 1)])
    check(len(ev) == 1 and ev[0][-1] == "merge" and float(ev[0][1]) == 27,
          "F's place re-occupied, then met: one merge (kind merge, rev 27), not also an overgrow: %s\n%s"
          % (ev, r.stdout))


def test_noise_only():
    rng = np.random.default_rng(3)
    mixed = [np.full((3, S), V / 3) for _ in range(200)]
    r, head, ev = run("noise-only", noisy(mixed, rng, 0.5))
    check(nevents(r) == 0 and ev == [] and vanished_lines(r) == [], "noise: %s\n%s" % (ev, r.stdout))
    static = [(0, 8, "s"), (8, 18, "b"), (18, 22, "m"), (22, 34, "s"), (34, 38, "m"), (38, 50, "b"), (50, 60, "s")]
    r, head, ev = run("noise-static", noisy([volumes(static)] * 120, rng, 1.0))
    check(nevents(r) == 0 and ev == [] and vanished_lines(r) == [],
          "a static pattern under the full noise: %s\n%s" % (ev, r.stdout))


def main():
    test_overgrow()
    test_fade_only()
    test_noise_only()
    print("test_analyze_bands_overgrow: all checks passed")


main()
